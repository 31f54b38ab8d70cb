/* The device loop: link -> protocol -> scene store -> renderer -> panel flush.
 *
 * One loop for every board and for the simulator; only the hal differs. A board:
 *
 *   static uint8_t mem[...];                      // size from fxl_app_mem_bytes(&cfg)
 *   static fxl_app_t app;
 *   fxl_app_config_t cfg;
 *   fxl_app_config_defaults(&cfg);
 *   cfg.link = my_uart_link;                      // hal_link.h: read/write/rx_capacity
 *   cfg.clock = my_systick_clock;                 // hal_clock.h (optional: ticks may be NULL)
 *   cfg.panel.width = 128; cfg.panel.height = 64; cfg.panel.format = FXL_FMT_GRAY4;
 *   cfg.panel.band_rows = 16; cfg.panel.flush = my_flush; cfg.panel.flush_user = &oled;
 *   cfg.session_seed = board_entropy();           // any value that differs between boots
 *   cfg.session_prev = last_session;              // optional: kept across a reset in RAM
 *   if (fxl_app_init(&app, &cfg, mem, sizeof mem) != FXL_OK) halt();
 *   fxl_app_add_handler(&app, PROTO_BOOT_FIRST, PROTO_BOOT_LAST, boot_handler, &boot,
 *                       PROTO_FEAT_BOOT);        // optional extra message ranges
 *   for (;;) fxl_app_poll(&app);
 *
 * Memory: everything (receive and transmit frames, mesh store, object table, post-transform
 * vertices, binned triangles, the colour and depth band) is carved out of the caller's block;
 * fxl_app_mem_bytes() says how large it must be. Nothing allocates.
 *
 * READBACK: the loop keeps no full framebuffer (a 64 KB board cannot), so READBACK renders the
 * current scene again band by band and copies out the requested rows, as RGB888 or in the
 * panel's own format (the bits as stored, packed for the rectangle: PROTOCOL.md). Between
 * DRAW_FRAME and READBACK with no scene change in between, that is exactly what the panel shows.
 */
#ifndef FIXEL_APP_H
#define FIXEL_APP_H

#include <stddef.h>
#include <stdint.h>

#include "fixel/hal_clock.h"
#include "fixel/hal_link.h"
#include "fixel/proto.h"
#include "fixel/render.h"

#define FXL_APP_FW_VERSION   0x000100u   /* 0.1.0 */
#define FXL_APP_MAX_HANDLERS 4

/* The display the loop draws to: size, format, band height and where bands go. */
typedef struct fxl_app_panel {
    uint16_t width, height;
    uint8_t format;             /* fxl_format_t */
    uint16_t band_rows;         /* rows rendered at once (height for a full framebuffer) */
    fxl_flush_fn flush;         /* receives each dirty rectangle of each band (render.h) */
    void *flush_user;
    /* The driver's count of flushes a bus error or timeout cut short (the errors field of
     * dcs_panel_t / st7789_t, ssd1306_t, ssd0323_t): flush has no return value, so this is
     * how a failing panel reaches the host (STATS panel_errors). NULL: none. */
    const volatile uint32_t *errors;
} fxl_app_panel_t;

typedef struct fxl_app_config {
    hal_link_t link;
    hal_clock_t clock;          /* ticks NULL: no stage times */
    fxl_app_panel_t panel;
    uint16_t max_payload;       /* largest frame payload accepted, 256..4096 */
    uint16_t max_meshes;        /* mesh ids 0 .. max_meshes-1 */
    uint16_t max_objects;       /* object ids 0 .. max_objects-1 */
    uint16_t max_vertices;      /* per mesh */
    uint32_t vert_cap;          /* post-transform vertices per frame (all objects + clipping) */
    uint32_t tri_cap;           /* binned triangles per frame */
    uint32_t mesh_bytes;        /* mesh store */
    uint16_t session_seed;      /* differs between boots (entropy, a counter in flash, time) */
    uint16_t session_prev;      /* the session before this start, 0: unknown; the new one
                                   differs from it (a board keeps it in RAM across a reset) */
    uint8_t replay;             /* 1: playing a recorded stream: frames of any session; a new
                                   one is a reset of the device it was recorded on */
} fxl_app_config_t;

/* Handler of an extra message range (fxl_app_add_handler). The request is h + payload.
 * Return PROTO_OK with reply->len == 0 for a plain ACK, or fill reply->payload (capacity
 * reply->cap) and set reply->len and reply->type (default h->type | PROTO_REPLY) for a reply;
 * return an error code and set reply->msg (a static string) for an ERROR reply.
 * A handler is called once per sequence number: duplicates never reach it. */
typedef struct fxl_app_reply {
    uint8_t type;
    uint8_t *payload;
    size_t cap;
    size_t len;
    const char *msg;
} fxl_app_reply_t;

struct fxl_app;
typedef proto_err_t (*fxl_app_handler_fn)(void *user, struct fxl_app *app, const proto_header_t *h,
                                          const uint8_t *payload, fxl_app_reply_t *reply);

/* One mesh id of the store: the committed mesh, and an upload that may replace it. */
typedef struct fxl_app_mesh {
    uint8_t uploading;          /* 1 while an upload is open */
    uint8_t ready;              /* 1 when a committed mesh exists */
    uint8_t up_kind;
    uint32_t up_off, up_size, up_next, up_crc;   /* upload: arena range, next offset, CRC */
    uint32_t off, size, crc;                     /* committed: arena range and CRC */
    uint8_t kind;               /* committed: PROTO_MESH_KIND_TRIS or _TEXTURE */
    fxl_mesh_t mesh;            /* views into the arena, valid when ready (kind TRIS) */
    fxl_texture_t texture;      /* likewise (kind TEXTURE) */
} fxl_app_mesh_t;

typedef struct fxl_app_object {
    uint8_t used;
    uint8_t visible;
    uint16_t mesh_id;
    uint16_t texture_id;        /* PROTO_NO_TEXTURE, or a committed texture's id */
    uint16_t skin_mesh;         /* the mesh `skin` was set for: drawn with it only on that mesh */
    q16_mat4_t model;
    fxl_material_t material;
    const fxl_skin_t *skin;     /* set by the animation handler (app_anim.h) while complete */
} fxl_app_object_t;

typedef struct fxl_app_handler {
    uint8_t first, last;
    fxl_app_handler_fn fn;
    void *user;
} fxl_app_handler_t;

/* The loop's state. Fields are private: read them through the functions below. */
typedef struct fxl_app {
    fxl_app_config_t cfg;
    uint16_t session;
    uint16_t rx_next;           /* next sequence number expected */
    uint8_t rx_started;         /* replay: the first sequenced frame sets rx_next */
    uint16_t replay_session;    /* replay: the session of the requests applied now, and the */
    uint16_t replay_prev;       /* one before it (a recording spans the device's resets) */
    uint16_t max_payload;       /* negotiated by HELLO */
    uint16_t error_count;       /* ERROR replies sent, carried in every ACK */
    uint8_t ack_pending;
    uint8_t reply_valid;        /* tx holds the last reply, re-sent for a duplicate of reply_seq */
    uint16_t reply_seq;
    size_t reply_len;
    uint32_t unacked_bytes;     /* wire bytes processed since the last ACK */
    uint32_t lost_seen;
    uint32_t panel_errors_seen; /* *cfg.panel.errors when STATS last took it */
    proto_rx_t rx;
    uint8_t *tx;                /* PROTO_WIRE_BYTES(max_payload) */
    size_t tx_cap;
    uint8_t *scratch;           /* reply payload, max_payload bytes */
    uint8_t ack_buf[32];
    uint8_t *arena;
    fxl_app_mesh_t *meshes;
    fxl_app_object_t *objects;
    fxl_object_t *draw_list;    /* max_objects, built per frame */
    fxl_vertex_t *verts;
    fxl_tri_t *tris;
    uint8_t *band;
    void *depth;
    fxl_renderer_t renderer;    /* draws to the panel (dirty rectangles) */
    fxl_renderer_t rb_renderer; /* READBACK: same buffers, full redraw, flush into the reply */
    proto_error_t last_error;   /* for LAST_ERROR */
    char errmsg[PROTO_MAX_MSG + 1];
    uint16_t last_error_seq;
    fxl_camera_t camera;
    fxl_light_t lights[FXL_MAX_LIGHTS];
    uint8_t light_on[FXL_MAX_LIGHTS];
    fxl_color_t ambient, clear_color;
    uint32_t stats[PROTO_STAT_COUNT];
    fxl_app_handler_t handlers[FXL_APP_MAX_HANDLERS];
    uint8_t handler_count;
    uint32_t features;
    uint32_t scene_gen;         /* counts scene resets (RESET, restart): handlers' state of an
                                   older scene is void */
    /* READBACK in progress: the flush callback copies rows of this rectangle */
    proto_readback_t rb;
    uint8_t *rb_out;
    uint8_t rb_bpp;
} fxl_app_t;

/* Fills cfg with defaults sized for a 64 KB board: 256-byte payloads, 4 meshes, 8 objects,
 * 256 vertices per mesh, 256 post-transform vertices, 256 triangles, 8 KiB mesh store, no link,
 * no panel (about 36 KB of memory with a 128x64 GRAY4 panel in 16-row bands). */
void fxl_app_config_defaults(fxl_app_config_t *cfg);

/* Bytes of memory fxl_app_init needs for cfg; 0 when cfg is invalid or would need more
 * than 4 GiB (on every build, so a 32-bit board and the host agree). */
size_t fxl_app_mem_bytes(const fxl_app_config_t *cfg);

/* Sets up the loop in the caller's memory (any alignment; it is aligned inside).
 * Returns FXL_OK, FXL_ERR_ARG (missing link or panel, payload out of 256..4096, zero
 * limits), FXL_ERR_SIZE (mem_bytes < fxl_app_mem_bytes) or a renderer error. */
int fxl_app_init(fxl_app_t *app, const fxl_app_config_t *cfg, void *mem, size_t mem_bytes);

/* Handles the input the link has now: decodes frames, applies them, sends replies and ACKs.
 * Never blocks except in link writes. Returns the number of frames handled. Call it from the
 * board's main loop as often as possible. */
int fxl_app_poll(fxl_app_t *app);

/* Handles bytes directly (as if the link had received them); replies still go to the link.
 * For playing a recorded stream and for tests. Returns the number of frames handled. */
int fxl_app_feed(fxl_app_t *app, const uint8_t *data, size_t n);

/* Adds a handler for message types first..last (for example PROTO_BOOT_FIRST..LAST) and
 * announces features (PROTO_FEAT_*) in HELLO_INFO. Built-in types cannot be taken over.
 * Returns FXL_OK, or FXL_ERR_ARG when the table is full or the range overlaps. */
int fxl_app_add_handler(fxl_app_t *app, uint8_t first, uint8_t last, fxl_app_handler_fn fn,
                        void *user, uint32_t features);

/* A reset as seen from the host: new session, empty scene, counters cleared. The loop calls
 * nothing on its own; boards call this after a watchdog or soft reset. */
void fxl_app_restart(fxl_app_t *app, uint16_t session_seed);

uint16_t fxl_app_session(const fxl_app_t *app);
/* Mixes a 32-bit value v into the hash h and returns the new hash, for a board's session
 * seed: every bit of h and v reaches every bit of the result (a boot counter that steps by
 * one, or a cycle count that differs in its low bits only, changes about half the bits), so
 * that the seed's 16 low bits are as random as the entropy mixed in. */
uint32_t fxl_app_session_mix(uint32_t h, uint32_t v);
/* STATS counters (PROTO_STAT_*), for boards and tests. */
const uint32_t *fxl_app_stats(const fxl_app_t *app);
/* The committed mesh with this id, or NULL. */
const fxl_mesh_t *fxl_app_mesh(const fxl_app_t *app, uint16_t mesh_id);
/* Renders the current scene (what DRAW_FRAME does). Returns a renderer status. */
int fxl_app_draw(fxl_app_t *app);

#endif
