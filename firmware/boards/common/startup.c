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
    uint32_t *src = __data_load, *dst = __data_start;
    while (dst < __data_end)
        *dst++ = *src++;
    for (dst = __bss_start__; dst < __bss_end__; dst++)
        *dst = 0;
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

/* A fault ends a semihosted test run with a distinct exit code; without semihosting the
 * BKPT itself faults again and QEMU stops (lockup), so a crash is never a pass. */
void HardFault_Handler(void)
{
    board_semihost_write("HardFault\n", 10);
    board_semihost_exit(99);
    for (;;) {
    }
}
