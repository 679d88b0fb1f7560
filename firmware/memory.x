/* QEMU mps2-an386 (Cortex-M4F): code in ZBT SSRAM1, data in ZBT SSRAM2/3.
   A real part (e.g. STM32F405: 1 MiB flash at 0x0800_0000, 128 KiB SRAM at
   0x2000_0000) only needs these two lines changed. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
