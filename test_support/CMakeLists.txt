# In-process fakes of the table and the IMU for tests: the same driver interfaces as the
# real backends, never linked into standd.
calstand_library(calstand_test_support DEPS calstand_drivers calstand_planning calstand_config)
