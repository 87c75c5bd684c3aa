# Tests of the DBC generator (tools/dbcgen) and the bus database (dbc/busrange.dbc).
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

add_executable(test_dbc test_bus_dbc.cpp test_features.cpp test_round_trip.cpp)
target_link_libraries(test_dbc PRIVATE busrange_dbc_bus ${fixture_targets} busrange_host_warnings
                      GTest::gtest_main)
gtest_discover_tests(test_dbc)

# Oracle: the generated decode against canmatrix on random payloads of every fixture.
add_executable(dbc_oracle_dump oracle_dump.cpp)
target_link_libraries(dbc_oracle_dump PRIVATE busrange_dbc_bus ${fixture_targets}
                      busrange_host_warnings)
if(BUSRANGE_ORACLE_PYTHON)
  add_test(NAME dbc_oracle_canmatrix
           COMMAND ${BUSRANGE_ORACLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle_canmatrix.py
                   $<TARGET_FILE:dbc_oracle_dump> ${fixtures} ${PROJECT_SOURCE_DIR}/dbc)
endif()

# Malformed DBC files: exit status 1 and file:line on stderr.
add_test(NAME dbcgen_malformed
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_malformed.py
                 ${PROJECT_SOURCE_DIR}/tools/dbcgen/dbcgen.py)
