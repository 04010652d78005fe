# standd.toml: keys, located errors, and careless input.
calstand_test(test_config SOURCES test_load_config.cpp test_config_hardening.cpp
  test_lab_config.cpp
  DEPS calstand_config)
