# The network trainer and exporter (tools/train): the training CSV, backward pass, determinism, learning,
# quantisation, weights file and loader, thesis-size parity.
add_executable(test_train test_network.cpp test_trainer.cpp test_export.cpp test_regen_table_fit.cpp
  test_dataset.cpp)
target_link_libraries(test_train PRIVATE busrange_train GTest::gtest_main busrange_host_warnings)
gtest_discover_tests(test_train)

# Retraining the bundled regen network (tools/train-regen.sh: dyno and drive logs of the
# virtual bus, extract, train) reproduces the committed weights bit for bit. Label train:
# about 30 s in Release; not run under the sanitizers (Debug would take minutes).
add_test(NAME regen_weights_reproduce COMMAND sh ${PROJECT_SOURCE_DIR}/tools/train-regen.sh ${CMAKE_BINARY_DIR} --check)
set_tests_properties(regen_weights_reproduce PROPERTIES LABELS train TIMEOUT 900)
