/* Protocol codec: CRC-32 check value, COBS round trips and malformed input, frame encode and
 * decode, the stream receiver (garbage, truncation, oversize, zero-length frames), 10^5 frames
 * with 1-4 flipped bits (none may decode), and every message payload round trip. */
#include <string.h>

#include "fxt.h"
#include "fixel/proto.h"

static uint32_t rng = 12345u;
static uint32_t rnd(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
}

static void test_crc32_check_value(void)
{
    /* the standard check value of CRC-32/ISO-HDLC, and continuation in pieces */
    FXT_CHECK_EQ_I(proto_crc32(0, "123456789", 9), 0xCBF43926u);
    FXT_CHECK_EQ_I(proto_crc32(proto_crc32(0, "1234", 4), "56789", 5), 0xCBF43926u);
    FXT_CHECK_EQ_I(proto_crc32(0, "", 0), 0);
}

static void cobs_roundtrip(const uint8_t *in, size_t n)
{
    static uint8_t enc[9000], dec[9000];
    size_t e = proto_cobs_encode(in, n, enc, sizeof enc);
    size_t i;
    int32_t d;
    FXT_CHECK(e > 0 && e <= n + n / 254 + 1);
    for (i = 0; i < e; i++)
        if (enc[i] == 0) {
            FXT_CHECK_MSG(0, "0x00 in COBS output at %zu of %zu", i, e);
            break;
        }
    d = proto_cobs_decode(enc, e, dec, sizeof dec);
    FXT_CHECK_EQ_I(d, (int32_t)n);
    FXT_CHECK(d == (int32_t)n && memcmp(dec, in, n) == 0);
    /* in place */
    d = proto_cobs_decode(enc, e, enc, e);
    FXT_CHECK(d == (int32_t)n && memcmp(enc, in, n) == 0);
}

static void test_cobs(void)
{
    static uint8_t buf[5000];
    static const uint8_t known_in[] = {0x11, 0x22, 0x00, 0x33};
    static const uint8_t known_out[] = {0x03, 0x11, 0x22, 0x02, 0x33};
    uint8_t out[16];
    size_t n, i;
    FXT_CHECK_EQ_I(proto_cobs_encode(known_in, 4, out, sizeof out), 5);
    FXT_CHECK(memcmp(out, known_out, 5) == 0);
    for (n = 0; n < 1100; n += (n < 600 ? 1 : 37)) {
        for (i = 0; i < n; i++)
            buf[i] = (uint8_t)(rnd() % 3 == 0 ? 0 : rnd());
        cobs_roundtrip(buf, n);
        memset(buf, 0, n);
        cobs_roundtrip(buf, n);
        memset(buf, 0xFF, n);
        cobs_roundtrip(buf, n);
    }
    /* too small an output buffer is refused, never overrun */
    memset(buf, 0x55, 300);
    FXT_CHECK_EQ_I(proto_cobs_encode(buf, 300, out, sizeof out), 0);
}

static void test_cobs_malformed(void)
{
    static const uint8_t past_end[] = {0x05, 0x01, 0x02};
    static const uint8_t zero_inside[] = {0x03, 0x01, 0x00, 0x01};
    static const uint8_t zero_code[] = {0x00, 0x01};
    uint8_t out[16];
    FXT_CHECK_EQ_I(proto_cobs_decode(past_end, sizeof past_end, out, sizeof out), -1);
    FXT_CHECK_EQ_I(proto_cobs_decode(zero_inside, sizeof zero_inside, out, sizeof out), -1);
    FXT_CHECK_EQ_I(proto_cobs_decode(zero_code, sizeof zero_code, out, sizeof out), -1);
    FXT_CHECK_EQ_I(proto_cobs_decode(zero_inside, 2, out, 0), -1);
}

static size_t make_frame(uint8_t *wire, size_t cap, uint8_t type, uint16_t seq, const uint8_t *p, size_t n)
{
    proto_header_t h;
    h.version = PROTO_VERSION;
    h.type = type;
    h.session = 0x1234;
    h.seq = seq;
    h.ack = 7;
    h.length = 0;
    return proto_frame_encode(&h, p, n, wire, cap);
}

static void test_frame_roundtrip(void)
{
    static uint8_t payload[PROTO_MAX_PAYLOAD], wire[PROTO_WIRE_BYTES(PROTO_MAX_PAYLOAD)];
    size_t sizes[] = {0, 1, 243, 244, 256, 1000, PROTO_MAX_PAYLOAD};
    size_t k, i;
    for (k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        size_t n = sizes[k], w;
        proto_header_t h;
        const uint8_t *p;
        for (i = 0; i < n; i++)
            payload[i] = (uint8_t)rnd();
        w = make_frame(wire, sizeof wire, PROTO_MESH_WRITE, (uint16_t)(k * 1000u), payload, n);
        FXT_CHECK(w > 0 && w <= PROTO_WIRE_BYTES(n));
        FXT_CHECK_EQ_I(wire[w - 1], 0);
        FXT_CHECK(memchr(wire, 0, w - 1) == NULL);
        FXT_CHECK_EQ_I(proto_frame_decode(wire, w - 1, &h, &p), PROTO_OK);
        FXT_CHECK_EQ_I(h.type, PROTO_MESH_WRITE);
        FXT_CHECK_EQ_I(h.seq, k * 1000u);
        FXT_CHECK_EQ_I(h.session, 0x1234);
        FXT_CHECK_EQ_I(h.ack, 7);
        FXT_CHECK_EQ_I(h.length, n);
        FXT_CHECK(n == 0 || memcmp(p, payload, n) == 0);
    }
    /* over the format's limit, or too small a buffer: refused */
    FXT_CHECK_EQ_I(make_frame(wire, sizeof wire, 1, 0, payload, PROTO_MAX_PAYLOAD + 1), 0);
    FXT_CHECK_EQ_I(make_frame(wire, 20, 1, 0, payload, 10), 0);
}

/* 10^5 trials: a random frame, 1..4 bits flipped anywhere in its encoded bytes (delimiter
 * excluded): the receiver must never deliver a frame that decodes as valid. Frames stay under
 * 2974 bits of CRC'd data, where CRC-32 detects every error of up to 4 bits; a flip in a COBS
 * code byte moves zeros around instead, which the CRC and the length check catch. */
static void test_bit_flips_never_accepted(void)
{
    static uint8_t payload[300], wire[PROTO_WIRE_BYTES(300)], copy[PROTO_WIRE_BYTES(300)];
    static uint8_t rxbuf[PROTO_WIRE_BYTES(300)];
    long trial, accepted = 0;
    for (trial = 0; trial < 100000; trial++) {
        size_t n = rnd() % 300, w, i, pos, used;
        int flips = 1 + (int)(rnd() % 4), f;
        proto_rx_t rx;
        for (i = 0; i < n; i++)
            payload[i] = (uint8_t)rnd();
        w = make_frame(wire, sizeof wire, (uint8_t)(rnd() & 0x3F), (uint16_t)rnd(), payload, n);
        memcpy(copy, wire, w);
        for (f = 0; f < flips; f++)
            copy[rnd() % (w - 1)] ^= (uint8_t)(1u << (rnd() % 8));
        if (memcmp(copy, wire, w) == 0)
            continue; /* flips cancelled out */
        proto_rx_init(&rx, rxbuf, sizeof rxbuf);
        pos = 0;
        while (pos < w) {
            proto_rx_event_t ev = proto_rx_feed(&rx, copy + pos, w - pos, &used);
            pos += used;
            if (ev == PROTO_RX_FRAME) {
                proto_header_t h;
                const uint8_t *p;
                if (proto_frame_decode(rx.buf, rx.len, &h, &p) == PROTO_OK)
                    accepted++;
            }
            proto_rx_reset(&rx);
        }
    }
    FXT_CHECK_EQ_I(accepted, 0);
}

static void test_rx_stream(void)
{
    static uint8_t stream[4096], rxbuf[PROTO_WIRE_BYTES(256)];
    static const uint8_t pay[3] = {1, 0, 2};
    size_t n = 0, w, pos = 0, used;
    int frames = 0, bad = 0, oversize = 0, empty = 0;
    proto_rx_t rx;
    uint8_t big[600];
    memset(big, 0x41, sizeof big);
    /* garbage, an empty frame, a frame, garbage glued to a frame, a truncated frame, an
     * oversize frame, a good frame */
    memcpy(stream + n, "\x13\x37garbage", 9);
    n += 9;
    stream[n++] = 0;
    stream[n++] = 0;
    n += make_frame(stream + n, sizeof stream - n, PROTO_NOP, 1, pay, 3);
    stream[n++] = 0x55; /* garbage glued to frame 2 spoils it (the CRC fails) ... */
    stream[n++] = 0x66;
    n += make_frame(stream + n, sizeof stream - n, PROTO_NOP, 2, pay, 3);
    stream[n++] = 0x77; /* ... but a sender that starts each frame with 0x00 is safe */
    stream[n++] = 0;
    w = make_frame(stream + n, sizeof stream - n, PROTO_NOP, 6, pay, 3);
    n += w;
    w = make_frame(stream + n, sizeof stream - n, PROTO_NOP, 3, pay, 3);
    stream[n + w / 2] = 0; /* truncate */
    n += w / 2 + 1;
    n += make_frame(stream + n, sizeof stream - n, PROTO_MESH_WRITE, 4, big, sizeof big);
    n += make_frame(stream + n, sizeof stream - n, PROTO_NOP, 5, pay, 3);
    proto_rx_init(&rx, rxbuf, sizeof rxbuf);
    while (pos < n) {
        proto_rx_event_t ev = proto_rx_feed(&rx, stream + pos, (n - pos) < 7 ? (n - pos) : 7, &used);
        pos += used;
        if (ev == PROTO_RX_FRAME) {
            proto_header_t h;
            const uint8_t *p;
            if (proto_frame_decode(rx.buf, rx.len, &h, &p) == PROTO_OK) {
                frames++;
                FXT_CHECK_MSG(h.seq == 1 || h.seq == 6 || h.seq == 5, "seq %u", h.seq);
            } else {
                bad++;
            }
            proto_rx_reset(&rx);
        } else if (ev == PROTO_RX_OVERSIZE) {
            oversize++;
        } else if (ev == PROTO_RX_EMPTY) {
            empty++;
        }
    }
    FXT_CHECK_EQ_I(frames, 2 + 1);
    FXT_CHECK_EQ_I(oversize, 1);
    FXT_CHECK(empty >= 1);
    FXT_CHECK(bad >= 3); /* the garbage runs, the spoilt and the truncated frame */
}

static void test_messages(void)
{
    uint8_t buf[PROTO_MAX_PAYLOAD];
    proto_set_matrix_t m, m2;
    proto_mesh_write_t w, w2;
    proto_error_t e, e2;
    proto_hello_info_t hi, hi2;
    proto_state_kv_t kv[2] = {{PROTO_STATE_CLEAR_RGB, 0x102030}, {PROTO_STATE_AMBIENT_RGB, 7}}, kv2;
    size_t n, count, i;
    uint8_t data[10] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    m.object_id = 9;
    m.reserved = 0;
    for (i = 0; i < 16; i++)
        m.m[i] = (int32_t)(i * 65536) - 500000;
    n = proto_encode_set_matrix(&m, buf, sizeof buf);
    FXT_CHECK_EQ_I(n, PROTO_SET_MATRIX_BYTES);
    FXT_CHECK_EQ_I(proto_decode_set_matrix(buf, n, &m2), PROTO_OK);
    FXT_CHECK(memcmp(&m, &m2, sizeof m) == 0);
    FXT_CHECK_EQ_I(proto_decode_set_matrix(buf, n - 1, &m2), PROTO_E_LENGTH);
    FXT_CHECK_EQ_I(proto_decode_set_matrix(buf, n + 1, &m2), PROTO_E_LENGTH);
    FXT_CHECK_EQ_I(proto_encode_set_matrix(&m, buf, 10), 0);

    w.mesh_id = 2;
    w.offset = 70000;
    w.data = data;
    w.len = 10;
    n = proto_encode_mesh_write(&w, buf, sizeof buf);
    FXT_CHECK_EQ_I(n, 16);
    FXT_CHECK_EQ_I(proto_decode_mesh_write(buf, n, &w2), PROTO_OK);
    FXT_CHECK(w2.mesh_id == 2 && w2.offset == 70000 && w2.len == 10 && memcmp(w2.data, data, 10) == 0);
    FXT_CHECK_EQ_I(proto_decode_mesh_write(buf, 6, &w2), PROTO_E_LENGTH); /* no data */

    memset(&e, 0, sizeof e);
    e.code = PROTO_E_RANGE;
    e.req_type = PROTO_SET_MATRIX;
    strcpy(e.msg, "object id 99 >= 16");
    n = proto_encode_error(&e, buf, sizeof buf);
    FXT_CHECK_EQ_I(proto_decode_error(buf, n, &e2), PROTO_OK);
    FXT_CHECK(e2.code == PROTO_E_RANGE && strcmp(e2.msg, e.msg) == 0);
    FXT_CHECK_EQ_I(proto_decode_error(buf, 3, &e2), PROTO_E_LENGTH);

    memset(&hi, 0, sizeof hi);
    hi.max_payload = 1024;
    hi.rx_window = 4096;
    hi.width = 320;
    hi.session = 0xBEEF;
    hi.mesh_free = 123456;
    n = proto_encode_hello_info(&hi, buf, sizeof buf);
    FXT_CHECK_EQ_I(n, PROTO_HELLO_INFO_BYTES);
    FXT_CHECK_EQ_I(proto_decode_hello_info(buf, n, &hi2), PROTO_OK);
    FXT_CHECK(memcmp(&hi, &hi2, sizeof hi) == 0);

    n = proto_encode_state_kv(kv, 2, buf, sizeof buf);
    FXT_CHECK_EQ_I(n, 16);
    FXT_CHECK_EQ_I(proto_state_count(n, &count), PROTO_OK);
    FXT_CHECK_EQ_I(count, 2);
    proto_decode_state_kv(buf, 1, &kv2);
    FXT_CHECK(kv2.key == PROTO_STATE_AMBIENT_RGB && kv2.value == 7);
    FXT_CHECK_EQ_I(proto_state_count(0, &count), PROTO_E_LENGTH);
    FXT_CHECK_EQ_I(proto_state_count(12, &count), PROTO_E_LENGTH);
    FXT_CHECK(strcmp(proto_type_name(PROTO_MESH_COMMIT), "MESH_COMMIT") == 0);
    FXT_CHECK(strcmp(proto_type_name(0x7E), "?") == 0);
}

static void test_seq_wrap(void)
{
    FXT_CHECK(proto_seq_before(0xFFFF, 0));
    FXT_CHECK(!proto_seq_before(0, 0xFFFF));
    FXT_CHECK(proto_seq_before(0xFFF0, 0x0010));
    FXT_CHECK(!proto_seq_before(5, 5));
}

int main(void)
{
    FXT_RUN(test_crc32_check_value);
    FXT_RUN(test_cobs);
    FXT_RUN(test_cobs_malformed);
    FXT_RUN(test_frame_roundtrip);
    FXT_RUN(test_bit_flips_never_accepted);
    FXT_RUN(test_rx_stream);
    FXT_RUN(test_messages);
    FXT_RUN(test_seq_wrap);
    return fxt_done("proto");
}
