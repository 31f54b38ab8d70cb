/* Flat image for counting instructions under unicorn (tests/bench/mcount.py): code, data and
 * bss in one 16 MB region, no startup code. mcount.py loads the segments, zeroes bss and calls
 * functions directly, so no vector table or C runtime initialisation is needed. */
MEMORY { RAM (rwx) : ORIGIN = 0x10000000, LENGTH = 16M }
ENTRY(arm_setup)
EXTERN(arm_frame arm_checksum arm_invalidate arm_clock bench_args bench_ticks bench_profile bench_stats)
SECTIONS
{
    .text : { *(.text .text.*) *(.rodata .rodata.*) . = ALIGN(8); } > RAM
    .ARM.exidx : { *(.ARM.exidx*) } > RAM
    .data : { *(.data .data.*) . = ALIGN(8); } > RAM
    .bss (NOLOAD) : { __bss_start__ = .; *(.bss .bss.*) *(COMMON) . = ALIGN(8); __bss_end__ = .; } > RAM
    end = .;
}
