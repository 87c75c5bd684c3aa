# The core: everything here builds for the host and for the ECU (arm-none-eabi).
# Header paths are rooted at the repository: #include "firmware/model/road_load.hpp".

# Include paths only. The core's flags (-fno-exceptions, -Werror, ...) are linked
# PRIVATE by each core library (busrange_core_flags), so that host tools which use
# the core's headers can still use exceptions (CLI11, toml++).
add_library(busrange_common INTERFACE)
target_include_directories(busrange_common INTERFACE ${PROJECT_SOURCE_DIR})

# Templates over the scalar type live in headers; these sources instantiate them for
# double and float (and the model for fixed point) so that both the host and the ECU build compile every line.
# target/ is the ECU's start-up code: it builds only for the ECU (below).
add_library(busrange_firmware STATIC
  common/version.cpp
  model/bus_model.cpp
  model/bus_model_fixed.cpp
  estimator/estimator.cpp)
target_link_libraries(busrange_firmware PUBLIC busrange_common PRIVATE busrange_core_flags)

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(target)
endif()
add_subdirectory(app)
add_subdirectory(nn)  # the regen network's inference kernels (docs/nn.md)
