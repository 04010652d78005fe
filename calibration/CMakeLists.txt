calstand_numeric_code()  # -O1 in the sanitizer tree (top-level CMakeLists.txt)
calstand_library(calstand_calibration DEPS Eigen3::Eigen calstand_common)
calstand_pch(calstand_calibration <Eigen/Core> <Eigen/LU> <Eigen/QR> <Eigen/SVD>)
