# busrange-ecu: the firmware's 10 ms task on Linux (SocketCAN in real time, or a candump
# log replayed in virtual time). Host-only main around the core library busrange_app.
find_package(CLI11 REQUIRED)
add_executable(busrange-ecu main.cpp)
# --vehicle and --config files: busrange_sim_config (the host loaders).
# --weights: busrange_nn_file (the weights-file loader and HostRegen).
target_link_libraries(busrange-ecu PRIVATE busrange_app busrange_hal_host busrange_sim_config busrange_nn_file
                      CLI11::CLI11 busrange_host_warnings)
