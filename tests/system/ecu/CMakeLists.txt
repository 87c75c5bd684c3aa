# The float model must give the same bits on the host and on the ECU.
if(CMAKE_CROSSCOMPILING)
  add_executable(model_selftest.elf model_selftest.cpp)
  target_link_libraries(model_selftest.elf PRIVATE busrange_firmware busrange_target_startup busrange_core_flags)
  target_link_options(model_selftest.elf PRIVATE ${BUSRANGE_TARGET_LINK_OPTIONS})
else()
  add_executable(model_selftest model_selftest.cpp)
  target_link_libraries(model_selftest PRIVATE busrange_firmware)
  # Compares with the ECU image of the arm-m4f preset when it has been built.
  set(BUSRANGE_ECU_IMAGE ${PROJECT_SOURCE_DIR}/build/arm-m4f/tests/system/ecu/model_selftest.elf)
  add_test(NAME ecu_float_bit_exact
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_host_ecu.sh $<TARGET_FILE:model_selftest> ${BUSRANGE_ECU_IMAGE})
  set_tests_properties(ecu_float_bit_exact PROPERTIES LABELS ecu SKIP_RETURN_CODE 77)
endif()
