/* Renderer tests against the double-precision reference (tests/ref), plus coverage, bands,
 * formats, dirty rectangles and argument checks. Built with FXL_OVERDRAW_COUNT=1. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxt.h"
#include "gutil.h"
#include "ref_fxl.h"
#include "scenes.h"

#define PI_D 3.14159265358979323846

static scene_buf_t sb;

/* Renders scene `which` with Fixel (RGB888, full frame) and the reference; returns the
 * number of bad pixels and sets *covered. */
static int compare_scene(int which, int w, int h, int *covered, int *status)
{
    gu_target_t t;
    ref_fxl_t rf;
    uint8_t *a = malloc((size_t)w * h * 3);
    uint8_t clear[3];
    int bad;
    scene_build(&sb, which, w, h, 0);
    gu_open(&t, w, h, FXL_FMT_RGB888, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
    *status = gu_render(&t, &sb.scene);
    gu_to_rgb(&t, a);
    FXT_CHECK(gu_guards_ok(&t));
    ref_from_fxl(&rf, &sb.scene);
    gu_color_bytes(sb.scene.clear_color, clear);
    bad = gu_ref_bad(a, &rf.scene, w, h, clear, covered);
    ref_fxl_free(&rf);
    gu_close(&t);
    free(a);
    return bad;
}

static void check_vs_ref(int which, int w, int h)
{
    int covered, status, bad = compare_scene(which, w, h, &covered, &status);
    FXT_CHECK_EQ_I(status, FXL_OK);
    FXT_CHECK_MSG(covered > 0, "%s: nothing drawn", scene_name(which));
    FXT_CHECK_MSG(bad * 1000 <= covered, "%s %dx%d: %d of %d covered pixels differ by more than 2 levels",
                  scene_name(which), w, h, bad, covered);
}

static void test_ref_cube(void)        { check_vs_ref(SCENE_CUBE, 320, 240); }
static void test_ref_spheres(void)     { check_vs_ref(SCENE_SPHERES, 320, 240); }
static void test_ref_fans(void)        { check_vs_ref(SCENE_FAN48, 320, 240); check_vs_ref(SCENE_NEEDLES, 320, 240); }
static void test_ref_heightfield(void) { check_vs_ref(SCENE_HEIGHTFIELD, 320, 240); }
static void test_ref_textured(void)    { check_vs_ref(SCENE_TEXTURED, 320, 240); }
static void test_ref_big12(void)       { check_vs_ref(SCENE_BIG12, 320, 240); }
static void test_ref_demo(void)        { check_vs_ref(SCENE_DEMO, 320, 240); }

/* Two triangles whose corners lie 1.5 10^4 px off a w x h screen (beyond the guard band),
 * one of them through the near plane, under a 60-degree camera at the origin: against the
 * reference and with the same reach checks as SCENE_FAR, whose corners stay within 645 px
 * of a 128 x 64 screen and 2,497 px of a 320 x 240 one. */
static void check_far_tris(int w, int h)
{
    static q16_vec3_t pos[6];
    static const uint16_t idx[6] = { 0, 1, 2, 3, 4, 5 };
    const double aspect = (double)w / h, t30 = tan(PI_D / 6), off = 1.5e4;
    const double ax = (off + w) / (w / 2.0) * t30 * aspect, ay = (off + h) / (h / 2.0) * t30;   /* per unit depth */
    gu_tri_scene_t ts;
    gu_target_t t;
    uint8_t *a = malloc((size_t)w * h * 3);
    int bad, covered;
    pos[0] = q16_vec3(Q16(-6.0 * ax), Q16(-0.4 * 6.0 * ay), Q16(-6.0));
    pos[1] = q16_vec3(Q16(6.5 * ax), Q16(-0.2), Q16(-6.5));
    pos[2] = q16_vec3(Q16(0.3), Q16(5.5 * ay), Q16(-5.5));
    pos[3] = q16_vec3(Q16(-4.0 * ax), Q16(0.6), Q16(-4.0));
    pos[4] = q16_vec3(Q16(0.8), Q16(-0.5), Q16(3.0));        /* behind the camera */
    pos[5] = q16_vec3(Q16(0.2), Q16(-9.0 * ay), Q16(-9.0));
    gu_tri_scene(&ts, pos);
    ts.mesh.indices = idx;
    ts.mesh.vertex_count = 6;
    ts.mesh.tri_count = 2;
    fxl_mesh_compute_bounds(&ts.mesh);
    q16_mat4_perspective(&ts.scene.camera.proj, Q16_DEG(60), q16_div(q16_from_int(w), q16_from_int(h)),
                         Q16(0.1), Q16(100.0));
    FXT_CHECK_EQ_I(gu_open(&t, w, h, FXL_FMT_RGB888, 0, 32, 32), FXL_OK);
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_OK);
    FXT_CHECK(gu_guards_ok(&t));
    FXT_CHECK_MSG(t.r.stats.tris_clipped == 2, "%dx%d: %d triangles clipped", w, h, (int)t.r.stats.tris_clipped);
    gu_to_rgb(&t, a);
    gu_close(&t);
    bad = gu_bad_vs_ref(a, &ts.scene, w, h, &covered);
    FXT_CHECK_MSG(covered > w * h / 4, "%dx%d: %d pixels covered", w, h, covered);
    FXT_CHECK_MSG(bad * 1000 <= covered, "%dx%d: %d of %d covered pixels not the reference's", w, h, bad, covered);
    {   /* the corners in front of the camera are 10^4 px or more off screen */
        ref_fxl_t rf;
        int i, far = 0;
        ref_from_fxl(&rf, &ts.scene);
        for (i = 0; i < 6; i++) {
            double x, y;
            if (ref_project(&rf.scene, 0, i, w, h, &x, &y) && fmax(fmax(-x, x - w), fmax(-y, y - h)) >= 1e4)
                far++;
        }
        ref_fxl_free(&rf);
        FXT_CHECK_MSG(far >= 4, "%dx%d: %d corners 10^4 px off screen", w, h, far);
    }
    free(a);
}

/* Geometry ~10^4 px off screen and through the near plane, at three sizes. */
static void test_ref_far_geometry(void)
{
    check_vs_ref(SCENE_FAR, 128, 64);
    check_vs_ref(SCENE_FAR, 320, 240);
    check_vs_ref(SCENE_FAR, 1024, 768);
    check_far_tris(128, 64);
    check_far_tris(320, 240);
    check_far_tris(1024, 768);
}

/* The reference's pixel box of a triangle 2^31 px or more off the window (x 10^9 times w in
 * clip space: 8 10^9 px at 16 px) is clamped before its cast to int: the window stays clear
 * and the render returns at once (the san build traps an out-of-range cast). */
static void test_ref_box_past_int_range(void)
{
    static const double pos[4][9] = {
        { 1e9, 0, 0, 2e9, 0, 0, 1e9, 0.5, 0 },      /* right of the window */
        { -2e9, 0, 0, -1e9, 0, 0, -1e9, 0.5, 0 },   /* left */
        { 0, -1e9, 0, 0.5, -1e9, 0, 0, -2e9, 0 },   /* below */
        { 0, 1e9, 0, 0.5, 2e9, 0, 0, 1e9, 0 },      /* above */
    };
    static const int idx[3] = { 0, 1, 2 };
    uint8_t rgb[16 * 4 * 3], cov[16 * 4];
    int k, i;
    for (k = 0; k < 4; k++) {
        ref_object_t o;
        ref_scene_t s;
        memset(&o, 0, sizeof o);
        memset(&s, 0, sizeof s);
        o.nverts = 3;
        o.ntris = 1;
        o.pos = pos[k];
        o.idx = idx;
        for (i = 0; i < 4; i++) {
            o.model[i * 5] = 1;
            s.view[i * 5] = 1;
            s.proj[i * 5] = 1;
        }
        o.color[0] = 255;
        s.objs = &o;
        s.nobjs = 1;
        ref_render(&s, 16, 4, rgb, cov);
        for (i = 0; i < 16 * 4; i++)
            FXT_CHECK_MSG(cov[i] == 0 && rgb[3 * i] == 0, "case %d: pixel %d drawn", k, i);
    }
}

/* The reference must be able to tell a wrong image: a mirrored render fails the metric. */
static void test_metric_detects_flip(void)
{
    int w = 320, h = 240, x, y, bad;
    gu_target_t t;
    ref_fxl_t rf;
    uint8_t *a = malloc((size_t)w * h * 3), *b = malloc((size_t)w * h * 3), *m = malloc((size_t)w * h * 3);
    scene_build(&sb, SCENE_DEMO, w, h, 0);
    gu_open(&t, w, h, FXL_FMT_RGB888, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
    gu_render(&t, &sb.scene);
    gu_to_rgb(&t, a);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            memcpy(m + (y * w + x) * 3, a + (y * w + (w - 1 - x)) * 3, 3);
    ref_from_fxl(&rf, &sb.scene);
    ref_render(&rf.scene, w, h, b, NULL);
    bad = gu_count_bad(m, b, w, h, 2);
    FXT_CHECK_MSG(bad > w * h / 20, "mirrored image only %d bad pixels", bad);
    /* swapped channels too */
    for (x = 0; x < w * h; x++) { uint8_t s = a[3 * x]; a[3 * x] = a[3 * x + 2]; a[3 * x + 2] = s; }
    bad = gu_count_bad(a, b, w, h, 2);
    FXT_CHECK_MSG(bad > w * h / 20, "channel-swapped image only %d bad pixels", bad);
    ref_fxl_free(&rf);
    gu_close(&t);
    free(a); free(b); free(m);
}

/* Small targets are compared too, with the comparison's one-pixel margin: every scene at
 * sizes from 1 x 1 to 16 x 12, each of its pixels the reference's within the 1-pixel edge
 * allowance and 2 levels, but for one pixel in 16 (and one): a texel flip where a whole
 * texture shrinks to a few pixels, a lit colour off by 3 levels, at a pixel that no
 * neighbour excuses (5 of the 1,726 covered pixels here, 4 of them textured). */
static void test_ref_small_targets(void)
{
    static const int sizes[][2] = { { 1, 1 }, { 1, 8 }, { 8, 1 }, { 2, 3 }, { 3, 2 }, { 5, 7 },
                                    { 7, 7 }, { 12, 5 }, { 16, 12 } };
    int si, k;
    long cov_all = 0;
    for (si = 0; si < SCENE_COUNT; si++)
        for (k = 0; k < (int)(sizeof sizes / sizeof sizes[0]); k++) {
            int w = sizes[k][0], h = sizes[k][1], covered, status;
            int bad = compare_scene(si, w, h, &covered, &status);
            FXT_CHECK_EQ_I(status, FXL_OK);
            FXT_CHECK_MSG(bad <= 1 + w * h / 16, "%s %dx%d: %d of %d covered pixels not the reference's",
                          scene_name(si), w, h, bad, covered);
            cov_all += covered;
        }
    FXT_CHECK_MSG(cov_all > 500, "%ld pixels covered", cov_all);
}

/* The comparison sees a small triangle missing: on a target of its own, a triangle of two
 * or three pixels that the renderer leaves out has clear pixels next to it in the reference,
 * which excused every one of them when only the renderer's pixels were looked up in the
 * reference's neighbourhood; the reference's pixels are looked up in the renderer's too. */
static void test_metric_detects_dropped_triangle(void)
{
    static const q16_vec3_t tiny[3] = { { Q16(-0.08), Q16(0.0), Q16(-5.0) },
                                        { Q16(0.1), Q16(0.0), Q16(-5.0) },
                                        { Q16(0.0), Q16(0.06), Q16(-5.0) } };
    const int w = 64, h = 32;
    gu_tri_scene_t ts;
    gu_target_t t;
    uint8_t *a = malloc((size_t)w * h * 3);
    int bad, covered, drawn;
    gu_tri_scene(&ts, tiny);
    FXT_CHECK_EQ_I(gu_open(&t, w, h, FXL_FMT_RGB888, 0, 16, 16), FXL_OK);
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_OK);
    drawn = (int)t.r.stats.pixels_written;
    FXT_CHECK_MSG(drawn >= 1 && drawn <= 8, "the small triangle drew %d pixels", drawn);
    gu_to_rgb(&t, a);
    FXT_CHECK_EQ_I(gu_bad_vs_ref(a, &ts.scene, w, h, &covered), 0);
    ts.mesh.tri_count = 0;   /* the renderer drops it: a clear image */
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_OK);
    gu_to_rgb(&t, a);
    ts.mesh.tri_count = 1;
    bad = gu_bad_vs_ref(a, &ts.scene, w, h, &covered);
    FXT_CHECK_MSG(covered == drawn && bad == covered, "dropped: %d of %d covered pixels seen", bad, covered);
    gu_close(&t);
    free(a);
}

/* Vertex screen positions within 1/16 px of the reference's. */
static void test_vertex_positions(void)
{
    static const int scenes[] = { SCENE_CUBE, SCENE_SPHERES, SCENE_DEMO, SCENE_HEIGHTFIELD };
    int si, w = 320, h = 240;
    for (si = 0; si < 4; si++) {
        gu_target_t t;
        ref_fxl_t rf;
        int o, checked = 0;
        double worst = 0;
        scene_build(&sb, scenes[si], w, h, 0);
        gu_open(&t, w, h, FXL_FMT_RGB888, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
        gu_render(&t, &sb.scene);
        ref_from_fxl(&rf, &sb.scene);
        {
            uint32_t base = 0;
            for (o = 0; o < sb.scene.object_count; o++) {
                int i, n = sb.scene.objects[o].mesh->vertex_count;
                for (i = 0; i < n; i++) {
                    double rx, ry;
                    const fxl_vertex_t *v = &t.verts[base + (uint32_t)i];
                    if (!ref_project(&rf.scene, o, i, w, h, &rx, &ry) || fabs(rx) > 4000 || fabs(ry) > 4000)
                        continue;
                    if (v->clip & 0x70)
                        continue;
                    {
                        double dx = v->sx / (double)(1 << FXL_SUBPIXEL_BITS) - rx;
                        double dy = v->sy / (double)(1 << FXL_SUBPIXEL_BITS) - ry;
                        double d = fabs(dx) > fabs(dy) ? fabs(dx) : fabs(dy);
                        if (d > worst) worst = d;
                        checked++;
                    }
                }
                base += (uint32_t)n;   /* objects are all drawn in these scenes */
            }
        }
        FXT_CHECK_MSG(checked > 8, "%s: only %d vertices checked", scene_name(scenes[si]), checked);
        FXT_CHECK_MSG(worst <= 1.0 / 16, "%s: vertex off by %.4f px", scene_name(scenes[si]), worst);
        ref_fxl_free(&rf);
        gu_close(&t);
    }
}

/* Point strictly inside polygon (x[i], y[i]) by at least eps (distance to every edge). */
static int inside_poly(const double *x, const double *y, int n, double px, double py, double eps)
{
    int i, j, c = 0;
    for (i = 0, j = n - 1; i < n; j = i++) {
        double ex = x[i] - x[j], ey = y[i] - y[j], len = sqrt(ex * ex + ey * ey);
        double t = ((px - x[j]) * ex + (py - y[j]) * ey) / (len * len), qx, qy;
        if (t < 0) t = 0;
        if (t > 1) t = 1;
        qx = x[j] + t * ex - px; qy = y[j] + t * ey - py;
        if (sqrt(qx * qx + qy * qy) < eps)
            return 0;
        if (((y[i] > py) != (y[j] > py)) && (px < (x[j] - x[i]) * (py - y[i]) / (y[j] - y[i]) + x[i]))
            c = !c;
    }
    return c;
}

/* Fans: every pixel centre inside the fan drawn exactly once, none anywhere twice. */
static void check_fan(int which, int band_rows)
{
    int w = 320, h = 240, x, y, twice = 0, missed = 0, inside = 0, i, n;
    gu_target_t t;
    double px[128], py[128];
    const fxl_mesh_t *m;
    scene_build(&sb, which, w, h, 0);
    gu_open(&t, w, h, FXL_FMT_RGB565_BE, band_rows, scene_vert_cap(&sb), scene_tri_cap(&sb));
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    m = sb.scene.objects[0].mesh;
    FXT_CHECK_EQ_I(m->tri_count, which == SCENE_FAN48 ? 48 : 80);
    /* outline of the fan in the renderer's own snapped screen positions */
    n = 0;
    if (which == SCENE_FAN48) {
        for (i = 0; i < m->tri_count; i++) {
            const fxl_vertex_t *v = &t.verts[m->indices[3 * i + 1]];
            px[n] = v->sx / (double)(1 << FXL_SUBPIXEL_BITS);
            py[n++] = v->sy / (double)(1 << FXL_SUBPIXEL_BITS);
        }
    } else {
        const fxl_vertex_t *c = &t.verts[m->indices[0]];
        px[n] = c->sx / (double)(1 << FXL_SUBPIXEL_BITS);
        py[n++] = c->sy / (double)(1 << FXL_SUBPIXEL_BITS);
        for (i = 0; i <= m->tri_count; i++) {
            const fxl_vertex_t *v = &t.verts[i < m->tri_count ? m->indices[3 * i + 1] : m->indices[3 * (i - 1) + 2]];
            px[n] = v->sx / (double)(1 << FXL_SUBPIXEL_BITS);
            py[n++] = v->sy / (double)(1 << FXL_SUBPIXEL_BITS);
        }
    }
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            uint8_t c = t.overdraw[y * w + x];
            if (c > 1)
                twice++;
            if (inside_poly(px, py, n, x + 0.5, y + 0.5, 1e-3)) {
                inside++;
                if (c == 0)
                    missed++;
            }
        }
    FXT_CHECK_MSG(inside > 500, "%s: only %d pixels inside", scene_name(which), inside);
    FXT_CHECK_MSG(twice == 0, "%s: %d pixels drawn twice", scene_name(which), twice);
    FXT_CHECK_MSG(missed == 0, "%s: %d of %d inside pixels uncovered", scene_name(which), missed, inside);
    FXT_CHECK(gu_guards_ok(&t));
    gu_close(&t);
}

static void test_fan48_exact_coverage(void)  { check_fan(SCENE_FAN48, 0); check_fan(SCENE_FAN48, 7); }
static void test_needles_exact_coverage(void) { check_fan(SCENE_NEEDLES, 0); check_fan(SCENE_NEEDLES, 3); }

/* The overdraw counter works: two overlapping objects count twice. */
static void test_overdraw_counter_counts(void)
{
    int w = 320, h = 240, i, twice = 0;
    gu_target_t t;
    scene_build(&sb, SCENE_FAN48, w, h, 0);
    sb.materials[0].state.depth_test = 0;
    sb.objects[1] = sb.objects[0];
    sb.scene.object_count = 2;
    gu_open(&t, w, h, FXL_FMT_RGB565_BE, 0, scene_vert_cap(&sb) * 2, scene_tri_cap(&sb) * 2);
    gu_render(&t, &sb.scene);
    for (i = 0; i < w * h; i++)
        twice += t.overdraw[i] == 2;
    FXT_CHECK(twice > 1000);
    gu_close(&t);
}

/* Heightfield from a low camera: near-plane clipping happened; no hole where the reference
 * is covered all around. */
static void test_heightfield_no_holes(void)
{
    int w = 320, h = 240, x, y, holes = 0, checked = 0;
    gu_target_t t;
    ref_fxl_t rf;
    uint8_t *b = malloc((size_t)w * h * 3), *cov = malloc((size_t)w * h);
    scene_build(&sb, SCENE_HEIGHTFIELD, w, h, 0);
    gu_open(&t, w, h, FXL_FMT_RGB888, 16, scene_vert_cap(&sb), scene_tri_cap(&sb));
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    FXT_CHECK_MSG(t.r.stats.tris_clipped > 0, "no triangle crossed the near plane");
    ref_from_fxl(&rf, &sb.scene);
    ref_render(&rf.scene, w, h, b, cov);
    for (y = 1; y < h - 1; y++)
        for (x = 1; x < w - 1; x++) {
            int dx, dy, all = 1;
            for (dy = -1; dy <= 1; dy++)
                for (dx = -1; dx <= 1; dx++)
                    if (!cov[(y + dy) * w + x + dx])
                        all = 0;
            if (!all)
                continue;
            checked++;
            if (t.overdraw[y * w + x] == 0)
                holes++;
        }
    FXT_CHECK(checked > w * h / 3);
    FXT_CHECK_MSG(holes == 0, "%d holes", holes);
    ref_fxl_free(&rf);
    gu_close(&t);
    free(b); free(cov);
}

/* Bands: bit-identical to the full-frame render for every band height, in every format. */
static void test_bands_bit_identical(void)
{
    static const int heights[] = { 1, 2, 3, 8, 16, 32, 0 };
    static const int scenes[] = { SCENE_DEMO, SCENE_HEIGHTFIELD, SCENE_TEXTURED };
    int f, si, hi, w = 200, h = 120;
    for (si = 0; si < 3; si++) {
        scene_build(&sb, scenes[si], w, h, 0);
        for (f = 0; f < FXL_FMT_COUNT; f++) {
            gu_target_t full, t;
            uint32_t bytes = fxl_band_bytes((uint16_t)w, (uint16_t)h, (fxl_format_t)f);
            gu_open(&full, w, h, (fxl_format_t)f, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
            FXT_CHECK_EQ_I(gu_render(&full, &sb.scene), FXL_OK);
            for (hi = 0; hi < 7; hi++) {
                int rows = heights[hi];
                if (f == FXL_FMT_MONO1 && rows % 8)
                    continue;
                FXT_CHECK_EQ_I(gu_open(&t, w, h, (fxl_format_t)f, rows, scene_vert_cap(&sb), scene_tri_cap(&sb)), FXL_OK);
                FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
                FXT_CHECK_MSG(memcmp(full.frame, t.frame, bytes) == 0, "%s format %d band rows %d differs",
                              scene_name(scenes[si]), f, rows);
                FXT_CHECK(!t.flush_bad);
                FXT_CHECK(gu_guards_ok(&t));
                FXT_CHECK_EQ_I(t.flushed_bytes, bytes);
                FXT_CHECK_EQ_I(t.r.stats.bands, rows ? (h + rows - 1) / rows : 1);
                gu_close(&t);
            }
            gu_close(&full);
        }
    }
}

/* Every format is the RGB888 render packed: the span writers agree with fxl_put_pixel. */
static void test_formats_agree(void)
{
    int f, x, y, w = 160, h = 96;
    gu_target_t rgb, t;
    scene_build(&sb, SCENE_DEMO, w, h, 0);
    gu_open(&rgb, w, h, FXL_FMT_RGB888, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
    gu_render(&rgb, &sb.scene);
    for (f = 0; f < FXL_FMT_COUNT; f++) {
        uint32_t bytes = fxl_band_bytes((uint16_t)w, (uint16_t)h, (fxl_format_t)f);
        uint8_t *exp = calloc(bytes, 1);
        int lit = 0;
        for (y = 0; y < h; y++)
            for (x = 0; x < w; x++) {
                fxl_color_t c = fxl_get_pixel(rgb.frame, (uint16_t)w, FXL_FMT_RGB888, x, y);
                fxl_put_pixel(exp, (uint16_t)w, (fxl_format_t)f, x, y, c);
            }
        gu_open(&t, w, h, (fxl_format_t)f, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
        gu_render(&t, &sb.scene);
        FXT_CHECK_MSG(memcmp(exp, t.frame, bytes) == 0, "format %d differs from packed RGB888", f);
        for (x = 0; x < (int)bytes; x++)
            lit += t.frame[x] != 0;
        FXT_CHECK(lit > (int)bytes / 4);
        gu_close(&t);
        free(exp);
    }
    gu_close(&rgb);
}

static void test_format_layouts(void)
{
    uint8_t b[64];
    FXT_CHECK_EQ_I(fxl_row_bytes(320, FXL_FMT_RGB565_LE), 640);
    FXT_CHECK_EQ_I(fxl_row_bytes(320, FXL_FMT_RGB888), 960);
    FXT_CHECK_EQ_I(fxl_row_bytes(5, FXL_FMT_GRAY4), 3);
    FXT_CHECK_EQ_I(fxl_band_bytes(128, 64, FXL_FMT_MONO1), 1024);
    FXT_CHECK_EQ_I(fxl_band_bytes(128, 9, FXL_FMT_MONO1), 256);
    FXT_CHECK_EQ_I(fxl_depth_band_bytes(320, 16), 320u * 16u * (FXL_DEPTH_BITS / 8u));
    memset(b, 0, sizeof b);
    fxl_put_pixel(b, 4, FXL_FMT_RGB565_LE, 1, 0, FXL_RGB(255, 0, 0));
    FXT_CHECK(b[2] == 0x00 && b[3] == 0xF8);
    fxl_put_pixel(b, 4, FXL_FMT_RGB565_BE, 2, 0, FXL_RGB(0, 0, 255));
    FXT_CHECK(b[4] == 0x00 && b[5] == 0x1F);
    memset(b, 0, sizeof b);
    fxl_put_pixel(b, 4, FXL_FMT_GRAY4, 0, 0, FXL_RGB(255, 255, 255));
    FXT_CHECK_EQ_I(b[0], 0xF0);   /* left pixel in the high nibble */
    memset(b, 0, sizeof b);
    fxl_put_pixel(b, 8, FXL_FMT_MONO1, 3, 5, FXL_RGB(255, 255, 255));
    FXT_CHECK_EQ_I(b[3], 1 << 5); /* page 0, column 3, bit = row */
}

/* The panel assembled from t's flushes equals a fresh full render of the scene. */
static int same_as_full_render(const gu_target_t *t, const fxl_scene_t *scene)
{
    gu_target_t full;
    int same;
    gu_open(&full, t->w, t->h, t->fmt, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
    gu_render(&full, scene);
    same = memcmp(full.frame, t->frame, fxl_band_bytes((uint16_t)t->w, (uint16_t)t->h, t->fmt)) == 0;
    gu_close(&full);
    return same;
}

/* Change tracking (FXL_TRACK_OBJECTS): an unchanged frame clears, draws and flushes nothing;
 * one object moved dirties only its old and new pixels; an in-place material change, a
 * removed object and a camera move are all seen. After each frame the panel equals a fresh
 * full render. */
static void test_dirty_tracking(void)
{
    int w = 320, h = 240;
    gu_target_t t;
    uint32_t bytes = fxl_band_bytes((uint16_t)w, (uint16_t)h, FXL_FMT_RGB565_LE);
    fxl_material_t *mat;
    scene_build(&sb, SCENE_DEMO, w, h, 0);
    FXT_CHECK(sb.scene.object_count >= 3 && sb.scene.object_count <= FXL_TRACK_OBJECTS);
    gu_open(&t, w, h, FXL_FMT_RGB565_LE, 16, scene_vert_cap(&sb), scene_tri_cap(&sb));
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    FXT_CHECK_EQ_I(t.flushed_bytes, bytes);
    /* nothing changed */
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    FXT_CHECK_EQ_I(t.flushed_bytes, 0);
    FXT_CHECK_EQ_I(t.r.stats.pixels_cleared, 0);
    FXT_CHECK_EQ_I(t.r.stats.pixels_tested, 0);
    /* one object (not the floor) moved a little */
    sb.objects[1].model.m[12] += Q16(0.05);
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    FXT_CHECK_MSG(t.flushed_bytes > 0 && t.flushed_bytes < bytes / 3, "moved: flushed %u of %u",
                  t.flushed_bytes, bytes);
    FXT_CHECK(same_as_full_render(&t, &sb.scene));
    /* a material changed in place */
    mat = (fxl_material_t *)sb.objects[2].material;
    mat->color ^= 0x00FF00u;
    mat->state.shade = FXL_SHADE_FLAT;
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    FXT_CHECK(t.flushed_bytes > 0 && t.flushed_bytes < bytes);
    FXT_CHECK(same_as_full_render(&t, &sb.scene));
    /* the last object removed */
    sb.scene.object_count--;
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    FXT_CHECK(t.flushed_bytes > 0 && t.flushed_bytes < bytes);
    FXT_CHECK(same_as_full_render(&t, &sb.scene));
    /* the camera moved: every object is redrawn */
    sb.scene.camera.view.m[12] += Q16(0.02);
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    FXT_CHECK(t.flushed_bytes > bytes / 3);
    FXT_CHECK(same_as_full_render(&t, &sb.scene));
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    FXT_CHECK_EQ_I(t.flushed_bytes, 0);
    gu_close(&t);
}

/* Dirty rectangles: a moving object; untouched regions are not flushed, and the panel
 * content assembled from the flushes equals a full render of the new frame. */
static void test_dirty_rects(void)
{
    int w = 320, h = 240, rc;
    gu_target_t t, full;
    uint32_t bytes = fxl_band_bytes((uint16_t)w, (uint16_t)h, FXL_FMT_RGB565_LE), dirty = 0;
    uint32_t cleared;
    int i;
    scene_build(&sb, SCENE_CUBE, w, h, 0);
    gu_open(&t, w, h, FXL_FMT_RGB565_LE, 16, scene_vert_cap(&sb), scene_tri_cap(&sb));
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_OK);
    FXT_CHECK_EQ_I(t.flushed_bytes, bytes);          /* first frame: everything */
    /* frame 1: the cube turned a little */
    scene_build(&sb, SCENE_CUBE, w, h, 1);
    rc = gu_render(&t, &sb.scene);
    FXT_CHECK_EQ_I(rc, FXL_OK);
    FXT_CHECK(t.r.dirty_count >= 1);
    for (i = 0; i < t.r.dirty_count; i++)
        dirty += (uint32_t)t.r.dirty[i].w * (uint32_t)t.r.dirty[i].h * 2u;
    FXT_CHECK_EQ_I(t.flushed_bytes, dirty);
    FXT_CHECK_MSG(t.flushed_bytes < bytes / 2, "flushed %u of %u", t.flushed_bytes, bytes);
    cleared = t.r.stats.pixels_cleared;
    FXT_CHECK_EQ_I(cleared * 2u, dirty);
    gu_open(&full, w, h, FXL_FMT_RGB565_LE, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
    gu_render(&full, &sb.scene);
    FXT_CHECK(memcmp(full.frame, t.frame, bytes) == 0);
    /* an empty scene after that clears only where the cube was, then nothing at all */
    sb.scene.object_count = 0;
    gu_render(&t, &sb.scene);
    FXT_CHECK(t.flushed_bytes > 0 && t.flushed_bytes < bytes / 2);
    gu_render(&t, &sb.scene);
    FXT_CHECK_EQ_I(t.flushed_bytes, 0);
    FXT_CHECK_EQ_I(t.r.stats.pixels_cleared, 0);
    /* invalidate: everything again */
    fxl_renderer_invalidate(&t.r);
    gu_render(&t, &sb.scene);
    FXT_CHECK_EQ_I(t.flushed_bytes, bytes);
    gu_close(&full);
    gu_close(&t);
}

/* Perspective modes: subdivision stays within the reference metric; affine differs on the
 * tilted textured floor (so the modes really are different code). */
static void test_perspective_modes(void)
{
    int w = 320, h = 240, k, bad[3], covered = 0;
    for (k = 0; k < 3; k++) {
        gu_target_t t;
        ref_fxl_t rf;
        uint8_t *a = malloc((size_t)w * h * 3), *b = malloc((size_t)w * h * 3), clear[3] = { 20, 30, 60 };
        int o;
        scene_build(&sb, SCENE_TEXTURED, w, h, 0);
        for (o = 0; o < sb.scene.object_count; o++)
            sb.materials[o].state.persp = (uint8_t)k;
        gu_open(&t, w, h, FXL_FMT_RGB888, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
        gu_render(&t, &sb.scene);
        gu_to_rgb(&t, a);
        ref_from_fxl(&rf, &sb.scene);
        ref_render(&rf.scene, w, h, b, NULL);
        bad[k] = gu_count_bad(a, b, w, h, 2);
        covered = gu_count_covered(a, b, w, h, clear);
        ref_fxl_free(&rf);
        gu_close(&t);
        free(a); free(b);
    }
    FXT_CHECK_MSG(bad[FXL_PERSP_EXACT] * 1000 <= covered, "exact: %d bad", bad[0]);
    FXT_CHECK_MSG(bad[FXL_PERSP_SUBDIV] * 200 <= covered, "subdiv: %d bad of %d", bad[1], covered);
    FXT_CHECK_MSG(bad[FXL_PERSP_AFFINE] > bad[FXL_PERSP_SUBDIV] * 3, "affine %d vs subdiv %d", bad[2], bad[1]);
}

/* Statistics: the cube shows 2 faces from this camera (8 triangles culled). */
static void test_stats(void)
{
    gu_target_t t;
    scene_build(&sb, SCENE_CUBE, 320, 240, 0);
    gu_open(&t, 320, 240, FXL_FMT_RGB565_LE, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
    gu_render(&t, &sb.scene);
    FXT_CHECK_EQ_I(t.r.stats.vertices_transformed, 24);
    FXT_CHECK_EQ_I(t.r.stats.tris_in, 12);
    FXT_CHECK_EQ_I(t.r.stats.tris_culled_backface, 8);
    FXT_CHECK_EQ_I(t.r.stats.tris_binned, 4);
    FXT_CHECK(t.r.stats.pixels_written > 5000);
    FXT_CHECK_EQ_I(t.r.stats.bytes_flushed, 320u * 240u * 2u);
    /* move the cube behind the camera: culled by its bounding sphere */
    sb.objects[0].model.m[14] = Q16(10.0);
    gu_render(&t, &sb.scene);
    FXT_CHECK_EQ_I(t.r.stats.objects_culled, 1);
    FXT_CHECK_EQ_I(t.r.stats.vertices_transformed, 0);
    gu_close(&t);
}

/* The post-transform vertex stays small: 20 bytes, plus u, v (8) when textures are in (and 4
 * bytes of padding where pointers are 64-bit: FXL_VERTEX_PAD). */
static void test_vertex_size(void)
{
    FXT_CHECK_EQ_I((int)sizeof(fxl_vertex_t), FXL_TEXTURE ? (FXL_VERTEX_PAD ? 32 : 28) : 20);
}

static void test_bad_arguments(void)
{
    fxl_renderer_t r;
    fxl_target_t tg;
    fxl_vertex_t v[4];
    fxl_tri_t tr[4];
    uint8_t buf[64];
    memset(&tg, 0, sizeof tg);
    tg.width = 8; tg.height = 8; tg.band_rows = 8; tg.color = buf; tg.format = FXL_FMT_GRAY4;
    FXT_CHECK_EQ_I(fxl_renderer_init(NULL, &tg, v, 4, tr, 4), FXL_ERR_ARG);
    FXT_CHECK_EQ_I(fxl_renderer_init(&r, &tg, NULL, 4, tr, 4), FXL_ERR_ARG);
    tg.band_rows = 9;
    FXT_CHECK_EQ_I(fxl_renderer_init(&r, &tg, v, 4, tr, 4), FXL_ERR_SIZE);
    tg.band_rows = 4; tg.format = FXL_FMT_MONO1;
    FXT_CHECK_EQ_I(fxl_renderer_init(&r, &tg, v, 4, tr, 4), FXL_ERR_SIZE);
    tg.format = 99;
    FXT_CHECK_EQ_I(fxl_renderer_init(&r, &tg, v, 4, tr, 4), FXL_ERR_FORMAT);
    tg.format = FXL_FMT_GRAY8;
    FXT_CHECK_EQ_I(fxl_renderer_init(&r, &tg, v, 4, tr, 4), FXL_OK);
    FXT_CHECK_EQ_I(fxl_render_frame(&r, NULL), FXL_ERR_ARG);
    /* too small vertex buffer: an error, no crash, nothing written out of bounds */
    scene_build(&sb, SCENE_CUBE, 8, 8, 0);
    FXT_CHECK_EQ_I(fxl_render_frame(&r, &sb.scene), FXL_ERR_VERTS_FULL);
    FXT_CHECK(strlen(fxl_status_str(FXL_ERR_VERTS_FULL)) > 0);
    /* bad index */
    {
        gu_target_t t;
        uint16_t idx[3] = { 0, 1, 77 };
        scene_build(&sb, SCENE_CUBE, 64, 64, 0);
        sb.meshes[0].indices = idx;
        sb.meshes[0].tri_count = 1;
        gu_open(&t, 64, 64, FXL_FMT_RGB888, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
        FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_ERR_MESH);
        gu_close(&t);
    }
    /* too small triangle buffer */
    {
        gu_target_t t;
        scene_build(&sb, SCENE_SPHERES, 64, 64, 0);
        gu_open(&t, 64, 64, FXL_FMT_RGB888, 0, scene_vert_cap(&sb), 10);
        FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_ERR_TRIS_FULL);
        FXT_CHECK(t.r.stats.tris_dropped > 0);
        FXT_CHECK(gu_guards_ok(&t));
        gu_close(&t);
    }
}

/* The optional clock fills the stage time slots (a fake tick counter here). */
static uint32_t fake_ticks;
static uint32_t fake_clock(void *user)
{
    (void)user;
    return fake_ticks += 7;
}

static void test_stage_clock(void)
{
    gu_target_t t;
    int k;
    scene_build(&sb, SCENE_DEMO, 160, 120, 0);
    gu_open(&t, 160, 120, FXL_FMT_RGB565_LE, 16, scene_vert_cap(&sb), scene_tri_cap(&sb));
    gu_render(&t, &sb.scene);
    for (k = 0; k < FXL_STAGE_COUNT; k++)
        FXT_CHECK_EQ_I(t.r.stats.time[k], 0);            /* no clock: no times */
    fxl_renderer_set_clock(&t.r, fake_clock, NULL);
    fxl_renderer_invalidate(&t.r);
    gu_render(&t, &sb.scene);
    for (k = 0; k < FXL_STAGE_COUNT; k++)
        FXT_CHECK_MSG(t.r.stats.time[k] > 0, "stage %d has no time", k);
    gu_close(&t);
}

/* Two renderers (two displays) interleaved give the images each gives alone: no state is
 * shared between them. */
static void test_two_renderers(void)
{
    static scene_buf_t sb2;
    gu_target_t a, b, a1, b1;
    int f;
    scene_build(&sb, SCENE_DEMO, 160, 120, 0);
    scene_build(&sb2, SCENE_CUBE, 128, 64, 0);
    gu_open(&a, 160, 120, FXL_FMT_RGB565_BE, 8, scene_vert_cap(&sb), scene_tri_cap(&sb));
    gu_open(&b, 128, 64, FXL_FMT_MONO1, 16, scene_vert_cap(&sb2), scene_tri_cap(&sb2));
    for (f = 0; f < 3; f++) {
        scene_build(&sb, SCENE_DEMO, 160, 120, f);
        scene_build(&sb2, SCENE_CUBE, 128, 64, f);
        FXT_CHECK_EQ_I(gu_render(&a, &sb.scene), FXL_OK);
        FXT_CHECK_EQ_I(gu_render(&b, &sb2.scene), FXL_OK);
    }
    gu_open(&a1, 160, 120, FXL_FMT_RGB565_BE, 0, scene_vert_cap(&sb), scene_tri_cap(&sb));
    gu_open(&b1, 128, 64, FXL_FMT_MONO1, 0, scene_vert_cap(&sb2), scene_tri_cap(&sb2));
    gu_render(&a1, &sb.scene);
    gu_render(&b1, &sb2.scene);
    FXT_CHECK(memcmp(a.frame, a1.frame, fxl_band_bytes(160, 120, FXL_FMT_RGB565_BE)) == 0);
    FXT_CHECK(memcmp(b.frame, b1.frame, fxl_band_bytes(128, 64, FXL_FMT_MONO1)) == 0);
    gu_close(&a); gu_close(&b); gu_close(&a1); gu_close(&b1);
}

/* The vertex loop of objects without normals, skinning or texture coordinates (64-bit hosts
 * at -O2 have a loop of their own for them) against the general loop, which a lit material
 * takes: the same screen positions, depths, clip w and outcodes for random points at every
 * scale, in front of, around and behind the camera (on other builds both are the same loop). */
static void test_plain_vertices_match_general(void)
{
#if FXL_LIGHTING
    enum { N = 8192 };
    static q16_vec3_t pos[N], nrm[N];
    static fxl_color_t col[N];
    static fxl_vertex_t plain[N];
    static const uint16_t idx[3] = { 0, 1, 2 };
    fxl_mesh_t mesh;
    fxl_material_t mat;
    fxl_object_t obj;
    fxl_scene_t scene;
    uint32_t seed = 12345u;
    int pass, i, differ = 0, inside = 0;
    scene_build(&sb, SCENE_CUBE, 320, 240, 0);
    scene = sb.scene;
    for (i = 0; i < N; i++) {
        /* scale 2^(i % 16 - 4) units: from a quarter unit to 2^11 around the origin */
        const int sh = 12 + (i % 16);
        int k;
        q16_t c[3];
        for (k = 0; k < 3; k++) {
            seed = seed * 1664525u + 1013904223u;
            c[k] = (q16_t)((int32_t)(seed >> 1) >> (31 - sh)) - ((q16_t)1 << (sh - 1));
        }
        pos[i] = q16_vec3(c[0], c[1], c[2]);
        nrm[i] = q16_vec3(0, 0, Q16_ONE);
        col[i] = (fxl_color_t)(seed & 0xFFFFFFu);
    }
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = pos;
    mesh.colors = col;
    mesh.normals = nrm;
    mesh.indices = idx;
    mesh.vertex_count = N;
    mesh.tri_count = 1;
    fxl_mesh_compute_bounds(&mesh);
    memset(&mat, 0, sizeof mat);
    mat.color = 0x808080u;
    mat.state.depth_test = mat.state.depth_write = 1;
    memset(&obj, 0, sizeof obj);
    obj.mesh = &mesh;
    obj.material = &mat;
    q16_mat4_identity(&obj.model);
    scene.objects = &obj;
    scene.object_count = 1;
    for (pass = 0; pass < 2; pass++) {
        gu_target_t t;
        mat.state.shade = pass == 0 ? FXL_SHADE_GOURAUD : FXL_SHADE_LIT;
        gu_open(&t, 320, 240, FXL_FMT_RGB888, 0, N + 256u, 16u);
        FXT_CHECK_EQ_I(gu_render(&t, &scene), FXL_OK);
        FXT_CHECK_EQ_I((int)t.r.stats.vertices_transformed, N);
        for (i = 0; i < N; i++) {
            const fxl_vertex_t *v = &t.verts[i];
            if (pass == 0) {
                plain[i] = *v;
                inside += v->clip == 0;
            } else if (v->sx != plain[i].sx || v->sy != plain[i].sy || v->sz != plain[i].sz ||
                       v->cw != plain[i].cw || v->clip != plain[i].clip) {
                if (differ++ < 4)
                    printf("vertex %d: plain (%ld %ld %ld w %ld oc %u) general (%ld %ld %ld w %ld oc %u)\n", i,
                           (long)plain[i].sx, (long)plain[i].sy, (long)plain[i].sz, (long)plain[i].cw,
                           (unsigned)plain[i].clip, (long)v->sx, (long)v->sy, (long)v->sz, (long)v->cw,
                           (unsigned)v->clip);
            }
        }
        gu_close(&t);
    }
    FXT_CHECK_EQ_I(differ, 0);
    FXT_CHECK_MSG(inside > N / 16 && inside < N - N / 16, "%d of %d vertices inside", inside, N);
#endif
}

#if FXL_SKINNING && FXL_CLIP
/* The wide triangle of test_clip_beyond_q16 as a skin: bind positions with the first two
 * vertices at x 0, one bone per vertex moving them out to gu_wide_tri_pos. */
static void wide_skin(q16_vec3_t bind[3], q16_mat4_t bones[3], fxl_skin_weights_t wt[3],
                      fxl_skin_t *skin)
{
    int i;
    memset(wt, 0, 3 * sizeof *wt);
    for (i = 0; i < 3; i++) {
        bind[i] = gu_wide_tri_pos[i];
        bind[i].x = i < 2 ? 0 : gu_wide_tri_pos[i].x;
        q16_mat4_translate(&bones[i], i < 2 ? gu_wide_tri_pos[i].x : 0, 0, 0);
        wt[i].bone[0] = (uint8_t)i;
        wt[i].count = 1;
    }
    skin->weights = wt;
    skin->bones = bones;
    skin->vertex_count = 3;
    skin->bone_count = 3;
}

/* Change tracking and skins: an object skinned in one frame and rigid in the next (its skin
 * dropped, mesh, model and material the same) kept the skinned pixels, since a skinned
 * object's signature left the skin out and a rigid one is redrawn only when it changes. */
static void test_skin_dropped_is_redrawn(void)
{
    const int w = 128, h = 64;
    q16_vec3_t bind[3];
    q16_mat4_t bones[3];
    fxl_skin_weights_t wt[3];
    fxl_skin_t skin;
    gu_tri_scene_t ts;
    gu_target_t t, full;
    uint32_t bytes = fxl_band_bytes((uint16_t)w, (uint16_t)h, FXL_FMT_RGB888);
    wide_skin(bind, bones, wt, &skin);
    gu_tri_scene(&ts, bind);
    ts.obj.skin = &skin;
    FXT_CHECK_EQ_I(gu_open(&t, w, h, FXL_FMT_RGB888, 0, 16, 16), FXL_OK);
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_OK);
    ts.obj.skin = NULL;   /* the same object, rigid now: at its bind positions */
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_OK);
    FXT_CHECK_EQ_I(gu_open(&full, w, h, FXL_FMT_RGB888, 0, 16, 16), FXL_OK);
    FXT_CHECK_EQ_I(gu_render(&full, &ts.scene), FXL_OK);
    FXT_CHECK_MSG(memcmp(t.frame, full.frame, bytes) == 0, "the skinned pixels stayed");
    /* and skinned again */
    ts.obj.skin = &skin;
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_OK);
    FXT_CHECK_EQ_I(gu_render(&full, &ts.scene), FXL_OK);
    FXT_CHECK(memcmp(t.frame, full.frame, bytes) == 0);
    gu_close(&full);
    gu_close(&t);
}

/* A skinned pose far outside the bind pose's sphere, with clip coordinates beyond the q16
 * range: the triangle of test_clip_beyond_q16 (gu_tri_scene at gu_wide_tri_pos), its
 * vertices 15,528 and 12,536 units to the sides put there by two bones from a bind pose 25
 * units across. The
 * clip-coordinate shift is found from the box around the bind box's images under the
 * bones, so the image is the reference's (found from the bind pose's sphere, the shift was
 * 0: the saturated clip coordinates moved the near-plane crossing across the screen).
 * Then skins the renderer cannot use: a bone out of range, weights above one. */
static void test_skin_beyond_bind(void)
{
    const int w = 128, h = 64;
    uint8_t *a = malloc((size_t)w * h * 3);
    q16_vec3_t bind[3];
    q16_mat4_t bones[3];
    fxl_skin_weights_t wt[3];
    fxl_skin_t skin;
    gu_tri_scene_t ts, baked;
    gu_target_t t;
    int bad, covered;
    wide_skin(bind, bones, wt, &skin);
    gu_tri_scene(&ts, bind);
    ts.obj.skin = &skin;
    FXT_CHECK(ts.mesh.bound_radius < Q16(30.0));
    FXT_CHECK_EQ_I(gu_open(&t, w, h, FXL_FMT_RGB888, 0, 16, 16), FXL_OK);
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_OK);
    FXT_CHECK_EQ_I(t.r.stats.tris_clipped, 1);
    gu_to_rgb(&t, a);
    /* the reference draws the pose: the same triangle at the skinned positions */
    gu_tri_scene(&baked, gu_wide_tri_pos);
    bad = gu_bad_vs_ref(a, &baked.scene, w, h, &covered);
    FXT_CHECK_MSG(covered > w * h / 8, "%d pixels covered", covered);
    FXT_CHECK_MSG(bad * 1000 <= covered, "%d of %d covered pixels not the reference's", bad, covered);
    /* skins the renderer cannot use: an error before anything is drawn */
    wt[1].bone[0] = 3;
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_ERR_MESH);
    FXT_CHECK_EQ_I(t.r.stats.tris_clipped, 0);   /* the refused frame's stats, not the last one's */
    FXT_CHECK_EQ_I(t.r.stats.objects_drawn, 0);
    {
        uint8_t *b = malloc((size_t)w * (size_t)h * 3u);
        FXT_CHECK(b != NULL);
        if (b) {
            gu_to_rgb(&t, b);
            FXT_CHECK_MSG(memcmp(a, b, (size_t)w * (size_t)h * 3u) == 0, "a refused frame drew");
            free(b);
        }
    }
    wt[1].bone[0] = 1;
    wt[2].count = 4;
    wt[2].w[0] = wt[2].w[1] = wt[2].w[2] = 30000;   /* four weights summing to 90,000 / 65,536 */
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_ERR_MESH);
    wt[2].count = 5;
    wt[2].w[0] = wt[2].w[1] = wt[2].w[2] = 0;
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_ERR_MESH);
    wt[2].count = 1;
    FXT_CHECK_EQ_I(gu_render(&t, &ts.scene), FXL_OK);
    FXT_CHECK(t.r.stats.pixels_written > 0);
    FXT_CHECK(gu_guards_ok(&t));
    gu_close(&t);
    free(a);
}
#endif

int main(void)
{
    FXT_RUN(test_format_layouts);
    FXT_RUN(test_vertex_size);
    FXT_RUN(test_bad_arguments);
    FXT_RUN(test_vertex_positions);
    FXT_RUN(test_plain_vertices_match_general);
    FXT_RUN(test_ref_cube);
    FXT_RUN(test_ref_spheres);
    FXT_RUN(test_ref_fans);
    FXT_RUN(test_ref_heightfield);
    FXT_RUN(test_ref_textured);
    FXT_RUN(test_ref_big12);
    FXT_RUN(test_ref_demo);
    FXT_RUN(test_ref_far_geometry);
    FXT_RUN(test_ref_box_past_int_range);
    FXT_RUN(test_metric_detects_flip);
    FXT_RUN(test_ref_small_targets);
    FXT_RUN(test_metric_detects_dropped_triangle);
    FXT_RUN(test_fan48_exact_coverage);
    FXT_RUN(test_needles_exact_coverage);
    FXT_RUN(test_overdraw_counter_counts);
    FXT_RUN(test_heightfield_no_holes);
    FXT_RUN(test_bands_bit_identical);
    FXT_RUN(test_formats_agree);
    FXT_RUN(test_dirty_rects);
    FXT_RUN(test_dirty_tracking);
    FXT_RUN(test_perspective_modes);
    FXT_RUN(test_stats);
    FXT_RUN(test_stage_clock);
    FXT_RUN(test_two_renderers);
#if FXL_SKINNING && FXL_CLIP
    FXT_RUN(test_skin_beyond_bind);
    FXT_RUN(test_skin_dropped_is_redrawn);
#endif
    return fxt_done("render");
}
