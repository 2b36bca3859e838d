/* Linker script of the C firmware for QEMU mps2-an386 (Cortex-M4F): 4 MiB code RAM at 0x0
   used as flash, 4 MiB data RAM at 0x20000000 (the same map as ../memory.x). The stack
   starts at the top of RAM and grows down. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(reset_handler)

SECTIONS
{
  .vector_table ORIGIN(FLASH) :
  {
    KEEP(*(.vector_table))
  } > FLASH

  .text :
  {
    *(.text .text.*)
  } > FLASH

  .rodata :
  {
    . = ALIGN(8);
    *(.rodata .rodata.*)
    . = ALIGN(8);
  } > FLASH

  /* Exception-index tables of the Rust and libgcc objects (unused: nothing unwinds). */
  .ARM.exidx : { *(.ARM.exidx .ARM.exidx.* .gnu.linkonce.armexidx.*) } > FLASH

  .data : ALIGN(8)
  {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(8);
    _edata = .;
  } > RAM AT > FLASH
  _sidata = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    _sbss = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    _ebss = .;
  } > RAM

  _stack_top = ORIGIN(RAM) + LENGTH(RAM);
}
