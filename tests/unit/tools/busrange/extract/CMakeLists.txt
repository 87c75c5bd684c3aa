# busrange extract (tools/busrange/extract): hand-made logs worked out by hand, the bundled
# dyno log end to end, theta against a BusModel step, the CSV through the trainer's reader.
add_executable(test_regen_extract test_regen_extract.cpp)
target_link_libraries(test_regen_extract PRIVATE busrange_cli_extract busrange_train GTest::gtest_main
                      busrange_host_warnings)
target_compile_definitions(test_regen_extract PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(test_regen_extract)
