# Toolchain: bare-metal Cortex-M4F (single-precision FPU), GCC arm-none-eabi + newlib-nano.
set(BUSRANGE_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
