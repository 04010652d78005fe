calstand_test(test_stand_chain SOURCES test_stand_chain.cpp DEPS calstand_calibration calstand_config)
add_dependencies(test_stand_chain standcal)  # runs `standcal attitude`
