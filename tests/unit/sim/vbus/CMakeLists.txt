# The virtual bus: the plant against its physics, the sensors against their statistics,
# the service scenario (vbus_test_util.hpp is shared by all), and the committed demo logs.
add_executable(test_vbus plant/test_plant.cpp sensors/test_sensors.cpp scenarios/test_service.cpp)
target_link_libraries(test_vbus PRIVATE busrange_vbus_scenarios busrange_sim_simulate busrange_host_warnings GTest::gtest_main)
target_compile_definitions(test_vbus PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(test_vbus)

# The committed demo logs regenerate byte for byte.
add_test(NAME vbus_demo_logs COMMAND sh ${PROJECT_SOURCE_DIR}/tools/make-demo-logs.sh $<TARGET_FILE:busrange> --check)
