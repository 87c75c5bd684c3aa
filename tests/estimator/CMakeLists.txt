add_executable(test_estimator test_estimator.cpp test_faults.cpp test_power_cycle.cpp)
target_link_libraries(test_estimator PRIVATE busrange_firmware busrange_hal busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_estimator)

# No heap after initialisation: operator new and malloc are interposed and counted.
# Not under AddressSanitizer, whose allocator the replacement malloc would bypass (the
# release run covers it; tests/app counts through the sanitizer's hooks instead).
if(NOT CMAKE_CXX_FLAGS MATCHES "sanitize=address")
  add_executable(test_estimator_no_heap test_no_heap.cpp)
  target_link_libraries(test_estimator_no_heap PRIVATE busrange_firmware GTest::gtest)
  gtest_discover_tests(test_estimator_no_heap)
endif()

if(BUSRANGE_BUILD_BENCHMARKS)
  add_executable(bench_estimator bench_estimator.cpp)
  target_link_libraries(bench_estimator PRIVATE busrange_firmware benchmark::benchmark)
endif()
