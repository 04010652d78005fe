calstand_numeric_code()  # -O1 in the sanitizer tree (top-level CMakeLists.txt)
# The plan model (planning/) and the shipped plans (plans/), some through `standcal
# plan-check` and `standcal sensitivity`.
calstand_test(test_planning
  SOURCES test_plan_parse.cpp test_builtin_plans.cpp test_sensitivity.cpp test_plan_sigma.cpp
          test_plan_stop_early.cpp test_travel_plan.cpp test_plan_limits.cpp
          test_plan_design.cpp
  DEPS calstand_planning calstand_config RUNS standcal
  # Plan design and the Monte-Carlo checks: 72 s of CPU under the sanitizers, a few plain;
  # the sanitizer pass runs the same code through standcal plan-check/plan-design/sensitivity
  # and the daemon's plan checks.
  UNSANITIZED)
