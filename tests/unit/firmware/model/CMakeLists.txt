add_executable(test_model test_road_load.cpp test_driveline_machine.cpp test_battery.cpp test_bus_model.cpp
                          test_regen_block.cpp test_fixed_units.cpp)
target_link_libraries(test_model PRIVATE busrange_firmware GTest::gtest_main)
gtest_discover_tests(test_model)
