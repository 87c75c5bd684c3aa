# Replay tests (issue 5): the demo logs through busrange-ecu against committed golden
# output and independent checks; fault injection, current fallback and power cycle on
# replayed logs through app::EcuApp; the replay benchmark. See tests/replay/README.md.
if(NOT TARGET busrange_app OR NOT TARGET busrange_hal_host)
  return()
endif()

if(TARGET busrange AND TARGET busrange-ecu AND BUSRANGE_ORACLE_PYTHON)
  add_test(NAME replay_golden
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden_test.sh $<TARGET_FILE:busrange>
                   $<TARGET_FILE:busrange-ecu> ${BUSRANGE_ORACLE_PYTHON} ${CMAKE_CURRENT_BINARY_DIR}/golden_work)
endif()

# Fault injection, current fallback (and power cycle) on replayed logs through app::EcuApp.
# The power-cycle test replays a charging session that the fixture writes here.
add_executable(test_replay test_replay_faults.cpp test_power_cycle.cpp)
target_link_libraries(test_replay PRIVATE busrange_app busrange_hal_host busrange_host_warnings GTest::gtest_main)
target_include_directories(test_replay PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_replay PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                               BUSRANGE_REPLAY_WORK="${CMAKE_CURRENT_BINARY_DIR}")
if(TARGET busrange)
  add_test(NAME replay_charge_log
           COMMAND $<TARGET_FILE:busrange> vbus charge --charge-s 600 --truth-every 10 --quiet
                   --log ${CMAKE_CURRENT_BINARY_DIR}/charge.log.gz --truth ${CMAKE_CURRENT_BINARY_DIR}/charge_truth.csv)
  set_tests_properties(replay_charge_log PROPERTIES FIXTURES_SETUP replay_charge)
endif()
gtest_discover_tests(test_replay PROPERTIES FIXTURES_REQUIRED replay_charge)

# Benchmark: app tick and whole-log replay of a 4418 s drive log made at build time.
if(BUSRANGE_BUILD_BENCHMARKS AND TARGET busrange)
  set(BUSRANGE_BENCH_HOUR_LOG ${CMAKE_CURRENT_BINARY_DIR}/bench_occ_2laps.log.gz)
  add_custom_command(OUTPUT ${BUSRANGE_BENCH_HOUR_LOG}
                     COMMAND $<TARGET_FILE:busrange> vbus drive --cycle ${PROJECT_SOURCE_DIR}/data/cycles/advisor/CYC_OCC.csv
                             --laps 2 --mode drive --no-truth --quiet --log ${BUSRANGE_BENCH_HOUR_LOG}
                     DEPENDS busrange COMMENT "busrange vbus drive: the replay benchmark's log (OCC, 2 laps)")
  add_custom_target(bench_replay_log DEPENDS ${BUSRANGE_BENCH_HOUR_LOG})
  add_executable(bench_replay bench_replay.cpp)
  add_dependencies(bench_replay bench_replay_log)
  target_link_libraries(bench_replay PRIVATE busrange_app busrange_hal_host benchmark::benchmark busrange_host_warnings)
  target_include_directories(bench_replay PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(bench_replay PRIVATE BUSRANGE_BENCH_LOG="${BUSRANGE_BENCH_HOUR_LOG}")
  add_test(NAME bench_replay_smoke COMMAND bench_replay --benchmark_min_time=0.01)
  set_tests_properties(bench_replay_smoke PROPERTIES LABELS bench)
endif()
