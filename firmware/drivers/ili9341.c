/* ILI9341 320x240 RGB565 TFT. */
#include "fixel/drivers/ili9341.h"

#include <string.h>

void ili9341_config_320x240(ili9341_config_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->width = 320;
    cfg->height = 240;
    cfg->madctl = DCS_MADCTL_MV | DCS_MADCTL_BGR;
    cfg->format = FXL_FMT_RGB565_BE;
}

void ili9341_config_240x320(ili9341_config_t *cfg)
{
    ili9341_config_320x240(cfg);
    cfg->width = 240;
    cfg->height = 320;
    cfg->madctl = DCS_MADCTL_MX | DCS_MADCTL_BGR;
}

int ili9341_init(ili9341_t *lcd, hal_bus_t *bus, const ili9341_config_t *cfg)
{
    /* {cmd, n, params..., delay ms}: the power, VCOM, frame-rate and display-function
     * values of common 2.4"/2.8" modules (datasheet chapter 8 defaults where they work). */
    uint8_t seq[] = {
        DCS_SWRESET, 0, 120,
        0xC0, 1, 0x23, 0,             /* power control 1: GVDD 4.6 V */
        0xC1, 1, 0x10, 0,             /* power control 2 */
        0xC5, 2, 0x3E, 0x28, 0,       /* VCOM control 1 */
        0xC7, 1, 0x86, 0,             /* VCOM control 2 */
        DCS_MADCTL, 1, 0, 0,
        DCS_COLMOD, 1, DCS_COLMOD_RGB565, 0,
        0xB1, 2, 0x00, 0x18, 0,       /* frame rate 79 Hz */
        0xB6, 3, 0x08, 0x82, 0x27, 0, /* display function control */
        0x26, 1, 0x01, 0,             /* gamma curve 1 */
        DCS_SLPOUT, 0, 120,
        DCS_INVOFF, 0, 0,
        DCS_DISPON, 0, 20,
        0, 0xFF};
    return dcs_init(lcd, bus, cfg, seq, 22, 46);
}

void ili9341_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    dcs_flush(user, rect, pixels, stride);
}
