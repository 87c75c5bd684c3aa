# Host tools. The DBC generator (dbcgen/) is Python, run by cmake/BusrangeDbc.cmake; the
# shell scripts here (setup, demo, tests, golden files, benchmarks) are run by hand or CI.
add_subdirectory(busrange)  # the busrange command line
add_subdirectory(ecu)       # busrange-ecu: the firmware's 10 ms task on Linux
add_subdirectory(train)     # the regen network's trainer, exporter and weights loader (docs/nn.md)
