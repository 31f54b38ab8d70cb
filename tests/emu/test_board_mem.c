/* A board's device-loop limits (firmware/boards/<board>/board_cfg.h) fit the memory block it
 * reserves for them: fxl_app_mem_bytes() of its configuration is no larger, and
 * fxl_app_init() accepts that block. Built on the host once per board with that board's
 * folder on the include path; the host's 8-byte pointers make it a conservative check of the
 * 32-bit target. */
#include <stddef.h>
#include <stdint.h>

#include "fxt.h"
#include "board_cfg.h"

static uint8_t mem[BOARD_APP_MEM_BYTES];
static fxl_app_t app;

static size_t nop_read(void *ctx, uint8_t *buf, size_t n) { (void)ctx; (void)buf; (void)n; return 0; }
static size_t nop_write(void *ctx, const uint8_t *buf, size_t n) { (void)ctx; (void)buf; return n; }
static void nop_flush(void *u, const fxl_rect_t *r, const uint8_t *p, uint32_t s)
{
    (void)u; (void)r; (void)p; (void)s;
}

static void test_limits_fit(void)
{
    fxl_app_config_t cfg;
    fxl_app_config_defaults(&cfg);
    board_app_limits(&cfg);
    cfg.link.read = nop_read;
    cfg.link.write = nop_write;
    cfg.link.rx_capacity = 1024;
    cfg.panel.flush = nop_flush;
    size_t need = fxl_app_mem_bytes(&cfg);
    printf("%s: the device loop needs %zu of %u bytes\n", BOARD_NAME, need,
           (unsigned)BOARD_APP_MEM_BYTES);
    FXT_CHECK(need > 0);
    FXT_CHECK(need <= sizeof mem);
    FXT_CHECK_EQ_I(fxl_app_init(&app, &cfg, mem, sizeof mem), FXL_OK);
}

int main(void)
{
    FXT_RUN(test_limits_fit);
    return fxt_done("board-mem " BOARD_NAME);
}
