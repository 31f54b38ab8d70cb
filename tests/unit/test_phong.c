/* Phong specular (FXL_SPECULAR_PHONG=1, built from source with that option): the lit vertex
 * colours of a sphere, read from the renderer's post-transform buffer, against a double
 * Phong model: ambient + diffuse max(0, n.l) + specular max(0, r.e)^shininess with
 * r = reflect(-l, n). The Blinn-Phong values differ enough that the check can fail. */
#include <math.h>
#include "fxt.h"
#include "fixel/render.h"

#if !FXL_SPECULAR_PHONG
#error "build with -DFXL_SPECULAR_PHONG=1"
#endif

#define PI 3.14159265358979323846
#define R 10
#define S 16
#define NV (R * S)

static q16_t to_q16(double x) { return (q16_t)llround(x * 65536.0); }
static double from_q16(q16_t x) { return (double)x / 65536.0; }

static q16_vec3_t pos[NV], nrm[NV];
static uint16_t idx[6 * NV];
static fxl_vertex_t verts[NV + 512];
static fxl_tri_t tris[2 * NV + 64];
static uint8_t color[64 * 48 * 3];
static uint16_t depth[64 * 48];

static void test_phong_vertices(void)
{
    fxl_mesh_t mesh;
    fxl_material_t mat;
    fxl_object_t obj;
    fxl_light_t light;
    fxl_scene_t scene;
    fxl_renderer_t r;
    fxl_target_t t;
    int i, j, n = 0, lit_v = 0, discriminating = 0;
    double worst = 0, l[3] = { 0.3, 0.5, 0.81 }, ll;
    ll = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    for (i = 0; i < 3; i++)
        l[i] /= ll;
    for (i = 0; i < R; i++)
        for (j = 0; j < S; j++) {
            double th = PI * (i + 0.5) / R, ph = 2 * PI * j / S;
            double x = sin(th) * cos(ph), y = cos(th), z = -sin(th) * sin(ph);
            pos[n] = q16_vec3(to_q16(x), to_q16(y), to_q16(z));
            nrm[n] = q16_vec3(to_q16(x), to_q16(y), to_q16(z));
            n++;
        }
    n = 0;
    for (i = 0; i + 1 < R; i++)
        for (j = 0; j < S; j++) {
            int a = i * S + j, b = i * S + (j + 1) % S, c = a + S, d = b + S;
            idx[n++] = (uint16_t)a; idx[n++] = (uint16_t)c; idx[n++] = (uint16_t)d;
            idx[n++] = (uint16_t)a; idx[n++] = (uint16_t)d; idx[n++] = (uint16_t)b;
        }
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = pos;
    mesh.normals = nrm;
    mesh.indices = idx;
    mesh.vertex_count = NV;
    mesh.tri_count = (uint16_t)(n / 3);
    fxl_mesh_compute_bounds(&mesh);
    memset(&mat, 0, sizeof mat);
    mat.color = FXL_RGB(120, 140, 160);
    mat.specular = FXL_RGB(255, 255, 255);
    mat.shininess = 12;
    mat.state.shade = FXL_SHADE_LIT;
    mat.state.cull = FXL_CULL_BACK;
    mat.state.depth_test = 1;
    mat.state.depth_write = 1;
    obj.mesh = &mesh;
    obj.material = &mat;
    obj.skin = NULL;
    q16_mat4_translate(&obj.model, 0, 0, -Q16(4));
    light.dir = q16_vec3(to_q16(l[0]), to_q16(l[1]), to_q16(l[2]));
    light.color = FXL_RGB(255, 255, 255);
    memset(&scene, 0, sizeof scene);
    scene.objects = &obj;
    scene.object_count = 1;
    q16_mat4_identity(&scene.camera.view);
    q16_mat4_perspective(&scene.camera.proj, Q16_DEG(60), Q16(64.0 / 48.0), Q16(0.5), Q16(20));
    scene.lights = &light;
    scene.light_count = 1;
    scene.ambient = FXL_RGB(20, 20, 20);
    memset(&t, 0, sizeof t);
    t.width = 64; t.height = 48; t.format = FXL_FMT_RGB888; t.band_rows = 48;
    t.color = color; t.depth = depth;
    FXT_CHECK_EQ_I(fxl_renderer_init(&r, &t, verts, NV + 512, tris, 2 * NV + 64), FXL_OK);
    FXT_CHECK_EQ_I(fxl_render_frame(&r, &scene), FXL_OK);
    FXT_CHECK_EQ_I(r.stats.objects_drawn, 1);
    for (i = 0; i < NV; i++) {
        /* eye space: the view is the identity, the model a translation */
        double p[3] = { from_q16(pos[i].x), from_q16(pos[i].y), from_q16(pos[i].z) - 4 };
        double nn[3] = { from_q16(nrm[i].x), from_q16(nrm[i].y), from_q16(nrm[i].z) };
        double e[3], nl, rr[3], re, spec = 0, blinn = 0, h[3], hl, nh, el, want, blinn_want;
        double lv[3] = { from_q16(light.dir.x), from_q16(light.dir.y), from_q16(light.dir.z) };
        double lvl = sqrt(lv[0] * lv[0] + lv[1] * lv[1] + lv[2] * lv[2]);
        int k;
        el = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (k = 0; k < 3; k++) {
            e[k] = -p[k] / el;
            lv[k] /= lvl;
        }
        nl = nn[0] * lv[0] + nn[1] * lv[1] + nn[2] * lv[2];
        if (nl > 0) {
            for (k = 0; k < 3; k++)
                rr[k] = 2 * nl * nn[k] - lv[k];      /* reflect(-l, n) */
            re = rr[0] * e[0] + rr[1] * e[1] + rr[2] * e[2];
            if (re > 0)
                spec = pow(re, mat.shininess);
            for (k = 0; k < 3; k++)
                h[k] = e[k] + lv[k];
            hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
            nh = (nn[0] * h[0] + nn[1] * h[1] + nn[2] * h[2]) / hl;
            if (nh > 0)
                blinn = pow(nh, mat.shininess);
            lit_v++;
        }
        /* red channel, in levels: colour * (ambient + diffuse) + specular colour * s */
        want = 120 * (20 / 255.0 + fmax(0, nl)) + 255 * spec;
        blinn_want = 120 * (20 / 255.0 + fmax(0, nl)) + 255 * blinn;
        want = fmin(255, want);
        blinn_want = fmin(255, blinn_want);
        worst = fmax(worst, fabs((double)verts[i].r - want));
        if (fabs(want - blinn_want) > 8)
            discriminating++;
    }
    printf("  phong: %d vertices (%d lit), max red error %.2f levels against the double Phong model;"
           " %d vertices where Blinn-Phong differs by more than 8 levels\n", NV, lit_v, worst,
           discriminating);
    FXT_CHECK_MSG(worst <= 2.0, "max error %.2f levels", worst);
    FXT_CHECK(discriminating >= 10);
    FXT_CHECK(lit_v > NV / 4);
}

int main(void)
{
    FXT_RUN(test_phong_vertices);
    return fxt_done("phong");
}
