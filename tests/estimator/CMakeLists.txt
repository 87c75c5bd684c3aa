add_executable(test_estimator test_estimator.cpp test_faults.cpp test_power_cycle.cpp)
target_link_libraries(test_estimator PRIVATE busrange_firmware busrange_hal busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_estimator)

# No heap after initialisation: allocations counted by tests/common/allocation_counter.
add_executable(test_estimator_no_heap test_no_heap.cpp ${PROJECT_SOURCE_DIR}/tests/common/allocation_counter.cpp)
target_link_libraries(test_estimator_no_heap PRIVATE busrange_firmware GTest::gtest)
target_include_directories(test_estimator_no_heap PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(test_estimator_no_heap)

if(BUSRANGE_BUILD_BENCHMARKS)
  add_executable(bench_estimator bench_estimator.cpp)
  target_link_libraries(bench_estimator PRIVATE busrange_firmware benchmark::benchmark)
endif()
