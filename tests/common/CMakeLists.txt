# The common/ kit: file read, durable write, CSV split, the monotonic clock, message numbers,
# XML escaping.
calstand_test(test_common
  SOURCES test_read_file.cpp test_monotonic_clock.cpp test_format_number.cpp test_csv_split.cpp
          test_durable_file.cpp test_xml_escape.cpp
  DEPS calstand_common)
