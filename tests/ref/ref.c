/* Double-precision reference rasterizer: see ref.h. Written independently of firmware/render:
 * edge functions over the bounding box, exact floating-point tie handling for the top-left
 * rule, Sutherland-Hodgman clipping in clip space. */
#include "ref.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define REF_NA 9   /* x y z w r g b u v */
#define REF_MAXV 16

typedef struct { double a[REF_NA]; } rv_t;

static void mat_mul(double *o, const double *a, const double *b)
{
    double t[16];
    int r, c, k;
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++) {
            double s = 0;
            for (k = 0; k < 4; k++)
                s += a[k * 4 + r] * b[c * 4 + k];
            t[c * 4 + r] = s;
        }
    memcpy(o, t, sizeof t);
}

static void mat_vec(const double *m, const double *v, double *o)
{
    int r;
    for (r = 0; r < 4; r++)
        o[r] = m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2] + m[12 + r] * v[3];
}

static void normalize3(double *v)
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0) { v[0] /= l; v[1] /= l; v[2] /= l; }
}

/* Inverse transpose of the upper 3x3 of m (column-major 4x4) as a row-major 3x3. */
static void normal_matrix(const double *m, double n[3][3])
{
    double a[3][3], det;
    int r, c;
    for (r = 0; r < 3; r++)
        for (c = 0; c < 3; c++)
            a[r][c] = m[c * 4 + r];
    det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
          a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
          a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    for (r = 0; r < 3; r++)
        for (c = 0; c < 3; c++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            /* cofactor(r, c) / det = (inverse transpose)(r, c) */
            n[r][c] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / (det != 0 ? det : 1);
        }
}

static void sample(const ref_texture_t *t, double u, double v, double out[3])
{
    int k;
    if (!t->bilinear) {
        int x = (int)floor(u * t->w), y = (int)floor(v * t->h);
        if (t->clamp) {
            x = x < 0 ? 0 : x >= t->w ? t->w - 1 : x;
            y = y < 0 ? 0 : y >= t->h ? t->h - 1 : y;
        } else {
            x = ((x % t->w) + t->w) % t->w;
            y = ((y % t->h) + t->h) % t->h;
        }
        for (k = 0; k < 3; k++)
            out[k] = t->rgb[(y * t->w + x) * 3 + k];
    } else {
        double fu = u * t->w - 0.5, fv = v * t->h - 0.5;
        int x0 = (int)floor(fu), y0 = (int)floor(fv), i, j;
        double ax = fu - x0, ay = fv - y0;
        for (k = 0; k < 3; k++)
            out[k] = 0;
        for (j = 0; j < 2; j++)
            for (i = 0; i < 2; i++) {
                int x = x0 + i, y = y0 + j;
                double wgt = (i ? ax : 1 - ax) * (j ? ay : 1 - ay);
                if (t->clamp) {
                    x = x < 0 ? 0 : x >= t->w ? t->w - 1 : x;
                    y = y < 0 ? 0 : y >= t->h ? t->h - 1 : y;
                } else {
                    x = ((x % t->w) + t->w) % t->w;
                    y = ((y % t->h) + t->h) % t->h;
                }
                for (k = 0; k < 3; k++)
                    out[k] += wgt * t->rgb[(y * t->w + x) * 3 + k];
            }
    }
}

typedef struct {
    int w, h;                /* the window's size */
    int sw, sh, x0, y0;      /* the screen's size, the window's first pixel on it */
    uint8_t *rgb, *cov;
    double *depth;
} ref_fb_t;

/* Edge a->b of a positively oriented triangle (area > 0 with y down): is it top or left? */
static int top_left(double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay;
    return (dy == 0 && dx > 0) || dy < 0;
}

/* v (an integer-valued double) clamped to [lo, hi] before the cast: a triangle whose box
 * lies 2^31 px or more off the window (a vertex close to w = 0) would otherwise cast an
 * out-of-range double, which is undefined. A box clamped to an end is empty there (x0 = w
 * or x1 = -1), as it was; NaN gives lo. */
static int pixel_bound(double v, int lo, int hi)
{
    return !(v > lo) ? lo : v >= hi ? hi : (int)v;
}

static void raster(ref_fb_t *fb, const ref_object_t *o, const rv_t *v0, const rv_t *v1,
                   const rv_t *v2)
{
    double sx[3], sy[3], sz[3], iw[3];
    const rv_t *v[3];
    double area;
    int i, x0, x1, y0, y1, px, py, k;
    v[0] = v0; v[1] = v1; v[2] = v2;
    for (i = 0; i < 3; i++) {
        double w = v[i]->a[3];
        sx[i] = (v[i]->a[0] / w + 1) * 0.5 * fb->sw - fb->x0;
        sy[i] = (1 - v[i]->a[1] / w) * 0.5 * fb->sh - fb->y0;
        sz[i] = v[i]->a[2] / w;
        iw[i] = 1 / w;
    }
    area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
    if (area == 0)
        return;
    /* Front = counter-clockwise in NDC = negative area with y down. */
    if (o->cull == REF_CULL_BACK && area > 0)
        return;
    if (o->cull == REF_CULL_FRONT && area < 0)
        return;
    if (area < 0) {
        /* swap 1 and 2 for positive orientation */
        double t;
        const rv_t *tv;
        t = sx[1]; sx[1] = sx[2]; sx[2] = t;
        t = sy[1]; sy[1] = sy[2]; sy[2] = t;
        t = sz[1]; sz[1] = sz[2]; sz[2] = t;
        t = iw[1]; iw[1] = iw[2]; iw[2] = t;
        tv = v[1]; v[1] = v[2]; v[2] = tv;
    }
    {
        double mnx = fmin(sx[0], fmin(sx[1], sx[2])), mxx = fmax(sx[0], fmax(sx[1], sx[2]));
        double mny = fmin(sy[0], fmin(sy[1], sy[2])), mxy = fmax(sy[0], fmax(sy[1], sy[2]));
        x0 = pixel_bound(floor(mnx) - 1, 0, fb->w); x1 = pixel_bound(ceil(mxx) + 1, -1, fb->w - 1);
        y0 = pixel_bound(floor(mny) - 1, 0, fb->h); y1 = pixel_bound(ceil(mxy) + 1, -1, fb->h - 1);
    }
    for (py = y0; py <= y1; py++)
        for (px = x0; px <= x1; px++) {
            double cx = px + 0.5, cy = py + 0.5, e[3], l[3], pw[3], sum, z, col[3];
            int inside = 1;
            for (i = 0; i < 3; i++) {
                int a = (i + 1) % 3, b = (i + 2) % 3;   /* edge opposite vertex i */
                e[i] = (sx[b] - sx[a]) * (cy - sy[a]) - (sy[b] - sy[a]) * (cx - sx[a]);
                if (!(e[i] > 0 || (e[i] == 0 && top_left(sx[a], sy[a], sx[b], sy[b]))))
                    inside = 0;
            }
            if (!inside)
                continue;
            sum = e[0] + e[1] + e[2];
            for (i = 0; i < 3; i++)
                l[i] = e[i] / sum;
            z = l[0] * sz[0] + l[1] * sz[1] + l[2] * sz[2];
            if (o->depth_test && !(z < fb->depth[py * fb->w + px]))
                continue;
            if (o->depth_write)
                fb->depth[py * fb->w + px] = z;
            sum = 0;
            for (i = 0; i < 3; i++) {
                pw[i] = l[i] * iw[i];
                sum += pw[i];
            }
            for (i = 0; i < 3; i++)
                pw[i] /= sum;
            for (k = 0; k < 3; k++)
                col[k] = pw[0] * v[0]->a[4 + k] + pw[1] * v[1]->a[4 + k] + pw[2] * v[2]->a[4 + k];
            if (o->tex) {
                double u = pw[0] * v[0]->a[7] + pw[1] * v[1]->a[7] + pw[2] * v[2]->a[7];
                double vv = pw[0] * v[0]->a[8] + pw[1] * v[1]->a[8] + pw[2] * v[2]->a[8];
                double t[3];
                sample(o->tex, u, vv, t);
                for (k = 0; k < 3; k++)
                    col[k] = floor(col[k] + 0.5) * floor(t[k] + 0.5) / 255.0;
            }
            for (k = 0; k < 3; k++) {
                double c = floor(col[k] + 0.5);
                fb->rgb[(py * fb->w + px) * 3 + k] = (uint8_t)(c < 0 ? 0 : c > 255 ? 255 : c);
            }
            if (fb->cov && fb->cov[py * fb->w + px] < 255)
                fb->cov[py * fb->w + px]++;
        }
}

/* Clip polygon against plane dot(p, (a b c d)) = sum coef * x >= 0. */
static int clip_poly(rv_t *in, int n, rv_t *out, int plane)
{
    int i, m = 0;
    for (i = 0; i < n; i++) {
        const rv_t *a = &in[i], *b = &in[(i + 1) % n];
        double da = plane == 0 ? a->a[2] + a->a[3] : a->a[3] - a->a[2];
        double db = plane == 0 ? b->a[2] + b->a[3] : b->a[3] - b->a[2];
        if (da >= 0)
            out[m++] = *a;
        if ((da >= 0) != (db >= 0)) {
            double t = da / (da - db);
            int k;
            for (k = 0; k < REF_NA; k++)
                out[m].a[k] = a->a[k] + t * (b->a[k] - a->a[k]);
            m++;
        }
    }
    return m;
}

static void shade_vertex(const ref_scene_t *s, const ref_object_t *o, const double *mv,
                         double nm[3][3], int i, double out[3])
{
    const double *base = o->col && o->shade != REF_FLAT ? &o->col[3 * i] : o->color;
    int k, l;
    for (k = 0; k < 3; k++)
        out[k] = base[k];
    if (o->shade == REF_FLAT)
        for (k = 0; k < 3; k++)
            out[k] = o->color[k];
    if (o->shade == REF_LIT && o->nrm) {
        double n[3], light[3], spec[3], p4[4], pv[4], eye[3];
        const double *n0 = &o->nrm[3 * i];
        for (k = 0; k < 3; k++)
            n[k] = nm[k][0] * n0[0] + nm[k][1] * n0[1] + nm[k][2] * n0[2];
        normalize3(n);
        p4[0] = o->pos[3 * i]; p4[1] = o->pos[3 * i + 1]; p4[2] = o->pos[3 * i + 2]; p4[3] = 1;
        mat_vec(mv, p4, pv);
        eye[0] = -pv[0]; eye[1] = -pv[1]; eye[2] = -pv[2];
        normalize3(eye);
        for (k = 0; k < 3; k++) {
            light[k] = s->ambient[k] / 255.0;
            spec[k] = 0;
        }
        for (l = 0; l < s->nlights; l++) {
            double d4[4], ld[4], nl, h[3], nh;
            d4[0] = s->ldir[l][0]; d4[1] = s->ldir[l][1]; d4[2] = s->ldir[l][2]; d4[3] = 0;
            mat_vec(s->view, d4, ld);
            normalize3(ld);
            nl = n[0] * ld[0] + n[1] * ld[1] + n[2] * ld[2];
            if (nl <= 0)
                continue;
            for (k = 0; k < 3; k++)
                light[k] += nl * s->lcol[l][k] / 255.0;
            if (o->spec[0] + o->spec[1] + o->spec[2] > 0) {
                for (k = 0; k < 3; k++)
                    h[k] = eye[k] + ld[k];
                normalize3(h);
                nh = n[0] * h[0] + n[1] * h[1] + n[2] * h[2];
                if (nh > 0) {
                    double sp = pow(nh, o->shininess ? o->shininess : 1);
                    for (k = 0; k < 3; k++)
                        spec[k] += sp * s->lcol[l][k] / 255.0;
                }
            }
        }
        for (k = 0; k < 3; k++) {
            out[k] = base[k] * light[k] + spec[k] * o->spec[k];
            if (out[k] > 255)
                out[k] = 255;
        }
    }
}

void ref_render(const ref_scene_t *s, int w, int h, uint8_t *rgb, uint8_t *covered)
{
    ref_render_window(s, w, h, 0, 0, w, h, rgb, covered);
}

void ref_render_window(const ref_scene_t *s, int sw, int sh, int x0, int y0, int w, int h,
                       uint8_t *rgb, uint8_t *covered)
{
    ref_fb_t fb;
    double vp[16];
    int i, j, k;
    fb.w = w; fb.h = h; fb.rgb = rgb; fb.cov = covered;
    fb.sw = sw; fb.sh = sh; fb.x0 = x0; fb.y0 = y0;
    fb.depth = (double *)malloc(sizeof(double) * (size_t)w * (size_t)h);
    if (!fb.depth)
        return;
    for (i = 0; i < w * h; i++) {
        fb.depth[i] = 1.0;
        for (k = 0; k < 3; k++)
            rgb[i * 3 + k] = (uint8_t)floor(s->clear[k] + 0.5);
    }
    if (covered)
        memset(covered, 0, (size_t)w * (size_t)h);
    mat_mul(vp, s->proj, s->view);
    for (j = 0; j < s->nobjs; j++) {
        const ref_object_t *o = &s->objs[j];
        double mvp[16], mv[16], nm[3][3];
        rv_t *vs = (rv_t *)malloc(sizeof(rv_t) * (size_t)(o->nverts > 0 ? o->nverts : 1));
        if (!vs)
            break;
        mat_mul(mvp, vp, o->model);
        mat_mul(mv, s->view, o->model);
        normal_matrix(mv, nm);
        for (i = 0; i < o->nverts; i++) {
            double p[4], c[4], col[3];
            p[0] = o->pos[3 * i]; p[1] = o->pos[3 * i + 1]; p[2] = o->pos[3 * i + 2]; p[3] = 1;
            mat_vec(mvp, p, c);
            shade_vertex(s, o, mv, nm, i, col);
            for (k = 0; k < 4; k++) vs[i].a[k] = c[k];
            for (k = 0; k < 3; k++) vs[i].a[4 + k] = col[k];
            vs[i].a[7] = o->uv ? o->uv[2 * i] : 0;
            vs[i].a[8] = o->uv ? o->uv[2 * i + 1] : 0;
        }
        for (i = 0; i < o->ntris; i++) {
            rv_t poly[REF_MAXV], tmp[REF_MAXV];
            int n = 3;
            poly[0] = vs[o->idx[3 * i]];
            poly[1] = vs[o->idx[3 * i + 1]];
            poly[2] = vs[o->idx[3 * i + 2]];
            n = clip_poly(poly, n, tmp, 0);
            n = clip_poly(tmp, n, poly, 1);
            for (k = 1; k + 1 < n; k++)
                raster(&fb, o, &poly[0], &poly[k], &poly[k + 1]);
        }
        free(vs);
    }
    free(fb.depth);
}

int ref_project(const ref_scene_t *s, int o, int i, int w, int h, double *sx, double *sy)
{
    double vp[16], mvp[16], p[4], c[4];
    const ref_object_t *ob = &s->objs[o];
    mat_mul(vp, s->proj, s->view);
    mat_mul(mvp, vp, ob->model);
    p[0] = ob->pos[3 * i]; p[1] = ob->pos[3 * i + 1]; p[2] = ob->pos[3 * i + 2]; p[3] = 1;
    mat_vec(mvp, p, c);
    if (c[2] < -c[3] || c[2] > c[3] || c[3] <= 0)
        return 0;
    *sx = (c[0] / c[3] + 1) * 0.5 * w;
    *sy = (1 - c[1] / c[3]) * 0.5 * h;
    return 1;
}
