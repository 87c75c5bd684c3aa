# The virtual bus (host only): plant, sensors and scenarios in one library, busrange_vbus,
# which tools/busrange links when it exists.
find_package(tomlplusplus 3 REQUIRED)
file(GLOB BUSRANGE_VBUS_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  ${PROJECT_SOURCE_DIR}/sim/sensors/*.cpp
  ${PROJECT_SOURCE_DIR}/sim/scenarios/*.cpp)
add_library(busrange_vbus STATIC ${BUSRANGE_VBUS_SOURCES})
target_include_directories(busrange_vbus PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(busrange_vbus
  PUBLIC busrange_firmware busrange_sim_cycles busrange_sim_config busrange_sim_simulate
  PRIVATE tomlplusplus::tomlplusplus busrange_host_warnings)
foreach(lib busrange_hal_host busrange_dbc_bus)
  if(TARGET ${lib})
    target_link_libraries(busrange_vbus PUBLIC ${lib})
  endif()
endforeach()
