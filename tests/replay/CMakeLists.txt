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
add_executable(test_replay test_replay_faults.cpp)
target_link_libraries(test_replay PRIVATE busrange_app busrange_hal_host busrange_host_warnings GTest::gtest_main)
target_include_directories(test_replay PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_replay PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(test_replay)
