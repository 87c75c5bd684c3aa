# The 10 ms task (app::EcuApp): core code that also builds for the ECU. It is its own
# library because it needs the generated DBC code and the HAL interfaces, which the model
# and the estimator do not. outputs.cpp: one pure function per Est_* message.
add_library(busrange_app STATIC
  ecu_app.cpp
  outputs.cpp)
target_link_libraries(busrange_app PUBLIC busrange_firmware busrange_dbc_bus busrange_hal PRIVATE busrange_core_flags)
