# The bus database (dbc/busrange.dbc) through its generated code: ids, layouts, ranges.
add_executable(test_dbc test_bus_dbc.cpp test_fixed_decode.cpp)
target_link_libraries(test_dbc PRIVATE busrange_dbc_bus busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_dbc)
