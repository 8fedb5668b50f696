/* Linker script of the QEMU semihosting test programs (test_*.elf) on mps2-an500.
 *
 * The same code layout as the firmware's (port/mps2_an500/mps2_an500.ld), but
 * test programs use newlib's full printf and malloc, so: no budget, and
 *   DATA 0x20000000 (4 MiB): .data, .bss, then the heap from `end` upwards,
 *   the stack from the top of DATA downwards
 * (newlib's _sbrk grows the heap up to the current stack pointer).
 */
ENTRY(Reset_Handler)

MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    DATA (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

_estack = ORIGIN(DATA) + LENGTH(DATA);

SECTIONS
{
    .isr_vector : ALIGN(256) { KEEP(*(.isr_vector)) } > CODE
    .text :
    {
        *(.text .text.*)
        *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
        KEEP(*(.init))
        KEEP(*(.fini))
    } > CODE
    .rodata : { *(.rodata .rodata.*) . = ALIGN(4); } > CODE
    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > CODE
    .preinit_array :
    {
        PROVIDE_HIDDEN(__preinit_array_start = .);
        KEEP(*(.preinit_array*))
        PROVIDE_HIDDEN(__preinit_array_end = .);
    } > CODE
    .init_array :
    {
        PROVIDE_HIDDEN(__init_array_start = .);
        KEEP(*(SORT(.init_array.*)))
        KEEP(*(.init_array*))
        PROVIDE_HIDDEN(__init_array_end = .);
    } > CODE
    .fini_array :
    {
        PROVIDE_HIDDEN(__fini_array_start = .);
        KEEP(*(SORT(.fini_array.*)))
        KEEP(*(.fini_array*))
        PROVIDE_HIDDEN(__fini_array_end = .);
    } > CODE

    .data : ALIGN(4)
    {
        _sdata = .;
        *(.data .data.*)
        *(.got .got.*)
        . = ALIGN(4);
        _edata = .;
    } > DATA AT > CODE
    _sidata = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(4)
    {
        _sbss = .;
        __bss_start__ = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
        __bss_end__ = .;
    } > DATA
    . = ALIGN(8);
    PROVIDE(end = .);
    PROVIDE(_end = .);

    /DISCARD/ : { *(.note.GNU-stack) }
    .ARM.attributes 0 : { KEEP(*(.ARM.attributes)) }
}
