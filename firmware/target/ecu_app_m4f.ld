/* The application image (ecu_app_m4f.elf, ecu_rt_m4f.elf) on QEMU mps2-an386 with the issue-12
   budget: 64 KiB flash, 16 KiB RAM, the stack included. The stack is the RAM above .bss; at
   least kMinStack of it must be left, so static RAM growing into the stack fails the link.
   Its high-water mark is measured by stack painting (firmware/target/stack_paint.hpp). The
   test images keep mps2_an386.ld (512 KiB / 128 KiB). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 64K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
ENTRY(Reset_Handler)
_stack_top = ORIGIN(RAM) + LENGTH(RAM);
kMinStack = 2K;

SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > FLASH
  /* .flash_const: constants the compiler would put in .data (a type with mutable members) */
  .text : { *(.text*) *(.rodata*) *(.flash_const*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  .init_array : {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH
  .data : { _data_start = .; *(.data*) . = ALIGN(4); _data_end = .; } > RAM AT > FLASH
  _data_load = LOADADDR(.data);
  .bss (NOLOAD) : { _bss_start = .; *(.bss*) *(COMMON) . = ALIGN(4); _bss_end = .; } > RAM
  ASSERT(_stack_top - _bss_end >= kMinStack, "ecu_app_m4f.ld: less than kMinStack of RAM left for the stack")
}
