/* QEMU mps2-an386: 4 MiB code RAM at 0x0 (used as flash), 4 MiB data RAM at 0x20000000. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
