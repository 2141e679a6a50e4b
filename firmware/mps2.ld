/* Memory map of Arm's MPS2 board as QEMU models it for both machines the firmware runs on,
 * mps2-an386 (Cortex-M4F) and mps2-an500 (Cortex-M7): in QEMU's hw/arm/mps2.c the two images share
 * ZBT SSRAM1 (4 MB at 0, mirrored at 0x400000; on a real part: flash) for code and ZBT SSRAM2/3
 * (4 MB at 0x20000000) for data. (They differ elsewhere: AN386's 16 KB block RAM at 0x01000000 and
 * PSRAM at 0x21000000, AN500's PSRAM at 0x60000000; this program uses none of them.)
 * The sections a C++ program needs, with no heap: _sbrk traps (syscalls.cpp), so the program
 * fails if anything calls malloc. The stack sits at the top of RAM; its lowest word is
 * __stack_limit, and the stack gauge paints from there (board.hpp, startup.cpp). */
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
