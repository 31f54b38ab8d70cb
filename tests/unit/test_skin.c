/* Skinning, bone hierarchy and keyframes against a double reference.
 *
 * The arm: 20 bones of 0.5 units in a chain along +x, a tube mesh around it whose vertices
 * are weighted to up to four neighbouring bones (uint8 weights, normalized on load). It is
 * bent through its range and the skinned positions are projected to a 320x240 screen with a
 * 60 degree camera that sees the whole arm; fixed and double results must agree within
 * 1/16 px. The double side uses the same quantized inputs (key quaternions, weights), so
 * what is measured is the arithmetic of composing, blending and transforming. */
#include <math.h>
#include <string.h>
#include "fxt.h"
#include "fixel/anim.h"

#define PI 3.14159265358979323846
#define BONES 20
#define BONE_LEN 0.5
#define RINGS 60          /* along the arm */
#define RING_VERTS 6
#define VERTS (RINGS * RING_VERTS)
#define W 320
#define H 240

static q16_t to_q16(double x) { return (q16_t)llround(x * 65536.0); }
static double from_q16(q16_t x) { return (double)x / 65536.0; }

/* ---------------------------------------------------------------- double reference */
typedef struct { double m[16]; } dmat;   /* column-major like q16_mat4_t */
static void dmat_identity(dmat *o) { int i; for (i = 0; i < 16; i++) o->m[i] = (i % 5) == 0; }
static void dmat_mul(dmat *o, const dmat *a, const dmat *b)
{
    dmat r;
    int i, j, k;
    for (j = 0; j < 4; j++)
        for (i = 0; i < 4; i++) {
            double s = 0;
            for (k = 0; k < 4; k++)
                s += a->m[k * 4 + i] * b->m[j * 4 + k];
            r.m[j * 4 + i] = s;
        }
    *o = r;
}
static void dmat_from_q16(dmat *o, const q16_mat4_t *m) { int i; for (i = 0; i < 16; i++) o->m[i] = from_q16(m->m[i]); }
static void dquat_to_mat(dmat *o, double w, double x, double y, double z, double tx, double ty, double tz)
{
    /* the double side normalizes its quaternion: the reference is the exact rotation */
    double l = sqrt(w * w + x * x + y * y + z * z);
    w /= l; x /= l; y /= l; z /= l;
    dmat_identity(o);
    o->m[0] = 1 - 2 * (y * y + z * z); o->m[4] = 2 * (x * y - w * z);     o->m[8] = 2 * (x * z + w * y);
    o->m[1] = 2 * (x * y + w * z);     o->m[5] = 1 - 2 * (x * x + z * z); o->m[9] = 2 * (y * z - w * x);
    o->m[2] = 2 * (x * z - w * y);     o->m[6] = 2 * (y * z + w * x);     o->m[10] = 1 - 2 * (x * x + y * y);
    o->m[12] = tx; o->m[13] = ty; o->m[14] = tz;
}
static void dxform(const dmat *m, const double p[3], double w, double out[4])
{
    int i;
    for (i = 0; i < 4; i++)
        out[i] = m->m[i] * p[0] + m->m[4 + i] * p[1] + m->m[8 + i] * p[2] + m->m[12 + i] * w;
}

/* Camera: eye (5, 2, 16) looking at (5, 0, 0), fovy 60, 320x240. */
static dmat g_viewproj;
static void camera_init(void)
{
    double eye[3] = { 5, 2, 16 }, at[3] = { 5, 0, 0 }, f[3], s[3], u[3], l;
    double fy = 1 / tan(30 * PI / 180), n = 0.5, fa = 100, aspect = (double)W / H;
    dmat v, p;
    int i;
    for (i = 0; i < 3; i++) f[i] = at[i] - eye[i];
    l = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (i = 0; i < 3; i++) f[i] /= l;
    /* s = f x up(0,1,0) */
    s[0] = -f[2]; s[1] = 0; s[2] = f[0];
    l = sqrt(s[0] * s[0] + s[2] * s[2]); s[0] /= l; s[2] /= l;
    u[0] = s[1] * f[2] - s[2] * f[1]; u[1] = s[2] * f[0] - s[0] * f[2]; u[2] = s[0] * f[1] - s[1] * f[0];
    dmat_identity(&v);
    for (i = 0; i < 3; i++) { v.m[i * 4 + 0] = s[i]; v.m[i * 4 + 1] = u[i]; v.m[i * 4 + 2] = -f[i]; }
    v.m[12] = -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]);
    v.m[13] = -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]);
    v.m[14] = (f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2]);
    memset(&p, 0, sizeof p);
    p.m[0] = fy / aspect; p.m[5] = fy; p.m[10] = (fa + n) / (n - fa); p.m[11] = -1;
    p.m[14] = 2 * fa * n / (n - fa);
    dmat_mul(&g_viewproj, &p, &v);
}
static void project(const double p[3], double *sx, double *sy)
{
    double c[4];
    dxform(&g_viewproj, p, 1, c);
    *sx = (c[0] / c[3] * 0.5 + 0.5) * W;
    *sy = (0.5 - c[1] / c[3] * 0.5) * H;
}

/* ---------------------------------------------------------------- the arm */
static int8_t g_parent[BONES];
static q16_mat4_t g_inv_bind[BONES];
static dmat g_dinv_bind[BONES];
static q16_vec3_t g_pos[VERTS], g_nrm[VERTS];
static fxl_skin_weights_t g_w[VERTS];

static void arm_init(void)
{
    int i, r, k;
    for (i = 0; i < BONES; i++) {
        g_parent[i] = (int8_t)(i - 1);
        q16_mat4_translate(&g_inv_bind[i], to_q16(-i * BONE_LEN), 0, 0);
        dmat_from_q16(&g_dinv_bind[i], &g_inv_bind[i]);
    }
    for (r = 0; r < RINGS; r++) {
        double x = (r + 0.5) * (BONES * BONE_LEN) / RINGS;
        for (k = 0; k < RING_VERTS; k++) {
            double a = 2 * PI * k / RING_VERTS + 0.1 * r;
            int v = r * RING_VERTS + k, b, j;
            uint8_t bone[4], wt[4];
            double ww[4], sum = 0;
            int isum = 0;
            g_pos[v] = q16_vec3(to_q16(x), to_q16(0.3 * cos(a)), to_q16(0.3 * sin(a)));
            g_nrm[v] = q16_vec3(0, to_q16(cos(a)), to_q16(sin(a)));
            /* up to four bones around the one the vertex sits on: a tent of width 1.5 bones */
            b = (int)(x / BONE_LEN);
            for (j = 0; j < 4; j++) {
                int bj = b - 1 + j;
                double c = (bj + 0.5) * BONE_LEN, dist = fabs(x - c) / BONE_LEN;
                bone[j] = (uint8_t)(bj < 0 ? 0 : bj >= BONES ? BONES - 1 : bj);
                ww[j] = (bj < 0 || bj >= BONES) ? 0 : fmax(0, 1.5 - dist);
                if (k % 3 == 0 && j != 1) ww[j] *= 0.2;   /* some vertices nearly rigid */
                sum += ww[j];
            }
            for (j = 0; j < 4; j++) {
                wt[j] = (uint8_t)lround(ww[j] / sum * 255);
                isum += wt[j];
            }
            wt[1] = (uint8_t)(wt[1] + 255 - isum);   /* the generator sums to 255 exactly */
            FXT_CHECK(fxl_skin_load_u8(&g_w[v], bone, wt, BONES) == FXL_SKIN_OK);
        }
    }
}

/* Ideal local rotation of bone i at bend s in [-1, 1]: about z, some twist about x. */
static void bend_quat(int i, double s, double q[4])
{
    double az = s * (PI / 10) * (1 + 0.3 * sin(i)), ax = 0.15 * s * cos(0.7 * i);
    /* q = qz(az) * qx(ax) */
    double cz = cos(az / 2), sz = sin(az / 2), cx = cos(ax / 2), sx = sin(ax / 2);
    q[0] = cz * cx; q[1] = cz * sx; q[2] = sz * cx * 0 + sz * sx * 0 + 0; q[3] = sz * cx;
    q[2] = sz * sx;   /* (cz + sz k)(cx + sx i) = cz cx + cz sx i + sz sx j + sz cx k */
}

/* Max screen error (px) of all skinned vertices: fixed skin matrices vs the double chain. */
static double skin_error(const fxl_pose_t *pose, const fxl_skeleton_t *sk, double *nerr)
{
    q16_mat4_t skin[BONES];
    dmat dworld[BONES], dskin[BONES];
    double worst = 0, nworst = 0;
    int i, v, k;
    fxl_skel_compose(sk, pose, NULL, skin);
    for (i = 0; i < BONES; i++) {
        dmat l;
        dquat_to_mat(&l, from_q16(pose[i].rot.w), from_q16(pose[i].rot.x), from_q16(pose[i].rot.y),
                     from_q16(pose[i].rot.z), from_q16(pose[i].pos.x), from_q16(pose[i].pos.y),
                     from_q16(pose[i].pos.z));
        if (g_parent[i] < 0) dworld[i] = l;
        else dmat_mul(&dworld[i], &dworld[g_parent[i]], &l);
        dmat_mul(&dskin[i], &dworld[i], &g_dinv_bind[i]);
    }
    for (v = 0; v < VERTS; v++) {
        q16_vec3_t n2, p2 = fxl_skin_vertex(skin, &g_w[v], g_pos[v], &g_nrm[v], &n2);
        double p[3] = { from_q16(g_pos[v].x), from_q16(g_pos[v].y), from_q16(g_pos[v].z) };
        double nn[3] = { from_q16(g_nrm[v].x), from_q16(g_nrm[v].y), from_q16(g_nrm[v].z) };
        double ref[3] = { 0, 0, 0 }, rn[3] = { 0, 0, 0 }, got[3], sx, sy, gx, gy, e, l, dotn;
        for (k = 0; k < 4; k++) {
            double w = fxl_skin_weight(&g_w[v], (unsigned)k) / 65536.0, t[4], tn[4];
            if (w == 0) continue;
            dxform(&dskin[g_w[v].bone[k]], p, 1, t);
            dxform(&dskin[g_w[v].bone[k]], nn, 0, tn);
            ref[0] += w * t[0]; ref[1] += w * t[1]; ref[2] += w * t[2];
            rn[0] += w * tn[0]; rn[1] += w * tn[1]; rn[2] += w * tn[2];
        }
        got[0] = from_q16(p2.x); got[1] = from_q16(p2.y); got[2] = from_q16(p2.z);
        project(ref, &sx, &sy);
        project(got, &gx, &gy);
        e = hypot(gx - sx, gy - sy);
        if (e > worst) worst = e;
        /* angle between the directions (the length of n2 is within 2 ulp of one) */
        {
            double gn[3] = { from_q16(n2.x), from_q16(n2.y), from_q16(n2.z) }, cr[3];
            cr[0] = rn[1] * gn[2] - rn[2] * gn[1];
            cr[1] = rn[2] * gn[0] - rn[0] * gn[2];
            cr[2] = rn[0] * gn[1] - rn[1] * gn[0];
            l = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
            dotn = rn[0] * gn[0] + rn[1] * gn[1] + rn[2] * gn[2];
            e = atan2(l, dotn);
        }
        if (e > nworst) nworst = e;
    }
    if (nerr) *nerr = nworst;
    return worst;
}

static fxl_skeleton_t g_sk;

static void test_arm_bend(void)
{
    fxl_pose_t pose[BONES];
    double worst = 0, nworst = 0;
    int step, i;
    for (step = 0; step <= 40; step++) {
        double s = -1 + step / 20.0, e, ne;
        for (i = 0; i < BONES; i++) {
            double q[4];
            bend_quat(i, s, q);
            pose[i].rot.w = to_q16(q[0]); pose[i].rot.x = to_q16(q[1]);
            pose[i].rot.y = to_q16(q[2]); pose[i].rot.z = to_q16(q[3]);
            pose[i].pos = q16_vec3(i ? to_q16(BONE_LEN) : 0, 0, 0);
        }
        e = skin_error(pose, &g_sk, &ne);
        if (e > worst) worst = e;
        if (ne > nworst) nworst = ne;
    }
    printf("  arm: %d bones, %d vertices, 41 bends: max position error %.4f px, normal %.2e rad\n",
           BONES, VERTS, worst, nworst);
    FXT_CHECK_MSG(worst <= 1.0 / 16, "position error %.4f px", worst);
    FXT_CHECK_MSG(nworst <= 2e-4, "normal error %.2e rad", nworst);
}

/* A looping animation over 10^4 frames: keys every 0.5 s over a 2 s loop, slerp. The error
 * of the last 1000 frames must stay within 25 % of that of the first 1000 (they sample
 * slightly different times, since 2 s is not a whole number of 1/60 s frames) and within
 * 1/16 px; and with a frame time that divides the loop (1/64 s), frame 9984 = 78 loops
 * reproduces frame 0 bit for bit: nothing accumulates from frame to frame. */
static void test_loop_no_drift(void)
{
    enum { KEYS = 5 };
    static fxl_key_t keys[BONES][KEYS];
    fxl_track_t tracks[BONES];
    fxl_pose_t pose[BONES];
    static const double bends[KEYS] = { 0, 1, -0.6, 0.8, 0 };
    double early = 0, late = 0, block[10] = { 0 };
    q16_t dt = to_q16(1.0 / 60), dur = to_q16(2.0);
    uint32_t f;
    int i, k;
    for (i = 0; i < BONES; i++) {
        for (k = 0; k < KEYS; k++) {
            double q[4];
            bend_quat(i, bends[k], q);
            keys[i][k].time = to_q16(k * 0.5);
            keys[i][k].rot.w = to_q16(q[0]); keys[i][k].rot.x = to_q16(q[1]);
            keys[i][k].rot.y = to_q16(q[2]); keys[i][k].rot.z = to_q16(q[3]);
            keys[i][k].pos = q16_vec3(i ? to_q16(BONE_LEN) : 0, 0, 0);
        }
        tracks[i].keys = keys[i];
        tracks[i].count = KEYS;
        FXT_CHECK(fxl_track_check(&tracks[i]) == FXL_SKIN_OK);
    }
    for (f = 0; f < 10000; f++) {
        q16_t t = fxl_anim_loop_time(f, dt, dur);
        double e;
        FXT_CHECK(t >= 0 && t < dur);
        fxl_anim_sample(tracks, BONES, t, FXL_INTERP_SLERP, pose);
        e = skin_error(pose, &g_sk, NULL);
        if (e > block[f / 1000]) block[f / 1000] = e;
    }
    early = block[0];
    late = block[9];
    printf("  loop: max error per 1000 frames (px):");
    for (k = 0; k < 10; k++)
        printf(" %.4f", block[k]);
    printf("\n");
    /* the exact loop time: frame 10^4 - 1 is (9999 dt) mod 2 s, no accumulated drift */
    FXT_CHECK_EQ_I(fxl_anim_loop_time(9999, dt, dur), (q16_t)(((int64_t)9999 * dt) % dur));
    printf("  loop: max error frames 0-999 %.4f px, frames 9000-9999 %.4f px\n", early, late);
    FXT_CHECK_MSG(late <= early * 1.25 && late <= 1.0 / 16, "error grew: %.4f -> %.4f", early, late);
    {
        q16_mat4_t s0[BONES], s1[BONES];
        q16_t dt64 = Q16(1.0 / 64);
        fxl_anim_sample(tracks, BONES, fxl_anim_loop_time(0, dt64, dur), FXL_INTERP_SLERP, pose);
        fxl_skel_compose(&g_sk, pose, NULL, s0);
        for (f = 0; f < 9984; f += 37)   /* frames in between, as a player would run them */
            fxl_anim_sample(tracks, BONES, fxl_anim_loop_time(f, dt64, dur), FXL_INTERP_SLERP, pose);
        fxl_anim_sample(tracks, BONES, fxl_anim_loop_time(9984, dt64, dur), FXL_INTERP_SLERP, pose);
        fxl_skel_compose(&g_sk, pose, NULL, s1);
        FXT_CHECK(memcmp(s0, s1, sizeof s0) == 0);
    }
}

static void test_sample_keys(void)
{
    fxl_key_t keys[3];
    fxl_track_t tr = { keys, 3 };
    fxl_pose_t p;
    keys[0].time = 0; keys[0].rot = q16_quat_identity(); keys[0].pos = q16_vec3(0, 0, 0);
    keys[1].time = Q16(1); keys[1].rot = q16_quat_from_axis_angle(q16_vec3(0, 0, Q16_ONE), Q16_DEG(90));
    keys[1].pos = q16_vec3(Q16(2), 0, 0);
    keys[2].time = Q16(3); keys[2].rot = keys[1].rot; keys[2].pos = q16_vec3(Q16(2), Q16(4), 0);
    fxl_track_sample(&tr, Q16(0.5), FXL_INTERP_SLERP, &p);
    /* half of 90 degrees about z: w = cos 22.5, z = sin 22.5 */
    FXT_CHECK(abs(p.rot.w - to_q16(cos(PI / 8))) <= 4 && abs(p.rot.z - to_q16(sin(PI / 8))) <= 4);
    FXT_CHECK_EQ_I(p.pos.x, Q16(1));
    fxl_track_sample(&tr, Q16(0.5), FXL_INTERP_NLERP, &p);
    FXT_CHECK(abs(p.rot.w - to_q16(cos(PI / 8))) <= 4);   /* symmetric midpoint: nlerp = slerp */
    fxl_track_sample(&tr, Q16(2), FXL_INTERP_STEP, &p);
    FXT_CHECK_EQ_I(p.pos.y, 0);
    fxl_track_sample(&tr, Q16(2), FXL_INTERP_NLERP, &p);
    FXT_CHECK_EQ_I(p.pos.y, Q16(2));
    fxl_track_sample(&tr, -Q16(1), FXL_INTERP_NLERP, &p);   /* clamps */
    FXT_CHECK_EQ_I(p.rot.w, Q16_ONE);
    fxl_track_sample(&tr, Q16(10), FXL_INTERP_NLERP, &p);
    FXT_CHECK_EQ_I(p.pos.y, Q16(4));
    /* two keys 40000 s apart (more than q16 holds): halfway between them is halfway */
    keys[0].time = Q16(-20000); keys[1].time = Q16(20000); tr.count = 2;
    fxl_track_sample(&tr, 0, FXL_INTERP_NLERP, &p);
    FXT_CHECK_EQ_I(p.pos.x, Q16(1));
    fxl_track_sample(&tr, Q16(10000), FXL_INTERP_SLERP, &p);
    FXT_CHECK_EQ_I(p.pos.x, Q16(1.5));
    FXT_CHECK(abs(p.rot.w - to_q16(cos(PI / 4 * 0.75))) <= 4);
    tr.count = 3; keys[0].time = 0; keys[1].time = Q16(1);
    keys[2].time = Q16(1);   /* not increasing */
    FXT_CHECK(fxl_track_check(&tr) == FXL_SKIN_ERR_ARG);
}

/* Length of column c of the 3x3 part, in units of 1. */
static double col_len(const q16_mat4_t *m, int c)
{
    double x = from_q16(m->m[4 * c]), y = from_q16(m->m[4 * c + 1]), z = from_q16(m->m[4 * c + 2]);
    return sqrt(x * x + y * y + z * z);
}

/* A key quaternion 0.99 times a unit one (SET_BONES accepts 1 % off): the bone matrix is a
 * rotation all the same, the matrix of the normalized key, not one scaled by 0.98. Keys that
 * are unit within their rounding keep their bits. */
static void test_pose_not_unit(void)
{
    static const int8_t parent[2] = { -1, 0 };
    fxl_skeleton_t sk;
    fxl_key_t keys[2];
    fxl_track_t tr[2];
    fxl_pose_t pose[2];
    q16_mat4_t skin[2], expect;
    q16_quat_t unit;
    double l = sqrt(0.36 + 0.25 + 0.09 + 0.16);
    unsigned i, c, trial;
    unit.w = to_q16(0.6 / l); unit.x = to_q16(0.5 / l); unit.y = to_q16(-0.3 / l); unit.z = to_q16(0.4 / l);
    FXT_CHECK_EQ_I(fxl_skel_init(&sk, parent, 2, NULL), FXL_SKIN_OK);
    keys[0].time = 0;
    keys[0].rot.w = to_q16(0.99 * 0.6 / l); keys[0].rot.x = to_q16(0.99 * 0.5 / l);
    keys[0].rot.y = to_q16(0.99 * -0.3 / l); keys[0].rot.z = to_q16(0.99 * 0.4 / l);
    keys[0].pos = q16_vec3(Q16(1), Q16(2), -Q16(3));
    keys[1] = keys[0];
    keys[1].time = Q16(1);
    tr[0].keys = keys; tr[0].count = 1;   /* a static pose */
    tr[1].keys = keys; tr[1].count = 2;   /* sampled past its last key */
    fxl_track_sample(&tr[0], Q16(0.5), FXL_INTERP_SLERP, &pose[0]);
    fxl_track_sample(&tr[1], Q16(5), FXL_INTERP_NLERP, &pose[1]);
    FXT_CHECK_EQ_I(pose[1].rot.w, keys[0].rot.w);   /* handed on as stored */
    fxl_skel_compose(&sk, pose, NULL, skin);
    for (i = 0; i < 2; i++)
        for (c = 0; c < 3; c++)
            FXT_CHECK(fabs(col_len(&skin[i], c) - 1) <= 4.0 / 65536);
    q16_quat_to_mat4(&expect, q16_quat_normalize(keys[0].rot));
    expect.m[12] = keys[0].pos.x; expect.m[13] = keys[0].pos.y; expect.m[14] = keys[0].pos.z;
    for (c = 0; c < 16; c++)
        FXT_CHECK_EQ_I(skin[0].m[c], expect.m[c]);
    /* correctly rounded unit quaternions (and the one above) give q16_quat_to_mat4's bits */
    srand(7);
    for (trial = 0; trial < 20000; trial++) {
        double q[4], n = 0;
        q16_mat4_t a;
        for (c = 0; c < 4; c++) {
            q[c] = (double)rand() / RAND_MAX * 2 - 1;
            n += q[c] * q[c];
        }
        if (n < 1e-6)
            continue;
        n = sqrt(n);
        if (trial == 0) {
            pose[0].rot = unit;
        } else {
            pose[0].rot.w = to_q16(q[0] / n); pose[0].rot.x = to_q16(q[1] / n);
            pose[0].rot.y = to_q16(q[2] / n); pose[0].rot.z = to_q16(q[3] / n);
        }
        fxl_pose_to_mat4(&a, &pose[0]);
        q16_quat_to_mat4(&expect, pose[0].rot);
        expect.m[12] = pose[0].pos.x; expect.m[13] = pose[0].pos.y; expect.m[14] = pose[0].pos.z;
        if (memcmp(&a, &expect, sizeof a) != 0) {
            FXT_CHECK(memcmp(&a, &expect, sizeof a) == 0);
            break;
        }
    }
}

static void test_weights_load(void)
{
    fxl_skin_weights_t w;
    uint8_t bone[4] = { 3, 1, 2, 0 };
    uint8_t w8[4] = { 100, 100, 55, 0 };
    uint16_t w16[4] = { 30000, 20000, 15535, 0 };
    unsigned i, trial;
    FXT_CHECK(fxl_skin_load_u8(&w, bone, w8, 4) == FXL_SKIN_OK);
    FXT_CHECK_EQ_I(fxl_skin_weight(&w, 0) + fxl_skin_weight(&w, 1) + fxl_skin_weight(&w, 2)
                   + fxl_skin_weight(&w, 3), 65536);
    FXT_CHECK_EQ_I(w.count, 3);
    FXT_CHECK(w.bone[2] == 2);   /* the 55 weight sorts last */
    FXT_CHECK(fxl_skin_load_u16(&w, bone, w16, 4) == FXL_SKIN_OK);
    FXT_CHECK_EQ_I(w.bone[0], 3);
    /* a single bone with full weight: implied weight one, count 1 */
    {
        uint8_t one[4] = { 0, 255, 0, 0 }, b[4] = { 9, 5, 9, 9 };
        FXT_CHECK(fxl_skin_load_u8(&w, b, one, 6) == FXL_SKIN_OK);
        FXT_CHECK_EQ_I(w.count, 1);
        FXT_CHECK_EQ_I(w.bone[0], 5);
        FXT_CHECK_EQ_I(fxl_skin_weight(&w, 0), 65536);
    }
    /* random weights within rounding of one always normalize to exactly one */
    for (trial = 0; trial < 20000; trial++) {
        uint8_t ww[4], bb[4] = { 0, 1, 2, 3 };
        int s = 0, target = 253 + (int)(trial % 5);
        uint32_t tot = 0;
        for (i = 0; i < 3; i++) {
            ww[i] = (uint8_t)((trial * 7919u + i * 104729u) % (unsigned)(target - s + 1) / (i + 1));
            s += ww[i];
        }
        ww[3] = (uint8_t)(target - s);
        FXT_CHECK(fxl_skin_load_u8(&w, bb, ww, 4) == FXL_SKIN_OK);
        for (i = 0; i < 4; i++)
            tot += fxl_skin_weight(&w, i);
        FXT_CHECK_EQ_I(tot, 65536);
        for (i = 1; i < 4; i++)
            FXT_CHECK(fxl_skin_weight(&w, i) <= fxl_skin_weight(&w, i - 1));
    }
    /* errors */
    {
        uint8_t lo[4] = { 100, 100, 52, 0 }, hi[4] = { 100, 100, 58, 0 }, zero[4] = { 0, 0, 0, 0 };
        uint8_t bad_bone[4] = { 0, 1, 7, 0 };
        FXT_CHECK_EQ_I(fxl_skin_load_u8(&w, bone, lo, 4), FXL_SKIN_ERR_WEIGHTS);
        FXT_CHECK_EQ_I(fxl_skin_load_u8(&w, bone, hi, 4), FXL_SKIN_ERR_WEIGHTS);
        FXT_CHECK_EQ_I(fxl_skin_load_u8(&w, bone, zero, 4), FXL_SKIN_ERR_WEIGHTS);
        FXT_CHECK_EQ_I(fxl_skin_load_u8(&w, bad_bone, w8, 4), FXL_SKIN_ERR_BONE);
        FXT_CHECK_EQ_I(fxl_skin_load_u8(&w, bone, w8, 3), FXL_SKIN_ERR_BONE);   /* bone 3 */
        bad_bone[2] = 3;
        w8[2] = 0; w8[1] = 155;   /* out-of-range bone with zero weight is fine */
        FXT_CHECK_EQ_I(fxl_skin_load_u8(&w, bad_bone, w8, 3), FXL_SKIN_OK);
        FXT_CHECK(strcmp(fxl_skin_status_str(FXL_SKIN_ERR_WEIGHTS), "skin weights do not sum to one") == 0);
    }
}

static void test_hierarchy_errors(void)
{
    fxl_skeleton_t s;
    int8_t cyc[4] = { -1, 2, 3, 1 }, self[2] = { -1, 1 }, range[3] = { -1, 0, 3 }, neg[2] = { -2, 0 };
    int8_t noroot[3] = { 1, 2, 0 }, big[FXL_SKIN_MAX_BONES + 1];
    int8_t shuffled[5] = { 3, 0, -1, 2, 1 };   /* children before parents */
    unsigned i, j;
    FXT_CHECK_EQ_I(fxl_skel_init(&s, cyc, 4, NULL), FXL_SKIN_ERR_CYCLE);
    FXT_CHECK_EQ_I(fxl_skel_init(&s, self, 2, NULL), FXL_SKIN_ERR_CYCLE);
    FXT_CHECK_EQ_I(fxl_skel_init(&s, noroot, 3, NULL), FXL_SKIN_ERR_CYCLE);
    FXT_CHECK_EQ_I(fxl_skel_init(&s, range, 3, NULL), FXL_SKIN_ERR_PARENT);
    FXT_CHECK_EQ_I(fxl_skel_init(&s, neg, 2, NULL), FXL_SKIN_ERR_PARENT);
    for (i = 0; i < sizeof big; i++) big[i] = (int8_t)((int)i - 1);
    FXT_CHECK_EQ_I(fxl_skel_init(&s, big, (uint8_t)sizeof big, NULL), FXL_SKIN_ERR_COUNT);
    FXT_CHECK_EQ_I(fxl_skel_init(&s, big, 0, NULL), FXL_SKIN_ERR_ARG);
    FXT_CHECK_EQ_I(fxl_skel_init(&s, shuffled, 5, NULL), FXL_SKIN_OK);
    /* the order puts every parent before its children */
    for (i = 0; i < 5; i++) {
        int b = s.order[i], p = shuffled[b];
        if (p >= 0) {
            unsigned pos = 0;
            while (s.order[pos] != p) pos++;
            FXT_CHECK(pos < i);
        }
    }
    /* composing the shuffled hierarchy equals composing by hand */
    {
        fxl_pose_t pose[5];
        q16_mat4_t world[5], l, expect;
        int chain[5] = { 2, 3, 0, 1, 4 };   /* root 2 -> 3 -> 0 -> 1 -> 4 */
        for (i = 0; i < 5; i++) {
            pose[i].rot = q16_quat_from_axis_angle(q16_vec3(Q16(0.3), Q16_ONE, Q16(i * 0.2)), Q16_DEG(17) * (i + 1));
            pose[i].pos = q16_vec3(Q16(i * 0.5), Q16(1), -Q16(0.25));
        }
        fxl_skel_compose(&s, pose, world, NULL);
        q16_mat4_identity(&expect);
        for (i = 0; i < 5; i++) {
            fxl_pose_to_mat4(&l, &pose[chain[i]]);
            q16_mat4_mul(&expect, &expect, &l);
            for (j = 0; j < 16; j++)
                FXT_CHECK_EQ_I(world[chain[i]].m[j], expect.m[j]);
        }
    }
}

/* A count past the four slots (which fxl_skin_check refuses) blends the four slots and
 * reads nothing past them: the ASan build would report a read past the weights. */
static void test_blend_count_past_the_slots(void)
{
    q16_mat4_t bones[4], a, b;
    fxl_skin_weights_t w;
    unsigned i, e;
    for (i = 0; i < 4; i++) {
        q16_mat4_identity(&bones[i]);
        bones[i].m[12] = Q16(1) * (q16_t)(i + 1);
    }
    memset(&w, 0, sizeof w);
    for (i = 0; i < 4; i++)
        w.bone[i] = (uint8_t)i;
    w.w[0] = 16384; w.w[1] = 8192; w.w[2] = 4096;
    w.count = 4;
    fxl_skin_blend(&a, bones, &w);
    w.count = 200;
    fxl_skin_blend(&b, bones, &w);
    for (e = 0; e < 16; e++)
        FXT_CHECK_EQ_I(a.m[e], b.m[e]);
    FXT_CHECK_EQ_I(fxl_skin_weight(&w, 3), 4096);
}

static void test_skin_blend_paths(void)
{
    /* identical bone matrices: the blend is the matrix itself; one-bone path skips blending */
    q16_mat4_t bones[3], b;
    fxl_skin_weights_t w;
    uint8_t bone[4] = { 0, 1, 2, 0 }, w8[4] = { 85, 85, 85, 0 }, one[4] = { 255, 0, 0, 0 };
    q16_vec3_t p = q16_vec3(Q16(1.5), -Q16(2), Q16(0.75)), r1, r2, n = q16_vec3(0, Q16_ONE, 0), nn;
    unsigned i;
    q16_mat4_rotate_axis(&bones[0], q16_vec3(Q16(1), Q16(2), Q16(3)), Q16_DEG(40));
    bones[0].m[12] = Q16(3); bones[0].m[13] = -Q16(1); bones[0].m[14] = Q16(0.5);
    bones[1] = bones[0]; bones[2] = bones[0];
    FXT_CHECK(fxl_skin_load_u8(&w, bone, w8, 3) == FXL_SKIN_OK);
    fxl_skin_blend(&b, bones, &w);
    for (i = 0; i < 16; i++)
        FXT_CHECK_EQ_I(b.m[i], bones[0].m[i]);
    r1 = fxl_skin_vertex(bones, &w, p, &n, &nn);
    FXT_CHECK(fxl_skin_load_u8(&w, bone, one, 3) == FXL_SKIN_OK);
    r2 = fxl_skin_vertex(bones, &w, p, NULL, NULL);
    FXT_CHECK_EQ_I(r1.x, r2.x);
    FXT_CHECK_EQ_I(r1.y, r2.y);
    FXT_CHECK_EQ_I(r1.z, r2.z);
    FXT_CHECK(abs(q16_vec3_length(nn) - Q16_ONE) <= 2);
    /* A weight left in a slot past count (here 30000 in slot 2 of a two-slot entry) is not
     * read: it came off bone[0]'s weight while bone[2] was not blended, and the vertex went
     * to 0.54 of its place. The bones agree, so the blend is the bone matrix itself. */
    {
        fxl_skin_weights_t two;
        fxl_skin_t sk;
        memset(&two, 0, sizeof two);
        two.bone[0] = 0; two.bone[1] = 1; two.bone[2] = 2;
        two.w[0] = 16384; two.w[1] = 30000;
        two.count = 2;
        FXT_CHECK_EQ_I(fxl_skin_weight(&two, 0), 65536 - 16384);
        FXT_CHECK_EQ_I(fxl_skin_weight(&two, 2), 0);
        fxl_skin_blend(&b, bones, &two);
        for (i = 0; i < 16; i++)
            FXT_CHECK_EQ_I(b.m[i], bones[0].m[i]);
        r1 = fxl_skin_vertex(bones, &two, p, NULL, NULL);
        r2 = q16_mat4_transform_point(&bones[0], p);
        FXT_CHECK_EQ_I(r1.x, r2.x);
        FXT_CHECK_EQ_I(r1.y, r2.y);
        FXT_CHECK_EQ_I(r1.z, r2.z);
        sk.weights = &two; sk.bones = bones; sk.vertex_count = 1; sk.bone_count = 2;
        FXT_CHECK_EQ_I(fxl_skin_check(&sk), FXL_SKIN_OK);   /* bone[2] is not in use */
        two.w[0] = 40000; two.count = 4; two.w[2] = 1;   /* in use: 70001 > one */
        FXT_CHECK_EQ_I(fxl_skin_check(&sk), FXL_SKIN_ERR_WEIGHTS);
    }
    /* fxl_skin_check catches a bone index beyond the skin's matrices */
    {
        fxl_skin_weights_t ws[2];
        fxl_skin_t sk;
        ws[0] = w; ws[1] = w;
        sk.weights = ws; sk.bones = bones; sk.vertex_count = 2; sk.bone_count = 3;
        FXT_CHECK_EQ_I(fxl_skin_check(&sk), FXL_SKIN_OK);
        ws[1].bone[0] = 3;
        FXT_CHECK_EQ_I(fxl_skin_check(&sk), FXL_SKIN_ERR_BONE);
    }
}

int main(void)
{
    camera_init();
    arm_init();
    FXT_CHECK(fxl_skel_init(&g_sk, g_parent, BONES, g_inv_bind) == FXL_SKIN_OK);
    FXT_RUN(test_weights_load);
    FXT_RUN(test_hierarchy_errors);
    FXT_RUN(test_skin_blend_paths);
    FXT_RUN(test_blend_count_past_the_slots);
    FXT_RUN(test_sample_keys);
    FXT_RUN(test_pose_not_unit);
    FXT_RUN(test_arm_bend);
    FXT_RUN(test_loop_no_drift);
    return fxt_done("skin");
}
