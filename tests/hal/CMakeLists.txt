# HAL tests: unit tests of each backend, and the CanBus contract suite run against all.
find_package(ZLIB REQUIRED)  # the tests write gzip logs themselves
add_executable(test_hal test_loopback.cpp test_candump_format.cpp test_candump_reader.cpp test_replay.cpp)
target_link_libraries(test_hal PRIVATE busrange_hal_host ZLIB::ZLIB GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_hal)

add_executable(test_hal_contract test_can_bus_contract.cpp contract_loopback.cpp contract_replay.cpp
  contract_socketcan.cpp test_socketcan_interop.cpp)
target_link_libraries(test_hal_contract PRIVATE busrange_hal_host GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_hal_contract)
