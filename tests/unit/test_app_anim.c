/* The animation and picking messages (0x50-0x54, fixel/app_anim.h) through the device loop
 * against a fake link: skeleton, bind, weight and bone messages with their checks (a cycle, a
 * parent or bone index out of range, weights not summing to one: ERROR replies that name the
 * problem, and nothing changes), a skinned arm bent by SET_BONES drawn where the bones put it,
 * and PICK answering with the object under a pixel before and after the bend. */
#include <string.h>

#include "fxt.h"
#include "fixel/app_anim.h"

/* ------------------------------------------------------------------ fake link */
/* fake link and wire helpers */
#include "app_wire.h"

#define W 64
#define H 48
static uint8_t mem[4u << 20];
static fxl_app_anim_t anim;
static uint32_t frame_fb[W * H];
static int flushes;
static uint16_t max_objects = 4;   /* for the next setup() */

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

static void setup(uint16_t band_rows)
{
    fxl_app_config_t cfg;
    fxl_app_config_defaults(&cfg);
    cfg.link.read = fake_read;
    cfg.link.write = fake_write;
    cfg.link.lost = fake_lost_fn;
    cfg.link.rx_capacity = 2048;
    cfg.panel.width = W;
    cfg.panel.height = H;
    cfg.panel.format = FXL_FMT_RGB565_LE;
    cfg.panel.band_rows = band_rows;
    cfg.panel.flush = fb_flush;
    cfg.max_payload = 512;
    cfg.mesh_bytes = 16384;
    cfg.max_meshes = 4;
    cfg.max_objects = max_objects;
    cfg.vert_cap = cfg.tri_cap = max_objects > 4 ? 8192 : 256;
    cfg.session_seed = 77;
    FXT_CHECK(fxl_app_mem_bytes(&cfg) <= sizeof mem);
    FXT_CHECK_EQ_I(fxl_app_init(&app, &cfg, mem, sizeof mem), FXL_OK);
    FXT_CHECK_EQ_I(fxl_app_anim_attach(&anim, &app), FXL_OK);
    out_len = 0;
    seq = 0;
}


/* ------------------------------------------------------------------ scene helpers */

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
    o.shade = FXL_SHADE_FLAT;
    o.cull = FXL_CULL_NONE;
    o.texture_id = PROTO_NO_TEXTURE;
    proto_encode_set_object(&o, p, sizeof p);
    return xfer(PROTO_SET_OBJECT, p, sizeof p);
}


static frame_t *draw(void)
{
    uint8_t p[4] = {0, 0, 0, 0};
    return xfer(PROTO_DRAW_FRAME, p, 4);
}


/* ------------------------------------------------------------------ the arm */
/* A strip along x from -1.5 to 1.5, 0.3 high, in 12 segments: bone 0 holds x < 0, bone 1
 * x > 0, blended over the middle segment. Seen by an orthographic camera, 16 px per unit,
 * (0, 0) at the centre of the 64 x 48 panel. */
#define SEGS 12
#define NV ((SEGS + 1) * 2)
#define NT (SEGS * 2)

static size_t arm_blob(uint8_t *b, int extra)
{
    size_t at = 8;
    int i;
    proto_put16(b, (uint16_t)(NV + extra));
    proto_put16(b + 2, NT);
    proto_put16(b + 4, 0);
    proto_put16(b + 6, 0);
    for (i = 0; i <= SEGS; i++) {
        int32_t x = -98304 + i * 16384;   /* -1.5 + i * 0.25 */
        proto_put32(b + at, (uint32_t)x); proto_put32(b + at + 4, (uint32_t)-9830); proto_put32(b + at + 8, 0);
        proto_put32(b + at + 12, (uint32_t)x); proto_put32(b + at + 16, 9830); proto_put32(b + at + 20, 0);
        at += 24;
    }
    for (i = 0; i < extra; i++) {   /* vertices no triangle uses, at the origin */
        memset(b + at, 0, 12);
        at += 12;
    }
    for (i = 0; i < SEGS; i++) {
        int a = 2 * i;
        proto_put16(b + at, (uint16_t)a); proto_put16(b + at + 2, (uint16_t)(a + 2)); proto_put16(b + at + 4, (uint16_t)(a + 3));
        proto_put16(b + at + 6, (uint16_t)a); proto_put16(b + at + 8, (uint16_t)(a + 3)); proto_put16(b + at + 10, (uint16_t)(a + 1));
        at += 12;
    }
    return at;
}

static frame_t *set_camera_ortho(void)
{
    uint8_t p[PROTO_SET_CAMERA_BYTES];
    proto_set_camera_t c;
    q16_mat4_t v, pr;
    q16_mat4_translate(&v, 0, 0, -Q16(5));
    q16_mat4_ortho(&pr, -Q16(2), Q16(2), -Q16(1.5), Q16(1.5), Q16(1), Q16(10));
    memcpy(c.view, v.m, sizeof c.view);
    memcpy(c.proj, pr.m, sizeof c.proj);
    proto_encode_set_camera(&c, p, sizeof p);
    return xfer(PROTO_SET_CAMERA, p, sizeof p);
}

static frame_t *skeleton(uint16_t obj, int n, const int8_t *parents)
{
    uint8_t p[4 + 64];
    proto_put16(p, obj);
    p[2] = (uint8_t)n;
    p[3] = 0;
    memcpy(p + 4, parents, (size_t)n);
    return xfer(PROTO_SET_SKELETON, p, 4u + (size_t)n);
}

/* Weights of vertex v: bone 0 left of the middle, bone 1 right, half and half at x = 0. */
static void arm_weights(int v, uint8_t bone[4], uint8_t w[4])
{
    int seg = v / 2;
    memset(bone, 0, 4);
    memset(w, 0, 4);
    bone[1] = 1;
    if (seg < SEGS / 2) w[0] = 255;
    else if (seg > SEGS / 2) w[1] = 255;
    else { w[0] = 128; w[1] = 127; }
}

static frame_t *weights_msg(uint16_t obj, uint16_t first, uint16_t count, int bad_vertex, int bad_kind)
{
    static uint8_t p[8 + 8 * NV];
    int i;
    proto_put16(p, obj);
    p[2] = 0;
    p[3] = 0;
    proto_put16(p + 4, first);
    proto_put16(p + 6, count);
    for (i = 0; i < count; i++) {
        uint8_t *q = p + 8 + 8 * i;
        arm_weights(first + i, q, q + 4);
        if (first + i == bad_vertex) {
            if (bad_kind == 0) q[4] = (uint8_t)(q[4] ? q[4] - 20 : 0), q[5] = (uint8_t)(q[5] ? q[5] - 20 : 0);
            else { q[2] = 9; q[6] = 10; q[4] = (uint8_t)(q[4] ? q[4] - 10 : 0); q[5] = (uint8_t)(q[5] ? q[5] - 10 : 0); }
        }
    }
    return xfer(PROTO_SET_WEIGHTS, p, 8u + 8u * count);
}

static frame_t *bones_msg(int angle_deg)
{
    /* bone 0 at the origin, bone 1 at the joint (x = 0) rotated about z */
    uint8_t p[8 + 2 * 28];
    q16_quat_t q = q16_quat_from_axis_angle(q16_vec3(0, 0, Q16_ONE),
                                            (q16_angle_t)(int64_t)((double)angle_deg / 360.0 * 4294967296.0));
    int32_t vals[2][7] = { { Q16_ONE, 0, 0, 0, 0, 0, 0 }, { 0, 0, 0, 0, 0, 0, 0 } };
    int b, k;
    vals[1][0] = q.w; vals[1][1] = q.x; vals[1][2] = q.y; vals[1][3] = q.z;
    proto_put16(p, 0);
    p[2] = 0; p[3] = 2; p[4] = 0; p[5] = p[6] = p[7] = 0;
    for (b = 0; b < 2; b++)
        for (k = 0; k < 7; k++)
            proto_put32(p + 8 + 28 * b + 4 * k, (uint32_t)vals[b][k]);
    return xfer(PROTO_SET_BONES, p, sizeof p);
}

static frame_t *pick_msg(uint16_t x, uint16_t y, int16_t *obj)
{
    uint8_t p[8];
    frame_t *f;
    proto_put16(p, x);
    proto_put16(p + 2, y);
    proto_put32(p + 4, 0);
    f = xfer(PROTO_PICK, p, 8);
    *obj = -2;
    if (f && f->h.type == PROTO_PICK_REPLY && f->h.length == PROTO_PICK_REPLY_BYTES)
        *obj = (int16_t)proto_get16(f->payload);
    return f;
}

static int err_text_has(const frame_t *f, const char *s)
{
    proto_error_t e;
    return f && f->h.type == PROTO_ERROR && proto_decode_error(f->payload, f->h.length, &e) == PROTO_OK
        && strstr(e.msg, s) != NULL;
}

/* pixel of world point (x, y) */
static int px(double x) { return (int)(32 + x * 16); }
static int py(double y) { return (int)(24 - y * 16); }

static uint32_t pixel_at(int x, int y) { return frame_fb[y * W + x]; }

static void scene_up(void)
{
    static uint8_t blob[8 + 24 * (SEGS + 1) + 12 * SEGS];
    size_t n;
    setup(48);
    hello();
    n = arm_blob(blob, 0);
    upload(0, blob, n);
    FXT_CHECK(acked(set_object(0, 0)));
    FXT_CHECK(acked(set_camera_ortho()));
}

static void test_errors(void)
{
    static const int8_t cyc[3] = { -1, 2, 1 }, range[2] = { -1, 5 }, ok[2] = { -1, 0 };
    frame_t *f;
    scene_up();
    f = skeleton(0, 3, cyc);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_ARG);
    FXT_CHECK(err_text_has(f, "cycle"));
    f = skeleton(0, 2, range);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_ARG);
    FXT_CHECK(err_text_has(f, "parent"));
    FXT_CHECK_EQ_I(err_of(skeleton(3, 2, ok)), PROTO_E_NO_OBJECT);
    /* weights before any skeleton */
    FXT_CHECK_EQ_I(err_of(weights_msg(0, 0, 4, -1, 0)), PROTO_E_STATE);
    FXT_CHECK(acked(skeleton(0, 2, ok)));
    /* vertex 5 sums to 215 / 255: refused, naming the vertex; nothing stored */
    f = weights_msg(0, 0, NV, 5, 0);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_ARG);
    FXT_CHECK(err_text_has(f, "do not sum to one: vertex 5"));
    FXT_CHECK(app.objects[0].skin == NULL);
    /* vertex 7 names bone 9 of 2 */
    f = weights_msg(0, 0, NV, 7, 1);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_ARG);
    FXT_CHECK(err_text_has(f, "bone index out of range: vertex 7"));
    /* out of order, out of range, bad length */
    FXT_CHECK_EQ_I(err_of(weights_msg(0, 4, 2, -1, 0)), PROTO_E_OFFSET);
    FXT_CHECK_EQ_I(err_of(weights_msg(0, NV - 1, 2, -1, 0)), PROTO_E_RANGE);
    {
        uint8_t p[9] = { 0 };
        FXT_CHECK_EQ_I(err_of(xfer(PROTO_SET_WEIGHTS, p, 9)), PROTO_E_LENGTH);
        FXT_CHECK_EQ_I(err_of(xfer(PROTO_PICK, p, 7)), PROTO_E_LENGTH);
        FXT_CHECK_EQ_I(err_of(xfer(0x5F, p, 0)), PROTO_E_TYPE);
    }
    /* a rotation that is not unit */
    {
        uint8_t p[8 + 3 * 28];
        memset(p, 0, sizeof p);
        p[3] = 1;
        proto_put32(p + 8, (uint32_t)Q16(0.5));
        FXT_CHECK_EQ_I(err_of(xfer(PROTO_SET_BONES, p, 8 + 28)), PROTO_E_ARG);
        FXT_CHECK_EQ_I(err_of(xfer(PROTO_SET_BONES, p, 8 + 29)), PROTO_E_LENGTH);
        /* components far from unit: their squares' sum is past int64 (0xA3A3A3A3 each) */
        memset(p + 8, 0xA3, 16);
        FXT_CHECK_EQ_I(err_of(xfer(PROTO_SET_BONES, p, 8 + 28)), PROTO_E_ARG);
        p[3] = 3;   /* bones past the count */
        FXT_CHECK_EQ_I(err_of(xfer(PROTO_SET_BONES, p, 8 + 3 * 28)), PROTO_E_RANGE);
    }
    /* PICK outside the panel */
    {
        int16_t o;
        FXT_CHECK_EQ_I(err_of(pick_msg(W, 0, &o)), PROTO_E_RANGE);
    }
}

/* The reserved bytes of SET_SKELETON (3), SET_WEIGHTS (3) and SET_BONES (5-7) are refused
 * unless 0, with E_ARG naming them and nothing stored, so a later version can use them. */
static void test_reserved_bytes_refused(void)
{
    static const int8_t ok[2] = { -1, 0 };
    static uint8_t p[8 + 8 * NV];
    const fxl_app_skin_slot_t *s = NULL;
    frame_t *f;
    unsigned i;
    int k;
    scene_up();
    proto_put16(p, 0);
    p[2] = 2;
    p[3] = 1;
    memcpy(p + 4, ok, 2);
    f = xfer(PROTO_SET_SKELETON, p, 6);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_ARG);
    FXT_CHECK(err_text_has(f, "SET_SKELETON reserved"));
    for (i = 0; i < FXL_APP_ANIM_SKINS; i++)
        FXT_CHECK(!anim.slot[i].used);
    FXT_CHECK(acked(skeleton(0, 2, ok)));
    for (i = 0; i < FXL_APP_ANIM_SKINS; i++)
        if (anim.slot[i].used && anim.slot[i].object_id == 0)
            s = &anim.slot[i];
    FXT_CHECK(s != NULL);
    if (!s)
        return;
    /* SET_WEIGHTS: every vertex valid, only byte 3 set */
    proto_put16(p, 0);
    p[2] = 0;
    p[3] = 0x80;
    proto_put16(p + 4, 0);
    proto_put16(p + 6, NV);
    for (i = 0; i < NV; i++)
        arm_weights((int)i, p + 8 + 8 * i, p + 12 + 8 * i);
    f = xfer(PROTO_SET_WEIGHTS, p, 8u + 8u * NV);
    FXT_CHECK_EQ_I(err_of(f), PROTO_E_ARG);
    FXT_CHECK(err_text_has(f, "SET_WEIGHTS reserved"));
    FXT_CHECK_EQ_I(s->weights_loaded, 0);
    p[3] = 0;
    FXT_CHECK(acked(xfer(PROTO_SET_WEIGHTS, p, 8u + 8u * NV)));
    FXT_CHECK_EQ_I(s->weights_loaded, NV);
    /* SET_BONES: one identity pose of bone 1 moved along y, each reserved byte in turn */
    for (k = 5; k <= 8; k++) {
        memset(p, 0, 8 + 28);
        p[2] = 1;
        p[3] = 1;
        proto_put32(p + 8, (uint32_t)Q16_ONE);
        proto_put32(p + 8 + 20, (uint32_t)Q16(1));
        if (k < 8) {
            p[k] = 1;
            f = xfer(PROTO_SET_BONES, p, 8 + 28);
            FXT_CHECK_EQ_I(err_of(f), PROTO_E_ARG);
            FXT_CHECK(err_text_has(f, "SET_BONES reserved"));
            FXT_CHECK_EQ_I(s->pose[1].pos.y, 0);
        } else {
            FXT_CHECK(acked(xfer(PROTO_SET_BONES, p, 8 + 28)));
            FXT_CHECK_EQ_I(s->pose[1].pos.y, Q16(1));
        }
    }
}

/* A SET_BONES refused at its second pose stores none of its poses: the message that then
 * completes the skeleton composes it from the poses sent before. */
static void test_refused_pose_changes_nothing(void)
{
    static const int8_t ok[2] = { -1, 0 };
    uint8_t p[8 + 2 * 28];
    q16_mat4_t id;
    const fxl_app_skin_slot_t *s = NULL;
    unsigned i;
    scene_up();
    FXT_CHECK(acked(skeleton(0, 2, ok)));
    for (i = 0; i < FXL_APP_ANIM_SKINS; i++)
        if (anim.slot[i].used && anim.slot[i].object_id == 0)
            s = &anim.slot[i];
    FXT_CHECK(s != NULL);
    if (!s)
        return;
    memset(p, 0, sizeof p);
    p[3] = 2;
    proto_put32(p + 8, (uint32_t)Q16(0.6));        /* bone 0: a unit rotation about x, */
    proto_put32(p + 12, (uint32_t)Q16(0.8));       /* moved by 1 along y */
    proto_put32(p + 8 + 20, (uint32_t)Q16(1));
    proto_put32(p + 8 + 28, (uint32_t)Q16(0.5));   /* bone 1: not unit */
    FXT_CHECK_EQ_I(err_of(xfer(PROTO_SET_BONES, p, sizeof p)), PROTO_E_ARG);
    FXT_CHECK_EQ_I(s->pose[0].rot.w, Q16_ONE);
    FXT_CHECK_EQ_I(s->pose[0].rot.x, 0);
    FXT_CHECK_EQ_I(s->pose[0].pos.y, 0);
    /* bone 1 alone, the identity: the skeleton is composed, bone 0 as it was */
    memset(p, 0, sizeof p);
    p[2] = 1;
    p[3] = 1;
    proto_put32(p + 8, (uint32_t)Q16_ONE);
    FXT_CHECK(acked(xfer(PROTO_SET_BONES, p, 8 + 28)));
    q16_mat4_identity(&id);
    FXT_CHECK(memcmp(s->bones[0].m, id.m, sizeof id.m) == 0);
    FXT_CHECK(memcmp(s->bones[1].m, id.m, sizeof id.m) == 0);
}

/* SET_BONES takes rotations up to 1 % off unit length. Bone 1 is turned by 0.99 (0.6, 0, 0,
 * 0.8) here: its skin matrix was that rotation scaled by 0.98; now its columns are unit. */
static void test_pose_near_unit_turns(void)
{
    static const int8_t ok[2] = { -1, 0 };
    uint8_t p[8 + 2 * 28];
    const fxl_app_skin_slot_t *s = NULL;
    unsigned i, c;
    scene_up();
    FXT_CHECK(acked(skeleton(0, 2, ok)));
    for (i = 0; i < FXL_APP_ANIM_SKINS; i++)
        if (anim.slot[i].used && anim.slot[i].object_id == 0)
            s = &anim.slot[i];
    FXT_CHECK(s != NULL);
    if (!s)
        return;
    memset(p, 0, sizeof p);
    p[3] = 2;
    proto_put32(p + 8, (uint32_t)Q16_ONE);
    proto_put32(p + 8 + 28, (uint32_t)Q16(0.99 * 0.6));
    proto_put32(p + 8 + 28 + 12, (uint32_t)Q16(0.99 * 0.8));
    proto_put32(p + 8 + 28 + 16, (uint32_t)Q16(1));
    FXT_CHECK(acked(xfer(PROTO_SET_BONES, p, sizeof p)));
    for (c = 0; c < 3; c++) {
        const q16_t *m = s->bones[1].m + 4 * c;
        int64_t l = (int64_t)m[0] * m[0] + (int64_t)m[1] * m[1] + (int64_t)m[2] * m[2];
        /* |column|^2 within 8 ulp of one (it was 0.98^2) */
        FXT_CHECK(l > ((int64_t)1 << 32) - ((int64_t)1 << 20) && l < ((int64_t)1 << 32) + ((int64_t)1 << 20));
    }
    FXT_CHECK_EQ_I(s->bones[1].m[12], Q16(1));
}

static void test_bend_draw_and_pick(void)
{
    static const int8_t ok[2] = { -1, 0 };
    int16_t obj;
    uint32_t bg;
    scene_up();
    FXT_CHECK(acked(skeleton(0, 2, ok)));
    /* weights in two messages */
    FXT_CHECK(acked(weights_msg(0, 0, 10, -1, 0)));
    FXT_CHECK(app.objects[0].skin == NULL);   /* not complete yet: drawn rigid */
    FXT_CHECK(acked(weights_msg(0, 10, NV - 10, -1, 0)));
    FXT_CHECK(app.objects[0].skin != NULL);
    /* rest pose: a horizontal bar */
    FXT_CHECK(acked(bones_msg(0)));
    FXT_CHECK(acked(draw()));
    bg = pixel_at(0, 0);
    FXT_CHECK(pixel_at(px(1.0), py(0)) != bg);
    FXT_CHECK(pixel_at(px(0), py(1.0)) == bg);
    pick_msg((uint16_t)px(1.0), (uint16_t)py(0), &obj);
    FXT_CHECK_EQ_I(obj, 0);
    pick_msg((uint16_t)px(0), (uint16_t)py(1.0), &obj);
    FXT_CHECK_EQ_I(obj, -1);
    /* bend bone 1 by 90 degrees: the right half now points up */
    FXT_CHECK(acked(bones_msg(90)));
    FXT_CHECK(acked(draw()));
    FXT_CHECK(pixel_at(px(1.0), py(0)) == bg);
    FXT_CHECK(pixel_at(px(0), py(1.0)) != bg);
    FXT_CHECK(pixel_at(px(-1.0), py(0)) != bg);   /* bone 0 stays */
    pick_msg((uint16_t)px(1.0), (uint16_t)py(0), &obj);
    FXT_CHECK_EQ_I(obj, -1);
    pick_msg((uint16_t)px(0), (uint16_t)py(1.0), &obj);
    FXT_CHECK_EQ_I(obj, 0);
    /* matrices directly (mode 1): bone 1 moved up by 0.5 */
    {
        uint8_t p[8 + 2 * 48];
        static const int at[12] = { 0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14 };
        int b, k;
        memset(p, 0, sizeof p);
        p[3] = 2;
        p[4] = 1;
        for (b = 0; b < 2; b++) {
            q16_mat4_t m;
            q16_mat4_translate(&m, 0, b ? Q16(0.5) : 0, 0);
            for (k = 0; k < 12; k++)
                proto_put32(p + 8 + 48 * b + 4 * k, (uint32_t)m.m[at[k]]);
        }
        FXT_CHECK(acked(xfer(PROTO_SET_BONES, p, sizeof p)));
        FXT_CHECK(acked(draw()));
        FXT_CHECK(pixel_at(px(1.0), py(0.5)) != bg);
        FXT_CHECK(pixel_at(px(1.0), py(-0.05)) == bg);
        pick_msg((uint16_t)px(1.0), (uint16_t)py(0.5), &obj);
        FXT_CHECK_EQ_I(obj, 0);
    }
    /* a new skeleton forgets the weights: rigid again */
    FXT_CHECK(acked(skeleton(0, 2, ok)));
    FXT_CHECK(app.objects[0].skin == NULL);
}

/* The arm of scene_up skinned and bent 90 degrees at its joint, drawn; returns the
 * background colour. */
static uint32_t bent_arm(void)
{
    static const int8_t ok[2] = { -1, 0 };
    uint32_t bg;
    FXT_CHECK(acked(skeleton(0, 2, ok)));
    FXT_CHECK(acked(weights_msg(0, 0, NV, -1, 0)));
    FXT_CHECK(acked(bones_msg(90)));
    FXT_CHECK(acked(draw()));
    bg = pixel_at(0, 0);
    FXT_CHECK(pixel_at(px(0), py(1.0)) != bg);   /* bent */
    return bg;
}

/* A skin is drawn only while it covers the object's current mesh: a mesh replaced by one with
 * more vertices than the weights cover is drawn rigid (as PICK sees it), not a refused frame. */
static void test_mesh_replaced(void)
{
    static uint8_t blob[8 + 24 * (SEGS + 1) + 12 + 12 * SEGS];
    int16_t obj;
    uint32_t bg;
    scene_up();
    bg = bent_arm();
    /* the same arm with one more vertex: the weights no longer cover the mesh */
    upload(0, blob, arm_blob(blob, 1));
    FXT_CHECK(acked(draw()));
    FXT_CHECK(pixel_at(px(1.0), py(0)) != bg);   /* rigid: the bar is horizontal again */
    FXT_CHECK(pixel_at(px(0), py(1.0)) == bg);
    pick_msg((uint16_t)px(1.0), (uint16_t)py(0), &obj);
    FXT_CHECK_EQ_I(obj, 0);
    /* the last vertex's weights make it complete again */
    FXT_CHECK(acked(weights_msg(0, NV, 1, -1, 0)));
    FXT_CHECK(acked(draw()));
    FXT_CHECK(pixel_at(px(0), py(1.0)) != bg);
}

/* Weights are per vertex of one mesh: SET_OBJECT onto another mesh (the same arm under
 * another id here, so the old weights cover it) drew and picked it bent with them. It is now
 * rigid there, SET_WEIGHTS wants a new SET_SKELETON, and bound back it bends again. */
static void test_other_mesh_is_rigid(void)
{
    static const int8_t ok[2] = { -1, 0 };
    static uint8_t blob[8 + 24 * (SEGS + 1) + 12 * SEGS];
    int16_t obj;
    uint32_t bg;
    scene_up();
    upload(1, blob, arm_blob(blob, 0));
    bg = bent_arm();
    FXT_CHECK(acked(set_object(0, 1)));
    FXT_CHECK(acked(draw()));
    FXT_CHECK(pixel_at(px(1.0), py(0)) != bg);   /* rigid on mesh 1 */
    FXT_CHECK(pixel_at(px(0), py(1.0)) == bg);
    pick_msg((uint16_t)px(1.0), (uint16_t)py(0), &obj);
    FXT_CHECK_EQ_I(obj, 0);
    pick_msg((uint16_t)px(0), (uint16_t)py(1.0), &obj);
    FXT_CHECK_EQ_I(obj, -1);
    FXT_CHECK(err_text_has(weights_msg(0, 0, NV, -1, 0), "SET_SKELETON"));
    FXT_CHECK(acked(set_object(0, 0)));          /* back on the mesh it was set for */
    FXT_CHECK(acked(draw()));
    FXT_CHECK(pixel_at(px(0), py(1.0)) != bg);
    pick_msg((uint16_t)px(0), (uint16_t)py(1.0), &obj);
    FXT_CHECK_EQ_I(obj, 0);
    /* a new skeleton on mesh 1 replaces the one of mesh 0 */
    FXT_CHECK(acked(set_object(0, 1)));
    FXT_CHECK(acked(skeleton(0, 2, ok)));
    FXT_CHECK(acked(set_object(0, 0)));
    FXT_CHECK(acked(draw()));
    FXT_CHECK(pixel_at(px(1.0), py(0)) != bg);   /* rigid: mesh 0's skin is gone */
    pick_msg((uint16_t)px(1.0), (uint16_t)py(0), &obj);
    FXT_CHECK_EQ_I(obj, 0);
}

/* RESET (and a device restart) empties the scene, skeletons and weights included: a new
 * object of the same id starts without them, in drawing and in picking alike. */
static void test_reset_forgets_skins(void)
{
    static const int8_t ok[2] = { -1, 0 };
    static uint8_t blob[8 + 24 * (SEGS + 1) + 12 * SEGS];
    uint8_t zero[4] = { 0, 0, 0, 0 };
    int16_t obj;
    uint32_t bg;
    int k;
    for (k = 0; k < 2; k++) {
        scene_up();
        FXT_CHECK(acked(skeleton(0, 2, ok)));
        FXT_CHECK(acked(weights_msg(0, 0, NV, -1, 0)));
        FXT_CHECK(acked(bones_msg(90)));
        FXT_CHECK(acked(draw()));
        if (k == 0) {
            FXT_CHECK(acked(xfer(PROTO_RESET, zero, 4)));
        } else {
            fxl_app_restart(&app, 99);
            seq = 0;
            hello();
        }
        upload(0, blob, arm_blob(blob, 0));
        FXT_CHECK(acked(set_object(0, 0)));
        FXT_CHECK(acked(set_camera_ortho()));
        FXT_CHECK(acked(draw()));
        bg = pixel_at(0, 0);
        FXT_CHECK(pixel_at(px(1.0), py(0)) != bg);   /* drawn rigid */
        pick_msg((uint16_t)px(0), (uint16_t)py(1.0), &obj);
        FXT_CHECK_EQ_I(obj, -1);                      /* and picked rigid */
        pick_msg((uint16_t)px(1.0), (uint16_t)py(0), &obj);
        FXT_CHECK_EQ_I(obj, 0);
        FXT_CHECK_EQ_I(err_of(weights_msg(0, 0, 4, -1, 0)), PROTO_E_STATE);   /* no skeleton */
        FXT_CHECK(app.objects[0].skin == NULL);
    }
}

/* A camera the loop accepts whose view-projection product saturates: the view's translation
 * of -16000 scaled by a projection entry of 255 leaves -32768.0 (raw -2^31) in the product,
 * which PICK inverts. The inverse negated that entry in 32 bits (signed overflow, undefined
 * behaviour; the sanitizer build aborts here in the old code); it is defined now, and the
 * camera looks far above the arm. */
static void test_pick_saturated_camera(void)
{
    uint8_t p[PROTO_SET_CAMERA_BYTES];
    proto_set_camera_t c;
    q16_mat4_t v, pr;
    int16_t obj;
    scene_up();
    q16_mat4_translate(&v, 0, -Q16(16000), 0);
    q16_mat4_identity(&pr);
    Q16_M(pr, 1, 1) = Q16(255);
    memcpy(c.view, v.m, sizeof c.view);
    memcpy(c.proj, pr.m, sizeof c.proj);
    proto_encode_set_camera(&c, p, sizeof p);
    FXT_CHECK(acked(xfer(PROTO_SET_CAMERA, p, sizeof p)));
    FXT_CHECK(pick_msg(W / 2, H / 2, &obj) != NULL);
    FXT_CHECK_EQ_I(obj, -1);
}

/* PICK sees every object the loop draws, however many: the first 256 were the only ones
 * looked at, so a pixel of object 290 answered "no object" behind 280 other drawn ones. */
static void test_pick_past_256(void)
{
    static uint8_t blob[8 + 24 * (SEGS + 1) + 12 * SEGS];
    uint8_t p[PROTO_SET_MATRIX_BYTES];
    proto_set_matrix_t m;
    int16_t obj;
    uint16_t i;
    uint32_t bg;
    max_objects = 300;
    setup(48);
    max_objects = 4;
    hello();
    upload(0, blob, arm_blob(blob, 0));
    FXT_CHECK(acked(set_camera_ortho()));
    memset(&m, 0, sizeof m);
    for (i = 0; i < 4; i++)
        m.m[i * 5] = 65536;
    for (i = 0; i < 280; i++) {       /* 280 arms one unit up */
        FXT_CHECK(acked(set_object(i, 0)));
        m.object_id = i;
        m.m[13] = Q16(1);
        proto_encode_set_matrix(&m, p, sizeof p);
        FXT_CHECK(acked(xfer(PROTO_SET_MATRIX, p, sizeof p)));
    }
    FXT_CHECK(acked(set_object(290, 0))); /* and one at the origin */
    FXT_CHECK(acked(draw()));
    bg = pixel_at(0, 0);
    FXT_CHECK(pixel_at(px(1.0), py(0)) != bg);
    FXT_CHECK(pixel_at(px(1.0), py(1.0)) != bg);
    FXT_CHECK(pick_msg((uint16_t)px(1.0), (uint16_t)py(0), &obj) != NULL);
    FXT_CHECK_EQ_I(obj, 290);
    FXT_CHECK(pick_msg((uint16_t)px(1.0), (uint16_t)py(1.0), &obj) != NULL);
    FXT_CHECK(obj >= 0 && obj < 280);
    FXT_CHECK(pick_msg((uint16_t)px(1.0), (uint16_t)py(-1.0), &obj) != NULL);
    FXT_CHECK_EQ_I(obj, -1);
}

/* An object DRAW_FRAME leaves out for leaving the renderer's range (its view-space bound
 * past 16384) is not drawn, so PICK must not answer with it either. */
static void test_pick_skips_what_is_not_drawn(void)
{
    uint8_t blob[8 + 12 * 3 + 6], p[PROTO_SET_MATRIX_BYTES];
    static const int32_t pos[9] = { -Q16(100), -Q16(100), 0, Q16(100), -Q16(100), 0, 0, Q16(100), 0 };
    proto_set_matrix_t m;
    int16_t obj;
    int i;
    setup(48);
    hello();
    proto_put16(blob, 3);
    proto_put16(blob + 2, 1);
    proto_put16(blob + 4, 0);
    proto_put16(blob + 6, 0);
    for (i = 0; i < 9; i++)
        proto_put32(blob + 8 + 4 * i, (uint32_t)pos[i]);
    proto_put16(blob + 44, 0);
    proto_put16(blob + 46, 1);
    proto_put16(blob + 48, 2);
    upload(0, blob, 50);
    FXT_CHECK(acked(set_object(0, 0)));
    FXT_CHECK(acked(set_camera_ortho()));
    FXT_CHECK(pick_msg(W / 2, H / 2, &obj) != NULL);
    FXT_CHECK_EQ_I(obj, 0);
    memset(&m, 0, sizeof m);
    m.m[0] = m.m[5] = m.m[10] = Q16(255);   /* 25500 wide in view space: left out */
    m.m[15] = Q16_ONE;
    proto_encode_set_matrix(&m, p, sizeof p);
    FXT_CHECK(acked(xfer(PROTO_SET_MATRIX, p, sizeof p)));
    FXT_CHECK_EQ_I(err_of(draw()), PROTO_E_ARG);
    FXT_CHECK(pick_msg(W / 2, H / 2, &obj) != NULL);
    FXT_CHECK_EQ_I(obj, -1);
}

int main(void)
{
    FXT_RUN(test_errors);
    FXT_RUN(test_reserved_bytes_refused);
    FXT_RUN(test_refused_pose_changes_nothing);
    FXT_RUN(test_pose_near_unit_turns);
    FXT_RUN(test_bend_draw_and_pick);
    FXT_RUN(test_mesh_replaced);
    FXT_RUN(test_other_mesh_is_rigid);
    FXT_RUN(test_reset_forgets_skins);
    FXT_RUN(test_pick_saturated_camera);
    FXT_RUN(test_pick_past_256);
    FXT_RUN(test_pick_skips_what_is_not_drawn);
    return fxt_done("app-anim");
}
