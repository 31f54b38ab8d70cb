/* SSD1306 monochrome OLED, page addressing mode. */
#include "fixel/drivers/ssd1306.h"

#include <stddef.h>

static void config(ssd1306_config_t *cfg, uint16_t w, uint16_t h, uint8_t col, uint8_t mux,
                   uint8_t com_pins)
{
    cfg->width = w;
    cfg->height = h;
    cfg->col_offset = col;
    cfg->mux = mux;
    cfg->start_line = 0;
    cfg->com_pins = com_pins;
}

/* The sources of these numbers are in ssd1306.h. */
void ssd1306_config_128x64(ssd1306_config_t *cfg) { config(cfg, 128, 64, 0, 64, 0x12); }
void ssd1306_config_128x32(ssd1306_config_t *cfg) { config(cfg, 128, 32, 0, 32, 0x02); }
void ssd1306_config_64x48(ssd1306_config_t *cfg) { config(cfg, 64, 48, 32, 48, 0x12); }
void ssd1306_config_64x32(ssd1306_config_t *cfg) { config(cfg, 64, 32, 32, 48, 0x12); }
void ssd1306_config_72x40(ssd1306_config_t *cfg) { config(cfg, 72, 40, 28, 40, 0x12); }

int ssd1306_init(ssd1306_t *oled, hal_bus_t *bus, const ssd1306_config_t *cfg)
{
    uint8_t seq[] = {
        0xAE,             /* display off */
        0xD5, 0x80,       /* clock divide / oscillator */
        0xA8, 0x3F,       /* multiplex ratio: mux - 1 */
        0xD3, 0x00,       /* display offset */
        0x40,             /* start line (| start_line) */
        0x8D, 0x14,       /* charge pump on */
        0x20, 0x02,       /* page addressing mode */
        0xA1,             /* segment remap: column 127 -> SEG0 */
        0xC8,             /* COM scan from COM[N-1] */
        0xDA, 0x12,       /* COM pins: alternative (0x02 sequential) */
        0x81, 0xCF,       /* contrast */
        0xD9, 0xF1,       /* precharge */
        0xDB, 0x20,       /* VCOMH deselect level: 0.77 x VCC, the reset value. The
                           * datasheet (Rev 1.1, command table p. 32) lists only 00h, 20h
                           * and 30h; the 0x40 of vendor sample code is undocumented. */
        0xA4,             /* display follows RAM */
        0xA6,             /* normal (not inverted) */
        0xAF};            /* display on */
    oled->bus = bus;
    oled->width = 0;
    oled->height = 0;
    oled->col_offset = 0;
    oled->bytes_sent = 0;
    oled->flushes = 0;
    oled->rejected = 0;
    oled->errors = 0;
    if (bus == NULL || cfg == NULL || cfg->width == 0 ||
        (uint32_t)cfg->width + cfg->col_offset > 128u || cfg->height == 0 ||
        cfg->height > 64 || cfg->height % 8 != 0 || cfg->mux < 16 || cfg->mux > 64 ||
        cfg->mux < cfg->height || cfg->start_line > 63 || (cfg->com_pins & 0xCFu) != 0x02)
        return HAL_BUS_EIO;
    oled->width = cfg->width;
    oled->height = cfg->height;
    oled->col_offset = cfg->col_offset;
    seq[4] = (uint8_t)(cfg->mux - 1u);
    seq[7] = (uint8_t)(0x40u | cfg->start_line);
    seq[15] = cfg->com_pins;
    oled->bytes_sent += sizeof seq;
    /* SSD1306 takes command parameters as command bytes too. */
    return hal_bus_cmd(bus, seq, sizeof seq);
}

/* A bus error (an I2C NACK) ends the flush: it is counted, and completed like any other
 * flush (on_done), unless the transfer that failed was the flush's last data transfer, which
 * hal_bus_data completed already. Without that a port waiting for on_done would wait forever. */
static int ssd1306_abort(ssd1306_t *oled, int rc, int completed)
{
    oled->errors++;
    if (!completed)
        (void)hal_bus_data(oled->bus, NULL, 0, 1);
    return rc;
}

int ssd1306_flush_start(ssd1306_t *oled, const fxl_rect_t *rect, const uint8_t *pixels,
                        uint32_t stride)
{
    hal_bus_t *bus = oled->bus;
    int32_t x0 = rect->x, x1 = (int32_t)rect->x + rect->w;
    int32_t p0, p1, p;
    uint32_t col, sent = 0;
    int rc;

    if (pixels == NULL || rect->y < 0 || rect->y % 8 != 0 || rect->h <= 0 ||
        (rect->h % 8 != 0 && rect->y + rect->h != oled->height) || rect->w <= 0) {
        oled->rejected++;
        return hal_bus_data(bus, NULL, 0, 1);
    }
    if (x0 < 0) {
        pixels += -x0;
        x0 = 0;
    }
    if (x1 > oled->width)
        x1 = oled->width;
    p0 = rect->y / 8;
    p1 = (rect->y + rect->h + 7) / 8;
    if (p1 > oled->height / 8)
        p1 = oled->height / 8;
    if (x1 <= x0 || p1 <= p0)
        return hal_bus_data(bus, NULL, 0, 1);
    col = oled->col_offset + (uint32_t)x0;   /* the glass starts at column col_offset */
    for (p = p0; p < p1; p++) {
        /* cmd() is blocking, so cmd[] is free again; hal_bus_cmd waits for the previous
         * page's data (a timeout there ends the flush like a bus error). */
        oled->cmd[0] = (uint8_t)(0xB0u + (uint32_t)p);
        oled->cmd[1] = (uint8_t)(col & 15u);
        oled->cmd[2] = (uint8_t)(0x10u | (col >> 4));
        if ((rc = hal_bus_cmd(bus, oled->cmd, 3)) != HAL_BUS_OK)
            return ssd1306_abort(oled, rc, 0);
        rc = hal_bus_data(bus, pixels + (uint32_t)(p - p0) * stride, (uint32_t)(x1 - x0),
                          p + 1 == p1);
        if (rc != HAL_BUS_OK)
            return ssd1306_abort(oled, rc, p + 1 == p1);
        sent += 3u + (uint32_t)(x1 - x0);
    }
    /* Counted once the bus took every page: a flush cut short counts in errors alone. */
    oled->bytes_sent += sent;
    oled->flushes++;
    return HAL_BUS_OK;
}

void ssd1306_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    ssd1306_t *oled = (ssd1306_t *)user;
    uint32_t bytes0 = oled->bytes_sent, flushes0 = oled->flushes;
    /* The last page timed out: the flush was cut short after all, an error alone. */
    if (ssd1306_flush_start(oled, rect, pixels, stride) == HAL_BUS_OK &&
        hal_bus_wait(oled->bus) != HAL_BUS_OK) {
        oled->bytes_sent = bytes0;
        oled->flushes = flushes0;
        oled->errors++;
    }
}
