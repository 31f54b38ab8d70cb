/* SysTick as a 32-bit cycle counter: 24-bit hardware down-counter plus a wrap count. */
#include "cortexm.h"

static volatile uint32_t board_systick_wraps;

void board_systick_start(void)
{
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 7u;   /* core clock, interrupt on wrap, enabled */
    /* The counter reads 0 until its first reload: wait for it, or the first reading would
     * look like a whole period. */
    while (SYST_CVR == 0) {
    }
}

void SysTick_Handler(void)
{
    board_systick_wraps++;
}

#define SCB_ICSR BOARD_REG32(0xE000ED04u)
#define SCB_ICSR_PENDSTSET (1u << 26)

uint32_t board_cycles(void)
{
    uint32_t hi, lo, pending;
    do {
        hi = board_systick_wraps;
        lo = SYST_CVR;
        pending = SCB_ICSR & SCB_ICSR_PENDSTSET;
        /* The interrupt ran between the reads: read again. */
    } while (hi != board_systick_wraps);
    /* The counter wrapped but its interrupt has not run yet (it is pending): a large
     * reading is from after that wrap, so count it. */
    if (pending && lo > 0x00800000u)
        hi++;
    return (hi << 24) + (0x00FFFFFFu - lo);
}
