# The 10 ms task (app::EcuApp): core code that also builds for the ECU. It is its own
# library because it needs the generated DBC code and the HAL interfaces, which the model
# and the estimator do not. outputs.cpp: one pure function per Est_* message.
add_library(busrange_app STATIC
  ecu_app.cpp
  outputs.cpp)
target_link_libraries(busrange_app PUBLIC busrange_firmware busrange_dbc_bus busrange_hal busrange_ecu_config
                      PRIVATE busrange_core_flags)

# The ECU's vehicle and estimator settings: the ECU has no files, so the build writes the two
# files busrange-ecu loads at run time (--vehicle, --config) into a constexpr table,
# generated/config/ecu_config.hpp (tools/configgen, docs/config.md). EcuApp(bus, nv) uses it.
find_package(Python3 REQUIRED COMPONENTS Interpreter)  # 3.11 or later: tomllib
set(BUSRANGE_ECU_VEHICLE ${PROJECT_SOURCE_DIR}/data/vehicles/xcelsior_charge_ng40.toml CACHE FILEPATH
    "the vehicle file of the ECU's constant table")
set(BUSRANGE_ECU_CONFIG ${PROJECT_SOURCE_DIR}/data/config/estimator_default.toml CACHE FILEPATH
    "the estimator configuration file of the ECU's constant table")
set(ecu_config_header ${PROJECT_BINARY_DIR}/generated/config/ecu_config.hpp)
add_custom_command(
  OUTPUT ${ecu_config_header}
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/configgen/configgen.py --vehicle ${BUSRANGE_ECU_VEHICLE}
          --config ${BUSRANGE_ECU_CONFIG} --out ${ecu_config_header}
  DEPENDS ${BUSRANGE_ECU_VEHICLE} ${BUSRANGE_ECU_CONFIG} ${PROJECT_SOURCE_DIR}/tools/configgen/configgen.py
  COMMENT "configgen: the ECU's constant table"
  VERBATIM)
add_custom_target(busrange_ecu_config_header DEPENDS ${ecu_config_header})
add_library(busrange_ecu_config INTERFACE)
target_include_directories(busrange_ecu_config INTERFACE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(busrange_ecu_config INTERFACE busrange_common)
add_dependencies(busrange_ecu_config busrange_ecu_config_header)
