calstand_test(test_plan_parse SOURCES test_plan_parse.cpp DEPS calstand_plans calstand_config)
calstand_test(test_builtin_plans SOURCES test_builtin_plans.cpp DEPS calstand_plans calstand_config)
add_dependencies(test_builtin_plans standcal)  # runs `standcal plan-check`
calstand_test(test_sensitivity SOURCES test_sensitivity.cpp DEPS calstand_plans calstand_config)
add_dependencies(test_sensitivity standcal)  # runs `standcal sensitivity`
calstand_test(test_plan_sigma SOURCES test_plan_sigma.cpp DEPS calstand_plans calstand_config)
calstand_test(test_plan_stop_early SOURCES test_plan_stop_early.cpp DEPS calstand_plans calstand_config)
calstand_test(test_plan_limits SOURCES test_plan_limits.cpp DEPS calstand_plans calstand_config)
