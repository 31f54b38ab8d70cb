/* SysTick as a 32-bit cycle counter: 24-bit hardware down-counter plus a wrap count. */
#include "cortexm.h"

static volatile uint32_t board_systick_wraps;

void board_systick_start(void)
{
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 7u;   /* core clock, interrupt on wrap, enabled */
}

void SysTick_Handler(void)
{
    board_systick_wraps++;
}

uint32_t board_cycles(void)
{
    uint32_t hi, lo;
    do {
        hi = board_systick_wraps;
        lo = SYST_CVR;
        /* A wrap between the two reads shows as a changed count: read again. COUNTFLAG
         * is not used, since reading CSR clears it under the interrupt's feet. */
    } while (hi != board_systick_wraps);
    return (hi << 24) + (0x00FFFFFFu - lo);
}
