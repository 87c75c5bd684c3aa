# HAL tests: unit tests of each backend, and the CanBus contract suite run against all.
find_package(ZLIB REQUIRED)  # the tests write gzip logs themselves
add_executable(test_hal test_loopback.cpp test_candump_format.cpp test_candump_reader.cpp test_replay.cpp)
target_link_libraries(test_hal PRIVATE busrange_hal_host ZLIB::ZLIB GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_hal)

add_executable(test_hal_contract test_can_bus_contract.cpp contract_loopback.cpp contract_replay.cpp
  contract_socketcan.cpp test_socketcan_interop.cpp)
target_link_libraries(test_hal_contract PRIVATE busrange_hal_host GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_hal_contract)

# The contract and interop suites for real, on vcan0 inside a VM (one boot for the suite):
# QEMU (TCG, no KVM needed) booting Debian's kernel with the host's / over 9p
# (tests/hil/vm); User-Mode Linux only where there is no qemu-system-x86_64 (it cannot
# start programs on hosts with AVX-512/AMX, see docs/hal.md). Exit 77 (skipped) only when
# the VM cannot boot at all; failing tests fail.
find_program(BUSRANGE_QEMU_X86_64 qemu-system-x86_64)
find_program(BUSRANGE_LINUX_UML linux.uml)
if(BUSRANGE_QEMU_X86_64)
  add_test(NAME hal_contract_socketcan_vcan
    COMMAND ${PROJECT_SOURCE_DIR}/tests/hil/vm/run-in-vm.sh
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/vm-hal-contract --timeout 240
      --share ${PROJECT_SOURCE_DIR} --share ${PROJECT_BINARY_DIR} --
      $<TARGET_FILE:test_hal_contract> --gtest_filter=*socketcan*:SocketCanInterop.*)
  set_tests_properties(hal_contract_socketcan_vcan PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 300)
elseif(BUSRANGE_LINUX_UML)
  add_test(NAME hal_contract_socketcan_vcan
    COMMAND ${PROJECT_SOURCE_DIR}/tests/hil/uml/run-in-uml.sh
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/uml-hal-contract --timeout 60 --
      $<TARGET_FILE:test_hal_contract> --gtest_filter=*socketcan*:SocketCanInterop.*)
  set_tests_properties(hal_contract_socketcan_vcan PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 90)
endif()
