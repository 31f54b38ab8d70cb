/* The device loop, link side: memory layout, framing, sequence numbers, ACKs and replies,
 * HELLO, and the dispatch of requests to the scene (app_scene.c) or to added handlers.
 *
 * Reliability (PROTOCOL.md, "Link"): every request but HELLO carries a sequence number. The
 * loop applies exactly the next expected one; an older one is a duplicate and is answered
 * again (its cached reply, or an ACK) without being applied; a newer one means a frame was
 * lost and is dropped, answered by an ACK that tells the host where to resume. */
#include <string.h>

#include "fixel/app.h"
#include "app_int.h"


/* ------------------------------------------------------------------ short messages */
void fxl__msg_init(fxl__msg_t *m)
{
    m->len = 0;
    m->buf[0] = 0;
}

void fxl__msg_str(fxl__msg_t *m, const char *s)
{
    while (*s && m->len < PROTO_MAX_MSG)
        m->buf[m->len++] = *s++;
    m->buf[m->len] = 0;
}

void fxl__msg_u32(fxl__msg_t *m, uint32_t v)
{
    char digits[11];
    int n = 0;
    do {
        digits[n++] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v);
    while (n && m->len < PROTO_MAX_MSG)
        m->buf[m->len++] = digits[--n];
    m->buf[m->len] = 0;
}

/* ------------------------------------------------------------------ memory */
typedef struct layout {
    size_t rx, tx, scratch, meshes, objects, draw, verts, tris, band, depth, arena, total;
} layout_t;

static int make_layout(const fxl_app_config_t *c, layout_t *l)
{
    /* in 64 bits: with a 32-bit size_t (the boards) a large vert_cap, tri_cap or mesh_bytes
     * wrapped the sum to a small block; a layout past 4 GiB is refused on every build */
    size_t *const field[11] = { &l->rx, &l->tx, &l->scratch, &l->meshes, &l->objects, &l->draw,
                                &l->verts, &l->tris, &l->band, &l->depth, &l->arena };
    uint64_t at = 0, wire, part[11];
    uint32_t band, depth;
    int k;
    if (c->max_payload < PROTO_DEFAULT_PAYLOAD || c->max_payload > PROTO_MAX_PAYLOAD ||
        c->max_meshes == 0 || c->max_objects == 0 || c->max_vertices == 0 || c->vert_cap == 0 ||
        c->tri_cap == 0 || c->panel.width == 0 || c->panel.height == 0 || c->panel.band_rows == 0)
        return 0;
    band = fxl_band_bytes(c->panel.width, c->panel.band_rows, (fxl_format_t)c->panel.format);
    depth = fxl_depth_band_bytes(c->panel.width, c->panel.band_rows);
    if (band == 0)
        return 0;
    wire = PROTO_WIRE_BYTES(c->max_payload);
    part[0] = wire;
    part[1] = wire;
    part[2] = c->max_payload;
    part[3] = (uint64_t)c->max_meshes * sizeof(fxl_app_mesh_t);
    part[4] = (uint64_t)c->max_objects * sizeof(fxl_app_object_t);
    part[5] = (uint64_t)c->max_objects * sizeof(fxl_object_t);
    part[6] = (uint64_t)c->vert_cap * sizeof(fxl_vertex_t);
    part[7] = (uint64_t)c->tri_cap * sizeof(fxl_tri_t);
    part[8] = band;
    part[9] = depth;
    part[10] = c->mesh_bytes;
    for (k = 0; k < 11; k++) {
        *field[k] = (size_t)at;
        at = (at + part[k] + 7u) & ~(uint64_t)7u; /* each part below 2^38: no wrap */
    }
    at += 8u; /* room to align the caller's block */
    if (at > UINT32_MAX)
        return 0;
    l->total = (size_t)at;
    return 1;
}

void fxl_app_config_defaults(fxl_app_config_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    /* small enough for a 64 KB board: about 36 KB with a 128x64 GRAY4 panel in 16-row bands */
    cfg->max_payload = PROTO_DEFAULT_PAYLOAD;
    cfg->max_meshes = 4;
    cfg->max_objects = 8;
    cfg->max_vertices = 256;
    cfg->vert_cap = 256;
    cfg->tri_cap = 256;
    cfg->mesh_bytes = 8192;
    cfg->session_seed = 1;
}

size_t fxl_app_mem_bytes(const fxl_app_config_t *cfg)
{
    layout_t l;
    return make_layout(cfg, &l) ? l.total : 0;
}

static int little_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 1;
}

static uint16_t next_session(uint16_t seed)
{
    /* never 0, and a restart with the same seed still changes it */
    uint16_t s = (uint16_t)(seed * 40503u + 1u);
    return s ? s : 1;
}

int fxl_app_init(fxl_app_t *app, const fxl_app_config_t *cfg, void *mem, size_t mem_bytes)
{
    layout_t l;
    uint8_t *base;
    fxl_target_t t;
    int rc;
    if (!app || !cfg || !mem || !cfg->link.read || !cfg->link.write || !little_endian())
        return FXL_ERR_ARG;
    if (!make_layout(cfg, &l))
        return FXL_ERR_ARG;
    if (mem_bytes < l.total)
        return FXL_ERR_SIZE;
    memset(app, 0, sizeof *app);
    app->cfg = *cfg;
    base = (uint8_t *)mem + ((8u - ((uintptr_t)mem & 7u)) & 7u);
    proto_rx_init(&app->rx, base + l.rx, PROTO_WIRE_BYTES(cfg->max_payload));
    app->tx = base + l.tx;
    app->tx_cap = PROTO_WIRE_BYTES(cfg->max_payload);
    app->scratch = base + l.scratch;
    app->meshes = (fxl_app_mesh_t *)(void *)(base + l.meshes);
    app->objects = (fxl_app_object_t *)(void *)(base + l.objects);
    app->draw_list = (fxl_object_t *)(void *)(base + l.draw);
    app->verts = (fxl_vertex_t *)(void *)(base + l.verts);
    app->tris = (fxl_tri_t *)(void *)(base + l.tris);
    app->band = base + l.band;
    app->depth = fxl_depth_band_bytes(cfg->panel.width, cfg->panel.band_rows) ? (void *)(base + l.depth) : NULL;
    app->arena = base + l.arena;

    memset(&t, 0, sizeof t);
    t.width = cfg->panel.width;
    t.height = cfg->panel.height;
    t.format = cfg->panel.format;
    t.band_rows = cfg->panel.band_rows;
    t.color = app->band;
    t.depth = app->depth;
    t.flush = cfg->panel.flush;
    t.flush_user = cfg->panel.flush_user;
    rc = fxl_renderer_init(&app->renderer, &t, app->verts, cfg->vert_cap, app->tris, cfg->tri_cap);
    if (rc != FXL_OK)
        return rc;
    t.flush = fxl__readback_flush;
    t.flush_user = app;
    rc = fxl_renderer_init(&app->rb_renderer, &t, app->verts, cfg->vert_cap, app->tris, cfg->tri_cap);
    if (rc != FXL_OK)
        return rc;
    if (cfg->clock.ticks) {
        fxl_renderer_set_clock(&app->renderer, cfg->clock.ticks, cfg->clock.ctx);
        fxl_renderer_set_clock(&app->rb_renderer, cfg->clock.ticks, cfg->clock.ctx);
    }
    app->features = PROTO_FEAT_BANDS | (app->depth ? PROTO_FEAT_DEPTH : 0u);
#if FXL_LIGHTING
    app->features |= PROTO_FEAT_LIGHTING;
#endif
#if FXL_TEXTURE
    app->features |= PROTO_FEAT_TEXTURE;
#endif
    app->session = cfg->session_prev; /* the restart picks one that differs from it */
    fxl_app_restart(app, cfg->session_seed);
    return FXL_OK;
}

void fxl_app_restart(fxl_app_t *app, uint16_t session_seed)
{
    uint16_t old = app->session, s = next_session((uint16_t)(session_seed + old));
    app->session = s == old ? next_session(s) : s; /* a reset always shows as a new session */
    app->rx_next = 0;
    app->rx_started = 0;
    app->max_payload = PROTO_DEFAULT_PAYLOAD;
    app->error_count = 0;
    app->ack_pending = 0;
    app->reply_valid = 0;
    app->unacked_bytes = 0;
    app->lost_seen = app->cfg.link.lost ? app->cfg.link.lost(app->cfg.link.ctx) : 0u;
    app->panel_errors_seen = app->cfg.panel.errors ? *app->cfg.panel.errors : 0u;
    memset(&app->last_error, 0, sizeof app->last_error);
    proto_rx_reset(&app->rx);
    fxl__scene_reset(app);
}

int fxl_app_add_handler(fxl_app_t *app, uint8_t first, uint8_t last, fxl_app_handler_fn fn,
                        void *user, uint32_t features)
{
    uint8_t i;
    if (!fn || first > last || app->handler_count >= FXL_APP_MAX_HANDLERS)
        return FXL_ERR_ARG;
    if (first <= PROTO_RESET || (last & PROTO_REPLY))  /* built-in types are not taken over */
        return FXL_ERR_ARG;
    for (i = 0; i < app->handler_count; i++)
        if (!(last < app->handlers[i].first || first > app->handlers[i].last))
            return FXL_ERR_ARG;
    app->handlers[app->handler_count].first = first;
    app->handlers[app->handler_count].last = last;
    app->handlers[app->handler_count].fn = fn;
    app->handlers[app->handler_count].user = user;
    app->handler_count++;
    app->features |= features;
    return FXL_OK;
}

uint16_t fxl_app_session(const fxl_app_t *app) { return app->session; }

uint32_t fxl_app_session_mix(uint32_t h, uint32_t v)
{
    /* murmur3's finalizer over h ^ v, h rotated first so that mix(a, b) != mix(b, a) */
    h = (h << 13 | h >> 19) ^ v;
    h ^= h >> 16;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13;
    h *= 0xC2B2AE35u;
    h ^= h >> 16;
    return h;
}
const uint32_t *fxl_app_stats(const fxl_app_t *app) { return app->stats; }

/* ------------------------------------------------------------------ sending */
static void link_send(fxl_app_t *app, const uint8_t *bytes, size_t n)
{
    app->cfg.link.write(app->cfg.link.ctx, bytes, n);
    app->stats[PROTO_STAT_TX_BYTES] += (uint32_t)n;
}

static void send_ack(fxl_app_t *app)
{
    proto_header_t h;
    uint8_t pay[PROTO_ACK_BYTES];
    size_t n;
    h.version = PROTO_VERSION;
    h.type = PROTO_ACK;
    h.session = app->session;
    h.seq = (uint16_t)(app->rx_next - 1u);
    h.ack = app->rx_next;
    h.length = 0;
    proto_put16(pay, app->error_count);
    n = proto_frame_encode(&h, pay, sizeof pay, app->ack_buf, sizeof app->ack_buf);
    link_send(app, app->ack_buf, n);
    app->ack_pending = 0;
    app->unacked_bytes = 0;
}

/* Sends type + payload as the answer to request seq and keeps it for a duplicate of seq. */
static void send_frame(fxl_app_t *app, uint16_t seq, uint8_t type, const uint8_t *payload, size_t n,
                       int cache)
{
    proto_header_t h;
    h.version = PROTO_VERSION;
    h.type = type;
    h.session = app->session;
    h.seq = seq;
    h.ack = app->rx_next;
    h.length = 0;
    if (cache) {
        app->reply_len = proto_frame_encode(&h, payload, n, app->tx, app->tx_cap);
        app->reply_seq = seq;
        app->reply_valid = app->reply_len > 0;
        link_send(app, app->tx, app->reply_len);
        app->ack_pending = 0;
        app->unacked_bytes = 0;
    } else {
        /* short unsequenced answers (ERRORs about a frame as a whole): they do not answer the
         * requests applied before them, whose ACK stays due (a host drops E_SESSION unread) */
        uint8_t out[PROTO_WIRE_BYTES(PROTO_ERROR_MIN_BYTES + PROTO_MAX_MSG)];
        size_t w = proto_frame_encode(&h, payload, n, out, sizeof out);
        link_send(app, out, w);
    }
}

static void send_reply(fxl_app_t *app, uint16_t seq, uint8_t type, const uint8_t *payload, size_t n)
{
    send_frame(app, seq, type, payload, n, 1);
}

static void send_error_counted(fxl_app_t *app, uint16_t seq, uint8_t req_type, proto_err_t code,
                               const char *msg, int counted)
{
    uint8_t pay[PROTO_ERROR_MIN_BYTES + PROTO_MAX_MSG];
    size_t n, i;
    proto_error_t *e = &app->last_error;
    e->code = (uint8_t)code;
    e->req_type = req_type;
    e->reserved = counted ? 0u : PROTO_ERROR_FRAME;
    for (i = 0; i < PROTO_MAX_MSG && msg && msg[i]; i++)
        e->msg[i] = msg[i];
    e->msg[i] = 0;
    app->last_error_seq = seq;
    if (counted)
        app->error_count++;
    app->stats[PROTO_STAT_ERRORS_SENT]++;
    n = proto_encode_error(e, pay, sizeof pay);
    send_frame(app, seq, PROTO_ERROR, pay, n, counted);
}

/* An ERROR for a request of this session: counted in the error count every ACK carries, so a
 * host that lost the ERROR frame still learns that something failed. */
static void send_error(fxl_app_t *app, uint16_t seq, uint8_t req_type, proto_err_t code, const char *msg)
{
    send_error_counted(app, seq, req_type, code, msg, 1);
}

/* ------------------------------------------------------------------ requests */
static void handle_hello(fxl_app_t *app, const proto_header_t *h, const uint8_t *payload)
{
    proto_hello_t hello;
    proto_hello_info_t info;
    uint8_t pay[PROTO_HELLO_INFO_BYTES];
    size_t n;
    if (proto_decode_hello(payload, h->length, &hello) != PROTO_OK) {
        /* about the frame, as HELLO is unsequenced: not counted, and the last answer stays
         * cached for a retransmission of its request */
        send_error_counted(app, h->seq, h->type, PROTO_E_LENGTH, "HELLO payload must be 8 bytes", 0);
        return;
    }
    /* min(host's wish, device's limit), and never below 256: a wish under 256 (a host with
     * small buffers) gets 256, not the device's whole limit */
    app->max_payload = app->cfg.max_payload;
    if (hello.max_payload < app->max_payload)
        app->max_payload = hello.max_payload > PROTO_DEFAULT_PAYLOAD ? hello.max_payload
                                                                     : PROTO_DEFAULT_PAYLOAD;
    memset(&info, 0, sizeof info);
    info.proto_version = PROTO_VERSION;
    info.pixel_format = app->cfg.panel.format;
    info.max_payload = app->max_payload;
    info.rx_window = app->cfg.link.rx_capacity;
    info.width = app->cfg.panel.width;
    info.height = app->cfg.panel.height;
    info.mesh_memory = app->cfg.mesh_bytes;
    info.features = app->features;
    info.fw_version = FXL_APP_FW_VERSION;
    info.max_meshes = app->cfg.max_meshes;
    info.max_objects = app->cfg.max_objects;
    info.max_vertices = app->cfg.max_vertices;
    info.band_rows = app->cfg.panel.band_rows;
    info.clock_hz = app->cfg.clock.ticks ? app->cfg.clock.hz : 0u;
    info.session = app->session;
    info.max_lights = FXL_MAX_LIGHTS;
    info.mesh_free = fxl__scene_largest_gap(app);
    n = proto_encode_hello_info(&info, pay, sizeof pay);
    /* Not cached as a reply: HELLO is unsequenced and may be repeated at any time. */
    {
        proto_header_t r;
        uint8_t out[PROTO_WIRE_BYTES(PROTO_HELLO_INFO_BYTES)];
        r.version = PROTO_VERSION;
        r.type = PROTO_HELLO_INFO;
        r.session = app->session;
        r.seq = h->seq;
        r.ack = app->rx_next;
        r.length = 0;
        n = proto_frame_encode(&r, pay, n, out, sizeof out);
        link_send(app, out, n);
    }
}

static void dispatch(fxl_app_t *app, const proto_header_t *h, const uint8_t *payload)
{
    fxl_app_reply_t reply;
    proto_err_t err;
    uint8_t i;
    reply.type = (uint8_t)(h->type | PROTO_REPLY);
    reply.payload = app->scratch;
    reply.cap = app->max_payload < app->cfg.max_payload ? app->cfg.max_payload : app->max_payload;
    reply.len = 0;
    reply.msg = NULL;
    if (h->type == PROTO_NOP) {
        err = h->length == 0 ? PROTO_OK : PROTO_E_LENGTH;
        reply.msg = "NOP has no payload";
    } else if (h->type == PROTO_LAST_ERROR && h->length != 0) {
        /* refused like NOP's and STATS': a later version may give LAST_ERROR an argument */
        err = PROTO_E_LENGTH;
        reply.msg = "LAST_ERROR has no payload";
    } else if (h->type == PROTO_LAST_ERROR) {
        uint8_t pay[PROTO_ERROR_MIN_BYTES + PROTO_MAX_MSG];
        size_t n = proto_encode_error(&app->last_error, pay, sizeof pay);
        send_reply(app, h->seq, PROTO_ERROR, pay, n);
        return;
    } else if (h->type >= PROTO_MESH_CREATE && h->type <= PROTO_RESET) {
        err = fxl__scene_handle(app, h, payload, &reply);
    } else {
        err = PROTO_E_TYPE;
        reply.msg = "unknown message type";
        for (i = 0; i < app->handler_count; i++)
            if (h->type >= app->handlers[i].first && h->type <= app->handlers[i].last) {
                err = app->handlers[i].fn(app->handlers[i].user, app, h, payload, &reply);
                break;
            }
    }
    if (err != PROTO_OK)
        send_error(app, h->seq, h->type, err, reply.msg ? reply.msg : "request failed");
    else if (reply.len > 0 || reply.type != (uint8_t)(h->type | PROTO_REPLY))
        send_reply(app, h->seq, reply.type, reply.payload, reply.len);
    else
        app->ack_pending = 1;
}

/* Replay: the recording went on across a reset of the device it was made on (a request of
 * a session not seen before), and the host started again from the new session's first
 * sequence number. Done as that reset did it, but for what HELLO negotiated since. */
static void replay_reset(fxl_app_t *app)
{
    app->replay_prev = app->replay_session;
    app->rx_started = 0;
    app->error_count = 0;
    app->ack_pending = 0;
    app->reply_valid = 0;
    app->unacked_bytes = 0;
    memset(&app->last_error, 0, sizeof app->last_error);
    fxl__scene_reset(app);
}

static void handle_frame(fxl_app_t *app, uint8_t *buf, size_t len, size_t wire_len)
{
    proto_header_t h;
    const uint8_t *payload;
    proto_err_t err = proto_frame_decode(buf, len, &h, &payload);
    if (err == PROTO_E_FRAME) {
        app->stats[PROTO_STAT_RX_BAD_FRAMES]++;
        return;
    }
    app->stats[PROTO_STAT_RX_FRAMES]++;
    if ((h.type & PROTO_REPLY) || h.type == PROTO_ACK || h.type == PROTO_ERROR)
        return; /* device-to-host types: an echo, never a request */
    if (err == PROTO_E_VERSION) {
        send_error_counted(app, h.seq, h.type, err, "unsupported protocol version", 0);
        return;
    }
    if (err != PROTO_OK) {
        send_error_counted(app, h.seq, h.type, err, "header length disagrees with the frame", 0);
        return;
    }
    if (h.type == PROTO_HELLO) {
        handle_hello(app, &h, payload);
        return;
    }
    if (app->cfg.replay) {
        if (app->rx_started && h.session != app->replay_session) {
            if (h.session == app->replay_prev) {
                /* late on the line after the reset: the device refused it (E_SESSION) */
                send_error_counted(app, h.seq, h.type, PROTO_E_SESSION,
                                   "session changed (device reset): send HELLO", 0);
                return;
            }
            replay_reset(app);
        }
        if (!app->rx_started) {
            app->rx_next = h.seq;
            app->replay_session = h.session;
        }
        app->rx_started = 1;
    } else if (h.session != app->session) {
        /* a request from before a device reset: never applied */
        send_error_counted(app, h.seq, h.type, PROTO_E_SESSION,
                           "session changed (device reset): send HELLO", 0);
        return;
    }
    if (h.seq != app->rx_next) {
        if (proto_seq_before(h.seq, app->rx_next)) {
            app->stats[PROTO_STAT_RX_DUPLICATES]++;
            if (app->reply_valid && app->reply_seq == h.seq) {
                link_send(app, app->tx, app->reply_len);
                return;
            }
        } else {
            app->stats[PROTO_STAT_RX_OUT_OF_ORDER]++;
        }
        app->ack_pending = 1;
        return;
    }
    app->rx_next++;
    app->unacked_bytes += (uint32_t)wire_len;
    if (h.length > app->max_payload && h.length > PROTO_DEFAULT_PAYLOAD) {
        /* only reachable when HELLO negotiated a smaller maximum than the buffer holds; refused
         * at its turn like any request, so a retransmission of it gets this ERROR from the cache */
        send_error(app, h.seq, h.type, PROTO_E_TOO_LARGE, "payload over the negotiated maximum");
        return;
    }
    dispatch(app, &h, payload);
    if (app->ack_pending && app->unacked_bytes >= app->cfg.link.rx_capacity / 2u)
        send_ack(app);
}

static int feed(fxl_app_t *app, const uint8_t *data, size_t n)
{
    int frames = 0;
    app->stats[PROTO_STAT_RX_BYTES] += (uint32_t)n;
    while (n) {
        size_t used = 0;
        proto_rx_event_t ev = proto_rx_feed(&app->rx, data, n, &used);
        data += used;
        n -= used;
        if (ev == PROTO_RX_FRAME) {
            handle_frame(app, app->rx.buf, app->rx.len, app->rx.len + 1u);
            proto_rx_reset(&app->rx);
            frames++;
        } else if (ev == PROTO_RX_OVERSIZE) {
            app->stats[PROTO_STAT_RX_OVERSIZE]++;
            send_error_counted(app, 0xFFFFu, 0, PROTO_E_TOO_LARGE,
                               "frame longer than the receive buffer", 0);
        }
    }
    return frames;
}

int fxl_app_feed(fxl_app_t *app, const uint8_t *data, size_t n)
{
    int frames = feed(app, data, n);
    if (app->ack_pending)
        send_ack(app);
    return frames;
}

int fxl_app_poll(fxl_app_t *app)
{
    uint8_t chunk[128];
    int frames = 0;
    /* what the link and the frame buffer hold together, saturated (a link of almost 4 GiB
     * would wrap the sum to a few bytes) */
    uint32_t cap = (uint32_t)app->rx.cap, budget = app->cfg.link.rx_capacity;
    budget = budget > UINT32_MAX - cap ? UINT32_MAX : budget + cap;
    if (app->cfg.link.lost) {
        uint32_t lost = app->cfg.link.lost(app->cfg.link.ctx);
        app->stats[PROTO_STAT_RX_OVERRUNS] += lost - app->lost_seen;
        app->lost_seen = lost;
    }
    for (;;) {
        size_t n = app->cfg.link.read(app->cfg.link.ctx, chunk, sizeof chunk);
        if (n == 0)
            break;
        frames += feed(app, chunk, n);
        if (budget <= n)
            break;
        budget -= (uint32_t)n;
    }
    if (app->ack_pending)
        send_ack(app);
    return frames;
}
