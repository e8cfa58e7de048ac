/* STM32F405RG/VG/ZG (also F407): 1 MiB flash at 0x08000000 (aliased at 0 when booting
 * from flash, BOOT0 = 0), 112 + 16 KiB contiguous SRAM at 0x20000000, 64 KiB CCM at
 * 0x10000000 (data only, not used by this image). docs/board.md, "Memory map".
 *
 * A region overflow fails the link (GNU ld checks MEMORY lengths). The stack is a
 * fixed reserve (STACK_SIZE) at the bottom of SRAM, below .data and .bss: an overflow
 * runs into 0x1FFFFFFC (reserved, a bus fault) instead of corrupting data. There is
 * no heap: no heap section, no `end` / `__heap_start` symbol and no _sbrk, so a use of
 * malloc (newlib's _malloc_r needs _sbrk) fails to link. The budget of the image
 * (16 KiB flash, 4 KiB RAM) is checked by ctest (target.board_budget), not here, so
 * an over-budget image still links and its figures can be reported. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH  (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM    (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCMRAM (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}

STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 2048;

SECTIONS
{
  .isr_vector : ALIGN(512)   /* VTOR needs the table aligned to its size rounded up */
  {
    __isr_vector_start = .;
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* libgcc's helpers carry unwind tables even without exceptions. */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .init_array : ALIGN(4)
  {
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_bottom = .;
    . = . + STACK_SIZE;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM
  board_initial_sp = __stack_top;   /* vector 0 (runtime.cpp) */

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  /* Figures for the budget check (also in the map file). */
  __flash_used = LOADADDR(.data) + SIZEOF(.data) - ORIGIN(FLASH);
  __ram_used = __bss_end - ORIGIN(RAM);

  /* main never returns on the board: destructors of statics never run. */
  /DISCARD/ : { *(.fini_array*) *(.fini) }
}
