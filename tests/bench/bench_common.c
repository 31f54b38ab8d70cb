/* Shared core of the renderer benchmarks (see bench_common.h). */
#include "bench_common.h"
#include "bench_scenes.h"
#include "float/fxf.h"
#include "scenes/scenes.h"

#include <string.h>

#define MAX_VERTS 12000u
#define MAX_TRIS 12000u
#define MAX_OBJS 64

static uint8_t g_color[BENCH_MAX_W * BENCH_MAX_H * 3];
static uint32_t g_depth[BENCH_MAX_W * BENCH_MAX_H];
static uint8_t g_image[BENCH_MAX_W * BENCH_MAX_H * 3];
static fxl_vertex_t g_verts[MAX_VERTS];
static fxl_tri_t g_tris[MAX_TRIS];
static fxl_renderer_t g_r;
static fxl_scene_t g_scene;           /* as built */
static fxl_scene_t g_run;             /* with the options applied */
static fxl_object_t g_objs[2 * MAX_OBJS];
static fxl_material_t g_mats[MAX_OBJS];
static int32_t g_opts[BO_COUNT];
static int g_capture;
static uint32_t g_flushed;

/* Float baseline copies of the scene. */
#define MAX_FMESH 8
static float g_fpos[MAX_VERTS * 3], g_fnrm[MAX_VERTS * 3];
static uint8_t g_frgb[MAX_VERTS * 3];
static uint16_t g_fidx[MAX_TRIS * 3];
static fxf_mesh_t g_fmesh[MAX_FMESH];
static const fxl_mesh_t *g_fmesh_src[MAX_FMESH];
static fxf_object_t g_fobj[MAX_OBJS];
static fxf_vert_t g_fverts[MAX_VERTS];
static fxf_frame_t g_fframe;
static int g_fobj_count;

/* The scene set of tests/scenes first (frame 0, the golden pose), then the scenes generated
 * for the benchmark goals (bench_scenes.c). */
static scene_buf_t g_sb;
const char *const bench_scene_names[] = { "cube", "spheres", "fan48", "needles", "heightfield",
                                          "textured", "big12", "far", "demo",
                                          "large12", "tris8000", "lit1000", "move", "moveclear" };
const int bench_scene_count = 14;
#define N_SET 9

static int build_scene(int idx, uint16_t w, uint16_t h)
{
    if (idx < 0 || idx >= bench_scene_count)
        return -1;
    if (idx < N_SET) {
        int which = scene_find(bench_scene_names[idx]);
        if (which < 0 || scene_build(&g_sb, which, w, h, 0) != 0)
            return -1;
        g_scene = g_sb.scene;
        return 0;
    }
    return bench_scenes_build(idx - N_SET, w, h, &g_scene);
}

int bench_scene_is_move(int idx) { return idx == N_SET + 3 || idx == N_SET + 4; }

int bench_scene_index(const char *name)
{
    int i;
    for (i = 0; i < bench_scene_count; i++)
        if (strcmp(name, bench_scene_names[i]) == 0)
            return i;
    return -1;
}

void bench_default_opts(int32_t *o)
{
    int i;
    for (i = 0; i < BO_COUNT; i++)
        o[i] = -1;
    o[BO_SCENE] = 0;
    o[BO_W] = 320;
    o[BO_H] = 240;
    o[BO_FORMAT] = FXL_FMT_RGB565_BE;
    o[BO_BAND] = 0;
    o[BO_MOVE] = 0;
    o[BO_FLOAT] = 0;
    o[BO_GHOSTS] = 0;
}

/* Counts bytes; copies the band into the full-frame RGB888 image only when capturing, so
 * that a timed frame spends nearly nothing outside the renderer. */
static void flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    int x, y;
    uint8_t fmt = g_r.target.format;
    (void)user;
    (void)stride;
    g_flushed += (uint32_t)rect->h * fxl_row_bytes((uint16_t)rect->w, (fxl_format_t)fmt);
    if (!g_capture)
        return;
    /* pixels points at the rectangle's first pixel inside the band buffer; read through the
     * band-relative accessor from the band buffer base instead, which is simpler to get
     * right for every format: the band holds rows [band_y0, band_y0 + band_rows). */
    for (y = 0; y < rect->h; y++)
        for (x = 0; x < rect->w; x++) {
            int band_y = (rect->y + y) % g_r.target.band_rows;
            fxl_color_t c = fxl_get_pixel(g_r.target.color, g_r.target.width,
                                          (fxl_format_t)fmt, rect->x + x, band_y);
            uint8_t *p = &g_image[((size_t)(rect->y + y) * g_r.target.width + (size_t)(rect->x + x)) * 3];
            p[0] = FXL_RED(c);
            p[1] = FXL_GREEN(c);
            p[2] = FXL_BLUE(c);
        }
    (void)pixels;
}

static void apply_opts(void)
{
    int i;
    g_run = g_scene;
    if (g_scene.object_count > MAX_OBJS)
        g_run.object_count = MAX_OBJS;
    for (i = 0; i < g_run.object_count; i++) {
        g_objs[i] = g_scene.objects[i];
        g_mats[i] = *g_scene.objects[i].material;
        if (g_opts[BO_PERSP] >= 0) g_mats[i].state.persp = (uint8_t)g_opts[BO_PERSP];
        if (g_opts[BO_CULL] >= 0) g_mats[i].state.cull = (uint8_t)g_opts[BO_CULL];
        if (g_opts[BO_SHADE] >= 0) g_mats[i].state.shade = (uint8_t)g_opts[BO_SHADE];
        if (g_opts[BO_DEPTH] >= 0) {
            g_mats[i].state.depth_test = (uint8_t)g_opts[BO_DEPTH];
            g_mats[i].state.depth_write = (uint8_t)g_opts[BO_DEPTH];
        }
        if (g_opts[BO_TEXTURE] == 0) g_mats[i].texture = NULL;
        g_objs[i].material = &g_mats[i];
    }
    if (g_opts[BO_GHOSTS] > 0) {
        /* Behind the camera: translate by 60 units along the view direction's opposite
         * (the camera's +z axis in world space, the third row of the view matrix). */
        int n = g_run.object_count;
        const q16_mat4_t *v = &g_run.camera.view;
        q16_t bx = Q16_M(*v, 2, 0) * 60, by = Q16_M(*v, 2, 1) * 60, bz = Q16_M(*v, 2, 2) * 60;
        for (i = 0; i < n; i++) {
            q16_mat4_t t;
            g_objs[n + i] = g_objs[i];
            q16_mat4_translate(&t, bx, by, bz);
            q16_mat4_mul(&g_objs[n + i].model, &t, &g_objs[i].model);
        }
        g_run.object_count = (uint16_t)(2 * n);
    }
    g_run.objects = g_objs;
}

static float q2f(q16_t v) { return (float)v * (1.0f / 65536.0f); }

static int float_mesh(const fxl_mesh_t *m, int *used_v, int *used_t)
{
    int k, i;
    fxf_mesh_t *fm;
    for (k = 0; k < MAX_FMESH && g_fmesh_src[k]; k++)
        if (g_fmesh_src[k] == m)
            return k;
    if (k == MAX_FMESH || *used_v + m->vertex_count > (int)MAX_VERTS ||
        *used_t + m->tri_count > (int)MAX_TRIS)
        return -1;
    fm = &g_fmesh[k];
    g_fmesh_src[k] = m;
    fm->nverts = m->vertex_count;
    fm->ntris = m->tri_count;
    fm->pos = &g_fpos[*used_v * 3];
    fm->nrm = m->normals ? &g_fnrm[*used_v * 3] : NULL;
    fm->rgb = m->colors ? &g_frgb[*used_v * 3] : NULL;
    fm->idx = &g_fidx[*used_t * 3];
    for (i = 0; i < m->vertex_count; i++) {
        float *p = &g_fpos[(*used_v + i) * 3];
        p[0] = q2f(m->positions[i].x); p[1] = q2f(m->positions[i].y); p[2] = q2f(m->positions[i].z);
        if (m->normals) {
            float *n = &g_fnrm[(*used_v + i) * 3];
            n[0] = q2f(m->normals[i].x); n[1] = q2f(m->normals[i].y); n[2] = q2f(m->normals[i].z);
        }
        if (m->colors) {
            uint8_t *c = &g_frgb[(*used_v + i) * 3];
            c[0] = FXL_RED(m->colors[i]); c[1] = FXL_GREEN(m->colors[i]); c[2] = FXL_BLUE(m->colors[i]);
        }
    }
    for (i = 0; i < 3 * m->tri_count; i++)
        g_fidx[*used_t * 3 + i] = m->indices[i];
    *used_v += m->vertex_count;
    *used_t += m->tri_count;
    return k;
}

static int float_init(void)
{
    int i, k, used_v = 0, used_t = 0;
    const fxl_material_t *m0 = g_run.object_count ? g_run.objects[0].material : NULL;
    memset(g_fmesh_src, 0, sizeof g_fmesh_src);
    g_fobj_count = 0;
    for (i = 0; i < g_run.object_count; i++) {
        const fxl_object_t *o = &g_run.objects[i];
        k = float_mesh(o->mesh, &used_v, &used_t);
        if (k < 0)
            return -1;
        g_fobj[i].mesh = &g_fmesh[k];
        for (k = 0; k < 16; k++)
            g_fobj[i].model[k] = q2f(o->model.m[k]);
        g_fobj[i].rgb[0] = FXL_RED(o->material->color);
        g_fobj[i].rgb[1] = FXL_GREEN(o->material->color);
        g_fobj[i].rgb[2] = FXL_BLUE(o->material->color);
        g_fobj_count++;
    }
    memset(&g_fframe, 0, sizeof g_fframe);
    g_fframe.width = (int)g_opts[BO_W];
    g_fframe.height = (int)g_opts[BO_H];
    g_fframe.color = (uint16_t *)(void *)g_color;
    g_fframe.depth = (uint16_t *)(void *)g_depth;
    g_fframe.clear_color = (uint16_t)(((FXL_RED(g_run.clear_color) >> 3) << 11) |
                                      ((FXL_GREEN(g_run.clear_color) >> 2) << 5) |
                                      (FXL_BLUE(g_run.clear_color) >> 3));
    g_fframe.depth_test = m0 ? m0->state.depth_test : 0;
    g_fframe.cull_back = m0 ? m0->state.cull == FXL_CULL_BACK : 0;
    for (k = 0; k < 16; k++) {
        g_fframe.view[k] = q2f(g_run.camera.view.m[k]);
        g_fframe.proj[k] = q2f(g_run.camera.proj.m[k]);
    }
    g_fframe.lighting = m0 && m0->state.shade == FXL_SHADE_LIT && g_run.light_count > 0;
    if (g_run.light_count > 0) {
        g_fframe.light_dir[0] = q2f(g_run.lights[0].dir.x);
        g_fframe.light_dir[1] = q2f(g_run.lights[0].dir.y);
        g_fframe.light_dir[2] = q2f(g_run.lights[0].dir.z);
    }
    g_fframe.ambient = (float)FXL_GREEN(g_run.ambient) / 255.0f;
    g_fframe.verts = g_fverts;
    g_fframe.max_verts = (int)MAX_VERTS;
    return 0;
}

int bench_init(const int32_t *opts)
{
    fxl_target_t t;
    int rc;
    memcpy(g_opts, opts, sizeof g_opts);
    if (g_opts[BO_W] < 1 || g_opts[BO_W] > BENCH_MAX_W || g_opts[BO_H] < 1 || g_opts[BO_H] > BENCH_MAX_H)
        return -100;
    if (build_scene((int)g_opts[BO_SCENE], (uint16_t)g_opts[BO_W], (uint16_t)g_opts[BO_H]) != 0)
        return -101;
    apply_opts();
    if (g_opts[BO_FLOAT])
        return float_init();
    memset(&t, 0, sizeof t);
    t.width = (uint16_t)g_opts[BO_W];
    t.height = (uint16_t)g_opts[BO_H];
    t.format = (uint8_t)g_opts[BO_FORMAT];
    t.band_rows = (uint16_t)(g_opts[BO_BAND] > 0 ? g_opts[BO_BAND] : g_opts[BO_H]);
    t.color = g_color;
    t.depth = fxl_depth_band_bytes(t.width, t.band_rows) ? (void *)g_depth : NULL;
    t.flush = flush;
    t.flush_user = NULL;
    rc = fxl_renderer_init(&g_r, &t, g_verts, MAX_VERTS, g_tris, MAX_TRIS);
    return rc;
}

int bench_frame(int n)
{
    g_flushed = 0;
    if (g_opts[BO_MOVE] && bench_scene_is_move((int)g_opts[BO_SCENE]))
        bench_scenes_move(&g_scene, n), apply_opts();
    if (g_opts[BO_FLOAT]) {
        if (g_opts[BO_MOVE]) {
            int k, o;
            for (o = 0; o < g_fobj_count; o++)
                for (k = 0; k < 16; k++)
                    g_fobj[o].model[k] = q2f(g_run.objects[o].model.m[k]);
        }
        return fxf_render_frame(&g_fframe, g_fobj, g_fobj_count) < 0 ? -1 : 0;
    }
    return fxl_render_frame(&g_r, &g_run);
}

void bench_invalidate(void) { fxl_renderer_invalidate(&g_r); }
const fxl_renderer_t *bench_renderer(void) { return &g_r; }
const fxl_scene_t *bench_scene(void) { return &g_run; }
void bench_set_capture(int on) { g_capture = on; }
uint32_t bench_flushed_bytes(void) { return g_flushed; }

const uint8_t *bench_image(void)
{
    if (g_opts[BO_FLOAT]) {   /* the float baseline draws the whole RGB565 frame */
        int i, n = (int)(g_opts[BO_W] * g_opts[BO_H]);
        const uint16_t *c = (const uint16_t *)(const void *)g_color;
        for (i = 0; i < n; i++) {
            uint16_t p = c[i];
            g_image[3 * i] = (uint8_t)(((p >> 11) & 31) * 255 / 31);
            g_image[3 * i + 1] = (uint8_t)(((p >> 5) & 63) * 255 / 63);
            g_image[3 * i + 2] = (uint8_t)((p & 31) * 255 / 31);
        }
    }
    return g_image;
}

uint32_t bench_checksum(void)
{
    uint32_t h = 2166136261u, i, n;
    if (g_opts[BO_FLOAT])
        n = (uint32_t)(g_opts[BO_W] * g_opts[BO_H]) * 2u;
    else
        n = fxl_band_bytes(g_r.target.width, g_r.target.band_rows, (fxl_format_t)g_r.target.format);
    for (i = 0; i < n; i++)
        h = (h ^ g_color[i]) * 16777619u;
    return h;
}
