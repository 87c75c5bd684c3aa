# busrange: on-board range estimator for battery-electric transit buses.
cmake_minimum_required(VERSION 3.25)
project(busrange VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# The ECU build (cross-compiled, see cmake/arm-none-eabi-m4f.cmake) builds only the
# core: firmware/ and the target-independent parts of hal/. Everything else is host.
if(CMAKE_CROSSCOMPILING)
  set(BUSRANGE_HOST OFF)
else()
  set(BUSRANGE_HOST ON)
endif()
option(BUSRANGE_BUILD_TESTS "Build the unit tests" ${BUSRANGE_HOST})
option(BUSRANGE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${BUSRANGE_HOST})
option(BUSRANGE_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(BusrangeWarnings)

# Bit-exactness between host and ECU needs every float operation as written.
add_compile_options(-ffp-contract=off)

add_subdirectory(firmware)
add_subdirectory(dbc)
add_subdirectory(hal)
if(BUSRANGE_HOST)
  add_subdirectory(sim)
  add_subdirectory(tools)
endif()
if(BUSRANGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(CMAKE_CROSSCOMPILING)
  add_subdirectory(tests/system/ecu)  # test images that run under QEMU
endif()
