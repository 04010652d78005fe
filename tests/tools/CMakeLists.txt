# standcal solve against data from an independent numpy generator (issue 2's acceptance).
# Debian's /usr/bin/python3 has numpy. One ctest per case so a failure names the case.
foreach(_case paper_noise_free mems_noisy six_positions euler_form errors gravity_latitude single_triad)
  add_test(NAME standcal_solve_${_case}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_solve.py $<TARGET_FILE:standcal> ${_case})
  set_tests_properties(standcal_solve_${_case} PROPERTIES TIMEOUT 60 LABELS tools)
endforeach()
# The SVG figures (standcal allan/sensitivity --svg, the EKF convergence figure) parsed as XML.
foreach(_case allan sensitivity convergence)
  add_test(NAME svg_plot_${_case}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_svg_plots.py $<TARGET_FILE:standcal>
            $<TARGET_FILE:plot_ekf_convergence> ${CMAKE_SOURCE_DIR} ${_case})
  set_tests_properties(svg_plot_${_case} PROPERTIES TIMEOUT 60 LABELS tools)
endforeach()
# standcal plan-design, every claim re-checked with plan-check on the file it wrote (issue 14).
foreach(_case match_shipped foreign_stand errors)
  add_test(NAME standcal_plan_design_${_case}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plan_design.py $<TARGET_FILE:standcal>
            ${CMAKE_SOURCE_DIR} ${_case})
  set_tests_properties(standcal_plan_design_${_case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()
# The longest of them under the sanitizers (39 s there): started first on a fresh clone.
calstand_test_seconds(standcal_plan_design_foreign_stand 39)
