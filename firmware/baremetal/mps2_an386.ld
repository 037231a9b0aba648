/* MPS2 AN386 (Cortex-M4F) as qemu-system-arm -M mps2-an386 models it: code in the 4 MiB ZBT
   SSRAM1 at 0 (the board's "flash"), data in the 4 MiB SSRAM2/3 at 0x20000000. strut-m4 needs far
   less of both; arm-none-eabi-size reports what it uses. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* Stack at the top of a 16 KiB region after the static data. */
STACK_BYTES = 16K;

ENTRY(Reset_Handler)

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
  } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  . = ALIGN(4);
  __data_load = LOADADDR(.data);
  .data :
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) :
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    . = . + STACK_BYTES;
    __stack_top = .;
  } > RAM

  /* No heap: the firmware core never allocates, and nothing here provides sbrk's end symbol. */
}
