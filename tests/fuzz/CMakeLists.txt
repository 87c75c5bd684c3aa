# libFuzzer targets (clang only): cmake --preset fuzz && cmake --build --preset fuzz
#   && ctest --preset fuzz. Each ctest runs its fuzzer for a fixed time from the seeds.
if(NOT BUSRANGE_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BUSRANGE_FUZZ needs clang (libFuzzer): use the fuzz preset")
endif()
# Nine targets of 12 s and the DBC generator's mutation run (about 25 s): about 2 1/2 minutes in CI.
set(BUSRANGE_FUZZ_SECONDS 12 CACHE STRING "How long each fuzz test runs")

# busrange_fuzz_target(NAME SEEDS LIBS... [ARGS libFuzzer flags...])
function(busrange_fuzz_target name seeds)
  cmake_parse_arguments(PARSE_ARGV 2 fuzz "" "" "ARGS")
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${fuzz_UNPARSED_ARGUMENTS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
  file(MAKE_DIRECTORY ${corpus})
  # New inputs go to the first (build) folder; the committed seeds are only read.
  add_test(NAME ${name} COMMAND ${name} -max_total_time=${BUSRANGE_FUZZ_SECONDS} -seed=1
           -print_final_stats=1 ${fuzz_ARGS} ${corpus} ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${seeds})
  set_tests_properties(${name} PROPERTIES LABELS fuzz)
endfunction()

busrange_fuzz_target(fuzz_candump_line candump busrange_hal_host)
busrange_fuzz_target(fuzz_dbc_dispatch dispatch busrange_dbc_bus)
# Issue 15: the estimator-config TOML loader, the drive-cycle CSV reader, the NV store's
# power-up and record decoder, the firmware's task over arbitrary candump text.
busrange_fuzz_target(fuzz_config_toml config busrange_sim_config busrange_firmware ARGS -max_len=8192)
busrange_fuzz_target(fuzz_drive_cycle cycle busrange_sim_cycles ARGS -max_len=4096)
busrange_fuzz_target(fuzz_nv_record nv busrange_firmware busrange_hal ARGS -max_len=1200)
# The ECU's route image reader, in pieces of any size (a full image of 128 points is 1,548 B).
busrange_fuzz_target(fuzz_route_image route_image busrange_firmware ARGS -max_len=1600)
# A replay input: a few KB of log lines, at most 30 s of log time run (3,000 ticks).
busrange_fuzz_target(fuzz_replay replay busrange_app busrange_hal_host ARGS -max_len=4096 -timeout=20)
# The vehicle and plant TOML loaders (sim/config/vehicle_toml, sim/vbus/plant/plant_toml); a
# plant file's `vehicle = "..."` is read relative to data/plant, as the bundled plants' are.
busrange_fuzz_target(fuzz_vehicle_toml vehicle busrange_sim_config busrange_firmware ARGS -max_len=8192)
busrange_fuzz_target(fuzz_plant_toml plant busrange_vbus_plant ARGS -max_len=8192)
target_compile_definitions(fuzz_plant_toml PRIVATE BUSRANGE_FUZZ_PLANT_DIR="${PROJECT_SOURCE_DIR}/data/plant")
