# positions.csv and result.json (the core's formats).
calstand_test(test_formats SOURCES test_positions_csv.cpp test_result_json.cpp
  DEPS calstand_formats)
