# The busrange command line. Each subcommand lives in its own cmd_*.cpp and registers
# itself (see command.hpp), so parts of the project add commands without touching main.
find_package(CLI11 REQUIRED)
file(GLOB BUSRANGE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(busrange ${BUSRANGE_CLI_SOURCES})
target_link_libraries(busrange PRIVATE CLI11::CLI11 busrange_host_warnings)
# Libraries the subcommands use; each part adds itself when it exists.
foreach(lib busrange_sim_cycles busrange_sim_simulate busrange_sim_config busrange_hal_host busrange_dbc_bus busrange_vbus)
  if(TARGET ${lib})
    target_link_libraries(busrange PRIVATE ${lib})
  endif()
endforeach()
