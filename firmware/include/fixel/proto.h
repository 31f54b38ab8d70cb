/* Fixel wire protocol: COBS framing, CRC-32, frame header and message codec.
 * The full specification is firmware/proto/PROTOCOL.md; this header is its C binding.
 *
 * On the wire a frame is   COBS( header | payload | crc32 ) 0x00
 *   header  10 bytes, little-endian: version u8, type u8, session u16, seq u16, ack u16, length u16
 *   payload `length` bytes (0 .. negotiated maximum, 256 by default, at most PROTO_MAX_PAYLOAD)
 *   crc32   IEEE 802.3 / zlib CRC-32 of header and payload, little-endian
 * COBS removes every 0x00 from the frame, so a 0x00 always ends a frame and a receiver that
 * lost sync resynchronises on the next one.
 *
 * Nothing here allocates or keeps global state; every buffer is the caller's.
 */
#ifndef FIXEL_PROTO_H
#define FIXEL_PROTO_H

#include <stddef.h>
#include <stdint.h>

#define PROTO_VERSION          1u
#define PROTO_HEADER_BYTES     10u
#define PROTO_CRC_BYTES        4u
#define PROTO_DEFAULT_PAYLOAD  256u   /* every device accepts this much before HELLO */
#define PROTO_MAX_PAYLOAD      4096u  /* hard limit of the format */
#define PROTO_MAX_MSG          64u    /* longest ERROR message text */

/* Raw (unencoded) frame size for a payload of n bytes. */
#define PROTO_RAW_BYTES(n)     (PROTO_HEADER_BYTES + (size_t)(n) + PROTO_CRC_BYTES)
/* Worst-case COBS-encoded size of a frame with n payload bytes, including the 0x00 delimiter.
 * Use it to size receive and transmit buffers. */
#define PROTO_WIRE_BYTES(n)    (PROTO_RAW_BYTES(n) + PROTO_RAW_BYTES(n) / 254u + 2u)

/* ---- Message types ------------------------------------------------------------------------
 * Ranges are reserved so each part of the firmware can add messages without clashing:
 *   0x00-0x0F link, 0x10-0x3F scene, 0x40-0x4F bootloader, 0x50-0x5F animation and picking,
 *   0x60-0x6F board support (firmware/boards/common).
 * A reply to request T has type T | PROTO_REPLY (only the requests marked "-> reply" have one;
 * every other request is answered by ACK or ERROR). */
#define PROTO_REPLY            0x80u

/* link */
#define PROTO_HELLO            0x00u  /* host->dev, unsequenced: -> reply HELLO_INFO */
#define PROTO_ACK              0x01u  /* dev->host: cumulative ack in header, payload u16 error count */
#define PROTO_ERROR            0x02u  /* dev->host: a request failed, see proto_error_t */
#define PROTO_NOP              0x03u  /* host->dev: sequenced, no effect; acked */
#define PROTO_LAST_ERROR       0x04u  /* host->dev: -> the last ERROR frame again */
#define PROTO_HELLO_INFO       (PROTO_HELLO | PROTO_REPLY)

/* scene */
#define PROTO_MESH_CREATE      0x10u  /* proto_mesh_create_t */
#define PROTO_MESH_WRITE       0x11u  /* proto_mesh_write_t + data */
#define PROTO_MESH_STATUS      0x12u  /* u16 mesh id -> reply proto_mesh_status_t */
#define PROTO_MESH_COMMIT      0x13u  /* u16 mesh id: verify size + CRC + contents, swap in */
#define PROTO_MESH_DELETE      0x14u  /* u16 mesh id */
#define PROTO_SET_OBJECT       0x18u  /* proto_set_object_t: bind an object to a mesh */
#define PROTO_SET_MATRIX       0x19u  /* proto_set_matrix_t: model matrix, latest wins */
#define PROTO_SET_CAMERA       0x1Au  /* proto_set_camera_t: view and projection */
#define PROTO_SET_LIGHT        0x1Bu  /* proto_set_light_t */
#define PROTO_SET_STATE        0x1Cu  /* 1..N proto_state_kv_t */
#define PROTO_DRAW_FRAME       0x20u  /* u32 flags (0): render the scene and flush it to the panel */
#define PROTO_READBACK         0x21u  /* proto_readback_t -> reply proto_readback_t + pixels */
#define PROTO_STATS            0x22u  /* -> reply u16 count, u16 0, count x u32 (PROTO_STAT_*) */
#define PROTO_RESET            0x23u  /* u32 0: clear meshes, objects, camera, lights, state, stats */

/* reserved ranges for other parts of the firmware */
#define PROTO_BOOT_FIRST       0x40u  /* IMAGE_BEGIN, IMAGE_WRITE, IMAGE_STATUS, IMAGE_VERIFY, */
#define PROTO_BOOT_LAST        0x4Fu  /* IMAGE_COMMIT, REBOOT (firmware/app/boot.c) */
#define PROTO_ANIM_FIRST       0x50u  /* SET_BONES, PICK */
#define PROTO_ANIM_LAST        0x5Fu
#define PROTO_BOARD_FIRST      0x60u  /* FAULT_RECORD (firmware/boards/common/board_app.c) */
#define PROTO_BOARD_LAST       0x6Fu
#define PROTO_FAULT_RECORD     0x60u  /* u32 flags (bit 0 clear) -> reply 6 x u32 (PROTOCOL.md) */

/* ---- Error codes (ERROR payload byte 0) ---------------------------------------------------- */
typedef enum proto_err {
    PROTO_OK = 0,
    PROTO_E_FRAME = 1,      /* COBS or CRC failure (never replied: the header is not trusted) */
    PROTO_E_VERSION = 2,    /* header version is not PROTO_VERSION */
    PROTO_E_LENGTH = 3,     /* header length disagrees with the frame, or payload malformed */
    PROTO_E_TOO_LARGE = 4,  /* frame longer than the negotiated maximum payload */
    PROTO_E_TYPE = 5,       /* unknown message type */
    PROTO_E_SESSION = 6,    /* frame of another session: the device was reset, say HELLO */
    PROTO_E_RANGE = 7,      /* an index or id out of range */
    PROTO_E_NO_OBJECT = 8,  /* unknown object id */
    PROTO_E_NO_MESH = 9,    /* unknown mesh id, or mesh not committed */
    PROTO_E_NO_MEMORY = 10, /* size over the device's limits */
    PROTO_E_OFFSET = 11,    /* MESH_WRITE offset not the next expected one or past the end */
    PROTO_E_CRC = 12,       /* MESH_COMMIT: CRC-32 of the data disagrees with MESH_CREATE */
    PROTO_E_STATE = 13,     /* request not valid now (commit of an incomplete upload, ...) */
    PROTO_E_MESH = 14,      /* mesh contents invalid (index past vertex count, bad counts) */
    PROTO_E_ARG = 15,       /* an argument out of its documented range */
    PROTO_E_OVERRUN = 16    /* receive buffer overrun: bytes were lost before this frame */
} proto_err_t;

/* ---- Frame header ------------------------------------------------------------------------- */
typedef struct proto_header {
    uint8_t version;
    uint8_t type;
    uint16_t session;  /* device session id; changes on every device reset (never 0) */
    uint16_t seq;      /* host->dev: sequence number; dev->host: seq of the request answered */
    uint16_t ack;      /* dev->host: next sequence number the device expects (cumulative) */
    uint16_t length;   /* payload length */
} proto_header_t;

/* Little-endian field access, for any alignment. */
static inline uint16_t proto_get16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static inline uint32_t proto_get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static inline void proto_put16(uint8_t *p, uint16_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static inline void proto_put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24);
}

/* CRC-32 (reflected polynomial 0xEDB88320, as zlib): start with crc = 0, feed pieces in order. */
uint32_t proto_crc32(uint32_t crc, const void *data, size_t n);

/* COBS. encode returns the encoded length (no delimiter), or 0 if out_cap is too small
 * (out_cap >= n + n / 254 + 1 always suffices). decode returns the decoded length, or -1 for
 * a malformed input (a 0x00 inside it, a code running past the end) or a too small out_cap.
 * decode may work in place (out == in). */
size_t proto_cobs_encode(const uint8_t *in, size_t n, uint8_t *out, size_t out_cap);
int32_t proto_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t out_cap);

/* Encodes header h (h->length is set to n) with payload into out as COBS bytes followed by the
 * 0x00 delimiter. Returns the wire length, or 0 if out_cap < PROTO_WIRE_BYTES(n) or
 * n > PROTO_MAX_PAYLOAD. payload may be NULL when n == 0. */
size_t proto_frame_encode(proto_header_t *h, const uint8_t *payload, size_t n,
                          uint8_t *out, size_t out_cap);

/* Decodes one frame's COBS bytes (without the delimiter) in place in buf. On PROTO_OK fills h and
 * points *payload into buf. Errors: PROTO_E_FRAME (COBS, CRC or shorter than a header),
 * PROTO_E_LENGTH (header length disagrees with the frame), PROTO_E_VERSION (checked after the
 * CRC, so h is filled and trustworthy for both of these). */
proto_err_t proto_frame_decode(uint8_t *buf, size_t n, proto_header_t *h, const uint8_t **payload);

/* Byte-stream receiver: collects COBS bytes up to each 0x00. The buffer is the caller's and must
 * hold PROTO_WIRE_BYTES(max payload) bytes. A frame longer than the buffer is discarded up to its
 * delimiter and reported once as PROTO_RX_OVERSIZE. */
typedef struct proto_rx {
    uint8_t *buf;
    size_t cap;
    size_t len;
    uint8_t overflow;
} proto_rx_t;

typedef enum proto_rx_event {
    PROTO_RX_NONE = 0,      /* all of the input was consumed, no frame ended */
    PROTO_RX_FRAME = 1,     /* rx->buf[0 .. rx->len) is a complete frame: decode, then proto_rx_reset */
    PROTO_RX_OVERSIZE = 2,  /* a frame too large for the buffer was dropped */
    PROTO_RX_EMPTY = 3      /* a lone delimiter (zero-length frame): ignored by convention */
} proto_rx_event_t;

void proto_rx_init(proto_rx_t *rx, uint8_t *buf, size_t cap);
void proto_rx_reset(proto_rx_t *rx);
/* Consumes bytes of data[0..n) up to and including the first delimiter; *used gets the number of
 * bytes consumed. Call again with the rest after handling the event. */
proto_rx_event_t proto_rx_feed(proto_rx_t *rx, const uint8_t *data, size_t n, size_t *used);

/* Sequence arithmetic on the 16-bit wrapping counter: a is before b. */
static inline int proto_seq_before(uint16_t a, uint16_t b) { return (int16_t)(uint16_t)(a - b) < 0; }

/* ---- Messages ------------------------------------------------------------------------------
 * Every decode function checks the payload length exactly (or its minimum for variable parts)
 * and returns PROTO_E_LENGTH when it disagrees; encode functions return the payload length
 * written, or 0 when cap is too small. Sizes in bytes: */
#define PROTO_HELLO_BYTES        8u
#define PROTO_HELLO_INFO_BYTES   44u
#define PROTO_ACK_BYTES          2u
#define PROTO_ERROR_MIN_BYTES    4u
#define PROTO_MESH_CREATE_BYTES  12u
#define PROTO_MESH_WRITE_MIN     6u
#define PROTO_MESH_ID_BYTES      2u
#define PROTO_MESH_STATUS_BYTES  20u
#define PROTO_SET_OBJECT_BYTES   24u
#define PROTO_SET_MATRIX_BYTES   68u
#define PROTO_SET_CAMERA_BYTES   128u
#define PROTO_SET_LIGHT_BYTES    20u
#define PROTO_STATE_KV_BYTES     8u
#define PROTO_DRAW_BYTES         4u
#define PROTO_READBACK_BYTES     12u
#define PROTO_RESET_BYTES        4u

typedef struct proto_hello {        /* HELLO */
    uint32_t host_features;
    uint16_t max_payload;           /* largest payload the host wants to use (<= 4096) */
    uint16_t reserved;
} proto_hello_t;

/* Feature bits of HELLO_INFO.features */
#define PROTO_FEAT_DEPTH      (1u << 0)
#define PROTO_FEAT_LIGHTING   (1u << 1)
#define PROTO_FEAT_TEXTURE    (1u << 2)
#define PROTO_FEAT_BANDS      (1u << 3)   /* renders in bands of band_rows rows */
#define PROTO_FEAT_BOOT       (1u << 4)   /* bootloader messages 0x40-0x4F handled */
#define PROTO_FEAT_ANIM       (1u << 5)   /* messages 0x50-0x5F handled */
#define PROTO_FEAT_FAULT      (1u << 6)   /* FAULT_RECORD (0x60) handled: a board's last fault */
#define PROTO_FEAT_FAULT_LONG (1u << 7)   /* FAULT_RECORD flags bit 1: streak and safe mode */

typedef struct proto_hello_info {   /* HELLO_INFO; header.session = session, header.ack = next seq */
    uint8_t proto_version;
    uint8_t pixel_format;           /* render.h pixel format code */
    uint16_t max_payload;           /* negotiated: min(host's wish, device's limit), >= 256 */
    uint32_t rx_window;             /* credits: wire bytes the device buffers unacknowledged */
    uint16_t width, height;
    uint32_t mesh_memory;           /* bytes of mesh store in total */
    uint32_t features;
    uint32_t fw_version;            /* major << 16 | minor << 8 | patch */
    uint16_t max_meshes, max_objects;
    uint16_t max_vertices;          /* per mesh */
    uint16_t band_rows;
    uint32_t clock_hz;              /* unit of the stage times in STATS */
    uint16_t session;
    uint16_t max_lights;
    uint32_t mesh_free;             /* largest free block of the mesh store now */
} proto_hello_info_t;

/* ERROR flag: the error is about a frame as a whole (oversize, wrong version, bad length, wrong
 * session), not about a request of this session; it is not counted in the ACKs' error count. */
#define PROTO_ERROR_FRAME 1u

typedef struct proto_error {        /* ERROR; header.seq = the failed request's seq */
    uint8_t code;                   /* proto_err_t */
    uint8_t req_type;
    uint16_t reserved;              /* flags: PROTO_ERROR_FRAME */
    char msg[PROTO_MAX_MSG + 1];    /* NUL-terminated, at most PROTO_MAX_MSG chars on the wire */
} proto_error_t;

/* Mesh kinds (MESH_CREATE.kind); the blob layout of each is in PROTOCOL.md. */
#define PROTO_MESH_KIND_TRIS     1u
#define PROTO_MESH_KIND_TEXTURE  2u   /* textures share the id space of meshes */

typedef struct proto_mesh_create {
    uint16_t mesh_id;
    uint8_t kind;
    uint8_t flags;
    uint32_t size;                  /* bytes of the whole blob */
    uint32_t crc;                   /* proto_crc32(0, blob, size) */
} proto_mesh_create_t;

typedef struct proto_mesh_write {
    uint16_t mesh_id;
    uint32_t offset;
    const uint8_t *data;            /* points into the payload */
    uint16_t len;
} proto_mesh_write_t;

/* MESH_STATUS reply states */
#define PROTO_MESH_NONE       0u    /* no such mesh */
#define PROTO_MESH_UPLOADING  1u    /* created, next_offset bytes received */
#define PROTO_MESH_READY      2u    /* committed; nothing uploading */
#define PROTO_MESH_READY_UPLOADING 3u /* committed, and a replacement is uploading */

typedef struct proto_mesh_status {
    uint16_t mesh_id;
    uint8_t state;
    uint8_t kind;
    uint32_t size;                  /* of the upload in progress, else of the committed mesh */
    uint32_t next_offset;           /* resume the upload here */
    uint32_t crc;                   /* declared CRC of the upload, else of the committed mesh */
    uint32_t committed_size;        /* 0 when nothing is committed */
} proto_mesh_status_t;

#define PROTO_OBJ_VISIBLE     (1u << 0)
#define PROTO_NO_TEXTURE      0xFFFFu

/* An object: a mesh drawn with a model matrix (SET_MATRIX) and this material. The fields map
 * one to one onto render.h's fxl_material_t and fxl_state_t. */
typedef struct proto_set_object {
    uint16_t object_id;
    uint16_t mesh_id;
    uint32_t flags;                 /* PROTO_OBJ_* */
    uint32_t color;                 /* 0x00RRGGBB base colour */
    uint32_t specular;              /* 0x00RRGGBB, 0 = none */
    uint8_t shininess;              /* 1..255 */
    uint8_t shade;                  /* fxl_shade_t */
    uint8_t cull;                   /* fxl_cull_t */
    uint8_t persp;                  /* fxl_persp_t */
    uint8_t depth_test, depth_write;/* 0 or 1 */
    uint16_t texture_id;            /* PROTO_NO_TEXTURE, or the id of a committed texture */
} proto_set_object_t;

typedef struct proto_set_matrix {
    uint16_t object_id;
    uint16_t reserved;
    int32_t m[16];                  /* q16, column-major */
} proto_set_matrix_t;

typedef struct proto_set_camera {
    int32_t view[16];               /* q16, column-major */
    int32_t proj[16];
} proto_set_camera_t;

#define PROTO_LIGHT_OFF          0u
#define PROTO_LIGHT_DIRECTIONAL  1u

typedef struct proto_set_light {
    uint8_t index;                  /* 0 .. max_lights-1 */
    uint8_t kind;                   /* PROTO_LIGHT_* */
    uint16_t reserved;
    int32_t dir[3];                 /* q16 world direction towards the light, unit length */
    uint32_t rgb;                   /* 0x00RRGGBB */
} proto_set_light_t;

/* SET_STATE keys; the payload is 1..N (key u16, reserved u16, value u32) triples, applied in
 * order. An unknown key fails the whole message before any of it is applied. */
#define PROTO_STATE_CLEAR_RGB     1u  /* 0x00RRGGBB */
#define PROTO_STATE_AMBIENT_RGB   2u  /* 0x00RRGGBB */
#define PROTO_STATE_FULL_REDRAW   3u  /* any value: the next frame redraws the whole panel */

typedef struct proto_state_kv {
    uint16_t key;
    uint32_t value;
} proto_state_kv_t;

/* Pixel formats of READBACK.format */
#define PROTO_PIX_NATIVE   0u         /* the panel's own format, packed as render.h defines it */
#define PROTO_PIX_RGB888   1u         /* 3 bytes per pixel, R G B */

typedef struct proto_readback {     /* request, and header of the reply (pixels follow) */
    uint16_t x, y, w, h;
    uint8_t format;                 /* PROTO_PIX_* */
    uint8_t reserved[3];
} proto_readback_t;

/* STATS reply: u16 count, u16 0, then count u32 in this order (new counters only ever appended).
 * Counters are totals since boot or RESET, free-running modulo 2^32; times are in
 * HELLO_INFO.clock_hz ticks and 64-bit: PROTO_STAT_T_*_HI are their high words (a u32 of
 * 72 MHz ticks wraps after 60 s). PROTOCOL.md "STATS" gives each counter's width. */
enum proto_stat {
    PROTO_STAT_FRAMES = 0,          /* DRAW_FRAMEs rendered */
    PROTO_STAT_OBJECTS_DRAWN,       /* the renderer's fxl_stats_t, summed over frames: */
    PROTO_STAT_OBJECTS_CULLED,      /*   bounding sphere outside the frustum */
    PROTO_STAT_VERTS_TRANSFORMED,
    PROTO_STAT_TRIS_IN,
    PROTO_STAT_CULL_BACKFACE,
    PROTO_STAT_CULL_ZERO_AREA,
    PROTO_STAT_CULL_FRUSTUM,
    PROTO_STAT_TRIS_CLIPPED,
    PROTO_STAT_TRIS_DROPPED,
    PROTO_STAT_TRIS_DRAWN,
    PROTO_STAT_PIXELS_WRITTEN,
    PROTO_STAT_BYTES_FLUSHED,
    PROTO_STAT_T_TRANSFORM,         /* ticks per stage (fxl_stats_t.time[]) */
    PROTO_STAT_T_SETUP,
    PROTO_STAT_T_RASTER,
    PROTO_STAT_T_FLUSH,
    PROTO_STAT_RX_BYTES,            /* link counters of the device loop: */
    PROTO_STAT_RX_FRAMES,           /*   frames that passed COBS + CRC */
    PROTO_STAT_RX_BAD_FRAMES,       /*   COBS/CRC failures */
    PROTO_STAT_RX_OVERSIZE,
    PROTO_STAT_RX_DUPLICATES,       /*   re-acknowledged, not applied */
    PROTO_STAT_RX_OUT_OF_ORDER,     /*   dropped, wait for the retransmit */
    PROTO_STAT_ERRORS_SENT,
    PROTO_STAT_TX_BYTES,
    PROTO_STAT_RX_OVERRUNS,         /*   bytes the link hal lost (hal_link_t.lost) */
    PROTO_STAT_PANEL_ERRORS,        /* flushes the panel driver counted as cut short by a bus
                                       error or timeout (fxl_app_panel_t.errors) */
    PROTO_STAT_T_TRANSFORM_HI,      /* high words of the stage times, in FXL_STAGE_* order */
    PROTO_STAT_T_SETUP_HI,
    PROTO_STAT_T_RASTER_HI,
    PROTO_STAT_T_FLUSH_HI,
    PROTO_STAT_COUNT
};

proto_err_t proto_decode_hello(const uint8_t *p, size_t n, proto_hello_t *out);
size_t proto_encode_hello(const proto_hello_t *m, uint8_t *out, size_t cap);
proto_err_t proto_decode_hello_info(const uint8_t *p, size_t n, proto_hello_info_t *out);
size_t proto_encode_hello_info(const proto_hello_info_t *m, uint8_t *out, size_t cap);
proto_err_t proto_decode_error(const uint8_t *p, size_t n, proto_error_t *out);
size_t proto_encode_error(const proto_error_t *m, uint8_t *out, size_t cap);
proto_err_t proto_decode_mesh_create(const uint8_t *p, size_t n, proto_mesh_create_t *out);
size_t proto_encode_mesh_create(const proto_mesh_create_t *m, uint8_t *out, size_t cap);
proto_err_t proto_decode_mesh_write(const uint8_t *p, size_t n, proto_mesh_write_t *out);
size_t proto_encode_mesh_write(const proto_mesh_write_t *m, uint8_t *out, size_t cap);
proto_err_t proto_decode_mesh_id(const uint8_t *p, size_t n, uint16_t *mesh_id);
size_t proto_encode_mesh_id(uint16_t mesh_id, uint8_t *out, size_t cap);
proto_err_t proto_decode_mesh_status(const uint8_t *p, size_t n, proto_mesh_status_t *out);
size_t proto_encode_mesh_status(const proto_mesh_status_t *m, uint8_t *out, size_t cap);
proto_err_t proto_decode_set_object(const uint8_t *p, size_t n, proto_set_object_t *out);
size_t proto_encode_set_object(const proto_set_object_t *m, uint8_t *out, size_t cap);
proto_err_t proto_decode_set_matrix(const uint8_t *p, size_t n, proto_set_matrix_t *out);
size_t proto_encode_set_matrix(const proto_set_matrix_t *m, uint8_t *out, size_t cap);
proto_err_t proto_decode_set_camera(const uint8_t *p, size_t n, proto_set_camera_t *out);
size_t proto_encode_set_camera(const proto_set_camera_t *m, uint8_t *out, size_t cap);
proto_err_t proto_decode_set_light(const uint8_t *p, size_t n, proto_set_light_t *out);
size_t proto_encode_set_light(const proto_set_light_t *m, uint8_t *out, size_t cap);
/* SET_STATE: i-th pair of a payload whose length proto_state_count() validated. */
proto_err_t proto_state_count(size_t n, size_t *count);
void proto_decode_state_kv(const uint8_t *p, size_t i, proto_state_kv_t *out);
size_t proto_encode_state_kv(const proto_state_kv_t *kv, size_t count, uint8_t *out, size_t cap);
proto_err_t proto_decode_u32(const uint8_t *p, size_t n, uint32_t *v);   /* DRAW_FRAME, RESET */
size_t proto_encode_u32(uint32_t v, uint8_t *out, size_t cap);
proto_err_t proto_decode_readback(const uint8_t *p, size_t n, proto_readback_t *out); /* exact */
size_t proto_encode_readback(const proto_readback_t *m, uint8_t *out, size_t cap);

/* Name of a message type ("MESH_WRITE"), or "?" for an unknown one; for logs and errors. */
const char *proto_type_name(uint8_t type);

#endif
