# Host simulation: drive cycles, vehicle files, the virtual bus. Host-only.
find_package(PkgConfig REQUIRED)
file(GLOB BUSRANGE_SIM_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${BUSRANGE_SIM_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
