/* The device loop, scene side: the mesh store (uploads in chunks, atomic commit), objects,
 * camera, lights, state, DRAW_FRAME, READBACK and STATS. Every request is validated in full
 * before anything changes, so a rejected request leaves the scene as it was. The exceptions
 * (PROTOCOL.md, "Answers"): a MESH_COMMIT whose data fails its check discards the upload, and
 * a DRAW_FRAME draws what it can before it names what it left out. Reserved fields must be 0
 * and are refused otherwise (E_ARG), so that a later version can give them a meaning that
 * this one does not silently ignore. */
#include <string.h>

#include "fixel/app.h"
#include "app_int.h"

#define MESH_HEADER_BYTES 8u
#define MESH_HAS_COLORS   1u
#define MESH_HAS_NORMALS  2u
#define MESH_HAS_UVS      4u
#define TEX_HEADER_BYTES  12u

static proto_err_t fail(fxl_app_t *app, fxl_app_reply_t *reply, proto_err_t code, const char *a,
                        uint32_t n, const char *b)
{
    fxl__msg_t m;
    fxl__msg_init(&m);
    fxl__msg_str(&m, a);
    if (b) {
        fxl__msg_u32(&m, n);
        fxl__msg_str(&m, b);
    }
    memcpy(app->errmsg, m.buf, m.len + 1);
    reply->msg = app->errmsg;
    return code;
}

/* The renderer's stated ranges (render.h): positions and view-space coordinates below 16384.
 * The loop enforces them on what the host sends, so no request can drive the renderer out of
 * its range: matrices are affine with a 3x3 part below 256.0 and a translation below 16384.0
 * (projections: all 16 entries below 256.0 in magnitude, PROTOCOL.md "Ranges"), light
 * directions are at most unit length per component, and DRAW_FRAME checks each object's
 * bounding sphere in view space. */
#define LIM_LINEAR ((int32_t)1 << 24)   /* 256.0 */
#define LIM_RANGE  ((int32_t)1 << 30)   /* 16384.0 */

static int32_t iabs32(int32_t v) { return v < 0 ? (v == INT32_MIN ? INT32_MAX : -v) : v; }

/* v / 2^s rounded toward minus infinity (an arithmetic shift, as pipeline.c's fxl__asr64). */
static int64_t floor_shift(int64_t v, unsigned s)
{
    return v < 0 ? ~(int64_t)((uint64_t)~v >> s) : (int64_t)((uint64_t)v >> s);
}

static int affine_ok(const int32_t *m)
{
    int c, r;
    for (c = 0; c < 3; c++)
        for (r = 0; r < 3; r++)
            if (iabs32(m[c * 4 + r]) >= LIM_LINEAR)
                return 0;
    for (r = 0; r < 3; r++)
        if (iabs32(m[12 + r]) >= LIM_RANGE)
            return 0;
    return m[3] == 0 && m[7] == 0 && m[11] == 0 && m[15] == 65536;
}

static int proj_ok(const int32_t *m)
{
    int i;
    for (i = 0; i < 16; i++)
        if (iabs32(m[i]) >= LIM_LINEAR)
            return 0;
    return 1;
}

/* Is the object's bounding sphere, after model and view, inside |coordinate| < 16384? view *
 * model is the renderer's own product (q16_mat4_mul, each entry rounded once to nearest, as
 * pipeline.c forms it), so the limits hold for the matrix the vertices go through; an entry
 * that saturates is past the limits and refused. The centre goes through that matrix as a
 * vertex does (pipeline.c fxl__row: each product floored to Q30, the sum rounded to nearest),
 * and the radius is rounded up, with 12 Q32 units for those floors: a vertex v of the sphere
 * then lands within rad of the centre, |v| <= |c| + rad, so what passes is drawn in range
 * (truncating both let a vertex land up to 2 units past what was checked). The sphere in 64
 * bits: each entry is below 2^24 (linear) or 2^30 (translation) once checked, so no product
 * or sum overflows. */
static int object_in_range(const fxl_mesh_t *mesh, const q16_mat4_t *model, const q16_mat4_t *view)
{
    q16_mat4_t mv;
    int64_t c[3], rad;
    int r, k;
    q16_mat4_mul(&mv, view, model);
    for (k = 0; k < 4; k++)
        for (r = 0; r < 3; r++)
            if (iabs32(mv.m[k * 4 + r]) >= (k < 3 ? LIM_LINEAR : LIM_RANGE))
                return 0;
    rad = 0;
    for (r = 0; r < 3; r++) {
        int64_t row = 0, s;
        s = floor_shift((int64_t)mv.m[r] * mesh->bound_center.x, 2) +
            floor_shift((int64_t)mv.m[4 + r] * mesh->bound_center.y, 2) +
            floor_shift((int64_t)mv.m[8 + r] * mesh->bound_center.z, 2) + (int64_t)mv.m[12 + r] * 16384;
        c[r] = floor_shift(s + 8192, 14);
        for (k = 0; k < 3; k++)
            row += iabs32(mv.m[k * 4 + r]);
        if (row > rad)
            rad = row;
    }
    rad = (rad * mesh->bound_radius + 12 + 65535) / 65536;
    for (r = 0; r < 3; r++)
        if ((c[r] < 0 ? -c[r] : c[r]) + rad >= LIM_RANGE)
            return 0;
    return 1;
}

static void default_material(fxl_material_t *mat)
{
    memset(mat, 0, sizeof *mat);
    mat->color = FXL_RGB(255, 255, 255);
    mat->shininess = 16;
    mat->state.depth_test = 1;
    mat->state.depth_write = 1;
    mat->state.cull = FXL_CULL_BACK;
    mat->state.shade = FXL_SHADE_FLAT;
    mat->state.persp = FXL_PERSP_EXACT;
}

void fxl__scene_reset(fxl_app_t *app)
{
    uint16_t i;
    memset(app->meshes, 0, (size_t)app->cfg.max_meshes * sizeof *app->meshes);
    memset(app->objects, 0, (size_t)app->cfg.max_objects * sizeof *app->objects);
    q16_mat4_identity(&app->camera.view);
    q16_mat4_identity(&app->camera.proj);
    memset(app->lights, 0, sizeof app->lights);
    memset(app->light_on, 0, sizeof app->light_on);
    app->ambient = FXL_RGB(0, 0, 0);
    app->clear_color = FXL_RGB(0, 0, 0);
    memset(app->stats, 0, sizeof app->stats);
    app->scene_gen++;
    for (i = 0; i < app->cfg.max_objects; i++)
        default_material(&app->objects[i].material);
    fxl_renderer_invalidate(&app->renderer);
}

/* ------------------------------------------------------------------ mesh store */
/* Is [off, off+size) clear of every range in use? */
static int range_clear(const fxl_app_t *app, uint32_t off, uint32_t size)
{
    uint16_t i;
    for (i = 0; i < app->cfg.max_meshes; i++) {
        const fxl_app_mesh_t *m = &app->meshes[i];
        if (m->ready && off < m->off + m->size && m->off < off + size)
            return 0;
        if (m->uploading && off < m->up_off + m->up_size && m->up_off < off + size)
            return 0;
    }
    return 1;
}

/* Candidate starts: 0 and the 8-aligned end of every range in use. First fit, lowest address. */
static int alloc_range(const fxl_app_t *app, uint32_t size, uint32_t *off)
{
    uint32_t best = 0xFFFFFFFFu, cap = app->cfg.mesh_bytes;
    uint16_t i;
    int k;
    if (size <= cap && range_clear(app, 0, size))
        best = 0;
    for (i = 0; i < app->cfg.max_meshes && best != 0; i++) {
        const fxl_app_mesh_t *m = &app->meshes[i];
        for (k = 0; k < 2; k++) {
            uint32_t end;
            if (k == 0 && !m->ready)
                continue;
            if (k == 1 && !m->uploading)
                continue;
            end = k == 0 ? m->off + m->size : m->up_off + m->up_size;
            end = (end + 7u) & ~7u;
            if (end <= cap && size <= cap - end && end < best && range_clear(app, end, size))
                best = end;
        }
    }
    if (best == 0xFFFFFFFFu)
        return 0;
    *off = best;
    return 1;
}

uint32_t fxl__scene_largest_gap(const fxl_app_t *app)
{
    /* the largest size alloc_range would find, by halving search on 8-byte units */
    uint32_t lo = 0, hi = app->cfg.mesh_bytes / 8u, off;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo + 1u) / 2u;
        if (alloc_range(app, mid * 8u, &off))
            lo = mid;
        else
            hi = mid - 1u;
    }
    return lo * 8u;
}

/* Checks a kind-1 blob (layout in PROTOCOL.md) and builds the renderer's view of it. */
static proto_err_t parse_mesh(fxl_app_t *app, const uint8_t *blob, uint32_t size, fxl_mesh_t *mesh,
                              fxl_app_reply_t *reply)
{
    uint32_t vc, tc, flags, need, at, i;
    const uint16_t *idx;
    if (size < MESH_HEADER_BYTES)
        return fail(app, reply, PROTO_E_MESH, "mesh blob shorter than its header", 0, NULL);
    vc = proto_get16(blob);
    tc = proto_get16(blob + 2);
    flags = proto_get16(blob + 4);
    if (flags & ~(MESH_HAS_COLORS | MESH_HAS_NORMALS | MESH_HAS_UVS))
        return fail(app, reply, PROTO_E_MESH, "unknown mesh flags ", flags, "");
    if (proto_get16(blob + 6) != 0)   /* reserved (PROTOCOL.md "Reserved fields") */
        return fail(app, reply, PROTO_E_MESH, "mesh header: reserved u16 must be 0", 0, NULL);
    if (vc == 0 || tc == 0)
        return fail(app, reply, PROTO_E_MESH, "mesh without vertices or triangles", 0, NULL);
    if (vc > app->cfg.max_vertices)
        return fail(app, reply, PROTO_E_NO_MEMORY, "vertex count over the limit ",
                    app->cfg.max_vertices, "");
    need = MESH_HEADER_BYTES + 12u * vc + 6u * tc;
    if (flags & MESH_HAS_COLORS)
        need += 4u * vc;
    if (flags & MESH_HAS_NORMALS)
        need += 12u * vc;
    if (flags & MESH_HAS_UVS)
        need += 8u * vc;
    if (need != size)
        return fail(app, reply, PROTO_E_MESH, "mesh layout needs ", need, " bytes");
    memset(mesh, 0, sizeof *mesh);
    at = MESH_HEADER_BYTES;
    mesh->positions = (const q16_vec3_t *)(const void *)(blob + at);
    at += 12u * vc;
    if (flags & MESH_HAS_COLORS) {
        mesh->colors = (const fxl_color_t *)(const void *)(blob + at);
        at += 4u * vc;
    }
    if (flags & MESH_HAS_NORMALS) {
        mesh->normals = (const q16_vec3_t *)(const void *)(blob + at);
        at += 12u * vc;
    }
    if (flags & MESH_HAS_UVS) {
        mesh->uvs = (const fxl_uv_t *)(const void *)(blob + at);
        at += 8u * vc;
    }
    idx = (const uint16_t *)(const void *)(blob + at);
    for (i = 0; i < 3u * tc; i++)
        if (idx[i] >= vc)
            return fail(app, reply, PROTO_E_MESH, "vertex index out of range at index ", i, "");
    for (i = 0; i < vc; i++) {
        /* the renderer's stated range: |position| < 16384 */
        const q16_vec3_t *p = &mesh->positions[i];
        const int32_t lim = (int32_t)16384 << 16;
        if (p->x <= -lim || p->x >= lim || p->y <= -lim || p->y >= lim || p->z <= -lim || p->z >= lim)
            return fail(app, reply, PROTO_E_MESH, "position out of range at vertex ", i, "");
    }
    mesh->indices = idx;
    mesh->vertex_count = (uint16_t)vc;
    mesh->tri_count = (uint16_t)tc;
    fxl_mesh_compute_bounds(mesh);
    return PROTO_OK;
}

/* Checks a kind-2 blob (a texture, layout in PROTOCOL.md) and builds the renderer's view. */
static proto_err_t parse_texture(fxl_app_t *app, const uint8_t *blob, uint32_t size, fxl_texture_t *t,
                                 fxl_app_reply_t *reply)
{
    uint32_t w, h, fmt, pc, need;
    if (size < TEX_HEADER_BYTES)
        return fail(app, reply, PROTO_E_MESH, "texture blob shorter than its header", 0, NULL);
    w = proto_get16(blob);
    h = proto_get16(blob + 2);
    fmt = blob[4];
    pc = proto_get16(blob + 8);
    if (w == 0 || h == 0 || w > 1024 || h > 1024 || (w & (w - 1)) || (h & (h - 1)))
        return fail(app, reply, PROTO_E_MESH, "texture sides must be powers of two up to 1024", 0, NULL);
    if (fmt > FXL_TEX_GRAY8 || blob[5] > FXL_FILTER_BILINEAR || blob[6] > FXL_WRAP_CLAMP)
        return fail(app, reply, PROTO_E_MESH, "texture format, filter or wrap out of range", 0, NULL);
    if (blob[7] != 0 || proto_get16(blob + 10) != 0)   /* reserved (PROTOCOL.md "Reserved fields") */
        return fail(app, reply, PROTO_E_MESH, "texture header: reserved bytes must be 0", 0, NULL);
    if ((fmt == FXL_TEX_PAL8) != (pc > 0) || pc > 256)
        return fail(app, reply, PROTO_E_MESH, "palette of 1..256 entries for PAL8 only", 0, NULL);
    need = TEX_HEADER_BYTES + 4u * pc + w * h * (fmt == FXL_TEX_RGB565 ? 2u : 1u);
    if (need != size)
        return fail(app, reply, PROTO_E_MESH, "texture layout needs ", need, " bytes");
    memset(t, 0, sizeof *t);
    t->width = (uint16_t)w;
    t->height = (uint16_t)h;
    t->format = (uint8_t)fmt;
    t->filter = blob[5];
    t->wrap = blob[6];
    t->palette_count = (uint16_t)pc;
    t->palette = pc ? (const fxl_color_t *)(const void *)(blob + TEX_HEADER_BYTES) : NULL;
    t->texels = blob + TEX_HEADER_BYTES + 4u * pc;
    return PROTO_OK;
}

static proto_err_t mesh_id_ok(fxl_app_t *app, uint16_t id, fxl_app_reply_t *reply)
{
    if (id >= app->cfg.max_meshes)
        return fail(app, reply, PROTO_E_RANGE, "mesh id must be below ", app->cfg.max_meshes, "");
    return PROTO_OK;
}

static proto_err_t mesh_create(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    proto_mesh_create_t c;
    fxl_app_mesh_t *m;
    uint32_t off;
    uint8_t was_uploading;
    proto_err_t err;
    if (proto_decode_mesh_create(p, n, &c) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "MESH_CREATE payload must be 12 bytes", 0, NULL);
    if ((err = mesh_id_ok(app, c.mesh_id, reply)) != PROTO_OK)
        return err;
    if (c.kind != PROTO_MESH_KIND_TRIS && c.kind != PROTO_MESH_KIND_TEXTURE)
        return fail(app, reply, PROTO_E_ARG, "unknown mesh kind ", c.kind, "");
    if (c.flags != 0)
        return fail(app, reply, PROTO_E_ARG, "MESH_CREATE flags must be 0", 0, NULL);
    if (c.size < MESH_HEADER_BYTES)
        return fail(app, reply, PROTO_E_ARG, "mesh size below the header size", 0, NULL);
    /* refused here, not at COMMIT after the whole upload */
    if (c.kind == PROTO_MESH_KIND_TEXTURE && c.size < TEX_HEADER_BYTES)
        return fail(app, reply, PROTO_E_ARG, "texture size below the header size ",
                    TEX_HEADER_BYTES, "");
    if (c.size > app->cfg.mesh_bytes)
        return fail(app, reply, PROTO_E_NO_MEMORY, "mesh larger than the store of ",
                    app->cfg.mesh_bytes, " bytes");
    m = &app->meshes[c.mesh_id];
    if (m->uploading && m->up_size == c.size && m->up_crc == c.crc && m->up_kind == c.kind)
        return PROTO_OK; /* the same upload again: keep what arrived, resume from STATUS */
    /* a different upload replaces the open one: its range is free for the new one, and
     * back in use when the new one does not fit (a refused CREATE changes nothing) */
    was_uploading = m->uploading;
    m->uploading = 0;
    if (!alloc_range(app, c.size, &off)) {
        err = fail(app, reply, PROTO_E_NO_MEMORY, "mesh store full: largest block ",
                   fxl__scene_largest_gap(app), " bytes");
        m->uploading = was_uploading;
        return err;
    }
    m->uploading = 1;
    m->up_kind = c.kind;
    m->up_off = off;
    m->up_size = c.size;
    m->up_next = 0;
    m->up_crc = c.crc;
    return PROTO_OK;
}

static proto_err_t mesh_write(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    proto_mesh_write_t w;
    fxl_app_mesh_t *m;
    proto_err_t err;
    if (proto_decode_mesh_write(p, n, &w) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "MESH_WRITE needs 6 bytes and data", 0, NULL);
    if ((err = mesh_id_ok(app, w.mesh_id, reply)) != PROTO_OK)
        return err;
    m = &app->meshes[w.mesh_id];
    if (!m->uploading)
        return fail(app, reply, PROTO_E_STATE, "no upload open for this mesh: MESH_CREATE first", 0, NULL);
    if (w.offset != m->up_next)
        return fail(app, reply, PROTO_E_OFFSET, "write offset is not the next offset ", m->up_next, "");
    if (w.len > m->up_size - m->up_next)
        return fail(app, reply, PROTO_E_OFFSET, "write past the declared size ", m->up_size, "");
    memcpy(app->arena + m->up_off + w.offset, w.data, w.len);
    m->up_next += w.len;
    return PROTO_OK;
}

static proto_err_t mesh_status(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    proto_mesh_status_t st;
    uint16_t id;
    proto_err_t err;
    const fxl_app_mesh_t *m;
    if (proto_decode_mesh_id(p, n, &id) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "MESH_STATUS payload must be 2 bytes", 0, NULL);
    if ((err = mesh_id_ok(app, id, reply)) != PROTO_OK)
        return err;
    m = &app->meshes[id];
    memset(&st, 0, sizeof st);
    st.mesh_id = id;
    st.state = m->uploading ? (m->ready ? PROTO_MESH_READY_UPLOADING : PROTO_MESH_UPLOADING)
                            : (m->ready ? PROTO_MESH_READY : PROTO_MESH_NONE);
    st.kind = m->uploading ? m->up_kind : (m->ready ? m->kind : 0u);
    st.size = m->uploading ? m->up_size : (m->ready ? m->size : 0u);
    st.next_offset = m->uploading ? m->up_next : 0u;
    st.crc = m->uploading ? m->up_crc : (m->ready ? m->crc : 0u);
    st.committed_size = m->ready ? m->size : 0u;
    reply->len = proto_encode_mesh_status(&st, reply->payload, reply->cap);
    return PROTO_OK;
}

static proto_err_t mesh_commit(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    uint16_t id;
    proto_err_t err;
    fxl_app_mesh_t *m;
    fxl_mesh_t mesh;
    fxl_texture_t tex;
    uint32_t crc;
    if (proto_decode_mesh_id(p, n, &id) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "MESH_COMMIT payload must be 2 bytes", 0, NULL);
    if ((err = mesh_id_ok(app, id, reply)) != PROTO_OK)
        return err;
    m = &app->meshes[id];
    if (!m->uploading)
        return fail(app, reply, PROTO_E_STATE, "no upload open for this mesh", 0, NULL);
    if (m->up_next != m->up_size)
        return fail(app, reply, PROTO_E_STATE, "upload incomplete: next offset ", m->up_next, "");
    crc = proto_crc32(0, app->arena + m->up_off, m->up_size);
    if (crc != m->up_crc) {
        m->uploading = 0; /* the data is wrong: start again from MESH_CREATE */
        return fail(app, reply, PROTO_E_CRC, "CRC-32 of the mesh disagrees with MESH_CREATE", 0, NULL);
    }
    memset(&tex, 0, sizeof tex);
    memset(&mesh, 0, sizeof mesh);
    if (m->up_kind == PROTO_MESH_KIND_TEXTURE)
        err = parse_texture(app, app->arena + m->up_off, m->up_size, &tex, reply);
    else
        err = parse_mesh(app, app->arena + m->up_off, m->up_size, &mesh, reply);
    if (err != PROTO_OK) {
        m->uploading = 0;
        return err;
    }
    /* the swap: one assignment of the slot; the old range is released with it */
    m->off = m->up_off;
    m->size = m->up_size;
    m->crc = m->up_crc;
    m->kind = m->up_kind;
    m->mesh = mesh;
    m->texture = tex;
    m->ready = 1;
    m->uploading = 0;
    /* objects may use this slot: the renderer sees pointers, not the data behind them */
    fxl_renderer_invalidate(&app->renderer);
    return PROTO_OK;
}

static proto_err_t mesh_delete(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    uint16_t id;
    proto_err_t err;
    if (proto_decode_mesh_id(p, n, &id) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "MESH_DELETE payload must be 2 bytes", 0, NULL);
    if ((err = mesh_id_ok(app, id, reply)) != PROTO_OK)
        return err;
    if (!app->meshes[id].ready && !app->meshes[id].uploading)
        return fail(app, reply, PROTO_E_NO_MESH, "no mesh with id ", id, "");
    memset(&app->meshes[id], 0, sizeof app->meshes[id]);
    fxl_renderer_invalidate(&app->renderer);
    return PROTO_OK;
}

const fxl_mesh_t *fxl_app_mesh(const fxl_app_t *app, uint16_t mesh_id)
{
    if (mesh_id >= app->cfg.max_meshes || !app->meshes[mesh_id].ready ||
        app->meshes[mesh_id].kind != PROTO_MESH_KIND_TRIS)
        return NULL;
    return &app->meshes[mesh_id].mesh;
}

/* ------------------------------------------------------------------ objects, camera, lights */
static proto_err_t set_object(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    proto_set_object_t o;
    fxl_app_object_t *obj;
    proto_err_t err;
    if (proto_decode_set_object(p, n, &o) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "SET_OBJECT payload must be 24 bytes", 0, NULL);
    if (o.object_id >= app->cfg.max_objects)
        return fail(app, reply, PROTO_E_RANGE, "object id must be below ", app->cfg.max_objects, "");
    if ((err = mesh_id_ok(app, o.mesh_id, reply)) != PROTO_OK)
        return err;
    if (!app->meshes[o.mesh_id].ready || app->meshes[o.mesh_id].kind != PROTO_MESH_KIND_TRIS)
        return fail(app, reply, PROTO_E_NO_MESH, "no committed triangle mesh with id ", o.mesh_id, "");
    if (o.flags & ~(uint32_t)PROTO_OBJ_VISIBLE)
        return fail(app, reply, PROTO_E_ARG, "SET_OBJECT flags: bit 0 only", 0, NULL);
    if (o.shade > FXL_SHADE_LIT || o.cull > FXL_CULL_FRONT || o.persp > FXL_PERSP_AFFINE ||
        o.depth_test > 1 || o.depth_write > 1 || o.color > 0xFFFFFFu || o.specular > 0xFFFFFFu)
        return fail(app, reply, PROTO_E_ARG, "material field out of range", 0, NULL);
    if (o.texture_id != PROTO_NO_TEXTURE) {
#if FXL_TEXTURE
        if (o.texture_id >= app->cfg.max_meshes)
            return fail(app, reply, PROTO_E_RANGE, "texture id must be below ", app->cfg.max_meshes, "");
        if (!app->meshes[o.texture_id].ready || app->meshes[o.texture_id].kind != PROTO_MESH_KIND_TEXTURE)
            return fail(app, reply, PROTO_E_NO_MESH, "no committed texture with id ", o.texture_id, "");
#else
        return fail(app, reply, PROTO_E_ARG, "textures are compiled out (FXL_TEXTURE 0)", 0, NULL);
#endif
    }
    if ((o.depth_test || o.depth_write) && !app->depth)
        return fail(app, reply, PROTO_E_ARG, "this device has no depth buffer", 0, NULL);
    obj = &app->objects[o.object_id];
    if (!obj->used)
        q16_mat4_identity(&obj->model);
    obj->used = 1;
    obj->visible = (uint8_t)(o.flags & PROTO_OBJ_VISIBLE);
    obj->mesh_id = o.mesh_id;
    obj->texture_id = o.texture_id;
    default_material(&obj->material);
    obj->material.color = o.color;
    obj->material.specular = o.specular;
    obj->material.shininess = o.shininess ? o.shininess : 1u;
    obj->material.state.shade = o.shade;
    obj->material.state.cull = o.cull;
    obj->material.state.persp = o.persp;
    obj->material.state.depth_test = o.depth_test;
    obj->material.state.depth_write = o.depth_write;
    return PROTO_OK;
}

static proto_err_t set_matrix(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    proto_set_matrix_t m;
    if (proto_decode_set_matrix(p, n, &m) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "SET_MATRIX payload must be 68 bytes", 0, NULL);
    if (m.reserved != 0)
        return fail(app, reply, PROTO_E_ARG, "SET_MATRIX reserved u16 (bytes 2-3) must be 0", 0, NULL);
    if (m.object_id >= app->cfg.max_objects)
        return fail(app, reply, PROTO_E_RANGE, "object id must be below ", app->cfg.max_objects, "");
    if (!app->objects[m.object_id].used)
        return fail(app, reply, PROTO_E_NO_OBJECT, "unknown object id ", m.object_id, "");
    if (!affine_ok(m.m))
        return fail(app, reply, PROTO_E_ARG, "model matrix not affine or out of range", 0, NULL);
    memcpy(app->objects[m.object_id].model.m, m.m, sizeof m.m);
    return PROTO_OK;
}

static proto_err_t set_camera(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    proto_set_camera_t c;
    if (proto_decode_set_camera(p, n, &c) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "SET_CAMERA payload must be 128 bytes", 0, NULL);
    if (!affine_ok(c.view))
        return fail(app, reply, PROTO_E_ARG, "view matrix not affine or out of range", 0, NULL);
    if (!proj_ok(c.proj))
        return fail(app, reply, PROTO_E_ARG, "projection entry out of range (|x| < 256)", 0, NULL);
    memcpy(app->camera.view.m, c.view, sizeof c.view);
    memcpy(app->camera.proj.m, c.proj, sizeof c.proj);
    return PROTO_OK;
}

static proto_err_t set_light(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    proto_set_light_t l;
    if (proto_decode_set_light(p, n, &l) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "SET_LIGHT payload must be 20 bytes", 0, NULL);
    if (l.reserved != 0)
        return fail(app, reply, PROTO_E_ARG, "SET_LIGHT reserved u16 (bytes 2-3) must be 0", 0, NULL);
    if (l.index >= FXL_MAX_LIGHTS)
        return fail(app, reply, PROTO_E_RANGE, "light index must be below ", FXL_MAX_LIGHTS, "");
    if (l.kind > PROTO_LIGHT_DIRECTIONAL || l.rgb > 0xFFFFFFu || iabs32(l.dir[0]) > 65536 ||
        iabs32(l.dir[1]) > 65536 || iabs32(l.dir[2]) > 65536)
        return fail(app, reply, PROTO_E_ARG, "light kind, colour or direction out of range", 0, NULL);
    app->lights[l.index].dir.x = l.dir[0];
    app->lights[l.index].dir.y = l.dir[1];
    app->lights[l.index].dir.z = l.dir[2];
    app->lights[l.index].color = l.rgb;
    app->light_on[l.index] = l.kind == PROTO_LIGHT_DIRECTIONAL;
    return PROTO_OK;
}

static proto_err_t set_state(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    size_t count, i;
    proto_state_kv_t kv;
    if (proto_state_count(n, &count) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "SET_STATE payload must be 8-byte pairs", 0, NULL);
    for (i = 0; i < count; i++) { /* validate all before applying any */
        proto_decode_state_kv(p, i, &kv);
        if (proto_get16(p + i * PROTO_STATE_KV_BYTES + 2u) != 0)
            return fail(app, reply, PROTO_E_ARG, "SET_STATE reserved u16 must be 0 in pair ",
                        (uint32_t)i, "");
        if (kv.key < PROTO_STATE_CLEAR_RGB || kv.key > PROTO_STATE_FULL_REDRAW)
            return fail(app, reply, PROTO_E_ARG, "unknown state key ", kv.key, "");
        if (kv.key != PROTO_STATE_FULL_REDRAW && kv.value > 0xFFFFFFu)
            return fail(app, reply, PROTO_E_ARG, "colour out of range for key ", kv.key, "");
    }
    for (i = 0; i < count; i++) {
        proto_decode_state_kv(p, i, &kv);
        if (kv.key == PROTO_STATE_CLEAR_RGB)
            app->clear_color = kv.value;
        else if (kv.key == PROTO_STATE_AMBIENT_RGB)
            app->ambient = kv.value;
        else
            fxl_renderer_invalidate(&app->renderer);
    }
    return PROTO_OK;
}

/* ------------------------------------------------------------------ drawing */
int fxl__scene_drawn(const fxl_app_t *app, const fxl_app_object_t *o)
{
    if (!o->used || !o->visible || o->mesh_id >= app->cfg.max_meshes ||
        !app->meshes[o->mesh_id].ready || app->meshes[o->mesh_id].kind != PROTO_MESH_KIND_TRIS)
        return 0;
    return object_in_range(&app->meshes[o->mesh_id].mesh, &o->model, &app->camera.view) ? 1 : -1;
}

/* Returns the number of objects left out because they would leave the renderer's range. */
static uint16_t build_scene(fxl_app_t *app, fxl_scene_t *scene, fxl_light_t *lights)
{
    uint16_t i, count = 0, skipped = 0;
    uint8_t nl = 0, k;
    for (i = 0; i < app->cfg.max_objects; i++) {
        fxl_app_object_t *o = &app->objects[i];
        int st = fxl__scene_drawn(app, o);
        if (st <= 0) {
            skipped = (uint16_t)(skipped + (st < 0));
            continue;
        }
        /* a texture deleted or replaced by a mesh since SET_OBJECT: drawn untextured */
        o->material.texture = o->texture_id < app->cfg.max_meshes && app->meshes[o->texture_id].ready &&
                              app->meshes[o->texture_id].kind == PROTO_MESH_KIND_TEXTURE
                                  ? &app->meshes[o->texture_id].texture : NULL;
        app->draw_list[count].mesh = &app->meshes[o->mesh_id].mesh;
        app->draw_list[count].model = o->model;
        app->draw_list[count].material = &o->material;
        /* a skin covers the mesh its weights were loaded for: bound to another mesh, or
         * after its mesh was replaced by one with more vertices, the object is drawn rigid
         * (as fxl_app_anim_skin says) */
        app->draw_list[count].skin =
            o->skin && o->skin_mesh == o->mesh_id &&
            o->skin->vertex_count >= app->meshes[o->mesh_id].mesh.vertex_count ? o->skin : NULL;
        count++;
    }
    for (k = 0; k < FXL_MAX_LIGHTS; k++)
        if (app->light_on[k])
            lights[nl++] = app->lights[k];
    memset(scene, 0, sizeof *scene);
    scene->objects = app->draw_list;
    scene->object_count = count;
    scene->camera = app->camera;
    scene->lights = lights;
    scene->light_count = nl;
    scene->ambient = app->ambient;
    scene->clear_color = app->clear_color;
    return skipped;
}

/* add_stats indexes the stage times' low and high words by FXL_STAGE_* */
typedef char fxl__stat_times_in_stage_order[
    FXL_STAGE_TRANSFORM == 0 && PROTO_STAT_T_FLUSH - PROTO_STAT_T_TRANSFORM == FXL_STAGE_FLUSH &&
    PROTO_STAT_T_FLUSH_HI - PROTO_STAT_T_TRANSFORM_HI == FXL_STAGE_FLUSH &&
    FXL_STAGE_COUNT == 4 ? 1 : -1];

static void add_stats(fxl_app_t *app, const fxl_stats_t *s)
{
    uint32_t *t = app->stats;
    int k;
    t[PROTO_STAT_FRAMES]++;
    t[PROTO_STAT_OBJECTS_DRAWN] += s->objects_drawn;
    t[PROTO_STAT_OBJECTS_CULLED] += s->objects_culled;
    t[PROTO_STAT_VERTS_TRANSFORMED] += s->vertices_transformed;
    t[PROTO_STAT_TRIS_IN] += s->tris_in;
    t[PROTO_STAT_CULL_BACKFACE] += s->tris_culled_backface;
    t[PROTO_STAT_CULL_ZERO_AREA] += s->tris_culled_zero_area;
    t[PROTO_STAT_CULL_FRUSTUM] += s->tris_culled_frustum;
    t[PROTO_STAT_TRIS_CLIPPED] += s->tris_clipped;
    t[PROTO_STAT_TRIS_DROPPED] += s->tris_dropped;
    t[PROTO_STAT_TRIS_DRAWN] += s->tris_drawn;
    t[PROTO_STAT_PIXELS_WRITTEN] += s->pixels_written;
    t[PROTO_STAT_BYTES_FLUSHED] += s->bytes_flushed;
    /* stage times are 64-bit totals, low word + high word: in u32 72 MHz ticks wrap after 60 s */
    for (k = 0; k < FXL_STAGE_COUNT; k++) {
        uint32_t *lo = &t[PROTO_STAT_T_TRANSFORM + k];
        *lo += s->time[k];
        if (*lo < s->time[k])
            t[PROTO_STAT_T_TRANSFORM_HI + k]++;
    }
    /* The frame's flushes are over: take the ones the driver counted as failed. */
    if (app->cfg.panel.errors) {
        uint32_t e = *app->cfg.panel.errors;
        t[PROTO_STAT_PANEL_ERRORS] += e - app->panel_errors_seen;
        app->panel_errors_seen = e;
    }
}

/* Renders the scene; *skipped gets the number of objects left out of range. */
static int draw_scene(fxl_app_t *app, uint16_t *skipped)
{
    fxl_scene_t scene;
    fxl_light_t lights[FXL_MAX_LIGHTS];
    int rc;
    *skipped = build_scene(app, &scene, lights);
    rc = fxl_render_frame(&app->renderer, &scene);
    add_stats(app, &app->renderer.stats);
    return rc;
}

int fxl_app_draw(fxl_app_t *app)
{
    uint16_t skipped;
    int rc = draw_scene(app, &skipped);
    return rc == FXL_OK && skipped ? FXL_ERR_ARG : rc;
}

/* The answer to a frame drawn with status rc and `skipped` objects left out of range. Full
 * buffers win the code (E_NO_MEMORY) and the message then names the objects left out too. */
static proto_err_t render_status(fxl_app_t *app, int rc, uint16_t skipped, fxl_app_reply_t *reply)
{
    if (rc == FXL_OK && skipped == 0)
        return PROTO_OK;
    if (rc == FXL_OK)
        return fail(app, reply, PROTO_E_ARG, "frame drawn without objects outside the range 16384", 0, NULL);
    if ((rc == FXL_ERR_VERTS_FULL || rc == FXL_ERR_TRIS_FULL) && skipped)
        return fail(app, reply, PROTO_E_NO_MEMORY, "drawn without ", skipped,
                    skipped == 1 ? " object out of range, triangles: buffer full"
                                 : " objects out of range, triangles: buffer full");
    if (rc == FXL_ERR_VERTS_FULL || rc == FXL_ERR_TRIS_FULL)
        return fail(app, reply, PROTO_E_NO_MEMORY, "frame drawn without some triangles: ",
                    (uint32_t)-rc, " (buffer full)");
    return fail(app, reply, PROTO_E_STATE, "renderer error ", (uint32_t)-rc, "");
}

static proto_err_t draw_frame(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    uint32_t flags;
    uint16_t skipped;
    int rc;
    if (proto_decode_u32(p, n, &flags) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "DRAW_FRAME payload must be 4 bytes", 0, NULL);
    if (flags != 0)
        return fail(app, reply, PROTO_E_ARG, "DRAW_FRAME flags must be 0", 0, NULL);
    rc = draw_scene(app, &skipped);
    return render_status(app, rc, skipped, reply);
}

/* Bytes of a w x h rectangle in READBACK format `format` on a panel of format `panel`: RGB888
 * 3 a pixel; native: the rectangle packed as a w-wide buffer of the panel's format (render.h:
 * GRAY4 rows padded to a byte, MONO1 in pages of 8 rows). 0 for an unknown format. */
static uint32_t readback_bytes(uint8_t format, uint8_t panel, uint16_t w, uint16_t h)
{
    if (format == PROTO_PIX_RGB888)
        return 3u * w * h;
    if (format == PROTO_PIX_NATIVE)
        return fxl_band_bytes(w, h, (fxl_format_t)panel);
    return 0;
}

/* Copies the stored bits of band pixel (x, by) to pixel (ox, oy) of a buffer of width ow in the
 * same format; out starts zeroed (GRAY4 and MONO1 are OR-ed in). */
static void copy_native(const uint8_t *band, uint16_t width, fxl_format_t fmt, int x, int by,
                        uint8_t *out, uint16_t ow, int ox, int oy)
{
    uint32_t is = fxl_row_bytes(width, fmt), os = fxl_row_bytes(ow, fmt);
    unsigned v;
    switch (fmt) {
    case FXL_FMT_RGB565_LE: case FXL_FMT_RGB565_BE:
        memcpy(out + (uint32_t)oy * os + 2u * (uint32_t)ox, band + (uint32_t)by * is + 2u * (uint32_t)x, 2);
        break;
    case FXL_FMT_RGB888:
        memcpy(out + (uint32_t)oy * os + 3u * (uint32_t)ox, band + (uint32_t)by * is + 3u * (uint32_t)x, 3);
        break;
    case FXL_FMT_GRAY8:
        out[(uint32_t)oy * os + (uint32_t)ox] = band[(uint32_t)by * is + (uint32_t)x];
        break;
    case FXL_FMT_GRAY4:
        v = band[(uint32_t)by * is + (uint32_t)x / 2u];
        v = (x & 1) ? (v & 15u) : (v >> 4);
        out[(uint32_t)oy * os + (uint32_t)ox / 2u] |= (uint8_t)((ox & 1) ? v : v << 4);
        break;
    case FXL_FMT_MONO1:
        v = (band[(uint32_t)(by >> 3) * is + (uint32_t)x] >> (by & 7)) & 1u;
        out[(uint32_t)(oy >> 3) * os + (uint32_t)ox] |= (uint8_t)(v << (oy & 7));
        break;
    default:
        break;
    }
}

/* Flush callback of the READBACK renderer: copies the part of each band rectangle that falls in
 * the requested rectangle, as RGB888 or in the panel's own format (the bits as stored). Band
 * row 0 is panel row (y / band_rows) * band_rows. */
void fxl__readback_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    fxl_app_t *app = (fxl_app_t *)user;
    const proto_readback_t *rb = &app->rb;
    fxl_format_t fmt = (fxl_format_t)app->cfg.panel.format;
    int x0 = rect->x > rb->x ? rect->x : rb->x;
    int y0 = rect->y > rb->y ? rect->y : rb->y;
    int x1 = rect->x + rect->w < rb->x + rb->w ? rect->x + rect->w : rb->x + rb->w;
    int y1 = rect->y + rect->h < rb->y + rb->h ? rect->y + rect->h : rb->y + rb->h;
    int band_y0 = (rect->y / app->cfg.panel.band_rows) * app->cfg.panel.band_rows;
    int x, y;
    (void)pixels;
    (void)stride;
    for (y = y0; y < y1; y++)
        for (x = x0; x < x1; x++) {
            if (rb->format == PROTO_PIX_NATIVE) {
                copy_native(app->band, app->cfg.panel.width, fmt, x, y - band_y0, app->rb_out, rb->w,
                            x - rb->x, y - rb->y);
            } else {
                fxl_color_t c = fxl_get_pixel(app->band, app->cfg.panel.width, fmt, x, y - band_y0);
                uint8_t *o = app->rb_out + 3u * ((size_t)(y - rb->y) * rb->w + (size_t)(x - rb->x));
                o[0] = FXL_RED(c);
                o[1] = FXL_GREEN(c);
                o[2] = FXL_BLUE(c);
            }
        }
}

static proto_err_t readback(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    proto_readback_t rb;
    fxl_scene_t scene;
    fxl_light_t lights[FXL_MAX_LIGHTS];
    uint32_t bytes;
    int rc;
    if (proto_decode_readback(p, n, &rb) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "READBACK payload must be 12 bytes", 0, NULL);
    if (rb.reserved[0] | rb.reserved[1] | rb.reserved[2])
        return fail(app, reply, PROTO_E_ARG, "READBACK reserved bytes 9-11 must be 0", 0, NULL);
    if (rb.w == 0 || rb.h == 0 || rb.x >= app->cfg.panel.width || rb.y >= app->cfg.panel.height ||
        rb.w > app->cfg.panel.width - rb.x || rb.h > app->cfg.panel.height - rb.y)
        return fail(app, reply, PROTO_E_RANGE, "rectangle outside the panel", 0, NULL);
    if (rb.format != PROTO_PIX_RGB888 && rb.format != PROTO_PIX_NATIVE)
        return fail(app, reply, PROTO_E_ARG, "READBACK format must be 0 (native) or 1 (RGB888)", 0, NULL);
    bytes = readback_bytes(rb.format, app->cfg.panel.format, rb.w, rb.h);
    if (bytes > app->max_payload - PROTO_READBACK_BYTES)
        return fail(app, reply, PROTO_E_TOO_LARGE, "rectangle over the payload: max bytes ",
                    app->max_payload - PROTO_READBACK_BYTES, "");
    app->rb = rb;
    app->rb_out = reply->payload + PROTO_READBACK_BYTES;
    memset(app->rb_out, 0, bytes);
    build_scene(app, &scene, lights);
    fxl_renderer_invalidate(&app->rb_renderer);
    rc = fxl_render_frame(&app->rb_renderer, &scene);
    if (rc != FXL_OK && rc != FXL_ERR_VERTS_FULL && rc != FXL_ERR_TRIS_FULL)
        return render_status(app, rc, 0, reply);
    proto_encode_readback(&rb, reply->payload, reply->cap);
    reply->len = PROTO_READBACK_BYTES + bytes;
    return PROTO_OK;
}

static proto_err_t stats(fxl_app_t *app, size_t n, fxl_app_reply_t *reply)
{
    uint32_t i;
    if (n != 0)
        return fail(app, reply, PROTO_E_LENGTH, "STATS has no payload", 0, NULL);
    proto_put16(reply->payload, PROTO_STAT_COUNT);
    proto_put16(reply->payload + 2, 0);
    for (i = 0; i < PROTO_STAT_COUNT; i++)
        proto_put32(reply->payload + 4 + 4 * i, app->stats[i]);
    reply->len = 4u + 4u * PROTO_STAT_COUNT;
    return PROTO_OK;
}

static proto_err_t reset(fxl_app_t *app, const uint8_t *p, size_t n, fxl_app_reply_t *reply)
{
    uint32_t what;
    if (proto_decode_u32(p, n, &what) != PROTO_OK)
        return fail(app, reply, PROTO_E_LENGTH, "RESET payload must be 4 bytes", 0, NULL);
    if (what != 0)
        return fail(app, reply, PROTO_E_ARG, "RESET argument must be 0", 0, NULL);
    fxl__scene_reset(app);
    return PROTO_OK;
}

proto_err_t fxl__scene_handle(fxl_app_t *app, const proto_header_t *h, const uint8_t *payload,
                              fxl_app_reply_t *reply)
{
    size_t n = h->length;
    switch (h->type) {
    case PROTO_MESH_CREATE: return mesh_create(app, payload, n, reply);
    case PROTO_MESH_WRITE: return mesh_write(app, payload, n, reply);
    case PROTO_MESH_STATUS: return mesh_status(app, payload, n, reply);
    case PROTO_MESH_COMMIT: return mesh_commit(app, payload, n, reply);
    case PROTO_MESH_DELETE: return mesh_delete(app, payload, n, reply);
    case PROTO_SET_OBJECT: return set_object(app, payload, n, reply);
    case PROTO_SET_MATRIX: return set_matrix(app, payload, n, reply);
    case PROTO_SET_CAMERA: return set_camera(app, payload, n, reply);
    case PROTO_SET_LIGHT: return set_light(app, payload, n, reply);
    case PROTO_SET_STATE: return set_state(app, payload, n, reply);
    case PROTO_DRAW_FRAME: return draw_frame(app, payload, n, reply);
    case PROTO_READBACK: return readback(app, payload, n, reply);
    case PROTO_STATS: return stats(app, n, reply);
    case PROTO_RESET: return reset(app, payload, n, reply);
    default: return fail(app, reply, PROTO_E_TYPE, "unknown scene message type ", h->type, "");
    }
}
