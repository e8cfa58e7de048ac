/* QEMU microbit (BBC micro:bit, nRF51822, Cortex-M0, 16 MHz): 256 KiB flash at
 * 0x00000000, 16 KiB SRAM at 0x20000000, exactly as on the chip. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
STACK_SIZE = 4K;
INCLUDE sections.ld
