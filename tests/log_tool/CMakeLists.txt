# busrange log (tools/busrange/log_*.cpp): the helpers as a library for the unit tests,
# and the subcommands from the outside.
if(NOT TARGET busrange_hal_host OR NOT TARGET busrange_dbc_bus)
  return()
endif()
file(GLOB log_tool_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/busrange/log_*.cpp)
add_library(busrange_log_tool_for_tests STATIC ${log_tool_sources})
target_link_libraries(busrange_log_tool_for_tests PUBLIC busrange_hal_host busrange_dbc_bus
                                                  PRIVATE busrange_host_warnings)
target_include_directories(busrange_log_tool_for_tests PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(test_log_tool test_log_tool.cpp)
target_link_libraries(test_log_tool PRIVATE busrange_log_tool_for_tests GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_log_tool)

add_test(NAME log_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/log_cli_test.sh $<TARGET_FILE:busrange>
         ${CMAKE_CURRENT_BINARY_DIR})

# to-csv against canmatrix (the Debian python3 has it) on a random log of every message.
if(BUSRANGE_ORACLE_PYTHON)
  add_test(NAME log_to_csv_oracle_canmatrix
           COMMAND ${BUSRANGE_ORACLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle_canmatrix.py
                   $<TARGET_FILE:busrange> ${PROJECT_SOURCE_DIR}/dbc/busrange.dbc ${CMAKE_CURRENT_BINARY_DIR})
endif()
