/* Picking against the rasterizer and against a double reference.
 *
 * Each scene is drawn by fxl_render_frame with a distinct flat colour per object (depth
 * test on), so the frame is an object-id image; then every pixel is picked. A pixel may
 * disagree only when it lies within 1 px of an edge of the id image (a silhouette or an
 * intersection curve), and at most 0.1 % of the pixels may disagree. */
#include <math.h>
#include "fxt.h"
#include "fixel/pick.h"
#include "pick_scenes.h"

#define PI 3.14159265358979323846

static double from_q16(q16_t x) { return (double)x / 65536.0; }

/* ---------------------------------------------------------------- rasterized id image */
static uint8_t g_color[PS_MAX_W * PS_MAX_H * 3];
static uint16_t g_depth[PS_MAX_W * PS_MAX_H * 2];
static fxl_vertex_t g_verts[8192];
static fxl_tri_t g_tris[8192];
static int g_id[PS_MAX_W * PS_MAX_H];     /* rasterized object id, -1 background */
static int g_pick[PS_MAX_W * PS_MAX_H];

/* Renders s with object i in colour (i + 1) * 37 ... (distinct), fills g_id. */
static int raster_ids(ps_scene_t *s, int w, int h)
{
    fxl_renderer_t r;
    fxl_target_t t;
    int i, x, y, st;
    memset(&t, 0, sizeof t);
    t.width = (uint16_t)w;
    t.height = (uint16_t)h;
    t.format = FXL_FMT_RGB888;
    t.band_rows = (uint16_t)h;
    t.color = g_color;
    t.depth = g_depth;
    for (i = 0; i < s->scene.object_count; i++) {
        s->mats[i].color = ps_id_color(i);
        s->mats[i].state.shade = FXL_SHADE_FLAT;
        s->mats[i].texture = NULL;
        s->mats[i].specular = 0;
    }
    s->scene.clear_color = 0;
    st = fxl_renderer_init(&r, &t, g_verts, 8192, g_tris, 8192);
    if (st != FXL_OK)
        return st;
    st = fxl_render_frame(&r, &s->scene);
    if (st != FXL_OK)
        return st;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            fxl_color_t c = fxl_get_pixel(g_color, (uint16_t)w, FXL_FMT_RGB888, x, y);
            g_id[y * w + x] = ps_color_id(c, s->scene.object_count);
        }
    return FXL_OK;
}

static int near_edge(int w, int h, int x, int y)
{
    int dx, dy, id = g_id[y * w + x];
    for (dy = -1; dy <= 1; dy++)
        for (dx = -1; dx <= 1; dx++) {
            int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h)
                continue;
            if (g_id[yy * w + xx] != id)
                return 1;
        }
    return 0;
}

static void check_scene(int which, int w, int h)
{
    static ps_scene_t s;
    static fxl_pick_obj_t objs[PS_MAX_OBJ];
    fxl_pick_ctx_t ctx;
    int x, y, differ = 0, far_from_edge = 0, covered = 0, unknown = 0, same_api = 0;
    uint32_t flags;
    ps_build(&s, which, w, h);
    FXT_CHECK_EQ_I(raster_ids(&s, w, h), FXL_OK);
    FXT_CHECK_EQ_I(fxl_pick_prepare(&ctx, &s.scene, (uint16_t)w, (uint16_t)h, objs), FXL_OK);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            fxl_pick_hit_t hit;
            int id = g_id[y * w + x];
            flags = ((x + y) % 8 == 0) ? FXL_PICK_NO_SPHERE : 0;   /* both paths agree */
            FXT_CHECK(fxl_pick_at(&ctx, x, y, flags, &hit) == FXL_OK);
            if ((x * 7 + y * 13) % 97 == 0) {
                /* the one-call form gives the same hit */
                fxl_pick_hit_t h2;
                FXT_CHECK(fxl_pick(&s.scene, (uint16_t)w, (uint16_t)h, x, y, 0, &h2) == FXL_OK);
                FXT_CHECK(memcmp(&hit, &h2, sizeof hit) == 0);
                same_api++;
            }
            g_pick[y * w + x] = hit.object;
            if (id == -2)
                unknown++;
            if (id >= 0)
                covered++;
            if (hit.object != id) {
                differ++;
                if (!near_edge(w, h, x, y)) {
                    far_from_edge++;
                    if (far_from_edge <= 5)
                        printf("    %s: pixel (%d, %d) raster %d pick %d\n", ps_name(which), x, y,
                               id, hit.object);
                }
            }
        }
    printf("  %-10s %dx%d: %d covered pixels, %d differ (%.4f %%), %d not near an edge\n",
           ps_name(which), w, h, covered, differ, 100.0 * differ / (w * h), far_from_edge);
    FXT_CHECK_EQ_I(unknown, 0);
    FXT_CHECK_EQ_I(far_from_edge, 0);
    FXT_CHECK_MSG(differ * 1000 <= w * h, "%d of %d pixels differ", differ, w * h);
    FXT_CHECK(covered > w * h / 10);
    FXT_CHECK(same_api > 0);
}

static void test_scenes_vs_raster(void)
{
    int k;
    for (k = 0; k < PS_COUNT; k++)
        check_scene(k, 320, 240);
    check_scene(0, 128, 64);
}

/* The ray of a pixel centre projects back onto that centre: its points 2 and 20 units
 * along within 0.02 px, its origin (on the near plane, where one ulp is 0.006 px) within
 * 0.05 px; both far below the 1/16 px of vertex positions. */
static void test_ray_through_pixel(void)
{
    static ps_scene_t s;
    int k, worst_i = 0;
    double worst = 0, worst_near = 0, worst_o = 0;
    ps_build(&s, 0, 320, 240);
    for (k = 0; k < 2000; k++) {
        int x = (k * 37) % 320, y = (k * 53) % 240, j;
        q16_ray_t r;
        double vp[16], pts[3][3], clip[4];
        FXT_CHECK(fxl_pick_ray(&s.scene.camera, 320, 240, (q16_t)(x * 65536 + 32768),
                               (q16_t)(y * 65536 + 32768), &r) == FXL_OK);
        ps_viewproj_double(&s.scene.camera, vp);
        for (j = 0; j < 3; j++) {
            pts[0][j] = from_q16(((const q16_t *)&r.o)[j]);
            pts[1][j] = pts[0][j] + 2.0 / FXL_PICK_DIR_LEN * from_q16(((const q16_t *)&r.d)[j]);
            pts[2][j] = pts[0][j] + 20.0 / FXL_PICK_DIR_LEN * from_q16(((const q16_t *)&r.d)[j]);
        }
        for (j = 0; j < 3; j++) {
            int i;
            double sx, sy, e;
            for (i = 0; i < 4; i++)
                clip[i] = vp[i] * pts[j][0] + vp[4 + i] * pts[j][1] + vp[8 + i] * pts[j][2] + vp[12 + i];
            sx = (clip[0] / clip[3] * 0.5 + 0.5) * 320;
            sy = (0.5 - clip[1] / clip[3] * 0.5) * 240;
            e = hypot(sx - (x + 0.5), sy - (y + 0.5));
            if (j == 0) {
                if (e > worst_o) worst_o = e;
            } else if (e > worst) {
                worst = e;
                worst_i = k;
            }
            if (j == 0 && fabs(clip[2] / clip[3] + 1) > worst_near)
                worst_near = fabs(clip[2] / clip[3] + 1);
        }
        FXT_CHECK(abs(q16_vec3_length(r.d) - Q16(FXL_PICK_DIR_LEN)) <= 64);
    }
    printf("  ray through pixel: max %.5f px off the centre (case %d), origin %.4f px and z_ndc"
           " within %.2e of -1\n", worst, worst_i, worst_o, worst_near);
    FXT_CHECK(worst < 0.02);
    FXT_CHECK(worst_o < 0.05);
    FXT_CHECK(worst_near < 1e-3);
}

/* Barycentrics and depth of a hit against the double ray cast of the same mesh. */
static void test_hit_fields(void)
{
    static ps_scene_t s;
    int x, y, n = 0;
    double worst_b = 0, worst_d = 0;
    ps_build(&s, 0, 320, 240);
    for (y = 3; y < 240; y += 7)
        for (x = 5; x < 320; x += 11) {
            fxl_pick_hit_t hit;
            double b[3], depth;
            int obj, tri;
            FXT_CHECK(fxl_pick(&s.scene, 320, 240, x, y, 0, &hit) == FXL_OK);
            if (!ps_ref_pick(&s, 320, 240, x, y, &obj, &tri, b, &depth))
                continue;
            if (hit.object != obj || (uint32_t)tri != hit.triangle)
                continue;   /* edges and ties are judged by the id test above */
            n++;
            FXT_CHECK_EQ_I(hit.b0 + hit.b1 + hit.b2, Q16_ONE);
            {
                /* The point the barycentrics name, and the depth, against the reference. A
                 * lateral error e of the ray moves the hit along the surface by e / cos i
                 * (incidence i), so both are judged as error * cos i: what the ray's own
                 * precision accounts for. (The barycentrics themselves also grow without
                 * bound on slivers; the point does not.) */
                double P[3][3], hb[3] = { from_q16(hit.b0), from_q16(hit.b1), from_q16(hit.b2) }, e2 = 0;
                double e1v[3], e2v[3], nv[3], dv[3], cosi, nl, dl;
                q16_ray_t ray;
                int c;
                ps_tri_world(&s, obj, tri, P);
                for (c = 0; c < 3; c++) {
                    double dc = (hb[0] - b[0]) * P[0][c] + (hb[1] - b[1]) * P[1][c] + (hb[2] - b[2]) * P[2][c];
                    e2 += dc * dc;
                    e1v[c] = P[1][c] - P[0][c];
                    e2v[c] = P[2][c] - P[0][c];
                }
                nv[0] = e1v[1] * e2v[2] - e1v[2] * e2v[1];
                nv[1] = e1v[2] * e2v[0] - e1v[0] * e2v[2];
                nv[2] = e1v[0] * e2v[1] - e1v[1] * e2v[0];
                fxl_pick_ray(&s.scene.camera, 320, 240, (q16_t)(x * 65536 + 32768), (q16_t)(y * 65536 + 32768), &ray);
                dv[0] = from_q16(ray.d.x); dv[1] = from_q16(ray.d.y); dv[2] = from_q16(ray.d.z);
                nl = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
                dl = sqrt(dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]);
                cosi = fabs(nv[0] * dv[0] + nv[1] * dv[1] + nv[2] * dv[2]) / (nl * dl);
                worst_b = fmax(worst_b, sqrt(e2) * cosi);
                worst_d = fmax(worst_d, fabs(from_q16(hit.depth) - depth) * cosi);
            }
        }
    printf("  hit fields: %d hits, max error of the barycentric point %.2e units, of the depth %.2e"
           " units (times cos incidence)\n", n,
           worst_b, worst_d);
    FXT_CHECK(n > 200);
    FXT_CHECK(worst_b < 5e-4);
    FXT_CHECK(worst_d < 5e-4);
}

static void test_misses_and_args(void)
{
    static ps_scene_t s;
    fxl_pick_hit_t hit;
    ps_build(&s, 0, 320, 240);
    FXT_CHECK(fxl_pick(&s.scene, 320, 240, 320, 0, 0, &hit) == FXL_ERR_ARG);
    FXT_CHECK(fxl_pick(&s.scene, 320, 240, -1, 0, 0, &hit) == FXL_ERR_ARG);
    FXT_CHECK(fxl_pick(NULL, 320, 240, 0, 0, 0, &hit) == FXL_ERR_ARG);
    /* a singular camera */
    memset(&s.scene.camera.proj, 0, sizeof s.scene.camera.proj);
    FXT_CHECK(fxl_pick(&s.scene, 320, 240, 10, 10, 0, &hit) == FXL_ERR_ARG);
    /* background */
    ps_build(&s, 0, 320, 240);
    FXT_CHECK(fxl_pick(&s.scene, 320, 240, 0, 0, 0, &hit) == FXL_OK);
    FXT_CHECK_EQ_I(hit.object, -1);
    /* everything beyond the far plane: nothing */
    q16_mat4_perspective(&s.scene.camera.proj, Q16_DEG(60), Q16(320.0 / 240), Q16(0.5), Q16(1.0));
    FXT_CHECK(fxl_pick(&s.scene, 320, 240, 160, 120, 0, &hit) == FXL_OK);
    FXT_CHECK_EQ_I(hit.object, -1);
}

int main(void)
{
    FXT_RUN(test_ray_through_pixel);
    FXT_RUN(test_hit_fields);
    FXT_RUN(test_misses_and_args);
    FXT_RUN(test_scenes_vs_raster);
    return fxt_done("pick");
}
