# Noise analysis (Allan variance, noise fit, shaping filters, EKF) and the NPY/CSV sample files.
calstand_test(test_npy SOURCES test_npy.cpp DEPS calstand_formats)
calstand_test(test_allan SOURCES test_allan.cpp DEPS calstand_noise)
calstand_test(test_noise_fit SOURCES test_noise_fit.cpp DEPS calstand_noise)
calstand_test(test_standcal_allan SOURCES test_standcal_allan.cpp DEPS nlohmann_json::nlohmann_json)
add_dependencies(test_standcal_allan standcal)
calstand_test(test_ekf SOURCES test_ekf.cpp DEPS calstand_noise)
