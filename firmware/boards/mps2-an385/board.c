/* Fixel on the ARM MPS2 AN385 (QEMU -M mps2-an385, Cortex-M3, 4 MB RAM): the benchmark board
 * for TFT sizes. The shared device loop (firmware/app) over a register-level hal:
 *   link   CMSDK UART0 with an RX interrupt into a ring buffer,
 *   clock  SysTick at the core clock (25 MHz as QEMU models it: under -icount shift=0 one
 *          tick is 40 instructions),
 *   panel  a 320x240 RGB565 framebuffer in RAM (board_framebuffer), filled by the flush
 *          callback band by band; READBACK returns the same pixels over the link. */
#include <stddef.h>
#include <stdint.h>

#include "cortexm.h"
#include "board_app.h"
#include "board_cfg.h"
#include "fixel/app.h"
#include "uart_ring.h"
#include "uart_tx.h"

#define AN385_CPU_HZ 25000000u

/* CMSDK APB UART0 */
#define UART0_BASE  0x40004000u
#define UART_DATA   BOARD_REG32(UART0_BASE + 0x00u)
#define UART_STATE  BOARD_REG32(UART0_BASE + 0x04u)
#define UART_CTRL   BOARD_REG32(UART0_BASE + 0x08u)
#define UART_INTCLR BOARD_REG32(UART0_BASE + 0x0Cu)
#define UART_BAUDDIV BOARD_REG32(UART0_BASE + 0x10u)
#define UART_STATE_TXFULL (1u << 0)
#define UART_STATE_RXFULL (1u << 1)
#define UART_STATE_RXOVR  (1u << 3)
#define UART_CTRL_TXEN    (1u << 0)
#define UART_CTRL_RXEN    (1u << 1)
#define UART_CTRL_RXIRQ   (1u << 3)
#define UART0_RX_IRQ 0u

#define FB_W 320u
#define FB_H 240u

/* ------------------------------------------------------------------ UART0 link */
static board_ring_t uart_rx;

void IRQ0_Handler(void)
{
    UART_INTCLR = 2u;                          /* RX interrupt */
    while (UART_STATE & UART_STATE_RXFULL) {
        if (board_ring_full(&uart_rx)) {
            UART_CTRL = UART_CTRL_TXEN | UART_CTRL_RXEN;   /* mask RX: back-pressure */
            return;
        }
        if (UART_STATE & UART_STATE_RXOVR) {
            uart_rx.lost++;
            UART_STATE = UART_STATE_RXOVR;     /* write 1 to clear */
        }
        board_ring_put(&uart_rx, (uint8_t)UART_DATA);
    }
}

static size_t link_read(void *ctx, uint8_t *buf, size_t n)
{
    (void)ctx;
    size_t k = board_ring_read(&uart_rx, buf, n);
    if (!(UART_CTRL & UART_CTRL_RXIRQ) && !board_ring_full(&uart_rx)) {
        UART_CTRL = UART_CTRL_TXEN | UART_CTRL_RXEN | UART_CTRL_RXIRQ;
        /* The RX interrupt is an event of the byte's arrival, not a level: the byte the
         * handler left in the UART raises none when it is unmasked. Run the handler. */
        board_irq_pend(UART0_RX_IRQ);
    }
    return k;
}

/* A stuck UART0 drops the frame instead of hanging the loop (uart_tx.h). The CMSDK UART
 * holds one byte: at BAUDDIV 16 (1.5625 Mbaud at 25 MHz) TXFULL clears within one character
 * time, 160 cycles. Under QEMU it stays set while the host does not read (back-pressure). A
 * wait gives up after a longest frame's time, PROTO_WIRE_BYTES(4096) = 4128 characters
 * (0.66 M polls: 26 ms at 25 MHz, longer under QEMU, where a poll is an emulated register
 * read), and a stalled link waits 4 characters for its first byte. */
board_uart_tx_t board_uart_tx;
#define UART_DIV 16u
#define UART_BAUD (AN385_CPU_HZ / UART_DIV)
#define UART_FRAME_SPIN BOARD_UART_FRAME_SPIN(AN385_CPU_HZ, UART_BAUD, BOARD_MAX_PAYLOAD)
#define UART_STALL_SPIN BOARD_UART_SPIN(AN385_CPU_HZ, UART_BAUD, BOARD_UART_STALL_CHARS)

static size_t link_write(void *ctx, const uint8_t *buf, size_t n)
{
    (void)ctx;
    return board_uart_send(&board_uart_tx, &UART_STATE, UART_STATE_TXFULL, 0u, &UART_DATA,
                           buf, n, UART_FRAME_SPIN, UART_STALL_SPIN);
}

static uint32_t link_lost(void *ctx)
{
    (void)ctx;
    return uart_rx.lost;
}

static void uart_init(void)
{
    UART_BAUDDIV = UART_DIV;
    UART_CTRL = UART_CTRL_TXEN | UART_CTRL_RXEN | UART_CTRL_RXIRQ;
    board_irq_enable(UART0_RX_IRQ);
}

/* ------------------------------------------------------------------ the RAM panel */
/* RGB565, low byte first: what the tests read with pmemsave and compare with READBACK. */
uint8_t board_framebuffer[FB_W * FB_H * 2u] __attribute__((aligned(4)));

static void fb_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    (void)user;
    if (rect->w <= 0 || rect->h <= 0 || rect->x < 0 || rect->y < 0 ||
        rect->x + rect->w > (int)FB_W || rect->y + rect->h > (int)FB_H)
        return;
    uint32_t n = (uint32_t)rect->w * 2u;
    for (int y = 0; y < rect->h; y++) {
        const uint8_t *src = pixels + (uint32_t)y * stride;
        uint8_t *dst = board_framebuffer + ((uint32_t)(rect->y + y) * FB_W + (uint32_t)rect->x) * 2u;
        for (uint32_t i = 0; i < n; i++)
            dst[i] = src[i];
    }
}

static uint32_t clock_ticks(void *ctx)
{
    (void)ctx;
    return board_cycles();
}

/* ------------------------------------------------------------------ the loop */
#define APP_MEM_BYTES BOARD_APP_MEM_BYTES
static uint8_t app_mem[APP_MEM_BYTES] __attribute__((aligned(8)));
static fxl_app_t app;

int main(void)
{
    board_systick_start();
    uart_init();
    board_irq_on();

    fxl_app_config_t cfg;
    fxl_app_config_defaults(&cfg);
    cfg.link.read = link_read;
    cfg.link.write = link_write;
    cfg.link.lost = link_lost;
    cfg.link.rx_capacity = BOARD_RING_BYTES + 1u;   /* ring + the UART's one-byte buffer */
    cfg.clock.ticks = clock_ticks;
    cfg.clock.hz = AN385_CPU_HZ;
    board_app_limits(&cfg);
    cfg.panel.flush = fb_flush;
    cfg.panel.flush_user = NULL;
    cfg.session_seed = (uint16_t)(board_cycles() ^ 0xA385u);

    board_run_app(&app, &cfg, app_mem, sizeof app_mem);
}
