# libFuzzer targets (clang only): cmake --preset fuzz && cmake --build --preset fuzz
#   && ctest --preset fuzz. Each ctest runs its fuzzer for a fixed time from the seeds.
if(NOT BUSRANGE_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BUSRANGE_FUZZ needs clang (libFuzzer): use the fuzz preset")
endif()
set(BUSRANGE_FUZZ_SECONDS 20 CACHE STRING "How long each fuzz test runs")

function(busrange_fuzz_target name seeds)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
  file(MAKE_DIRECTORY ${corpus})
  # New inputs go to the first (build) folder; the committed seeds are only read.
  add_test(NAME ${name} COMMAND ${name} -max_total_time=${BUSRANGE_FUZZ_SECONDS} -seed=1
           -print_final_stats=1 ${corpus} ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${seeds})
  set_tests_properties(${name} PROPERTIES LABELS fuzz)
endfunction()

busrange_fuzz_target(fuzz_candump_line candump busrange_hal_host)
busrange_fuzz_target(fuzz_dbc_dispatch dispatch busrange_dbc_bus)
