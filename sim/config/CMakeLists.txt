# Vehicle parameter files and estimator configuration files (host only): TOML <->
# busrange::VehicleParams and busrange::estimator::EstimatorConfig.
find_package(tomlplusplus 3 REQUIRED)  # libtomlplusplus-dev ships a CMake config
add_library(busrange_sim_config STATIC vehicle_toml.cpp estimator_config_toml.cpp route_table_toml.cpp)
# Include paths only: the core's -fno-exceptions flags must not reach host tools.
target_include_directories(busrange_sim_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(busrange_sim_config PRIVATE tomlplusplus::tomlplusplus busrange_host_warnings)
