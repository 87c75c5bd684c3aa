# Hardware abstraction: CAN frames, the CanBus, Clock, NvStorage and NvArea interfaces and their
# backends. busrange_hal builds for the ECU too (no heap, no exceptions); the Linux
# backends (SocketCAN, candump log files, replay) are in busrange_hal_host. The candump line
# format (parse_line, format_line) is heap-free and in busrange_hal: the emulated ECU's replay
# backend (firmware/target/semihost_replay_bus) parses and writes the same lines.

set(BUSRANGE_HAL_SOURCES loopback/loopback_can_bus.cpp log/candump_format.cpp nv/dual_slot_nv_storage.cpp)
add_library(busrange_hal STATIC ${BUSRANGE_HAL_SOURCES})
# The core flags (-Werror, -fno-exceptions) apply to this library's own code only, so
# host programs that use exceptions (the CLI) can link it. On the host RTTI stays on:
# host code derives from these classes and needs their typeinfo; the ECU build (its
# toolchain file sets -fno-rtti) proves the code does not use RTTI.
target_link_libraries(busrange_hal PRIVATE busrange_common busrange_core_flags)
if(BUSRANGE_HOST)
  # A source property, because it must come after busrange_core_flags' -fno-rtti.
  set_source_files_properties(${BUSRANGE_HAL_SOURCES} PROPERTIES COMPILE_OPTIONS -frtti)
endif()
target_include_directories(busrange_hal PUBLIC ${PROJECT_SOURCE_DIR})

if(BUSRANGE_HOST)
  find_package(ZLIB REQUIRED)
  add_library(busrange_hal_host STATIC
    linux/file_nv_area.cpp
    linux/socketcan_bus.cpp
    log/candump_reader.cpp
    log/candump_writer.cpp
    replay/replay_can_bus.cpp)
  target_link_libraries(busrange_hal_host PUBLIC busrange_hal PRIVATE ZLIB::ZLIB busrange_host_warnings)
endif()
