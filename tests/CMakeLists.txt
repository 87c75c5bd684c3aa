# Tests: one folder per part; each folder's CMakeLists.txt adds its own tests.
find_package(GTest REQUIRED)
include(GoogleTest)
if(BUSRANGE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The Debian python3 (with python3-can and python3-canmatrix) is the test oracle.
find_program(BUSRANGE_ORACLE_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

file(GLOB BUSRANGE_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${BUSRANGE_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
