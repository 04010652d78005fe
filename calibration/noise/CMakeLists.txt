calstand_library(calstand_noise DEPS calstand_calibration Threads::Threads)
