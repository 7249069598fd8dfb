/* Included by the per-board scripts after their MEMORY block. */
ENTRY(cm_reset)
EXTERN(__vectors)
SECTIONS
{
  .vector_table ORIGIN(CODE) : { KEEP(*(.vector_table)) } > CODE
  .text : { *(.text .text.*) } > CODE
  .rodata : { *(.rodata .rodata.*) } > CODE
  .data : { *(.data .data.*) } > RAM
  .bss (NOLOAD) : ALIGN(4) { __sbss = .; *(.bss .bss.*) *(COMMON); . = ALIGN(4); __ebss = .; } > RAM
  /DISCARD/ : { *(.ARM.exidx .ARM.exidx.* .ARM.extab .ARM.extab.*) }
}
_stack_top = ORIGIN(RAM) + LENGTH(RAM);
