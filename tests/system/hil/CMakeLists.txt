# Hardware in the loop on vcan (docs/hal.md). The host kernel has no CAN, so each test boots
# Debian's kernel in QEMU (TCG, no KVM needed) with the host's / over 9p (vm/run-in-vm.sh);
# User-Mode Linux only where there is no qemu-system-x86_64 (it cannot start programs on
# hosts with AVX-512/AMX). Exit 77 (skipped) only when the VM cannot boot at all; failing
# tests fail.
find_program(BUSRANGE_QEMU_X86_64 qemu-system-x86_64)
find_program(BUSRANGE_LINUX_UML linux.uml)

# The guest's kernel: Debian's linux-image-*-amd64 unpacked (not installed) by
# tools/fetch-vm-kernel.sh, which tools/setup-debian.sh runs. hil_vm_kernel runs it again
# before the VM tests (a no-op when it is there: a fresh build/ downloads it, about 71 MB);
# it skips when it cannot download, and the VM tests then skip too unless /boot has a kernel.
set(BUSRANGE_VM_KERNEL_DIR "${PROJECT_SOURCE_DIR}/build/vm-kernel" CACHE PATH
  "where tools/fetch-vm-kernel.sh unpacks the kernel for the hil VM tests")
if(BUSRANGE_QEMU_X86_64)
  add_test(NAME hil_vm_kernel
    COMMAND bash ${PROJECT_SOURCE_DIR}/tools/fetch-vm-kernel.sh --dest ${BUSRANGE_VM_KERNEL_DIR})
  set_tests_properties(hil_vm_kernel PROPERTIES LABELS hil FIXTURES_SETUP hil_vm_kernel
    SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()

# The CanBus contract and the cansend/candump interop suites on vcan0 (one boot for both).
if(BUSRANGE_QEMU_X86_64)
  add_test(NAME hal_contract_socketcan_vcan
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vm/run-in-vm.sh
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/vm-hal-contract --timeout 240
      --share ${PROJECT_SOURCE_DIR} --share ${PROJECT_BINARY_DIR} --
      $<TARGET_FILE:test_hal_contract> --gtest_filter=*socketcan*:SocketCanInterop.*)
  set_tests_properties(hal_contract_socketcan_vcan PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 300
    FIXTURES_REQUIRED hil_vm_kernel ENVIRONMENT BUSRANGE_VM_KERNEL_DIR=${BUSRANGE_VM_KERNEL_DIR})
elseif(BUSRANGE_LINUX_UML)
  add_test(NAME hal_contract_socketcan_vcan
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/uml/run-in-uml.sh
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/uml-hal-contract --timeout 60 --
      $<TARGET_FILE:test_hal_contract> --gtest_filter=*socketcan*:SocketCanInterop.*)
  set_tests_properties(hal_contract_socketcan_vcan PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 90)
endif()

# The firmware: busrange-ecu --can vcan0 inside one VM boot, fed by canplayer with 20 s of the
# dyno demo log at its own pace, as it is, with duplicated and with reordered frames; its Est_*
# frames compared with busrange-ecu --replay of the clean excerpt in virtual time
# (compare_outputs.py): only what load cannot break is asserted (issue 16).
if(BUSRANGE_QEMU_X86_64)
  add_test(NAME ecu_replay_vcan
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ecu_replay_vcan.sh --ecu $<TARGET_FILE:busrange-ecu>
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/ecu-replay-vcan --seconds 20 --timeout 240
      --share ${PROJECT_BINARY_DIR})
  set_tests_properties(ecu_replay_vcan PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 300
    FIXTURES_REQUIRED hil_vm_kernel ENVIRONMENT BUSRANGE_VM_KERNEL_DIR=${BUSRANGE_VM_KERNEL_DIR})
endif()

# The comparer's own test (no VM): perturbed outputs must fail it.
add_test(NAME hil_compare_selftest
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_selftest.sh $<TARGET_FILE:busrange-ecu>
    ${CMAKE_CURRENT_BINARY_DIR}/compare-selftest)

# The firmware fed as fast as possible (canplayer -t, issue 16): every frame on the bus is
# processed or counted as dropped (by the app over its frame budget, or by the kernel:
# SO_RXQ_OVFL); the tick period's p50/p99/max are printed.
if(BUSRANGE_QEMU_X86_64)
  add_test(NAME ecu_flood_vcan
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ecu_flood_vcan.sh --ecu $<TARGET_FILE:busrange-ecu>
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/ecu-flood-vcan --seconds 60 --timeout 150
      --share ${PROJECT_BINARY_DIR})
  set_tests_properties(ecu_flood_vcan PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 200
    FIXTURES_REQUIRED hil_vm_kernel ENVIRONMENT BUSRANGE_VM_KERNEL_DIR=${BUSRANGE_VM_KERNEL_DIR})
endif()

# A sender that stops (issue 16): BMS_BattCurrent cut 10 s into a 20 s excerpt at its own pace;
# flagged stale within 4 cycle times, nothing flagged that the recorded input does not justify.
if(BUSRANGE_QEMU_X86_64)
  add_test(NAME ecu_sender_stops_vcan
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ecu_sender_stops_vcan.sh --ecu $<TARGET_FILE:busrange-ecu>
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/ecu-sender-stops-vcan --seconds 20 --stop 10 --timeout 150
      --share ${PROJECT_BINARY_DIR})
  set_tests_properties(ecu_sender_stops_vcan PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 200
    FIXTURES_REQUIRED hil_vm_kernel ENVIRONMENT BUSRANGE_VM_KERNEL_DIR=${BUSRANGE_VM_KERNEL_DIR})
endif()

# The HIL suite once with a CPU hog on each core of the host (issue 16): the same scripts, the
# same load-independent assertions; alone (RUN_SERIAL), so that the hogs slow no other test.
if(BUSRANGE_QEMU_X86_64)
  add_test(NAME hil_under_load
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hil_under_load.sh --ecu $<TARGET_FILE:busrange-ecu>
      --contract $<TARGET_FILE:test_hal_contract>
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/hil-under-load --seconds 20 --timeout 300
      --share ${PROJECT_BINARY_DIR})
  set_tests_properties(hil_under_load PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 1200 RUN_SERIAL TRUE
    FIXTURES_REQUIRED hil_vm_kernel ENVIRONMENT BUSRANGE_VM_KERNEL_DIR=${BUSRANGE_VM_KERNEL_DIR})
endif()
