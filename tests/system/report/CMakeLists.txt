# busrange report and busrange demo (issue 14): the folders they write, checked by
# check_report.py. The demo takes about half a minute (label demo).
add_test(NAME report_bundled_logs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh report $<TARGET_FILE:busrange>
                 ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/report)
add_test(NAME demo_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh demo $<TARGET_FILE:busrange>
                 ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/demo)
set_tests_properties(demo_end_to_end PROPERTIES LABELS demo TIMEOUT 600)
set_tests_properties(report_bundled_logs PROPERTIES TIMEOUT 300)
