# One file per concern of firmware/estimator/ (test_<file>.cpp tests <file>.hpp), and the
# estimator as a whole (test_estimator, test_faults, test_power_cycle).
add_executable(test_estimator test_estimator.cpp test_faults.cpp test_power_cycle.cpp test_energy_window.cpp
               test_range_predictor.cpp test_soc_tracker.cpp test_capacity_learner.cpp test_thermal_observer.cpp test_heater_learner.cpp
               test_speed_tracker.cpp test_service_memory.cpp test_route_predictor.cpp test_layover_ocv.cpp
               test_resistance_learner.cpp test_route_image.cpp test_charge_limit_learner.cpp test_fixed_estimator.cpp)
target_link_libraries(test_estimator PRIVATE busrange_firmware busrange_hal busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_estimator)

# No heap after initialisation: allocations counted by tests/support/allocation_counter.
add_executable(test_estimator_no_heap test_no_heap.cpp)
target_link_libraries(test_estimator_no_heap PRIVATE busrange_firmware busrange_test_allocation_counter GTest::gtest)
gtest_discover_tests(test_estimator_no_heap)
