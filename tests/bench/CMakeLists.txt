# Google Benchmark programs, one per part. Run them from a release build:
#   build/host-release/tests/bench/bench_model
# Each has a smoke run (label bench) so a broken benchmark fails CI; the numbers come from
# a manual run and go to docs/figures.md.
if(NOT BUSRANGE_BUILD_BENCHMARKS)
  return()
endif()

# The bus model: steps per simulated hour, double and float.
add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE busrange_sim_simulate benchmark::benchmark busrange_host_warnings)
target_compile_definitions(bench_model PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_test(NAME bench_model_smoke COMMAND bench_model --benchmark_min_time=0.01)
set_tests_properties(bench_model_smoke PROPERTIES LABELS bench)

# The estimator tick on synthetic inputs.
add_executable(bench_estimator bench_estimator.cpp)
target_link_libraries(bench_estimator PRIVATE busrange_firmware benchmark::benchmark)

# Log read + decode (tools/bench-log-decode.sh compares it with python-can + canmatrix).
add_executable(bench_log_decode bench_log_decode.cpp)
target_link_libraries(bench_log_decode PRIVATE busrange_cli_log benchmark::benchmark busrange_host_warnings)
target_compile_definitions(bench_log_decode PRIVATE BUSRANGE_BENCH_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_test(NAME bench_log_decode_smoke COMMAND bench_log_decode --benchmark_min_time=0.01 --frames=5000)
set_tests_properties(bench_log_decode_smoke PROPERTIES LABELS bench)

# The app tick and a whole-log replay of a 4418 s drive log made at build time.
set(BUSRANGE_BENCH_HOUR_LOG ${CMAKE_CURRENT_BINARY_DIR}/bench_occ_2laps.log.gz)
add_custom_command(OUTPUT ${BUSRANGE_BENCH_HOUR_LOG}
                   COMMAND $<TARGET_FILE:busrange> vbus drive --cycle ${PROJECT_SOURCE_DIR}/data/cycles/advisor/CYC_OCC.csv
                           --laps 2 --mode drive --no-truth --quiet --log ${BUSRANGE_BENCH_HOUR_LOG}
                   DEPENDS busrange COMMENT "busrange vbus drive: the replay benchmark's log (OCC, 2 laps)")
add_custom_target(bench_replay_log DEPENDS ${BUSRANGE_BENCH_HOUR_LOG})
add_executable(bench_replay bench_replay.cpp)
add_dependencies(bench_replay bench_replay_log)
target_link_libraries(bench_replay PRIVATE busrange_app busrange_hal_host benchmark::benchmark busrange_host_warnings)
target_compile_definitions(bench_replay PRIVATE BUSRANGE_BENCH_LOG="${BUSRANGE_BENCH_HOUR_LOG}")
add_test(NAME bench_replay_smoke COMMAND bench_replay --benchmark_min_time=0.01)
set_tests_properties(bench_replay_smoke PROPERTIES LABELS bench)

# The regen network's inference (float, int16, int8) at the compact and the thesis size,
# on networks busrange-train trains at build time (compact: 40 epochs on the synthetic
# map, 0.2 s; thesis: 3 epochs, about 1 s: speed and size do not depend on the fit).
set(BUSRANGE_BENCH_NN ${CMAKE_CURRENT_BINARY_DIR}/generated/nn)
add_custom_command(
  OUTPUT ${BUSRANGE_BENCH_NN}/bench_compact.hpp ${BUSRANGE_BENCH_NN}/bench_thesis.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${BUSRANGE_BENCH_NN}
  COMMAND busrange-train --synthetic 3000 --quiet --name bench_compact --header ${BUSRANGE_BENCH_NN}/bench_compact.hpp
  COMMAND busrange-train --synthetic 800 --thesis --epochs 3 --batch-size 16 --quiet --name bench_thesis
          --header ${BUSRANGE_BENCH_NN}/bench_thesis.hpp
  DEPENDS busrange-train
  COMMENT "busrange-train: the benchmark's compact and thesis-size networks")
add_executable(bench_nn bench_nn.cpp ${BUSRANGE_BENCH_NN}/bench_compact.hpp ${BUSRANGE_BENCH_NN}/bench_thesis.hpp)
target_include_directories(bench_nn PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bench_nn PRIVATE busrange_nn busrange_train benchmark::benchmark busrange_host_warnings)
add_test(NAME bench_nn_smoke COMMAND bench_nn --benchmark_min_time=0.01)
set_tests_properties(bench_nn_smoke PROPERTIES LABELS bench)
