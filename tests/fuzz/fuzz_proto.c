/* libFuzzer harness: the whole device loop (frame receiver, decoder, sequence logic, every
 * message handler, rendering and readback) fed through a fake link, with the animation and
 * picking handler attached as the simulator attaches it (messages 0x50-0x5F, fixel/app_anim.h).
 *
 * Input: byte 0 selects the mode (bit 0) and the panel's pixel format (the rest, modulo 6).
 *   odd:  the rest is a raw byte stream for the loop (garbage, COBS, CRC failures).
 *   even: the rest is records [flags u8][type u8][len u16 LE][payload], each encoded by the
 *         harness as a valid frame of the current session with the next sequence number, so
 *         the fuzzer reaches the handlers without forging CRCs. flags: 1 wrong session,
 *         2 repeat the last seq, 4 skip a seq, 8 flip one bit of the encoded frame,
 *         16 send the payload as raw bytes instead, 32 a HELLO first.
 * Corpus seeds: tests/fuzz/corpus_proto/ (tests/fuzz/make_corpus.py writes them; the skin
 * seeds upload a mesh and an object before the animation messages, which need both). */
#include <stdint.h>
#include <string.h>

#include "fixel/app.h"
#include "fixel/app_anim.h"

static uint8_t mem[1u << 21];
static fxl_app_t app;
static fxl_app_anim_t anim;
static uint8_t sink_last;

static size_t no_read(void *ctx, uint8_t *buf, size_t n) { (void)ctx; (void)buf; (void)n; return 0; }
static size_t sink(void *ctx, const uint8_t *buf, size_t n)
{
    (void)ctx;
    if (n)
        sink_last ^= buf[n - 1];
    return n;
}
static void flush_cb(void *user, const fxl_rect_t *r, const uint8_t *px, uint32_t stride)
{
    (void)user;
    if (r->w > 0 && r->h > 0)
        sink_last ^= px[0] ^ px[(size_t)(r->h - 1) * stride];
}

static void setup(uint8_t fmt)
{
    fxl_app_config_t cfg;
    fxl_app_config_defaults(&cfg);
    cfg.link.read = no_read;
    cfg.link.write = sink;
    cfg.link.rx_capacity = 1024;
    cfg.panel.width = 40;
    cfg.panel.height = 24;
    cfg.panel.format = (uint8_t)(fmt % FXL_FMT_COUNT);
    cfg.panel.band_rows = cfg.panel.format == FXL_FMT_MONO1 ? 8 : 7;
    cfg.panel.flush = flush_cb;
    cfg.max_payload = 1024;
    cfg.max_meshes = 3;
    cfg.max_objects = 3;
    cfg.max_vertices = 300;
    cfg.vert_cap = 256;
    cfg.tri_cap = 256;
    cfg.mesh_bytes = 8192;
    if (fxl_app_init(&app, &cfg, mem, sizeof mem) != FXL_OK)
        __builtin_trap();
    /* skinned animation and picking; attaching clears every slot, so inputs stay independent */
    if (fxl_app_anim_attach(&anim, &app) != FXL_OK)
        __builtin_trap();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static uint8_t wire[PROTO_WIRE_BYTES(PROTO_MAX_PAYLOAD)];
    uint16_t seq = 0;
    size_t at = 1;
    if (size == 0)
        return 0;
    setup((uint8_t)(data[0] >> 1)); /* the panel's pixel format: bits 1.. of byte 0 */
    if (data[0] & 1) {
        fxl_app_feed(&app, data + 1, size - 1);
        return 0;
    }
    while (at + 4 <= size) {
        uint8_t flags = data[at], type = data[at + 1];
        size_t len = (size_t)(data[at + 2] | (data[at + 3] << 8));
        proto_header_t h;
        size_t w;
        at += 4;
        if (len > size - at)
            len = size - at;
        if (len > PROTO_MAX_PAYLOAD)
            len = PROTO_MAX_PAYLOAD;
        if (flags & 32) {
            static const uint8_t hello[8] = {0, 0, 0, 0, 0, 4, 0, 0};
            h.version = PROTO_VERSION;
            h.type = PROTO_HELLO;
            h.session = 0;
            h.seq = 0;
            h.ack = 0;
            w = proto_frame_encode(&h, hello, sizeof hello, wire, sizeof wire);
            fxl_app_feed(&app, wire, w);
        }
        if (flags & 16) {
            fxl_app_feed(&app, data + at, len);
            at += len;
            continue;
        }
        if (flags & 2)
            seq--;
        if (flags & 4)
            seq++;
        h.version = PROTO_VERSION;
        h.type = type;
        h.session = (flags & 1) ? (uint16_t)(fxl_app_session(&app) ^ 0x5A5A) : fxl_app_session(&app);
        h.seq = seq++;
        h.ack = 0;
        w = proto_frame_encode(&h, data + at, len, wire, sizeof wire);
        if (w && (flags & 8))
            wire[(len + type) % (w - 1)] ^= (uint8_t)(1u << (flags >> 6));
        fxl_app_feed(&app, wire, w);
        at += len;
    }
    return 0;
}
