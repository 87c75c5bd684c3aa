# The busrange command line: the log library (tools/busrange/log) as units, and each
# subcommand from the outside (exit codes, messages, outputs).
add_executable(test_log_tool test_log_tool.cpp)
target_link_libraries(test_log_tool PRIVATE busrange_cli_log GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_log_tool)

add_subdirectory(extract)  # busrange extract's library

add_test(NAME log_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/log_cli_test.sh $<TARGET_FILE:busrange>
         ${CMAKE_CURRENT_BINARY_DIR})

# to-csv against canmatrix (the Debian python3 has it) on a random log of every message.
if(BUSRANGE_ORACLE_PYTHON)
  add_test(NAME log_to_csv_oracle_canmatrix
           COMMAND ${BUSRANGE_ORACLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/log_oracle_canmatrix.py
                   $<TARGET_FILE:busrange> ${PROJECT_SOURCE_DIR}/dbc/busrange.dbc ${CMAKE_CURRENT_BINARY_DIR})
endif()

add_test(NAME extract_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/extract_cli_test.sh
         $<TARGET_FILE:busrange> ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR})

add_test(NAME simulate_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/simulate_cli_test.sh
         $<TARGET_FILE:busrange> ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR})

add_test(NAME evaluate_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/evaluate_cli_test.sh
         $<TARGET_FILE:busrange> ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/evaluate_cli)

add_test(NAME vbus_service_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vbus_service_cli_test.sh
         $<TARGET_FILE:busrange> $<TARGET_FILE:busrange-ecu> ${PROJECT_SOURCE_DIR}/data
         ${CMAKE_CURRENT_BINARY_DIR}/vbus_service_cli)

add_test(NAME import_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/import_cli_test.sh $<TARGET_FILE:busrange>
         ${CMAKE_CURRENT_BINARY_DIR}/import_cli)
