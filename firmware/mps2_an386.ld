/* Memory map of the Arm MPS2 board with the AN386 image (Cortex-M4F), as QEMU's machine
 * mps2-an386 models it: code from ZBT SSRAM1 at 0 (on a real part: flash), data in ZBT SSRAM2/3.
 * The sections a C++ program needs, with no heap: _sbrk traps (syscalls.cpp), so the program
 * fails if anything calls malloc. The stack sits at the top of RAM; its lowest word is
 * __stack_limit, and the stack gauge paints from there (stack_gauge.hpp). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
STACK_SIZE = 64K;
ENTRY(reset_handler)

SECTIONS
{
  .text : {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
  .data : {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);
  .bss (NOLOAD) : {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM
  .stack (NOLOAD) : {
    . = ALIGN(8);
    __stack_limit = .;
    . = . + STACK_SIZE;
    __stack_top = .;
  } > RAM
}
