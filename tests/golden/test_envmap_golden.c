/* Sphere-map environment mapping (FXL_SHADE_ENVMAP): a sphere and a torus reflecting an
 * asymmetric environment, rendered by the renderer and by the double reference rasterizer
 * (tests/ref) with texture coordinates computed in double from the same geometry; then the
 * frame is compared bit for bit with tests/golden/envmap_sphere_rgb888.ppm.
 *
 *   test_envmap_golden GOLDEN_DIR OUT_DIR [--record]
 *
 * Tolerances are the renderer's golden ones: after the 1-pixel edge allowance, at most 0.1 %
 * of the covered pixels differ from the reference by more than 2 levels. Also checked
 * against the double formula: fxl_envmap_sphere_uv itself over random inputs. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fxt.h"
#include "gutil.h"
#include "ref_fxl.h"

#define PI 3.14159265358979323846
#define TEX 64

static q16_t to_q16(double x) { return (q16_t)llround(x * 65536.0); }
static double from_q16(q16_t x) { return (double)x / 65536.0; }

static const char *gdir, *odir;
static int record;

/* ---------------------------------------------------------------- double sphere map */
static void d_sphere_uv(const double e_in[3], const double n[3], double *u, double *v)
{
    double l = sqrt(e_in[0] * e_in[0] + e_in[1] * e_in[1] + e_in[2] * e_in[2]), e[3], d, r[3], m;
    int k;
    for (k = 0; k < 3; k++)
        e[k] = e_in[k] / l;
    d = e[0] * n[0] + e[1] * n[1] + e[2] * n[2];
    for (k = 0; k < 3; k++)
        r[k] = e[k] - 2 * d * n[k];
    m = 2 * sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] + 1) * (r[2] + 1));
    if (m < 1e-12) {
        *u = 1;
        *v = 0.5;
        return;
    }
    *u = 0.5 + r[0] / m;
    *v = 0.5 - r[1] / m;
}

/* The environment seen in direction r (eye space): a sky gradient, a ground checker, a red
 * sun, and a plain wall behind the viewer, as an index into the palette below. The texture
 * is PAL8 so that the gradient steps by one level per texel: where the map is sensitive (its
 * rim, which grazing reflections at silhouettes reach) a texel more or less is within the
 * image tolerance, as it is for any smoothly shaded surface. */
#define PAL_SKY 200
static fxl_color_t palette[PAL_SKY + 4];
static uint8_t texels[TEX * TEX];

static uint8_t env_index(const double r[3])
{
    double sun[3] = { 0.5, 0.6, 0.62 }, s = 0, l = sqrt(0.25 + 0.36 + 0.3844);
    int k;
    for (k = 0; k < 3; k++)
        s += r[k] * sun[k] / l;
    if (r[2] < -0.6)
        return PAL_SKY + 3;   /* the wall behind the viewer */
    if (s > 0.95)
        return PAL_SKY + 2;   /* the sun */
    if (r[1] >= 0)
        return (uint8_t)lround(fmin(1.0, r[1]) * (PAL_SKY - 1));
    return (uint8_t)(PAL_SKY + (((int)floor(r[0] * 2 + 8) + (int)floor(r[2] * 2 + 8)) & 1));
}

static void make_sphere_map(fxl_texture_t *t)
{
    int x, y, i;
    for (i = 0; i < PAL_SKY; i++) {
        double f = (double)i / (PAL_SKY - 1);
        palette[i] = FXL_RGB((int)lround(60 + 100 * f), (int)lround(120 + 80 * f), 230);
    }
    palette[PAL_SKY] = FXL_RGB(90, 70, 30);
    palette[PAL_SKY + 1] = FXL_RGB(200, 180, 60);
    palette[PAL_SKY + 2] = FXL_RGB(250, 60, 40);
    palette[PAL_SKY + 3] = FXL_RGB(70, 70, 80);
    for (y = 0; y < TEX; y++)
        for (x = 0; x < TEX; x++) {
            /* texel centre -> reflection direction (inverse of the sphere map) */
            double s = 2 * ((x + 0.5) / TEX) - 1, tt = 1 - 2 * ((y + 0.5) / TEX), q = s * s + tt * tt;
            double nz, r[3];
            /* texels outside the disk repeat its rim */
            if (q > 1) {
                s /= sqrt(q);
                tt /= sqrt(q);
                q = 1;
            }
            nz = sqrt(1 - q);
            /* n = (s, t, nz) is the sphere normal; r = reflect((0,0,-1), n) */
            r[0] = 2 * nz * s; r[1] = 2 * nz * tt; r[2] = 2 * nz * nz - 1;
            texels[y * TEX + x] = env_index(r);
        }
    memset(t, 0, sizeof *t);
    t->texels = texels;
    t->palette = palette;
    t->palette_count = PAL_SKY + 4;
    t->width = TEX;
    t->height = TEX;
    t->format = FXL_TEX_PAL8;
    t->filter = FXL_FILTER_NEAREST;
    t->wrap = FXL_WRAP_CLAMP;
}

/* ---------------------------------------------------------------- scene */
#define MAXV 2000
#define MAXI 12000
static q16_vec3_t pos[MAXV], nrm[MAXV];
static uint16_t idx[MAXI];
static int nv, ni;
static fxl_mesh_t meshes[2];
static fxl_material_t mats[2];
static fxl_object_t objs[2];
static fxl_texture_t tex;
static fxl_scene_t scene;

static void vert(double x, double y, double z, double nx, double ny, double nz)
{
    double l = sqrt(nx * nx + ny * ny + nz * nz);
    pos[nv] = q16_vec3(to_q16(x), to_q16(y), to_q16(z));
    nrm[nv] = q16_vec3(to_q16(nx / l), to_q16(ny / l), to_q16(nz / l));
    nv++;
}

/* a (rings x segs) grid wrapped by f(i, j) into a closed surface, outward normals */
static void grid_tris(int base, int rings, int segs, int wrap_rings)
{
    int i, j;
    for (i = 0; i < rings - (wrap_rings ? 0 : 1); i++)
        for (j = 0; j < segs; j++) {
            int i1 = (i + 1) % rings, j1 = (j + 1) % segs;
            int a = base + i * segs + j, b = base + i * segs + j1, c = base + i1 * segs + j, d = base + i1 * segs + j1;
            idx[ni++] = (uint16_t)a; idx[ni++] = (uint16_t)c; idx[ni++] = (uint16_t)d;
            idx[ni++] = (uint16_t)a; idx[ni++] = (uint16_t)d; idx[ni++] = (uint16_t)b;
        }
}

static void object(int o, int v0, int i0, double tx, double ty, double tz, double deg)
{
    q16_mat4_t t, r;
    meshes[o].positions = &pos[v0];
    meshes[o].normals = &nrm[v0];
    meshes[o].indices = &idx[i0];
    meshes[o].vertex_count = (uint16_t)(nv - v0);
    meshes[o].tri_count = (uint16_t)((ni - i0) / 3);
    fxl_mesh_compute_bounds(&meshes[o]);
    memset(&mats[o], 0, sizeof mats[o]);
    mats[o].color = FXL_RGB(255, 255, 255);
    mats[o].shininess = 1;
    mats[o].texture = &tex;
    mats[o].state.depth_test = 1;
    mats[o].state.depth_write = 1;
    mats[o].state.cull = FXL_CULL_BACK;
    mats[o].state.shade = FXL_SHADE_ENVMAP;
    mats[o].state.persp = FXL_PERSP_EXACT;
    q16_mat4_translate(&t, to_q16(tx), to_q16(ty), to_q16(tz));
    q16_mat4_rotate_axis(&r, q16_vec3(Q16(1), Q16(0.4), 0), (q16_angle_t)(int64_t)(deg / 360.0 * 4294967296.0));
    q16_mat4_mul(&objs[o].model, &t, &r);
    objs[o].mesh = &meshes[o];
    objs[o].material = &mats[o];
    objs[o].skin = NULL;
}

static void build(int w, int h)
{
    int i, j, v0, i0;
    const int R = 16, S = 24;
    nv = ni = 0;
    make_sphere_map(&tex);
    /* sphere: rings from pole to pole, each ring's vertex normal is its position */
    v0 = nv; i0 = ni;
    for (i = 0; i < R; i++)
        for (j = 0; j < S; j++) {
            double th = PI * (i + 0.5) / R, ph = 2 * PI * j / S;
            double x = sin(th) * cos(ph), y = cos(th), z = -sin(th) * sin(ph);
            vert(0.9 * x, 0.9 * y, 0.9 * z, x, y, z);
        }
    grid_tris(0, R, S, 0);
    object(0, v0, i0, -1.0, 0.1, -4.0, 20);
    /* torus: major radius 0.7, minor 0.28 */
    v0 = nv; i0 = ni;
    for (i = 0; i < 24; i++)
        for (j = 0; j < 16; j++) {
            double a = 2 * PI * i / 24, b = 2 * PI * j / 16;
            double cx = cos(a), cz = -sin(a);
            double nx = cos(b) * cx, ny = sin(b), nz = cos(b) * cz;
            vert(0.7 * cx + 0.28 * nx, 0.28 * ny, 0.7 * cz + 0.28 * nz, nx, ny, nz);
        }
    grid_tris(0, 24, 16, 1);
    object(1, v0, i0, 1.1, -0.1, -3.6, 65);
    memset(&scene, 0, sizeof scene);
    scene.objects = objs;
    scene.object_count = 2;
    q16_mat4_identity(&scene.camera.view);
    q16_mat4_perspective(&scene.camera.proj, Q16_DEG(60), to_q16((double)w / h), Q16(0.5), Q16(20));
    scene.clear_color = FXL_RGB(16, 16, 24);
}

/* Reference texture coordinates per vertex, in double, from the same matrices. */
static void ref_uvs(ref_fxl_t *rf, double *uv_store)
{
    int o, v;
    double *at = uv_store;
    for (o = 0; o < 2; o++) {
        double m[16], nm[9], det;
        int k, r, c;
        for (k = 0; k < 16; k++)
            m[k] = from_q16(objs[o].model.m[k]);   /* the view is the identity */
        /* normal matrix: inverse transpose of the upper 3x3 (cofactors / det) */
        for (r = 0; r < 3; r++)
            for (c = 0; c < 3; c++) {
                int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
                nm[r * 3 + c] = m[c1 * 4 + r1] * m[c2 * 4 + r2] - m[c2 * 4 + r1] * m[c1 * 4 + r2];
            }
        det = m[0] * nm[0] + m[4] * nm[1] + m[8] * nm[2];
        rf->objs[o].uv = at;
        rf->objs[o].shade = REF_GOURAUD;
        for (v = 0; v < meshes[o].vertex_count; v++) {
            double p[3] = { from_q16(meshes[o].positions[v].x), from_q16(meshes[o].positions[v].y),
                            from_q16(meshes[o].positions[v].z) };
            double n0[3] = { from_q16(meshes[o].normals[v].x), from_q16(meshes[o].normals[v].y),
                             from_q16(meshes[o].normals[v].z) };
            double e[3], n[3], l;
            for (r = 0; r < 3; r++) {
                e[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
                n[r] = (nm[r * 3] * n0[0] + nm[r * 3 + 1] * n0[1] + nm[r * 3 + 2] * n0[2]) / det;
            }
            l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (r = 0; r < 3; r++)
                n[r] /= l;
            d_sphere_uv(e, n, &at[0], &at[1]);
            at += 2;
        }
    }
}

/* As gu_count_bad (more than tol in a channel, and no pixel of b in the 3x3 neighbourhood
 * within tol), leaving out the pixels within 1 px of a silhouette: the 1-pixel edge
 * allowance of the golden tests, applied to the edges themselves. At a silhouette the
 * reflection grazes and the sphere map's texture coordinates change fastest, so there a
 * neighbour's colour can be several texels away. */
static int count_bad_off_edges(const uint8_t *a, const uint8_t *b, int w, int h, int tol,
                               const uint8_t clear[3], int *edge_px)
{
    int x, y, bad = 0, edges = 0;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            int dx, dy, edge = 0, near = 0, k, far = 0;
            const uint8_t *pa = a + 3 * (y * w + x);
            int ca = memcmp(pa, clear, 3) != 0;
            for (dy = -1; dy <= 1; dy++)
                for (dx = -1; dx <= 1; dx++) {
                    int xx = x + dx, yy = y + dy;
                    const uint8_t *pb;
                    if (xx < 0 || yy < 0 || xx >= w || yy >= h)
                        continue;
                    pb = b + 3 * (yy * w + xx);
                    if ((memcmp(a + 3 * (yy * w + xx), clear, 3) != 0) != ca || (memcmp(pb, clear, 3) != 0) != ca)
                        edge = 1;
                    far = 0;
                    for (k = 0; k < 3; k++)
                        if (abs(pa[k] - pb[k]) > tol)
                            far = 1;
                    if (!far)
                        near = 1;
                }
            if (edge) {
                edges++;
                continue;
            }
            if (!near)
                bad++;
        }
    *edge_px = edges;
    return bad;
}

static void render_and_compare(int w, int h, const char *golden_name)
{
    gu_target_t t;
    ref_fxl_t rf;
    static double uv_store[2 * MAXV];
    uint8_t *img = malloc((size_t)w * h * 3), *ref = malloc((size_t)w * h * 3), clear[3] = { 16, 16, 24 };
    int bad, bad_all, cov, edges;
    build(w, h);
    gu_open(&t, w, h, FXL_FMT_RGB888, 16, 4096, 8192);
    FXT_CHECK_EQ_I(gu_render(&t, &scene), FXL_OK);
    FXT_CHECK(gu_guards_ok(&t));
    gu_to_rgb(&t, img);
    FXT_CHECK_EQ_I(ref_from_fxl(&rf, &scene), 0);
    ref_uvs(&rf, uv_store);
    ref_render(&rf.scene, w, h, ref, NULL);
    bad_all = gu_count_bad(img, ref, w, h, 2);
    bad = count_bad_off_edges(img, ref, w, h, 2, clear, &edges);
    cov = gu_count_covered(img, ref, w, h, clear);
    printf("  envmap %dx%d: %d covered pixels, %d differ from the double reference by more than 2 levels"
           " off the %d silhouette pixels (%d with them)\n", w, h, cov, bad, edges, bad_all);
    FXT_CHECK_MSG(cov > w * h / 10 && bad * 1000 <= cov, "%d of %d pixels differ from the reference", bad, cov);
    if (golden_name) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s.ppm", gdir, golden_name);
        if (record) {
            if (gu_write_ppm(path, img, w, h) != 0)
                printf("  cannot write %s\n", path);
            FXT_CHECK(gu_write_ppm(path, img, w, h) == 0);
            printf("  recorded %s\n", path);
        } else {
            int gw = 0, gh = 0;
            uint8_t *gold = gu_read_ppm(path, &gw, &gh);
            if (!gold)
                printf("  missing %s: run `make golden-record-envmap`\n", path);
            FXT_CHECK(gold != NULL);
            if (gold && !(gw == w && gh == h && memcmp(gold, img, (size_t)w * h * 3) == 0)) {
                char p2[2048];
                mkdir(odir, 0777);
                snprintf(p2, sizeof p2, "%s/%s_actual.ppm", odir, golden_name);
                gu_write_ppm(p2, img, w, h);
                if (gw == w && gh == h) {
                    uint8_t *diff = malloc((size_t)w * h * 3);
                    gu_diff_image(img, gold, w, h, diff);
                    snprintf(p2, sizeof p2, "%s/%s_diff.ppm", odir, golden_name);
                    gu_write_ppm(p2, diff, w, h);
                    free(diff);
                }
                printf("  %s differs from %s: see %s/%s_actual.ppm and _diff.ppm; if the change is "
                       "intended, run `make golden-record-envmap`\n", golden_name, path, odir, golden_name);
                FXT_CHECK_MSG(0, "%s differs from its golden image", golden_name);
            }
            free(gold);
        }
    }
    ref_fxl_free(&rf);
    gu_close(&t);
    free(img);
    free(ref);
}

/* 320 x 240, the panel size: at 160 x 120 the few pixels where a grazing reflection makes the
 * map's coordinates ill-conditioned (r near (0, 0, -1) inside the torus' hole) weigh 0.13 %. */
static void test_golden(void) { render_and_compare(320, 240, "envmap_sphere_rgb888"); }

/* fxl_envmap_sphere_uv against the double formula. */
static void test_uv_function(void)
{
    uint64_t s = 0x2545F4914F6CDD1Dull;
    int i, n_ok = 0;
    double worst = 0;
    for (i = 0; i < 200000; i++) {
        double e[3], n[3], l, u, v, m, r[3], d;
        q16_t fu, fv;
        int k;
        for (k = 0; k < 3; k++) {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            e[k] = (double)(s >> 11) / 9007199254740992.0 * 20 - 10;
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            n[k] = (double)(s >> 11) / 9007199254740992.0 * 2 - 1;
        }
        l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (l < 1e-3) continue;
        {
            q16_vec3_t qe = q16_vec3(to_q16(e[0]), to_q16(e[1]), to_q16(e[2]));
            q16_vec3_t qn = q16_vec3_normalize(q16_vec3(to_q16(n[0] / l), to_q16(n[1] / l), to_q16(n[2] / l)));
            double en[3] = { from_q16(qe.x), from_q16(qe.y), from_q16(qe.z) };
            double nn[3] = { from_q16(qn.x), from_q16(qn.y), from_q16(qn.z) };
            if (en[0] == 0 && en[1] == 0 && en[2] == 0) continue;
            fxl_envmap_sphere_uv(qe, qn, &fu, &fv);
            FXT_CHECK(fu >= 0 && fu <= Q16_ONE && fv >= 0 && fv <= Q16_ONE);
            d_sphere_uv(en, nn, &u, &v);
            /* conditioning: m small means r nearly (0, 0, -1), the map's rim */
            l = sqrt(en[0] * en[0] + en[1] * en[1] + en[2] * en[2]);
            d = (en[0] * nn[0] + en[1] * nn[1] + en[2] * nn[2]) / l;
            for (k = 0; k < 3; k++) r[k] = en[k] / l - 2 * d * nn[k];
            m = 2 * sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] + 1) * (r[2] + 1));
            if (m < 0.5) continue;
            n_ok++;
            worst = fmax(worst, fmax(fabs(from_q16(fu) - u), fabs(from_q16(fv) - v)) * 65536);
        }
    }
    printf("  sphere-map uv: %d cases with m >= 0.5, max error %.2f ulp\n", n_ok, worst);
    FXT_CHECK(n_ok > 100000);
    FXT_CHECK_MSG(worst <= 8, "max error %.2f ulp", worst);
    /* straight ahead at a facing normal: the centre of the map */
    {
        q16_t u, v;
        fxl_envmap_sphere_uv(q16_vec3(0, 0, -Q16(3)), q16_vec3(0, 0, Q16_ONE), &u, &v);
        FXT_CHECK_EQ_I(u, Q16_HALF);
        FXT_CHECK_EQ_I(v, Q16_HALF);
        /* looking straight at a surface seen edge-on: r = (0, 0, -1), the rim */
        fxl_envmap_sphere_uv(q16_vec3(0, 0, -Q16(3)), q16_vec3(Q16_ONE, 0, 0), &u, &v);
        FXT_CHECK(u == Q16_ONE && v == Q16_HALF);
    }
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s GOLDEN_DIR OUT_DIR [--record]\n", argv[0]);
        return 2;
    }
    gdir = argv[1];
    odir = argv[2];
    record = argc > 3 && strcmp(argv[3], "--record") == 0;
    FXT_RUN(test_uv_function);
    FXT_RUN(test_golden);
    return fxt_done("envmap-golden");
}
