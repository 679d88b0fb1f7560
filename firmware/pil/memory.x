/* STM32F405RG (Crazyflie 2.x, QEMU netduinoplus2): 1 MiB flash, 128 KiB
   SRAM (the 64 KiB CCM RAM at 0x1000_0000 is left unused). */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}

/* The linker's build id (`--build-id=sha1`, build.rs: the SHA-1 of the
   linked file), in flash after the constants, where the board reads it
   (`__build_id`) for its hello: the host compares it with the hash of the
   file it launched. */
SECTIONS
{
  .build_id : ALIGN(4)
  {
    __build_id = .;
    KEEP(*(.note.gnu.build-id));
    __ebuild_id = .;
  } > FLASH
} INSERT AFTER .rodata;
