calstand_library(calstand_calibration DEPS Eigen3::Eigen calstand_common)
