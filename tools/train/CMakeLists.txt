# The network's host side (docs/nn.md): the trainer, the exporter (generated header,
# weights file) and the run-time loader. Two libraries, so that a host program which
# only runs a trained network (busrange simulate, later) links the loader alone.

# Weights file and the firmware kernels over loaded weights (HostNetwork).
# HostRegen: a weights file as the firmware's regen block (simulate, the estimator).
add_library(busrange_nn_file STATIC
  weights_file.cpp
  host_network.cpp
  host_regen.cpp)
target_link_libraries(busrange_nn_file PUBLIC busrange_nn busrange_firmware busrange_common PRIVATE busrange_host_warnings)

# The trainer (network, Adam, data sets) and the exporter (quantisation, header).
add_library(busrange_train STATIC
  dataset.cpp
  network.cpp
  trainer.cpp
  export.cpp
  regen_table_fit.cpp
  synthetic.cpp)
target_link_libraries(busrange_train PUBLIC busrange_nn_file busrange_common PRIVATE busrange_host_warnings)

# busrange-train: trains on a CSV or the synthetic map, writes header, weights, reference.
find_package(CLI11 REQUIRED)
add_executable(busrange-train main.cpp)
target_link_libraries(busrange-train PRIVATE busrange_train CLI11::CLI11 busrange_host_warnings)
