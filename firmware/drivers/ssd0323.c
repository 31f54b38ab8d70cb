/* SSD0323 16-level gray OLED: column window in bytes of two pixels, row window in pixels. */
#include "fixel/drivers/ssd0323.h"

#include <stddef.h>

int ssd0323_init(ssd0323_t *oled, hal_bus_t *bus)
{
    /* After the EVB's own driver (Stellaris osram128x64x4.c, every byte a command byte).
     * 0xAD 0x03 turns on the controller's DC-DC converter (SSD0323 "Set DC-DC Converter",
     * ADh: A[1:0] = 11b on, 10b off; the vendor driver's display-off sends 0xAD 0x02 to stop
     * it), which makes the panel's drive voltage on the EVB: without it 0xAF turns on a panel
     * with no VCC and the glass stays dark. QEMU ignores ADh, so only real hardware shows it.
     * It goes out before the RAM clear, which gives the converter time before display on. */
    static const uint8_t seq[] = {
        0xAE,             /* display off */
        0xA0, 0x52,       /* remap (A0h): A[1] nibble re-map, so the high nibble is the left
                           * pixel (GRAY4); A[4] COM re-map, A[6] COM split odd/even, as the
                           * Pictiva is wired; A[2] = 0 horizontal address increment */
        0xA1, 0x00,       /* start line */
        0xA2, 0x4C,       /* display offset */
        0xA4,             /* normal mode */
        0xA8, 0x3F,       /* multiplex: 64 rows */
        0xB1, 0x22,       /* phase length */
        0xB2, 0x46,       /* row period */
        0xB3, 0x91,       /* clock */
        0xBE, 0x02,       /* VCOMH */
        0xBC, 0x10,       /* precharge */
        0x81, 0x7F,       /* contrast */
        0xAD, 0x03,       /* DC-DC converter on: the panel's VCC */
        0x15, 0x00, 0x3F, /* whole RAM: columns 0..63 */
        0x75, 0x00, 0x4F};/*           rows 0..79 */
    static const uint8_t on = 0xAF;
    static const uint8_t zeros[64] = {0};
    int rc, r;
    oled->bus = bus;
    oled->width = 128;
    oled->height = 64;
    oled->bytes_sent = 0;
    oled->flushes = 0;
    oled->rejected = 0;
    oled->errors = 0;
    if (bus == NULL)
        return HAL_BUS_EIO;
    if ((rc = hal_bus_cmd(bus, seq, sizeof seq)) != HAL_BUS_OK)
        return rc;
    for (r = 0; r < 80; r++)
        if ((rc = hal_bus_data(bus, zeros, sizeof zeros, 0)) != HAL_BUS_OK)
            return rc;
    oled->bytes_sent += sizeof seq + 80u * sizeof zeros + 1u;
    return hal_bus_cmd(bus, &on, 1);
}

/* The byte column holding pixel x, rounding down also for negative x. */
static int32_t floor_half(int32_t x)
{
    return x >= 0 ? x / 2 : -((-x + 1) / 2);
}

int ssd0323_flush_start(ssd0323_t *oled, const fxl_rect_t *rect, const uint8_t *pixels,
                        uint32_t stride)
{
    hal_bus_t *bus = oled->bus;
    int32_t x0 = rect->x, y0 = rect->y, x1 = (int32_t)rect->x + rect->w,
            y1 = (int32_t)rect->y + rect->h;
    uint32_t c0, c1, n, h;
    int rc;

    if (pixels == NULL) {
        oled->rejected++;
        return hal_bus_data(bus, NULL, 0, 1);
    }
    /* Clip, keeping pixels at the byte that holds the first pixel. */
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > oled->width) x1 = oled->width;
    if (y1 > oled->height) y1 = oled->height;
    if (x1 <= x0 || y1 <= y0)
        return hal_bus_data(bus, NULL, 0, 1);
    c0 = (uint32_t)x0 / 2u;
    c1 = (uint32_t)(x1 - 1) / 2u;
    pixels += (uint32_t)(y0 - rect->y) * stride + (uint32_t)((int32_t)c0 - floor_half(rect->x));
    n = c1 - c0 + 1u;
    h = (uint32_t)(y1 - y0);
    if (stride < n && h > 1) {
        oled->rejected++;
        return hal_bus_data(bus, NULL, 0, 1);
    }
    /* cmd() is blocking, so cmd[] is free; hal_bus_cmd waits for the previous flush. */
    oled->cmd[0] = 0x15;
    oled->cmd[1] = (uint8_t)c0;
    oled->cmd[2] = (uint8_t)c1;
    oled->cmd[3] = 0x75;
    oled->cmd[4] = (uint8_t)y0;
    oled->cmd[5] = (uint8_t)(y1 - 1);
    /* A bus error ends the flush, counted and completed (on_done) as any other: a port that
     * waits for on_done must not wait forever. hal_bus_data_rows completes its own. */
    if ((rc = hal_bus_cmd(bus, oled->cmd, 6)) != HAL_BUS_OK) {
        oled->errors++;
        (void)hal_bus_data(bus, NULL, 0, 1);
        return rc;
    }
    if ((rc = hal_bus_data_rows(bus, pixels, n, h, stride)) != HAL_BUS_OK) {
        oled->errors++;
        return rc;
    }
    /* Counted once the bus took every transfer: a flush cut short counts in errors alone. */
    oled->bytes_sent += 6u + n * h;
    oled->flushes++;
    return HAL_BUS_OK;
}

void ssd0323_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    ssd0323_t *oled = (ssd0323_t *)user;
    uint32_t bytes0 = oled->bytes_sent, flushes0 = oled->flushes;
    /* The last transfer timed out: the flush was cut short after all, an error alone. */
    if (ssd0323_flush_start(oled, rect, pixels, stride) == HAL_BUS_OK &&
        hal_bus_wait(oled->bus) != HAL_BUS_OK) {
        oled->bytes_sent = bytes0;
        oled->flushes = flushes0;
        oled->errors++;
    }
}
