# Toolchain: bare-metal Cortex-M3 (no FPU, soft-float ABI), GCC arm-none-eabi + newlib-nano.
# The fixed-point core only (issue 13): its images must link no soft-float helper and no
# 64-bit divide (ctest ecu_m3_no_float_helpers). -Wno-psabi: GCC notes that passing a 4-byte
# class changed in GCC 7.1; every object here comes from this one compiler.
set(BUSRANGE_ARM_CPU_FLAGS "-mcpu=cortex-m3 -mthumb -mfloat-abi=soft -Wno-psabi")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
# No FPU: the build makes the fixed-point images only (tests/system/ecu, firmware/target).
set(BUSRANGE_ECU_NO_FPU ON)
