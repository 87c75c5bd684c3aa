add_executable(test_app test_ecu_app.cpp)
target_link_libraries(test_app PRIVATE busrange_app busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_app)

# No heap after initialisation, app level: operator new and malloc are interposed and counted.
add_executable(test_app_no_heap test_app_no_heap.cpp)
target_link_libraries(test_app_no_heap PRIVATE busrange_app busrange_hal_host busrange_test_allocation_counter GTest::gtest)
target_compile_definitions(test_app_no_heap PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(test_app_no_heap)

# The Est_* frames of firmware/app/outputs.hpp, byte by byte, and their schedule; no bus.
add_executable(test_outputs test_outputs.cpp)
target_link_libraries(test_outputs PRIVATE busrange_app busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_outputs)

# A failing NV storage: the key-off save is counted, not dropped.
add_executable(test_app_nv_errors test_app_nv_errors.cpp)
target_link_libraries(test_app_nv_errors PRIVATE busrange_app busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_app_nv_errors)

# The functions the DBC's message comments name (Handler: on_<Message>, Made by: make_est_*)
# exist in the files they name.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME dbc_comments_name_real_functions
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/dbc_names_test.py ${PROJECT_SOURCE_DIR})

# The ECU's generated constant table against the host loaders on the same files: the build's,
# and a second one from fixtures that differ from every default (a generator that ignored its
# files would pass the first: the default files state the defaults).
set(fixture_vehicle ${PROJECT_SOURCE_DIR}/tests/fixtures/vehicles/pack_85pct_r150.toml)
set(fixture_config ${PROJECT_SOURCE_DIR}/tests/fixtures/config/every_group.toml)
set(fixture_header ${CMAKE_CURRENT_BINARY_DIR}/generated/config/ecu_config_fixture.hpp)
add_custom_command(
  OUTPUT ${fixture_header}
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/configgen/configgen.py --vehicle ${fixture_vehicle}
          --config ${fixture_config} --out ${fixture_header} --namespace busrange::generated::fixture
  DEPENDS ${fixture_vehicle} ${fixture_config} ${PROJECT_SOURCE_DIR}/tools/configgen/configgen.py
  COMMENT "configgen: the test fixture's table"
  VERBATIM)
add_executable(test_ecu_config_table test_ecu_config_table.cpp ${fixture_header})
target_include_directories(test_ecu_config_table PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(test_ecu_config_table PRIVATE busrange_app busrange_sim_config busrange_hal
                      busrange_host_warnings GTest::gtest_main)
target_compile_definitions(test_ecu_config_table PRIVATE BUSRANGE_ECU_VEHICLE="${BUSRANGE_ECU_VEHICLE}"
                                                         BUSRANGE_ECU_CONFIG="${BUSRANGE_ECU_CONFIG}"
                                                         BUSRANGE_FIXTURE_VEHICLE="${fixture_vehicle}"
                                                         BUSRANGE_FIXTURE_CONFIG="${fixture_config}")
gtest_discover_tests(test_ecu_config_table)
