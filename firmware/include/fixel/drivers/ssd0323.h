/* SSD0323 128x64 16-level gray OLED (the LM3S6965 EVB's OSRAM Pictiva panel, also emulated
 * by QEMU's lm3s6965evb machine) over the hal bus.
 *
 * Pixels are FXL_FMT_GRAY4, high nibble = left pixel, which is the controller's own byte
 * format. Columns are addressed in bytes of two pixels, so a rectangle with an odd left or
 * right edge is widened to the byte that holds it. Per rectangle it sends
 *   0x15 c0 c1, 0x75 r0 r1        6 command bytes (columns in bytes, rows in pixels)
 * and then (c1 - c0 + 1) * h data bytes: one transfer when the rows are contiguous,
 * one per row otherwise. Nothing is copied.
 */
#ifndef FIXEL_DRIVERS_SSD0323_H
#define FIXEL_DRIVERS_SSD0323_H

#include <stdint.h>

#include "fixel/hal_bus.h"
#include "fixel/render.h"

typedef struct ssd0323 {
    hal_bus_t *bus;
    uint16_t width, height;   /* 128 x 64 */
    uint8_t cmd[6];
    uint32_t bytes_sent;      /* init, then the command and pixel bytes of whole flushes */
    uint32_t flushes;         /* flushes the bus took whole (not rejected or cut short) */
    uint32_t rejected;
    uint32_t errors;          /* flushes cut short by a bus error or a timeout (these count
                                 here alone, also a last transfer that timed out) */
} ssd0323_t;

/* Display off, remap, start line, offset, normal mode, multiplex, phase, row period, clock,
 * VCOMH, precharge, contrast, then clears the RAM (width x 80 rows: the controller has 80)
 * and turns the display on. Returns HAL_BUS_OK or the bus's error (HAL_BUS_EIO,
 * HAL_BUS_ETIMEDOUT). */
int ssd0323_init(ssd0323_t *oled, hal_bus_t *bus);

/* fxl_flush_fn: user is an ssd0323_t. pixels points at the byte that holds pixel rect.x
 * of the rectangle's first row; stride is the band's row_bytes.
 * A bus error stops the flush at the transfer that failed: ssd0323_flush_start returns it,
 * both count it in errors, and the flush completes (on_done) all the same. A transfer
 * the bus gave up (HAL_BUS_ETIMEDOUT, hal_bus.h) is such an error, also the last one, which
 * the flush function waits for. */
void ssd0323_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride);
int ssd0323_flush_start(ssd0323_t *oled, const fxl_rect_t *rect, const uint8_t *pixels,
                        uint32_t stride);

#endif
