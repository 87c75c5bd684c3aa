add_executable(test_app test_ecu_app.cpp)
target_link_libraries(test_app PRIVATE busrange_app busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_app)
