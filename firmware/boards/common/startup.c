/* Cortex-M startup shared by the board ports: vector table, .data copy, .bss clear, main.
 * The linker script (sections.ld, included by each board's script) provides the symbols. */
#include <stdint.h>
#include "cortexm.h"

extern uint32_t __stack_top[];
extern uint32_t __data_load[], __data_start[], __data_end[];
extern uint32_t __bss_start__[], __bss_end__[];

/* Test programs define main(int, char **); board firmware main(void). Both are called the
 * same way under the AAPCS: argc and argv arrive in r0 and r1 and main(void) ignores them. */
int main(int argc, char **argv);
void Reset_Handler(void);
void Default_Handler(void);
void HardFault_Handler(void);
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));
void NMI_Handler(void) __attribute__((weak, alias("Default_Handler")));
void SVC_Handler(void) __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler(void) __attribute__((weak, alias("Default_Handler")));
void IRQ0_Handler(void) __attribute__((weak, alias("Default_Handler")));
void IRQ1_Handler(void) __attribute__((weak, alias("Default_Handler")));
void IRQ2_Handler(void) __attribute__((weak, alias("Default_Handler")));
void IRQ3_Handler(void) __attribute__((weak, alias("Default_Handler")));
void IRQ4_Handler(void) __attribute__((weak, alias("Default_Handler")));
void IRQ5_Handler(void) __attribute__((weak, alias("Default_Handler")));
void IRQ6_Handler(void) __attribute__((weak, alias("Default_Handler")));
void IRQ7_Handler(void) __attribute__((weak, alias("Default_Handler")));
/* Called when main returns; a board may override it (the test runner exits QEMU). */
void board_main_returned(int code) __attribute__((weak));

__attribute__((section(".isr_vector"), used))
const board_vector_t board_vectors[16 + 8] = {
    (board_vector_t)(uintptr_t)__stack_top,
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    Default_Handler, Default_Handler, Default_Handler,  /* MemManage, BusFault, UsageFault */
    0, 0, 0, 0,
    SVC_Handler,
    Default_Handler, 0,                                 /* DebugMon, reserved */
    PendSV_Handler,
    SysTick_Handler,
    /* The first external interrupts: a board defines IRQn_Handler for those it enables. */
    IRQ0_Handler, IRQ1_Handler, IRQ2_Handler, IRQ3_Handler,
    IRQ4_Handler, IRQ5_Handler, IRQ6_Handler, IRQ7_Handler,
};

void Reset_Handler(void)
{
    uint32_t systick = SYST_CVR;        /* first: what a warm reset left in it */
    uint32_t *src = __data_load, *dst = __data_start;
    while (dst < __data_end)
        *dst++ = *src++;
    for (dst = __bss_start__; dst < __bss_end__; dst++)
        *dst = 0;
    board_fault_start();
    board_boot_start(systick);
    static char name[] = "fixel";
    static char *argv[] = {name, 0};
    int code = main(1, argv);
    board_main_returned(code);
    for (;;) {
    }
}

void board_main_returned(int code)
{
    (void)code;
}

void Default_Handler(void)
{
    for (;;) {
    }
}

/* ------------------------------------------------------------------ the fault record */
/* Twelve words at the top of RAM (sections.ld): magic, count, pc, lr, xpsr, cfsr, hfsr,
 * streak, three zero words and a check word. RAM holds anything after power-up: a record
 * counts only with its magic and check word right. */
extern uint32_t __fault_record[];
#define FAULT_MAGIC 0xFA17C0DEu
#define FAULT_WORDS 12u
#define FAULT_STREAK 7u
#define SCB_AIRCR BOARD_REG32(0xE000ED0Cu)
#define SCB_CFSR  BOARD_REG32(0xE000ED28u)
#define SCB_HFSR  BOARD_REG32(0xE000ED2Cu)

static uint32_t fault_check(const volatile uint32_t *r)
{
    uint32_t c = 0x5EEDu;
    for (uint32_t i = 0; i + 1u < FAULT_WORDS; i++)
        c = (c << 5 | c >> 27) ^ r[i];
    return c;
}

static int fault_valid(const volatile uint32_t *r)
{
    return r[0] == FAULT_MAGIC && r[FAULT_WORDS - 1u] == fault_check(r);
}

uint32_t board_fault_get(board_fault_t *out)
{
    const volatile uint32_t *r = __fault_record;
    int ok = fault_valid(r);
    out->count = ok ? r[1] : 0;
    out->pc = ok ? r[2] : 0;
    out->lr = ok ? r[3] : 0;
    out->xpsr = ok ? r[4] : 0;
    out->cfsr = ok ? r[5] : 0;
    out->hfsr = ok ? r[6] : 0;
    out->streak = ok ? r[FAULT_STREAK] : 0;
    return out->count;
}

/* Latched at reset (board_fault_start), so that clearing the record does not end it. */
static uint8_t fault_safe;

void board_fault_start(void)
{
    const volatile uint32_t *r = __fault_record;
    fault_safe = (uint8_t)(fault_valid(r) && r[FAULT_STREAK] >= BOARD_FAULT_SAFE_AFTER);
}

int board_fault_safe_mode(void)
{
    return fault_safe;
}

void board_fault_streak_end(void)
{
    volatile uint32_t *r = __fault_record;
    if (!fault_valid(r) || r[FAULT_STREAK] == 0)
        return;
    r[FAULT_STREAK] = 0;
    r[FAULT_WORDS - 1u] = fault_check(r);
}

void board_fault_clear(void)
{
    volatile uint32_t *r = __fault_record;
    for (uint32_t i = 0; i < FAULT_WORDS; i++)
        r[i] = 0;
}

/* ------------------------------------------------------------------ the boot record */
/* Four words right below the fault record (sections.ld): magic, boots, session, check. Kept
 * like the fault record (a reset, not a power cycle), and as after power-up it counts only
 * with its magic and check word right. */
extern uint32_t __boot_record[];
extern uint32_t __heap_limit[];
#define BOOT_MAGIC 0xB0071E55u
#define BOOT_WORDS 4u
#define BOOT_RAM_WORDS 64u              /* RAM read at reset: the far end of the stack */

static uint32_t boot_check(const volatile uint32_t *r)
{
    uint32_t c = 0xB007u;
    for (uint32_t i = 0; i + 1u < BOOT_WORDS; i++)
        c = (c << 5 | c >> 27) ^ r[i];
    return c;
}

static uint32_t boot_fold(uint32_t e, const volatile uint32_t *w, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++)
        e = (e << 5 | e >> 27) ^ w[i];
    return e;
}

static board_boot_t boot;

void board_boot_start(uint32_t systick)
{
    volatile uint32_t *r = __boot_record;
    int valid = r[0] == BOOT_MAGIC && r[BOOT_WORDS - 1u] == boot_check(r);
    /* After a power-up these words hold what the cells came up as, which differs in part
     * from one power-up to the next; after a reset, what the last start left. */
    uint32_t e = boot_fold(systick, r, BOOT_WORDS);
    e = boot_fold(e, __fault_record, FAULT_WORDS);
    e = boot_fold(e, __heap_limit, BOOT_RAM_WORDS);
    boot.boots = valid ? r[1] + 1u : 1u;
    boot.session = valid ? (uint16_t)r[2] : 0u;
    boot.entropy = e;
    r[0] = BOOT_MAGIC;
    r[1] = boot.boots;
    r[2] = boot.session;
    r[BOOT_WORDS - 1u] = boot_check(r);
}

void board_boot_get(board_boot_t *out)
{
    *out = boot;
}

void board_boot_session_set(uint16_t session)
{
    volatile uint32_t *r = __boot_record;
    r[2] = session;
    r[BOOT_WORDS - 1u] = boot_check(r);
}

/* Called by HardFault_Handler with the exception's stack frame: r0 r1 r2 r3 r12 lr pc xpsr. */
void board_fault_save(const uint32_t *frame);
void board_fault_save(const uint32_t *frame)
{
    volatile uint32_t *r = __fault_record;
    int valid = fault_valid(r);
    uint32_t count = valid ? r[1] + 1u : 1u;
    uint32_t streak = valid ? r[FAULT_STREAK] + 1u : 1u;
    r[0] = FAULT_MAGIC;
    r[1] = count;
    r[2] = frame[6];
    r[3] = frame[5];
    r[4] = frame[7];
#if defined(__ARM_ARCH_7M__) || defined(__ARM_ARCH_7EM__)
    r[5] = SCB_CFSR;
    r[6] = SCB_HFSR;
#else
    r[5] = 0;
    r[6] = 0;
#endif
    r[FAULT_STREAK] = streak;
    for (uint32_t i = FAULT_STREAK + 1u; i + 1u < FAULT_WORDS; i++)
        r[i] = 0;
    r[FAULT_WORDS - 1u] = fault_check(r);
    board_fault_stop();
    for (;;) {
    }
}

/* The frame is on the stack the faulting code used (EXC_RETURN bit 2: 0 main, 1 process).
 * Thumb-1 only, so the same code runs on ARMv6-M. A fault whose frame could not be stacked
 * (a stack overflow past RAM) faults again here: lockup, with no record. */
__attribute__((naked)) void HardFault_Handler(void)
{
    __asm__ volatile(
        "movs r0, #4\n"
        "mov r1, lr\n"
        "tst r0, r1\n"
        "beq 1f\n"
        "mrs r0, psp\n"
        "b 2f\n"
        "1: mrs r0, msp\n"
        "2: ldr r1, =board_fault_save\n"
        "bx r1\n"
        ".ltorg\n");
}

/* A board without a debugger: start again, so the next host can read the record. */
__attribute__((weak)) void board_fault_stop(void)
{
    __asm__ volatile("dsb" ::: "memory");
    SCB_AIRCR = 0x05FA0004u;            /* VECTKEY, SYSRESETREQ */
    __asm__ volatile("dsb" ::: "memory");
    for (;;) {
    }
}
