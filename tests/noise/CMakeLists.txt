calstand_numeric_code()  # -O1 in the sanitizer tree (top-level CMakeLists.txt)
# Noise analysis (Allan variance, noise fit, shaping filters, EKF), the NPY/CSV sample files
# and `standcal allan`.
calstand_test(test_noise
  SOURCES test_npy.cpp test_allan.cpp test_noise_fit.cpp test_standcal_allan.cpp test_ekf.cpp
          test_samples_csv.cpp
  DEPS calstand_noise calstand_formats RUNS standcal)
# The convergence study behind docs/ekf-convergence.svg (a program, not a test):
#   build-*/tests/noise/ekf_convergence out.csv && build-*/tests/noise/plot_ekf_convergence out.csv docs/ekf-convergence.svg
add_executable(ekf_convergence ekf_convergence.cpp)
target_link_libraries(ekf_convergence PRIVATE calstand_noise)
calstand_not_in_sanitizer_tree(ekf_convergence)  # no test runs it: 18 s of compile there
# Its figure, drawn with standcal's SVG writer (the same code as `standcal allan --svg`).
add_executable(plot_ekf_convergence plot_ekf_convergence.cpp
  ${CMAKE_SOURCE_DIR}/tools/standcal/svg_plot.cpp)
target_include_directories(plot_ekf_convergence PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(plot_ekf_convergence PRIVATE calstand_common)
