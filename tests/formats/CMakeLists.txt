# positions.csv and result.json (the core's formats).
calstand_test(test_positions_csv SOURCES test_positions_csv.cpp DEPS calstand_formats)
calstand_test(test_result_json SOURCES test_result_json.cpp DEPS calstand_formats)
