# Forward simulation of a drive cycle through the bus model (busrange simulate).
add_library(busrange_sim_simulate STATIC simulator.cpp)
target_include_directories(busrange_sim_simulate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(busrange_sim_simulate PUBLIC busrange_firmware busrange_sim_cycles PRIVATE busrange_host_warnings)
