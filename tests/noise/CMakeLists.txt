# Noise analysis (Allan variance, noise fit, shaping filters, EKF) and the NPY/CSV sample files.
calstand_test(test_npy SOURCES test_npy.cpp DEPS calstand_formats)
calstand_test(test_allan SOURCES test_allan.cpp DEPS calstand_noise)
calstand_test(test_noise_fit SOURCES test_noise_fit.cpp DEPS calstand_noise)
calstand_test(test_standcal_allan SOURCES test_standcal_allan.cpp DEPS nlohmann_json::nlohmann_json)
add_dependencies(test_standcal_allan standcal)
calstand_test(test_ekf SOURCES test_ekf.cpp DEPS calstand_noise)
# The convergence study behind docs/ekf-convergence.svg (a program, not a test):
#   build-*/tests/noise/ekf_convergence out.csv && tests/noise/plot_ekf_convergence.sh out.csv docs/ekf-convergence.svg
add_executable(ekf_convergence ekf_convergence.cpp)
target_link_libraries(ekf_convergence PRIVATE calstand_noise)
calstand_test(test_samples_csv SOURCES test_samples_csv.cpp DEPS calstand_formats)
