/* Sections shared by the Cortex-M boards; each board's script defines MEMORY (FLASH, RAM)
 * and then INCLUDEs this file. Symbols used by startup.c and newlib. */
ENTRY(Reset_Handler)

SECTIONS
{
    .text : {
        KEEP(*(.isr_vector))
        KEEP(*(.isr_vector.ext))   /* a board's further interrupt vectors */
        *(.text .text.*)
        *(.rodata .rodata.*)
        KEEP(*(.init)) KEEP(*(.fini))
        . = ALIGN(4);
        __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
        __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .;
        __fini_array_start = .; KEEP(*(.fini_array)) __fini_array_end = .;
        . = ALIGN(4);
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

    .data : {
        . = ALIGN(4);
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) : {
        . = ALIGN(4);
        __bss_start__ = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end__ = .;
    } > RAM
    . = ALIGN(8);
    end = .;          /* newlib's heap starts here (tests only; firmware does not allocate) */
    __heap_start = .;
    /* The last fault (startup.c, board_fault_t): the top 48 bytes of RAM, above the stack
     * and in no output section, so neither startup.c nor a loader (QEMU -kernel zeroes
     * .bss on every reset) clears it. It survives a reset, not a power cycle. Below it the
     * boot record (startup.c, board_boot_t: the boot count and the last session), 16 bytes
     * kept the same way. */
    __fault_record = ORIGIN(RAM) + LENGTH(RAM) - 48;
    __boot_record = __fault_record - 16;
    __stack_top = __boot_record;
    __heap_limit = __stack_top - BOARD_STACK_SIZE;
    ASSERT(__heap_start <= __heap_limit, "RAM overflow: data + bss + stack do not fit")
}
