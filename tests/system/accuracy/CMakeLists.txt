# Accuracy of the firmware against the virtual bus's truth (issue 5): range runs streamed
# from the plant into the app, and the bundled demo logs replayed. Host only (needs the
# virtual bus). Label: accuracy (long).
add_library(busrange_accuracy STATIC accuracy_harness.cpp)
target_include_directories(busrange_accuracy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(busrange_accuracy PUBLIC busrange_vbus_scenarios busrange_app busrange_hal_host busrange_sim_config
                      PRIVATE busrange_host_warnings)
target_compile_definitions(busrange_accuracy PUBLIC BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                                  BUSRANGE_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")

add_executable(accuracy_report accuracy_report.cpp)
target_link_libraries(accuracy_report PRIVATE busrange_accuracy busrange_host_warnings)

# One source, two executables: the range runs (long: label accuracy) and the logs.
add_executable(test_accuracy_range test_accuracy.cpp)
target_link_libraries(test_accuracy_range PRIVATE busrange_accuracy busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_accuracy_range TEST_FILTER "VirtualBus/*:PlantVariants/*" PROPERTIES LABELS accuracy TIMEOUT 1200)

add_executable(test_accuracy_logs test_accuracy.cpp)
target_link_libraries(test_accuracy_logs PRIVATE busrange_accuracy busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_accuracy_logs TEST_FILTER "Bundled/*")
