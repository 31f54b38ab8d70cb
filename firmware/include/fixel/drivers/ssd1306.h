/* SSD1306 monochrome OLED, over I2C or SPI: the hal bus hides which (an I2C bus prefixes
 * command bytes with 0x00 and data bytes with 0x40; a 4-wire SPI bus drives D/C#).
 *
 *   ssd1306_t oled;
 *   ssd1306_config_t cfg;
 *   ssd1306_config_128x64(&cfg);               // or 128x32, 64x48, 64x32, 72x40
 *   ssd1306_init(&oled, &bus, &cfg);
 *   target.flush = ssd1306_flush; target.flush_user = &oled;
 *
 * The controller has 128 columns (segments) by 64 rows (COM lines) of RAM. Smaller glass is
 * wired to the middle of it, so a module's config names where its picture sits:
 *
 *   module  col_offset  mux  COM pins  as sent by
 *   128x64   0          64   0x12      (the datasheet's reference module)
 *   128x32   0          32   0x02      u8g2 u8x8_d_ssd1306_128x32.c
 *   64x48   32          48   0x12      u8g2 u8x8_d_ssd1306_64x48.c (default_x_offset 32)
 *   64x32   32          48   0x12      u8g2 u8x8_d_ssd1306_64x32.c, _noname (x_offset 32);
 *                                      its _1f modules scan 32 lines: set cfg.mux = 32
 *   72x40   28          40   0x12      u8g2 u8x8_d_ssd1306_72x40.c (default_x_offset 28)
 *
 * (olikraus/u8g2, csrc/; MicroPython's drivers/display/ssd1306.py picks DAh 0x02 only for
 * glass more than twice as wide as high, 128x32 and 96x16, "tested with a 64x32 display
 * which did not work before"; it also writes a 64x48 WeMos shield from column 32.) The
 * offsets are symmetric (32 + 64 + 32 = 28 + 72 + 28 = 128), so they hold with either
 * segment remap. Page addressing has no column window to move the origin with, so the
 * offset goes into every flush's column address.
 *
 * Rows need no offset on these modules: with C8h the first scanned row, RAM row start_line,
 * is COM[mux-1], the glass's top row. A glass on other COM lines is framed with mux and
 * start_line (40h-7Fh: the RAM row on the first scanned line), e.g. mux 64 and start_line 48
 * for the 64x32 glass above; D3h (display offset) stays 0.
 *
 * Pixels are FXL_FMT_MONO1, which is the controller's own page layout, so a flush copies
 * nothing. Per page of a dirty rectangle it sends, in page addressing mode,
 *   B0+page, 0x00 | (c & 15), 0x10 | (c >> 4)    with c = col_offset + x; 3 command bytes
 * and then w data bytes. Rectangles are whole pages (8 rows) as the renderer makes them.
 *
 * Not sent: 0xAD 0x30 (internal IREF), which u8g2 and MicroPython send for 72x40 modules;
 * the SSD1306 datasheet does not list it (the SSD1315's does).
 */
#ifndef FIXEL_DRIVERS_SSD1306_H
#define FIXEL_DRIVERS_SSD1306_H

#include <stdint.h>

#include "fixel/hal_bus.h"
#include "fixel/render.h"

typedef struct ssd1306_config {
    uint16_t width, height;   /* the glass: width + col_offset <= 128; height 8..64, whole pages */
    uint8_t col_offset;       /* RAM column (SEG after A1h remap) of the glass's left column */
    uint8_t mux;              /* COM lines scanned (A8h + 1): 16..64, at least height */
    uint8_t start_line;       /* 40h + n: RAM row on the first scanned line, 0..63 */
    uint8_t com_pins;         /* DAh: 0x12 alternative COM pins, 0x02 sequential */
} ssd1306_config_t;

void ssd1306_config_128x64(ssd1306_config_t *cfg);
void ssd1306_config_128x32(ssd1306_config_t *cfg);
void ssd1306_config_64x48(ssd1306_config_t *cfg);
void ssd1306_config_64x32(ssd1306_config_t *cfg);
void ssd1306_config_72x40(ssd1306_config_t *cfg);

typedef struct ssd1306 {
    hal_bus_t *bus;
    uint16_t width, height;   /* the glass */
    uint8_t col_offset;
    uint8_t cmd[3];
    uint32_t bytes_sent;      /* init, then the command and pixel bytes of whole flushes */
    uint32_t flushes;         /* flushes the bus took whole (not rejected or cut short) */
    uint32_t rejected;        /* rectangles not on page boundaries, or NULL pixels */
    uint32_t errors;          /* flushes cut short by a bus error (an I2C NACK) or a timeout
                                 (these count here alone, also a last page that timed out) */
} ssd1306_t;

/* Display off, clock, multiplex, offset, start line, charge pump, page addressing, segment
 * and COM remap (as the common modules are wired), COM pins, contrast, precharge, VCOMH
 * (DBh 20h, 0.77 VCC: the datasheet's reset value), display on.
 * Returns HAL_BUS_OK, HAL_BUS_EIO for a config outside the limits above or a bus error, or
 * HAL_BUS_ETIMEDOUT when the bus gave up waiting for a transfer. */
int ssd1306_init(ssd1306_t *oled, hal_bus_t *bus, const ssd1306_config_t *cfg);

/* fxl_flush_fn: user is an ssd1306_t. pixels points at byte [page(rect.y) * ... + rect.x]
 * of the MONO1 band; stride is the band's row_bytes (its width).
 * A bus error stops the flush at the transfer that failed: ssd1306_flush_start returns it,
 * both count it in errors, and the flush completes (on_done) all the same. A transfer
 * the bus gave up (HAL_BUS_ETIMEDOUT, hal_bus.h) is such an error, also the last one, which
 * the flush function waits for. */
void ssd1306_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride);
int ssd1306_flush_start(ssd1306_t *oled, const fxl_rect_t *rect, const uint8_t *pixels,
                        uint32_t stride);

#endif
