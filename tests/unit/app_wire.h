/* The device loop's wire, for tests that drive fxl_app_t through a fake link: what the device
 * writes is kept in out_buf and parsed into frames; xfer() sends one request with the next
 * sequence number of the current session. Include once, in one test program; the program
 * defines its own panel, memory and setup, which initializes `app` and clears out_len and seq. */
#ifndef APP_WIRE_H
#define APP_WIRE_H

#include <string.h>

#include "fixel/app.h"
#include "fixel/proto.h"

static uint8_t out_buf[1 << 20];
static size_t out_len;
static uint32_t fake_lost;

static size_t fake_read(void *ctx, uint8_t *buf, size_t n) { (void)ctx; (void)buf; (void)n; return 0; }
static size_t fake_write(void *ctx, const uint8_t *buf, size_t n)
{
    (void)ctx;
    if (out_len + n <= sizeof out_buf) {
        memcpy(out_buf + out_len, buf, n);
        out_len += n;
    }
    return n;
}
static uint32_t fake_lost_fn(void *ctx) { (void)ctx; return fake_lost; }

static fxl_app_t app;
static uint16_t seq;

/* Parsed device output */
typedef struct { proto_header_t h; uint8_t payload[PROTO_MAX_PAYLOAD]; } frame_t;
static frame_t frames[64];
static int nframes;

static void collect(void)
{
    static uint8_t rxb[PROTO_WIRE_BYTES(PROTO_MAX_PAYLOAD)];
    proto_rx_t rx;
    size_t pos = 0, used;
    nframes = 0;
    proto_rx_init(&rx, rxb, sizeof rxb);
    while (pos < out_len) {
        proto_rx_event_t ev = proto_rx_feed(&rx, out_buf + pos, out_len - pos, &used);
        pos += used;
        if (ev == PROTO_RX_FRAME) {
            const uint8_t *p;
            proto_header_t h;
            if (proto_frame_decode(rx.buf, rx.len, &h, &p) == PROTO_OK && nframes < 64) {
                frames[nframes].h = h;
                memcpy(frames[nframes].payload, p, h.length);
                nframes++;
            }
            proto_rx_reset(&rx);
        }
    }
    out_len = 0;
}

/* Sends one frame with an explicit seq and session; returns the last device frame. */
static frame_t *xfer_raw(uint8_t type, uint16_t s, uint16_t session, const uint8_t *p, size_t n)
{
    static uint8_t wire[PROTO_WIRE_BYTES(PROTO_MAX_PAYLOAD)];
    proto_header_t h;
    size_t w;
    h.version = PROTO_VERSION;
    h.type = type;
    h.session = session;
    h.seq = s;
    h.ack = 0;
    w = proto_frame_encode(&h, p, n, wire, sizeof wire);
    fxl_app_feed(&app, wire, w);
    collect();
    return nframes ? &frames[nframes - 1] : NULL;
}


/* HELLO negotiates the payload maximum (512 here; 256 before it). */
static void hello(void)
{
    uint8_t p[PROTO_HELLO_BYTES];
    proto_hello_t h;
    h.host_features = 0;
    h.max_payload = 4096;
    h.reserved = 0;
    proto_encode_hello(&h, p, sizeof p);
    xfer_raw(PROTO_HELLO, 0, 0, p, sizeof p);
}

static frame_t *xfer(uint8_t type, const uint8_t *p, size_t n)
{
    return xfer_raw(type, seq++, fxl_app_session(&app), p, n);
}

static int err_of(const frame_t *f)
{
    return f && f->h.type == PROTO_ERROR ? f->payload[0] : 0;
}

static int acked(const frame_t *f)
{
    return f && f->h.type == PROTO_ACK && f->h.ack == seq;
}

#endif
