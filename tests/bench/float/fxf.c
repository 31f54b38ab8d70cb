/* fxf: float baseline of the pipeline stages (see fxf.h). Single precision throughout, so
 * that a Cortex-M4F runs it on its FPU and a Cortex-M0 through the soft-float helpers. */
#include "fxf.h"

#include <math.h>
#include <stddef.h>

/* Screen-space vertex as the rasterizer sees it: position, depth in [0, 1], 1/w and colour
 * (pre-multiplied by 1/w when FXF_PERSP). */
typedef struct {
    float x, y, z, iw, r, g, b;
} fxf_svert_t;

static void mat_mul(float *out, const float *a, const float *b)
{
    float t[16];
    int r, c;
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++)
            t[c * 4 + r] = a[0 * 4 + r] * b[c * 4 + 0] + a[1 * 4 + r] * b[c * 4 + 1] +
                           a[2 * 4 + r] * b[c * 4 + 2] + a[3 * 4 + r] * b[c * 4 + 3];
    for (r = 0; r < 16; r++)
        out[r] = t[r];
}

/* Inverse transpose of the upper 3x3 of m into n (3x3, column-major). Returns 0 if singular. */
static int normal_matrix(float *n, const float *m)
{
    float a = m[0], b = m[4], c = m[8];
    float d = m[1], e = m[5], f = m[9];
    float g = m[2], h = m[6], i = m[10];
    float A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
    float det = a * A + b * B + c * C;
    float s;
    if (det == 0.0f)
        return 0;
    s = 1.0f / det;
    /* inverse^T = cofactor matrix / det, column-major: n[col * 3 + row] = cof(row, col) / det */
    n[0] = A * s;
    n[1] = -(b * i - c * h) * s;
    n[2] = (b * f - c * e) * s;
    n[3] = B * s;
    n[4] = (a * i - c * g) * s;
    n[5] = -(a * f - c * d) * s;
    n[6] = C * s;
    n[7] = -(a * h - b * g) * s;
    n[8] = (a * e - b * d) * s;
    return 1;
}

static uint16_t pack565(float r, float g, float b)
{
    int ir = (int)r, ig = (int)g, ib = (int)b;
    if (ir < 0) ir = 0;
    if (ir > 255) ir = 255;
    if (ig < 0) ig = 0;
    if (ig > 255) ig = 255;
    if (ib < 0) ib = 0;
    if (ib > 255) ib = 255;
    return (uint16_t)(((ir >> 3) << 11) | ((ig >> 2) << 5) | (ib >> 3));
}

static void to_screen(const fxf_frame_t *f, const fxf_vert_t *v, fxf_svert_t *s)
{
    float iw = 1.0f / v->cw;
    s->x = (v->cx * iw + 1.0f) * 0.5f * (float)f->width;
    s->y = (1.0f - v->cy * iw) * 0.5f * (float)f->height;
    s->z = v->cz * iw * 0.5f + 0.5f;
    s->iw = iw;
#if FXF_PERSP
    s->r = v->r * iw;
    s->g = v->g * iw;
    s->b = v->b * iw;
#else
    s->r = v->r;
    s->g = v->g;
    s->b = v->b;
#endif
}

/* Scanline rasterization of one screen triangle. */
static int raster(fxf_frame_t *f, const fxf_svert_t *a, const fxf_svert_t *b, const fxf_svert_t *c)
{
    const fxf_svert_t *v0 = a, *v1 = b, *v2 = c, *t;
    float area, inv, x10, y10, x20, y20;
    float dzdx, dzdy, dwdx, dwdy, drdx, drdy, dgdx, dgdy, dbdx, dbdy;
    float dxl, dxs01, dxs12;
    int y, ystart, yend, w = f->width, h = f->height;
    int long_left;

    area = (b->x - a->x) * (c->y - a->y) - (c->x - a->x) * (b->y - a->y);
    /* Counter-clockwise in NDC (y up) is clockwise on screen (y down): area < 0. */
    if (f->cull_back ? area >= 0.0f : area == 0.0f)
        return 0;
    if (v1->y < v0->y) { t = v0; v0 = v1; v1 = t; }
    if (v2->y < v0->y) { t = v0; v0 = v2; v2 = t; }
    if (v2->y < v1->y) { t = v1; v1 = v2; v2 = t; }

    x10 = v1->x - v0->x; y10 = v1->y - v0->y;
    x20 = v2->x - v0->x; y20 = v2->y - v0->y;
    area = x10 * y20 - x20 * y10;
    if (area == 0.0f)
        return 0;
    inv = 1.0f / area;
#define GRAD(F, DX, DY) do { float d1 = v1->F - v0->F, d2 = v2->F - v0->F; \
        DX = (d1 * y20 - d2 * y10) * inv; DY = (d2 * x10 - d1 * x20) * inv; } while (0)
    GRAD(z, dzdx, dzdy);
    GRAD(iw, dwdx, dwdy);
    GRAD(r, drdx, drdy);
    GRAD(g, dgdx, dgdy);
    GRAD(b, dbdx, dbdy);
#undef GRAD
    (void)dwdx; (void)dwdy;
    /* With y down, area > 0 puts v1 to the right of the long edge v0-v2. */
    long_left = area > 0.0f;
    dxl = x20 / y20;
    dxs01 = y10 != 0.0f ? x10 / y10 : 0.0f;
    dxs12 = (v2->y - v1->y) != 0.0f ? (v2->x - v1->x) / (v2->y - v1->y) : 0.0f;

    ystart = (int)ceilf(v0->y - 0.5f);
    yend = (int)ceilf(v2->y - 0.5f);
    if (ystart < 0) ystart = 0;
    if (yend > h) yend = h;
    for (y = ystart; y < yend; y++) {
        float yc = (float)y + 0.5f;
        float xlong = v0->x + (yc - v0->y) * dxl;
        float xshort = yc < v1->y ? v0->x + (yc - v0->y) * dxs01 : v1->x + (yc - v1->y) * dxs12;
        float xl = long_left ? xlong : xshort, xr = long_left ? xshort : xlong;
        int xs = (int)ceilf(xl - 0.5f), xe = (int)ceilf(xr - 0.5f), x;
        float px, py, z, r, g, bl;
        uint16_t *cp, *dp;
#if FXF_PERSP
        float iw;
#endif
        if (xs < 0) xs = 0;
        if (xe > w) xe = w;
        if (xs >= xe)
            continue;
        px = (float)xs + 0.5f - v0->x;
        py = yc - v0->y;
        z = v0->z + dzdx * px + dzdy * py;
        r = v0->r + drdx * px + drdy * py;
        g = v0->g + dgdx * px + dgdy * py;
        bl = v0->b + dbdx * px + dbdy * py;
#if FXF_PERSP
        iw = v0->iw + dwdx * px + dwdy * py;
#endif
        cp = f->color + (size_t)y * (size_t)w;
        dp = f->depth ? f->depth + (size_t)y * (size_t)w : NULL;
        for (x = xs; x < xe; x++) {
            int ok = 1;
            if (f->depth_test) {
                float zc = z < 0.0f ? 0.0f : (z > 1.0f ? 1.0f : z);
                uint16_t d = (uint16_t)(zc * 65535.0f);
                if (d < dp[x])
                    dp[x] = d;
                else
                    ok = 0;
            }
            if (ok) {
#if FXF_PERSP
                float wv = 1.0f / iw;
                cp[x] = pack565(r * wv, g * wv, bl * wv);
#else
                cp[x] = pack565(r, g, bl);
#endif
            }
            z += dzdx;
            r += drdx;
            g += dgdx;
            bl += dbdx;
#if FXF_PERSP
            iw += dwdx;
#endif
        }
    }
    return 1;
}

static int outcode(const fxf_vert_t *v)
{
    int c = 0;
    if (v->cx < -v->cw) c |= 1;
    if (v->cx > v->cw) c |= 2;
    if (v->cy < -v->cw) c |= 4;
    if (v->cy > v->cw) c |= 8;
    if (v->cz < -v->cw) c |= 16;
    if (v->cz > v->cw) c |= 32;
    return c;
}

static void lerp_vert(fxf_vert_t *o, const fxf_vert_t *a, const fxf_vert_t *b, float t)
{
    o->cx = a->cx + (b->cx - a->cx) * t;
    o->cy = a->cy + (b->cy - a->cy) * t;
    o->cz = a->cz + (b->cz - a->cz) * t;
    o->cw = a->cw + (b->cw - a->cw) * t;
    o->r = a->r + (b->r - a->r) * t;
    o->g = a->g + (b->g - a->g) * t;
    o->b = a->b + (b->b - a->b) * t;
}

/* Clips against the near plane z >= -w; draws the resulting fan. */
static int draw_tri(fxf_frame_t *f, const fxf_vert_t *a, const fxf_vert_t *b, const fxf_vert_t *c)
{
    int oa = outcode(a), ob = outcode(b), oc = outcode(c);
    fxf_svert_t s[4];
    int n = 0, i, drawn = 0;
    if (oa & ob & oc)
        return 0;
    if ((oa | ob | oc) & 16) {
        const fxf_vert_t *in[3];
        fxf_vert_t poly[4];
        in[0] = a; in[1] = b; in[2] = c;
        for (i = 0; i < 3; i++) {
            const fxf_vert_t *p = in[i], *q = in[(i + 1) % 3];
            float dp = p->cz + p->cw, dq = q->cz + q->cw;
            if (dp >= 0.0f)
                poly[n++] = *p;
            if ((dp >= 0.0f) != (dq >= 0.0f))
                lerp_vert(&poly[n++], p, q, dp / (dp - dq));
        }
        if (n < 3)
            return 0;
        for (i = 0; i < n; i++)
            to_screen(f, &poly[i], &s[i]);
    } else {
        to_screen(f, a, &s[0]);
        to_screen(f, b, &s[1]);
        to_screen(f, c, &s[2]);
        n = 3;
    }
    for (i = 1; i + 1 < n; i++)
        drawn += raster(f, &s[0], &s[i], &s[i + 1]);
    return drawn;
}

int fxf_render_frame(fxf_frame_t *f, const fxf_object_t *objs, int nobjs)
{
    size_t i, npix = (size_t)f->width * (size_t)f->height;
    int o, drawn = 0;
    float vp[16];

    for (i = 0; i < npix; i++)
        f->color[i] = f->clear_color;
    if (f->depth_test)
        for (i = 0; i < npix; i++)
            f->depth[i] = 0xFFFFu;
    mat_mul(vp, f->proj, f->view);

    for (o = 0; o < nobjs; o++) {
        const fxf_object_t *ob = &objs[o];
        const fxf_mesh_t *m = ob->mesh;
        float mvp[16], nm[9];
        int v, t, lit = f->lighting && m->nrm && normal_matrix(nm, ob->model);
        if (m->nverts > f->max_verts)
            return -1;
        mat_mul(mvp, vp, ob->model);
        for (v = 0; v < m->nverts; v++) {
            const float *p = m->pos + 3 * v;
            fxf_vert_t *q = &f->verts[v];
            float r, g, b;
            q->cx = mvp[0] * p[0] + mvp[4] * p[1] + mvp[8] * p[2] + mvp[12];
            q->cy = mvp[1] * p[0] + mvp[5] * p[1] + mvp[9] * p[2] + mvp[13];
            q->cz = mvp[2] * p[0] + mvp[6] * p[1] + mvp[10] * p[2] + mvp[14];
            q->cw = mvp[3] * p[0] + mvp[7] * p[1] + mvp[11] * p[2] + mvp[15];
            if (m->rgb) {
                r = m->rgb[3 * v]; g = m->rgb[3 * v + 1]; b = m->rgb[3 * v + 2];
            } else {
                r = ob->rgb[0]; g = ob->rgb[1]; b = ob->rgb[2];
            }
            if (lit) {
                const float *n = m->nrm + 3 * v;
                float nx = nm[0] * n[0] + nm[3] * n[1] + nm[6] * n[2];
                float ny = nm[1] * n[0] + nm[4] * n[1] + nm[7] * n[2];
                float nz = nm[2] * n[0] + nm[5] * n[1] + nm[8] * n[2];
                float len2 = nx * nx + ny * ny + nz * nz;
                float d = nx * f->light_dir[0] + ny * f->light_dir[1] + nz * f->light_dir[2];
                float k;
                if (len2 > 0.0f)
                    d /= sqrtf(len2);
                k = f->ambient + (d > 0.0f ? d : 0.0f);
                if (k > 1.0f)
                    k = 1.0f;
                r *= k; g *= k; b *= k;
            }
            q->r = r; q->g = g; q->b = b;
        }
        for (t = 0; t < m->ntris; t++) {
            const uint16_t *ix = m->idx + 3 * t;
            drawn += draw_tri(f, &f->verts[ix[0]], &f->verts[ix[1]], &f->verts[ix[2]]);
        }
    }
    return drawn;
}
