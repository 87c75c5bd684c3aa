# ECU start-up for the emulated Cortex-M4F (QEMU mps2-an386): vector table, reset
# handler (stack painting), linker scripts with ECU-like sizes, and semihosting for the
# emulation images only.
add_library(busrange_target_startup STATIC startup_m4.cpp semihosting.cpp float_int64.cpp)
target_link_libraries(busrange_target_startup PUBLIC busrange_common PRIVATE busrange_core_flags)

if(BUSRANGE_ECU_NO_FPU)  # the arm-m3 preset: Cortex-M3 on mps2-an385, the fixed-point budgets
  set(BUSRANGE_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an385.ld CACHE INTERNAL "")
else()
  set(BUSRANGE_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld CACHE INTERNAL "")
endif()
set(BUSRANGE_APP_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/ecu_app_m4f.ld CACHE INTERNAL "")
# Any use of the heap or of exceptions fails the link: the wrapped symbols are never
# defined (notes: keeping the heap out).
set(BUSRANGE_NO_HEAP_WRAPS malloc free calloc realloc _malloc_r _free_r _calloc_r _realloc_r
    _sbrk _sbrk_r _Znwj _Znaj _ZnwjRKSt9nothrow_t _ZnajRKSt9nothrow_t _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj
    __cxa_allocate_exception __cxa_throw)
set(no_heap_options -nostartfiles -Wl,--gc-sections -Wl,--print-memory-usage)
foreach(sym ${BUSRANGE_NO_HEAP_WRAPS})
  list(APPEND no_heap_options -Wl,--wrap=${sym})
endforeach()
set(BUSRANGE_TARGET_LINK_OPTIONS -T${BUSRANGE_LINKER_SCRIPT} ${no_heap_options} CACHE INTERNAL "")
set(BUSRANGE_APP_LINK_OPTIONS -T${BUSRANGE_APP_LINKER_SCRIPT} ${no_heap_options} CACHE INTERNAL "")

# The ECU HAL backend for emulation: a candump log replayed through semihosting in virtual
# time, the outputs written back (docs/firmware.md, The emulated ECU).
add_library(busrange_target_replay STATIC semihost_replay_bus.cpp)
target_link_libraries(busrange_target_replay PUBLIC busrange_hal busrange_firmware busrange_target_startup
                      PRIVATE busrange_core_flags)

if(BUSRANGE_ECU_NO_FPU)
  # The application in fixed point on the Cortex-M3 (issue 13): the same program as
  # ecu_app_m4f.elf with app::FixedEcuApp, the same budgets (ecu_app_m4f.ld).
  add_executable(ecu_app_m3.elf ecu_replay_main.cpp)
  target_compile_definitions(ecu_app_m3.elf PRIVATE BUSRANGE_APP_FIXED=1)
  target_link_libraries(ecu_app_m3.elf PRIVATE busrange_app busrange_nn busrange_target_replay busrange_core_flags)
  target_link_options(ecu_app_m3.elf PRIVATE ${BUSRANGE_APP_LINK_OPTIONS})
  set_target_properties(ecu_app_m3.elf PROPERTIES LINK_DEPENDS ${BUSRANGE_APP_LINKER_SCRIPT})
  return()
endif()

# The application image: EcuApp + estimator + bus model with the bundled network + the
# generated DBC code + the generated settings table, on the replay backend.
add_executable(ecu_app_m4f.elf ecu_replay_main.cpp)
target_link_libraries(ecu_app_m4f.elf PRIVATE busrange_app busrange_nn busrange_target_replay busrange_core_flags)
target_link_options(ecu_app_m4f.elf PRIVATE ${BUSRANGE_APP_LINK_OPTIONS})
set_target_properties(ecu_app_m4f.elf PROPERTIES LINK_DEPENDS ${BUSRANGE_APP_LINKER_SCRIPT})

# The real-time configuration: the same app, ticked every 10 ms by SysTick, the replay backend
# paced by SysTick time (realtime_main.cpp); the application's budgets (ecu_app_m4f.ld).
add_executable(ecu_realtime_m4f.elf realtime_main.cpp)
target_link_libraries(ecu_realtime_m4f.elf PRIVATE busrange_app busrange_nn busrange_target_replay busrange_core_flags)
target_link_options(ecu_realtime_m4f.elf PRIVATE ${BUSRANGE_APP_LINK_OPTIONS})
set_target_properties(ecu_realtime_m4f.elf PROPERTIES LINK_DEPENDS ${BUSRANGE_APP_LINKER_SCRIPT})
