/* Frames: header | payload | crc32, COBS-encoded, ended by 0x00 (see PROTOCOL.md). */
#include <string.h>

#include "fixel/proto.h"

/* A COBS encoder fed in pieces, so header, payload and CRC need no contiguous copy.
 * The caller has checked the worst-case size, so no write can pass the buffer. */
typedef struct cobs_enc {
    uint8_t *out;
    size_t o, code_at;
    uint8_t code;
} cobs_enc_t;

static void enc_bytes(cobs_enc_t *e, const uint8_t *p, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (p[i] == 0) {
            e->out[e->code_at] = e->code;
            e->code_at = e->o++;
            e->code = 1;
        } else {
            e->out[e->o++] = p[i];
            if (++e->code == 0xFF) {
                e->out[e->code_at] = e->code;
                e->code_at = e->o++;
                e->code = 1;
            }
        }
    }
}

static void put_header(uint8_t *p, const proto_header_t *h)
{
    p[0] = h->version;
    p[1] = h->type;
    proto_put16(p + 2, h->session);
    proto_put16(p + 4, h->seq);
    proto_put16(p + 6, h->ack);
    proto_put16(p + 8, h->length);
}

size_t proto_frame_encode(proto_header_t *h, const uint8_t *payload, size_t n,
                          uint8_t *out, size_t out_cap)
{
    uint8_t head[PROTO_HEADER_BYTES], tail[PROTO_CRC_BYTES];
    uint32_t crc;
    cobs_enc_t e;
    if (n > PROTO_MAX_PAYLOAD || out_cap < PROTO_WIRE_BYTES(n) || (n > 0 && payload == NULL))
        return 0;
    h->length = (uint16_t)n;
    put_header(head, h);
    crc = proto_crc32(0, head, sizeof head);
    if (n)
        crc = proto_crc32(crc, payload, n);
    proto_put32(tail, crc);
    e.out = out;
    e.o = 1;
    e.code_at = 0;
    e.code = 1;
    enc_bytes(&e, head, sizeof head);
    if (n)
        enc_bytes(&e, payload, n);
    enc_bytes(&e, tail, sizeof tail);
    e.out[e.code_at] = e.code;
    out[e.o++] = 0;
    return e.o;
}

proto_err_t proto_frame_decode(uint8_t *buf, size_t n, proto_header_t *h, const uint8_t **payload)
{
    int32_t len = proto_cobs_decode(buf, n, buf, n);
    size_t raw;
    uint32_t crc;
    if (len < (int32_t)(PROTO_HEADER_BYTES + PROTO_CRC_BYTES))
        return PROTO_E_FRAME;
    raw = (size_t)len;
    crc = proto_crc32(0, buf, raw - PROTO_CRC_BYTES);
    if (crc != proto_get32(buf + raw - PROTO_CRC_BYTES))
        return PROTO_E_FRAME;
    h->version = buf[0];
    h->type = buf[1];
    h->session = proto_get16(buf + 2);
    h->seq = proto_get16(buf + 4);
    h->ack = proto_get16(buf + 6);
    h->length = proto_get16(buf + 8);
    *payload = buf + PROTO_HEADER_BYTES;
    if (h->version != PROTO_VERSION)
        return PROTO_E_VERSION;
    if ((size_t)h->length != raw - PROTO_HEADER_BYTES - PROTO_CRC_BYTES)
        return PROTO_E_LENGTH;
    return PROTO_OK;
}

void proto_rx_init(proto_rx_t *rx, uint8_t *buf, size_t cap)
{
    rx->buf = buf;
    rx->cap = cap;
    rx->len = 0;
    rx->overflow = 0;
}

void proto_rx_reset(proto_rx_t *rx)
{
    rx->len = 0;
    rx->overflow = 0;
}

proto_rx_event_t proto_rx_feed(proto_rx_t *rx, const uint8_t *data, size_t n, size_t *used)
{
    const uint8_t *end;
    size_t body;
    if (n == 0) {
        *used = 0;
        return PROTO_RX_NONE;
    }
    end = (const uint8_t *)memchr(data, 0, n);
    body = end ? (size_t)(end - data) : n;
    *used = end ? body + 1 : n;
    if (!rx->overflow) {
        if (body > rx->cap - rx->len) {
            rx->overflow = 1;
        } else {
            memcpy(rx->buf + rx->len, data, body);
            rx->len += body;
        }
    }
    if (!end)
        return PROTO_RX_NONE;
    if (rx->overflow) {
        proto_rx_reset(rx);
        return PROTO_RX_OVERSIZE;
    }
    if (rx->len == 0)
        return PROTO_RX_EMPTY;
    return PROTO_RX_FRAME;
}
