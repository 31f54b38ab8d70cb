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

/* The last HardFault, kept across a reset (not a power cycle) in the top 48 bytes of RAM,
 * which sections.ld leaves out of the stack and startup.c does not clear. The HardFault
 * handler (startup.c) records it from the exception's stack frame and then calls
 * board_fault_stop(); board_app.c answers FAULT_RECORD (PROTOCOL.md) with it, so a board
 * without a debugger tells the next host that it faulted, and where. */
typedef struct board_fault {
    uint32_t count;             /* faults since power-up or the last clear; 0: none */
    uint32_t pc, lr, xpsr;      /* of the faulting code, from the exception stack frame */
    uint32_t cfsr, hfsr;        /* SCB fault status on ARMv7-M; 0 on ARMv6-M (none there) */
    uint32_t streak;            /* faults in a row: resets by a fault with no host frame
                                   handled in between (board_fault_streak_end) */
} board_fault_t;
/* Copies the record to *out (all 0 when none is kept) and returns its count. */
uint32_t board_fault_get(board_fault_t *out);
void board_fault_clear(void);

/* Safe mode: a board that faulted BOARD_FAULT_SAFE_AFTER times in a row starts without the
 * work that may fault again. board_fault_safe_mode() says so for this start (latched at
 * reset by board_fault_start, from startup.c); a port then skips its panel bring-up, and
 * board_run_app runs the device loop with the panel flush left out, so that the host can
 * read the record. A start in normal mode that handles a host's frame ends the streak
 * (board_fault_streak_end, called by board_run_app); clearing the record ends safe mode at
 * the next reset. */
#define BOARD_FAULT_SAFE_AFTER 3u
void board_fault_start(void);
int board_fault_safe_mode(void);
void board_fault_streak_end(void);
/* What a HardFault ends with once it is recorded; never returns. The default (weak) resets
 * the system (AIRCR.SYSRESETREQ); the semihosted test runtime (syscalls_test.c) ends the
 * QEMU run with status 99 instead, so a crash is never a pass. */
void board_fault_stop(void);

/* The boot record, kept like the fault record across a reset (not a power cycle) in the 16
 * bytes below it: how many starts since it was lost, and the device loop's session of the
 * last start. board_run_app mixes boots and entropy into the session seed and makes the new
 * session differ from the recorded one, so a host always sees a reset (PROTOCOL.md). After
 * a power cycle (the record lost: boots 1, session 0) only the entropy tells two starts
 * apart: SysTick and the records and RAM as found at reset (startup.c). */
typedef struct board_boot {
    uint32_t boots;             /* starts since the record was lost; 1: the first */
    uint32_t entropy;           /* read at reset, before anything is written */
    uint16_t session;           /* the last start's session; 0: not known */
} board_boot_t;
void board_boot_start(uint32_t systick);    /* startup.c, at reset */
void board_boot_get(board_boot_t *out);
void board_boot_session_set(uint16_t session);

/* startup.c calls main() once .data and .bss are set up, then board_main_returned(status)
 * (weak; the semihosted test runtime exits QEMU with the status). */
void board_main_returned(int code);

#endif
