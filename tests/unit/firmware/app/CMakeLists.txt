add_executable(test_app test_ecu_app.cpp)
target_link_libraries(test_app PRIVATE busrange_app busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_app)

# No heap after initialisation, app level: operator new and malloc are interposed and counted.
add_executable(test_app_no_heap test_app_no_heap.cpp)
target_link_libraries(test_app_no_heap PRIVATE busrange_app busrange_hal_host busrange_test_allocation_counter GTest::gtest)
target_compile_definitions(test_app_no_heap PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(test_app_no_heap)

# The Est_* frames of firmware/app/outputs.hpp, byte by byte, and their schedule; no bus.
add_executable(test_outputs test_outputs.cpp)
target_link_libraries(test_outputs PRIVATE busrange_app busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_outputs)

# A failing NV storage: the key-off save is counted, not dropped.
add_executable(test_app_nv_errors test_app_nv_errors.cpp)
target_link_libraries(test_app_nv_errors PRIVATE busrange_app busrange_host_warnings GTest::gtest_main)
gtest_discover_tests(test_app_nv_errors)

# The functions the DBC's message comments name (Handler: on_<Message>, Made by: make_est_*)
# exist in the files they name.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME dbc_comments_name_real_functions
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/dbc_names_test.py ${PROJECT_SOURCE_DIR})
