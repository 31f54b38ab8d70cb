/* Template of a Fixel board port: copy this folder, fill in every function marked PORT, and
 * register the board in its board.mk. Everything above the hal (protocol, scene store,
 * renderer, panel drivers) is shared and already tested; a port is only this file, its
 * limits (board_cfg.h), a linker script and the build line.
 *
 * What a port provides:
 *   link   bytes in and out (a UART, USB CDC): link_read never blocks, link_write may;
 *          rx_capacity is what the receive path holds between two polls (ring + FIFO), which
 *          is the protocol's credit window.
 *   clock  a free-running 32-bit tick counter and its rate (SysTick: board_cycles()).
 *   bus    command and data bytes to the panel controller (SPI with D/C#, I2C, parallel);
 *          data may be asynchronous (DMA) if the bus calls hal_bus_ready() when done; an
 *          idle hook that gives up after a deadline bounds the wait for it (hal_bus.h).
 *   panel  a driver from firmware/drivers/ (ssd0323, ssd1306, st7789, ili9341) bound to the
 *          bus, and the panel's size, format and band height.
 * main() ends in board_run_app (../common/board_app.c), as every port's does: it starts the
 * device loop, answers FAULT_RECORD with the last HardFault (PROTOCOL.md) and says so over
 * the link when the loop does not fit its memory.
 * The lm3s6965evb and mps2-an385 folders are complete examples that run under QEMU. */
#include <stddef.h>
#include <stdint.h>

#include "board_app.h"
#include "board_cfg.h"
#include "cortexm.h"
#include "fixel/app.h"
#include "fixel/hal_bus.h"

/* ------------------------------------------------------------------ link (PORT) */
static size_t link_read(void *ctx, uint8_t *buf, size_t n)
{
    (void)ctx; (void)buf; (void)n;
    return 0;          /* PORT: copy received bytes from the RX ring buffer */
}

static size_t link_write(void *ctx, const uint8_t *buf, size_t n)
{
    (void)ctx; (void)buf;
    return n;          /* PORT: send each byte, bounded: board_uart_send (../common/uart_tx.h) */
}

/* ------------------------------------------------------------------ panel bus (PORT) */
static hal_bus_t panel_bus;

static int bus_cmd(void *ctx, const uint8_t *bytes, uint32_t n)
{
    (void)ctx; (void)bytes; (void)n;
    return HAL_BUS_OK; /* PORT: D/C# low, send the bytes, wait until sent */
}

static int bus_data(void *ctx, const uint8_t *bytes, uint32_t n)
{
    (void)bytes; (void)n;
    /* PORT: D/C# high, send (or start a DMA and call hal_bus_ready from its interrupt) */
    hal_bus_ready((hal_bus_t *)ctx);
    return HAL_BUS_OK;
}

static const hal_bus_ops_t bus_ops = {bus_cmd, bus_data, NULL, NULL};

static void panel_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels,
                        uint32_t stride)
{
    /* PORT: call the panel driver's flush (st7789_flush, ssd1306_flush, ...) */
    (void)user; (void)rect; (void)pixels; (void)stride;
}

static uint32_t clock_ticks(void *ctx)
{
    (void)ctx;
    return board_cycles();
}

/* ------------------------------------------------------------------ the loop */
static uint8_t app_mem[BOARD_APP_MEM_BYTES] __attribute__((aligned(8)));
static fxl_app_t app;

int main(void)
{
    board_systick_start();
    hal_bus_init(&panel_bus, &bus_ops, &panel_bus);   /* PORT: clocks, pins, UART, SPI first */
    if (!board_fault_safe_mode()) {
        /* PORT: the panel driver's init, skipped after faults in a row; its result tells
         * board_run_app whether the panel may be driven:
         * board_panel_init_result(st7789_init(&lcd, &panel_bus, &lcd_cfg)); */
    }

    fxl_app_config_t cfg;
    fxl_app_config_defaults(&cfg);
    cfg.link.read = link_read;
    cfg.link.write = link_write;
    cfg.link.rx_capacity = 16;            /* PORT */
    cfg.clock.ticks = clock_ticks;
    cfg.clock.hz = 16000000u;             /* PORT: core clock */
    board_app_limits(&cfg);               /* PORT: in board_cfg.h */
    cfg.panel.flush = panel_flush;
    /* PORT: the driver's count of failed flushes, so the host sees them (STATS panel_errors):
     * cfg.panel.errors = &lcd.errors; */
    cfg.session_seed = (uint16_t)board_cycles();

    /* Starts the device loop and adds FAULT_RECORD (the last HardFault, ../common); never
     * returns. */
    board_run_app(&app, &cfg, app_mem, sizeof app_mem);
}
