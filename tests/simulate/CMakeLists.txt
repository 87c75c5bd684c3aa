add_executable(test_simulate test_simulate.cpp)
target_link_libraries(test_simulate PRIVATE busrange_sim_simulate GTest::gtest_main busrange_host_warnings)
target_compile_definitions(test_simulate PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(test_simulate)

# The command line: exit codes and error messages.
add_test(NAME simulate_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/simulate_cli_test.sh
         $<TARGET_FILE:busrange> ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR})
