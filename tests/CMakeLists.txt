# Tests. The layout mirrors the source tree, so a unit's test is found from its path:
#   firmware/numerics/coulomb_counter.hpp -> tests/unit/firmware/numerics/test_coulomb_counter.cpp
# System tests (several parts together) are in system/{replay,accuracy,ecu,hil}; benchmarks
# in bench/, libFuzzer targets in fuzz/, the programs on hostile inputs in bad_input/, shared
# test code in support/, input files in fixtures/.
find_package(GTest REQUIRED)
include(GoogleTest)
if(BUSRANGE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The Debian python3 (with python3-can and python3-canmatrix) is the test oracle.
find_program(BUSRANGE_ORACLE_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

# Every test target gets the host warnings (an ignored Status is an error).
link_libraries(busrange_host_warnings)

# No heap after initialisation: tests that count allocations link this.
add_library(busrange_test_allocation_counter STATIC support/allocation_counter.cpp)
target_include_directories(busrange_test_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(busrange_test_allocation_counter PRIVATE busrange_host_warnings)

add_subdirectory(unit)
add_subdirectory(system)
add_subdirectory(bench)
add_subdirectory(fuzz)
add_subdirectory(bad_input)  # hostile inputs to the programs: exit codes and messages
