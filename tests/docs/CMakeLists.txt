# The shell examples of docs/api.md and docs/operations.md, run as written against sim_stand
# and standd (doc_examples.py: a private mount and network namespace, root, else skipped).
if(TARGET standd AND TARGET sim_stand AND TARGET standctl AND TARGET standcal)
  add_test(NAME doc_examples
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_examples.py
            --standd $<TARGET_FILE:standd> --standctl $<TARGET_FILE:standctl>
            --standcal $<TARGET_FILE:standcal> --sim $<TARGET_FILE:sim_stand>
            --source ${PROJECT_SOURCE_DIR}
            ${PROJECT_SOURCE_DIR}/docs/api.md ${PROJECT_SOURCE_DIR}/docs/operations.md)
  set_tests_properties(doc_examples PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77
    LABELS "docs;e2e" COST 97)
endif()
