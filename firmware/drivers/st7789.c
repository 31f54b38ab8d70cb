/* ST7789 240x240 / 240x320 RGB565 TFT. */
#include "fixel/drivers/st7789.h"

#include <string.h>

void st7789_config_240x240(st7789_config_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->width = 240;
    cfg->height = 240;
    cfg->invert = 1;
    cfg->format = FXL_FMT_RGB565_BE;
}

void st7789_config_240x320(st7789_config_t *cfg)
{
    st7789_config_240x240(cfg);
    cfg->height = 320;
}

int st7789_init(st7789_t *lcd, hal_bus_t *bus, const st7789_config_t *cfg)
{
    /* {cmd, n, params..., delay ms}; SLPOUT needs 120 ms before the next SLPIN and 5 ms
     * before any command, SWRESET 120 ms (datasheet 9.1.2 and 9.1.11). */
    uint8_t seq[] = {
        DCS_SWRESET, 0, 150,
        DCS_SLPOUT, 0, 120,
        DCS_COLMOD, 1, DCS_COLMOD_RGB565, 10,
        DCS_MADCTL, 1, 0, 0,
        DCS_INVOFF, 0, 0,
        DCS_NORON, 0, 10,
        DCS_DISPON, 0, 20,
        0, 0xFF};
    return dcs_init(lcd, bus, cfg, seq, 12, 14);
}

void st7789_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    dcs_flush(user, rect, pixels, stride);
}
