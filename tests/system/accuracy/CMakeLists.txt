# Accuracy of the firmware against the virtual bus's truth (issue 5): range runs streamed
# from the plant into the app, and the bundled demo logs replayed. Host only (needs the
# virtual bus). Label: accuracy (long).
add_library(busrange_accuracy STATIC accuracy_harness.cpp plant_draw.cpp service_harness.cpp)
target_include_directories(busrange_accuracy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(busrange_accuracy PUBLIC busrange_vbus_scenarios busrange_app busrange_hal_host busrange_sim_config
                      PRIVATE busrange_host_warnings)
target_compile_definitions(busrange_accuracy PUBLIC BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                                  BUSRANGE_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")

add_executable(accuracy_report accuracy_report.cpp)
target_link_libraries(accuracy_report PRIVATE busrange_accuracy busrange_host_warnings)

# The fixed range runs (VirtualBus/*, PlantVariants/*) are replaced in CI by the matrix of
# unseen buses below (issue 11); they stay runnable for their figures: accuracy_report, or
# test_accuracy_logs --gtest_filter='VirtualBus/*:PlantVariants/*'. The logs and the heater's
# learning on two cold range runs (HeaterLearning.*, ~20 s) run in CI.
add_executable(test_accuracy_logs test_accuracy.cpp)
target_link_libraries(test_accuracy_logs PRIVATE busrange_accuracy busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_accuracy_logs TEST_FILTER "Bundled/*:HeaterLearning.*")

# The matrix of unseen buses (issue 11): drawn plants, three-day service runs, two threads.
find_package(Threads REQUIRED)
add_executable(matrix_report matrix_report.cpp)
target_link_libraries(matrix_report PRIVATE busrange_accuracy busrange_host_warnings Threads::Threads)
add_test(NAME matrix_seeds_1_20 COMMAND matrix_report --seeds 1-20 --jobs 2 --check)
set_tests_properties(matrix_seeds_1_20 PROPERTIES LABELS accuracy TIMEOUT 1500 PROCESSORS 2)
# The same with the ECU off while the bus charges (no charge counted: the capacity from the
# layovers' partial windows), seeds 1-10 (~1.7 min); 1-20 and 101-120 by the same command with
# --seeds (docs/figures.md).
add_test(NAME matrix_ecu_off_seeds_1_10 COMMAND matrix_report --seeds 1-10 --jobs 2 --ecu-off-while-charging --check)
set_tests_properties(matrix_ecu_off_seeds_1_10 PROPERTIES LABELS accuracy TIMEOUT 900 PROCESSORS 2)

# The soak (issue 16): service days through the firmware app, streamed; the charge counter
# against the exact sum of what the app received, no heap in a tick, peak RSS, no fault the
# input does not justify, SoC and SoH on every day. One day in CI (label soak); the week:
# soak_report --days 7 --check (docs/figures.md, The soak).
add_executable(soak_report soak_report.cpp)
target_link_libraries(soak_report PRIVATE busrange_accuracy busrange_test_allocation_counter busrange_host_warnings)
add_test(NAME soak_one_day COMMAND soak_report --days 1 --check)
set_tests_properties(soak_one_day PROPERTIES LABELS soak TIMEOUT 600)

# The bus model in fixed point against double (issue 13): both demo logs and a range run,
# SoC within 0.05 pp, battery current within 1 A RMS, no saturation (docs/figures.md).
add_executable(fixed_model_report fixed_model_report.cpp)
target_link_libraries(fixed_model_report PRIVATE busrange_firmware busrange_nn busrange_sim_cycles busrange_host_warnings)
target_compile_definitions(fixed_model_report PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_test(NAME fixed_model_accuracy COMMAND fixed_model_report --check)
set_tests_properties(fixed_model_accuracy PROPERTIES LABELS accuracy TIMEOUT 300)

# The whole estimator in fixed point against double (issue 13): both demo logs and a range
# run through the app's EstimatorTap; SoC within 0.05 pp, the model's current within 1 A RMS,
# the range within 0.5 % of the total, no saturation (docs/figures.md).
add_executable(fixed_estimator_report fixed_estimator_report.cpp)
target_link_libraries(fixed_estimator_report PRIVATE busrange_accuracy busrange_nn busrange_host_warnings)
target_compile_definitions(fixed_estimator_report PRIVATE
                           BUSRANGE_DEMO_ROUTE="${PROJECT_SOURCE_DIR}/tests/system/ecu/demo_route.csv")
add_test(NAME fixed_estimator_accuracy COMMAND fixed_estimator_report --check)
set_tests_properties(fixed_estimator_accuracy PROPERTIES LABELS accuracy TIMEOUT 900)
