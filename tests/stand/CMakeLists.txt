calstand_test(test_stand_chain SOURCES test_stand_chain.cpp DEPS calstand_calibration calstand_config
  RUNS standcal)  # `standcal attitude`
