/* The device loop's limits on the STM32F103C8 (20 KB RAM), shared by board.c and the host
 * test that checks they fit the memory block (tests/emu/test_board_mem.c). */
#ifndef BOARD_CFG_H
#define BOARD_CFG_H

#include "fixel/app.h"

#define BOARD_MAX_PAYLOAD 256u          /* also bounds the UART send waits (uart_tx.h) */

#define BOARD_NAME "bluepill-st7789"
#define BOARD_APP_MEM_BYTES (13u * 1024u)

static inline void board_app_limits(fxl_app_config_t *cfg)
{
    cfg->panel.width = 240;                /* ST7789 240x240 */
    cfg->panel.height = 240;
    cfg->panel.format = FXL_FMT_RGB565_BE;
    cfg->panel.band_rows = 4;
    cfg->max_payload = BOARD_MAX_PAYLOAD;
    cfg->max_meshes = 2;
    cfg->max_objects = 4;
    cfg->max_vertices = 64;
    cfg->vert_cap = 64;
    cfg->tri_cap = 64;
    cfg->mesh_bytes = 2048;
}

#endif
