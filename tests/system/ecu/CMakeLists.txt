# The float model must give the same bits on the host and on the ECU.
if(CMAKE_CROSSCOMPILING)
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
else()
  add_executable(model_selftest model_selftest.cpp)
  target_link_libraries(model_selftest PRIVATE busrange_firmware)
  # Compares with the ECU image of the arm-m4f preset when it has been built.
  set(BUSRANGE_ECU_IMAGE ${PROJECT_SOURCE_DIR}/build/arm-m4f/tests/system/ecu/model_selftest.elf)
  add_test(NAME ecu_float_bit_exact
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_host_ecu.sh $<TARGET_FILE:model_selftest> ${BUSRANGE_ECU_IMAGE})
  set_tests_properties(ecu_float_bit_exact PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
  add_executable(nn_selftest nn_selftest.cpp)
  target_link_libraries(nn_selftest PRIVATE busrange_nn)
  set(BUSRANGE_ECU_NN_IMAGE ${PROJECT_SOURCE_DIR}/build/arm-m4f/tests/system/ecu/nn_selftest.elf)
  add_test(NAME ecu_nn_bit_exact
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_host_ecu.sh $<TARGET_FILE:nn_selftest> ${BUSRANGE_ECU_NN_IMAGE})
  set_tests_properties(ecu_nn_bit_exact PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
endif()
