/* Linear blend skinning and bone hierarchies (see skin.h). */
#include "fixel/skin.h"

/* Exact 32x32 -> 64 products (see ray.c). */
#if FXL_MUL64
#define SKIN_MUL(a, b) ((int64_t)(a) * (int64_t)(b))
#else
#define SKIN_MUL(a, b) q16_mul64((a), (b))
#endif

const char *fxl_skin_status_str(int status)
{
    switch (status) {
    case FXL_SKIN_OK:          return "ok";
    case FXL_SKIN_ERR_ARG:     return "invalid argument";
    case FXL_SKIN_ERR_WEIGHTS: return "skin weights do not sum to one";
    case FXL_SKIN_ERR_BONE:    return "bone index out of range";
    case FXL_SKIN_ERR_PARENT:  return "parent bone index out of range";
    case FXL_SKIN_ERR_CYCLE:   return "cycle in the bone hierarchy";
    case FXL_SKIN_ERR_COUNT:   return "too many bones";
    default:                   return "unknown status";
    }
}

/* Shared by both loaders: w are weights out of full (255 or 65535). */
static int skin_load(fxl_skin_weights_t *out, const uint8_t bone[4], const uint32_t w[4],
                     uint32_t full, uint8_t bone_count)
{
    uint32_t sum = 0, q[4], qsum = 0;
    uint8_t b[4];
    unsigned i, j, n = 0, big = 0;
    for (i = 0; i < 4; i++) {
        sum += w[i];
        if (w[i] != 0 && bone[i] >= bone_count)
            return FXL_SKIN_ERR_BONE;
    }
    if (sum == 0 || sum + 2 < full || sum > full + 2)
        return FXL_SKIN_ERR_WEIGHTS;
    /* Rescale to Q0.16 (sum 65536) rounding each, then give the residual (at most +-2) to
     * the largest weight, so the sum is exact. */
    for (i = 0; i < 4; i++) {
        q[i] = (uint32_t)(((uint64_t)w[i] * 65536u + sum / 2) / sum);
        qsum += q[i];
        if (q[i] > q[big])
            big = i;
    }
    q[big] = q[big] + 65536u - qsum;   /* qsum is within 2 of 65536 and q[big] >= 16384 */
    /* Sort the nonzero slots by weight, largest first (stable, four entries). */
    for (i = 0; i < 4; i++)
        b[i] = bone[i];
    for (i = 1; i < 4; i++) {
        for (j = i; j > 0 && q[j] > q[j - 1]; j--) {
            uint32_t tq = q[j]; uint8_t tb = b[j];
            q[j] = q[j - 1]; b[j] = b[j - 1];
            q[j - 1] = tq; b[j - 1] = tb;
        }
    }
    for (i = 0; i < 4; i++) {
        if (q[i] != 0)
            n = i + 1;
        else
            b[i] = 0;
    }
    for (i = 0; i < 4; i++)
        out->bone[i] = b[i];
    for (i = 0; i < 3; i++)
        out->w[i] = (uint16_t)q[i + 1];   /* each <= 32768: not the largest of four */
    out->count = (uint8_t)n;
    out->pad = 0;
    return FXL_SKIN_OK;
}

int fxl_skin_load_u8(fxl_skin_weights_t *out, const uint8_t bone[4], const uint8_t w[4],
                     uint8_t bone_count)
{
    uint32_t ww[4];
    unsigned i;
    if (!out || !bone || !w)
        return FXL_SKIN_ERR_ARG;
    for (i = 0; i < 4; i++)
        ww[i] = w[i];
    return skin_load(out, bone, ww, 255u, bone_count);
}

int fxl_skin_load_u16(fxl_skin_weights_t *out, const uint8_t bone[4], const uint16_t w[4],
                      uint8_t bone_count)
{
    uint32_t ww[4];
    unsigned i;
    if (!out || !bone || !w)
        return FXL_SKIN_ERR_ARG;
    for (i = 0; i < 4; i++)
        ww[i] = w[i];
    return skin_load(out, bone, ww, 65535u, bone_count);
}

/* Only the count slots in use are read (count 0 is one slot): a weight left in a slot past
 * count would otherwise come off bone[0]'s implied weight while its own bone is not blended,
 * and the weights in use would not sum to one. */
uint32_t fxl_skin_weight(const fxl_skin_weights_t *w, unsigned k)
{
    unsigned n = w->count ? w->count : 1u, j;
    uint32_t rest = 0;
    if (k >= n || k >= 4)
        return 0u;
    if (k)
        return w->w[k - 1];
    for (j = 1; j < n && j < 4; j++)
        rest += w->w[j - 1];
    return 65536u - rest;
}

static q16_t skin_round(int64_t v)   /* Q32 -> Q16, nearest, ties away from zero, saturated */
{
    uint64_t m = ((v < 0 ? 0u - (uint64_t)v : (uint64_t)v) + 0x8000u) >> 16;
    if (v < 0)
        return m > (uint64_t)INT32_MAX + 1 ? Q16_MIN : (q16_t)(0 - (int64_t)m);
    return m > (uint64_t)INT32_MAX ? Q16_MAX : (q16_t)m;
}

void fxl_skin_blend(q16_mat4_t *out, const q16_mat4_t *bones, const fxl_skin_weights_t *w)
{
    /* Weights are <= 65536 and sum to 65536, so each entry's sum of products is bounded by
     * the largest |M| entry times 2^16: no wrap. */
    int32_t wk[4];
    const q16_t *m[4];
    /* the slots in use, as fxl_skin_weight reads them: a count past the four slots
     * (fxl_skin_check refuses it) reads the four and no further */
    unsigned n = w->count == 0 ? 1u : w->count > 4 ? 4u : w->count, k, e;
    wk[0] = 65536;
    m[0] = bones[w->bone[0]].m;
    for (k = 1; k < n; k++) {   /* as fxl_skin_weight: the slots in use only */
        wk[k] = w->w[k - 1];
        wk[0] -= wk[k];
        m[k] = bones[w->bone[k]].m;
    }
    for (e = 0; e < 16; e++) {
        int64_t acc;
        if ((e & 3) == 3)
            continue;
        acc = 0;
        for (k = 0; k < n; k++)
            acc += SKIN_MUL(wk[k], m[k][e]);
        out->m[e] = skin_round(acc);
    }
    out->m[3] = 0;
    out->m[7] = 0;
    out->m[11] = 0;
    out->m[15] = Q16_ONE;
}

q16_vec3_t fxl_skin_vertex_raw(const q16_mat4_t *bones, const fxl_skin_weights_t *w,
                               q16_vec3_t p, const q16_vec3_t *n, q16_vec3_t *n_out)
{
    q16_mat4_t blended;
    const q16_mat4_t *m;
    if (w->count <= 1) {
        m = &bones[w->bone[0]];
    } else {
        fxl_skin_blend(&blended, bones, w);
        m = &blended;
    }
    if (n && n_out)
        *n_out = q16_mat4_transform_dir(m, *n);
    return q16_mat4_transform_point(m, p);
}

q16_vec3_t fxl_skin_vertex(const q16_mat4_t *bones, const fxl_skin_weights_t *w, q16_vec3_t p,
                           const q16_vec3_t *n, q16_vec3_t *n_out)
{
    q16_vec3_t r = fxl_skin_vertex_raw(bones, w, p, n, n_out);
    if (n && n_out)
        *n_out = q16_vec3_normalize(*n_out);
    return r;
}

int fxl_skin_check(const fxl_skin_t *skin)
{
    uint32_t i, sum;
    unsigned k;
    if (!skin || !skin->weights || !skin->bones || skin->bone_count == 0)
        return FXL_SKIN_ERR_ARG;
    for (i = 0; i < skin->vertex_count; i++) {
        const fxl_skin_weights_t *w = &skin->weights[i];
        if (w->count > 4)
            return FXL_SKIN_ERR_ARG;
        for (k = 1, sum = 0; k < w->count; k++)   /* the slots blended (fxl_skin_weight) */
            sum += w->w[k - 1];
        if (sum > 65536u)
            return FXL_SKIN_ERR_WEIGHTS;
        for (k = 0; k < (w->count ? w->count : 1u); k++)
            if (w->bone[k] >= skin->bone_count)
                return FXL_SKIN_ERR_BONE;
    }
    return FXL_SKIN_OK;
}

/* ---------------------------------------------------------------- hierarchy */
int fxl_skel_init(fxl_skeleton_t *s, const int8_t *parent, uint8_t count,
                  const q16_mat4_t *inv_bind)
{
    uint8_t depth[FXL_SKIN_MAX_BONES];
    unsigned i, d, n = 0, maxd = 0;
    if (!s || !parent || count == 0)
        return FXL_SKIN_ERR_ARG;
    if (count > FXL_SKIN_MAX_BONES)
        return FXL_SKIN_ERR_COUNT;
    for (i = 0; i < count; i++)
        if (parent[i] < -1 || parent[i] >= (int)count)
            return FXL_SKIN_ERR_PARENT;
    /* Depth of each bone by walking up; more than count steps means a cycle. */
    for (i = 0; i < count; i++) {
        int b = (int)i;
        d = 0;
        while (parent[b] >= 0) {
            b = parent[b];
            if (++d >= count)
                return FXL_SKIN_ERR_CYCLE;
        }
        depth[i] = (uint8_t)d;
        if (d > maxd)
            maxd = d;
    }
    /* Order by depth: every parent comes before its children. */
    for (d = 0; d <= maxd; d++)
        for (i = 0; i < count; i++)
            if (depth[i] == d)
                s->order[n++] = (uint8_t)i;
    s->parent = parent;
    s->inv_bind = inv_bind;
    s->count = count;
    return FXL_SKIN_OK;
}

/* q16_quat_to_mat4 is exact only for unit quaternions: q of length 1 + e gives a matrix
 * scaled by about 1 + 2e. Poses arrive nearly unit (SET_BONES accepts |q|^2 within 2 %,
 * tracks hand their first and last keys on as stored), so a rotation that is further from
 * unit than rounding explains is normalized here, the one place every pose passes.
 *
 * The bound: a unit r rounded per component to Q16.16 is q_i = 2^16 r_i + e_i in raw units,
 * |e_i| <= 1/2, so sum q_i^2 - 2^32 = 2^17 sum r_i e_i + sum e_i^2, where
 * |sum r_i e_i| <= (1/2) sum |r_i| <= (1/2) 2 = 1 (sum |r_i| <= sqrt(4) by Cauchy-Schwarz)
 * and 0 <= sum e_i^2 <= 1: the difference lies in [-2^17, 2^17 + 1]. Inside it q is left
 * bit for bit as it is (normalizing again would move about 1 % of such rotations by an ulp);
 * outside it, q16_quat_normalize. Components of 2 or more are not unit and are normalized
 * without squaring them, so the sum of squares stays below 2^36. Per bone: four products
 * and a compare. */
static q16_quat_t pose_rot_unit(q16_quat_t q)
{
    int64_t d;
    if (q.w <= -Q16(2) || q.w >= Q16(2) || q.x <= -Q16(2) || q.x >= Q16(2) ||
        q.y <= -Q16(2) || q.y >= Q16(2) || q.z <= -Q16(2) || q.z >= Q16(2))
        return q16_quat_normalize(q);
    d = SKIN_MUL(q.w, q.w) + SKIN_MUL(q.x, q.x) + SKIN_MUL(q.y, q.y) + SKIN_MUL(q.z, q.z)
        - ((int64_t)1 << 32);
    if (d < -((int64_t)1 << 17) || d > ((int64_t)1 << 17) + 1)
        return q16_quat_normalize(q);
    return q;
}

void fxl_pose_to_mat4(q16_mat4_t *out, const fxl_pose_t *pose)
{
    q16_quat_to_mat4(out, pose_rot_unit(pose->rot));
    out->m[12] = pose->pos.x;
    out->m[13] = pose->pos.y;
    out->m[14] = pose->pos.z;
}

void fxl_skel_compose(const fxl_skeleton_t *s, const fxl_pose_t *local, q16_mat4_t *world,
                      q16_mat4_t *skin)
{
    q16_mat4_t *wm = world ? world : skin;
    unsigned k;
    for (k = 0; k < s->count; k++) {
        unsigned i = s->order[k];
        q16_mat4_t l;
        fxl_pose_to_mat4(&l, &local[i]);
        if (s->parent[i] < 0)
            wm[i] = l;
        else
            q16_mat4_mul(&wm[i], &wm[s->parent[i]], &l);
    }
    if (!skin)
        return;
    for (k = 0; k < s->count; k++) {
        if (s->inv_bind)
            q16_mat4_mul(&skin[k], &wm[k], &s->inv_bind[k]);
        else if (wm != skin)
            skin[k] = wm[k];
    }
}
