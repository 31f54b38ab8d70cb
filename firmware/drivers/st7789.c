/* ST7789 240x240 / 240x320 / 135x240 RGB565 TFT. */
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

void st7789_config_135x240(st7789_config_t *cfg)
{
    st7789_config_240x240(cfg);
    cfg->width = 135;
    cfg->height = 240;
    cfg->col_offset = 52;
    cfg->row_offset = 40;
}

void st7789_config_rotate(st7789_config_t *cfg, uint8_t quarter_turns)
{
    /* The glass in the RAM in portrait: columns c0 .. c0 + w - 1, rows r0 .. r0 + h - 1, and
     * c1, r1 RAM addresses past it. MX mirrors the physical column and MY the physical row
     * after MV's exchange (ST7789V "Memory data write/read direction" table), so a mirrored
     * axis counts from the far end of its 240 or 320 addresses and takes the far margin. */
    uint16_t w = cfg->width, h = cfg->height, c0 = cfg->col_offset, r0 = cfg->row_offset;
    uint16_t c1 = (uint16_t)(DCS_RAM_COLS - w - c0), r1 = (uint16_t)(DCS_RAM_ROWS - h - r0);
    uint8_t keep = (uint8_t)(cfg->madctl & DCS_MADCTL_BGR);
    switch (quarter_turns & 3u) {
    case 0:
        cfg->madctl = keep;
        break;
    case 1:
        cfg->madctl = (uint8_t)(keep | DCS_MADCTL_MX | DCS_MADCTL_MV);
        cfg->width = h; cfg->height = w; cfg->col_offset = r0; cfg->row_offset = c1;
        break;
    case 2:
        cfg->madctl = (uint8_t)(keep | DCS_MADCTL_MX | DCS_MADCTL_MY);
        cfg->col_offset = c1; cfg->row_offset = r1;
        break;
    default:
        cfg->madctl = (uint8_t)(keep | DCS_MADCTL_MV | DCS_MADCTL_MY);
        cfg->width = h; cfg->height = w; cfg->col_offset = r1; cfg->row_offset = c0;
        break;
    }
}

int st7789_init(st7789_t *lcd, hal_bus_t *bus, const st7789_config_t *cfg)
{
    /* {cmd, n, params..., delay ms}; SLPOUT needs 120 ms before the next SLPIN and 5 ms
     * before any command, SWRESET 120 ms before SLPOUT (ST7789V datasheet 9.1.2 SWRESET
     * (01h) and 9.1.12 SLPOUT (11h); 9.1.11 is SLPIN (10h)). */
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
