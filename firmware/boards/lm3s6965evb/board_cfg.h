/* The device loop's limits on the LM3S6965 (64 KB RAM), shared by board.c and the host
 * test that checks they fit the memory block (tests/emu/test_board_mem.c). */
#ifndef BOARD_CFG_H
#define BOARD_CFG_H

#include "fixel/app.h"

#define BOARD_MAX_PAYLOAD 1024u          /* also bounds the UART send waits (uart_tx.h) */

#define BOARD_NAME "lm3s6965evb"
#define BOARD_APP_MEM_BYTES (54u * 1024u)

static inline void board_app_limits(fxl_app_config_t *cfg)
{
    cfg->panel.width = 128;                /* SSD0323 */
    cfg->panel.height = 64;
    cfg->panel.format = FXL_FMT_GRAY4;
    cfg->panel.band_rows = 8;
    cfg->max_payload = BOARD_MAX_PAYLOAD;
    cfg->max_meshes = 4;
    cfg->max_objects = 8;
    cfg->max_vertices = 384;
    cfg->vert_cap = 448;
    cfg->tri_cap = 384;
    cfg->mesh_bytes = 12u * 1024u;
}

#endif
