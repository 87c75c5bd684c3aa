# Deliberate heap / exception uses linked like the application image: each must fail to link
# (the ECU presets' ecu_app_heap_trap and ecu_m3_app_heap_trap build them on purpose; not part of `all`).
function(busrange_heap_violation_targets)
  set(number 0)
  foreach(violation new malloc exception)
    math(EXPR number "${number} + 1")
    add_executable(heap_violation_${violation}.elf EXCLUDE_FROM_ALL heap_violation.cpp)
    target_compile_definitions(heap_violation_${violation}.elf PRIVATE BUSRANGE_HEAP_VIOLATION=${number})
    target_link_libraries(heap_violation_${violation}.elf PRIVATE busrange_app busrange_nn busrange_target_replay)
    target_link_options(heap_violation_${violation}.elf PRIVATE ${BUSRANGE_APP_LINK_OPTIONS})
  endforeach()
endfunction()

# The float model must give the same bits on the host and on the ECU.
if(CMAKE_CROSSCOMPILING AND BUSRANGE_ECU_NO_FPU)
  # The arm-m3 preset (issue 13): the model in fixed point on a Cortex-M3, no FPU.
  add_executable(fixed_model_selftest.elf fixed_model_selftest.cpp)
  target_link_libraries(fixed_model_selftest.elf PRIVATE busrange_firmware busrange_dbc_bus busrange_target_startup busrange_core_flags)
  target_link_options(fixed_model_selftest.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  # The same source counting instructions and stack per model step under qemu -icount.
  add_executable(fixed_model_measure.elf fixed_model_selftest.cpp)
  target_compile_definitions(fixed_model_measure.elf PRIVATE BUSRANGE_FIXED_SELFTEST_MEASURE)
  target_link_libraries(fixed_model_measure.elf PRIVATE busrange_firmware busrange_dbc_bus busrange_target_startup busrange_core_flags)
  target_link_options(fixed_model_measure.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  # The whole estimator in fixed point (PIML, a route), the same two ways.
  add_executable(fixed_estimator_selftest.elf fixed_estimator_selftest.cpp)
  target_link_libraries(fixed_estimator_selftest.elf PRIVATE busrange_firmware busrange_target_startup busrange_core_flags)
  target_link_options(fixed_estimator_selftest.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  add_executable(fixed_estimator_measure.elf fixed_estimator_selftest.cpp)
  target_compile_definitions(fixed_estimator_measure.elf PRIVATE BUSRANGE_FIXED_SELFTEST_MEASURE)
  target_link_libraries(fixed_estimator_measure.elf PRIVATE busrange_firmware busrange_target_startup busrange_core_flags)
  target_link_options(fixed_estimator_measure.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  busrange_heap_violation_targets()  # ecu_m3_app_heap_trap
elseif(CMAKE_CROSSCOMPILING)
  add_executable(model_selftest.elf model_selftest.cpp)
  target_link_libraries(model_selftest.elf PRIVATE busrange_firmware busrange_target_startup busrange_core_flags)
  target_link_options(model_selftest.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  # The bundled regen network in float, int16 and int8 (compared like the model), and the
  # same source counting instructions and stack per inference under qemu -icount (docs/nn.md).
  add_executable(nn_selftest.elf nn_selftest.cpp)
  target_link_libraries(nn_selftest.elf PRIVATE busrange_nn busrange_target_startup busrange_core_flags)
  target_link_options(nn_selftest.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  add_executable(nn_measure.elf nn_selftest.cpp)
  target_compile_definitions(nn_measure.elf PRIVATE BUSRANGE_NN_SELFTEST_MEASURE)
  target_link_libraries(nn_measure.elf PRIVATE busrange_nn busrange_target_startup busrange_core_flags)
  target_link_options(nn_measure.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  # The thesis-size network (3-100-250-200-100-1, pseudo-random weights) measured the same way:
  # its flash and instructions per inference (docs/figures.md; not a ctest: ~40 s of emulation).
  set(thesis_weights ${CMAKE_CURRENT_BINARY_DIR}/generated/thesis_weights.hpp)
  add_custom_command(OUTPUT ${thesis_weights}
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
                     COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/gen_thesis_weights.py ${thesis_weights}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_thesis_weights.py VERBATIM)
  add_executable(nn_thesis_measure.elf nn_selftest.cpp ${thesis_weights})
  target_compile_definitions(nn_thesis_measure.elf PRIVATE BUSRANGE_NN_SELFTEST_MEASURE BUSRANGE_NN_MEASURE_THESIS)
  target_include_directories(nn_thesis_measure.elf PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_link_libraries(nn_thesis_measure.elf PRIVATE busrange_nn busrange_target_startup busrange_core_flags)
  target_link_options(nn_thesis_measure.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  # The core's unit tests on the ECU (docs/firmware.md, The unit tests on the ECU): the host's
  # test sources, unchanged, against the no-heap GoogleTest subset of tests/support/target_gtest,
  # linked with the heap trap. Left out (they need the heap, files or 128-bit integers):
  # numerics/test_scalar (std::vector, <random>), numerics/test_fixed (__int128), model/test_regen_block
  # (std::vector), nn/test_generated and nn/test_bundled_regen (files, std::string, the build's
  # trained network), estimator/test_no_heap and app/test_app_no_heap (host malloc counting),
  # app/test_ecu_app (std::vector), app/test_ecu_config_table (host loaders), vehicle/test_param_hash
  # (std::set), app/test_app_nv_errors (a LoopbackCanBus<4096> of 360 KB on the stack).
  set(unit ${PROJECT_SOURCE_DIR}/tests/unit/firmware)
  set(target_gtest ${PROJECT_SOURCE_DIR}/tests/support/target_gtest)
  add_library(busrange_target_gtest STATIC ${target_gtest}/target_gtest_main.cpp)
  target_include_directories(busrange_target_gtest BEFORE PUBLIC ${target_gtest})
  target_link_libraries(busrange_target_gtest PUBLIC busrange_target_startup PRIVATE busrange_core_flags)
  add_executable(unit_tests_m4f.elf
    ${unit}/numerics/test_lookup_table.cpp ${unit}/numerics/test_coulomb_counter.cpp
    ${unit}/numerics/test_sample_window.cpp ${unit}/numerics/test_fixed_coulomb_counter.cpp
    ${unit}/model/test_road_load.cpp ${unit}/model/test_driveline_machine.cpp ${unit}/model/test_battery.cpp
    ${unit}/model/test_bus_model.cpp ${unit}/model/test_fixed_units.cpp
    ${unit}/nn/test_mlp.cpp ${unit}/nn/test_quantized.cpp
    ${unit}/estimator/test_estimator.cpp ${unit}/estimator/test_faults.cpp ${unit}/estimator/test_power_cycle.cpp
    ${unit}/estimator/test_energy_window.cpp ${unit}/estimator/test_range_predictor.cpp
    ${unit}/estimator/test_soc_tracker.cpp ${unit}/estimator/test_capacity_learner.cpp
    ${unit}/estimator/test_thermal_observer.cpp ${unit}/estimator/test_heater_learner.cpp
    ${unit}/estimator/test_speed_tracker.cpp
    ${unit}/estimator/test_service_memory.cpp ${unit}/estimator/test_layover_ocv.cpp
    ${unit}/estimator/test_resistance_learner.cpp ${unit}/estimator/test_route_image.cpp
    ${unit}/estimator/test_charge_limit_learner.cpp
    ${unit}/app/test_outputs.cpp)
  target_link_libraries(unit_tests_m4f.elf PRIVATE busrange_target_gtest busrange_app busrange_nn busrange_firmware)
  target_link_options(unit_tests_m4f.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  # The subset's failure path: a tiny image whose tests fail on purpose (must exit 1).
  add_executable(unit_tests_fail_m4f.elf target_gtest_fails.cpp)
  target_link_libraries(unit_tests_fail_m4f.elf PRIVATE busrange_target_gtest)
  target_link_options(unit_tests_fail_m4f.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
  busrange_heap_violation_targets()  # ecu_app_heap_trap
else()
  add_executable(model_selftest model_selftest.cpp)
  target_link_libraries(model_selftest PRIVATE busrange_firmware)
  # Compares with the ECU image of the arm-m4f preset when it has been built.
  set(BUSRANGE_ECU_IMAGE ${PROJECT_SOURCE_DIR}/build/arm-m4f/tests/system/ecu/model_selftest.elf)
  add_test(NAME ecu_float_bit_exact
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_host_ecu.sh $<TARGET_FILE:model_selftest> ${BUSRANGE_ECU_IMAGE})
  set_tests_properties(ecu_float_bit_exact PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
  # The fixed-point model (issue 13): host = Cortex-M3 image of the arm-m3 preset, bit for bit,
  # and the image links no soft-float helper and no 64-bit divide.
  add_executable(fixed_model_selftest fixed_model_selftest.cpp)
  target_link_libraries(fixed_model_selftest PRIVATE busrange_firmware busrange_dbc_bus)
  set(BUSRANGE_M3_IMAGE ${PROJECT_SOURCE_DIR}/build/arm-m3/tests/system/ecu/fixed_model_selftest.elf)
  add_test(NAME ecu_m3_fixed_bit_exact
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_host_ecu.sh $<TARGET_FILE:fixed_model_selftest>
                   ${BUSRANGE_M3_IMAGE} mps2-an385)
  set_tests_properties(ecu_m3_fixed_bit_exact PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
  add_test(NAME ecu_m3_no_float_helpers
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_no_float_helpers.sh ${BUSRANGE_M3_IMAGE})
  set_tests_properties(ecu_m3_no_float_helpers PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
  # The whole estimator in fixed point: host = M3, bit for bit, and no float helper in its image.
  add_executable(fixed_estimator_selftest fixed_estimator_selftest.cpp)
  target_link_libraries(fixed_estimator_selftest PRIVATE busrange_firmware)
  set(BUSRANGE_M3_ESTIMATOR_IMAGE ${PROJECT_SOURCE_DIR}/build/arm-m3/tests/system/ecu/fixed_estimator_selftest.elf)
  add_test(NAME ecu_m3_estimator_bit_exact
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_host_ecu.sh $<TARGET_FILE:fixed_estimator_selftest>
                   ${BUSRANGE_M3_ESTIMATOR_IMAGE} mps2-an385)
  set_tests_properties(ecu_m3_estimator_bit_exact PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
  add_test(NAME ecu_m3_estimator_no_float_helpers
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_no_float_helpers.sh ${BUSRANGE_M3_ESTIMATOR_IMAGE})
  set_tests_properties(ecu_m3_estimator_no_float_helpers PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
  add_executable(nn_selftest nn_selftest.cpp)
  target_link_libraries(nn_selftest PRIVATE busrange_nn)
  set(BUSRANGE_ECU_NN_IMAGE ${PROJECT_SOURCE_DIR}/build/arm-m4f/tests/system/ecu/nn_selftest.elf)
  add_test(NAME ecu_nn_bit_exact
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_host_ecu.sh $<TARGET_FILE:nn_selftest> ${BUSRANGE_ECU_NN_IMAGE})
  set_tests_properties(ecu_nn_bit_exact PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
  # The whole firmware on the emulated ECU (issue 12): ecu_app_m4f.elf of the arm-m4f preset
  # replays both demo logs with a route under qemu; busrange-ecu --regen piml does the same on
  # the host (both built with -ffp-contract=off, the top-level CMakeLists.txt).
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  set(BUSRANGE_ECU_ARM_BUILD ${PROJECT_SOURCE_DIR}/build/arm-m4f)
  set(BUSRANGE_ECU_APP_IMAGE ${BUSRANGE_ECU_ARM_BUILD}/firmware/target/ecu_app_m4f.elf)
  set(ecu_app_test ${CMAKE_CURRENT_SOURCE_DIR}/ecu_app_test.py)
  set(demo_route ${CMAKE_CURRENT_SOURCE_DIR}/demo_route.csv)
  set(demo_logs ${PROJECT_SOURCE_DIR}/data/logs/dyno_seed1.log.gz ${PROJECT_SOURCE_DIR}/data/logs/drive_cbd_seed1.log.gz)
  add_test(NAME ecu_app_replay_bit_exact
           COMMAND Python3::Interpreter ${ecu_app_test} replay $<TARGET_FILE:busrange-ecu> $<TARGET_FILE:busrange>
                   ${BUSRANGE_ECU_APP_IMAGE} ${demo_route} ${demo_logs})
  set_tests_properties(ecu_app_replay_bit_exact PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300)
  # Damaged route images refused at their byte (exit 3), a missing one exit 4.
  add_test(NAME ecu_app_bad_route
           COMMAND Python3::Interpreter ${ecu_app_test} badroute $<TARGET_FILE:busrange> ${BUSRANGE_ECU_APP_IMAGE}
                   ${demo_route} ${PROJECT_SOURCE_DIR}/data/logs/dyno_seed1.log.gz)
  set_tests_properties(ecu_app_bad_route PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300)
  # No heap: the deliberate heap, malloc and exception uses fail to link (and the image links).
  add_test(NAME ecu_app_heap_trap COMMAND Python3::Interpreter ${ecu_app_test} heaptrap ${BUSRANGE_ECU_ARM_BUILD})
  set_tests_properties(ecu_app_heap_trap PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL ON)
  # No soft double: no __aeabi_d* helper reachable from EcuApp::tick, the NV store, power-up or the
  # record (the call graph of the image's disassembly), and none at all in the image (nm).
  add_test(NAME ecu_app_no_double_on_tick COMMAND Python3::Interpreter ${ecu_app_test} doubles ${BUSRANGE_ECU_APP_IMAGE})
  set_tests_properties(ecu_app_no_double_on_tick PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
  # The core's unit tests on the ECU (the GoogleTest subset): 208 tests, as GoogleTest counts these
  # sources on the host (201 TEST/TEST_F + a TEST_P over 7 signals), less the long simulations; the
  # subset's failure path exits 1.
  set(BUSRANGE_ECU_UNIT_DIR ${BUSRANGE_ECU_ARM_BUILD}/tests/system/ecu)
  add_test(NAME ecu_unit_tests
           COMMAND Python3::Interpreter ${ecu_app_test} unit ${BUSRANGE_ECU_UNIT_DIR}/unit_tests_m4f.elf
                   ${BUSRANGE_ECU_UNIT_DIR}/unit_tests_fail_m4f.elf 208)
  set_tests_properties(ecu_unit_tests PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300)
  # The SysTick-driven 10 ms loop of the real-time image under qemu -icount (deterministic).
  add_test(NAME ecu_realtime_loop
           COMMAND Python3::Interpreter ${ecu_app_test} realtime
                   ${BUSRANGE_ECU_ARM_BUILD}/firmware/target/ecu_realtime_m4f.elf
                   ${PROJECT_SOURCE_DIR}/data/logs/dyno_seed1.log.gz)
  set_tests_properties(ecu_realtime_loop PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300)
  # Budgets: flash <= 64 KiB, RAM <= 16 KiB with the stack's high-water mark (painted), both logs
  # with the route under qemu -icount; instructions per tick reported (docs/figures.md).
  # The whole firmware in fixed point on the emulated Cortex-M3 (issue 13): ecu_app_m3.elf of the
  # arm-m3 preset against busrange-ecu --arithmetic fixed, bit for bit on both demo logs; its
  # damaged routes, heap trap and no float helper or 64-bit divide anywhere in the image.
  set(BUSRANGE_M3_BUILD ${PROJECT_SOURCE_DIR}/build/arm-m3)
  set(BUSRANGE_M3_APP_IMAGE ${BUSRANGE_M3_BUILD}/firmware/target/ecu_app_m3.elf)
  add_test(NAME ecu_m3_app_replay_bit_exact
           COMMAND Python3::Interpreter ${ecu_app_test} --m3 replay $<TARGET_FILE:busrange-ecu> $<TARGET_FILE:busrange>
                   ${BUSRANGE_M3_APP_IMAGE} ${demo_route} ${demo_logs})
  set_tests_properties(ecu_m3_app_replay_bit_exact PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300)
  add_test(NAME ecu_m3_app_bad_route
           COMMAND Python3::Interpreter ${ecu_app_test} --m3 badroute $<TARGET_FILE:busrange> ${BUSRANGE_M3_APP_IMAGE}
                   ${demo_route} ${PROJECT_SOURCE_DIR}/data/logs/dyno_seed1.log.gz)
  set_tests_properties(ecu_m3_app_bad_route PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300)
  add_test(NAME ecu_m3_app_heap_trap COMMAND Python3::Interpreter ${ecu_app_test} --m3 heaptrap ${BUSRANGE_M3_BUILD})
  set_tests_properties(ecu_m3_app_heap_trap PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL ON)
  # Its budgets: flash <= 64 KiB, RAM <= 16 KiB, instructions a tick mean <= 10,000 and max <= 40,000
  # (2x the M4F's: issue 13) over both logs with the route under qemu -icount.
  add_test(NAME ecu_m3_app_budgets
           COMMAND Python3::Interpreter ${ecu_app_test} --m3 budgets $<TARGET_FILE:busrange> ${BUSRANGE_M3_APP_IMAGE}
                   ${demo_route} ${demo_logs})
  set_tests_properties(ecu_m3_app_budgets PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300)
  add_test(NAME ecu_m3_app_no_float_helpers
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_no_float_helpers.sh ${BUSRANGE_M3_APP_IMAGE})
  set_tests_properties(ecu_m3_app_no_float_helpers PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
  # The fixed-point app against the double one on the host, through the bus: the issue's bounds.
  add_test(NAME app_fixed_vs_double
           COMMAND Python3::Interpreter ${ecu_app_test} arith $<TARGET_FILE:busrange-ecu> $<TARGET_FILE:busrange>
                   ${demo_route} ${demo_logs})
  set_tests_properties(app_fixed_vs_double PROPERTIES TIMEOUT 300)
  add_test(NAME ecu_app_budgets
           COMMAND Python3::Interpreter ${ecu_app_test} budgets $<TARGET_FILE:busrange> ${BUSRANGE_ECU_APP_IMAGE}
                   ${demo_route} ${demo_logs})
  set_tests_properties(ecu_app_budgets PROPERTIES LABELS ecu SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
