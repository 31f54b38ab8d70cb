/* Message payload codec: plain structs <-> little-endian payload bytes (layouts in PROTOCOL.md).
 * Decoders check lengths exactly; encoders return 0 when the buffer is too small. */
#include <string.h>

#include "fixel/proto.h"

#define NEED(n_, want_) do { if ((n_) != (want_)) return PROTO_E_LENGTH; } while (0)
#define ROOM(cap_, want_) do { if ((cap_) < (want_)) return 0; } while (0)

static void get_q16s(const uint8_t *p, int32_t *v, size_t count)
{
    size_t i;
    for (i = 0; i < count; i++)
        v[i] = (int32_t)proto_get32(p + 4 * i);
}

static void put_q16s(uint8_t *p, const int32_t *v, size_t count)
{
    size_t i;
    for (i = 0; i < count; i++)
        proto_put32(p + 4 * i, (uint32_t)v[i]);
}

proto_err_t proto_decode_hello(const uint8_t *p, size_t n, proto_hello_t *out)
{
    NEED(n, PROTO_HELLO_BYTES);
    out->host_features = proto_get32(p);
    out->max_payload = proto_get16(p + 4);
    out->reserved = proto_get16(p + 6);
    return PROTO_OK;
}

size_t proto_encode_hello(const proto_hello_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_HELLO_BYTES);
    proto_put32(out, m->host_features);
    proto_put16(out + 4, m->max_payload);
    proto_put16(out + 6, m->reserved);
    return PROTO_HELLO_BYTES;
}

proto_err_t proto_decode_hello_info(const uint8_t *p, size_t n, proto_hello_info_t *out)
{
    NEED(n, PROTO_HELLO_INFO_BYTES);
    out->proto_version = p[0];
    out->pixel_format = p[1];
    out->max_payload = proto_get16(p + 2);
    out->rx_window = proto_get32(p + 4);
    out->width = proto_get16(p + 8);
    out->height = proto_get16(p + 10);
    out->mesh_memory = proto_get32(p + 12);
    out->features = proto_get32(p + 16);
    out->fw_version = proto_get32(p + 20);
    out->max_meshes = proto_get16(p + 24);
    out->max_objects = proto_get16(p + 26);
    out->max_vertices = proto_get16(p + 28);
    out->band_rows = proto_get16(p + 30);
    out->clock_hz = proto_get32(p + 32);
    out->session = proto_get16(p + 36);
    out->max_lights = proto_get16(p + 38);
    out->mesh_free = proto_get32(p + 40);
    return PROTO_OK;
}

size_t proto_encode_hello_info(const proto_hello_info_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_HELLO_INFO_BYTES);
    out[0] = m->proto_version;
    out[1] = m->pixel_format;
    proto_put16(out + 2, m->max_payload);
    proto_put32(out + 4, m->rx_window);
    proto_put16(out + 8, m->width);
    proto_put16(out + 10, m->height);
    proto_put32(out + 12, m->mesh_memory);
    proto_put32(out + 16, m->features);
    proto_put32(out + 20, m->fw_version);
    proto_put16(out + 24, m->max_meshes);
    proto_put16(out + 26, m->max_objects);
    proto_put16(out + 28, m->max_vertices);
    proto_put16(out + 30, m->band_rows);
    proto_put32(out + 32, m->clock_hz);
    proto_put16(out + 36, m->session);
    proto_put16(out + 38, m->max_lights);
    proto_put32(out + 40, m->mesh_free);
    return PROTO_HELLO_INFO_BYTES;
}

proto_err_t proto_decode_error(const uint8_t *p, size_t n, proto_error_t *out)
{
    size_t len;
    if (n < PROTO_ERROR_MIN_BYTES || n > PROTO_ERROR_MIN_BYTES + PROTO_MAX_MSG)
        return PROTO_E_LENGTH;
    out->code = p[0];
    out->req_type = p[1];
    out->reserved = proto_get16(p + 2);
    len = n - PROTO_ERROR_MIN_BYTES;
    memcpy(out->msg, p + PROTO_ERROR_MIN_BYTES, len);
    out->msg[len] = 0;
    return PROTO_OK;
}

size_t proto_encode_error(const proto_error_t *m, uint8_t *out, size_t cap)
{
    size_t len = 0;
    while (len < PROTO_MAX_MSG && m->msg[len])
        len++;
    ROOM(cap, PROTO_ERROR_MIN_BYTES + len);
    out[0] = m->code;
    out[1] = m->req_type;
    proto_put16(out + 2, m->reserved);
    memcpy(out + PROTO_ERROR_MIN_BYTES, m->msg, len);
    return PROTO_ERROR_MIN_BYTES + len;
}

proto_err_t proto_decode_mesh_create(const uint8_t *p, size_t n, proto_mesh_create_t *out)
{
    NEED(n, PROTO_MESH_CREATE_BYTES);
    out->mesh_id = proto_get16(p);
    out->kind = p[2];
    out->flags = p[3];
    out->size = proto_get32(p + 4);
    out->crc = proto_get32(p + 8);
    return PROTO_OK;
}

size_t proto_encode_mesh_create(const proto_mesh_create_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_MESH_CREATE_BYTES);
    proto_put16(out, m->mesh_id);
    out[2] = m->kind;
    out[3] = m->flags;
    proto_put32(out + 4, m->size);
    proto_put32(out + 8, m->crc);
    return PROTO_MESH_CREATE_BYTES;
}

proto_err_t proto_decode_mesh_write(const uint8_t *p, size_t n, proto_mesh_write_t *out)
{
    if (n <= PROTO_MESH_WRITE_MIN || n - PROTO_MESH_WRITE_MIN > PROTO_MAX_PAYLOAD)
        return PROTO_E_LENGTH;
    out->mesh_id = proto_get16(p);
    out->offset = proto_get32(p + 2);
    out->data = p + PROTO_MESH_WRITE_MIN;
    out->len = (uint16_t)(n - PROTO_MESH_WRITE_MIN);
    return PROTO_OK;
}

size_t proto_encode_mesh_write(const proto_mesh_write_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_MESH_WRITE_MIN + (size_t)m->len);
    proto_put16(out, m->mesh_id);
    proto_put32(out + 2, m->offset);
    if (m->len)
        memcpy(out + PROTO_MESH_WRITE_MIN, m->data, m->len);
    return PROTO_MESH_WRITE_MIN + (size_t)m->len;
}

proto_err_t proto_decode_mesh_id(const uint8_t *p, size_t n, uint16_t *mesh_id)
{
    NEED(n, PROTO_MESH_ID_BYTES);
    *mesh_id = proto_get16(p);
    return PROTO_OK;
}

size_t proto_encode_mesh_id(uint16_t mesh_id, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_MESH_ID_BYTES);
    proto_put16(out, mesh_id);
    return PROTO_MESH_ID_BYTES;
}

proto_err_t proto_decode_mesh_status(const uint8_t *p, size_t n, proto_mesh_status_t *out)
{
    NEED(n, PROTO_MESH_STATUS_BYTES);
    out->mesh_id = proto_get16(p);
    out->state = p[2];
    out->kind = p[3];
    out->size = proto_get32(p + 4);
    out->next_offset = proto_get32(p + 8);
    out->crc = proto_get32(p + 12);
    out->committed_size = proto_get32(p + 16);
    return PROTO_OK;
}

size_t proto_encode_mesh_status(const proto_mesh_status_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_MESH_STATUS_BYTES);
    proto_put16(out, m->mesh_id);
    out[2] = m->state;
    out[3] = m->kind;
    proto_put32(out + 4, m->size);
    proto_put32(out + 8, m->next_offset);
    proto_put32(out + 12, m->crc);
    proto_put32(out + 16, m->committed_size);
    return PROTO_MESH_STATUS_BYTES;
}

proto_err_t proto_decode_set_object(const uint8_t *p, size_t n, proto_set_object_t *out)
{
    NEED(n, PROTO_SET_OBJECT_BYTES);
    out->object_id = proto_get16(p);
    out->mesh_id = proto_get16(p + 2);
    out->flags = proto_get32(p + 4);
    out->color = proto_get32(p + 8);
    out->specular = proto_get32(p + 12);
    out->shininess = p[16];
    out->shade = p[17];
    out->cull = p[18];
    out->persp = p[19];
    out->depth_test = p[20];
    out->depth_write = p[21];
    out->texture_id = proto_get16(p + 22);
    return PROTO_OK;
}

size_t proto_encode_set_object(const proto_set_object_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_SET_OBJECT_BYTES);
    proto_put16(out, m->object_id);
    proto_put16(out + 2, m->mesh_id);
    proto_put32(out + 4, m->flags);
    proto_put32(out + 8, m->color);
    proto_put32(out + 12, m->specular);
    out[16] = m->shininess;
    out[17] = m->shade;
    out[18] = m->cull;
    out[19] = m->persp;
    out[20] = m->depth_test;
    out[21] = m->depth_write;
    proto_put16(out + 22, m->texture_id);
    return PROTO_SET_OBJECT_BYTES;
}

proto_err_t proto_decode_set_matrix(const uint8_t *p, size_t n, proto_set_matrix_t *out)
{
    NEED(n, PROTO_SET_MATRIX_BYTES);
    out->object_id = proto_get16(p);
    out->reserved = proto_get16(p + 2);
    get_q16s(p + 4, out->m, 16);
    return PROTO_OK;
}

size_t proto_encode_set_matrix(const proto_set_matrix_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_SET_MATRIX_BYTES);
    proto_put16(out, m->object_id);
    proto_put16(out + 2, m->reserved);
    put_q16s(out + 4, m->m, 16);
    return PROTO_SET_MATRIX_BYTES;
}

proto_err_t proto_decode_set_camera(const uint8_t *p, size_t n, proto_set_camera_t *out)
{
    NEED(n, PROTO_SET_CAMERA_BYTES);
    get_q16s(p, out->view, 16);
    get_q16s(p + 64, out->proj, 16);
    return PROTO_OK;
}

size_t proto_encode_set_camera(const proto_set_camera_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_SET_CAMERA_BYTES);
    put_q16s(out, m->view, 16);
    put_q16s(out + 64, m->proj, 16);
    return PROTO_SET_CAMERA_BYTES;
}

proto_err_t proto_decode_set_light(const uint8_t *p, size_t n, proto_set_light_t *out)
{
    NEED(n, PROTO_SET_LIGHT_BYTES);
    out->index = p[0];
    out->kind = p[1];
    out->reserved = proto_get16(p + 2);
    get_q16s(p + 4, out->dir, 3);
    out->rgb = proto_get32(p + 16);
    return PROTO_OK;
}

size_t proto_encode_set_light(const proto_set_light_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_SET_LIGHT_BYTES);
    out[0] = m->index;
    out[1] = m->kind;
    proto_put16(out + 2, m->reserved);
    put_q16s(out + 4, m->dir, 3);
    proto_put32(out + 16, m->rgb);
    return PROTO_SET_LIGHT_BYTES;
}

proto_err_t proto_state_count(size_t n, size_t *count)
{
    if (n == 0 || n % PROTO_STATE_KV_BYTES != 0)
        return PROTO_E_LENGTH;
    *count = n / PROTO_STATE_KV_BYTES;
    return PROTO_OK;
}

void proto_decode_state_kv(const uint8_t *p, size_t i, proto_state_kv_t *out)
{
    const uint8_t *q = p + i * PROTO_STATE_KV_BYTES;
    out->key = proto_get16(q);
    out->value = proto_get32(q + 4);
}

size_t proto_encode_state_kv(const proto_state_kv_t *kv, size_t count, uint8_t *out, size_t cap)
{
    size_t i;
    if (count == 0 || cap / PROTO_STATE_KV_BYTES < count)
        return 0;
    for (i = 0; i < count; i++) {
        uint8_t *q = out + i * PROTO_STATE_KV_BYTES;
        proto_put16(q, kv[i].key);
        proto_put16(q + 2, 0);
        proto_put32(q + 4, kv[i].value);
    }
    return count * PROTO_STATE_KV_BYTES;
}

proto_err_t proto_decode_u32(const uint8_t *p, size_t n, uint32_t *v)
{
    NEED(n, 4u);
    *v = proto_get32(p);
    return PROTO_OK;
}

size_t proto_encode_u32(uint32_t v, uint8_t *out, size_t cap)
{
    ROOM(cap, 4u);
    proto_put32(out, v);
    return 4u;
}

proto_err_t proto_decode_readback(const uint8_t *p, size_t n, proto_readback_t *out)
{
    NEED(n, PROTO_READBACK_BYTES);
    out->x = proto_get16(p);
    out->y = proto_get16(p + 2);
    out->w = proto_get16(p + 4);
    out->h = proto_get16(p + 6);
    out->format = p[8];
    out->reserved[0] = p[9];
    out->reserved[1] = p[10];
    out->reserved[2] = p[11];
    return PROTO_OK;
}

size_t proto_encode_readback(const proto_readback_t *m, uint8_t *out, size_t cap)
{
    ROOM(cap, PROTO_READBACK_BYTES);
    proto_put16(out, m->x);
    proto_put16(out + 2, m->y);
    proto_put16(out + 4, m->w);
    proto_put16(out + 6, m->h);
    out[8] = m->format;
    out[9] = m->reserved[0];
    out[10] = m->reserved[1];
    out[11] = m->reserved[2];
    return PROTO_READBACK_BYTES;
}

const char *proto_type_name(uint8_t type)
{
    switch (type) {
    case PROTO_HELLO: return "HELLO";
    case PROTO_ACK: return "ACK";
    case PROTO_ERROR: return "ERROR";
    case PROTO_NOP: return "NOP";
    case PROTO_LAST_ERROR: return "LAST_ERROR";
    case PROTO_HELLO_INFO: return "HELLO_INFO";
    case PROTO_MESH_CREATE: return "MESH_CREATE";
    case PROTO_MESH_WRITE: return "MESH_WRITE";
    case PROTO_MESH_STATUS: return "MESH_STATUS";
    case PROTO_MESH_STATUS | PROTO_REPLY: return "MESH_STATUS_REPLY";
    case PROTO_MESH_COMMIT: return "MESH_COMMIT";
    case PROTO_MESH_DELETE: return "MESH_DELETE";
    case PROTO_SET_OBJECT: return "SET_OBJECT";
    case PROTO_SET_MATRIX: return "SET_MATRIX";
    case PROTO_SET_CAMERA: return "SET_CAMERA";
    case PROTO_SET_LIGHT: return "SET_LIGHT";
    case PROTO_SET_STATE: return "SET_STATE";
    case PROTO_DRAW_FRAME: return "DRAW_FRAME";
    case PROTO_READBACK: return "READBACK";
    case PROTO_READBACK | PROTO_REPLY: return "READBACK_REPLY";
    case PROTO_STATS: return "STATS";
    case PROTO_STATS | PROTO_REPLY: return "STATS_REPLY";
    case PROTO_RESET: return "RESET";
    default: return "?";
    }
}
