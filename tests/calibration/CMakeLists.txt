calstand_numeric_code()  # -O1 in the sanitizer tree (top-level CMakeLists.txt)
# The calibration core: attitude conventions, observability, the scalar solvers, the triad
# error model.
calstand_test(test_calibration
  SOURCES test_attitude.cpp test_observability.cpp test_calibrate.cpp test_squared_rows.cpp
          test_triad_model.cpp
  DEPS calstand_calibration)
