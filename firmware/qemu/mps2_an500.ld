/* QEMU's mps2-an500 board (Cortex-M7, ARM AN500): ZBT SSRAM1 at 0 for the code, the vector table
 * and the read-only data (the plan), SSRAM2/3 at 0x20000000 for data, bss and the stack. QEMU
 * loads the ELF image directly, so .data runs where it is loaded and nothing is copied. */
MEMORY {
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 8M
}
ENTRY(pcc_qemu_reset)
SECTIONS {
  .text : {
    KEEP(*(.vectors))
    *(.text*)
    *(.rodata*)
    KEEP(*(.init))
    KEEP(*(.fini))
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  __flash_end__ = .;
  .data : { *(.data*) } > RAM
  .bss (NOLOAD) : {
    __bss_start__ = .;
    *(.bss*)
    *(COMMON)
    __bss_end__ = .;
  } > RAM
  end = .;
  __end__ = .;
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
}
