/* Skinned animation over the wire: SET_SKELETON, SET_BIND, SET_WEIGHTS, SET_BONES (see
 * fixel/app_anim.h), and the dispatch of the 0x50-0x5F range. */
#include <string.h>
#include "fixel/app_anim.h"
#include "anim_int.h"

/* ---------------------------------------------------------------- error texts */
static void msg_put(char *buf, size_t *len, const char *s)
{
    while (*s && *len < PROTO_MAX_MSG)
        buf[(*len)++] = *s++;
    buf[*len] = 0;
}

static void msg_u32(char *buf, size_t *len, uint32_t v)
{
    char d[11];
    int n = 0;
    do {
        d[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    while (n && *len < PROTO_MAX_MSG)
        buf[(*len)++] = d[--n];
    buf[*len] = 0;
}

proto_err_t fxl__anim_fail(fxl_app_anim_t *a, fxl_app_reply_t *reply, proto_err_t code,
                           const char *text, int has_n, uint32_t n, const char *tail)
{
    size_t len = 0;
    a->msg[0] = 0;
    msg_put(a->msg, &len, text);
    if (has_n)
        msg_u32(a->msg, &len, n);
    if (tail)
        msg_put(a->msg, &len, tail);
    reply->msg = a->msg;
    return code;
}

/* ---------------------------------------------------------------- slots */
/* A slot holds a skeleton of the current scene (set since the last RESET or restart) for
 * its object as long as that object is bound to the mesh it was set for: weights are per
 * vertex of one mesh, and SET_OBJECT onto another mesh would have drawn them on it. */
static int slot_live(const fxl_app_skin_slot_t *s, const fxl_app_t *app)
{
    return s->used && s->scene_gen == app->scene_gen && s->object_id < app->cfg.max_objects &&
           app->objects[s->object_id].mesh_id == s->mesh_id;
}

static fxl_app_skin_slot_t *find_slot(fxl_app_anim_t *a, const fxl_app_t *app, uint16_t object_id)
{
    unsigned i;
    for (i = 0; i < FXL_APP_ANIM_SKINS; i++)
        if (slot_live(&a->slot[i], app) && a->slot[i].object_id == object_id)
            return &a->slot[i];
    return NULL;
}

static const fxl_mesh_t *object_mesh(const fxl_app_t *app, uint16_t object_id)
{
    const fxl_app_object_t *o;
    if (object_id >= app->cfg.max_objects)
        return NULL;
    o = &app->objects[object_id];
    if (!o->used || o->mesh_id >= app->cfg.max_meshes || !app->meshes[o->mesh_id].ready)
        return NULL;
    return &app->meshes[o->mesh_id].mesh;
}

const fxl_skin_t *fxl_app_anim_skin(const fxl_app_anim_t *anim, const fxl_app_t *app,
                                    uint16_t object_id)
{
    unsigned i;
    const fxl_mesh_t *mesh = object_mesh(app, object_id);
    if (!anim || !mesh)
        return NULL;
    for (i = 0; i < FXL_APP_ANIM_SKINS; i++) {
        const fxl_app_skin_slot_t *s = &anim->slot[i];
        if (slot_live(s, app) && s->object_id == object_id && s->weights_loaded >= mesh->vertex_count
            && mesh->vertex_count > 0)
            return &s->skin;
    }
    return NULL;
}

/* Keeps the loop's object pointing at the skin exactly while the skin is complete. */
static void update_object(fxl_app_anim_t *a, fxl_app_t *app, fxl_app_skin_slot_t *s)
{
    const fxl_mesh_t *mesh = object_mesh(app, s->object_id);
    s->skin.weights = s->weights;
    s->skin.bones = s->bones;
    s->skin.bone_count = s->bone_count;
    s->skin.vertex_count = s->weights_loaded;
    if (s->object_id < app->cfg.max_objects) {
        app->objects[s->object_id].skin = mesh ? fxl_app_anim_skin(a, app, s->object_id) : NULL;
        app->objects[s->object_id].skin_mesh = s->mesh_id;
    }
}

static void read_affine(const uint8_t *p, q16_mat4_t *m)
{
    static const uint8_t at[12] = { 0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14 };
    unsigned k;
    q16_mat4_identity(m);
    for (k = 0; k < 12; k++)
        m->m[at[k]] = (q16_t)proto_get32(p + 4 * k);
}

/* Skin and bind matrices from the host: affine, 3x3 entries below 256 and translations
 * below 16384, the ranges the renderer states. */
static int affine_in_range(const q16_mat4_t *m)
{
    unsigned k;
    for (k = 0; k < 12; k++) {
        q16_t v = m->m[k < 3 ? k : k < 6 ? k + 1 : k < 9 ? k + 2 : k + 3];
        q16_t lim = k < 9 ? Q16(256) : Q16(16384);
        if (v <= -lim || v >= lim)
            return 0;
    }
    return 1;
}

/* ---------------------------------------------------------------- messages */
static proto_err_t set_skeleton(fxl_app_anim_t *a, fxl_app_t *app, const uint8_t *p, size_t n,
                                fxl_app_reply_t *reply)
{
    uint16_t obj;
    uint8_t count;
    fxl_app_skin_slot_t *s;
    unsigned i;
    int st;
    fxl_skeleton_t check;
    if (n < 4 || n != 4u + p[2])
        return fxl__anim_fail(a, reply, PROTO_E_LENGTH, "SET_SKELETON: 4 bytes + one per bone", 0, 0, NULL);
    obj = proto_get16(p);
    count = p[2];
    if (p[3] != 0)
        return fxl__anim_fail(a, reply, PROTO_E_ARG, "SET_SKELETON reserved byte 3 must be 0", 0, 0, NULL);
    if (!object_mesh(app, obj))
        return fxl__anim_fail(a, reply, PROTO_E_NO_OBJECT, "no object with a mesh: id ", 1, obj, NULL);
    if (count == 0 || count > FXL_SKIN_MAX_BONES)
        return fxl__anim_fail(a, reply, PROTO_E_ARG, "bone count must be 1..", 1, FXL_SKIN_MAX_BONES, NULL);
    st = fxl_skel_init(&check, (const int8_t *)(const void *)(p + 4), count, NULL);
    if (st == FXL_SKIN_ERR_PARENT)
        return fxl__anim_fail(a, reply, PROTO_E_ARG, "parent bone index out of range", 0, 0, NULL);
    if (st == FXL_SKIN_ERR_CYCLE)
        return fxl__anim_fail(a, reply, PROTO_E_ARG, "cycle in the bone hierarchy", 0, 0, NULL);
    if (st != FXL_SKIN_OK)
        return fxl__anim_fail(a, reply, PROTO_E_ARG, fxl_skin_status_str(st), 0, 0, NULL);
    s = find_slot(a, app, obj);
    if (!s)
        for (i = 0; i < FXL_APP_ANIM_SKINS && !s; i++)
            if (!slot_live(&a->slot[i], app) || !object_mesh(app, a->slot[i].object_id))
                s = &a->slot[i];
    if (!s)
        return fxl__anim_fail(a, reply, PROTO_E_NO_MEMORY, "skinned objects at most ", 1,
                              FXL_APP_ANIM_SKINS, NULL);
    if (s->used && s->object_id != obj && s->object_id < app->cfg.max_objects &&
        app->objects[s->object_id].skin == &s->skin)
        app->objects[s->object_id].skin = NULL;   /* slot taken over from a deleted object */
    for (i = 0; i < FXL_APP_ANIM_SKINS; i++)   /* one skeleton per object: this one */
        if (&a->slot[i] != s && a->slot[i].used && a->slot[i].object_id == obj)
            a->slot[i].used = 0;
    memset(s, 0, sizeof *s);
    s->used = 1;
    s->scene_gen = app->scene_gen;
    s->object_id = obj;
    s->mesh_id = app->objects[obj].mesh_id;
    s->bone_count = count;
    memcpy(s->parent, p + 4, count);
    (void)fxl_skel_init(&s->skel, s->parent, count, s->inv_bind);
    for (i = 0; i < count; i++) {
        q16_mat4_identity(&s->inv_bind[i]);
        q16_mat4_identity(&s->bones[i]);
        s->pose[i].rot = q16_quat_identity();
        s->pose[i].pos = q16_vec3(0, 0, 0);
    }
    update_object(a, app, s);
    return PROTO_OK;
}

static proto_err_t bone_range(fxl_app_anim_t *a, fxl_app_t *app, const uint8_t *p, size_t n,
                              size_t head, size_t per, fxl_app_skin_slot_t **out,
                              fxl_app_reply_t *reply)
{
    uint16_t obj = proto_get16(p);
    uint8_t first = p[2], count = p[3];
    fxl_app_skin_slot_t *s;
    if (n < head || n != head + (size_t)count * per)
        return fxl__anim_fail(a, reply, PROTO_E_LENGTH, "payload length disagrees with the bone count", 0, 0, NULL);
    s = find_slot(a, app, obj);
    if (!s || !object_mesh(app, obj))
        return fxl__anim_fail(a, reply, PROTO_E_STATE, "no skeleton for object ", 1, obj, " (SET_SKELETON first)");
    if (count == 0 || (unsigned)first + count > s->bone_count)
        return fxl__anim_fail(a, reply, PROTO_E_RANGE, "bones must lie below the bone count ", 1, s->bone_count, NULL);
    *out = s;
    return PROTO_OK;
}

static proto_err_t set_bind(fxl_app_anim_t *a, fxl_app_t *app, const uint8_t *p, size_t n,
                            fxl_app_reply_t *reply)
{
    fxl_app_skin_slot_t *s;
    proto_err_t err;
    unsigned i;
    q16_mat4_t m[1];
    if (n < 4)
        return fxl__anim_fail(a, reply, PROTO_E_LENGTH, "SET_BIND: 4 bytes + 48 per bone", 0, 0, NULL);
    if ((err = bone_range(a, app, p, n, 4, 48, &s, reply)) != PROTO_OK)
        return err;
    for (i = 0; i < p[3]; i++) {
        read_affine(p + 4 + 48 * i, m);
        if (!affine_in_range(m))
            return fxl__anim_fail(a, reply, PROTO_E_ARG, "bind matrix out of range: bone ", 1, p[2] + i, NULL);
    }
    for (i = 0; i < p[3]; i++)
        read_affine(p + 4 + 48 * i, &s->inv_bind[p[2] + i]);
    return PROTO_OK;
}

static int quat_ok(q16_quat_t q)
{
    /* unit within 1 %: the host sends normalized rotations, and fxl_pose_to_mat4 normalizes
     * what is further off than rounding. Components of 2.0 or more are refused first, so the
     * sum of squares stays far inside int64. */
    int64_t l, one = (int64_t)65536 * 65536;
    if (q.w <= -Q16(2) || q.w >= Q16(2) || q.x <= -Q16(2) || q.x >= Q16(2) ||
        q.y <= -Q16(2) || q.y >= Q16(2) || q.z <= -Q16(2) || q.z >= Q16(2))
        return 0;
    l = (int64_t)q.w * q.w + (int64_t)q.x * q.x + (int64_t)q.y * q.y + (int64_t)q.z * q.z;
    return l > one - one / 50 && l < one + one / 50;
}

static void read_pose(const uint8_t *q, fxl_pose_t *pose)
{
    pose->rot.w = (q16_t)proto_get32(q);
    pose->rot.x = (q16_t)proto_get32(q + 4);
    pose->rot.y = (q16_t)proto_get32(q + 8);
    pose->rot.z = (q16_t)proto_get32(q + 12);
    pose->pos.x = (q16_t)proto_get32(q + 16);
    pose->pos.y = (q16_t)proto_get32(q + 20);
    pose->pos.z = (q16_t)proto_get32(q + 24);
}

static proto_err_t set_bones(fxl_app_anim_t *a, fxl_app_t *app, const uint8_t *p, size_t n,
                             fxl_app_reply_t *reply)
{
    fxl_app_skin_slot_t *s;
    proto_err_t err;
    unsigned i, first, count, mode;
    if (n < 8)
        return fxl__anim_fail(a, reply, PROTO_E_LENGTH, "SET_BONES: 8 bytes + the bones", 0, 0, NULL);
    mode = p[4];
    if (mode > 1)
        return fxl__anim_fail(a, reply, PROTO_E_ARG, "SET_BONES mode must be 0 (poses) or 1 (matrices)", 0, 0, NULL);
    if (p[5] | p[6] | p[7])
        return fxl__anim_fail(a, reply, PROTO_E_ARG, "SET_BONES reserved bytes 5-7 must be 0", 0, 0, NULL);
    if ((err = bone_range(a, app, p, n, 8, mode ? 48u : 28u, &s, reply)) != PROTO_OK)
        return err;
    first = p[2];
    count = p[3];
    p += 8;
    if (mode == 1) {
        q16_mat4_t m;
        for (i = 0; i < count; i++) {
            read_affine(p + 48 * i, &m);
            if (!affine_in_range(&m))
                return fxl__anim_fail(a, reply, PROTO_E_ARG, "bone matrix out of range: bone ", 1, first + i, NULL);
        }
        for (i = 0; i < count; i++)
            read_affine(p + 48 * i, &s->bones[first + i]);
        return PROTO_OK;
    }
    /* Check every pose before storing any, so a bad message changes nothing. */
    for (i = 0; i < count; i++) {
        fxl_pose_t pose;
        read_pose(p + 28 * i, &pose);
        if (!quat_ok(pose.rot))
            return fxl__anim_fail(a, reply, PROTO_E_ARG, "rotation is not a unit quaternion: bone ", 1, first + i, NULL);
        if (pose.pos.x <= -Q16(4096) || pose.pos.x >= Q16(4096) || pose.pos.y <= -Q16(4096)
            || pose.pos.y >= Q16(4096) || pose.pos.z <= -Q16(4096) || pose.pos.z >= Q16(4096))
            return fxl__anim_fail(a, reply, PROTO_E_ARG, "bone translation out of range: bone ", 1, first + i, NULL);
    }
    for (i = 0; i < count; i++)
        read_pose(p + 28 * i, &s->pose[first + i]);
    if (first + count == s->bone_count)
        fxl_skel_compose(&s->skel, s->pose, NULL, s->bones);
    return PROTO_OK;
}

static proto_err_t set_weights(fxl_app_anim_t *a, fxl_app_t *app, const uint8_t *p, size_t n,
                               fxl_app_reply_t *reply)
{
    uint16_t obj, first, count;
    unsigned fmt, per, i;
    fxl_app_skin_slot_t *s;
    const fxl_mesh_t *mesh;
    if (n < 8)
        return fxl__anim_fail(a, reply, PROTO_E_LENGTH, "SET_WEIGHTS: 8 bytes + the vertices", 0, 0, NULL);
    obj = proto_get16(p);
    fmt = p[2];
    first = proto_get16(p + 4);
    count = proto_get16(p + 6);
    if (fmt > 1)
        return fxl__anim_fail(a, reply, PROTO_E_ARG, "weight format must be 0 (u8) or 1 (u16)", 0, 0, NULL);
    if (p[3] != 0)
        return fxl__anim_fail(a, reply, PROTO_E_ARG, "SET_WEIGHTS reserved byte 3 must be 0", 0, 0, NULL);
    per = fmt ? 12u : 8u;
    if (n != 8u + (size_t)count * per)
        return fxl__anim_fail(a, reply, PROTO_E_LENGTH, "payload length disagrees with the vertex count", 0, 0, NULL);
    s = find_slot(a, app, obj);
    mesh = object_mesh(app, obj);
    if (!s || !mesh)
        return fxl__anim_fail(a, reply, PROTO_E_STATE, "no skeleton for object ", 1, obj, " (SET_SKELETON first)");
    if ((uint32_t)first + count > mesh->vertex_count || (uint32_t)first + count > FXL_APP_ANIM_VERTS)
        return fxl__anim_fail(a, reply, PROTO_E_RANGE, "vertices must lie below ", 1,
                              mesh->vertex_count < FXL_APP_ANIM_VERTS ? mesh->vertex_count : FXL_APP_ANIM_VERTS,
                              NULL);
    if (first > s->weights_loaded)
        return fxl__anim_fail(a, reply, PROTO_E_OFFSET, "weights must be sent in order: next vertex ", 1,
                              s->weights_loaded, NULL);
    /* Check every vertex before storing any, so a bad message changes nothing. */
    for (i = 0; i < count; i++) {
        const uint8_t *v = p + 8 + per * i;
        fxl_skin_weights_t w;
        int st;
        if (fmt) {
            uint16_t w16[4];
            unsigned k;
            for (k = 0; k < 4; k++)
                w16[k] = proto_get16(v + 4 + 2 * k);
            st = fxl_skin_load_u16(&w, v, w16, s->bone_count);
        } else {
            st = fxl_skin_load_u8(&w, v, v + 4, s->bone_count);
        }
        if (st == FXL_SKIN_ERR_WEIGHTS)
            return fxl__anim_fail(a, reply, PROTO_E_ARG, "skin weights do not sum to one: vertex ", 1, first + i, NULL);
        if (st == FXL_SKIN_ERR_BONE)
            return fxl__anim_fail(a, reply, PROTO_E_ARG, "bone index out of range: vertex ", 1, first + i, NULL);
        if (st != FXL_SKIN_OK)
            return fxl__anim_fail(a, reply, PROTO_E_ARG, fxl_skin_status_str(st), 0, 0, NULL);
    }
    for (i = 0; i < count; i++) {
        const uint8_t *v = p + 8 + per * i;
        if (fmt) {
            uint16_t w16[4];
            unsigned k;
            for (k = 0; k < 4; k++)
                w16[k] = proto_get16(v + 4 + 2 * k);
            (void)fxl_skin_load_u16(&s->weights[first + i], v, w16, s->bone_count);
        } else {
            (void)fxl_skin_load_u8(&s->weights[first + i], v, v + 4, s->bone_count);
        }
    }
    if ((uint32_t)first + count > s->weights_loaded)
        s->weights_loaded = (uint16_t)(first + count);
    update_object(a, app, s);
    return PROTO_OK;
}

proto_err_t fxl_app_anim_handler(void *user, fxl_app_t *app, const proto_header_t *h,
                                 const uint8_t *payload, fxl_app_reply_t *reply)
{
    fxl_app_anim_t *a = (fxl_app_anim_t *)user;
    size_t n = h->length;
    switch (h->type) {
    case PROTO_SET_SKELETON: return set_skeleton(a, app, payload, n, reply);
    case PROTO_SET_BIND:     return set_bind(a, app, payload, n, reply);
    case PROTO_SET_WEIGHTS:  return set_weights(a, app, payload, n, reply);
    case PROTO_SET_BONES:    return set_bones(a, app, payload, n, reply);
    case PROTO_PICK:         return fxl__anim_pick_msg(a, app, payload, n, reply);
    default:
        return fxl__anim_fail(a, reply, PROTO_E_TYPE, "unknown animation message", 0, 0, NULL);
    }
}

int fxl_app_anim_attach(fxl_app_anim_t *anim, fxl_app_t *app)
{
    if (!anim || !app)
        return FXL_ERR_ARG;
    memset(anim, 0, sizeof *anim);
    return fxl_app_add_handler(app, PROTO_ANIM_FIRST, PROTO_ANIM_LAST, fxl_app_anim_handler, anim,
                               PROTO_FEAT_ANIM);
}
