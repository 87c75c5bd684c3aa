# The network trainer and exporter (tools/train): backward pass, determinism, learning,
# quantisation, weights file and loader, thesis-size parity.
add_executable(test_train test_network.cpp test_trainer.cpp test_export.cpp test_regen_table_fit.cpp)
target_link_libraries(test_train PRIVATE busrange_train GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_train)
