/* QEMU's mps2-an386 (ARM's MPS2 FPGA image AN386, a Cortex-M4F): 4 MiB ZBT SSRAM1 at 0 holds the
   code and the vector table, 4 MiB ZBT SSRAM2/3 at 0x2000_0000 the data. A real part (an STM32F4 at
   168 MHz, say) has less: see README for what this firmware actually uses. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
