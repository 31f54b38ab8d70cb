/* MIPI DCS panels (ST7789, ILI9341): the part they share.
 *
 * Both take CASET (0x2A) and RASET (0x2B) windows of big-endian 16-bit start/end addresses,
 * then RAMWR (0x2C) and RGB565 pixels, two bytes each, high byte first. A flush sends
 *   CASET + 4, RASET + 4, RAMWR   (3 command bytes and 8 parameter bytes)
 * and then exactly w * h * 2 pixel bytes: nothing outside the dirty rectangle.
 *
 * Pixels in FXL_FMT_RGB565_BE go to the bus straight from the band (no copy, so a DMA bus
 * reads the band directly); FXL_FMT_RGB565_LE is byte-swapped through the caller's scratch
 * buffer (dcs_scratch_bytes), in two halves so one half converts while the other is sent.
 */
#ifndef FIXEL_DRIVERS_DCS_H
#define FIXEL_DRIVERS_DCS_H

#include <stdint.h>

#include "fixel/hal_bus.h"
#include "fixel/render.h"

#define DCS_SWRESET 0x01u
#define DCS_SLPOUT  0x11u
#define DCS_NORON   0x13u
#define DCS_INVOFF  0x20u
#define DCS_INVON   0x21u
#define DCS_DISPOFF 0x28u
#define DCS_DISPON  0x29u
#define DCS_CASET   0x2Au
#define DCS_RASET   0x2Bu
#define DCS_RAMWR   0x2Cu
#define DCS_MADCTL  0x36u
#define DCS_COLMOD  0x3Au

/* MADCTL bits */
#define DCS_MADCTL_MY  0x80u  /* mirror rows */
#define DCS_MADCTL_MX  0x40u  /* mirror columns */
#define DCS_MADCTL_MV  0x20u  /* exchange rows and columns (landscape) */
#define DCS_MADCTL_BGR 0x08u  /* panel colour filter order BGR */

#define DCS_COLMOD_RGB565 0x55u

/* Frame memory of the ST7789V and ILI9341: 240 columns (sources) by 320 rows (gates). */
#define DCS_RAM_COLS 240u
#define DCS_RAM_ROWS 320u

typedef struct dcs_config {
    uint16_t width, height;         /* visible size in the chosen orientation */
    uint16_t col_offset, row_offset;/* visible area's origin in controller RAM addresses */
    uint8_t madctl;                 /* DCS_MADCTL_* */
    uint8_t invert;                 /* 1: INVON (IPS ST7789 modules) */
    uint8_t format;                 /* FXL_FMT_RGB565_BE or FXL_FMT_RGB565_LE */
    uint8_t *scratch;               /* FXL_FMT_RGB565_LE only: dcs_scratch_bytes(width) */
    uint32_t scratch_bytes;
} dcs_config_t;

typedef struct dcs_panel {
    hal_bus_t *bus;
    dcs_config_t cfg;
    uint8_t param[8];               /* window parameters, kept until sent */
    uint32_t bytes_sent;            /* command + parameter + pixel bytes since init, of the
                                       commands and flushes the bus took whole */
    uint32_t flushes;               /* flushes sent whole (not rejected or cut short) */
    uint32_t rejected;              /* flushes dropped: bad rectangle or format */
    uint32_t errors;                /* flushes cut short by a bus error or a timeout (these
                                       count here alone, also a last transfer that timed
                                       out in dcs_flush) */
} dcs_panel_t;

/* Scratch needed to convert FXL_FMT_RGB565_LE rows of this width (two row halves). */
uint32_t dcs_scratch_bytes(uint16_t width);

/* Starts a flush of one rectangle: returns once its last transfer has been started; the
 * bus's on_done (hal_bus_set_done) fires when that transfer completes. The rectangle is
 * clipped to the panel. pixels points at the rectangle's first pixel, stride is the byte
 * distance between its rows (fxl_flush_fn). Returns HAL_BUS_OK or an error; after an error
 * nothing more is sent, on_done still fires once, so a flush always completes, and errors
 * counts it (dcs_flush drops the return value, so errors is where a port sees it). */
int dcs_flush_start(dcs_panel_t *p, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride);

/* fxl_flush_fn: user is a dcs_panel_t (or st7789_t / ili9341_t). Waits for the last
 * transfer, since the renderer reuses its band as soon as flush returns; a last transfer
 * the bus gave up (HAL_BUS_ETIMEDOUT, hal_bus.h) counts in errors too. */
void dcs_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride);

/* Sends one command with parameters (for init sequences), and waits for the parameters:
 * HAL_BUS_OK, or the bus's error (HAL_BUS_EIO, HAL_BUS_ETIMEDOUT). */
int dcs_command(dcs_panel_t *p, uint8_t cmd, const uint8_t *params, uint32_t n);

/* Runs a table of {cmd, nparams, params..., delay_ms} entries ending with cmd 0 and
 * nparams 0xFF. Internal to the drivers. */
int dcs_run_table(dcs_panel_t *p, const uint8_t *table);

/* Common checks and state set-up. */
int dcs_setup(dcs_panel_t *p, hal_bus_t *bus, const dcs_config_t *cfg);

/* A driver's init: dcs_setup, then the visible area checked against the controller RAM
 * (width + col_offset <= 240 and height + row_offset <= 320; 320 and 240 with MADCTL MV,
 * which exchanges them), then table (dcs_run_table) run with cfg->madctl
 * written at table[madctl_at] and INVON or INVOFF (cfg->invert) at table[inv_at]. */
int dcs_init(dcs_panel_t *p, hal_bus_t *bus, const dcs_config_t *cfg, uint8_t *table,
             uint32_t madctl_at, uint32_t inv_at);

#endif
