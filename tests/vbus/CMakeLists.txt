file(GLOB BUSRANGE_VBUS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_vbus ${BUSRANGE_VBUS_TEST_SOURCES})
target_link_libraries(test_vbus PRIVATE busrange_vbus busrange_host_warnings GTest::gtest_main)
target_compile_definitions(test_vbus PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(test_vbus)

# The committed demo logs regenerate byte for byte.
if(TARGET busrange)
  add_test(NAME vbus_demo_logs COMMAND sh ${PROJECT_SOURCE_DIR}/tools/make-demo-logs.sh $<TARGET_FILE:busrange> --check)
endif()
