# The 10 ms task: core code (builds for the ECU) that needs the generated DBC code and the
# HAL interfaces, so it is its own library, not part of busrange_firmware's glob (its
# sources are in src/, one level below what the glob takes).
add_library(busrange_app STATIC src/ecu_app.cpp)
target_link_libraries(busrange_app PUBLIC busrange_firmware busrange_dbc_bus busrange_hal PRIVATE busrange_core_flags)
