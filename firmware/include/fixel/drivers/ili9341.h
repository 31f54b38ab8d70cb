/* ILI9341 RGB565 TFT, 320x240 (landscape) or 240x320, over the hal bus.
 *
 *   ili9341_t lcd; ili9341_config_t cfg;
 *   ili9341_config_320x240(&cfg);
 *   ili9341_init(&lcd, &bus, &cfg);
 *   target.flush = ili9341_flush; target.flush_user = &lcd;
 *
 * Same window and pixel commands as the ST7789 (fixel/drivers/dcs.h); the init sequence
 * adds the power, VCOM and frame-rate settings these modules need.
 */
#ifndef FIXEL_DRIVERS_ILI9341_H
#define FIXEL_DRIVERS_ILI9341_H

#include "fixel/drivers/dcs.h"

typedef dcs_config_t ili9341_config_t;
typedef dcs_panel_t ili9341_t;

void ili9341_config_320x240(ili9341_config_t *cfg);  /* MADCTL MV | BGR */
void ili9341_config_240x320(ili9341_config_t *cfg);  /* MADCTL MX | BGR */

int ili9341_init(ili9341_t *lcd, hal_bus_t *bus, const ili9341_config_t *cfg);

/* fxl_flush_fn */
void ili9341_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride);

#endif
