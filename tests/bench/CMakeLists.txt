# Google Benchmark programs. Run them from a release build:
#   build/host-release/tests/bench/bench_model
if(NOT BUSRANGE_BUILD_BENCHMARKS)
  return()
endif()
add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE busrange_sim_simulate benchmark::benchmark busrange_host_warnings)
target_compile_definitions(bench_model PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# A smoke run so a broken benchmark fails CI; the numbers come from a manual run.
add_test(NAME bench_model_smoke COMMAND bench_model --benchmark_min_time=0.01)
set_tests_properties(bench_model_smoke PROPERTIES LABELS bench)

# Log read + decode (issue 3); tools/bench-log-decode.sh compares it with python-can + canmatrix.
add_executable(bench_log_decode bench_log_decode.cpp ${PROJECT_SOURCE_DIR}/tools/busrange/log_synth.cpp)
target_link_libraries(bench_log_decode PRIVATE busrange_hal_host busrange_dbc_bus benchmark::benchmark
                                               busrange_host_warnings)
target_include_directories(bench_log_decode PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_log_decode PRIVATE BUSRANGE_BENCH_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_test(NAME bench_log_decode_smoke COMMAND bench_log_decode --benchmark_min_time=0.01 --frames=5000)
set_tests_properties(bench_log_decode_smoke PROPERTIES LABELS bench)
