calstand_numeric_code()  # -O1 in the sanitizer tree (top-level CMakeLists.txt)
# The plan model: parsing, validation, travel, observability and the sensitivity study.
# Pure: no I/O, no clocks (the shipped plan files are in plans/).
calstand_library(calstand_planning DEPS calstand_calibration calstand_config PkgConfig::TOMLPP
  nlohmann_json::nlohmann_json)
