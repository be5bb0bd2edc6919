/* TI Stellaris LM3S6965 (Cortex-M3), as on the LM3S6965EVB and as QEMU's
   lm3s6965evb models it: 256 KiB flash at 0x0, 64 KiB SRAM at 0x20000000
   (QEMU derives both from the board's DC0 register, 0x00ff007f). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
