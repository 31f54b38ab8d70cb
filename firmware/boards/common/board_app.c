/* The device loop's start and poll, shared by the board ports (board_app.h). */
#include "board_app.h"

void board_run_app(fxl_app_t *app, const fxl_app_config_t *cfg, uint8_t *mem, size_t mem_bytes)
{
    size_t need = fxl_app_mem_bytes(cfg);
    if (need == 0 || need > mem_bytes || fxl_app_init(app, cfg, mem, mem_bytes) != FXL_OK) {
        /* Say why to whoever talks to the board, each time it sends something. */
        static const char msg[] = "fixel: device loop does not fit\r\n";
        for (;;) {
            uint8_t b;
            if (cfg->link.read(cfg->link.ctx, &b, 1))
                cfg->link.write(cfg->link.ctx, (const uint8_t *)msg, sizeof msg - 1);
        }
    }
    for (;;)
        fxl_app_poll(app);
}
