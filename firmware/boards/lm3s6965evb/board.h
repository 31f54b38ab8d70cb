/* Stellaris LM3S6965 EVB (QEMU -M lm3s6965evb): register map of what the port uses. */
#ifndef BOARD_LM3S6965EVB_H
#define BOARD_LM3S6965EVB_H

#include "cortexm.h"

#define LM3S_CPU_HZ 12500000u         /* reset clock as QEMU models it (SysTick rate) */

/* System control: clock gates. */
#define SYSCTL_RCGC1 BOARD_REG32(0x400FE104u)   /* bit 0 UART0, bit 4 SSI0 */
#define SYSCTL_RCGC2 BOARD_REG32(0x400FE108u)   /* bit 0 GPIOA, bit 2 GPIOC */

/* GPIO ports (PL061 with Stellaris extensions). */
#define GPIOA_BASE 0x40004000u
#define GPIOC_BASE 0x40006000u
#define GPIO_DIR(b)   BOARD_REG32((b) + 0x400u)
#define GPIO_AFSEL(b) BOARD_REG32((b) + 0x420u)
#define GPIO_DEN(b)   BOARD_REG32((b) + 0x51Cu)
/* Masked data register of PC7 alone (address bits 9:2 select the pins written). */
#define GPIOC_PC7 BOARD_REG32(GPIOC_BASE + (0x80u << 2))

/* UART0: PL011. */
#define UART0_BASE 0x4000C000u
#define UART_DR   BOARD_REG32(UART0_BASE + 0x000u)
#define UART_FR   BOARD_REG32(UART0_BASE + 0x018u)
#define UART_IBRD BOARD_REG32(UART0_BASE + 0x024u)
#define UART_FBRD BOARD_REG32(UART0_BASE + 0x028u)
#define UART_LCRH BOARD_REG32(UART0_BASE + 0x02Cu)
#define UART_CR   BOARD_REG32(UART0_BASE + 0x030u)
#define UART_IFLS BOARD_REG32(UART0_BASE + 0x034u)
#define UART_IMSC BOARD_REG32(UART0_BASE + 0x038u)
#define UART_ICR  BOARD_REG32(UART0_BASE + 0x044u)
#define UART_FR_RXFE (1u << 4)
#define UART_FR_TXFF (1u << 5)
#define UART_DR_OE   (1u << 11)
#define UART_INT_RX  (1u << 4)
#define UART_INT_RT  (1u << 6)
#define UART0_IRQ 5u
#define UART_FIFO_BYTES 16u

/* SSI0: PL022, wired to the SSD0323 OLED; D/C# is PC7. */
#define SSI0_BASE 0x40008000u
#define SSI_CR0  BOARD_REG32(SSI0_BASE + 0x000u)
#define SSI_CR1  BOARD_REG32(SSI0_BASE + 0x004u)
#define SSI_DR   BOARD_REG32(SSI0_BASE + 0x008u)
#define SSI_SR   BOARD_REG32(SSI0_BASE + 0x00Cu)
#define SSI_CPSR BOARD_REG32(SSI0_BASE + 0x010u)
#define SSI_SR_TNF (1u << 1)
#define SSI_SR_RNE (1u << 2)

#define OLED_WIDTH  128u
#define OLED_HEIGHT 64u

#endif
