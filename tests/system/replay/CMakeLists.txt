# Replay tests (issue 5): the demo logs through busrange-ecu against committed golden
# output and independent checks; fault injection, current fallback and power cycle on
# replayed logs through app::EcuApp. See tests/system/replay/README.md.
if(BUSRANGE_ORACLE_PYTHON)
  add_test(NAME replay_golden
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden_test.sh $<TARGET_FILE:busrange>
                   $<TARGET_FILE:busrange-ecu> ${BUSRANGE_ORACLE_PYTHON} ${CMAKE_CURRENT_BINARY_DIR}/golden_work)
endif()

# Fault injection, current fallback (and power cycle) on replayed logs through app::EcuApp.
# The power-cycle test replays a charging session that the fixture writes here.
add_executable(test_replay test_replay_faults.cpp test_power_cycle.cpp)
target_link_libraries(test_replay PRIVATE busrange_app busrange_hal_host busrange_host_warnings GTest::gtest_main)
target_compile_definitions(test_replay PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                               BUSRANGE_REPLAY_WORK="${CMAKE_CURRENT_BINARY_DIR}")
add_test(NAME replay_charge_log
         COMMAND $<TARGET_FILE:busrange> vbus charge --charge-s 600 --truth-every 10 --quiet
                 --log ${CMAKE_CURRENT_BINARY_DIR}/charge.log.gz --truth ${CMAKE_CURRENT_BINARY_DIR}/charge_truth.csv)
set_tests_properties(replay_charge_log PROPERTIES FIXTURES_SETUP replay_charge)
gtest_discover_tests(test_replay PROPERTIES FIXTURES_REQUIRED replay_charge)


# Duplicated and reordered frames (issue 16): within a stated tolerance of the clean run, no fault.
add_test(NAME replay_dup_reorder
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dup_reorder_test.sh $<TARGET_FILE:busrange-ecu>
                 ${CMAKE_CURRENT_BINARY_DIR}/dup_reorder_work)
