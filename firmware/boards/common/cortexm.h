/* Cortex-M core support shared by the board ports: the startup contract, SysTick and
 * semihosting. Register-level, no vendor headers. */
#ifndef BOARD_CORTEXM_H
#define BOARD_CORTEXM_H

#include <stdint.h>

#define BOARD_REG32(addr) (*(volatile uint32_t *)(uintptr_t)(addr))

/* SysTick (ARMv6-M and ARMv7-M). */
#define SYST_CSR BOARD_REG32(0xE000E010u)
#define SYST_RVR BOARD_REG32(0xE000E014u)
#define SYST_CVR BOARD_REG32(0xE000E018u)

/* A vector table entry. The shared table (startup.c) holds the 16 system vectors and the
 * first 8 interrupts (IRQn_Handler, weak); a board needing more places a further array in
 * section .isr_vector.ext, which the linker puts right after it. */
typedef void (*board_vector_t)(void);

/* NVIC: enable external interrupt n (0..31). */
#define NVIC_ISER0 BOARD_REG32(0xE000E100u)
#define NVIC_ISPR0 BOARD_REG32(0xE000E200u)
static inline void board_irq_enable(unsigned n) { NVIC_ISER0 = 1u << n; }
/* Sets external interrupt n (0..31) pending: its handler runs as if the device had asked. */
static inline void board_irq_pend(unsigned n) { NVIC_ISPR0 = 1u << n; }
static inline void board_irq_on(void) { __asm__ volatile("cpsie i" ::: "memory"); }

/* Starts SysTick on the core clock, free running over 24 bits with its interrupt counting
 * wraps, so board_cycles() is a 32-bit count of core clock cycles (under QEMU with -icount,
 * of instructions times a fixed factor). */
void board_systick_start(void);
uint32_t board_cycles(void);

/* Semihosting (ARM "Angel" interface via BKPT 0xAB). Only valid when a debugger or QEMU
 * with -semihosting-config enable=on is attached: otherwise the BKPT faults. */
void board_semihost_write(const char *buf, uint32_t len);   /* to the host's stdout */
void board_semihost_exit(int code);                          /* SYS_EXIT_EXTENDED */

/* startup.c calls main() once .data and .bss are set up, then board_main_returned(status)
 * (weak; the semihosted test runtime exits QEMU with the status). */
void board_main_returned(int code);

#endif
