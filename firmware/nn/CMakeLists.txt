# The network's inference kernels (float/double, int8, int16): header templates over the
# layer sizes; nn.cpp instantiates them for the two sizes the project builds so that the
# host and the ECU build compile every line under the core's warnings.
add_library(busrange_nn STATIC nn.cpp)
target_link_libraries(busrange_nn PUBLIC busrange_common PRIVATE busrange_core_flags)
