/* Linker script of the mps2-an500 reference port (the firmware ELF).
 *
 * The memory map is QEMU's mps2-an500 (hw/arm/mps2.c), at its real sizes:
 *   CODE  0x00000000, 4 MiB  ZBT SSRAM1   : vectors, code, constants, .data's load image
 *   DATA  0x20000000, 4 MiB  ZBT SSRAM2&3 : stack, .data, .bss
 * The motor board's real budget is much smaller, and the link fails past it:
 *   flash (code + constants + .data's image)  <= LLS_FLASH_BUDGET = 64 KiB
 *   RAM   (stack + .data + .bss)              <= LLS_RAM_BUDGET   = 16 KiB
 * CODE is loaded like flash: .data runs in DATA from a copy the reset handler
 * makes of its image in CODE (startup.c), as it would from a real part's flash.
 *
 * The stack is a reserved section at the *bottom* of DATA (0x20000000 up to
 * _estack), so its size counts in the RAM budget and an overflow runs off the
 * start of RAM (a bus fault on a real part; on QEMU the region below
 * 0x20000000 is an unimplemented device: writes are dropped, reads give 0)
 * rather than silently over .data/.bss. There is no heap: the firmware does not
 * allocate (newlib-nano without syscalls: malloc or printf do not even link).
 */
ENTRY(Reset_Handler)

LLS_FLASH_BUDGET = 64K;
LLS_RAM_BUDGET = 16K;
/* Main stack; override with -Wl,--defsym=LLS_STACK_SIZE=... */
LLS_STACK_SIZE = DEFINED(LLS_STACK_SIZE) ? LLS_STACK_SIZE : 4K;

MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    DATA (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

SECTIONS
{
    .isr_vector : ALIGN(256)   /* VTOR: 48 vectors -> 256-byte alignment; at 0 here */
    {
        KEEP(*(.isr_vector))
    } > CODE

    .text :
    {
        *(.text .text.*)
        *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
        KEEP(*(.init))
        KEEP(*(.fini))
    } > CODE

    .rodata :
    {
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > CODE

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

    .stack (NOLOAD) : ALIGN(8)
    {
        _sstack = .;
        . = . + LLS_STACK_SIZE;
        . = ALIGN(8);
        _estack = .;           /* initial MSP (vector 0) */
    } > DATA

    .data : ALIGN(4)
    {
        _sdata = .;
        *(.data .data.*)
        *(.got .got.*)         /* none expected (no -fPIC on the board) */
        . = ALIGN(4);
        _edata = .;
    } > DATA AT > CODE
    _sidata = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(4)
    {
        _sbss = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > DATA
    PROVIDE(end = .);
    PROVIDE(_end = .);

    /* What the budget counts, exactly (scripts/build_firmware.sh prints the
     * arm-none-eabi-size view of the same). */
    _lls_flash_used = LOADADDR(.data) + SIZEOF(.data) - ORIGIN(CODE);
    _lls_ram_used = _ebss - ORIGIN(DATA);
    ASSERT(_lls_flash_used <= LLS_FLASH_BUDGET, "mps2_an500.ld: flash (text + rodata + data image) exceeds the 64 KiB budget")
    ASSERT(_lls_ram_used <= LLS_RAM_BUDGET, "mps2_an500.ld: RAM (stack + data + bss) exceeds the 16 KiB budget")

    /DISCARD/ : { *(.note.GNU-stack) }

    .ARM.attributes 0 : { KEEP(*(.ARM.attributes)) }
}
