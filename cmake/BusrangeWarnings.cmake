# Warning policy: the core (everything that builds for the ECU) is warning-free by
# construction; link busrange_core_warnings to get the flags as errors.
add_library(busrange_core_warnings INTERFACE)
target_compile_options(busrange_core_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wdouble-promotion -Wshadow
  -Wcast-align -Wnull-dereference -Werror)

# Host-only code (tools, sim, tests): the same warnings, not all as errors
# (third-party headers such as CLI11 and toml++ are not -Wconversion clean).
add_library(busrange_host_warnings INTERFACE)
# An ignored Status or Result ([[nodiscard]]) is an error everywhere.
target_compile_options(busrange_host_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Werror=unused-result)

# Flags of the core on every target: no exceptions, no RTTI, nothing hidden.
add_library(busrange_core_flags INTERFACE)
target_compile_options(busrange_core_flags INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>
  -fno-math-errno)  # sqrt is an instruction, not a call that sets errno
target_link_libraries(busrange_core_flags INTERFACE busrange_core_warnings)
