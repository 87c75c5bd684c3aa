# Drive-cycle loading (host only): FASTSim and ADVISOR-derived CSV files.
add_library(busrange_sim_cycles STATIC drive_cycle.cpp route_profile.cpp)
# Include paths only: the core's -fno-exceptions flags must not reach host tools.
target_include_directories(busrange_sim_cycles PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(busrange_sim_cycles PRIVATE busrange_host_warnings)
