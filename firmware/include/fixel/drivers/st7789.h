/* ST7789 RGB565 TFT (240x240 and 240x320 modules) over the hal bus.
 *
 *   st7789_t lcd;
 *   st7789_config_t cfg;
 *   st7789_config_240x240(&cfg);               // or st7789_config_240x320
 *   st7789_init(&lcd, &bus, &cfg);              // SWRESET, SLPOUT, COLMOD, MADCTL, INVON, DISPON
 *   target.flush = st7789_flush; target.flush_user = &lcd;
 *
 * The controller's RAM is 240x320; a 240x240 module shows rows 0..239 in portrait and needs
 * the 80-row offset when mirrored (cfg.row_offset). See fixel/drivers/dcs.h for the bytes a
 * flush sends.
 */
#ifndef FIXEL_DRIVERS_ST7789_H
#define FIXEL_DRIVERS_ST7789_H

#include "fixel/drivers/dcs.h"

typedef dcs_config_t st7789_config_t;
typedef dcs_panel_t st7789_t;

void st7789_config_240x240(st7789_config_t *cfg);
void st7789_config_240x320(st7789_config_t *cfg);

/* Resets and configures the controller, then turns the display on. The delays (SWRESET
 * 150 ms, SLPOUT 120 ms, DISPON 20 ms) go through the bus's delay hook.
 * Returns HAL_BUS_OK, or HAL_BUS_EIO for a bad config or a bus failure. */
int st7789_init(st7789_t *lcd, hal_bus_t *bus, const st7789_config_t *cfg);

/* fxl_flush_fn */
void st7789_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride);

#endif
