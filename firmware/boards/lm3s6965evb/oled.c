/* SSD0323 (128x64, 4-bit gray) over the hal bus: column addresses count bytes of two pixels
 * (0..63), row addresses rows (0..79); data bytes fill the window row by row, high nibble
 * = left pixel. */
#include "oled.h"

void board_oled_init(board_oled_t *oled, hal_bus_t *bus)
{
    static const uint8_t init[] = {
        0xAEu,                 /* display off */
        0xA0u, 0x44u,          /* remap: column address 0 on the left, rows top down */
        0xA1u, 0x00u,          /* start line 0 */
        0xA2u, 0x00u,          /* no offset */
        0xA4u,                 /* normal display */
        0xA8u, 0x3Fu,          /* 64 rows */
        0x81u, 0x7Fu,          /* contrast */
        0xAFu,                 /* display on */
    };
    oled->bus = bus;
    for (uint32_t i = 0; i < sizeof oled->shadow; i++)
        oled->shadow[i] = 0;
    hal_bus_cmd(bus, init, sizeof init);
    /* Clear the panel through the same path a flush takes. */
    const uint8_t win[] = {0x15u, 0x00u, 0x3Fu, 0x75u, 0x00u, 0x3Fu};
    hal_bus_cmd(bus, win, sizeof win);
    hal_bus_data(bus, oled->shadow, sizeof oled->shadow, 1);
    hal_bus_wait(bus);
}

void board_oled_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    board_oled_t *oled = user;
    int x0 = rect->x, y0 = rect->y, w = rect->w, h = rect->h;
    if (w <= 0 || h <= 0 || x0 < 0 || y0 < 0 || x0 + w > (int)BOARD_OLED_W ||
        y0 + h > (int)BOARD_OLED_H)
        return;
    const unsigned row_bytes = BOARD_OLED_W / 2u;
    /* Copy the rectangle's pixels into the shadow copy, nibble by nibble. */
    for (int y = 0; y < h; y++) {
        const uint8_t *src = pixels + (uint32_t)y * stride;
        uint8_t *dst = oled->shadow + (unsigned)(y0 + y) * row_bytes;
        for (int i = 0; i < w; i++) {
            int sx = (x0 & 1) + i;             /* nibble index from the first source byte */
            uint8_t v = (uint8_t)((sx & 1) ? (src[sx >> 1] & 0x0Fu) : (src[sx >> 1] >> 4));
            int dx = x0 + i;
            uint8_t *d = dst + (dx >> 1);
            *d = (dx & 1) ? (uint8_t)((*d & 0xF0u) | v) : (uint8_t)((*d & 0x0Fu) | (v << 4));
        }
    }
    /* Send the whole bytes that cover it. */
    unsigned c0 = (unsigned)x0 >> 1, c1 = (unsigned)(x0 + w - 1) >> 1;
    const uint8_t win[] = {0x15u, (uint8_t)c0, (uint8_t)c1,
                           0x75u, (uint8_t)y0, (uint8_t)(y0 + h - 1)};
    hal_bus_cmd(oled->bus, win, sizeof win);
    for (int y = 0; y < h; y++)
        hal_bus_data(oled->bus, oled->shadow + (unsigned)(y0 + y) * row_bytes + c0, c1 - c0 + 1u,
                     y == h - 1);
    hal_bus_wait(oled->bus);
}
