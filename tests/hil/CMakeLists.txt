# HIL replay of the firmware (docs/hal.md "HIL replay of the firmware"): busrange-ecu --can vcan0
# inside one VM boot (tests/hil/vm/run-in-vm.sh), fed by canplayer with 30 s of the dyno demo log
# at its own pace, its Est_* frames checked by tests/replay/check_outputs.py on the host.
# Exit 77 (skipped) only when the VM cannot boot.
find_program(BUSRANGE_QEMU_X86_64 qemu-system-x86_64)
if(BUSRANGE_QEMU_X86_64 AND BUSRANGE_ORACLE_PYTHON)
  add_test(NAME ecu_replay_vcan
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ecu_replay_vcan.sh --ecu $<TARGET_FILE:busrange-ecu>
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/ecu-replay-vcan --seconds 30 --timeout 150
      --share ${PROJECT_BINARY_DIR})
  set_tests_properties(ecu_replay_vcan PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 200)
endif()
