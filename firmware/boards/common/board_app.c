/* The device loop's start and poll, shared by the board ports (board_app.h). */
#include "board_app.h"
#include "cortexm.h"

#define FAULT_REPLY_BYTES 24u
#define FAULT_REPLY_LONG_BYTES 32u
#define FAULT_FLAG_CLEAR 1u
#define FAULT_FLAG_LONG  2u       /* also streak and mode */
#define FAULT_MODE_SAFE  1u       /* mode bit 0: safe mode */
#define FAULT_MODE_PANEL 2u       /* mode bit 1: the panel failed its bring-up */

static uint8_t panel_failed;      /* this start's panel init returned an error */

void board_panel_init_result(int rc)
{
    panel_failed = rc != 0;
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

/* FAULT_RECORD (PROTOCOL.md): flags u32 (bit 0: clear the record once read; bit 1: the
 * long reply) -> count, pc, lr, xpsr, cfsr, hfsr, and with bit 1 streak and mode (bit 0 safe
 * mode, bit 1 panel failed), u32 each. */
static proto_err_t fault_request(void *user, struct fxl_app *app, const proto_header_t *h,
                                 const uint8_t *payload, fxl_app_reply_t *reply)
{
    (void)user;
    (void)app;
    if (h->type != PROTO_FAULT_RECORD)
        return PROTO_E_TYPE;
    if (h->length != 4u) {
        reply->msg = "FAULT_RECORD payload must be 4 bytes";
        return PROTO_E_LENGTH;
    }
    uint32_t flags = (uint32_t)payload[0] | (uint32_t)payload[1] << 8 |
                     (uint32_t)payload[2] << 16 | (uint32_t)payload[3] << 24;
    if (flags & ~(FAULT_FLAG_CLEAR | FAULT_FLAG_LONG)) {
        reply->msg = "FAULT_RECORD flags: bits 0 and 1 only";
        return PROTO_E_ARG;
    }
    size_t len = (flags & FAULT_FLAG_LONG) ? FAULT_REPLY_LONG_BYTES : FAULT_REPLY_BYTES;
    if (reply->cap < len) {
        reply->msg = (flags & FAULT_FLAG_LONG) ? "FAULT_RECORD long reply needs 32 bytes of payload"
                                               : "FAULT_RECORD reply needs 24 bytes of payload";
        return PROTO_E_NO_MEMORY;
    }
    board_fault_t f;
    board_fault_get(&f);
    uint32_t mode = (board_fault_safe_mode() ? FAULT_MODE_SAFE : 0u) |
                    (panel_failed ? FAULT_MODE_PANEL : 0u);
    const uint32_t words[8] = {f.count, f.pc, f.lr, f.xpsr, f.cfsr, f.hfsr, f.streak, mode};
    for (unsigned i = 0; 4u * i < len; i++)
        put_u32(reply->payload + 4u * i, words[i]);
    reply->len = len;
    if (flags & FAULT_FLAG_CLEAR)
        board_fault_clear();
    return PROTO_OK;
}

/* Safe mode's panel, and a panel that failed its bring-up: nothing reaches it. */
static void safe_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    (void)user;
    (void)rect;
    (void)pixels;
    (void)stride;
}

/* The port's seed (a cycle count after its bring-up), the boot record's count and entropy
 * and the cycle count now, mixed: a start after a reset differs in its count, a start after
 * a power-up in whatever the entropy holds. */
static uint16_t session_seed(uint16_t port_seed, const board_boot_t *b)
{
    uint32_t h = fxl_app_session_mix(0x9E3779B9u, b->boots);
    h = fxl_app_session_mix(h, b->entropy);
    h = fxl_app_session_mix(h, port_seed);
    h = fxl_app_session_mix(h, board_cycles());
    return (uint16_t)(h ^ h >> 16);
}

void board_run_app(fxl_app_t *app, const fxl_app_config_t *board_cfg, uint8_t *mem,
                   size_t mem_bytes)
{
    fxl_app_config_t run_cfg = *board_cfg;
    const fxl_app_config_t *cfg = &run_cfg;
    board_boot_t boot;
    int safe = board_fault_safe_mode();
    board_boot_get(&boot);
    run_cfg.session_seed = session_seed(board_cfg->session_seed, &boot);
    run_cfg.session_prev = boot.session;       /* the new session differs from it */
    if (safe || panel_failed) {
        run_cfg.panel.flush = safe_flush;
        run_cfg.panel.flush_user = NULL;
    }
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
    board_boot_session_set(fxl_app_session(app));
    /* FEAT_FAULT_LONG: a host may set flags bit 1; firmware before it refused it (E_ARG). */
    fxl_app_add_handler(app, PROTO_BOARD_FIRST, PROTO_BOARD_LAST, fault_request, NULL,
                        PROTO_FEAT_FAULT | PROTO_FEAT_FAULT_LONG);
    /* The first frame handled in normal mode ends a streak of fault resets: a host can read
     * the record now. */
    if (!safe) {
        while (fxl_app_poll(app) == 0) {
        }
        board_fault_streak_end();
    }
    for (;;)
        fxl_app_poll(app);
}
