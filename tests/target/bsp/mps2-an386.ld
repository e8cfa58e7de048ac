/* QEMU mps2-an386 (ARM MPS2 FPGA image AN386, Cortex-M4 with FPU, 25 MHz).
 * QEMU maps 4 MiB of SSRAM at 0x00000000 (code) and 4 MiB at 0x20000000 (data);
 * the image is held to the budget of the project's real part, an STM32F405
 * (1 MiB flash, 128 KiB SRAM), so an image that links here fits that chip. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
STACK_SIZE = 16K;
INCLUDE sections.ld
