/* STM32G474RE (NUCLEO-G474RE): 512 KiB flash at 0x08000000 (aliased at 0 when booting
 * from flash), SRAM1 80 KiB at 0x20000000 followed by SRAM2 16 KiB at 0x20014000 (one
 * contiguous 96 KiB region), CCM SRAM 32 KiB at 0x10000000 (also aliased at 0x20018000;
 * not used by this image). RM0440 §2.2 (memory map), docs/board.md "STM32G474".
 *
 * Same layout rules as the STM32F405 image (stm32f405.ld): the stack is a fixed reserve
 * at the bottom of SRAM (an overflow runs into 0x1FFFFFFC, reserved: a bus fault), then
 * .data and .bss; no heap section, no `end` symbol, no _sbrk, so malloc fails to link.
 * The budget is a ctest (target.g474_budget), not a linker assertion. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH  (rx)  : ORIGIN = 0x08000000, LENGTH = 512K
  RAM    (rwx) : ORIGIN = 0x20000000, LENGTH = 96K
  CCMRAM (rw)  : ORIGIN = 0x10000000, LENGTH = 32K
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
