/* The skinning and picking benchmark, the same code on the host (callgrind, through
 * bench_anim_host.c) and on Cortex-M0/M3 (unicorn, tests/bench/bench_anim.py calls these
 * functions by name). Integer-only setup, so every build measures the same data.
 *
 *   bench_anim_setup()             builds the data below; returns a checksum
 *   bench_skin(bones, n)           skins n vertices (position and unit normal) with 1, 2 or
 *                                  4 bones per vertex
 *   bench_skin_raw(bones, n)       the same as the renderer's vertex stage calls it (the
 *                                  normal is normalized later, after the normal matrix)
 *   bench_pick(flags, n)           n one-shot picks (fxl_pick: inverse view-projection and
 *                                  object inverses included, as for one touch) on a scene of
 *                                  10 spheres, 1000 triangles; flags 1 = no sphere rejection
 *   bench_pick_prepared(flags, n)  the same with fxl_pick_prepare once, then fxl_pick_at */
#include "fixel/pick.h"
#include "fixel/skin.h"

#define BA_NV 64
#define BA_BONES 8
#define BA_SPHERES 10
#define BA_RINGS 6
#define BA_SEGS 10
#define BA_SV (2 + (BA_RINGS - 1) * BA_SEGS)               /* 52 vertices */
#define BA_ST (2 * BA_SEGS + 2 * BA_SEGS * (BA_RINGS - 2)) /* 100 triangles */

static q16_mat4_t ba_bones[BA_BONES];
static fxl_skin_weights_t ba_w[3][BA_NV];
static q16_vec3_t ba_pos[BA_NV], ba_nrm[BA_NV], ba_out_p[BA_NV], ba_out_n[BA_NV];

static q16_vec3_t ba_sp_pos[BA_SV];
static uint16_t ba_sp_idx[3 * BA_ST];
static fxl_mesh_t ba_mesh;
static fxl_material_t ba_mat;
static fxl_object_t ba_objs[BA_SPHERES];
static fxl_scene_t ba_scene;
static fxl_pick_obj_t ba_pobjs[BA_SPHERES];
static uint32_t ba_seed;   /* set by bench_anim_setup: the counter calls functions without
                             * running the startup code, so .data is not initialized */

static uint32_t ba_rand(void)
{
    ba_seed = ba_seed * 1103515245u + 12345u;
    return ba_seed >> 8;
}

/* Three values in order (the order in which function arguments are evaluated is not fixed,
 * and every build must draw the same numbers). */
static q16_vec3_t ba_rand3(uint32_t mask, q16_t offset)
{
    q16_t x = (q16_t)(ba_rand() & mask) - offset;
    q16_t y = (q16_t)(ba_rand() & mask) - offset;
    q16_t z = (q16_t)(ba_rand() & mask) - offset;
    return q16_vec3(x, y, z);
}

static void ba_sphere(void)
{
    int i, j, n = 0, t = 0;
    ba_sp_pos[n++] = q16_vec3(0, Q16_ONE, 0);
    for (i = 1; i < BA_RINGS; i++)
        for (j = 0; j < BA_SEGS; j++) {
            q16_t st, ct, sp, cp;
            q16_sincos((q16_angle_t)(Q16_TURN_HALF / BA_RINGS * (uint32_t)i), &st, &ct);
            q16_sincos((q16_angle_t)(0xFFFFFFFFu / BA_SEGS * (uint32_t)j), &sp, &cp);
            ba_sp_pos[n++] = q16_vec3(q16_mul(st, cp), ct, q16_mul(st, sp));
        }
    ba_sp_pos[n++] = q16_vec3(0, -Q16_ONE, 0);
    for (j = 0; j < BA_SEGS; j++) {
        int j1 = (j + 1) % BA_SEGS, last = 1 + (BA_RINGS - 2) * BA_SEGS;
        ba_sp_idx[t++] = 0; ba_sp_idx[t++] = (uint16_t)(1 + j1); ba_sp_idx[t++] = (uint16_t)(1 + j);
        ba_sp_idx[t++] = (uint16_t)(last + j); ba_sp_idx[t++] = (uint16_t)(last + j1);
        ba_sp_idx[t++] = (uint16_t)(BA_SV - 1);
    }
    for (i = 1; i < BA_RINGS - 1; i++)
        for (j = 0; j < BA_SEGS; j++) {
            int j1 = (j + 1) % BA_SEGS, a = 1 + (i - 1) * BA_SEGS, b = 1 + i * BA_SEGS;
            ba_sp_idx[t++] = (uint16_t)(a + j); ba_sp_idx[t++] = (uint16_t)(a + j1);
            ba_sp_idx[t++] = (uint16_t)(b + j1);
            ba_sp_idx[t++] = (uint16_t)(a + j); ba_sp_idx[t++] = (uint16_t)(b + j1);
            ba_sp_idx[t++] = (uint16_t)(b + j);
        }
    ba_mesh.positions = ba_sp_pos;
    ba_mesh.indices = ba_sp_idx;
    ba_mesh.vertex_count = BA_SV;
    ba_mesh.tri_count = BA_ST;
    ba_mesh.bound_center = q16_vec3(0, 0, 0);
    ba_mesh.bound_radius = Q16_ONE + 64;
}

int bench_anim_setup(void)
{
    int i, k;
    uint32_t sum = 0;
    ba_seed = 12345;
    for (i = 0; i < BA_BONES; i++) {
        q16_vec3_t axis = ba_rand3(0xFFFF, 0), t;
        axis.y = Q16_ONE;
        q16_mat4_rotate_axis(&ba_bones[i], axis, (q16_angle_t)(ba_rand() << 8));
        t = ba_rand3(0x3FFFF, 0x20000);
        ba_bones[i].m[12] = t.x;
        ba_bones[i].m[13] = t.y;
        ba_bones[i].m[14] = t.z;
    }
    for (i = 0; i < BA_NV; i++) {
        uint8_t b[4], w1[4] = { 255, 0, 0, 0 }, w2[4] = { 160, 95, 0, 0 }, w4[4] = { 100, 70, 50, 35 };
        for (k = 0; k < 4; k++)
            b[k] = (uint8_t)((i + 3 * k) % BA_BONES);
        ba_pos[i] = ba_rand3(0x3FFFF, 0x20000);
        ba_nrm[i] = ba_rand3(0xFFFF, 0x8000);
        ba_nrm[i].z = Q16_HALF;
        ba_nrm[i] = q16_vec3_normalize(ba_nrm[i]);
        sum += (uint32_t)(fxl_skin_load_u8(&ba_w[0][i], b, w1, BA_BONES) == FXL_SKIN_OK);
        sum += (uint32_t)(fxl_skin_load_u8(&ba_w[1][i], b, w2, BA_BONES) == FXL_SKIN_OK);
        sum += (uint32_t)(fxl_skin_load_u8(&ba_w[2][i], b, w4, BA_BONES) == FXL_SKIN_OK);
    }
    ba_sphere();
    ba_mat.state.cull = FXL_CULL_BACK;
    ba_mat.state.depth_test = 1;
    for (i = 0; i < BA_SPHERES; i++) {
        q16_mat4_t t, s;
        q16_mat4_translate(&t, (q16_t)((i % 5) * Q16(1.2)) - Q16(2.4), (i / 5) ? Q16(0.7) : -Q16(0.7), -Q16(6));
        q16_mat4_scale(&s, Q16(0.5), Q16(0.5), Q16(0.5));
        q16_mat4_mul(&ba_objs[i].model, &t, &s);
        ba_objs[i].mesh = &ba_mesh;
        ba_objs[i].material = &ba_mat;
        ba_objs[i].skin = 0;
    }
    ba_scene.objects = ba_objs;
    ba_scene.object_count = BA_SPHERES;
    q16_mat4_identity(&ba_scene.camera.view);
    q16_mat4_perspective(&ba_scene.camera.proj, Q16_DEG(60), Q16(320.0 / 240.0), Q16(0.5), Q16(50));
    return (int)sum;
}

uint32_t bench_skin(uint32_t bones, uint32_t n)
{
    const fxl_skin_weights_t *w = ba_w[bones >= 4 ? 2 : bones >= 2 ? 1 : 0];
    uint32_t i, sum = 0;
    for (i = 0; i < n && i < BA_NV; i++) {
        ba_out_p[i] = fxl_skin_vertex(ba_bones, &w[i], ba_pos[i], &ba_nrm[i], &ba_out_n[i]);
        sum += (uint32_t)ba_out_p[i].x ^ (uint32_t)ba_out_n[i].y;
    }
    return sum;
}

/* As the renderer skins: the normal is renormalized later, after the normal matrix. */
uint32_t bench_skin_raw(uint32_t bones, uint32_t n)
{
    const fxl_skin_weights_t *w = ba_w[bones >= 4 ? 2 : bones >= 2 ? 1 : 0];
    uint32_t i, sum = 0;
    for (i = 0; i < n && i < BA_NV; i++) {
        ba_out_p[i] = fxl_skin_vertex_raw(ba_bones, &w[i], ba_pos[i], &ba_nrm[i], &ba_out_n[i]);
        sum += (uint32_t)ba_out_p[i].x ^ (uint32_t)ba_out_n[i].y;
    }
    return sum;
}

/* Pixel k of a 8 x 4 grid over the part of the screen the spheres cover, plus a jitter. */
static void ba_pixel(uint32_t k, int *x, int *y)
{
    *x = (int)(40 + (k % 8) * 30 + (k * 7) % 13);
    *y = (int)(70 + ((k / 8) % 4) * 30 + (k * 5) % 11);
}

uint32_t bench_pick(uint32_t flags, uint32_t n)
{
    uint32_t k, hits = 0;
    for (k = 0; k < n; k++) {
        fxl_pick_hit_t h;
        int x, y;
        ba_pixel(k, &x, &y);
        if (fxl_pick(&ba_scene, 320, 240, x, y, flags, &h) == FXL_OK && h.object >= 0)
            hits += 1u + ((uint32_t)h.object << 8);
    }
    return hits;
}

uint32_t bench_pick_prepared(uint32_t flags, uint32_t n)
{
    fxl_pick_ctx_t ctx;
    uint32_t k, hits = 0;
    if (fxl_pick_prepare(&ctx, &ba_scene, 320, 240, ba_pobjs) != FXL_OK)
        return 0xFFFFFFFFu;
    for (k = 0; k < n; k++) {
        fxl_pick_hit_t h;
        int x, y;
        ba_pixel(k, &x, &y);
        if (fxl_pick_at(&ctx, x, y, flags, &h) == FXL_OK && h.object >= 0)
            hits += 1u + ((uint32_t)h.object << 8);
    }
    return hits;
}
