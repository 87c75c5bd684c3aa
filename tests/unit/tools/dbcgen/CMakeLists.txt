# Tests of the DBC generator (tools/dbcgen): its features, round trips and the canmatrix oracle.
include(BusrangeDbc)
set(fixtures ${PROJECT_SOURCE_DIR}/tests/fixtures/dbc)

# The real files are generated with double (they are host-only) and --lenient for
# their known defects (docs/can.md); features.dbc is strict.
busrange_generate_dbc(TARGET dbcfx_features DBC ${fixtures}/features.dbc
                      NAMESPACE fx::features PHYS_TYPE double)
set(real_fixtures
  gm_hv:gm_global_a_high_voltage_management gm_pt:gm_global_a_powertrain
  tesla:tesla_can tesla_m3p:tesla_model3_party model3:Model3CAN)
set(fixture_targets dbcfx_features)
foreach(entry ${real_fixtures})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 short)
  list(GET parts 1 file)
  busrange_generate_dbc(TARGET dbcfx_${short} DBC ${fixtures}/${file}.dbc
                        NAMESPACE fx::${short} PHYS_TYPE double LENIENT)
  list(APPEND fixture_targets dbcfx_${short})
endforeach()

add_executable(test_dbcgen test_features.cpp test_round_trip.cpp test_node_dispatch.cpp)
target_link_libraries(test_dbcgen PRIVATE busrange_dbc_bus ${fixture_targets} busrange_host_warnings
                      GTest::gtest_main)
gtest_discover_tests(test_dbcgen)

# Oracle: the generated decode against canmatrix on random payloads of every fixture.
add_executable(dbc_oracle_dump oracle_dump.cpp)
target_link_libraries(dbc_oracle_dump PRIVATE busrange_dbc_bus ${fixture_targets}
                      busrange_host_warnings)
if(BUSRANGE_ORACLE_PYTHON)
  add_test(NAME dbc_oracle_canmatrix
           COMMAND ${BUSRANGE_ORACLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle_canmatrix.py
                   $<TARGET_FILE:dbc_oracle_dump> ${fixtures} ${PROJECT_SOURCE_DIR}/dbc)
endif()

# Malformed DBC files: exit status 1 and file:line on stderr; odd but valid ones generate code
# that compiles. Every input the mutation fuzz below broke the generator with is a case here.
add_test(NAME dbcgen_malformed
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_malformed.py
                 ${PROJECT_SOURCE_DIR}/tools/dbcgen/dbcgen.py ${CMAKE_CXX_COMPILER})

# Mutation fuzz of dbcgen over the real DBC files for 25 s, seed 1: a file:line error or code
# that compiles, never a traceback or a hang. Python, so it needs no sanitizer build: it runs
# once, in the fuzz stage of tools/run-tests.sh (ctest --preset fuzz, label fuzz), not again
# in host-release and host-asan. By hand: fuzz_mutation.py --help.
if(BUSRANGE_FUZZ)
  add_test(NAME dbcgen_mutation_fuzz
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_mutation.py
                   --dbcgen ${PROJECT_SOURCE_DIR}/tools/dbcgen/dbcgen.py
                   --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/mutation_fuzz
                   --seconds 25 --seed 1 --cxx ${CMAKE_CXX_COMPILER}
                   ${fixtures}/features.dbc ${fixtures}/gm_global_a_high_voltage_management.dbc
                   ${fixtures}/gm_global_a_powertrain.dbc ${fixtures}/tesla_can.dbc
                   ${fixtures}/tesla_model3_party.dbc ${fixtures}/Model3CAN.dbc
                   ${PROJECT_SOURCE_DIR}/dbc/busrange.dbc)
  set_tests_properties(dbcgen_mutation_fuzz PROPERTIES LABELS fuzz TIMEOUT 120)
endif()

# The generated code of features.dbc against its checked-in snapshot (snapshot/): regenerated
# here, any difference fails with the diff; the snapshot is never written by the test. After an
# intended generator change: python3 tools/dbcgen/snapshot.py update, review, commit.
add_test(NAME dbcgen_snapshot
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/dbcgen/snapshot.py check
                 ${CMAKE_CURRENT_BINARY_DIR}/snapshot_work)

# One message, one handler: a handler without on_VehicleSpeed must not compile. The object is
# not part of the build; the test builds it and passes when the compiler names the member.
add_library(dbcgen_missing_handler OBJECT EXCLUDE_FROM_ALL missing_handler.cpp)
target_link_libraries(dbcgen_missing_handler PRIVATE busrange_dbc_bus)
add_test(NAME dbcgen_missing_handler_does_not_compile
         COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --config $<CONFIG>
                 --target dbcgen_missing_handler)
set_tests_properties(dbcgen_missing_handler_does_not_compile PROPERTIES
                     PASS_REGULAR_EXPRESSION "no member named [^ ]*on_VehicleSpeed")
