/* The device loop against a fake link: HELLO, uploads with duplicates and gaps, atomic commit,
 * validation of every request kind (error code, and the state unchanged), sequence wraparound,
 * sessions, readback against a direct render, added handlers. */
#include <stdlib.h>
#include <string.h>

#include "fxt.h"
#include "fixel/app.h"

/* ------------------------------------------------------------------ fake link */
/* fake link and wire helpers */
#include "app_wire.h"

#define W 48
#define H 32
static uint8_t mem[4u << 20];
static uint32_t frame_fb[W * H];
static int flushes;

static void fb_flush(void *user, const fxl_rect_t *r, const uint8_t *px, uint32_t stride)
{
    int x, y;
    (void)user;
    for (y = 0; y < r->h; y++)
        for (x = 0; x < r->w; x++) {
            const uint8_t *p = px + (size_t)y * stride + 2u * (size_t)x;
            uint16_t v = (uint16_t)(p[0] | (p[1] << 8));
            frame_fb[(r->y + y) * W + r->x + x] = v;
        }
    flushes++;
}

static uint32_t setup_vert_cap;   /* 0: the default */

/* The tests' device: the fake link, a W x H RGB565 panel in 8-row bands, small stores. */
static void base_config(fxl_app_config_t *cfg)
{
    fxl_app_config_defaults(cfg);
    cfg->link.read = fake_read;
    cfg->link.write = fake_write;
    cfg->panel.width = W;
    cfg->panel.height = H;
    cfg->panel.format = (uint8_t)FXL_FMT_RGB565_LE;
    cfg->panel.band_rows = 8;
    cfg->panel.flush = fb_flush;
    cfg->max_payload = 512;
    cfg->mesh_bytes = 4096;
    cfg->max_meshes = 4;
    cfg->max_objects = 4;
}

static void setup_panel(uint16_t band_rows, fxl_format_t format, fxl_flush_fn flush)
{
    fxl_app_config_t cfg;
    base_config(&cfg);
    if (setup_vert_cap)
        cfg.vert_cap = setup_vert_cap;
    cfg.link.lost = fake_lost_fn;
    cfg.link.rx_capacity = 2048;
    cfg.panel.format = (uint8_t)format;
    cfg.panel.band_rows = band_rows;
    cfg.panel.flush = flush;
    cfg.session_seed = 77;
    FXT_CHECK(fxl_app_mem_bytes(&cfg) <= sizeof mem);
    FXT_CHECK_EQ_I(fxl_app_init(&app, &cfg, mem, sizeof mem), FXL_OK);
    out_len = 0;
    seq = 0;
}

/* A start of the device loop (setup's configuration) with this seed, after session prev. */
static uint16_t start_session(uint16_t seed, uint16_t prev)
{
    fxl_app_config_t cfg;
    base_config(&cfg);
    cfg.session_seed = seed;
    cfg.session_prev = prev;
    if (fxl_app_init(&app, &cfg, mem, sizeof mem) != FXL_OK)
        return 0;
    return fxl_app_session(&app);
}

static void setup(uint16_t band_rows)
{
    setup_panel(band_rows, FXL_FMT_RGB565_LE, fb_flush);
}


/* ------------------------------------------------------------------ scene helpers */
static size_t tri_blob(uint8_t *b, int32_t z, uint16_t bad_index)
{
    /* one triangle covering the left half of the screen, CCW, 3 vertices, colours */
    static const int32_t pos[9] = {-65536, -65536, 0, 65536, -65536, 0, -65536, 65536, 0};
    static const uint32_t col[3] = {0xFF0000, 0x00FF00, 0x0000FF};
    uint16_t idx[3] = {0, 1, 2};
    size_t at = 8;
    int i;
    if (bad_index)
        idx[2] = bad_index;
    proto_put16(b, 3);
    proto_put16(b + 2, 1);
    proto_put16(b + 4, 1);
    proto_put16(b + 6, 0);
    for (i = 0; i < 9; i++, at += 4)
        proto_put32(b + at, (uint32_t)(i % 3 == 2 ? z : pos[i]));
    for (i = 0; i < 3; i++, at += 4)
        proto_put32(b + at, col[i]);
    for (i = 0; i < 3; i++, at += 2)
        proto_put16(b + at, idx[i]);
    return at;
}

static frame_t *create(uint16_t id, uint32_t size, uint32_t crc)
{
    uint8_t p[PROTO_MESH_CREATE_BYTES];
    proto_mesh_create_t c;
    c.mesh_id = id;
    c.kind = PROTO_MESH_KIND_TRIS;
    c.flags = 0;
    c.size = size;
    c.crc = crc;
    proto_encode_mesh_create(&c, p, sizeof p);
    return xfer(PROTO_MESH_CREATE, p, sizeof p);
}

static frame_t *write_chunk(uint16_t id, uint32_t off, const uint8_t *d, uint16_t n)
{
    static uint8_t p[PROTO_MAX_PAYLOAD];
    proto_mesh_write_t w;
    w.mesh_id = id;
    w.offset = off;
    w.data = d;
    w.len = n;
    return xfer(PROTO_MESH_WRITE, p, proto_encode_mesh_write(&w, p, sizeof p));
}

static frame_t *id_msg(uint8_t type, uint16_t id)
{
    uint8_t p[2];
    proto_put16(p, id);
    return xfer(type, p, 2);
}

static proto_mesh_status_t status(uint16_t id)
{
    proto_mesh_status_t st;
    frame_t *f = id_msg(PROTO_MESH_STATUS, id);
    memset(&st, 0, sizeof st);
    FXT_CHECK(f && f->h.type == (PROTO_MESH_STATUS | PROTO_REPLY));
    if (f)
        proto_decode_mesh_status(f->payload, f->h.length, &st);
    return st;
}

static void upload(uint16_t id, const uint8_t *blob, size_t n)
{
    size_t off;
    FXT_CHECK(acked(create(id, (uint32_t)n, proto_crc32(0, blob, n))));
    for (off = 0; off < n; off += 16) {
        uint16_t len = (uint16_t)(n - off < 16 ? n - off : 16);
        FXT_CHECK(acked(write_chunk(id, (uint32_t)off, blob + off, len)));
    }
    FXT_CHECK(acked(id_msg(PROTO_MESH_COMMIT, id)));
}

static frame_t *set_object(uint16_t obj, uint16_t mesh)
{
    uint8_t p[PROTO_SET_OBJECT_BYTES];
    proto_set_object_t o;
    memset(&o, 0, sizeof o);
    o.object_id = obj;
    o.mesh_id = mesh;
    o.flags = PROTO_OBJ_VISIBLE;
    o.color = 0xFFFFFF;
    o.shininess = 8;
    o.shade = FXL_SHADE_GOURAUD;
    o.cull = FXL_CULL_NONE;
    o.texture_id = PROTO_NO_TEXTURE;
    proto_encode_set_object(&o, p, sizeof p);
    return xfer(PROTO_SET_OBJECT, p, sizeof p);
}

static frame_t *set_matrix(uint16_t obj, int32_t tx)
{
    uint8_t p[PROTO_SET_MATRIX_BYTES];
    proto_set_matrix_t m;
    int i;
    memset(&m, 0, sizeof m);
    m.object_id = obj;
    for (i = 0; i < 4; i++)
        m.m[i * 5] = 65536;
    m.m[12] = tx;
    proto_encode_set_matrix(&m, p, sizeof p);
    return xfer(PROTO_SET_MATRIX, p, sizeof p);
}

static frame_t *draw(void)
{
    uint8_t p[4] = {0, 0, 0, 0};
    return xfer(PROTO_DRAW_FRAME, p, 4);
}

/* Sends READBACK of the rectangle in the given pixel format; the reply frame (or NULL). */
static frame_t *readback_req(uint16_t x, uint16_t y, uint16_t w, uint16_t h, uint8_t format)
{
    uint8_t p[PROTO_READBACK_BYTES];
    proto_readback_t rb;
    memset(&rb, 0, sizeof rb);
    rb.x = x;
    rb.y = y;
    rb.w = w;
    rb.h = h;
    rb.format = format;
    proto_encode_readback(&rb, p, sizeof p);
    return xfer(PROTO_READBACK, p, sizeof p);
}

static int readback(uint16_t x, uint16_t y, uint16_t w, uint16_t h, uint8_t *rgb)
{
    frame_t *f = readback_req(x, y, w, h, PROTO_PIX_RGB888);
    if (!f || f->h.type != (PROTO_READBACK | PROTO_REPLY) || f->h.length != 12u + 3u * w * h)
        return err_of(f) ? -err_of(f) : -100;
    memcpy(rgb, f->payload + 12, 3u * w * h);
    return 0;
}

/* READBACK in the panel's own format (PROTO_PIX_NATIVE): the reply's pixel bytes, or -code. */
static int readback_native(uint16_t x, uint16_t y, uint16_t w, uint16_t h, uint8_t *out, size_t expect)
{
    frame_t *f = readback_req(x, y, w, h, PROTO_PIX_NATIVE);
    if (!f || f->h.type != (PROTO_READBACK | PROTO_REPLY))
        return err_of(f) ? -err_of(f) : -100;
    if (f->h.length != 12u + expect || f->payload[8] != PROTO_PIX_NATIVE)
        return -101;
    memcpy(out, f->payload + 12, expect);
    return 0;
}

/* What a native-format panel received through DRAW_FRAME's flushes: the stored bits of each
 * pixel (RGB565: the two bytes in wire order as p[0] | p[1] << 8; GRAY8 the byte; GRAY4 the
 * nibble; MONO1 the bit), read straight from the flushed band by the layout render.h states. */
static uint16_t panel_raw[H][W];
static fxl_format_t panel_fmt;

static void raw_flush(void *user, const fxl_rect_t *r, const uint8_t *px, uint32_t stride)
{
    int x, y;
    (void)user;
    for (y = r->y; y < r->y + r->h; y++)
        for (x = r->x; x < r->x + r->w; x++) {
            const uint8_t *row = px + (size_t)(y - r->y) * stride;
            uint16_t v = 0;
            switch (panel_fmt) {
            case FXL_FMT_RGB565_LE: case FXL_FMT_RGB565_BE:
                v = (uint16_t)(row[2 * (x - r->x)] | (row[2 * (x - r->x) + 1] << 8));
                break;
            case FXL_FMT_GRAY8: v = row[x - r->x]; break;
            case FXL_FMT_GRAY4: {
                uint8_t b = px[(size_t)(y - r->y) * stride + (size_t)(x / 2 - r->x / 2)];
                v = (uint16_t)((x & 1) ? (b & 15u) : (b >> 4));
                break;
            }
            case FXL_FMT_MONO1:
                v = (uint16_t)((px[(size_t)((y >> 3) - (r->y >> 3)) * stride + (size_t)(x - r->x)] >> (y & 7)) & 1u);
                break;
            default: break;
            }
            panel_raw[y][x] = v;
        }
}

/* Pixel (x, y) of a native READBACK reply of width w, unpacked by the layout PROTOCOL.md gives. */
static uint16_t native_at(const uint8_t *b, fxl_format_t fmt, uint16_t w, int x, int y)
{
    switch (fmt) {
    case FXL_FMT_RGB565_LE: case FXL_FMT_RGB565_BE:
        return (uint16_t)(b[(y * w + x) * 2] | (b[(y * w + x) * 2 + 1] << 8));
    case FXL_FMT_GRAY8: return b[y * w + x];
    case FXL_FMT_GRAY4: {
        uint8_t v = b[y * ((w + 1) / 2) + x / 2];
        return (uint16_t)((x & 1) ? (v & 15u) : (v >> 4));
    }
    case FXL_FMT_MONO1: return (uint16_t)((b[(y / 8) * w + x] >> (y % 8)) & 1u);
    default: return 0xFFFF;
    }
}

/* ------------------------------------------------------------------ tests */
static void test_hello(void)
{
    uint8_t p[PROTO_HELLO_BYTES];
    proto_hello_t h;
    proto_hello_info_t info;
    frame_t *f;
    setup(8);
    h.host_features = 0;
    h.max_payload = 4096;
    h.reserved = 0;
    proto_encode_hello(&h, p, sizeof p);
    f = xfer_raw(PROTO_HELLO, 0, 0, p, sizeof p);
    FXT_CHECK(f && f->h.type == PROTO_HELLO_INFO);
    if (!f)
        return;
    FXT_CHECK_EQ_I(proto_decode_hello_info(f->payload, f->h.length, &info), PROTO_OK);
    FXT_CHECK_EQ_I(info.max_payload, 512); /* min(4096 wished, 512 configured) */
    FXT_CHECK_EQ_I(info.rx_window, 2048);
    FXT_CHECK_EQ_I(info.width, W);
    FXT_CHECK_EQ_I(info.height, H);
    FXT_CHECK_EQ_I(info.session, fxl_app_session(&app));
    FXT_CHECK_EQ_I(f->h.session, fxl_app_session(&app));
    FXT_CHECK(fxl_app_session(&app) != 0);
    FXT_CHECK_EQ_I(f->h.ack, 0);
    FXT_CHECK_EQ_I(info.mesh_memory, 4096);
    FXT_CHECK_EQ_I(info.mesh_free, 4096);
    /* HELLO's seq is echoed unchanged (fixel.link numbers its HELLOs by it), nothing moved */
    f = xfer_raw(PROTO_HELLO, 0xBEEF, 0x1234, p, sizeof p);
    FXT_CHECK(f && f->h.type == PROTO_HELLO_INFO && f->h.seq == 0xBEEF && f->h.ack == 0);
    /* a short HELLO is an error, not a crash */
    f = xfer_raw(PROTO_HELLO, 0, 0, p, 3);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_LENGTH);
}

/* HELLO negotiates min(host's wish, device's limit), at least 256: a wish below 256 gets 256
 * (and a 300-byte request is then over it), not the device's whole limit. */
static void test_hello_small_wish(void)
{
    static uint8_t big[300];
    uint8_t p[PROTO_HELLO_BYTES];
    proto_hello_t h;
    proto_hello_info_t info;
    frame_t *f;
    uint16_t wish[3] = {0, 100, 255};
    int i;
    for (i = 0; i < 3; i++) {
        setup(8);
        h.host_features = 0;
        h.max_payload = wish[i];
        h.reserved = 0;
        proto_encode_hello(&h, p, sizeof p);
        f = xfer_raw(PROTO_HELLO, 0, 0, p, sizeof p);
        FXT_CHECK(f && f->h.type == PROTO_HELLO_INFO);
        if (!f)
            return;
        FXT_CHECK_EQ_I(proto_decode_hello_info(f->payload, f->h.length, &info), PROTO_OK);
        FXT_CHECK_EQ_I(info.max_payload, PROTO_DEFAULT_PAYLOAD);
        memset(big, 0x5A, sizeof big);
        FXT_CHECK_EQ_I(err_of(xfer(PROTO_MESH_WRITE, big, sizeof big)), PROTO_E_TOO_LARGE);
    }
}

static void test_upload_duplicates_and_gaps(void)
{
    uint8_t blob[256];
    size_t n;
    proto_mesh_status_t st;
    frame_t *f;
    setup(8);
    n = tri_blob(blob, 0, 0);
    FXT_CHECK(acked(create(1, (uint32_t)n, proto_crc32(0, blob, n))));
    FXT_CHECK(acked(write_chunk(1, 0, blob, 20)));
    /* the same frame again (same seq): re-acked, not applied */
    seq--;
    f = write_chunk(1, 0, blob, 20);
    FXT_CHECK(f && f->h.type == PROTO_ACK);
    FXT_CHECK_EQ_I(fxl_app_stats(&app)[PROTO_STAT_RX_DUPLICATES], 1);
    st = status(1);
    FXT_CHECK_EQ_I(st.state, PROTO_MESH_UPLOADING);
    FXT_CHECK_EQ_I(st.next_offset, 20);
    /* a frame from the future (one lost before it): dropped, the ACK says where to resume */
    seq++;
    f = write_chunk(1, 20, blob + 20, 20);
    FXT_CHECK(f && f->h.type == PROTO_ACK && f->h.ack == (uint16_t)(seq - 2));
    FXT_CHECK_EQ_I(fxl_app_stats(&app)[PROTO_STAT_RX_OUT_OF_ORDER], 1);
    seq -= 2;
    st = status(1);
    FXT_CHECK_EQ_I(st.next_offset, 20);
    /* a duplicate of a query gets its reply again */
    seq--;
    f = id_msg(PROTO_MESH_STATUS, 1);
    FXT_CHECK(f && f->h.type == (PROTO_MESH_STATUS | PROTO_REPLY));
    /* wrong offset: error, state unchanged */
    f = write_chunk(1, 10, blob, 10);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_OFFSET);
    /* commit of an incomplete upload */
    FXT_CHECK_EQ_I(err_of(id_msg(PROTO_MESH_COMMIT, 1)), PROTO_E_STATE);
    FXT_CHECK(acked(write_chunk(1, 20, blob + 20, (uint16_t)(n - 20))));
    /* a write past the end */
    FXT_CHECK_EQ_I(err_of(write_chunk(1, (uint32_t)n, blob, 4)), PROTO_E_OFFSET);
    FXT_CHECK(fxl_app_mesh(&app, 1) == NULL);
    FXT_CHECK(acked(id_msg(PROTO_MESH_COMMIT, 1)));
    FXT_CHECK(fxl_app_mesh(&app, 1) != NULL);
    FXT_CHECK_EQ_I(fxl_app_mesh(&app, 1)->tri_count, 1);
    st = status(1);
    FXT_CHECK_EQ_I(st.state, PROTO_MESH_READY);
    FXT_CHECK_EQ_I(st.committed_size, n);
    /* a re-CREATE of the same upload after commit starts a new one; identical CREATE while
     * uploading keeps the progress (resume) */
    FXT_CHECK(acked(create(2, (uint32_t)n, 1234)));
    FXT_CHECK(acked(write_chunk(2, 0, blob, 8)));
    FXT_CHECK(acked(create(2, (uint32_t)n, 1234)));
    FXT_CHECK_EQ_I(status(2).next_offset, 8);
    FXT_CHECK(acked(create(2, (uint32_t)n, 999)));
    FXT_CHECK_EQ_I(status(2).next_offset, 0);
    /* MESH_DELETE drops an upload left open, and its room in the store with it */
    FXT_CHECK(acked(create(3, 3000, 1)));
    FXT_CHECK_EQ_I(err_of(create(0, 3000, 2)), PROTO_E_NO_MEMORY);
    FXT_CHECK(acked(id_msg(PROTO_MESH_DELETE, 3)));
    FXT_CHECK_EQ_I(status(3).state, PROTO_MESH_NONE);
    FXT_CHECK(acked(create(0, 3000, 2)));
    /* a frame of a device-to-host type at the expected seq is no request: dropped unanswered,
     * its seq not taken */
    FXT_CHECK(xfer_raw(PROTO_ACK, seq, fxl_app_session(&app), NULL, 0) == NULL);
    FXT_CHECK(xfer_raw(PROTO_ERROR, seq, fxl_app_session(&app), NULL, 0) == NULL);
    FXT_CHECK(xfer_raw(PROTO_MESH_STATUS | PROTO_REPLY, seq, fxl_app_session(&app), NULL, 0) == NULL);
    FXT_CHECK(acked(xfer(PROTO_NOP, NULL, 0)));
}

static void test_validation_keeps_state(void)
{
    uint8_t blob[256], p[8];
    size_t n;
    frame_t *f;
    uint16_t before;
    setup(8);
    hello();
    n = tri_blob(blob, 0, 0);
    upload(0, blob, n);
    FXT_CHECK(acked(set_object(0, 0)));
    /* ids out of range, unknown objects and meshes */
    FXT_CHECK_EQ_I(err_of(set_object(9, 0)), PROTO_E_RANGE);
    FXT_CHECK_EQ_I(err_of(set_object(1, 9)), PROTO_E_RANGE);
    FXT_CHECK_EQ_I(err_of(set_object(1, 3)), PROTO_E_NO_MESH);
    FXT_CHECK_EQ_I(err_of(set_matrix(2, 0)), PROTO_E_NO_OBJECT);
    FXT_CHECK_EQ_I(err_of(set_matrix(200, 0)), PROTO_E_RANGE);
    /* matrices outside the renderer's stated range are refused, the old one stays */
    FXT_CHECK(acked(set_matrix(0, 65536)));
    FXT_CHECK_EQ_I(err_of(set_matrix(0, (int32_t)1 << 30)), PROTO_E_ARG);
    FXT_CHECK_EQ_I(app.objects[0].model.m[12], 65536);
    FXT_CHECK_EQ_I(err_of(id_msg(PROTO_MESH_STATUS, 77)), PROTO_E_RANGE);
    FXT_CHECK_EQ_I(err_of(id_msg(PROTO_MESH_DELETE, 3)), PROTO_E_NO_MESH);
    /* sizes over the limits */
    FXT_CHECK_EQ_I(err_of(create(1, 1u << 20, 0)), PROTO_E_NO_MEMORY);
    FXT_CHECK_EQ_I(err_of(create(1, 4040, 0)), PROTO_E_NO_MEMORY); /* mesh 0 holds 64 of 4096 */
    /* malformed lengths */
    FXT_CHECK_EQ_I(err_of(xfer(PROTO_SET_MATRIX, p, 8)), PROTO_E_LENGTH);
    FXT_CHECK_EQ_I(err_of(xfer(PROTO_SET_STATE, p, 7)), PROTO_E_LENGTH);
    FXT_CHECK_EQ_I(err_of(xfer(PROTO_NOP, p, 1)), PROTO_E_LENGTH);
    FXT_CHECK_EQ_I(err_of(xfer(PROTO_DRAW_FRAME, p, 0)), PROTO_E_LENGTH);
    FXT_CHECK_EQ_I(err_of(xfer(0x3E, p, 0)), PROTO_E_TYPE);
    FXT_CHECK_EQ_I(err_of(xfer(0x45, p, 0)), PROTO_E_TYPE); /* no bootloader handler added */
    /* bad state key: nothing of the message applied */
    proto_put16(p, PROTO_STATE_CLEAR_RGB);
    proto_put16(p + 2, 0);
    proto_put32(p + 4, 0x123456);
    FXT_CHECK(acked(xfer(PROTO_SET_STATE, p, 8)));
    proto_put32(p + 4, 0x01000000);
    FXT_CHECK_EQ_I(err_of(xfer(PROTO_SET_STATE, p, 8)), PROTO_E_ARG);
    FXT_CHECK_EQ_I(app.clear_color, 0x123456);
    /* CRC mismatch and bad contents at commit: rejected, the committed mesh stays */
    FXT_CHECK(acked(create(0, (uint32_t)n, 42)));
    FXT_CHECK(acked(write_chunk(0, 0, blob, (uint16_t)n)));
    FXT_CHECK_EQ_I(err_of(id_msg(PROTO_MESH_COMMIT, 0)), PROTO_E_CRC);
    n = tri_blob(blob, 0, 7); /* index 7 >= 3 vertices */
    FXT_CHECK(acked(create(0, (uint32_t)n, proto_crc32(0, blob, n))));
    FXT_CHECK(acked(write_chunk(0, 0, blob, (uint16_t)n)));
    f = id_msg(PROTO_MESH_COMMIT, 0);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_MESH);
    FXT_CHECK(f && strstr((const char *)f->payload + 4, "index") != NULL);
    FXT_CHECK(fxl_app_mesh(&app, 0) != NULL && fxl_app_mesh(&app, 0)->indices[2] == 2);
    /* every ERROR is counted in the ACKs, so a lost ERROR frame is still noticed */
    f = xfer(PROTO_NOP, p, 0);
    FXT_CHECK(f && f->h.type == PROTO_ACK && proto_get16(f->payload) == app.error_count);
    FXT_CHECK(app.error_count >= 15);
    /* LAST_ERROR repeats the last one */
    f = xfer(PROTO_LAST_ERROR, p, 0);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_MESH);
    /* it has no payload: one with a payload is refused (E_LENGTH, counted) like NOP's, and
     * is then the last error itself */
    before = app.error_count;
    f = xfer(PROTO_LAST_ERROR, p, 3);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_LENGTH);
    FXT_CHECK(f && f->payload[1] == PROTO_LAST_ERROR && (proto_get16(f->payload + 2) & PROTO_ERROR_FRAME) == 0);
    FXT_CHECK_EQ_I(app.error_count, (uint16_t)(before + 1));
    f = xfer(PROTO_LAST_ERROR, p, 0);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_LENGTH);
    FXT_CHECK(f && f->payload[1] == PROTO_LAST_ERROR);
    FXT_CHECK(acked(draw()));
}

/* Is f an ERROR whose message contains `what`? */
static int err_says(const frame_t *f, const char *what)
{
    char msg[PROTO_MAX_MSG + 1];
    size_t n;
    if (!f || f->h.type != PROTO_ERROR || f->h.length < PROTO_ERROR_MIN_BYTES)
        return 0;
    n = f->h.length - PROTO_ERROR_MIN_BYTES;
    memcpy(msg, f->payload + PROTO_ERROR_MIN_BYTES, n);
    msg[n] = 0;
    return strstr(msg, what) != NULL;
}

/* Is f an ERROR E_ARG whose message contains `what`? */
static int refused_arg(const frame_t *f, const char *what)
{
    return err_of(f) == PROTO_E_ARG && err_says(f, what);
}

/* Reserved fields (PROTOCOL.md: "0" in the message table) are refused unless 0, with E_ARG
 * naming the field and nothing applied, so a later version can give them a meaning. */
static void test_reserved_fields_refused(void)
{
    uint8_t blob[256], p[PROTO_SET_MATRIX_BYTES], kv[16];
    proto_set_matrix_t m;
    proto_set_light_t l;
    proto_readback_t rb;
    proto_mesh_create_t c;
    proto_mesh_status_t st;
    size_t n;
    int i;
    setup(8);
    hello();
    n = tri_blob(blob, 0, 0);
    upload(0, blob, n);
    FXT_CHECK(acked(set_object(0, 0)));
    /* SET_MATRIX: object_id u16, 0 u16, 16 q16 */
    memset(&m, 0, sizeof m);
    for (i = 0; i < 4; i++)
        m.m[i * 5] = 65536;
    m.m[12] = 65536;
    m.reserved = 1;
    proto_encode_set_matrix(&m, p, sizeof p);
    FXT_CHECK(refused_arg(xfer(PROTO_SET_MATRIX, p, PROTO_SET_MATRIX_BYTES), "SET_MATRIX reserved"));
    FXT_CHECK_EQ_I(app.objects[0].model.m[12], 0);
    m.reserved = 0;
    proto_encode_set_matrix(&m, p, sizeof p);
    FXT_CHECK(acked(xfer(PROTO_SET_MATRIX, p, PROTO_SET_MATRIX_BYTES)));
    FXT_CHECK_EQ_I(app.objects[0].model.m[12], 65536);
    /* SET_LIGHT: index u8, kind u8, 0 u16, dir 3 q16, rgb u32 */
    memset(&l, 0, sizeof l);
    l.kind = PROTO_LIGHT_DIRECTIONAL;
    l.dir[2] = 65536;
    l.rgb = 0xFFFFFF;
    l.reserved = 0x8000;
    proto_encode_set_light(&l, p, sizeof p);
    FXT_CHECK(refused_arg(xfer(PROTO_SET_LIGHT, p, PROTO_SET_LIGHT_BYTES), "SET_LIGHT reserved"));
    FXT_CHECK_EQ_I(app.light_on[0], 0);
    l.reserved = 0;
    proto_encode_set_light(&l, p, sizeof p);
    FXT_CHECK(acked(xfer(PROTO_SET_LIGHT, p, PROTO_SET_LIGHT_BYTES)));
    FXT_CHECK_EQ_I(app.light_on[0], 1);
    /* SET_STATE: (key u16, 0 u16, value u32) pairs; a bad second pair keeps the first out */
    proto_put16(kv, PROTO_STATE_CLEAR_RGB);
    proto_put16(kv + 2, 0);
    proto_put32(kv + 4, 0x112233);
    proto_put16(kv + 8, PROTO_STATE_AMBIENT_RGB);
    proto_put16(kv + 10, 2);
    proto_put32(kv + 12, 0x010101);
    FXT_CHECK(refused_arg(xfer(PROTO_SET_STATE, kv, 16), "SET_STATE reserved u16 must be 0 in pair 1"));
    FXT_CHECK_EQ_I(app.clear_color, 0);
    FXT_CHECK_EQ_I(app.ambient, 0);
    proto_put16(kv + 10, 0);
    FXT_CHECK(acked(xfer(PROTO_SET_STATE, kv, 16)));
    FXT_CHECK_EQ_I(app.clear_color, 0x112233);
    /* READBACK: x, y, w, h u16, format u8, 3 x 0; each of the three bytes */
    for (i = 0; i < 3; i++) {
        memset(&rb, 0, sizeof rb);
        rb.w = 4;
        rb.h = 2;
        rb.format = PROTO_PIX_RGB888;
        rb.reserved[i] = 0x40;
        proto_encode_readback(&rb, p, sizeof p);
        FXT_CHECK(refused_arg(xfer(PROTO_READBACK, p, PROTO_READBACK_BYTES), "READBACK reserved"));
        }
    FXT_CHECK(readback_req(0, 0, 4, 2, PROTO_PIX_RGB888)->h.type == (PROTO_READBACK | PROTO_REPLY));
    /* MESH_CREATE: flags u8 (0), named as such and not as an unknown kind */
    c.mesh_id = 1;
    c.kind = PROTO_MESH_KIND_TRIS;
    c.flags = 1;
    c.size = (uint32_t)n;
    c.crc = proto_crc32(0, blob, n);
    proto_encode_mesh_create(&c, p, sizeof p);
    FXT_CHECK(refused_arg(xfer(PROTO_MESH_CREATE, p, PROTO_MESH_CREATE_BYTES), "MESH_CREATE flags"));
    st = status(1);
    FXT_CHECK_EQ_I(st.state, PROTO_MESH_NONE);
    /* SET_OBJECT: flags u32, bit 0 only; the object keeps its material */
    {
        proto_set_object_t o;
        memset(&o, 0, sizeof o);
        o.mesh_id = 0;
        o.flags = PROTO_OBJ_VISIBLE | 2u;
        o.color = 0x00FF00;
        o.texture_id = PROTO_NO_TEXTURE;
        proto_encode_set_object(&o, p, sizeof p);
        FXT_CHECK(refused_arg(xfer(PROTO_SET_OBJECT, p, PROTO_SET_OBJECT_BYTES), "SET_OBJECT flags"));
            FXT_CHECK_EQ_I(app.objects[0].material.color, 0xFFFFFF);
    }
    /* the checks already there: DRAW_FRAME flags and RESET's argument */
    proto_put32(p, 1);
    FXT_CHECK_EQ_I(err_of(xfer(PROTO_DRAW_FRAME, p, 4)), PROTO_E_ARG);
    FXT_CHECK_EQ_I(err_of(xfer(PROTO_RESET, p, 4)), PROTO_E_ARG);
    FXT_CHECK(fxl_app_mesh(&app, 0) != NULL);
}

/* The two ERRORs that change something (PROTOCOL.md, "Answers"): a MESH_COMMIT refused for
 * its data discards the upload (the committed mesh stays), one refused before the check keeps
 * it; a DRAW_FRAME answered E_ARG for an object out of range has drawn and flushed the rest,
 * one refused for its flags has drawn nothing. */
static void test_refusals_that_change_state(void)
{
    uint8_t blob[256], bad[256], p[4];
    size_t n;
    proto_mesh_status_t st;
    int before;
    uint32_t frames0;
    setup(8);
    hello();
    n = tri_blob(blob, 0, 0);
    upload(0, blob, n);
    /* CRC: the upload is gone, mesh 0 as committed */
    FXT_CHECK(acked(create(0, (uint32_t)n, 42)));
    FXT_CHECK(acked(write_chunk(0, 0, blob, (uint16_t)n)));
    FXT_CHECK_EQ_I(status(0).state, PROTO_MESH_READY_UPLOADING);
    FXT_CHECK_EQ_I(err_of(id_msg(PROTO_MESH_COMMIT, 0)), PROTO_E_CRC);
    st = status(0);
    FXT_CHECK_EQ_I(st.state, PROTO_MESH_READY);
    FXT_CHECK_EQ_I(st.crc, proto_crc32(0, blob, n));
    /* contents: the same, and an identical CREATE then starts from 0 */
    tri_blob(bad, 0, 7);   /* index 7 >= 3 vertices */
    FXT_CHECK(acked(create(1, (uint32_t)n, proto_crc32(0, bad, n))));
    FXT_CHECK(acked(write_chunk(1, 0, bad, (uint16_t)n)));
    FXT_CHECK_EQ_I(err_of(id_msg(PROTO_MESH_COMMIT, 1)), PROTO_E_MESH);
    FXT_CHECK_EQ_I(status(1).state, PROTO_MESH_NONE);
    FXT_CHECK(acked(create(1, (uint32_t)n, proto_crc32(0, bad, n))));
    FXT_CHECK_EQ_I(status(1).next_offset, 0);
    /* incomplete: refused before the check, the upload stays */
    FXT_CHECK(acked(write_chunk(1, 0, bad, 20)));
    FXT_CHECK_EQ_I(err_of(id_msg(PROTO_MESH_COMMIT, 1)), PROTO_E_STATE);
    st = status(1);
    FXT_CHECK_EQ_I(st.state, PROTO_MESH_UPLOADING);
    FXT_CHECK_EQ_I(st.next_offset, 20);
    /* DRAW_FRAME: object 1 sits at x = 16383, its sphere past 16384; object 0 is drawn */
    FXT_CHECK(acked(set_object(0, 0)));
    FXT_CHECK(acked(set_object(1, 0)));
    FXT_CHECK(acked(set_matrix(1, (int32_t)16383 << 16)));
    memset(frame_fb, 0, sizeof frame_fb);
    flushes = 0;
    frames0 = app.stats[PROTO_STAT_FRAMES];
    FXT_CHECK_EQ_I(err_of(draw()), PROTO_E_ARG);
    FXT_CHECK(flushes > 0);
    FXT_CHECK(frame_fb[(H / 2) * W + W / 4] != 0);   /* the triangle's left half */
    FXT_CHECK_EQ_I(app.stats[PROTO_STAT_FRAMES], frames0 + 1);
    /* flags not 0: refused before drawing */
    before = flushes;
    proto_put32(p, 1);
    FXT_CHECK_EQ_I(err_of(xfer(PROTO_DRAW_FRAME, p, 4)), PROTO_E_ARG);
    FXT_CHECK_EQ_I(flushes, before);
    FXT_CHECK_EQ_I(app.stats[PROTO_STAT_FRAMES], frames0 + 1);
}

/* The app started from cfg, its host said HELLO, and object 0 draws one triangle whose mesh
 * blob (the returned size) is in blob. */
static size_t start_one_triangle(const fxl_app_config_t *cfg, uint8_t *blob)
{
    size_t n;
    FXT_CHECK_EQ_I(fxl_app_init(&app, cfg, mem, sizeof mem), FXL_OK);
    out_len = 0;
    seq = 0;
    hello();
    n = tri_blob(blob, 0, 0);
    upload(0, blob, n);
    FXT_CHECK(acked(set_object(0, 0)));
    return n;
}

/* A panel whose flushes fail while the device runs: the driver counts them in its errors
 * (flush has no return value), and STATS reports them as panel_errors, the last counter;
 * RESET starts it from 0 again like the others. */
static volatile uint32_t panel_errs;

static void failing_flush(void *user, const fxl_rect_t *r, const uint8_t *px, uint32_t stride)
{
    (void)user;
    (void)r;
    (void)px;
    (void)stride;
    panel_errs++;
}

static uint32_t stats_counter(uint32_t i, uint32_t *count)
{
    frame_t *f = xfer(PROTO_STATS, NULL, 0);
    FXT_CHECK(f && f->h.type == (PROTO_STATS | PROTO_REPLY));
    if (!f)
        return 0;
    *count = proto_get16(f->payload);
    FXT_CHECK_EQ_I(f->h.length, 4u + 4u * *count);
    return i < *count ? proto_get32(f->payload + 4 + 4 * i) : 0xFFFFFFFFu;
}

static void test_stats_report_panel_errors(void)
{
    fxl_app_config_t cfg;
    uint8_t blob[256], p[4] = {0, 0, 0, 0};
    uint32_t count, failed;
    size_t n;
    base_config(&cfg);
    cfg.panel.flush = failing_flush;
    cfg.panel.errors = &panel_errs;
    panel_errs = 3;                    /* errors before the loop started are not its own */
    n = start_one_triangle(&cfg, blob);
    FXT_CHECK(acked(draw()));
    failed = panel_errs - 3u;
    FXT_CHECK(failed > 0);
    FXT_CHECK_EQ_I(stats_counter(PROTO_STAT_PANEL_ERRORS, &count), failed);
    FXT_CHECK_EQ_I(count, PROTO_STAT_COUNT);
    FXT_CHECK_EQ_I(PROTO_STAT_PANEL_ERRORS, 26);   /* appended after rx_overruns (PROTOCOL.md) */
    FXT_CHECK_EQ_I(fxl_app_stats(&app)[PROTO_STAT_PANEL_ERRORS], failed);
    FXT_CHECK(acked(xfer(PROTO_RESET, p, 4)));
    FXT_CHECK_EQ_I(stats_counter(PROTO_STAT_PANEL_ERRORS, &count), 0);
    upload(0, blob, n);
    FXT_CHECK(acked(set_object(0, 0)));
    FXT_CHECK(acked(draw()));
    FXT_CHECK(panel_errs - 3u > failed);
    FXT_CHECK_EQ_I(stats_counter(PROTO_STAT_PANEL_ERRORS, &count), panel_errs - 3u - failed);
}

/* A clock that runs 2^28 ticks between two reads: each frame's stage times are a few 2^28,
 * and their totals pass 2^32 within a few dozen frames (60 s of a 72 MHz board). */
static uint32_t fast_ticks;
static uint32_t fast_clock(void *ctx) { (void)ctx; return fast_ticks += 1u << 28; }

/* STATS keeps the stage times as 64-bit totals: the old counters where they were, the high
 * words appended (PROTOCOL.md "STATS"), their sum the sum of the frames' times. */
static void test_stats_times_pass_2_32(void)
{
    fxl_app_config_t cfg;
    uint8_t blob[256];
    uint64_t want[FXL_STAGE_COUNT] = {0, 0, 0, 0};
    frame_t *f;
    int i, k;
    base_config(&cfg);
    cfg.clock.ticks = fast_clock;
    cfg.clock.hz = 72000000u;
    (void)start_one_triangle(&cfg, blob);
    for (i = 0; i < 40; i++) {
        FXT_CHECK(acked(set_matrix(0, (int32_t)(i % 2) << 12)));   /* a change to draw */
        FXT_CHECK(acked(draw()));
        for (k = 0; k < FXL_STAGE_COUNT; k++)
            want[k] += app.renderer.stats.time[k];
    }
    f = xfer(PROTO_STATS, NULL, 0);
    FXT_CHECK(f && f->h.type == (PROTO_STATS | PROTO_REPLY));
    if (!f)
        return;
    FXT_CHECK_EQ_I(f->h.length, 4u + 4u * PROTO_STAT_COUNT);
    FXT_CHECK_EQ_I(proto_get16(f->payload), PROTO_STAT_COUNT);
    FXT_CHECK_EQ_I(PROTO_STAT_T_TRANSFORM, 13);   /* where hosts of every version read them */
    FXT_CHECK_EQ_I(PROTO_STAT_RX_OVERRUNS, 25);
    FXT_CHECK_EQ_I(proto_get32(f->payload + 4 + 4 * PROTO_STAT_FRAMES), 40);
    for (k = 0; k < FXL_STAGE_COUNT; k++) {
        uint32_t lo = proto_get32(f->payload + 4 + 4 * (PROTO_STAT_T_TRANSFORM + k));
        uint32_t hi = proto_get32(f->payload + 4 + 4 * (PROTO_STAT_T_TRANSFORM_HI + k));
        FXT_CHECK(want[k] > 0xFFFFFFFFu);
        FXT_CHECK(((uint64_t)hi << 32 | lo) == want[k]);
    }
}

/* A DRAW_FRAME that both leaves an object out of range and fills the vertex buffer answers
 * E_NO_MEMORY with a message naming both (PROTOCOL.md "Ranges"). */
static void test_draw_names_both_omissions(void)
{
    uint8_t blob[256];
    size_t n;
    frame_t *f;
    setup_vert_cap = 3;   /* one triangle's vertices: a second object fills the buffer */
    setup(8);
    setup_vert_cap = 0;
    hello();
    n = tri_blob(blob, 0, 0);
    upload(0, blob, n);
    FXT_CHECK(acked(set_object(0, 0)));
    FXT_CHECK(acked(draw()));
    FXT_CHECK(acked(set_object(1, 0)));
    f = draw();
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_NO_MEMORY);
    FXT_CHECK(err_says(f, "buffer full"));
    FXT_CHECK(!err_says(f, "objects"));
    /* object 2 out of range as well: the answer says both */
    FXT_CHECK(acked(set_object(2, 0)));
    FXT_CHECK(acked(set_matrix(2, (int32_t)16383 << 16)));
    f = draw();
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_NO_MEMORY);
    FXT_CHECK(err_says(f, "without 1 object out of range"));
    FXT_CHECK(err_says(f, "buffer full"));
}

/* DRAW_FRAME with view = diag(sv) (translation 0) and model = diag(sm) translated by tm
 * along x: does it draw the object (ACK) or leave it out (E_ARG)? */
static int draws_with(int32_t sv, int32_t sm, int32_t tm)
{
    uint8_t p[PROTO_SET_CAMERA_BYTES > PROTO_SET_MATRIX_BYTES ? PROTO_SET_CAMERA_BYTES
                                                              : PROTO_SET_MATRIX_BYTES];
    proto_set_camera_t c;
    proto_set_matrix_t m;
    frame_t *f;
    int i;
    memset(&c, 0, sizeof c);
    memset(&m, 0, sizeof m);
    for (i = 0; i < 3; i++) {
        c.view[i * 5] = sv;
        c.proj[i * 5] = 65536;
        m.m[i * 5] = sm;
    }
    c.view[15] = c.proj[15] = m.m[15] = 65536;
    m.m[12] = tm;
    proto_encode_set_camera(&c, p, sizeof p);
    FXT_CHECK(acked(xfer(PROTO_SET_CAMERA, p, PROTO_SET_CAMERA_BYTES)));
    proto_encode_set_matrix(&m, p, sizeof p);
    FXT_CHECK(acked(xfer(PROTO_SET_MATRIX, p, PROTO_SET_MATRIX_BYTES)));
    f = draw();
    FXT_CHECK(acked(f) || err_of(f) == PROTO_E_ARG);
    return acked(f);
}

/* DRAW_FRAME's range check takes view * model as the renderer forms it (q16_mat4_mul, rounded
 * to nearest), not truncated: at the limits 256.0 and 16384.0 a product that truncates to just
 * below and rounds to the limit itself is left out, one a unit below is drawn. host/fixel/
 * scene.py _view_model computes the same (host/tests/test_scene_send.py). */
static void test_range_uses_the_renderers_product(void)
{
    /* a mesh of one point (radius 0, centre 0): its reach is view * model's translation */
    static const uint16_t idx[3] = {0, 1, 2};
    uint8_t blob[8 + 36 + 6], tri[256];
    size_t n;
    memset(blob, 0, sizeof blob);
    proto_put16(blob, 3);
    proto_put16(blob + 2, 1);
    proto_put16(blob + 44, idx[0]);
    proto_put16(blob + 46, idx[1]);
    proto_put16(blob + 48, idx[2]);
    setup(8);
    hello();
    n = tri_blob(tri, 0, 0);
    upload(0, tri, n);
    upload(1, blob, sizeof blob);
    FXT_CHECK(acked(set_object(0, 0)));
    /* 3x3: 131073 * 8388544 / 65536 = 16777215.999 units, rounded 256.0 (truncated one
     * unit below); 131073 * 8388543 rounds to two units below */
    FXT_CHECK(draws_with(131073, 8388543, 0));
    FXT_CHECK(!draws_with(131073, 8388544, 0));
    /* the sphere's reach: 65537 * 1073725437 / 65536 = 1073741820.75 units, rounded 16384.0
     * less 3 units, plus the point's radius of 2 units (fxl_mesh_compute_bounds rounds up)
     * scaled by 65537 / 65536 and rounded up, 3 units: 16384.0; a unit of translation less
     * is drawn */
    FXT_CHECK(acked(set_object(0, 1)));
    FXT_CHECK(draws_with(65537, 65536, 1073725436));
    FXT_CHECK(!draws_with(65537, 65536, 1073725437));
}

/* x / 2^s rounded toward minus infinity. */
static int64_t floor_shift_t(int64_t v, unsigned s)
{
    return v < 0 ? ~(int64_t)((uint64_t)~v >> s) : (int64_t)((uint64_t)v >> s);
}

/* The view x of object point (x, 0, 0) under model diag(sm) moved by tm along x (view the
 * identity), as the renderer transforms a vertex (pipeline.c fxl__row). */
static int64_t renderer_view_x(int32_t sm, int32_t tm, int32_t x)
{
    q16_mat4_t v, m, mv;
    q16_mat4_identity(&v);
    q16_mat4_identity(&m);
    m.m[0] = m.m[5] = m.m[10] = sm;
    m.m[12] = tm;
    q16_mat4_mul(&mv, &v, &m);
    return floor_shift_t(floor_shift_t((int64_t)mv.m[0] * x, 2) + (int64_t)mv.m[12] * 16384 + 8192, 14);
}

/* DRAW_FRAME's range check truncated the sphere's centre and its scaled radius toward zero
 * while the renderer rounds each vertex: a sphere checked at 16384.0 less a unit had a vertex
 * drawn at 16384.0 and one more unit. Now the centre goes through view * model as a vertex
 * does and the radius is rounded up (host/fixel/scene.py view_reach the same,
 * host/tests/test_scene_send.py): at the edge, what passes is drawn below 16384.0. */
static void test_range_what_passes_is_drawn_in_range(void)
{
    /* three points along x, A, A + D, A + 2D: centre A + D, radius D + 1 */
    enum { A = -509161, D = 808571 };
    static const int32_t xs[3] = {A, A + 2 * D, A + D};
    const int32_t sm = 24601, edge = 1073325907;   /* the farthest translation drawn */
    uint8_t blob[8 + 36 + 6];
    int32_t tm;
    int i;
    memset(blob, 0, sizeof blob);
    proto_put16(blob, 3);
    proto_put16(blob + 2, 1);
    for (i = 0; i < 3; i++)
        proto_put32(blob + 8 + 12 * i, (uint32_t)xs[i]);
    proto_put16(blob + 46, 1);
    proto_put16(blob + 48, 2);
    setup(8);
    hello();
    upload(0, blob, sizeof blob);
    FXT_CHECK(acked(set_object(0, 0)));
    for (tm = edge - 2; tm <= edge + 2; tm++) {
        int64_t far = 0;
        for (i = 0; i < 3; i++) {
            int64_t x = renderer_view_x(sm, tm, xs[i]);
            if ((x < 0 ? -x : x) > far)
                far = x < 0 ? -x : x;
        }
        /* the vertex at A + 2D lands at 16384.0 less 1, 0 and plus 1 unit for edge .. edge + 2 */
        FXT_CHECK_EQ_I(far, ((int64_t)1 << 30) + (tm - edge) - 1);
        FXT_CHECK_EQ_I(draws_with(65536, sm, tm), tm <= edge);
        FXT_CHECK_EQ_I(draws_with(65536, sm, tm), far < ((int64_t)1 << 30));
    }
}

/* A MESH_CREATE refused for want of room leaves the open upload of its id as it was: the
 * host resumes it from MESH_STATUS and commits it. */
static void test_refused_create_keeps_upload(void)
{
    uint8_t blob[256];
    size_t n;
    proto_mesh_status_t st;
    setup(8);
    hello();
    n = tri_blob(blob, 0, 0);
    upload(0, blob, n);
    FXT_CHECK(acked(create(1, (uint32_t)n, proto_crc32(0, blob, n))));
    FXT_CHECK(acked(write_chunk(1, 0, blob, 20)));
    FXT_CHECK_EQ_I(err_of(create(1, 4040, 0)), PROTO_E_NO_MEMORY); /* 128 of 4096 in use */
    st = status(1);
    FXT_CHECK_EQ_I(st.state, PROTO_MESH_UPLOADING);
    FXT_CHECK_EQ_I(st.size, n);
    FXT_CHECK_EQ_I(st.next_offset, 20);
    FXT_CHECK_EQ_I(st.crc, proto_crc32(0, blob, n));
    FXT_CHECK(acked(write_chunk(1, 20, blob + 20, (uint16_t)(n - 20))));
    FXT_CHECK(acked(id_msg(PROTO_MESH_COMMIT, 1)));
    FXT_CHECK(fxl_app_mesh(&app, 1) != NULL);
}

static void test_half_upload_never_renders(void)
{
    uint8_t blob[256], a[W * H * 3], b[W * H * 3];
    size_t n;
    setup(8);
    hello();
    n = tri_blob(blob, 0, 0);
    upload(0, blob, n);
    FXT_CHECK(acked(set_object(0, 0)));
    FXT_CHECK(acked(draw()));
    FXT_CHECK_EQ_I(readback(0, 0, W, 3, a), 0); /* 3 rows: fits 512 bytes */
    /* a replacement (moved triangle) half uploaded: the old mesh still draws */
    n = tri_blob(blob, 0, 0);
    proto_put32(blob + 8, (uint32_t)(int32_t)-32768); /* move vertex 0 */
    FXT_CHECK(acked(create(0, (uint32_t)n, proto_crc32(0, blob, n))));
    FXT_CHECK(acked(write_chunk(0, 0, blob, 16)));
    FXT_CHECK_EQ_I(status(0).state, PROTO_MESH_READY_UPLOADING);
    FXT_CHECK(acked(draw()));
    FXT_CHECK_EQ_I(readback(0, 0, W, 3, b), 0);
    FXT_CHECK(memcmp(a, b, sizeof a / H * 3) == 0);
    FXT_CHECK(acked(write_chunk(0, 16, blob + 16, (uint16_t)(n - 16))));
    FXT_CHECK(acked(id_msg(PROTO_MESH_COMMIT, 0)));
    FXT_CHECK_EQ_I(readback(0, 0, W, 3, b), 0);
    FXT_CHECK(memcmp(a, b, sizeof a / H * 3) != 0);
}

/* READBACK re-renders band by band; it must equal a direct full-frame render of the same scene
 * (the renderer's own result, independent of the loop's band bookkeeping). */
static void test_readback_matches_direct_render(void)
{
    static uint8_t rgb[W * H * 3], tile[512];
    static uint8_t color[W * H * 2];
    static fxl_vertex_t verts[64];
    static fxl_tri_t tris[64];
    uint8_t blob[256];
    size_t n;
    int x, y, bad = 0;
    uint16_t ty;
    fxl_renderer_t r;
    fxl_target_t t;
    fxl_scene_t scene;
    setup(5); /* bands that do not divide the height */
    hello();
    n = tri_blob(blob, 0, 0);
    upload(0, blob, n);
    FXT_CHECK(acked(set_object(0, 0)));
    FXT_CHECK(acked(set_matrix(0, 20000)));
    for (ty = 0; ty < H; ty += 3) {
        uint16_t th = (uint16_t)(H - ty < 3 ? H - ty : 3);
        FXT_CHECK_EQ_I(readback(0, ty, W, th, tile), 0);
        memcpy(rgb + (size_t)ty * W * 3, tile, (size_t)th * W * 3);
    }
    /* a rectangle in the middle agrees with the rows */
    FXT_CHECK_EQ_I(readback(7, 9, 11, 13, tile), 0);
    for (y = 0; y < 13; y++)
        if (memcmp(tile + y * 33, rgb + ((9 + y) * W + 7) * 3, 33) != 0)
            bad++;
    FXT_CHECK_EQ_I(bad, 0);
    /* direct render, full-height band */
    memset(&t, 0, sizeof t);
    t.width = W;
    t.height = H;
    t.format = FXL_FMT_RGB565_LE;
    t.band_rows = H;
    t.color = color;
    t.depth = NULL;
    FXT_CHECK_EQ_I(fxl_renderer_init(&r, &t, verts, 64, tris, 64), FXL_OK);
    memset(&scene, 0, sizeof scene);
    scene.objects = app.draw_list;
    {
        fxl_object_t obj;
        obj.mesh = fxl_app_mesh(&app, 0);
        obj.model = app.objects[0].model;
        obj.material = &app.objects[0].material;
        obj.skin = NULL;
        app.objects[0].material.state.depth_test = 0;
        app.objects[0].material.state.depth_write = 0;
        scene.objects = &obj;
        scene.object_count = 1;
        q16_mat4_identity(&scene.camera.view);
        q16_mat4_identity(&scene.camera.proj);
        FXT_CHECK_EQ_I(fxl_render_frame(&r, &scene), FXL_OK);
    }
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            fxl_color_t c = fxl_get_pixel(color, W, FXL_FMT_RGB565_LE, x, y);
            const uint8_t *p = rgb + (y * W + x) * 3;
            if (p[0] != FXL_RED(c) || p[1] != FXL_GREEN(c) || p[2] != FXL_BLUE(c))
                bad++;
        }
    FXT_CHECK_EQ_I(bad, 0);
    /* and the panel got the same frame through the flush callback of DRAW_FRAME */
    FXT_CHECK(acked(draw()));
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            uint16_t v = (uint16_t)(color[(y * W + x) * 2] | (color[(y * W + x) * 2 + 1] << 8));
            if (frame_fb[y * W + x] != v)
                bad++;
        }
    FXT_CHECK_EQ_I(bad, 0);
    /* the triangle is there at all (the test can fail): some pixels are not the clear colour */
    for (x = 0, n = 0; x < W * H * 3; x++)
        n += rgb[x] != 0;
    FXT_CHECK(n > 100);
    /* readback out of the panel or over the payload */
    FXT_CHECK_EQ_I(readback(40, 0, 9, 1, tile), -PROTO_E_RANGE);
    FXT_CHECK_EQ_I(readback(0, 0, W, H, tile), -PROTO_E_TOO_LARGE);
}

static void test_sessions_and_wraparound(void)
{
    uint8_t blob[256];
    uint32_t i;
    frame_t *f;
    uint16_t old;
    setup(8);
    /* 70000 requests: the 16-bit sequence wraps, nothing is lost or doubled */
    for (i = 0; i < 70000u; i++) {
        f = xfer(PROTO_NOP, NULL, 0);
        if (!acked(f)) {
            FXT_CHECK_MSG(0, "NOP %u not acked", (unsigned)i);
            break;
        }
    }
    FXT_CHECK_EQ_I(fxl_app_stats(&app)[PROTO_STAT_RX_DUPLICATES], 0);
    seq--; /* a duplicate across the wrap is still a duplicate */
    f = xfer(PROTO_NOP, NULL, 0);
    FXT_CHECK_EQ_I(fxl_app_stats(&app)[PROTO_STAT_RX_DUPLICATES], 1);
    /* a reset: new session; old-session frames are refused, not applied */
    tri_blob(blob, 0, 0);
    old = fxl_app_session(&app);
    fxl_app_restart(&app, 77);
    FXT_CHECK(fxl_app_session(&app) != old);
    f = xfer_raw(PROTO_MESH_CREATE, 0, old, blob, PROTO_MESH_CREATE_BYTES);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_SESSION);
    FXT_CHECK(f && f->h.session == fxl_app_session(&app));
    FXT_CHECK_EQ_I(app.rx_next, 0);
    /* wrong version, oversize, garbage: answered or dropped, state unchanged */
    {
        static uint8_t wire[64], big[PROTO_WIRE_BYTES(600)], bigp[600], junk[40];
        proto_header_t h;
        size_t w;
        h.version = 9;
        h.type = PROTO_NOP;
        h.session = fxl_app_session(&app);
        h.seq = 0;
        h.ack = 0;
        w = proto_frame_encode(&h, NULL, 0, wire, sizeof wire);
        fxl_app_feed(&app, wire, w);
        collect();
        FXT_CHECK(nframes == 1 && err_of(&frames[0]) == PROTO_E_VERSION);
        h.version = PROTO_VERSION;
        memset(bigp, 0x11, sizeof bigp);
        w = proto_frame_encode(&h, bigp, sizeof bigp, big, sizeof big);
        FXT_CHECK(w > 0);
        fxl_app_feed(&app, big, w);
        collect();
        FXT_CHECK(nframes == 1 && err_of(&frames[0]) == PROTO_E_TOO_LARGE);
        memset(junk, 0xA5, sizeof junk);
        junk[20] = 0;
        fxl_app_feed(&app, junk, sizeof junk);
        collect();
        FXT_CHECK_EQ_I(app.rx_next, 0);
        FXT_CHECK(fxl_app_stats(&app)[PROTO_STAT_RX_BAD_FRAMES] >= 1);
    }
}

/* HELLO is unsequenced and changes nothing but the payload maximum, a malformed one included:
 * its ERROR is about the frame (flagged, not counted) and leaves the last answer cached, so a
 * retransmission of the request answered before it still gets its reply. */
static void test_bad_hello_keeps_count_and_cache(void)
{
    uint8_t p[PROTO_HELLO_BYTES] = {0};
    frame_t *f;
    setup(8);
    hello();
    FXT_CHECK(acked(xfer(PROTO_NOP, NULL, 0)));
    f = xfer(PROTO_STATS, NULL, 0);
    FXT_CHECK(f && f->h.type == (PROTO_STATS | PROTO_REPLY));
    f = xfer_raw(PROTO_HELLO, 0x1234, 0, p, 3);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_LENGTH);
    FXT_CHECK(f && (proto_get16(f->payload + 2) & PROTO_ERROR_FRAME));
    FXT_CHECK_EQ_I(app.error_count, 0);
    f = xfer_raw(PROTO_STATS, (uint16_t)(seq - 1u), fxl_app_session(&app), NULL, 0);
    FXT_CHECK(f && f->h.type == (PROTO_STATS | PROTO_REPLY) && f->h.seq == (uint16_t)(seq - 1u));
    f = xfer(PROTO_NOP, NULL, 0);
    FXT_CHECK(acked(f) && proto_get16(f->payload) == 0);
}

/* An ERROR about another frame (here E_SESSION, which a host drops unread as the late answer
 * to a frame of an earlier session) does not stand in for the ACK a request applied before it
 * is owed: that ACK still goes out once the input is drained. */
static void test_frame_error_keeps_pending_ack(void)
{
    static uint8_t wire[2 * PROTO_WIRE_BYTES(16)];
    proto_header_t h;
    size_t w;
    int i, got_ack = 0;
    setup(8);
    hello();
    h.version = PROTO_VERSION;
    h.type = PROTO_NOP;
    h.session = fxl_app_session(&app);
    h.seq = 0;
    h.ack = 0;
    w = proto_frame_encode(&h, NULL, 0, wire, sizeof wire);
    h.session = (uint16_t)(fxl_app_session(&app) + 1u);
    h.seq = 7;
    w += proto_frame_encode(&h, NULL, 0, wire + w, sizeof wire - w);
    fxl_app_feed(&app, wire, w);
    collect();
    FXT_CHECK_EQ_I(app.rx_next, 1);
    for (i = 0; i < nframes; i++)
        if (frames[i].h.type == PROTO_ACK && frames[i].h.ack == 1)
            got_ack = 1;
    FXT_CHECK(nframes >= 1 && err_of(&frames[0]) == PROTO_E_SESSION);
    FXT_CHECK_MSG(got_ack, "the NOP applied before the E_SESSION frame was never acknowledged");
}

/* A payload over the maximum HELLO negotiated (256 here, under the 512 the buffer holds) is
 * refused like any other request: once, at its turn. A retransmission of it is a duplicate,
 * answered with the same ERROR from the cache and not counted again; one sent ahead of its
 * turn is dropped and answered with an ACK naming the expected seq, as any frame after a gap. */
static size_t feed_keep(uint8_t type, uint16_t s, const uint8_t *p, size_t n, uint8_t *answer, size_t cap)
{
    static uint8_t wire[PROTO_WIRE_BYTES(PROTO_MAX_PAYLOAD)];
    proto_header_t h;
    size_t got;
    h.version = PROTO_VERSION;
    h.type = type;
    h.session = fxl_app_session(&app);
    h.seq = s;
    h.ack = 0;
    fxl_app_feed(&app, wire, proto_frame_encode(&h, p, n, wire, sizeof wire));
    got = out_len < cap ? out_len : cap;
    memcpy(answer, out_buf, got);
    collect();
    return got;
}

static void test_over_negotiated_payload_is_sequenced(void)
{
    static uint8_t big[300], first[1024], again[1024];
    uint8_t hp[PROTO_HELLO_BYTES];
    proto_hello_t hh;
    size_t first_len, again_len;
    uint32_t sent;
    frame_t *f;
    setup(8);
    hh.host_features = 0;
    hh.max_payload = 256;
    hh.reserved = 0;
    proto_encode_hello(&hh, hp, sizeof hp);
    f = xfer_raw(PROTO_HELLO, 0, 0, hp, sizeof hp);
    FXT_CHECK(f && f->h.type == PROTO_HELLO_INFO);
    FXT_CHECK(acked(xfer(PROTO_NOP, NULL, 0)));
    memset(big, 0x5A, sizeof big);
    /* ahead of its turn (seq 2 while 1 is expected): dropped, not refused */
    f = xfer_raw(PROTO_MESH_WRITE, 2, fxl_app_session(&app), big, sizeof big);
    FXT_CHECK(f && f->h.type == PROTO_ACK && f->h.ack == 1);
    FXT_CHECK_EQ_I(app.error_count, 0);
    /* at its turn: refused, counted once */
    first_len = feed_keep(PROTO_MESH_WRITE, 1, big, sizeof big, first, sizeof first);
    FXT_CHECK(nframes == 1 && err_of(&frames[0]) == PROTO_E_TOO_LARGE && frames[0].h.ack == 2);
    FXT_CHECK_EQ_I(app.error_count, 1);
    sent = fxl_app_stats(&app)[PROTO_STAT_ERRORS_SENT];
    /* the retransmission: the same answer byte for byte, nothing counted again */
    again_len = feed_keep(PROTO_MESH_WRITE, 1, big, sizeof big, again, sizeof again);
    FXT_CHECK(again_len == first_len && memcmp(again, first, first_len) == 0);
    FXT_CHECK_EQ_I(app.error_count, 1);
    FXT_CHECK_EQ_I(fxl_app_stats(&app)[PROTO_STAT_ERRORS_SENT], sent);
    FXT_CHECK_EQ_I(fxl_app_stats(&app)[PROTO_STAT_RX_DUPLICATES], 1);
    seq = 2;
    f = xfer(PROTO_NOP, NULL, 0);
    FXT_CHECK(acked(f) && proto_get16(f->payload) == 1);
}

/* Textures: kind-2 uploads checked at commit, bound by SET_OBJECT, dropped when deleted. */
static frame_t *set_object_tex(uint16_t obj, uint16_t mesh, uint16_t tex)
{
    uint8_t p[PROTO_SET_OBJECT_BYTES];
    proto_set_object_t o;
    memset(&o, 0, sizeof o);
    o.object_id = obj;
    o.mesh_id = mesh;
    o.flags = PROTO_OBJ_VISIBLE;
    o.color = 0xFFFFFF;
    o.shininess = 8;
    o.texture_id = tex;
    proto_encode_set_object(&o, p, sizeof p);
    return xfer(PROTO_SET_OBJECT, p, sizeof p);
}

static void upload_kind(uint16_t id, uint8_t kind, const uint8_t *blob, size_t n, int expect_err)
{
    uint8_t p[PROTO_MESH_CREATE_BYTES];
    proto_mesh_create_t c;
    c.mesh_id = id;
    c.kind = kind;
    c.flags = 0;
    c.size = (uint32_t)n;
    c.crc = proto_crc32(0, blob, n);
    proto_encode_mesh_create(&c, p, sizeof p);
    FXT_CHECK(acked(xfer(PROTO_MESH_CREATE, p, sizeof p)));
    FXT_CHECK(acked(write_chunk(id, 0, blob, (uint16_t)n)));
    FXT_CHECK_EQ_I(err_of(id_msg(PROTO_MESH_COMMIT, id)), expect_err);
}

static void test_textures(void)
{
    uint8_t mesh[256], tex[12 + 8 + 4];
    size_t n;
    setup(8);
    hello();
    n = tri_blob(mesh, 0, 0);
    upload(0, mesh, n);
    /* 2x2 PAL8 with a 2-entry palette */
    memset(tex, 0, sizeof tex);
    proto_put16(tex, 2);
    proto_put16(tex + 2, 2);
    tex[4] = FXL_TEX_PAL8;
    proto_put16(tex + 8, 2);
    proto_put32(tex + 12, 0xFF0000);
    proto_put32(tex + 16, 0x00FF00);
    tex[20] = 0;
    tex[21] = 1;
    tex[22] = 1;
    tex[23] = 0;
    upload_kind(1, PROTO_MESH_KIND_TEXTURE, tex, sizeof tex, 0);
    FXT_CHECK_EQ_I(status(1).kind, PROTO_MESH_KIND_TEXTURE);
    FXT_CHECK(fxl_app_mesh(&app, 1) == NULL); /* not a triangle mesh */
    /* bad textures: side not a power of two, palette without PAL8, wrong size */
    proto_put16(tex, 3);
    upload_kind(2, PROTO_MESH_KIND_TEXTURE, tex, sizeof tex, PROTO_E_MESH);
    proto_put16(tex, 2);
    tex[4] = FXL_TEX_GRAY8;
    upload_kind(2, PROTO_MESH_KIND_TEXTURE, tex, sizeof tex, PROTO_E_MESH);
    tex[4] = FXL_TEX_PAL8;
    upload_kind(2, PROTO_MESH_KIND_TEXTURE, tex, sizeof tex - 1, PROTO_E_MESH);
    /* the header's reserved 0 u8 (byte 7) and 0 u16 (bytes 10-11) */
    tex[7] = 1;
    upload_kind(2, PROTO_MESH_KIND_TEXTURE, tex, sizeof tex, PROTO_E_MESH);
    tex[7] = 0;
    proto_put16(tex + 10, 0x100);
    upload_kind(2, PROTO_MESH_KIND_TEXTURE, tex, sizeof tex, PROTO_E_MESH);
    proto_put16(tex + 10, 0);
    FXT_CHECK_EQ_I(status(2).state, PROTO_MESH_NONE);
    /* a texture below its 12-byte header is refused at CREATE (E_ARG), no upload opened;
     * 12 is taken */
    {
        uint8_t p[PROTO_MESH_CREATE_BYTES];
        proto_mesh_create_t c;
        uint32_t size;
        memset(&c, 0, sizeof c);
        c.mesh_id = 2;
        c.kind = PROTO_MESH_KIND_TEXTURE;
        for (size = 8; size <= 12; size++) {
            c.size = size;
            proto_encode_mesh_create(&c, p, sizeof p);
            if (size < 12) {
                FXT_CHECK(refused_arg(xfer(PROTO_MESH_CREATE, p, sizeof p), "texture size"));
                FXT_CHECK_EQ_I(status(2).state, PROTO_MESH_NONE);
            } else {
                FXT_CHECK(acked(xfer(PROTO_MESH_CREATE, p, sizeof p)));
                FXT_CHECK_EQ_I(status(2).state, PROTO_MESH_UPLOADING);
            }
        }
        FXT_CHECK(acked(id_msg(PROTO_MESH_DELETE, 2)));
    }
    /* a mesh header's reserved 0 u16 (bytes 6-7) */
    proto_put16(mesh + 6, 1);
    upload_kind(3, PROTO_MESH_KIND_TRIS, mesh, n, PROTO_E_MESH);
    FXT_CHECK_EQ_I(status(3).state, PROTO_MESH_NONE);
    proto_put16(mesh + 6, 0);
    upload_kind(3, PROTO_MESH_KIND_TRIS, mesh, n, 0);
    /* binding: a texture is no mesh, a mesh is no texture */
    FXT_CHECK_EQ_I(err_of(set_object_tex(0, 1, PROTO_NO_TEXTURE)), PROTO_E_NO_MESH);
    FXT_CHECK_EQ_I(err_of(set_object_tex(0, 0, 0)), PROTO_E_NO_MESH);
    FXT_CHECK_EQ_I(err_of(set_object_tex(0, 0, 9)), PROTO_E_RANGE);
    FXT_CHECK(acked(set_object_tex(0, 0, 1)));
    FXT_CHECK(acked(draw()));
    FXT_CHECK(app.objects[0].material.texture == &app.meshes[1].texture);
    FXT_CHECK_EQ_I(app.meshes[1].texture.width, 2);
    /* deleted: the object is drawn untextured, nothing dangles */
    FXT_CHECK(acked(id_msg(PROTO_MESH_DELETE, 1)));
    FXT_CHECK(acked(draw()));
    FXT_CHECK(app.objects[0].material.texture == NULL);
}

static int handler_calls;
static proto_err_t anim_handler(void *user, fxl_app_t *a, const proto_header_t *h,
                                const uint8_t *payload, fxl_app_reply_t *reply)
{
    (void)user;
    (void)a;
    (void)payload;
    handler_calls++;
    if (h->length == 1) {
        reply->msg = "bad pick";
        return PROTO_E_ARG;
    }
    reply->payload[0] = 42;
    reply->len = 1;
    return PROTO_OK;
}

static void test_handlers(void)
{
    uint8_t p[2] = {0, 0};
    frame_t *f;
    setup(8);
    FXT_CHECK_EQ_I(fxl_app_add_handler(&app, PROTO_ANIM_FIRST, PROTO_ANIM_LAST, anim_handler, NULL,
                                       PROTO_FEAT_ANIM), FXL_OK);
    FXT_CHECK_EQ_I(fxl_app_add_handler(&app, 0x55, 0x58, anim_handler, NULL, 0), FXL_ERR_ARG);
    FXT_CHECK_EQ_I(fxl_app_add_handler(&app, 0x10, 0x12, anim_handler, NULL, 0), FXL_ERR_ARG);
    f = xfer(0x51, p, 2);
    FXT_CHECK(f && f->h.type == (0x51 | PROTO_REPLY) && f->payload[0] == 42);
    seq--;
    f = xfer(0x51, p, 2); /* duplicate: the cached reply, the handler not called again */
    FXT_CHECK(f && f->h.type == (0x51 | PROTO_REPLY));
    FXT_CHECK_EQ_I(handler_calls, 1);
    FXT_CHECK_EQ_I(err_of(xfer(0x52, p, 1)), PROTO_E_ARG);
    FXT_CHECK(app.features & PROTO_FEAT_ANIM);
}

/* READBACK format 0 returns the panel's pixels as stored, in every panel format: equal to what
 * DRAW_FRAME flushed to the panel, for the full panel and for an odd rectangle, and equal in
 * colour to the RGB888 READBACK of the same rectangle. */
static void test_readback_native_formats(void)
{
    static const fxl_format_t fmts[] = {FXL_FMT_RGB565_LE, FXL_FMT_RGB565_BE, FXL_FMT_GRAY8,
                                        FXL_FMT_GRAY4, FXL_FMT_MONO1};
    static const uint16_t rect[4] = {3, 5, 11, 13};   /* odd x, y, w, h */
    static uint8_t nat[512], rgb[512];
    uint8_t blob[256];
    size_t n, f;
    for (f = 0; f < sizeof fmts / sizeof fmts[0]; f++) {
        fxl_format_t fmt = fmts[f];
        uint16_t rows = 1, ty, distinct = 0, first = 0;
        int x, y, bad = 0, bad_rgb = 0;
        uint32_t bytes;
        while (rows < H && fxl_band_bytes(W, (uint16_t)(rows + 1), fmt) <= 512 - PROTO_READBACK_BYTES)
            rows++;   /* rows one reply holds */
        panel_fmt = fmt;
        memset(panel_raw, 0xFF, sizeof panel_raw);
        setup_panel(8, fmt, raw_flush);
        hello();
        n = tri_blob(blob, 0, 0);
        upload(0, blob, n);
        FXT_CHECK(acked(set_object(0, 0)));
        FXT_CHECK(acked(set_matrix(0, 20000)));
        FXT_CHECK(acked(draw()));
        /* the whole panel in strips */
        for (ty = 0; ty < H; ty = (uint16_t)(ty + rows)) {
            uint16_t th = (uint16_t)(H - ty < rows ? H - ty : rows);
            bytes = fxl_band_bytes(W, th, fmt);
            FXT_CHECK_EQ_I(readback_native(0, ty, W, th, nat, bytes), 0);
            for (y = 0; y < th; y++)
                for (x = 0; x < W; x++) {
                    uint16_t v = native_at(nat, fmt, W, x, y);
                    if (v != panel_raw[ty + y][x])
                        bad++;
                    if (!ty && !x && !y)
                        first = v;
                    else if (v != first)
                        distinct = 1;
                }
        }
        FXT_CHECK_MSG(bad == 0, "native READBACK differs from the panel");
        FXT_CHECK_MSG(distinct, "a blank frame proves nothing");
        /* an odd rectangle, against the panel and against RGB888 */
        bytes = fxl_band_bytes(rect[2], rect[3], fmt);
        FXT_CHECK_EQ_I(readback_native(rect[0], rect[1], rect[2], rect[3], nat, bytes), 0);
        FXT_CHECK_EQ_I(readback(rect[0], rect[1], rect[2], rect[3], rgb), 0);
        bad = 0;
        for (y = 0; y < rect[3]; y++)
            for (x = 0; x < rect[2]; x++) {
                fxl_color_t c = fxl_get_pixel(nat, rect[2], fmt, x, y);
                const uint8_t *p = rgb + (y * rect[2] + x) * 3;
                if (native_at(nat, fmt, rect[2], x, y) != panel_raw[rect[1] + y][rect[0] + x])
                    bad++;
                if (p[0] != FXL_RED(c) || p[1] != FXL_GREEN(c) || p[2] != FXL_BLUE(c))
                    bad_rgb++;
            }
        FXT_CHECK_EQ_I(bad, 0);
        FXT_CHECK_EQ_I(bad_rgb, 0);
        /* bounds: the payload limit counts native bytes; unknown formats are refused */
        FXT_CHECK_EQ_I(readback_native(0, 0, W, H, nat, fxl_band_bytes(W, H, fmt)),
                       fxl_band_bytes(W, H, fmt) > 512 - PROTO_READBACK_BYTES ? -PROTO_E_TOO_LARGE : 0);
        {
            uint8_t p[PROTO_READBACK_BYTES] = {0, 0, 0, 0, 1, 0, 1, 0, 2, 0, 0, 0};
            FXT_CHECK_EQ_I(err_of(xfer(PROTO_READBACK, p, sizeof p)), PROTO_E_ARG);
        }
    }
}

static void test_config_errors(void)
{
    fxl_app_config_t cfg;
    fxl_app_config_defaults(&cfg);
    FXT_CHECK_EQ_I(fxl_app_mem_bytes(&cfg), 0); /* no panel */
    cfg.link.read = fake_read;
    cfg.link.write = fake_write;
    cfg.panel.width = 16;
    cfg.panel.height = 16;
    cfg.panel.band_rows = 4;
    FXT_CHECK(fxl_app_mem_bytes(&cfg) > 0);
    FXT_CHECK_EQ_I(fxl_app_init(&app, &cfg, mem, 100), FXL_ERR_SIZE);
    {
        /* a layout past 4 GiB is refused on every build: with a 32-bit size_t (the boards)
         * these sums wrapped to a small block that fxl_app_init then carved up */
        fxl_app_config_t big = cfg;
        big.vert_cap = 0xFFFFFFFFu;
        FXT_CHECK_EQ_I(fxl_app_mem_bytes(&big), 0);
        FXT_CHECK_EQ_I(fxl_app_init(&app, &big, mem, sizeof mem), FXL_ERR_ARG);
        big = cfg;
        big.tri_cap = 0x40000000u;
        FXT_CHECK_EQ_I(fxl_app_mem_bytes(&big), 0);
        big = cfg;
        big.mesh_bytes = 0xFFFFFFF0u;
        FXT_CHECK_EQ_I(fxl_app_mem_bytes(&big), 0);
        big.mesh_bytes = 1u << 20;       /* large, but well inside */
        FXT_CHECK(fxl_app_mem_bytes(&big) > (1u << 20));
    }
    cfg.max_payload = 100;
    FXT_CHECK_EQ_I(fxl_app_init(&app, &cfg, mem, sizeof mem), FXL_ERR_ARG);
}

static void clear_rgb(uint16_t s, uint16_t session, uint32_t rgb)
{
    uint8_t kv[PROTO_STATE_KV_BYTES];
    proto_put16(kv, PROTO_STATE_CLEAR_RGB);
    proto_put16(kv + 2, 0);
    proto_put32(kv + 4, rgb);
    xfer_raw(PROTO_SET_STATE, s, session, kv, sizeof kv);
}

/* A recording (fixel-sim serve --record) goes on across a reset of the device: the host says
 * HELLO to the new session and numbers its requests again from HELLO_INFO's ack (0). Replayed,
 * the new session's requests are applied from its first one on an emptied scene, as the
 * live device did, and a late request of the session before is refused as it was. */
static void test_replay_across_a_reset(void)
{
    uint8_t blob[256], z[4] = {0, 0, 0, 0};
    size_t n;
    fxl_app_config_t cfg;
    base_config(&cfg);
    cfg.link.rx_capacity = 2048;
    cfg.replay = 1;
    FXT_CHECK_EQ_I(fxl_app_init(&app, &cfg, mem, sizeof mem), FXL_OK);
    out_len = 0;
    hello();
    seq = 5;   /* any first number: the recording may start in the middle of a session */
    n = tri_blob(blob, 0, 0);
    clear_rgb(seq++, 0x1111, 0xFF0000);
    xfer_raw(PROTO_DRAW_FRAME, seq++, 0x1111, z, 4);
    FXT_CHECK_EQ_I(frame_fb[0], 0xF800);
    /* a mesh of session 0x1111, uploaded with its session's numbers */
    {
        uint8_t p[PROTO_MESH_CREATE_BYTES], w[6 + 64];
        proto_mesh_create_t c;
        proto_mesh_write_t wr;
        c.mesh_id = 0;
        c.kind = PROTO_MESH_KIND_TRIS;
        c.flags = 0;
        c.size = (uint32_t)n;
        c.crc = proto_crc32(0, blob, n);
        proto_encode_mesh_create(&c, p, sizeof p);
        xfer_raw(PROTO_MESH_CREATE, seq++, 0x1111, p, sizeof p);
        wr.mesh_id = 0;
        wr.offset = 0;
        wr.data = blob;
        wr.len = (uint16_t)n;
        xfer_raw(PROTO_MESH_WRITE, seq++, 0x1111, w, proto_encode_mesh_write(&wr, w, sizeof w));
        proto_put16(p, 0);
        xfer_raw(PROTO_MESH_COMMIT, seq++, 0x1111, p, 2);
    }
    FXT_CHECK(fxl_app_mesh(&app, 0) != NULL);
    /* the device was reset: session 0x2222 from seq 0 */
    hello();
    clear_rgb(0, 0x2222, 0x00FF00);
    FXT_CHECK(fxl_app_mesh(&app, 0) == NULL);   /* the reset emptied the scene */
    xfer_raw(PROTO_DRAW_FRAME, 1, 0x2222, z, 4);
    FXT_CHECK_EQ_I(frame_fb[0], 0x07E0);
    /* a request of the session before, late: refused live (E_SESSION), so not applied */
    clear_rgb(2, 0x1111, 0xFF0000);
    FXT_CHECK(nframes == 1 && err_of(&frames[0]) == PROTO_E_SESSION);
    xfer_raw(PROTO_DRAW_FRAME, 2, 0x2222, z, 4);
    FXT_CHECK_EQ_I(frame_fb[0], 0x07E0);
    FXT_CHECK_EQ_I(app.clear_color, 0x00FF00);
}

/* A board's start after a reset names the session before it: whatever its seed (a board
 * with no entropy has the same one at every start), the new session differs from it. */
static void test_start_differs_from_the_session_before(void)
{
    static const uint16_t prevs[] = {1, 0x1234, 0xFFFF};
    uint32_t seed, i, same = 0, zero = 0;
    for (i = 0; i < sizeof prevs / sizeof prevs[0]; i++)
        for (seed = 0; seed <= 0xFFFFu; seed++) {
            uint16_t s = start_session((uint16_t)seed, prevs[i]);
            same += s == prevs[i];
            zero += s == 0;
        }
    FXT_CHECK_EQ_I(same, 0);
    FXT_CHECK_EQ_I(zero, 0);
    /* a start that knows no session before: a seed gives its own session, as it did */
    FXT_CHECK_EQ_I(start_session(77, 0), start_session(77, 0));
}

static int popcount32(uint32_t v)
{
    int n = 0;
    for (; v; v &= v - 1u)
        n++;
    return n;
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

/* fxl_app_session_mix: what a board folds its boot counter and entropy through. */
static void test_session_mix(void)
{
    static uint32_t out[65536];
    static uint8_t seen[65536];
    uint32_t i, b, distinct = 0, dup = 0, low_flips[16] = {0};
    uint32_t lcg = 12345u;
    /* one to one in v for a fixed h: consecutive boot counts never give the same hash */
    for (i = 0; i < 65536u; i++)
        out[i] = fxl_app_session_mix(0x5EED0001u, i);
    qsort(out, 65536, sizeof out[0], cmp_u32);
    for (i = 1; i < 65536u; i++)
        dup += out[i] == out[i - 1];
    FXT_CHECK_EQ_I(dup, 0);
    /* their low 16 bits (the seed) spread like random ones: about 65536 (1 - 1/e) values */
    for (i = 0; i < 65536u; i++) {
        uint16_t lo = (uint16_t)fxl_app_session_mix(0x5EED0001u, i);
        distinct += !seen[lo];
        seen[lo] = 1;
    }
    FXT_CHECK_MSG(distinct > 40500u && distinct < 42400u, "%u distinct seeds", (unsigned)distinct);
    /* avalanche: one input bit (of h or of v) flips about half the output bits, and each
     * low bit about half the time */
    for (b = 0; b < 64u; b++) {
        uint32_t flips = 0;
        for (i = 0; i < 1000u; i++) {
            uint32_t h, v, d;
            lcg = lcg * 1664525u + 1013904223u;
            h = lcg;
            lcg = lcg * 1664525u + 1013904223u;
            v = lcg;
            d = fxl_app_session_mix(h, v) ^
                (b < 32u ? fxl_app_session_mix(h ^ (1u << b), v)
                         : fxl_app_session_mix(h, v ^ (1u << (b - 32u))));
            flips += (uint32_t)popcount32(d);
            {
                uint32_t k;
                for (k = 0; k < 16u; k++)
                    low_flips[k] += (d >> k) & 1u;
            }
        }
        FXT_CHECK_MSG(flips > 14000u && flips < 18000u, "input bit %u: %u flips in 1000",
                      (unsigned)b, (unsigned)flips);
    }
    for (b = 0; b < 16u; b++)
        FXT_CHECK_MSG(low_flips[b] > 28000u && low_flips[b] < 36000u, "output bit %u: %u",
                      (unsigned)b, (unsigned)low_flips[b]);
    /* the order of what is mixed in counts */
    FXT_CHECK(fxl_app_session_mix(1, 2) != fxl_app_session_mix(2, 1));
}

int main(void)
{
    FXT_RUN(test_hello);
    FXT_RUN(test_hello_small_wish);
    FXT_RUN(test_upload_duplicates_and_gaps);
    FXT_RUN(test_validation_keeps_state);
    FXT_RUN(test_reserved_fields_refused);
    FXT_RUN(test_refusals_that_change_state);
    FXT_RUN(test_refused_create_keeps_upload);
    FXT_RUN(test_draw_names_both_omissions);
    FXT_RUN(test_stats_times_pass_2_32);
    FXT_RUN(test_range_uses_the_renderers_product);
    FXT_RUN(test_range_what_passes_is_drawn_in_range);
    FXT_RUN(test_half_upload_never_renders);
    FXT_RUN(test_readback_matches_direct_render);
    FXT_RUN(test_readback_native_formats);
    FXT_RUN(test_sessions_and_wraparound);
    FXT_RUN(test_start_differs_from_the_session_before);
    FXT_RUN(test_session_mix);
    FXT_RUN(test_over_negotiated_payload_is_sequenced);
    FXT_RUN(test_bad_hello_keeps_count_and_cache);
    FXT_RUN(test_frame_error_keeps_pending_ack);
    FXT_RUN(test_textures);
    FXT_RUN(test_handlers);
    FXT_RUN(test_config_errors);
    FXT_RUN(test_replay_across_a_reset);
    FXT_RUN(test_stats_report_panel_errors);
    return fxt_done("app");
}
