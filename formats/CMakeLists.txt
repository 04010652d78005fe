calstand_library(calstand_formats DEPS calstand_calibration nlohmann_json::nlohmann_json
  FastFloat::fast_float)
