/* The shared protocol vectors (tests/vectors/vectors.json + *.bin), checked by the C codec:
 * each frame decodes to the described header and payload (or fails with the described error),
 * each valid payload decodes and re-encodes to the same bytes, and re-encoding the header and
 * payload reproduces the .bin byte for byte. The Python codec runs the same vectors. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxt.h"
#include "fixel/proto.h"

static const char *dir = "tests/vectors";
static char json[65536];

/* Finds "key": in one JSON line and returns what follows, or NULL. */
static const char *field(const char *line, const char *key)
{
    char pat[64];
    const char *p;
    snprintf(pat, sizeof pat, "\"%s\": ", key);
    p = strstr(line, pat);
    return p ? p + strlen(pat) : NULL;
}

static long num(const char *line, const char *key)
{
    const char *p = field(line, key);
    return p ? strtol(p, NULL, 10) : -1;
}

static size_t str(const char *line, const char *key, char *out, size_t cap)
{
    const char *p = field(line, key), *q;
    size_t n;
    if (!p || *p != '"')
        return 0;
    q = strchr(p + 1, '"');
    n = q ? (size_t)(q - p - 1) : 0;
    if (n >= cap)
        n = cap - 1;
    memcpy(out, p + 1, n);
    out[n] = 0;
    return n;
}

static size_t unhex(const char *hex, uint8_t *out)
{
    size_t n = 0;
    while (hex[0] && hex[1]) {
        unsigned v;
        sscanf(hex, "%2x", &v);
        out[n++] = (uint8_t)v;
        hex += 2;
    }
    return n;
}

/* FAULT_RECORD's reply (PROTOCOL.md; firmware/boards/common/board_app.c writes it): count,
 * pc, lr, xpsr, cfsr, hfsr, u32 each. A count of 0 comes with every other field 0. */
static int fault_reply_roundtrip(const uint8_t *p, size_t n)
{
    uint8_t out[24];
    uint32_t w[6], rest = 0;
    size_t i;
    if (n != sizeof out)
        return 0;
    for (i = 0; i < 6; i++) {
        w[i] = proto_get32(p + 4 * i);
        rest |= i ? w[i] : 0;
    }
    if (w[0] == 0 && rest != 0)
        return 0;
    for (i = 0; i < 6; i++)
        proto_put32(out + 4 * i, w[i]);
    return memcmp(out, p, n) == 0;
}

/* Decode + re-encode a payload by type; returns 1 when the bytes come back identical. */
static int payload_roundtrip(uint8_t type, const uint8_t *p, size_t n)
{
    static uint8_t out[PROTO_MAX_PAYLOAD];
    size_t m = 0;
    switch (type) {
    case PROTO_HELLO: { proto_hello_t v; if (proto_decode_hello(p, n, &v)) return 0; m = proto_encode_hello(&v, out, sizeof out); break; }
    case PROTO_HELLO_INFO: { proto_hello_info_t v; if (proto_decode_hello_info(p, n, &v)) return 0; m = proto_encode_hello_info(&v, out, sizeof out); break; }
    case PROTO_ERROR: { proto_error_t v; if (proto_decode_error(p, n, &v)) return 0; m = proto_encode_error(&v, out, sizeof out); break; }
    case PROTO_MESH_CREATE: { proto_mesh_create_t v; if (proto_decode_mesh_create(p, n, &v)) return 0; m = proto_encode_mesh_create(&v, out, sizeof out); break; }
    case PROTO_MESH_WRITE: { proto_mesh_write_t v; if (proto_decode_mesh_write(p, n, &v)) return 0; m = proto_encode_mesh_write(&v, out, sizeof out); break; }
    case PROTO_MESH_STATUS: case PROTO_MESH_COMMIT: case PROTO_MESH_DELETE: { uint16_t v; if (proto_decode_mesh_id(p, n, &v)) return 0; m = proto_encode_mesh_id(v, out, sizeof out); break; }
    case PROTO_MESH_STATUS | PROTO_REPLY: { proto_mesh_status_t v; if (proto_decode_mesh_status(p, n, &v)) return 0; m = proto_encode_mesh_status(&v, out, sizeof out); break; }
    case PROTO_SET_OBJECT: { proto_set_object_t v; if (proto_decode_set_object(p, n, &v)) return 0; m = proto_encode_set_object(&v, out, sizeof out); break; }
    case PROTO_SET_MATRIX: { proto_set_matrix_t v; if (proto_decode_set_matrix(p, n, &v)) return 0; m = proto_encode_set_matrix(&v, out, sizeof out); break; }
    case PROTO_SET_CAMERA: { proto_set_camera_t v; if (proto_decode_set_camera(p, n, &v)) return 0; m = proto_encode_set_camera(&v, out, sizeof out); break; }
    case PROTO_SET_LIGHT: { proto_set_light_t v; if (proto_decode_set_light(p, n, &v)) return 0; m = proto_encode_set_light(&v, out, sizeof out); break; }
    case PROTO_SET_STATE: {
        proto_state_kv_t kv[64]; size_t c, i;
        if (proto_state_count(n, &c) || c > 64) return 0;
        for (i = 0; i < c; i++) proto_decode_state_kv(p, i, &kv[i]);
        m = proto_encode_state_kv(kv, c, out, sizeof out);
        break;
    }
    case PROTO_DRAW_FRAME: case PROTO_RESET: { uint32_t v; if (proto_decode_u32(p, n, &v)) return 0; m = proto_encode_u32(v, out, sizeof out); break; }
    case PROTO_READBACK: { proto_readback_t v; if (proto_decode_readback(p, n, &v)) return 0; m = proto_encode_readback(&v, out, sizeof out); break; }
    case PROTO_FAULT_RECORD: { uint32_t v; if (proto_decode_u32(p, n, &v) || (v & ~1u)) return 0; m = proto_encode_u32(v, out, sizeof out); break; }
    case PROTO_FAULT_RECORD | PROTO_REPLY: return fault_reply_roundtrip(p, n);
    case PROTO_ACK: return n == PROTO_ACK_BYTES;
    case PROTO_NOP: case PROTO_STATS: return n == 0;
    default: return 0;
    }
    return m == n && memcmp(out, p, n) == 0;
}

static int vectors_seen;

static void check_line(const char *line)
{
    static uint8_t wire[PROTO_WIRE_BYTES(PROTO_MAX_PAYLOAD) + 16], copy[sizeof wire];
    static uint8_t want[PROTO_MAX_PAYLOAD], again[sizeof wire];
    static char hex[2 * PROTO_MAX_PAYLOAD + 4];
    char file[128], expect[32], path[300];
    FILE *f;
    size_t n, wn;
    proto_header_t h;
    const uint8_t *payload;
    proto_err_t err;
    if (!str(line, "file", file, sizeof file) || !str(line, "expect", expect, sizeof expect))
        return;
    vectors_seen++;
    snprintf(path, sizeof path, "%.150s/%.100s", dir, file);
    f = fopen(path, "rb");
    FXT_CHECK_MSG(f != NULL, "cannot open %s", path);
    if (!f)
        return;
    n = fread(wire, 1, sizeof wire, f);
    fclose(f);
    FXT_CHECK_MSG(n >= 1 && wire[n - 1] == 0, "%s: no delimiter", file);
    memcpy(copy, wire, n);
    err = proto_frame_decode(copy, n - 1, &h, &payload);
    if (strcmp(expect, "ok") != 0) {
        proto_err_t want_err = strcmp(expect, "version") == 0 ? PROTO_E_VERSION
                             : strcmp(expect, "length") == 0 ? PROTO_E_LENGTH : PROTO_E_FRAME;
        FXT_CHECK_MSG(err == want_err, "%s: decode gave %d, expected %d", file, (int)err, (int)want_err);
        return;
    }
    FXT_CHECK_MSG(err == PROTO_OK, "%s: decode error %d", file, (int)err);
    if (err != PROTO_OK)
        return;
    FXT_CHECK_MSG(h.type == num(line, "type") && h.session == num(line, "session") &&
                  h.seq == num(line, "seq") && h.ack == num(line, "ack") &&
                  h.length == num(line, "length") && h.version == num(line, "version"),
                  "%s: header fields differ from the description", file);
    str(line, "payload", hex, sizeof hex);
    wn = unhex(hex, want);
    FXT_CHECK_MSG(wn == h.length && memcmp(want, payload, wn) == 0, "%s: payload differs", file);
    FXT_CHECK_MSG(payload_roundtrip(h.type, payload, h.length), "%s: payload does not round-trip", file);
    FXT_CHECK_MSG(proto_frame_encode(&h, want, wn, again, sizeof again) == n &&
                  memcmp(again, wire, n) == 0, "%s: re-encoding differs from the vector", file);
}

static void test_vectors(void)
{
    char path[300];
    FILE *f;
    size_t n;
    char *line;
    snprintf(path, sizeof path, "%.250s/vectors.json", dir);
    f = fopen(path, "rb");
    FXT_CHECK_MSG(f != NULL, "cannot open %s", path);
    if (!f)
        return;
    n = fread(json, 1, sizeof json - 1, f);
    fclose(f);
    json[n] = 0;
    for (line = strtok(json, "\n"); line; line = strtok(NULL, "\n"))
        check_line(line);
    FXT_CHECK_MSG(vectors_seen >= 20, "only %d vectors found", vectors_seen);
}

int main(int argc, char **argv)
{
    if (argc > 1)
        dir = argv[1];
    FXT_RUN(test_vectors);
    return fxt_done("proto-vectors");
}
