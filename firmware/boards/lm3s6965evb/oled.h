/* The SSD0323 OLED of the LM3S6965 EVB as a panel of the device loop: a flush callback for
 * GRAY4 bands over the hal bus. The board keeps a 4 KB copy of the panel so that a rectangle
 * starting or ending on an odd column (half a byte) is sent as whole bytes without sending
 * stale pixels. */
#ifndef BOARD_OLED_HEADER_H
#define BOARD_OLED_HEADER_H

#include <stdint.h>
#include "fixel/hal_bus.h"
#include "fixel/render.h"

#define BOARD_OLED_W 128u
#define BOARD_OLED_H 64u

typedef struct board_oled {
    hal_bus_t *bus;
    uint8_t shadow[BOARD_OLED_W / 2u * BOARD_OLED_H];   /* GRAY4, high nibble = left pixel */
} board_oled_t;

void board_oled_init(board_oled_t *oled, hal_bus_t *bus);
/* fxl_flush_fn: rect in panel pixels, pixels at the rectangle's first row, the byte holding
 * its first pixel; stride bytes per row. */
void board_oled_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride);

#endif
