# The virtual bus: a plant richer than the firmware's model (plant/), the Table 3 sensors
# that put it on the CAN bus (sensors/), and the scenarios that drive both and write
# candump logs with truth (scenarios/). One library each.
find_package(tomlplusplus 3 REQUIRED)

# The plant. Its parameter files also carry each sensor's error settings, so it uses the
# plain-data sensors/sensor_params.hpp (header only, no link dependency).
add_library(busrange_vbus_plant STATIC
  plant/curve.cpp
  plant/motor_map.cpp
  plant/plant_params.cpp
  plant/plant_toml.cpp
  plant/virtual_bus.cpp)
target_include_directories(busrange_vbus_plant PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(busrange_vbus_plant PUBLIC busrange_firmware busrange_sim_config
                      PRIVATE tomlplusplus::tomlplusplus busrange_host_warnings)

# The sensors: plant state -> CAN frames at their DBC rates, with errors and impairments.
add_library(busrange_vbus_sensors STATIC sensors/sensor_bus.cpp)
target_link_libraries(busrange_vbus_sensors PUBLIC busrange_vbus_plant busrange_dbc_bus busrange_hal
                      PRIVATE busrange_host_warnings)

# The scenarios: dyno, drive, range, charge and service runs, written as candump logs and truth CSV.
add_library(busrange_vbus_scenarios STATIC
  scenarios/mission.cpp
  scenarios/recorder.cpp
  scenarios/scenarios.cpp
  scenarios/service.cpp)
target_link_libraries(busrange_vbus_scenarios PUBLIC busrange_vbus_sensors busrange_sim_cycles busrange_hal_host
                      PRIVATE busrange_host_warnings)
