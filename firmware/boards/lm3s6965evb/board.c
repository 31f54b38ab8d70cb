/* Fixel on the Stellaris LM3S6965 EVB (QEMU -M lm3s6965evb, Cortex-M3, or -cpu cortex-m0 for
 * the M0 build): the shared device loop (firmware/app) over a register-level hal:
 *   link   UART0 (PL011) with an RX interrupt into a ring buffer,
 *   clock  SysTick at the core clock (stage times in STATS; exact instruction counts under
 *          QEMU -icount shift=0: one tick is 80 instructions at 12.5 MHz),
 *   panel  the SSD0323 128x64 4-bit OLED on SSI0 (PL022) with D/C# on PC7, through the
 *          shared driver firmware/drivers/ssd0323.c. */
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "board_app.h"
#include "board_cfg.h"
#include "fixel/app.h"
#include "fixel/hal_bus.h"
#include "fixel/drivers/ssd0323.h"
#include "uart_ring.h"
#include "uart_tx.h"

/* ------------------------------------------------------------------ clock gates */
/* Enables the clocks of the modules in rcgc1 and rcgc2 and waits until they may be used. The
 * Stellaris data sheets (LM3S6965: SPMS144I) say it of each module: "There must be a delay
 * of 3 system clocks after the <module> clock is enabled before any <module> registers are
 * accessed."
 * TI's Stellaris examples read RCGC2 back once ("a dummy read to insert a few cycles").
 * Here it is read twice: the reads cannot pass the write to the same peripheral, and the
 * bus carries at most one transfer a clock, so the first access to a module comes at least
 * 3 clocks after the write that enabled it, however the core pipelines the three
 * (host/tests/test_fw_lm3s_clock_gates.py checks the order on both builds). */
static void clocks_enable(uint32_t rcgc1, uint32_t rcgc2)
{
    SYSCTL_RCGC1 |= rcgc1;
    SYSCTL_RCGC2 |= rcgc2;
    (void)SYSCTL_RCGC2;
    (void)SYSCTL_RCGC2;
}

/* ------------------------------------------------------------------ UART0 link */
static board_ring_t uart_rx;

void IRQ5_Handler(void)
{
    while (!(UART_FR & UART_FR_RXFE)) {
        if (board_ring_full(&uart_rx)) {
            UART_IMSC = 0;                 /* hold the rest in the FIFO: back-pressure */
            return;
        }
        uint32_t d = UART_DR;
        if (d & UART_DR_OE)
            uart_rx.lost++;
        board_ring_put(&uart_rx, (uint8_t)d);
    }
    UART_ICR = UART_INT_RX | UART_INT_RT;
}

static size_t link_read(void *ctx, uint8_t *buf, size_t n)
{
    (void)ctx;
    size_t k = board_ring_read(&uart_rx, buf, n);
    if (!board_ring_full(&uart_rx))
        UART_IMSC = UART_INT_RX | UART_INT_RT;
    return k;
}

/* A stuck UART0 drops the frame instead of hanging the loop (uart_tx.h). With the FIFO full,
 * TXFF clears within one character time (1080 cycles at 115200 baud and 12.5 MHz); a wait
 * gives up after a longest frame's time, PROTO_WIRE_BYTES(1024) = 1044 characters (about
 * 90 ms, 1.1 M polls), and a stalled link waits 4 characters for its first byte. */
board_uart_tx_t board_uart_tx;
#define UART_BAUD 115200u
#define UART_FRAME_SPIN BOARD_UART_FRAME_SPIN(LM3S_CPU_HZ, UART_BAUD, BOARD_MAX_PAYLOAD)
#define UART_STALL_SPIN BOARD_UART_SPIN(LM3S_CPU_HZ, UART_BAUD, BOARD_UART_STALL_CHARS)

static size_t link_write(void *ctx, const uint8_t *buf, size_t n)
{
    (void)ctx;
    return board_uart_send(&board_uart_tx, &UART_FR, UART_FR_TXFF, 0u, &UART_DR, buf, n,
                           UART_FRAME_SPIN, UART_STALL_SPIN);
}

static uint32_t link_lost(void *ctx)
{
    (void)ctx;
    return uart_rx.lost;
}

static void uart_init(void)
{
    clocks_enable(1u, 1u);                 /* UART0; GPIOA: PA0/PA1 are U0RX/U0TX */
    GPIO_AFSEL(GPIOA_BASE) |= 0x03u;
    GPIO_DEN(GPIOA_BASE) |= 0x03u;
    UART_CR = 0;
    UART_IBRD = 6;                         /* 115200 baud at 12.5 MHz: 6 + 51/64 */
    UART_FBRD = 51;
    UART_LCRH = 0x70;                      /* 8N1, FIFOs on */
    UART_IFLS = 0;                         /* RX interrupt at 1/8 full, timeout for the rest */
    UART_IMSC = UART_INT_RX | UART_INT_RT;
    UART_CR = 0x301;                       /* RX, TX, UART enable */
    board_irq_enable(UART0_IRQ);
}

/* ------------------------------------------------------------------ SSI0 bus to the OLED */
static hal_bus_t oled_bus;

/* A status bit that never comes (SSI0's clock gated off, the PL022 wedged or disabled) must
 * not hang the device, so each wait for one is bounded. SSI0 runs at 12.5 MHz / CPSR 2 =
 * 6.25 MHz, so a byte is 8 bit clocks, 16 core cycles; with one byte in flight TNF is set
 * at once and RNE comes within one byte time. A poll takes at least one cycle, so
 * SSI_SPIN_MAX polls are at least 64 byte times, a margin of 64 over the longest wait.
 * Giving up costs one bound, about 1024 * 6 cycles (0.5 ms), not one a byte: the send stops
 * at the first wait that fails, so the longest transfer (the 64-byte rows of a band, or
 * the RAM clear at init) ends early instead of hanging. The bus then returns HAL_BUS_EIO and
 * the driver counts the flush in its errors (or the init fails: board_panel_init_result). */
#define SSI_BYTE_CYCLES 16u
#define SSI_SPIN_MAX (64u * SSI_BYTE_CYCLES)

static int ssi_wait(uint32_t bit)
{
    for (uint32_t spin = SSI_SPIN_MAX; !(SSI_SR & bit); )
        if (--spin == 0)
            return HAL_BUS_EIO;
    return HAL_BUS_OK;
}

static int ssi_send(const uint8_t *bytes, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++) {
        if (ssi_wait(SSI_SR_TNF) != HAL_BUS_OK)
            return HAL_BUS_EIO;
        SSI_DR = bytes[i];
        if (ssi_wait(SSI_SR_RNE) != HAL_BUS_OK)
            return HAL_BUS_EIO;
        (void)SSI_DR;                      /* drain RX: the PL022 stalls when it is full */
    }
    return HAL_BUS_OK;
}

static int bus_cmd(void *ctx, const uint8_t *bytes, uint32_t n)
{
    (void)ctx;
    GPIOC_PC7 = 0;                         /* D/C# low: command */
    return ssi_send(bytes, n);
}

static int bus_data(void *ctx, const uint8_t *bytes, uint32_t n)
{
    GPIOC_PC7 = 0x80u;                     /* D/C# high: data */
    int rc = ssi_send(bytes, n);
    if (rc == HAL_BUS_OK)
        hal_bus_ready((hal_bus_t *)ctx);   /* synchronous: the buffer is free again */
    return rc;                             /* an error: hal_bus_data completes it */
}

static const hal_bus_ops_t ssi_bus_ops = {bus_cmd, bus_data, NULL, NULL};

static void ssi_init(void)
{
    clocks_enable(1u << 4,                 /* SSI0 */
                  (1u << 0) | (1u << 2));  /* GPIOA (SSI pins PA2-PA5), GPIOC (D/C#) */
    GPIO_AFSEL(GPIOA_BASE) |= 0x3Cu;
    GPIO_DEN(GPIOA_BASE) |= 0x3Cu;
    GPIO_DIR(GPIOC_BASE) |= 0x80u;
    GPIO_DEN(GPIOC_BASE) |= 0x80u;
    SSI_CR1 = 0;
    SSI_CPSR = 2;
    SSI_CR0 = 0xC7u;                       /* SPI mode 3, 8-bit frames */
    SSI_CR1 = 2;                           /* enable, master */
    hal_bus_init(&oled_bus, &ssi_bus_ops, &oled_bus);
}

/* ------------------------------------------------------------------ clock */
static uint32_t clock_ticks(void *ctx)
{
    (void)ctx;
    return board_cycles();
}

/* ------------------------------------------------------------------ the loop */
/* Everything the device loop needs, sized for 64 KB of RAM (checked at start-up). */
#define APP_MEM_BYTES BOARD_APP_MEM_BYTES
static uint8_t app_mem[APP_MEM_BYTES] __attribute__((aligned(8)));
static fxl_app_t app;
static ssd0323_t oled;

int main(void)
{
    board_systick_start();
    uart_init();
    if (!board_fault_safe_mode()) {       /* faults in a row: no panel (cortexm.h) */
        ssi_init();
        board_panel_init_result(ssd0323_init(&oled, &oled_bus));
    }
    board_irq_on();

    fxl_app_config_t cfg;
    fxl_app_config_defaults(&cfg);
    cfg.link.read = link_read;
    cfg.link.write = link_write;
    cfg.link.lost = link_lost;
    cfg.link.rx_capacity = BOARD_RING_BYTES + UART_FIFO_BYTES;
    cfg.clock.ticks = clock_ticks;
    cfg.clock.hz = LM3S_CPU_HZ;
    board_app_limits(&cfg);
    cfg.panel.flush = ssd0323_flush;
    cfg.panel.flush_user = &oled;
    cfg.panel.errors = &oled.errors;       /* STATS panel_errors */
    cfg.session_seed = (uint16_t)(board_cycles() ^ 0x5A17u);

    board_run_app(&app, &cfg, app_mem, sizeof app_mem);
}
