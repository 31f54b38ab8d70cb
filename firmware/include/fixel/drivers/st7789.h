/* ST7789 RGB565 TFT (240x240 and 240x320 modules) over the hal bus.
 *
 *   st7789_t lcd;
 *   st7789_config_t cfg;
 *   st7789_config_240x240(&cfg);               // or st7789_config_240x320
 *   st7789_init(&lcd, &bus, &cfg);              // SWRESET, SLPOUT, COLMOD, MADCTL, INVON, DISPON
 *   target.flush = st7789_flush; target.flush_user = &lcd;
 *
 * The controller's RAM is 240 columns by 320 rows and a module's glass shows part of it: a
 * 240x240 module rows 0..239, a 135x240 one columns 52..186 and rows 40..279. Turning the
 * picture changes MADCTL, exchanges width and height for 90 and 270 degrees, and moves the
 * offsets: MX and MY mirror the physical column and row after MV's exchange, so a mirrored
 * axis needs the margin at the far end of the RAM. st7789_config_rotate does all three:
 *
 *   turns  MADCTL    size     240x240 offsets (col, row)   135x240 offsets
 *   0      0         w x h    0, 0                          52, 40
 *   1      MX|MV     h x w    0, 0                          40, 53
 *   2      MX|MY     w x h    0, 80                         53, 40
 *   3      MV|MY     h x w    80, 0                         40, 52
 *
 * See fixel/drivers/dcs.h for the bytes a flush sends.
 */
#ifndef FIXEL_DRIVERS_ST7789_H
#define FIXEL_DRIVERS_ST7789_H

#include "fixel/drivers/dcs.h"

typedef dcs_config_t st7789_config_t;
typedef dcs_panel_t st7789_t;

void st7789_config_240x240(st7789_config_t *cfg);
void st7789_config_240x320(st7789_config_t *cfg);
void st7789_config_135x240(st7789_config_t *cfg);   /* 1.14" IPS: offsets 52, 40 */

/* Turns the picture of a portrait config from st7789_config_* quarter_turns x 90 degrees
 * clockwise on the glass (0..3; 1: the picture's top edge along the glass's right edge):
 * MADCTL (its BGR bit kept), width and height, and the offsets, as in the table above.
 * Call it once, on a config that is still in portrait. */
void st7789_config_rotate(st7789_config_t *cfg, uint8_t quarter_turns);

/* Resets and configures the controller, then turns the display on. The delays (SWRESET
 * 150 ms, SLPOUT 120 ms, DISPON 20 ms) go through the bus's delay hook.
 * Returns HAL_BUS_OK, HAL_BUS_EIO for a bad config or a bus failure, or HAL_BUS_ETIMEDOUT
 * when the bus gave up waiting for a transfer. */
int st7789_init(st7789_t *lcd, hal_bus_t *bus, const st7789_config_t *cfg);

/* fxl_flush_fn */
void st7789_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride);

#endif
