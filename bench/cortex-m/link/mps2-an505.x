/* MPS2 AN505 (Cortex-M33, secure state) in QEMU: ZBT SSRAM1 secure alias at
   0x10000000 (the reset vector table, INITSVTOR), SSRAM2 secure alias at 0x38000000. */
MEMORY { CODE (rwx) : ORIGIN = 0x10000000, LENGTH = 4M  RAM (rwx) : ORIGIN = 0x38000000, LENGTH = 2M }
INCLUDE common.x
