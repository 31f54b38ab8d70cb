/* MIPI DCS window + RAMWR flush, shared by the ST7789 and ILI9341 drivers. */
#include "fixel/drivers/dcs.h"

#include <stddef.h>

uint32_t dcs_scratch_bytes(uint16_t width)
{
    return 2u * 2u * (uint32_t)width;
}

int dcs_setup(dcs_panel_t *p, hal_bus_t *bus, const dcs_config_t *cfg)
{
    p->bus = bus;
    p->cfg = *cfg;
    p->bytes_sent = 0;
    p->flushes = 0;
    p->rejected = 0;
    p->errors = 0;
    if (bus == NULL || cfg->width == 0 || cfg->height == 0)
        return HAL_BUS_EIO;
    if (cfg->format != FXL_FMT_RGB565_BE && cfg->format != FXL_FMT_RGB565_LE)
        return HAL_BUS_EIO;
    if (cfg->format == FXL_FMT_RGB565_LE &&
        (cfg->scratch == NULL || cfg->scratch_bytes < 8u))
        return HAL_BUS_EIO;
    return HAL_BUS_OK;
}

int dcs_init(dcs_panel_t *p, hal_bus_t *bus, const dcs_config_t *cfg, uint8_t *table,
             uint32_t madctl_at, uint32_t inv_at)
{
    if (dcs_setup(p, bus, cfg) != HAL_BUS_OK)
        return HAL_BUS_EIO;
    /* CASET addresses RAM columns (0..239) and RASET rows (0..319), the other way round under
     * MADCTL MV; the controller ignores pixels outside (ST7789V CASET 2Ah / RASET 2Bh
     * restrictions, ILI9341 8.2.20 / 8.2.21), so a window past them shows a cut-off image. */
    {
        int mv = (cfg->madctl & DCS_MADCTL_MV) != 0;
        uint32_t max_x = mv ? DCS_RAM_ROWS : DCS_RAM_COLS, max_y = mv ? DCS_RAM_COLS : DCS_RAM_ROWS;
        if ((uint32_t)cfg->width + cfg->col_offset > max_x ||
            (uint32_t)cfg->height + cfg->row_offset > max_y)
            return HAL_BUS_EIO;
    }
    table[madctl_at] = cfg->madctl;
    table[inv_at] = cfg->invert ? DCS_INVON : DCS_INVOFF;
    return dcs_run_table(p, table);
}

int dcs_command(dcs_panel_t *p, uint8_t cmd, const uint8_t *params, uint32_t n)
{
    int rc = hal_bus_cmd(p->bus, &cmd, 1);
    if (rc == HAL_BUS_OK && n > 0) {
        rc = hal_bus_data(p->bus, params, n, 0);
        if (rc == HAL_BUS_OK)
            rc = hal_bus_wait(p->bus); /* params may live on the caller's stack */
    }
    if (rc == HAL_BUS_OK)
        p->bytes_sent += 1u + n;
    return rc;
}

int dcs_run_table(dcs_panel_t *p, const uint8_t *t)
{
    while (!(t[0] == 0 && t[1] == 0xFFu)) {
        int rc = dcs_command(p, t[0], t + 2, t[1]);
        if (rc != HAL_BUS_OK)
            return rc;
        if (t[2 + t[1]])
            hal_bus_delay_ms(p->bus, t[2 + t[1]]);
        t += 3 + t[1];
    }
    return HAL_BUS_OK;
}

static void put_range(uint8_t *q, uint32_t a, uint32_t b)
{
    q[0] = (uint8_t)(a >> 8);
    q[1] = (uint8_t)a;
    q[2] = (uint8_t)(b >> 8);
    q[3] = (uint8_t)b;
}

/* A flush whose command or non-final transfer failed sends nothing more: complete it here, or
 * a port that waits for on_done before reusing its band would wait forever (a failed final
 * transfer was completed by hal_bus_data itself: completed != 0), and count it. */
static int flush_failed(dcs_panel_t *p, int rc, int completed)
{
    p->errors++;
    if (!completed)
        (void)hal_bus_data(p->bus, NULL, 0, 1);
    return rc;
}

int dcs_flush_start(dcs_panel_t *p, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    static const uint8_t caset = DCS_CASET, raset = DCS_RASET, ramwr = DCS_RAMWR;
    hal_bus_t *bus = p->bus;
    int32_t x0 = rect->x, y0 = rect->y, x1 = (int32_t)rect->x + rect->w,
            y1 = (int32_t)rect->y + rect->h;
    uint32_t w, h, row_bytes, r;
    int rc;

    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > p->cfg.width) x1 = p->cfg.width;
    if (y1 > p->cfg.height) y1 = p->cfg.height;
    if (pixels == NULL || x1 <= x0 || y1 <= y0) {
        p->rejected += (pixels == NULL);
        return hal_bus_data(bus, NULL, 0, 1);
    }
    pixels += (uint32_t)(y0 - rect->y) * stride + (uint32_t)(x0 - rect->x) * 2u;
    w = (uint32_t)(x1 - x0);
    h = (uint32_t)(y1 - y0);
    row_bytes = w * 2u;
    if (stride < row_bytes && h > 1) {
        p->rejected++;
        return hal_bus_data(bus, NULL, 0, 1);
    }

    /* The parameter buffer is reused: hal_bus_cmd waits for the previous transfer. */
    if ((rc = hal_bus_cmd(bus, &caset, 1)) != HAL_BUS_OK)
        return flush_failed(p, rc, 0);
    put_range(p->param, (uint32_t)x0 + p->cfg.col_offset, (uint32_t)x1 - 1u + p->cfg.col_offset);
    if ((rc = hal_bus_data(bus, p->param, 4, 0)) != HAL_BUS_OK)
        return flush_failed(p, rc, 0);
    if ((rc = hal_bus_cmd(bus, &raset, 1)) != HAL_BUS_OK)
        return flush_failed(p, rc, 0);
    put_range(p->param + 4, (uint32_t)y0 + p->cfg.row_offset, (uint32_t)y1 - 1u + p->cfg.row_offset);
    if ((rc = hal_bus_data(bus, p->param + 4, 4, 0)) != HAL_BUS_OK)
        return flush_failed(p, rc, 0);
    if ((rc = hal_bus_cmd(bus, &ramwr, 1)) != HAL_BUS_OK)
        return flush_failed(p, rc, 0);
    if (p->cfg.format == FXL_FMT_RGB565_BE) {
        /* hal_bus_data_rows completes the flush on an error itself */
        if ((rc = hal_bus_data_rows(bus, pixels, row_bytes, h, stride)) != HAL_BUS_OK)
            return flush_failed(p, rc, 1);
    } else {
        /* Little-endian band: swap bytes into one half of the scratch while the bus sends
         * the other half. */
        uint32_t half = (p->cfg.scratch_bytes / 2u) & ~1u, k = 0;
        for (r = 0; r < h; r++) {
            const uint8_t *src = pixels + r * stride;
            uint32_t done = 0;
            while (done < row_bytes) {
                uint8_t *dst = p->cfg.scratch + (k & 1u) * half;
                uint32_t n = row_bytes - done < half ? row_bytes - done : half, i;
                /* The transfer before last used this half; hal_bus_data below waited for
                 * it when the previous transfer started, so this half is free. */
                for (i = 0; i < n; i += 2) {
                    dst[i] = src[done + i + 1];
                    dst[i + 1] = src[done + i];
                }
                int last;
                done += n;
                last = r + 1 == h && done == row_bytes;
                if ((rc = hal_bus_data(bus, dst, n, last)) != HAL_BUS_OK)
                    return flush_failed(p, rc, last);
                k++;
            }
        }
    }
    /* Counted once every transfer of the flush was accepted: a flush cut short counts in
     * errors alone. */
    p->bytes_sent += 11u + row_bytes * h;
    p->flushes++;
    return HAL_BUS_OK;
}

void dcs_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    dcs_panel_t *p = (dcs_panel_t *)user;
    uint32_t bytes0 = p->bytes_sent, flushes0 = p->flushes;
    /* A failed flush_start counted itself and left the bus idle. A last transfer that then
     * times out cut the flush short after all: it counts in errors alone, so the counts
     * flush_start made for it are taken back. */
    if (dcs_flush_start(p, rect, pixels, stride) == HAL_BUS_OK &&
        hal_bus_wait(p->bus) != HAL_BUS_OK) {
        p->bytes_sent = bytes0;
        p->flushes = flushes0;
        p->errors++;
    }
}
