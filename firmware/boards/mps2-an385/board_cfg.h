/* The device loop's limits on the MPS2 AN385 (4 MB RAM), shared by board.c and the host
 * test that checks they fit the memory block (tests/emu/test_board_mem.c). */
#ifndef BOARD_CFG_H
#define BOARD_CFG_H

#include "fixel/app.h"

#define BOARD_MAX_PAYLOAD 4096u          /* also bounds the UART send waits (uart_tx.h) */

#define BOARD_NAME "mps2-an385"
#define BOARD_APP_MEM_BYTES (2560u * 1024u)

static inline void board_app_limits(fxl_app_config_t *cfg)
{
    cfg->panel.width = 320;                /* the RAM framebuffer */
    cfg->panel.height = 240;
    cfg->panel.format = FXL_FMT_RGB565_LE;
    cfg->panel.band_rows = 16;
    cfg->max_payload = BOARD_MAX_PAYLOAD;
    cfg->max_meshes = 16;
    cfg->max_objects = 32;
    cfg->max_vertices = 8192;
    cfg->vert_cap = 16384;
    cfg->tri_cap = 16384;
    cfg->mesh_bytes = 512u * 1024u;
}

#endif
