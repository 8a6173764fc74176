/* QEMU's mps2-an386 (ARM's AN386 FPGA image for the MPS2 board: a Cortex-M4F at 25 MHz).
   QEMU's memory map of the board (hw/arm/mps2.c):
     0x00000000  4 MiB  ZBT SSRAM1: QEMU loads the image here and the core boots from it
     0x20000000  4 MiB  ZBT SSRAM2 and 3
     0x21000000 16 MiB  PSRAM
   Code and constants (the ROM, the network's weights, the golden data) go in SSRAM1,
   used as flash. Statics go in SSRAM2. The stack fills the PSRAM: the console, the
   network's parameters and its workspace are locals of `main`, about 11 MiB. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
  PSRAM : ORIGIN = 0x21000000, LENGTH = 16M
}

/* Full descending stack from the top of the PSRAM; below its bottom nothing is mapped,
   so an overflow faults instead of overwriting the statics. */
_stack_start = ORIGIN(PSRAM) + LENGTH(PSRAM);
