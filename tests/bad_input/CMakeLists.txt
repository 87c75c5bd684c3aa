# The bad-input suite (run_cases.py, cases in cases.txt): hostile and careless inputs to
# busrange and busrange-ecu, each with its exit code and message, under a time and a
# file-size limit in a temporary folder.
if(BUSRANGE_ORACLE_PYTHON)
  add_test(NAME bad_input
           COMMAND ${BUSRANGE_ORACLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_cases.py $<TARGET_FILE:busrange>
                   $<TARGET_FILE:busrange-ecu> ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(bad_input PROPERTIES LABELS bad_input TIMEOUT 600)
endif()
