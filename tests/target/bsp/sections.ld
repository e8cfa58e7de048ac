/* Section layout shared by the emulated machines' linker scripts (mps2-an386.ld,
 * microbit.ld define MEMORY and STACK_SIZE, then INCLUDE this file).
 *
 * No heap: there is no heap section and no `end`/`__heap_start` symbol; _sbrk is
 * replaced by one that fails the image (syscalls.cpp). .data is loaded into FLASH and
 * copied to RAM by the startup code (runtime.cpp), .bss is zeroed there; QEMU's ELF
 * loader only places the load images. */
ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector : ALIGN(128)
  {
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

  /* The stack fills the rest of RAM, from the top down; at least STACK_SIZE bytes. */
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  __stack_limit = __bss_end;
  ASSERT(__stack_top - __bss_end >= STACK_SIZE, "RAM overflow: .data + .bss leave less than STACK_SIZE for the stack")

  /* Destructors of statics never run (main's return ends the emulator). */
  /DISCARD/ : { *(.fini_array*) *(.fini) }
}
