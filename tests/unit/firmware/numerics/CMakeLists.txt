add_executable(test_numerics test_lookup_table.cpp test_coulomb_counter.cpp test_sample_window.cpp test_scalar.cpp test_rescale.cpp
                             test_fixed.cpp test_fixed_coulomb_counter.cpp test_count_scale.cpp)
target_link_libraries(test_numerics PRIVATE busrange_firmware GTest::gtest_main)
gtest_discover_tests(test_numerics)
