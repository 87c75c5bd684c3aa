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
