/* Test scenes for picking and the double ray-cast reference (see pick_scenes.h). */
#include <math.h>
#include <string.h>
#include "pick_scenes.h"

#define PI 3.14159265358979323846

static q16_t to_q16(double x) { return (q16_t)llround(x * 65536.0); }
static double from_q16(q16_t x) { return (double)x / 65536.0; }

const char *ps_name(int which)
{
    static const char *names[PS_COUNT] = { "objects", "ortho", "dense" };
    return which >= 0 && which < PS_COUNT ? names[which] : "?";
}

fxl_color_t ps_id_color(int i)
{
    /* well separated channels, never black */
    return FXL_RGB(30 + 45 * (i % 5), 30 + 45 * ((i / 5) % 5), 60 + 60 * (i / 25));
}

int ps_color_id(fxl_color_t c, int count)
{
    int i;
    if (c == 0)
        return -1;
    for (i = 0; i < count; i++)
        if (ps_id_color(i) == c)
            return i;
    return -2;
}

/* ---------------------------------------------------------------- mesh building */
static fxl_mesh_t *begin_mesh(ps_scene_t *s, int *first_v, int *first_t)
{
    fxl_mesh_t *m = &s->meshes[s->scene.object_count];
    memset(m, 0, sizeof *m);
    *first_v = s->nv;
    *first_t = s->nt;
    return m;
}

static void add_vert(ps_scene_t *s, double x, double y, double z)
{
    s->pos[s->nv++] = q16_vec3(to_q16(x), to_q16(y), to_q16(z));
}

/* Adds a triangle of local vertex indices, wound counter-clockwise seen from `out` (a
 * point outside, or the direction of the front when dir is set). */
static void add_tri(ps_scene_t *s, int base, int a, int b, int c, const double ref[3], int dir)
{
    q16_vec3_t A = s->pos[base + a], B = s->pos[base + b], C = s->pos[base + c];
    double e1[3] = { from_q16(B.x - A.x), from_q16(B.y - A.y), from_q16(B.z - A.z) };
    double e2[3] = { from_q16(C.x - A.x), from_q16(C.y - A.y), from_q16(C.z - A.z) };
    double n[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
    double w[3];
    int t = s->nt++;
    if (dir) {
        w[0] = ref[0]; w[1] = ref[1]; w[2] = ref[2];
    } else {
        /* outward: from the centre (ref) to the triangle */
        w[0] = from_q16(A.x) - ref[0]; w[1] = from_q16(A.y) - ref[1]; w[2] = from_q16(A.z) - ref[2];
    }
    if (n[0] * w[0] + n[1] * w[1] + n[2] * w[2] < 0) {
        int k = b; b = c; c = k;
    }
    s->idx[3 * t] = (uint16_t)a;
    s->idx[3 * t + 1] = (uint16_t)b;
    s->idx[3 * t + 2] = (uint16_t)c;
}

static void end_mesh(ps_scene_t *s, fxl_mesh_t *m, int first_v, int first_t, const q16_mat4_t *model,
                     int cull)
{
    int i = s->scene.object_count++;
    m->positions = &s->pos[first_v];
    m->indices = &s->idx[3 * first_t];
    m->vertex_count = (uint16_t)(s->nv - first_v);
    m->tri_count = (uint16_t)(s->nt - first_t);
    fxl_mesh_compute_bounds(m);
    memset(&s->mats[i], 0, sizeof s->mats[i]);
    s->mats[i].color = ps_id_color(i);
    s->mats[i].shininess = 1;
    s->mats[i].state.depth_test = 1;
    s->mats[i].state.depth_write = 1;
    s->mats[i].state.cull = (uint8_t)cull;
    s->mats[i].state.shade = FXL_SHADE_FLAT;
    s->mats[i].state.persp = FXL_PERSP_EXACT;
    s->objs[i].mesh = m;
    s->objs[i].model = *model;
    s->objs[i].material = &s->mats[i];
    s->objs[i].skin = NULL;
}

static void add_sphere(ps_scene_t *s, int rings, int segs, double r, const q16_mat4_t *model)
{
    int fv, ft, i, j;
    fxl_mesh_t *m = begin_mesh(s, &fv, &ft);
    static const double c[3] = { 0, 0, 0 };
    add_vert(s, 0, r, 0);
    for (i = 1; i < rings; i++)
        for (j = 0; j < segs; j++) {
            double th = PI * i / rings, ph = 2 * PI * j / segs;
            add_vert(s, r * sin(th) * cos(ph), r * cos(th), r * sin(th) * sin(ph));
        }
    add_vert(s, 0, -r, 0);
    for (j = 0; j < segs; j++) {
        int j1 = (j + 1) % segs;
        add_tri(s, fv, 0, 1 + j, 1 + j1, c, 0);
        add_tri(s, fv, 1 + (rings - 2) * segs + j, 1 + (rings - 2) * segs + j1, 1 + (rings - 1) * segs, c, 0);
    }
    for (i = 1; i < rings - 1; i++)
        for (j = 0; j < segs; j++) {
            int j1 = (j + 1) % segs, a = 1 + (i - 1) * segs;
            int b = 1 + i * segs;
            add_tri(s, fv, a + j, b + j, b + j1, c, 0);
            add_tri(s, fv, a + j, b + j1, a + j1, c, 0);
        }
    end_mesh(s, m, fv, ft, model, FXL_CULL_BACK);
}

static void add_box(ps_scene_t *s, double hx, double hy, double hz, const q16_mat4_t *model)
{
    static const int faces[6][4] = { { 0, 1, 3, 2 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
                                     { 2, 3, 7, 6 }, { 0, 2, 6, 4 }, { 1, 3, 7, 5 } };
    static const double c[3] = { 0, 0, 0 };
    int fv, ft, i;
    fxl_mesh_t *m = begin_mesh(s, &fv, &ft);
    for (i = 0; i < 8; i++)
        add_vert(s, (i & 4) ? hx : -hx, (i & 2) ? hy : -hy, (i & 1) ? hz : -hz);
    for (i = 0; i < 6; i++) {
        add_tri(s, fv, faces[i][0], faces[i][1], faces[i][2], c, 0);
        add_tri(s, fv, faces[i][0], faces[i][2], faces[i][3], c, 0);
    }
    end_mesh(s, m, fv, ft, model, FXL_CULL_BACK);
}

static void add_ground(ps_scene_t *s, double half, double y, int n)
{
    static const double up[3] = { 0, 1, 0 };
    int fv, ft, i, j;
    fxl_mesh_t *m = begin_mesh(s, &fv, &ft);
    q16_mat4_t id;
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++)
            add_vert(s, -half + 2 * half * i / n, y + 0.05 * sin(i * 1.7 + j), -half + 2 * half * j / n);
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            int a = j * (n + 1) + i;
            add_tri(s, fv, a, a + 1, a + n + 2, up, 1);
            add_tri(s, fv, a, a + n + 2, a + n + 1, up, 1);
        }
    q16_mat4_identity(&id);
    end_mesh(s, m, fv, ft, &id, FXL_CULL_NONE);
}

static void place(q16_mat4_t *m, double x, double y, double z, double ax, double ay, double az,
                  double deg, double scale)
{
    q16_mat4_t t, r, sc;
    q16_mat4_translate(&t, to_q16(x), to_q16(y), to_q16(z));
    q16_mat4_rotate_axis(&r, q16_vec3(to_q16(ax), to_q16(ay), to_q16(az)),
                         (q16_angle_t)(int64_t)llround(deg / 360.0 * 4294967296.0));
    q16_mat4_scale(&sc, to_q16(scale), to_q16(scale), to_q16(scale));
    q16_mat4_mul(m, &t, &r);
    q16_mat4_mul(m, m, &sc);
}

static void scene_init(ps_scene_t *s)
{
    memset(&s->scene, 0, sizeof s->scene);
    s->nv = s->nt = 0;
    s->scene.objects = s->objs;
    s->scene.ambient = 0;
    s->scene.clear_color = 0;
}

static void perspective_camera(ps_scene_t *s, int w, int h, double ex, double ey, double ez)
{
    q16_mat4_look_at(&s->scene.camera.view, q16_vec3(to_q16(ex), to_q16(ey), to_q16(ez)),
                     q16_vec3(0, 0, 0), q16_vec3(0, Q16_ONE, 0));
    q16_mat4_perspective(&s->scene.camera.proj, Q16_DEG(60), to_q16((double)w / h), Q16(0.5), Q16(40));
}

void ps_build(ps_scene_t *s, int which, int w, int h)
{
    q16_mat4_t m;
    scene_init(s);
    add_ground(s, 6, -1.2, 6);
    place(&m, -1.6, -0.2, 0.3, 0.3, 1, 0.2, 35, 1.0);
    add_box(s, 0.7, 0.9, 0.6, &m);
    place(&m, 1.4, 0.1, -0.4, 1, 0.2, 0.1, 20, 1.0);
    add_sphere(s, 12, 18, 1.0, &m);
    place(&m, 0.7, -0.3, 0.5, 0.1, 1, 0.7, 60, 0.8);   /* cuts into the sphere */
    add_box(s, 0.5, 0.5, 0.5, &m);
    place(&m, -0.2, 0.9, -2.0, 0, 1, 0, 0, 0.6);
    add_sphere(s, 8, 10, 1.0, &m);
    place(&m, 0.2, -0.8, 2.2, 1, 1, 1, 45, 0.25);   /* small, near the camera */
    add_box(s, 1, 1, 1, &m);
    if (which == PS_DENSE) {
        int i;
        for (i = 0; i < 20; i++) {
            place(&m, -3 + 0.33 * i, 1.5 + 0.4 * sin(i * 0.9), -1.5 + 0.2 * cos(i * 1.3), 1, 0, 0, 0, 0.25);
            add_sphere(s, 6, 8, 1.0, &m);
        }
    }
    if (which == PS_ORTHO) {
        q16_mat4_look_at(&s->scene.camera.view, q16_vec3(Q16(4), Q16(3), Q16(5)), q16_vec3(0, 0, 0),
                         q16_vec3(0, Q16_ONE, 0));
        q16_mat4_ortho(&s->scene.camera.proj, to_q16(-3.2 * w / h), to_q16(3.2 * w / h), Q16(-3.2),
                       Q16(3.2), Q16(0.5), Q16(40));
    } else {
        perspective_camera(s, w, h, 1.5, 2.2, 5.5);
    }
}

void ps_build_spheres(ps_scene_t *s, int spheres, int rings, int segs, int w, int h)
{
    q16_mat4_t m;
    int i;
    scene_init(s);
    for (i = 0; i < spheres && i < PS_MAX_OBJ; i++) {
        double x = -2.5 + 5.0 * (i % 5) / 4, y = -1.5 + 3.0 * (i / 5 % 4) / 3, z = -(double)(i / 20);
        place(&m, x, y, z, 0.3, 1, 0.1, 10 * i, 0.5);
        add_sphere(s, rings, segs, 1.0, &m);
    }
    perspective_camera(s, w, h, 0.3, 0.4, 6);
}

/* ---------------------------------------------------------------- double reference */
static void dmul(double o[16], const double a[16], const double b[16])
{
    double r[16];
    int i, j, k;
    for (j = 0; j < 4; j++)
        for (i = 0; i < 4; i++) {
            double sum = 0;
            for (k = 0; k < 4; k++)
                sum += a[k * 4 + i] * b[j * 4 + k];
            r[j * 4 + i] = sum;
        }
    memcpy(o, r, sizeof r);
}

static void dfrom(double o[16], const q16_mat4_t *m)
{
    int i;
    for (i = 0; i < 16; i++)
        o[i] = from_q16(m->m[i]);
}

void ps_viewproj_double(const fxl_camera_t *cam, double vp[16])
{
    double v[16], p[16];
    dfrom(v, &cam->view);
    dfrom(p, &cam->proj);
    dmul(vp, p, v);
}

static int dinverse(double out[16], const double m[16])
{
    double a[4][8];
    int i, j, k;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            a[i][j] = m[j * 4 + i];
            a[i][4 + j] = i == j;
        }
    for (i = 0; i < 4; i++) {
        int p = i;
        for (k = i + 1; k < 4; k++)
            if (fabs(a[k][i]) > fabs(a[p][i]))
                p = k;
        if (fabs(a[p][i]) < 1e-300)
            return -1;
        for (j = 0; j < 8; j++) {
            double t = a[i][j]; a[i][j] = a[p][j]; a[p][j] = t;
        }
        for (k = 0; k < 4; k++) {
            double f;
            if (k == i)
                continue;
            f = a[k][i] / a[i][i];
            for (j = 0; j < 8; j++)
                a[k][j] -= f * a[i][j];
        }
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            out[j * 4 + i] = a[i][4 + j] / a[i][i];
    return 0;
}

int ps_ref_pick(const ps_scene_t *s, int w, int h, int x, int y, int *obj, int *tri, double b[3],
                double *depth)
{
    double vp[16], inv[16], view[16], xn = 2.0 * (x + 0.5) / w - 1, yn = 1 - 2.0 * (y + 0.5) / h;
    double pn[4], pf[4], o[3], d[3], best = 1e300;
    int i, k, found = 0;
    ps_viewproj_double(&s->scene.camera, vp);
    if (dinverse(inv, vp) != 0)
        return 0;
    for (i = 0; i < 4; i++) {
        pn[i] = inv[i] * xn + inv[4 + i] * yn - inv[8 + i] + inv[12 + i];
        pf[i] = inv[i] * xn + inv[4 + i] * yn + inv[8 + i] + inv[12 + i];
    }
    for (i = 0; i < 3; i++) {
        o[i] = pn[i] / pn[3];
        d[i] = pf[i] / pf[3] - o[i];   /* t in [0, 1] from near to far */
    }
    for (k = 0; k < s->scene.object_count; k++) {
        const fxl_object_t *ob = &s->objs[k];
        double mm[16];
        int t, cull = ob->material->state.cull;
        dfrom(mm, &ob->model);
        for (t = 0; t < ob->mesh->tri_count; t++) {
            double P[3][3], e1[3], e2[3], p[3], q[3], sv[3], det, u, v, tt;
            int j, c;
            for (j = 0; j < 3; j++) {
                q16_vec3_t a = ob->mesh->positions[ob->mesh->indices[3 * t + j]];
                double ax = from_q16(a.x), ay = from_q16(a.y), az = from_q16(a.z);
                for (c = 0; c < 3; c++)
                    P[j][c] = mm[c] * ax + mm[4 + c] * ay + mm[8 + c] * az + mm[12 + c];
            }
            for (c = 0; c < 3; c++) {
                e1[c] = P[1][c] - P[0][c];
                e2[c] = P[2][c] - P[0][c];
                sv[c] = o[c] - P[0][c];
            }
            p[0] = d[1] * e2[2] - d[2] * e2[1]; p[1] = d[2] * e2[0] - d[0] * e2[2]; p[2] = d[0] * e2[1] - d[1] * e2[0];
            det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
            /* det > 0: counter-clockwise seen from the ray origin (front) */
            if (det == 0 || (cull == FXL_CULL_BACK && det < 0) || (cull == FXL_CULL_FRONT && det > 0))
                continue;
            u = (sv[0] * p[0] + sv[1] * p[1] + sv[2] * p[2]) / det;
            q[0] = sv[1] * e1[2] - sv[2] * e1[1]; q[1] = sv[2] * e1[0] - sv[0] * e1[2]; q[2] = sv[0] * e1[1] - sv[1] * e1[0];
            v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
            tt = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
            if (u < 0 || v < 0 || u + v > 1 || tt < 0 || tt > 1 || tt >= best)
                continue;
            best = tt;
            *obj = k;
            *tri = t;
            b[0] = 1 - u - v; b[1] = u; b[2] = v;
            found = 1;
        }
    }
    if (found) {
        double hp[3];
        dfrom(view, &s->scene.camera.view);
        for (i = 0; i < 3; i++)
            hp[i] = o[i] + best * d[i];
        *depth = -(view[2] * hp[0] + view[6] * hp[1] + view[10] * hp[2] + view[14]);
    }
    return found;
}

void ps_tri_world(const ps_scene_t *s, int obj, int tri, double P[3][3])
{
    const fxl_object_t *ob = &s->objs[obj];
    double mm[16];
    int j, c;
    dfrom(mm, &ob->model);
    for (j = 0; j < 3; j++) {
        q16_vec3_t a = ob->mesh->positions[ob->mesh->indices[3 * tri + j]];
        double ax = from_q16(a.x), ay = from_q16(a.y), az = from_q16(a.z);
        for (c = 0; c < 3; c++)
            P[j][c] = mm[c] * ax + mm[4 + c] * ay + mm[8 + c] * az + mm[12 + c];
    }
}
