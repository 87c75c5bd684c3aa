add_executable(test_app test_ecu_app.cpp)
target_link_libraries(test_app PRIVATE busrange_app busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_app)

# No heap after initialisation, app level: operator new and malloc are interposed and counted.
add_executable(test_app_no_heap test_app_no_heap.cpp ${PROJECT_SOURCE_DIR}/tests/common/allocation_counter.cpp)
target_link_libraries(test_app_no_heap PRIVATE busrange_app busrange_hal_host GTest::gtest)
target_include_directories(test_app_no_heap PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_app_no_heap PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(test_app_no_heap)
