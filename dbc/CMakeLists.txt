# The CAN database and the C++ generated from it (see tools/dbcgen, docs/can.md).
# The ECU has a single-precision FPU: scaled signals are float, and the generator refuses
# a scaling that would not round-trip in float. Unused bits are sent as 1 (J1939).
include(BusrangeDbc)
busrange_generate_dbc(TARGET busrange_dbc_bus DBC ${CMAKE_CURRENT_SOURCE_DIR}/busrange.dbc
                      NAMESPACE busrange::dbc::bus PHYS_TYPE float FILL_BYTE 0xFF)
