/* Scenes made for the benchmark goals, generated in Q16.16 (no float), so that the host
 * program and the Cortex-M image build them identically:
 *   large12   12 large Gouraud triangles, depth-tested, covering half the screen (a centred
 *             rectangle of 1/2 the screen area in 6 tiles, at slightly different depths)
 *   tris8000  8,000 Gouraud triangles, depth-tested: a rolling 100 x 40 grid filling the view
 *   lit1000   1,000 lit (diffuse + ambient) Gouraud triangles, depth-tested, back-face culled:
 *             four overlapping spheres of 250 triangles
 *   move      the small-moving-object benchmark: a static background that covers the whole
 *             screen with real geometry (a shaded floor of 240 and a back wall of 144 Gouraud
 *             triangles, depth-tested) and a small Gouraud cube (about 1/20 of the screen
 *             width) in front of it; frame n moves the cube by a few pixels
 *   moveclear the same cube over the cleared background (no background geometry) */
#include "bench_scenes.h"

#include <string.h>

#define GRID_W 100
#define GRID_H 40
#define SPH_STACKS 6
#define SPH_SLICES 25
#define SPH_VERTS ((SPH_STACKS + 1) * (SPH_SLICES + 1))
#define SPH_TRIS (2 * SPH_SLICES * (SPH_STACKS - 1))

/* One pool shared by the generated scenes (only one is built at a time). */
static q16_vec3_t g_pos[(GRID_W + 1) * (GRID_H + 1)];
static q16_vec3_t g_nrm[(GRID_W + 1) * (GRID_H + 1)];
static fxl_color_t g_col[(GRID_W + 1) * (GRID_H + 1)];
static uint16_t g_idx[3 * 2 * GRID_W * GRID_H];
static fxl_mesh_t g_mesh[4];
static fxl_object_t g_obj[4];
static fxl_material_t g_mat[4];
static fxl_light_t g_light[2];

static const fxl_state_t depth_gouraud = { 1, 1, FXL_CULL_NONE, FXL_SHADE_GOURAUD, FXL_PERSP_EXACT };
static const fxl_state_t depth_lit = { 1, 1, FXL_CULL_BACK, FXL_SHADE_LIT, FXL_PERSP_EXACT };

static fxl_color_t hue(uint32_t i)
{
    static const fxl_color_t c[7] = { 0xE04030u, 0x40C050u, 0x3060E0u, 0xE0C030u,
                                      0xC040C0u, 0x30C0C0u, 0xF0F0F0u };
    return c[i % 7u];
}

static void camera(fxl_scene_t *s, uint16_t w, uint16_t h, q16_vec3_t eye, q16_vec3_t at)
{
    q16_mat4_look_at(&s->camera.view, eye, at, q16_vec3(0, Q16_ONE, 0));
    q16_mat4_perspective(&s->camera.proj, Q16_DEG(60), q16_div(q16_from_int(w), q16_from_int(h)),
                         Q16(0.5), Q16(100.0));
}

/* Screen-aligned tiles at distance d in front of an identity camera: with fovy 60 the view
 * half-height at distance d is d * tan(30 deg) = 0.57735 d. */
static void build_large12(fxl_scene_t *s, uint16_t w, uint16_t h)
{
    const q16_t d = Q16(4.0);
    q16_t half_h = q16_mul(d, Q16(0.577350269));
    q16_t half_w = q16_mul(half_h, q16_div(q16_from_int(w), q16_from_int(h)));
    /* Each side scaled by sqrt(1/2), enlarged 2.6% for the tilt: 1/2 of the screen is covered. */
    q16_t rw = q16_mul(half_w, Q16(0.7253)), rh = q16_mul(half_h, Q16(0.7253));
    int i, j, n = 0, t = 0;
    for (j = 0; j <= 2; j++)
        for (i = 0; i <= 3; i++) {
            g_pos[n].x = -rw + (q16_t)(((int64_t)2 * rw * i) / 3);
            g_pos[n].y = -rh + (q16_t)(((int64_t)2 * rh * j) / 2);
            /* a gentle tilt so the depth varies across every triangle */
            g_pos[n].z = -d - (q16_t)(i * Q16(0.05)) - (q16_t)(j * Q16(0.03));
            g_col[n] = hue((uint32_t)(n * 3 + 1));
            n++;
        }
    for (j = 0; j < 2; j++)
        for (i = 0; i < 3; i++) {
            uint16_t a = (uint16_t)(j * 4 + i), b = (uint16_t)(a + 1), c = (uint16_t)(a + 4),
                     e = (uint16_t)(a + 5);
            g_idx[t++] = a; g_idx[t++] = b; g_idx[t++] = e;   /* counter-clockwise, y up */
            g_idx[t++] = a; g_idx[t++] = e; g_idx[t++] = c;
        }
    memset(&g_mesh[0], 0, sizeof g_mesh[0]);
    g_mesh[0].positions = g_pos;
    g_mesh[0].colors = g_col;
    g_mesh[0].indices = g_idx;
    g_mesh[0].vertex_count = (uint16_t)n;
    g_mesh[0].tri_count = 12;
    fxl_mesh_compute_bounds(&g_mesh[0]);
    g_mat[0].color = 0xFFFFFFu;
    g_mat[0].state = depth_gouraud;
    q16_mat4_identity(&g_obj[0].model);
    g_obj[0].mesh = &g_mesh[0];
    g_obj[0].material = &g_mat[0];
    s->objects = g_obj;
    s->object_count = 1;
    q16_mat4_identity(&s->camera.view);
    q16_mat4_perspective(&s->camera.proj, Q16_DEG(60), q16_div(q16_from_int(w), q16_from_int(h)),
                         Q16(0.5), Q16(100.0));
}

/* A GRID_W x GRID_H grid with a rolling height, seen from above at an angle. */
static void build_tris8000(fxl_scene_t *s, uint16_t w, uint16_t h)
{
    int i, j, n = 0, t = 0;
    for (j = 0; j <= GRID_H; j++)
        for (i = 0; i <= GRID_W; i++) {
            q16_t sx, sy, cx, cy;
            q16_sincos((q16_angle_t)(i * 0x04000000u), &sx, &cx);
            q16_sincos((q16_angle_t)(j * 0x06000000u), &sy, &cy);
            g_pos[n].x = (q16_t)((i - GRID_W / 2) * Q16(0.12));
            g_pos[n].z = (q16_t)((j - GRID_H / 2) * Q16(0.15));
            g_pos[n].y = q16_mul(q16_mul(sx, cy), Q16(0.35));
            g_col[n] = hue((uint32_t)(i / 4 + j / 3));
            n++;
        }
    for (j = 0; j < GRID_H; j++)
        for (i = 0; i < GRID_W; i++) {
            uint16_t a = (uint16_t)(j * (GRID_W + 1) + i), b = (uint16_t)(a + 1),
                     c = (uint16_t)(a + GRID_W + 1), e = (uint16_t)(c + 1);
            /* the grid lies in x-z; seen from +y these are counter-clockwise */
            g_idx[t++] = a; g_idx[t++] = c; g_idx[t++] = b;
            g_idx[t++] = b; g_idx[t++] = c; g_idx[t++] = e;
        }
    memset(&g_mesh[0], 0, sizeof g_mesh[0]);
    g_mesh[0].positions = g_pos;
    g_mesh[0].colors = g_col;
    g_mesh[0].indices = g_idx;
    g_mesh[0].vertex_count = (uint16_t)n;
    g_mesh[0].tri_count = (uint16_t)(t / 3);
    fxl_mesh_compute_bounds(&g_mesh[0]);
    g_mat[0].color = 0xFFFFFFu;
    g_mat[0].state = depth_gouraud;
    q16_mat4_identity(&g_obj[0].model);
    g_obj[0].mesh = &g_mesh[0];
    g_obj[0].material = &g_mat[0];
    s->objects = g_obj;
    s->object_count = 1;
    camera(s, w, h, q16_vec3(Q16(0.3), Q16(4.2), Q16(5.0)), q16_vec3(0, Q16(-0.4), Q16(0.2)));
}

/* Unit UV sphere with SPH_STACKS x SPH_SLICES quads (pole rows are triangles). */
static void sphere_mesh(fxl_mesh_t *m)
{
    int i, j, n = 0, t = 0;
    for (j = 0; j <= SPH_STACKS; j++) {
        q16_t sp, cp;
        q16_sincos((q16_angle_t)(((uint64_t)j << 31) / SPH_STACKS), &sp, &cp);   /* 0..pi */
        for (i = 0; i <= SPH_SLICES; i++) {
            q16_t st, ct;
            q16_sincos((q16_angle_t)(((uint64_t)i << 32) / SPH_SLICES), &st, &ct);
            g_nrm[n] = q16_vec3(q16_mul(sp, ct), cp, q16_mul(-sp, st));
            g_pos[n] = g_nrm[n];
            g_col[n] = hue((uint32_t)(i / 5 + j));
            n++;
        }
    }
    for (j = 0; j < SPH_STACKS; j++)
        for (i = 0; i < SPH_SLICES; i++) {
            uint16_t a = (uint16_t)(j * (SPH_SLICES + 1) + i), b = (uint16_t)(a + 1),
                     c = (uint16_t)(a + SPH_SLICES + 1), e = (uint16_t)(c + 1);
            if (j != 0) { g_idx[t++] = a; g_idx[t++] = c; g_idx[t++] = b; }
            if (j != SPH_STACKS - 1) { g_idx[t++] = b; g_idx[t++] = c; g_idx[t++] = e; }
        }
    memset(m, 0, sizeof *m);
    m->positions = g_pos;
    m->normals = g_nrm;
    m->colors = g_col;
    m->indices = g_idx;
    m->vertex_count = (uint16_t)n;
    m->tri_count = (uint16_t)(t / 3);
    fxl_mesh_compute_bounds(m);
}

static void lights(fxl_scene_t *s)
{
    g_light[0].dir = q16_vec3_normalize(q16_vec3(Q16(0.5), Q16(0.7), Q16(0.5)));
    g_light[0].color = 0xFFFFFFu;
    s->lights = g_light;
    s->light_count = 1;
    s->ambient = 0x303030u;
}

static void build_lit1000(fxl_scene_t *s, uint16_t w, uint16_t h)
{
    static const q16_t place[4][4] = {   /* x, y, z, radius */
        { Q16(-0.9), Q16(0.3), Q16(-0.5), Q16(0.9) },
        { Q16(0.8), Q16(0.4), Q16(-1.2), Q16(1.0) },
        { Q16(0.1), Q16(-0.6), Q16(0.3), Q16(0.8) },
        { Q16(-0.2), Q16(0.9), Q16(-2.0), Q16(1.1) },
    };
    int k;
    sphere_mesh(&g_mesh[0]);
    for (k = 0; k < 4; k++) {
        q16_mat4_t sc;
        q16_mat4_translate(&g_obj[k].model, place[k][0], place[k][1], place[k][2]);
        q16_mat4_scale(&sc, place[k][3], place[k][3], place[k][3]);
        q16_mat4_mul(&g_obj[k].model, &g_obj[k].model, &sc);
        g_mat[k].color = hue((uint32_t)k);
        g_mat[k].state = depth_lit;
        g_obj[k].mesh = &g_mesh[0];
        g_obj[k].material = &g_mat[k];
    }
    s->objects = g_obj;
    s->object_count = 4;
    lights(s);
    camera(s, w, h, q16_vec3(Q16(0.4), Q16(0.6), Q16(4.6)), q16_vec3(0, Q16(0.1), Q16(-0.5)));
}

static const q16_vec3_t cube_v[8] = {
    { -Q16_ONE, -Q16_ONE, -Q16_ONE }, { Q16_ONE, -Q16_ONE, -Q16_ONE },
    { Q16_ONE, Q16_ONE, -Q16_ONE },   { -Q16_ONE, Q16_ONE, -Q16_ONE },
    { -Q16_ONE, -Q16_ONE, Q16_ONE },  { Q16_ONE, -Q16_ONE, Q16_ONE },
    { Q16_ONE, Q16_ONE, Q16_ONE },    { -Q16_ONE, Q16_ONE, Q16_ONE },
};
static const uint16_t cube_i[36] = {
    4, 5, 6, 4, 6, 7,   1, 0, 3, 1, 3, 2,   0, 4, 7, 0, 7, 3,
    5, 1, 2, 5, 2, 6,   7, 6, 2, 7, 2, 3,   0, 1, 5, 0, 5, 4,
};
static uint16_t g_w, g_h;
static int g_cube;   /* index of the moving cube in g_obj */

#define FLOOR_NX 12
#define FLOOR_NZ 10
#define WALL_NX 12
#define WALL_NY 6
#define BG_WALL_Z (-Q16(12.0))

/* An nx x ny grid of quads from corner o along edges ex and ey (2 triangles a quad,
 * counter-clockwise seen from the side ex x ey points to); per-vertex colours alternate between
 * two tints and darken with the step k (distance), so Gouraud shading varies across every
 * triangle. Returns the number of vertices used. */
static int grid(q16_vec3_t *pos, fxl_color_t *col, uint16_t *idx, int nx, int ny, q16_vec3_t o,
                q16_vec3_t ex, q16_vec3_t ey, fxl_color_t a, fxl_color_t b, int dark_along_y)
{
    int i, j, n = 0, t = 0;
    for (j = 0; j <= ny; j++)
        for (i = 0; i <= nx; i++) {
            fxl_color_t c = ((i + j) & 1) ? a : b;
            int k = dark_along_y ? j : 0;
            uint32_t f = (uint32_t)(256 - k * 12);   /* brightness, /256 */
            pos[n].x = o.x + (q16_t)(((int64_t)ex.x * i) / nx) + (q16_t)(((int64_t)ey.x * j) / ny);
            pos[n].y = o.y + (q16_t)(((int64_t)ex.y * i) / nx) + (q16_t)(((int64_t)ey.y * j) / ny);
            pos[n].z = o.z + (q16_t)(((int64_t)ex.z * i) / nx) + (q16_t)(((int64_t)ey.z * j) / ny);
            col[n] = FXL_RGB(FXL_RED(c) * f / 256u, FXL_GREEN(c) * f / 256u, FXL_BLUE(c) * f / 256u);
            n++;
        }
    for (j = 0; j < ny; j++)
        for (i = 0; i < nx; i++) {
            uint16_t p = (uint16_t)(j * (nx + 1) + i), q = (uint16_t)(p + 1),
                     r = (uint16_t)(p + nx + 1), e = (uint16_t)(r + 1);
            idx[t++] = p; idx[t++] = q; idx[t++] = e;
            idx[t++] = p; idx[t++] = e; idx[t++] = r;
        }
    return n;
}

static void cube_object(int k, int v0)
{
    int i;
    for (i = 0; i < 8; i++) {
        g_pos[v0 + i] = cube_v[i];
        g_col[v0 + i] = hue((uint32_t)i);
    }
    memset(&g_mesh[k], 0, sizeof g_mesh[k]);
    g_mesh[k].positions = &g_pos[v0];
    g_mesh[k].colors = &g_col[v0];
    g_mesh[k].indices = cube_i;
    g_mesh[k].vertex_count = 8;
    g_mesh[k].tri_count = 12;
    fxl_mesh_compute_bounds(&g_mesh[k]);
    g_mat[k].color = 0xFFFFFFu;
    g_mat[k].state = depth_gouraud;
    g_mat[k].state.cull = FXL_CULL_BACK;
    g_obj[k].mesh = &g_mesh[k];
    g_obj[k].material = &g_mat[k];
    g_cube = k;
}

static void move_camera(fxl_scene_t *s, uint16_t w, uint16_t h)
{
    q16_mat4_identity(&s->camera.view);
    q16_mat4_perspective(&s->camera.proj, Q16_DEG(60), q16_div(q16_from_int(w), q16_from_int(h)),
                         Q16(0.5), Q16(100.0));
    g_w = w;
    g_h = h;
}

/* The cube alone over the cleared background. */
static void build_moveclear(fxl_scene_t *s, uint16_t w, uint16_t h)
{
    cube_object(0, 0);
    s->objects = g_obj;
    s->object_count = 1;
    s->clear_color = 0x203040u;
    move_camera(s, w, h);
    bench_scenes_move(s, 0);
}

/* Floor (y = -1, z from -1 to the wall) and back wall (z = -12, up to y = 8), both 22 units
 * wide: with fovy 60 and the camera at the origin they cover every pixel of a 4:3 (or
 * squarer) screen; the cube moves between them at z = -8. Objects: floor, wall, cube. */
static void build_move(fxl_scene_t *s, uint16_t w, uint16_t h)
{
    int t, n0, n1;
    uint16_t *fi = g_idx, *wi = g_idx + 6 * FLOOR_NX * FLOOR_NZ;
    n0 = grid(g_pos, g_col, fi, FLOOR_NX, FLOOR_NZ, q16_vec3(-Q16(11.0), -Q16_ONE, -Q16(1.0)),
              q16_vec3(Q16(22.0), 0, 0), q16_vec3(0, 0, BG_WALL_Z + Q16(1.0)),
              0x8C7A5Au, 0x6E6048u, 1);
    n1 = grid(g_pos + n0, g_col + n0, wi, WALL_NX, WALL_NY,
              q16_vec3(-Q16(11.0), -Q16_ONE, BG_WALL_Z), q16_vec3(Q16(22.0), 0, 0),
              q16_vec3(0, Q16(9.0), 0), 0x5A7896u, 0x4A6480u, 0);
    for (t = 0; t < 2; t++) {
        memset(&g_mesh[t], 0, sizeof g_mesh[t]);
        g_mesh[t].positions = t ? g_pos + n0 : g_pos;
        g_mesh[t].colors = t ? g_col + n0 : g_col;
        g_mesh[t].indices = t ? wi : fi;
        g_mesh[t].vertex_count = (uint16_t)(t ? n1 : n0);
        g_mesh[t].tri_count = (uint16_t)(t ? 2 * WALL_NX * WALL_NY : 2 * FLOOR_NX * FLOOR_NZ);
        fxl_mesh_compute_bounds(&g_mesh[t]);
        g_mat[t].color = 0xFFFFFFu;
        g_mat[t].state = depth_gouraud;
        g_mat[t].state.cull = FXL_CULL_BACK;
        q16_mat4_identity(&g_obj[t].model);
        g_obj[t].mesh = &g_mesh[t];
        g_obj[t].material = &g_mat[t];
    }
    cube_object(2, n0 + n1);
    s->objects = g_obj;
    s->object_count = 3;
    s->clear_color = 0x203040u;
    move_camera(s, w, h);
    bench_scenes_move(s, 0);
}

/* Frame n: the cube (half-size 0.25 at distance 8, about 16 px on 240 rows) moves right by
 * 0.04 world units (about 2.5 px) per frame and turns a little. */
void bench_scenes_move(fxl_scene_t *s, int n)
{
    q16_mat4_t r, sc;
    fxl_object_t *o = &g_obj[g_cube];
    (void)s;
    q16_mat4_translate(&o->model, (q16_t)(Q16(-2.0) + n * Q16(0.04)), Q16(0.5), Q16(-8.0));
    q16_mat4_rotate_y(&r, (q16_angle_t)(0x20000000u + (uint32_t)n * 0x01000000u));
    q16_mat4_mul(&o->model, &o->model, &r);
    q16_mat4_rotate_x(&r, Q16_DEG(25));
    q16_mat4_mul(&o->model, &o->model, &r);
    q16_mat4_scale(&sc, Q16(0.25), Q16(0.25), Q16(0.25));
    q16_mat4_mul(&o->model, &o->model, &sc);
}

const char *const bench_gen_names[] = { "large12", "tris8000", "lit1000", "move", "moveclear" };
const int bench_gen_count = 5;

int bench_scenes_build(int idx, uint16_t w, uint16_t h, fxl_scene_t *s)
{
    memset(s, 0, sizeof *s);
    s->clear_color = 0x000000u;
    s->ambient = 0x404040u;
    switch (idx) {
    case 0: build_large12(s, w, h); return 0;
    case 1: build_tris8000(s, w, h); return 0;
    case 2: build_lit1000(s, w, h); return 0;
    case 3: build_move(s, w, h); return 0;
    case 4: build_moveclear(s, w, h); return 0;
    default: return -1;
    }
}
