# HAL tests: unit tests of each backend (loopback/, log/, replay/), and the CanBus contract
# suite (contract/) run against every backend. On the host the SocketCAN cases skip (the
# kernel has no CAN); tests/system/hil runs them on vcan inside a VM.
find_package(ZLIB REQUIRED)  # the tests write gzip logs themselves
add_executable(test_hal loopback/test_loopback.cpp log/test_candump_format.cpp log/test_candump_reader.cpp
  replay/test_replay.cpp nv/test_dual_slot_nv_storage.cpp linux/test_file_nv_area.cpp)
target_link_libraries(test_hal PRIVATE busrange_hal_host ZLIB::ZLIB GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_hal)

add_executable(test_hal_contract contract/test_can_bus_contract.cpp contract/contract_loopback.cpp
  contract/contract_replay.cpp contract/contract_socketcan.cpp contract/test_socketcan_interop.cpp)
target_link_libraries(test_hal_contract PRIVATE busrange_hal_host GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_hal_contract)
