/* Memory map of the MPS2 board with the AN386 image (Cortex-M4) as QEMU's mps2-an386 models it:
   ZBT SSRAM1 (4 MiB) at 0x00000000 holds the code, the vector table and the initial values of
   .data (it plays the part of flash); ZBT SSRAM2/3 (4 MiB) at 0x20000000 holds .data, .bss and
   the stack. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* The stack: 64 KiB at the bottom of the data RAM, so that an overflow runs into unmapped memory
   and faults instead of overwriting .data and .bss. It is painted at reset so that its use can be
   read after a run (runtime/stack.hpp). */
__stack_size = 0x10000;

ENTRY(reset_handler)

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx :
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_limit = .;
    . += __stack_size;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM

  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM


  /DISCARD/ : { *(.ARM.attributes.discarded) }
}
