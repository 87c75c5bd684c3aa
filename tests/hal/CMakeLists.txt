# HAL tests: unit tests of each backend, and the CanBus contract suite run against all.
add_executable(test_hal test_loopback.cpp)
target_link_libraries(test_hal PRIVATE busrange_hal GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_hal)

add_executable(test_hal_contract test_can_bus_contract.cpp contract_loopback.cpp)
target_link_libraries(test_hal_contract PRIVATE busrange_hal GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_hal_contract)
