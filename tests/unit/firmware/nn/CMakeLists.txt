# The network's kernels (firmware/nn): hand-computed cases, and the generated header of a
# network busrange-train trains at build time on the synthetic regen map (a few tenths of a
# second) against the trainer's double network and the weights file of the same run.
set(BUSRANGE_NN_TEST_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated/nn)
add_custom_command(
  OUTPUT ${BUSRANGE_NN_TEST_GEN}/regen_synthetic.hpp ${BUSRANGE_NN_TEST_GEN}/regen_synthetic.brnn
         ${BUSRANGE_NN_TEST_GEN}/regen_synthetic_reference.csv
  COMMAND ${CMAKE_COMMAND} -E make_directory ${BUSRANGE_NN_TEST_GEN}
  COMMAND busrange-train --synthetic 3000 --quiet --name regen_synthetic
          --header ${BUSRANGE_NN_TEST_GEN}/regen_synthetic.hpp
          --weights ${BUSRANGE_NN_TEST_GEN}/regen_synthetic.brnn
          --reference ${BUSRANGE_NN_TEST_GEN}/regen_synthetic_reference.csv
  DEPENDS busrange-train
  COMMENT "busrange-train: the synthetic regen network of the nn tests")

# The generated header compiled with the core's flags and warnings, as the ECU would.
add_library(busrange_test_nn_generated STATIC generated_network.cpp ${BUSRANGE_NN_TEST_GEN}/regen_synthetic.hpp)
target_include_directories(busrange_test_nn_generated PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(busrange_test_nn_generated PUBLIC busrange_nn PRIVATE busrange_core_flags)

add_executable(test_nn test_mlp.cpp test_quantized.cpp test_generated.cpp test_bundled_regen.cpp test_fixed_quantized.cpp)
target_compile_definitions(test_nn PRIVATE BUSRANGE_NN_TEST_DIR="${BUSRANGE_NN_TEST_GEN}"
                                           BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(test_nn PRIVATE busrange_test_nn_generated busrange_nn_file GTest::gtest_main)
gtest_discover_tests(test_nn)
