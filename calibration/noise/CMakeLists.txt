calstand_numeric_code()  # -O1 in the sanitizer tree (top-level CMakeLists.txt)
calstand_library(calstand_noise DEPS calstand_calibration Threads::Threads)
