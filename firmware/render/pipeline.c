/* The frame: object culling, vertex transform and lighting, clipping, triangle culling and
 * binning, then bands with dirty rectangles and the flush callback. */
#include "render_int.h"

#define FXL__POLY_MAX 9   /* a triangle clipped by 6 planes */
#define FXL__SIB (FXL__SB == 0 ? 1 : FXL__SB)   /* FXL__SI = 2^FXL__SIB */
typedef char fxl__si_check[FXL__SI == (1L << FXL__SIB) ? 1 : -1];

/* Forced inlining for the vertex loop's helpers, except in builds for size (-Os), where
 * one shared copy is smaller. */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define FXL__INLINE static inline __attribute__((always_inline)) FXL__MAYBE_UNUSED
#else
#define FXL__INLINE static inline FXL__MAYBE_UNUSED
#endif
/* FXL__FAST: the vertex loop's fast path and the binning inlined into the triangle loop, in
 * builds for speed; builds for size (-Os) keep one general copy of each. */
#if defined(__OPTIMIZE_SIZE__)
#define FXL__FAST 0
#else
#define FXL__FAST 1
#endif
/* FXL__OWN_FN: built for size with Gouraud shading, the clipper (fxl__clip_tri) and the vertex
 * loop (fxl__do_object) are functions of their own: with the colours' values live, inlined
 * into the frame they spill more than a call costs (measured: typical 228 bytes smaller, full
 * 440); flat-only (minimal) they stay inline, which is smaller there. */
#if defined(__GNUC__) && defined(__OPTIMIZE_SIZE__) && FXL_GOURAUD
#define FXL__OWN_FN __attribute__((noinline))
#else
#define FXL__OWN_FN
#endif
/* FXL__PLAIN: objects whose vertices need neither normals, skinning nor texture coordinates
 * take a vertex loop of their own (fxl__verts_plain), in builds for speed on 64-bit hosts. */
#define FXL__PLAIN (FXL__FAST && FXL__WIDE)
/* Outcodes and the projection are inlined into the vertex loop on 64-bit hosts only: on
 * 32-bit cores their 64-bit arithmetic spills the loop's registers (measured slower). */
#if FXL__WIDE
#define FXL__INLINE_WIDE FXL__INLINE
#else
#define FXL__INLINE_WIDE static
#endif

/* The post-transform vertex: screen (or clip) x, y, z, clip w, colour and outcode, plus u, v
 * with textures (render.h): 20 bytes, 28 with FXL_TEXTURE, 32 padded (FXL_VERTEX_PAD). */
typedef char fxl__vertex_size_check[sizeof(fxl_vertex_t) == 20u + (FXL_TEXTURE ? 8u : 0u) +
                                    (FXL_VERTEX_PAD ? 4u : 0u) ? 1 : -1];

/* ------------------------------------------------------------------ small math */
/* a b for 32-bit a, b: the compiler's product where a 64-bit multiply is one instruction, the
 * core's limb product (q16_mul64: four 16x16 products) where it is a library call for 64x64
 * operands (FXL_MUL64 0, Cortex-M0). The same value. */
#if FXL_MUL64
#define FXL__MUL32(a, b) ((int64_t)(int32_t)(a) * (int32_t)(b))
#else
#define FXL__MUL32(a, b) q16_mul64((int32_t)(a), (int32_t)(b))
#endif

/* Row r of m applied to (x, y, z, 1) with 30 fraction bits. Products are Q32 < 2^62; they
 * are summed as Q30 (< 2^60 each), so the sum cannot overflow. */
static inline int64_t fxl__row30(const q16_t *m, int r, q16_t x, q16_t y, q16_t z)
{
    return fxl__asr64(FXL__MUL32(m[r], x), 2) + fxl__asr64(FXL__MUL32(m[4 + r], y), 2) +
           fxl__asr64(FXL__MUL32(m[8 + r], z), 2) + (int64_t)m[12 + r] * 16384;
}
/* The same rounded once to q16, saturated. */
static inline FXL__MAYBE_UNUSED q16_t fxl__row(const q16_t *m, int r, q16_t x, q16_t y, q16_t z)
{
    return fxl__sat32(fxl__asr64(fxl__row30(m, r, x, y, z) + 8192, 14));
}
/* Q30 to Q24, saturated to |v| < 2^39 (the q16 range). */
#if defined(__GNUC__) && defined(__OPTIMIZE_SIZE__)
__attribute__((noinline)) static   /* built for size: one copy */
#else
static inline
#endif
int64_t fxl__q24(int64_t v30)
{
    int64_t v = fxl__asr64(v30 + 32, 6);
    return v > ((int64_t)1 << 39) ? ((int64_t)1 << 39) : v < -((int64_t)1 << 39) ? -((int64_t)1 << 39) : v;
}

/* Q30 to q16, rounded once and saturated. */
static inline q16_t fxl__clip16(int64_t v30)
{
    return fxl__sat32(fxl__asr64(v30 + 8192, 14));
}

/* ------------------------------------------------------------------ init */
/* Zeroes n bytes: memset, except in builds for size, where a plain loop would be compiled
 * into a call to memset too (gcc's -ftree-loop-distribute-patterns), and memset is 166 bytes
 * of libc on the Cortex-M0 that the minimal configuration needs for nothing else: volatile
 * stores keep it a loop. */
static void fxl__zero(void *p, size_t n)
{
#if defined(__OPTIMIZE_SIZE__)
    volatile unsigned char *b = (volatile unsigned char *)p;
    while (n--)
        *b++ = 0;
#else
    memset(p, 0, n);
#endif
}

int fxl_renderer_init(fxl_renderer_t *r, const fxl_target_t *target,
                      fxl_vertex_t *verts, uint32_t vert_cap, fxl_tri_t *tris, uint32_t tri_cap)
{
    if (!r || !target || !verts || !tris || vert_cap == 0 || tri_cap == 0 || !target->color)
        return FXL_ERR_ARG;
    if (target->width == 0 || target->height == 0 || target->width > FXL_MAX_DIM ||
        target->height > FXL_MAX_DIM || target->band_rows == 0 ||
        target->band_rows > target->height)
        return FXL_ERR_SIZE;
    if (target->format >= FXL_FMT_COUNT || !fxl_format_enabled((fxl_format_t)target->format))
        return FXL_ERR_FORMAT;
    if (target->format == FXL_FMT_MONO1 && target->band_rows % 8 != 0 &&
        target->band_rows != target->height)
        return FXL_ERR_SIZE;
#if !FXL_BANDS
    if (target->band_rows != target->height)
        return FXL_ERR_SIZE;
#endif
    if (tri_cap > 0xFFFFFFF0u)
        tri_cap = 0xFFFFFFF0u;
    fxl__zero(r, sizeof *r);
    r->target = *target;
    r->verts = verts;
    r->vert_cap = vert_cap;
    r->tris = tris;
    r->tri_cap = tri_cap;
    r->full_redraw = 1;
    return FXL_OK;
}

void fxl_renderer_set_clock(fxl_renderer_t *r, fxl_clock_fn clock, void *user)
{
    r->clock = clock;
    r->clock_user = user;
}

void fxl_renderer_invalidate(fxl_renderer_t *r)
{
    r->full_redraw = 1;
}

uint32_t fxl_scene_vertex_count(const fxl_scene_t *scene)
{
    uint32_t n = 0, i;
    if (!scene || !scene->objects)
        return 0;
    for (i = 0; i < scene->object_count; i++)
        if (scene->objects[i].mesh)
            n += scene->objects[i].mesh->vertex_count;
    return n;
}

uint32_t fxl_scene_tri_count(const fxl_scene_t *scene)
{
    uint32_t n = 0, i;
    if (!scene || !scene->objects)
        return 0;
    for (i = 0; i < scene->object_count; i++)
        if (scene->objects[i].mesh)
            n += scene->objects[i].mesh->tri_count;
    return n;
}

static q16_t fxl__comp(const q16_vec3_t *p, int k)
{
    return k == 0 ? p->x : k == 1 ? p->y : p->z;
}

void fxl_mesh_compute_bounds(fxl_mesh_t *mesh)
{
    q16_t lo[3], hi[3], c[3];
    uint64_t best = 0;
    uint32_t i;
    int k;
    if (!mesh)
        return;
    mesh->bound_center = q16_vec3(0, 0, 0);
    mesh->bound_radius = 0;
    if (!mesh->positions || mesh->vertex_count == 0)
        return;
    for (k = 0; k < 3; k++) {
        lo[k] = hi[k] = fxl__comp(&mesh->positions[0], k);
        for (i = 1; i < mesh->vertex_count; i++) {
            q16_t v = fxl__comp(&mesh->positions[i], k);
            if (v < lo[k]) lo[k] = v;
            if (v > hi[k]) hi[k] = v;
        }
        c[k] = (q16_t)(((int64_t)lo[k] + hi[k]) / 2);
    }
    mesh->bound_center = q16_vec3(c[0], c[1], c[2]);
    for (i = 0; i < mesh->vertex_count; i++) {
        /* |d| < 2^32: squares < 2^64 only when summed unsigned, sum fits uint64 by 1/4 */
        uint64_t d2 = 0;
        for (k = 0; k < 3; k++) {
            int64_t d = (int64_t)fxl__comp(&mesh->positions[i], k) - c[k];
            d2 += (uint64_t)(d * d) >> 2;
        }
        if (d2 > best)
            best = d2;
    }
    {
        uint64_t rr = (uint64_t)q16_isqrt64(best, NULL) * 2u + 2u;   /* round up */
        mesh->bound_radius = rr > (uint64_t)INT32_MAX ? INT32_MAX : (q16_t)rr;
    }
}

/* ------------------------------------------------------------------ frame state */
/* floor(y / d) for 0 <= y < 2^12 and 1 <= d <= 2^12 (rows and band heights: FXL_MAX_DIM
 * <= 4096) as (y m) >> s with s = 12 + bitlen(d), m = ceil(2^s / d): m d = 2^s + e with
 * 0 <= e < d < 2^(s - 12), so y m / 2^s = y / d + y e / (d 2^s) and y e < 2^s keeps the
 * excess below 1 / d, under the distance from y / d to the next integer: the floor is exact.
 * m <= 2^13 + 1, so y m < 2^26: a 32-bit product instead of a division per triangle. */
typedef struct { uint32_t m; uint32_t s; } fxl__udiv_t;

#if FXL_BANDS   /* one band has no use for it */
static void fxl__udiv_init(fxl__udiv_t *dv, uint32_t d)
{
    dv->s = 12u + (uint32_t)fxl__bitlen64(d);
    dv->m = FXL__UDIV32((1u << dv->s) + d - 1u, d);
}
#endif
static inline FXL__MAYBE_UNUSED uint32_t fxl__udiv(const fxl__udiv_t *dv, uint32_t y)
{
    return (y * dv->m) >> dv->s;
}

/* Binned triangles are kept in FXL__BUCKETS lists by first band (one list without bands). */
#if FXL_BANDS
#define FXL__BUCKETS 32u
#else
#define FXL__BUCKETS 1u
#endif

/* An object's vertex transform: proj * view * model in q24 (hp = 1) or q16 (fxl__composite), and
 * the shift of its q30 clip coordinates (fxl__clip_shift; 0 for nearly every object). */
typedef struct {
    int hp;
    unsigned sh;
    int64_t mvp24[16];
    q16_mat4_t mvp;
} fxl__xfm_t;

typedef struct {
    fxl_renderer_t *r;
    const fxl_scene_t *scene;
    uint32_t vert_used, tri_used;
    int status;
    int64_t gw, gh;            /* W + 2 G, H + 2 G (builds for speed) */
    int32_t bx0, by0, bx1, by1;   /* pixel bbox of the current object's triangles (bx0 > bx1: none) */
    uint16_t obj;
    uint8_t drop_neg, drop_pos;   /* the cull mode: drop triangles of negative / positive area */
#if FXL__PLAIN
    int64_t cull_x, cull_lim;     /* the same as one test: drop when (area ^ cull_x) > cull_lim */
    /* set per object by fxl__do_tris for the triangle loop, which reads them here (memory
     * operands) instead of through r, so that r needs no register there */
    int32_t tw, th;               /* the target's width and height */
    uint32_t obj32;               /* obj, as the record's first word takes it */
    fxl_tri_t *tnext;             /* the next record, &r->tris[tri_used] */
    const fxl_vertex_t *verts;    /* r->verts */
#endif
    const fxl_material_t *mat;
    fxl__udiv_t band_div;      /* y / band_rows */
    fxl__udiv_t bucket_div;    /* y / (band_rows * per): the bucket of a first row */
    uint32_t per;              /* bands per bucket */
    /* binned triangles by first band, each bucket in submission order (linked by next) */
    uint32_t bh[FXL__BUCKETS];
    uint32_t *bt[FXL__BUCKETS];   /* each bucket's last link: &bh[k] or its last record's next */
#if FXL_LIGHTING
    q16_vec3_t light_dir[FXL_MAX_LIGHTS];   /* view space, unit */
    q16_t      light_rgb[FXL_MAX_LIGHTS][3];/* Q16 fraction of 1.0 */
    q16_t      ambient_rgb[3];
    int        nlights;
#endif
    /* the current object's transform (fxl__do_object), which the clipper replays */
    const fxl_object_t *o;
    uint32_t base;             /* its first vertex in the buffer */
    fxl__xfm_t xm;
} fxl__frame_t;

/* Clip coordinates x, y, z, w (q16) of a vertex. */
typedef q16_t fxl__clip4_t[4];

#define FXL__NIL 0xFFFFFFFFu

#if FXL_CLIP || defined(__OPTIMIZE_SIZE__)
/* Signed distance to clip plane p (>= 0 inside), exact in 64 bits: |terms| < 2^49. Planes
 * 0..5: near, far, guard band left, right, bottom, top. */
static int64_t fxl__plane_dist(const fxl__frame_t *f, int p, const q16_t *c)
{
#if defined(__OPTIMIZE_SIZE__)
    /* the same sums with one pair of 32 x 32-bit products: w ws +- c[axis] s (ws = s + 2 G,
     * the frame's gw or gh, for the guard planes) */
    const int32_t s = p < 2 ? 1 : p < 4 ? f->r->target.width : f->r->target.height;
    const int64_t t = FXL__MUL32(c[p < 2 ? 2 : p < 4 ? 0 : 1], s);
    return FXL__MUL32(c[3], p < 2 ? 1 : s + 2 * FXL_GUARD_PX) + ((p & 1) ? -t : t);
#else
    int64_t W = f->r->target.width, H = f->r->target.height;
    switch (p) {
    case 0: return (int64_t)c[2] + c[3];                    /* near: z >= -w */
    case 1: return (int64_t)c[3] - c[2];                    /* far:  z <= w */
    case 2: return (int64_t)c[3] * f->gw + (int64_t)c[0] * W;     /* guard left */
    case 3: return (int64_t)c[3] * f->gw - (int64_t)c[0] * W;     /* guard right */
    case 4: return (int64_t)c[3] * f->gh + (int64_t)c[1] * H;     /* guard bottom */
    default: return (int64_t)c[3] * f->gh - (int64_t)c[1] * H;    /* guard top */
    }
#endif
}
#endif

/* The outcode's bits in the order its -Os loop sets them. */
typedef char fxl__oc_check[FXL__OC_LEFT == 1 && FXL__OC_RIGHT == 2 && FXL__OC_BOTTOM == 4 &&
                           FXL__OC_TOP == 8 && FXL__OC_NEAR == 16 && FXL__OC_FAR == 32 ? 1 : -1];

#if defined(__OPTIMIZE_SIZE__)
/* The outcode of clip coordinates cc (x, y, z, w). Built for size: one loop over x, y, z
 * (LEFT, RIGHT, BOTTOM, TOP, NEAR, FAR are bits 0..5) in 32 bits: a < -w exactly when
 * a <= ~w (= -w - 1, which always fits); then the guard band from the clipper's plane
 * distances: outside x = +-w, |x| W > w (W + 2 G) exactly when the left or the right guard
 * plane's distance is negative (x >= 0: the right one; a negative left one then means w < 0,
 * which makes the right one negative too), and likewise in y. */
static uint8_t fxl__outcode_c(const fxl__frame_t *f, const q16_t *cc)
{
    uint8_t c = 0;
    const q16_t w = cc[3];
    int p;
    for (p = 0; p < 3; p++) {
        if (cc[p] <= ~w) c |= (uint8_t)(FXL__OC_LEFT << 2 * p);
        if (cc[p] > w) c |= (uint8_t)(FXL__OC_RIGHT << 2 * p);
    }
    for (p = 2; p < 6; p++)
        if ((c & (3u << ((p - 2) & 2))) &&   /* LEFT | RIGHT, then BOTTOM | TOP */
            fxl__plane_dist(f, p, cc) < 0)
            c |= FXL__OC_GUARD;
    return c;
}
static inline uint8_t fxl__outcode(const fxl__frame_t *f, q16_t x, q16_t y, q16_t z, q16_t w)
{
    const q16_t cc[4] = { x, y, z, w };
    return fxl__outcode_c(f, cc);
}
#else
FXL__INLINE_WIDE uint8_t fxl__outcode(const fxl__frame_t *f, q16_t x, q16_t y, q16_t z, q16_t w)
{
    uint8_t c = 0;
    int64_t nw = -(int64_t)w;
    if (x < nw) c |= FXL__OC_LEFT;
    if (x > w) c |= FXL__OC_RIGHT;
    if (y < nw) c |= FXL__OC_BOTTOM;
    if (y > w) c |= FXL__OC_TOP;
    if (z < nw) c |= FXL__OC_NEAR;
    if (z > w) c |= FXL__OC_FAR;
    /* Guard band |x| W > w (W + 2 G): only possible outside x = +-w (w > 0 and |x| <= w give
     * |x| W <= w W; w < 0 always sets LEFT or RIGHT), so most vertices skip the products. */
    if ((c & (FXL__OC_LEFT | FXL__OC_RIGHT)) &&
        (x < 0 ? -(int64_t)x : x) * f->r->target.width > (int64_t)w * f->gw)
        c |= FXL__OC_GUARD;
    if ((c & (FXL__OC_BOTTOM | FXL__OC_TOP)) &&
        (y < 0 ? -(int64_t)y : y) * f->r->target.height > (int64_t)w * f->gh)
        c |= FXL__OC_GUARD;
    return c;
}
#endif

#if FXL__PDIV
/* The projection's roundings through the divisor's reciprocal (divide.c), the same values as
 * C's `/` below: |n| + w < 2^60 and d = 2 w <= 2^40 (x, y: |q24| <= 2^39, W S <= 2^20);
 * |cz| (Z_RANGE / 2) < 2^60 and 1 <= cw < 2^31 (depth). */
static int64_t fxl__pround(int64_t n, int64_t w, const fxl__prcp_t *r)
{
    return n >= 0 ? (int64_t)fxl__prcp_div((uint64_t)(n + w), r)
                  : -(int64_t)fxl__prcp_div((uint64_t)(-n + w), r);
}
static int64_t fxl__pdepth(int64_t m, q16_t cw)
{
    fxl__prcp_t r;
    fxl__prcp_init(&r, (uint64_t)cw);
    return m >= 0 ? (int64_t)fxl__prcp_div((uint64_t)m, &r) : -(int64_t)fxl__prcp_div((uint64_t)-m, &r);
}
#endif

#if defined(__OPTIMIZE_SIZE__)
/* Screen position and depth of a vertex inside near, far and the guard band, from its q30
 * clip x, y, w (o[0], o[1], o[3]) rounded to q24 by fxl__q24 (|q24| <= 2^39: products with
 * W S < 2^20 stay < 2^59), the q16 clip z and the q16 w of the vertex (v->cw). Overwrites
 * sx, sy, sz. Built for size,
 * x and y through one copy of the rounding and the clamp: y's quotient is subtracted, and
 * negating it is negating its numerator (the division truncates and the rounding offset
 * follows the numerator's sign, so both are odd in it): the same values as below. */
static void fxl__project24(const fxl__frame_t *f, fxl_vertex_t *v, const int64_t *o, q16_t cz)
{
    int64_t w = fxl__q24(o[3]), w16 = v->cw > 0 ? v->cw : 1;
    int32_t s[2];
    int64_t sz;
    int k;
    if (w <= 0)
        w = 1;
    for (k = 0; k < 2; k++) {
        int64_t ds = (int64_t)(k ? f->r->target.height : f->r->target.width) * FXL__S;
        int64_t q = fxl__q24(o[k]);
        int64_t n = (k ? -q : q) * ds, hi = ds + (int64_t)FXL_GUARD_PX * FXL__S;
        int64_t t = ds / 2 + FXL__SDIV64(n + (n >= 0 ? w : -w), 2 * w);
        s[k] = (int32_t)(t < -(int64_t)FXL_GUARD_PX * FXL__S ? -(int64_t)FXL_GUARD_PX * FXL__S : t > hi ? hi : t);
    }
#if FXL_DEPTH_BITS
    sz = FXL__Z_MIN + FXL__Z_RANGE / 2 + FXL__SDIV64((int64_t)cz * (FXL__Z_RANGE / 2), w16);
    sz = sz < FXL__Z_MIN ? FXL__Z_MIN : sz > FXL__Z_MIN + FXL__Z_RANGE ? FXL__Z_MIN + FXL__Z_RANGE : sz;
#else   /* no depth buffer: screen depth is never read */
    (void)cz;
    (void)w16;
    sz = 0;
#endif
    v->sx = s[0];
    v->sy = s[1];
    v->sz = (int32_t)sz;
}
#else
/* Screen position and depth of a vertex inside near, far and the guard band, from clip
 * x, y, w with 24 fraction bits (|x24| < 2^39: products with W S < 2^20 stay < 2^59), the
 * q16 clip z and the q16 w of the vertex (v->cw). Overwrites sx, sy, sz. */
FXL__INLINE_WIDE void fxl__project24(const fxl__frame_t *f, fxl_vertex_t *v, int64_t x24, int64_t y24,
                            int64_t w24, q16_t cz)
{
    int64_t W = f->r->target.width, H = f->r->target.height;
    int64_t w = w24 > 0 ? w24 : 1, w16 = v->cw > 0 ? v->cw : 1;
    int64_t lo = -(int64_t)FXL_GUARD_PX * FXL__S;
    int64_t hx = (W + FXL_GUARD_PX) * FXL__S, hy = (H + FXL_GUARD_PX) * FXL__S;
    int64_t nx = x24 * (W * FXL__S), ny = y24 * (H * FXL__S);
    int64_t sx, sy, sz;
    int64_t d = 2 * w;
#if FXL__PDIV
    fxl__prcp_t rd;
    fxl__prcp_init(&rd, (uint64_t)d);
    sx = (W * FXL__S) / 2 + fxl__pround(nx, w, &rd);
    sy = (H * FXL__S) / 2 - fxl__pround(ny, w, &rd);
#elif FXL__SMALL_DIV   /* the same roundings (half away from zero), one division each */
    sx = (W * FXL__S) / 2 + FXL__SDIV64(nx + (nx >= 0 ? w : -w), d);
    sy = (H * FXL__S) / 2 - FXL__SDIV64(ny + (ny >= 0 ? w : -w), d);
#else
    sx = (W * FXL__S) / 2 + (nx >= 0 ? FXL__SDIV64(nx + w, d) : -FXL__SDIV64(-nx + w, d));
    sy = (H * FXL__S) / 2 - (ny >= 0 ? FXL__SDIV64(ny + w, d) : -FXL__SDIV64(-ny + w, d));
#endif
    sx = sx < lo ? lo : sx > hx ? hx : sx;
    sy = sy < lo ? lo : sy > hy ? hy : sy;
    /* z_ndc = z / w in [-1, 1]: Z = Z_MIN + (z_ndc + 1) / 2 * Z_RANGE. z * Z_RANGE < 2^61. */
#if FXL_DEPTH_BITS
#if FXL__PDIV
    sz = FXL__Z_MIN + FXL__Z_RANGE / 2 + fxl__pdepth((int64_t)cz * (FXL__Z_RANGE / 2), (q16_t)w16);
#else
    sz = FXL__Z_MIN + FXL__Z_RANGE / 2 + FXL__SDIV64((int64_t)cz * (FXL__Z_RANGE / 2), w16);
#endif
    sz = sz < FXL__Z_MIN ? FXL__Z_MIN : sz > FXL__Z_MIN + FXL__Z_RANGE ? FXL__Z_MIN + FXL__Z_RANGE : sz;
#else   /* no depth buffer: screen depth is never read */
    (void)cz;
    (void)w16;
    sz = 0;
#endif
    v->sx = (int32_t)sx;
    v->sy = (int32_t)sy;
    v->sz = (int32_t)sz;
}
#endif

#if FXL_CLIP
/* A vertex made by clipping: from its clip coordinates (held in sx, sy, sz, cw). */
static void fxl__project(const fxl__frame_t *f, fxl_vertex_t *v)
{
#if defined(__OPTIMIZE_SIZE__)
    /* as q30 values, which fxl__q24 turns back into c 2^8 exactly (|c 2^8| <= 2^39) */
    const int64_t o[4] = { (int64_t)v->sx * 16384, (int64_t)v->sy * 16384, 0, (int64_t)v->cw * 16384 };
    fxl__project24(f, v, o, v->sz);
#else
    fxl__project24(f, v, (int64_t)v->sx * 256, (int64_t)v->sy * 256, (int64_t)v->cw * 256, v->sz);
#endif
}
#endif

/* The vertex loop's fast path (fxl__do_object) takes q30 clip coordinates v in [-2^44, 2^44)
 * (|clip coordinate| < 16384; one test: (v + 2^44) >> 45 == 0 for all four): then the q16
 * rounding (v + 2^13) >> 14 lies within +-2^30 and the q24 one (v + 32) >> 6 within +-2^38,
 * so neither saturates, as fxl__clip16 and fxl__q24 would. */
#define FXL__FAST30 ((int64_t)1 << 44)

/* The projection's per-frame constants. */
typedef struct {
    int64_t ws, hs;            /* W S, H S */
    int64_t lo, hx, hy;        /* the guard band's screen bounds, in subpixels */
#if FXL__WIDE
    int64_t zh;                /* Z_RANGE / 2 (a product by it, FXL__OPAQUE in the plain loop) */
#endif
#if FXL__PLAIN
    int64_t ws2, hs2;          /* W S / 2, H S / 2 */
    int64_t tw, th, gw, gh;    /* W, H and W + 2 G, H + 2 G: the guard-band test */
#endif
} fxl__pconst_t;

static void fxl__pconst(const fxl__frame_t *f, fxl__pconst_t *pc)
{
    pc->ws = (int64_t)f->r->target.width * FXL__S;
    pc->hs = (int64_t)f->r->target.height * FXL__S;
    pc->lo = -(int64_t)FXL_GUARD_PX * FXL__S;
    pc->hx = ((int64_t)f->r->target.width + FXL_GUARD_PX) * FXL__S;
    pc->hy = ((int64_t)f->r->target.height + FXL_GUARD_PX) * FXL__S;
#if FXL__WIDE
    pc->zh = FXL__Z_RANGE / 2;
#endif
#if FXL__PLAIN
    pc->ws2 = pc->ws / 2;
    pc->hs2 = pc->hs / 2;
    pc->tw = f->r->target.width;
    pc->th = f->r->target.height;
    pc->gw = f->gw;
    pc->gh = f->gh;
#endif
}

/* fxl__project24 for a vertex inside near, far and the guard band whose values did not
 * saturate (|x24|, |y24|, |w24| < 2^39): the same screen position, and the same depth without
 * its clamp, since -cw <= cz <= cw (no NEAR or FAR bit; so cw >= 0, and cz = 0 when cw = 0)
 * keeps cz (Z_RANGE / 2) / cw within +-Z_RANGE / 2. */
FXL__INLINE_WIDE void fxl__project_fast(fxl_vertex_t *v, int64_t x24, int64_t y24, int64_t w24,
                                        q16_t cz, q16_t cw, const fxl__pconst_t *pc)
{
    int64_t w = w24 > 0 ? w24 : 1, d = 2 * w;
    int64_t nx = x24 * pc->ws, ny = y24 * pc->hs, sx, sy;
#if FXL__PDIV
    fxl__prcp_t rd;
    fxl__prcp_init(&rd, (uint64_t)d);
    sx = pc->ws / 2 + fxl__pround(nx, w, &rd);
    sy = pc->hs / 2 - fxl__pround(ny, w, &rd);
#else
    sx = pc->ws / 2 + (nx >= 0 ? FXL__SDIV64(nx + w, d) : -FXL__SDIV64(-nx + w, d));
    sy = pc->hs / 2 - (ny >= 0 ? FXL__SDIV64(ny + w, d) : -FXL__SDIV64(-ny + w, d));
#endif
    sx = sx < pc->lo ? pc->lo : sx > pc->hx ? pc->hx : sx;
    sy = sy < pc->lo ? pc->lo : sy > pc->hy ? pc->hy : sy;
    v->sx = (int32_t)sx;
    v->sy = (int32_t)sy;
#if FXL__PDIV
    v->sz = (int32_t)(FXL__Z_MIN + FXL__Z_RANGE / 2 + fxl__pdepth(FXL__MUL32(cz, FXL__Z_RANGE / 2), cw > 0 ? cw : 1));
#else
    v->sz = (int32_t)(FXL__Z_MIN + FXL__Z_RANGE / 2 +
                      FXL__SDIV64(FXL__MUL32(cz, FXL__Z_RANGE / 2), cw > 0 ? cw : 1));
#endif
}

/* fxl__project_fast for a vertex inside the x, y, z = +-w box whose q16 w is at least 2^10
 * (FXL__IN_W, w >= 1/64): w24 = round(w30 / 2^6) is then above 2^18 - 2^7 - 1, and x24, y24
 * (the q24 roundings of the same q30 values as the q16 ones in the box) are within w24 + 258,
 * so |x24 / w24| < 1 + 2^-9: the screen position lies within W S 2^-10 + 1 subpixels (4 px,
 * FXL_MAX_DIM <= 4096) of the screen, inside the guard band (FXL_GUARD_PX >= 4096), and
 * w24, cw > 0. The same values without the clamps and the tests of w. */
#define FXL__IN_W 1024
FXL__INLINE_WIDE void fxl__project_in(fxl_vertex_t *v, int64_t x24, int64_t y24, int64_t w24,
                                      q16_t cz, q16_t cw, const fxl__pconst_t *pc)
{
    int64_t d = 2 * w24;
    int64_t nx = x24 * pc->ws, ny = y24 * pc->hs;
#if FXL__PDIV
    fxl__prcp_t rd;
    fxl__prcp_init(&rd, (uint64_t)d);
    v->sx = (int32_t)(pc->ws / 2 + fxl__pround(nx, w24, &rd));
    v->sy = (int32_t)(pc->hs / 2 - fxl__pround(ny, w24, &rd));
#elif FXL__PLAIN   /* the halves from the frame's constants */
    v->sx = (int32_t)(pc->ws2 + (nx >= 0 ? FXL__SDIV64(nx + w24, d) : -FXL__SDIV64(-nx + w24, d)));
    v->sy = (int32_t)(pc->hs2 - (ny >= 0 ? FXL__SDIV64(ny + w24, d) : -FXL__SDIV64(-ny + w24, d)));
#else
    v->sx = (int32_t)(pc->ws / 2 + (nx >= 0 ? FXL__SDIV64(nx + w24, d) : -FXL__SDIV64(-nx + w24, d)));
    v->sy = (int32_t)(pc->hs / 2 - (ny >= 0 ? FXL__SDIV64(ny + w24, d) : -FXL__SDIV64(-ny + w24, d)));
#endif
#if FXL__PDIV
    v->sz = (int32_t)(FXL__Z_MIN + FXL__Z_RANGE / 2 + fxl__pdepth(FXL__MUL32(cz, FXL__Z_RANGE / 2), cw));
#elif FXL__WIDE
    v->sz = (int32_t)(FXL__Z_MIN + FXL__Z_RANGE / 2 + FXL__SDIV64((int64_t)cz * pc->zh, cw));
#else
    v->sz = (int32_t)(FXL__Z_MIN + FXL__Z_RANGE / 2 + FXL__SDIV64(FXL__MUL32(cz, FXL__Z_RANGE / 2), cw));
#endif
}

#if FXL__PLAIN
/* fxl__project_fast for a vertex inside near, far and the guard band whose q16 w is in
 * [FXL__IN_W, 2^30): then w24 > 0 (fxl__project_in) and cw > 0, so the same values without
 * the tests of w. */
FXL__INLINE void fxl__project_guard(fxl_vertex_t *v, int64_t x24, int64_t y24, int64_t w24,
                                    q16_t cz, q16_t cw, const fxl__pconst_t *pc)
{
    int64_t d = 2 * w24;
    int64_t nx = x24 * pc->ws, ny = y24 * pc->hs, sx, sy;
    sx = pc->ws2 + (nx >= 0 ? FXL__SDIV64(nx + w24, d) : -FXL__SDIV64(-nx + w24, d));
    sy = pc->hs2 - (ny >= 0 ? FXL__SDIV64(ny + w24, d) : -FXL__SDIV64(-ny + w24, d));
    sx = sx < pc->lo ? pc->lo : sx > pc->hx ? pc->hx : sx;
    sy = sy < pc->lo ? pc->lo : sy > pc->hy ? pc->hy : sy;
    v->sx = (int32_t)sx;
    v->sy = (int32_t)sy;
    v->sz = (int32_t)(FXL__Z_MIN + FXL__Z_RANGE / 2 + FXL__SDIV64((int64_t)cz * pc->zh, cw));
}
#endif

/* Any vertex, from its q30 clip coordinates o: outcode, clip w, and the screen position and
 * depth, or (outside near, far or the guard band) its q16 clip x, y, z. */
#if defined(__OPTIMIZE_SIZE__)
/* Built for size, c holds o rounded to q16 (fxl__clip_p, shared with the clipper). */
static void fxl__vertex_general(const fxl__frame_t *f, fxl_vertex_t *v, const int64_t *o, const q16_t *c)
{
#else
static void fxl__vertex_general(const fxl__frame_t *f, fxl_vertex_t *v, const int64_t *o)
{
    q16_t c[4];
    int k;
    for (k = 0; k < 4; k++)
        c[k] = fxl__clip16(o[k]);
#endif
    v->cw = c[3];
#if defined(__OPTIMIZE_SIZE__)
    v->clip = fxl__outcode_c(f, c);
#else
    v->clip = fxl__outcode(f, c[0], c[1], c[2], c[3]);
#endif
    if (!(v->clip & FXL__OC_CLIP)) {
#if defined(__OPTIMIZE_SIZE__)
        fxl__project24(f, v, o, c[2]);
#else
        fxl__project24(f, v, fxl__q24(o[0]), fxl__q24(o[1]), fxl__q24(o[3]), c[2]);
#endif
    } else {
        v->sx = c[0];   /* never drawn: keeps its clip coordinates for the clipper */
        v->sy = c[1];
        v->sz = c[2];
    }
}

/* Row r of a q24 matrix applied to (x, y, z, 1), with 30 fraction bits (terms < 2^52). */
static inline FXL__MAYBE_UNUSED int64_t fxl__row30_24(const int64_t *m, int r, q16_t x, q16_t y, q16_t z)
{
    /* the linear part is below 2^31 (fxl__composite): 32x32 products */
    return fxl__asr64(FXL__MUL32(m[r], x), 10) + fxl__asr64(FXL__MUL32(m[4 + r], y), 10) +
           fxl__asr64(FXL__MUL32(m[8 + r], z), 10) + m[12 + r] * 64;
}

/* Clip coordinates x, y, z, w of object-space point p under the current object's transform,
 * with 30 fraction bits (o[0..3]); fxl__clip16 rounds them once to q16. Every vertex of the
 * object takes this path, and the clipper replays it: the clip coordinates it rebuilds for a
 * vertex are exactly the ones the vertex had. */
FXL__INLINE void fxl__xform(const fxl__xfm_t *xm, q16_vec3_t p, int64_t *o)
{
    int k;
#if !FXL__FAST
    /* Built for size, one loop for both: the q16 composite is stored in mvp24 as well (its
     * linear part as it is, its translation times 2^8; fxl__do_object), and its products are
     * shifted by 2 instead of 10, which gives fxl__row30's sums exactly. */
    const unsigned sh = xm->hp ? 10u : 2u;
    const q16_t pv[3] = { p.x, p.y, p.z };
    int j;
    for (k = 0; k < 4; k++) {
        o[k] = xm->mvp24[12 + k] * 64;
        for (j = 0; j < 3; j++)
            o[k] += fxl__asr64(FXL__MUL32(xm->mvp24[4 * j + k], pv[j]), sh);
    }
#else
    if (xm->hp) {
        for (k = 0; k < 4; k++)
            o[k] = fxl__row30_24(xm->mvp24, k, p.x, p.y, p.z);
    } else {
        for (k = 0; k < 4; k++)
            o[k] = fxl__row30(xm->mvp.m, k, p.x, p.y, p.z);
    }
#endif
    if (xm->sh)   /* one factor for the object: the same points (fxl__clip_shift) */
        for (k = 0; k < 4; k++)
            o[k] = fxl__asr64(o[k] + ((int64_t)1 << (xm->sh - 1)), xm->sh);
}

#if defined(__OPTIMIZE_SIZE__)
/* Built for size, one copy of the transform and the q16 rounding for the vertex loop and the
 * clipper: object point p's clip coordinates, q30 in o and q16 in c. */
static void fxl__clip_p(const fxl__frame_t *f, const q16_vec3_t *p, int64_t *o, q16_t *c)
{
    int k;
    fxl__xform(&f->xm, *p, o);
    for (k = 0; k < 4; k++)
        c[k] = fxl__clip16(o[k]);
}
#endif

/* c + r (up) or c - r, clamped to the positions' range [-2^30, 2^30] (q16 16384), for r >= 0,
 * with no overflow for any c: the room to the bound, 2^30 - c or c + 2^30, below 3 2^30 as
 * unsigned when c is inside it. */
static q16_t fxl__box_side(q16_t c, q16_t r, int up)
{
    const q16_t lim = (q16_t)1 << 30;
    if (up)
        return c >= lim || (uint32_t)r >= (uint32_t)lim - (uint32_t)c ? lim : c + r;
    return c <= -lim || (uint32_t)r >= (uint32_t)c + (uint32_t)lim ? -lim : c - r;
}

#if FXL_SKINNING
/* The box [lo, up] around the images of the eight corners of the bind pose's box (c, rad
 * as fxl__clip_shift clamps them) under every bone matrix of skin (q16_mat4_transform_point,
 * saturated as a skinned vertex is). A skinned position is its bind position through
 * sum_k w_k B_k with the weights summing to one (fxl_skin_blend; fxl__check_scene has
 * checked them), each entry rounded once: inside the hull of those images, but for the
 * rounding, a fraction of a unit that the shift's margin (a factor of two) holds many times
 * over. */
static void fxl__skin_box(const fxl_skin_t *skin, q16_vec3_t c, q16_t rad, q16_vec3_t *lo,
                          q16_vec3_t *up)
{
    unsigned j, i;
    for (j = 0; j < skin->bone_count; j++)
        for (i = 0; i < 8; i++) {
            q16_vec3_t p;
            p.x = fxl__box_side(c.x, rad, i & 1);
            p.y = fxl__box_side(c.y, rad, i & 2);
            p.z = fxl__box_side(c.z, rad, i & 4);
            p = q16_mat4_transform_point(&skin->bones[j], p);
            if (j == 0 && i == 0) {
                *lo = p;
                *up = p;
            }
            lo->x = p.x < lo->x ? p.x : lo->x;
            lo->y = p.y < lo->y ? p.y : lo->y;
            lo->z = p.z < lo->z ? p.z : lo->z;
            up->x = p.x > up->x ? p.x : up->x;
            up->y = p.y > up->y ? p.y : up->y;
            up->z = p.z > up->z ? p.z : up->z;
        }
}
#endif

/* The shift of an object's q30 clip coordinates: the least s such that every point of its
 * bounding sphere has clip coordinates below 2^45 / 2^s in magnitude, so that none of its
 * vertices saturates the q16 clip coordinates the clipper works on (nor the q24 input of the
 * projection). A view-space coordinate below 16384 can still reach 2^45 in q30 after a
 * projection that scales it by more than 2 (a field of view under 53 degrees, or a narrow
 * target). Homogeneous coordinates divided by one factor for the whole object are the same
 * points, clip the same (plane distances scale alike, so do the intersections' parameters)
 * and keep the same perspective ratios; they only lose s bits, s small (3 for a scale of
 * 8). The clip coordinates are linear in the position, so over the sphere's box (its
 * corners clamped to the positions' range, |p| <= 16384, which holds every vertex) they are
 * largest at one of its eight corners: those go through the object's own transform (sh
 * still 0). A skinned vertex is its bind position through a blend of the bone matrices with
 * weights that sum to one, so it lies in the hull of the box's images under the bones:
 * for a skinned object the box is the one around those images (fxl__skin_box). */
#if defined(__GNUC__) && defined(__OPTIMIZE_SIZE__)
__attribute__((noinline))
#endif
static unsigned fxl__clip_shift(const fxl__frame_t *f, const fxl__xfm_t *xm, const fxl_object_t *ob)
{
    const fxl_mesh_t *mesh = ob->mesh;
    const q16_t rad = mesh->bound_radius > 0 ? mesh->bound_radius : 0;
    const q16_vec3_t c = mesh->bound_center;
    uint32_t hi = 0;   /* the high words of the magnitudes, ORed: their bit length */
    unsigned s = 0, i;
    int k;
#if FXL_SKINNING
    q16_vec3_t lo = c, up = c;   /* set from the first image */
    if (ob->skin)
        fxl__skin_box(ob->skin, c, rad, &lo, &up);
#endif
    for (i = 0; i < 8; i++) {
        q16_vec3_t p;
        int64_t o[4];
#if defined(__OPTIMIZE_SIZE__)
        q16_t c4[4];
#endif
        p.x = fxl__box_side(c.x, rad, i & 1);
        p.y = fxl__box_side(c.y, rad, i & 2);
        p.z = fxl__box_side(c.z, rad, i & 4);
#if FXL_SKINNING
        if (ob->skin) {
            p.x = i & 1 ? up.x : lo.x;
            p.y = i & 2 ? up.y : lo.y;
            p.z = i & 4 ? up.z : lo.z;
        }
#endif
#if defined(__OPTIMIZE_SIZE__)
        (void)xm;
        fxl__clip_p(f, &p, o, c4);
#else
        (void)f;
        fxl__xform(xm, p, o);
#endif
        for (k = 0; k < 4; k++)   /* floor(|o| / 2^32), or one less for a negative o */
            hi |= (uint32_t)((uint64_t)o[k] >> 32) ^ (uint32_t)((uint64_t)(o[k] >> 63));
    }
    while (hi >= (1u << 12)) {   /* |o| < 2^44 + 2^32 after the shift: below 2^45 */
        hi >>= 1;
        s++;
    }
    return s;
}

#if FXL__PLAIN
/* fxl__outcode of q16 clip coordinates held as 64-bit values (within int32), with the
 * guard band's constants from pc: the same bits, without the sign extensions and the loads
 * through the frame (fxl__vertex_q30's last fast case: w below FXL__IN_W or 2^30). */
FXL__INLINE unsigned fxl__outcode64(int64_t x, int64_t y, int64_t z, int64_t w, const fxl__pconst_t *pc)
{
    const int64_t nw = -w;
    unsigned c = (unsigned)(x < nw) | (unsigned)(x > w) << 1 | (unsigned)(y < nw) << 2 |
                 (unsigned)(y > w) << 3 | (unsigned)(z < nw) << 4 | (unsigned)(z > w) << 5;
    if ((c & (FXL__OC_LEFT | FXL__OC_RIGHT)) && (x < 0 ? -x : x) * pc->tw > w * pc->gw)
        c |= FXL__OC_GUARD;
    if ((c & (FXL__OC_BOTTOM | FXL__OC_TOP)) && (y < 0 ? -y : y) * pc->th > w * pc->gh)
        c |= FXL__OC_GUARD;
    return c;
}

/* One vertex from its q30 clip coordinates o0..o3 (|o| < 2^54: fxl__verts_plain_loop's terms
 * are below 2^52, its translation 2^51): screen position and depth and clip w; returns the
 * outcode, which the caller stores (beside the colour: one store).
 *
 * First the common case, tested on the 64-bit q16 roundings c = (o + 2^13) >> 14: inside
 * the x, y, z = +-w box with FXL__IN_W <= cw < 2^30, that is c + cw read as uint64 in
 * [0, 2 cw] for c = cx, cy, cz. Then |c| < 2^30, and c 2^14 <= o + 2^13 < (c + 1) 2^14 puts
 * every o in [-2^44, 2^44): the fast path's range (FXL__FAST30), where these roundings are
 * its int32 values and this is its box test, so fxl__project_in as there. Next, in that
 * range with FXL__IN_W <= cw < 2^30 but outside the box (a vertex beyond the screen's edge,
 * in the guard band or past it): the outcode from the same sums, c + cw read as uint64
 * above 2 cw outside a plane pair and its sign telling which, and fxl__project_guard.
 * Anything else (cw = 2^30 too) takes the fast path's other tests when no value saturates,
 * else fxl__vertex_general: the same values as before for every vertex. */
FXL__INLINE unsigned fxl__vertex_q30(const fxl__frame_t *f, fxl_vertex_t *v, int64_t o0, int64_t o1,
                                     int64_t o2, int64_t o3, const fxl__pconst_t *pc)
{
    const int64_t cx64 = fxl__asr64(o0 + 8192, 14), cy64 = fxl__asr64(o1 + 8192, 14);
    const int64_t cz64 = fxl__asr64(o2 + 8192, 14), cw64 = fxl__asr64(o3 + 8192, 14);
    const uint64_t w2 = 2u * (uint64_t)cw64;
    if ((uint64_t)(cw64 - FXL__IN_W) < (uint64_t)(((int64_t)1 << 30) - FXL__IN_W) &&
        (uint64_t)(cx64 + cw64) <= w2 && (uint64_t)(cy64 + cw64) <= w2 && (uint64_t)(cz64 + cw64) <= w2) {
        v->cw = (int32_t)cw64;
        fxl__project_in(v, fxl__asr64(o0 + 32, 6), fxl__asr64(o1 + 32, 6), fxl__asr64(o3 + 32, 6),
                        (int32_t)cz64, (int32_t)cw64, pc);
        return 0u;
    }
    if ((((uint64_t)(o0 + FXL__FAST30) | (uint64_t)(o1 + FXL__FAST30) | (uint64_t)(o2 + FXL__FAST30) |
          (uint64_t)(o3 + FXL__FAST30)) >> 45) == 0 &&
        (uint64_t)(cw64 - FXL__IN_W) < (uint64_t)(((int64_t)1 << 30) - FXL__IN_W)) {
        /* outside the box, FXL__IN_W <= cw < 2^30 (w > 0): c < -w exactly when c + cw is
         * negative, c > w when it exceeds 2 cw, either when c + cw read as uint64 exceeds
         * 2 cw; the guard band as fxl__outcode tests it: the same bits */
        const uint64_t ux = (uint64_t)(cx64 + cw64), uy = (uint64_t)(cy64 + cw64), uz = (uint64_t)(cz64 + cw64);
        unsigned oc = 0u;
        if (ux > w2)
            oc = (int64_t)ux < 0 ? FXL__OC_LEFT : FXL__OC_RIGHT;
        if (uy > w2)
            oc |= (int64_t)uy < 0 ? FXL__OC_BOTTOM : FXL__OC_TOP;
        if (uz > w2)
            oc |= (int64_t)uz < 0 ? FXL__OC_NEAR : FXL__OC_FAR;
        if ((oc & (FXL__OC_LEFT | FXL__OC_RIGHT)) && (cx64 < 0 ? -cx64 : cx64) * pc->tw > cw64 * pc->gw)
            oc |= FXL__OC_GUARD;
        if ((oc & (FXL__OC_BOTTOM | FXL__OC_TOP)) && (cy64 < 0 ? -cy64 : cy64) * pc->th > cw64 * pc->gh)
            oc |= FXL__OC_GUARD;
        v->cw = (int32_t)cw64;
        if (!(oc & FXL__OC_CLIP)) {
            /* fxl__project_fast, whose tests of w cannot act: w24 > 0 (fxl__project_in) */
            fxl__project_guard(v, fxl__asr64(o0 + 32, 6), fxl__asr64(o1 + 32, 6), fxl__asr64(o3 + 32, 6),
                               (int32_t)cz64, (int32_t)cw64, pc);
        } else {
            v->sx = (int32_t)cx64;   /* never drawn: keeps its clip coordinates for the clipper */
            v->sy = (int32_t)cy64;
            v->sz = (int32_t)cz64;
        }
        return oc;
    }
    if ((((uint64_t)(o0 + FXL__FAST30) | (uint64_t)(o1 + FXL__FAST30) | (uint64_t)(o2 + FXL__FAST30) |
          (uint64_t)(o3 + FXL__FAST30)) >> 45) == 0) {
        const int32_t cx = (int32_t)cx64, cy = (int32_t)cy64, cz = (int32_t)cz64, cw = (int32_t)cw64;
        /* 0 exactly inside the box (the guard bit comes only with a LEFT, RIGHT, BOTTOM or
         * TOP one) */
        const unsigned oc = fxl__outcode64(cx64, cy64, cz64, cw64, pc);
        v->cw = cw;
        if (oc == 0u && cw >= FXL__IN_W) {
            fxl__project_in(v, fxl__asr64(o0 + 32, 6), fxl__asr64(o1 + 32, 6),
                            fxl__asr64(o3 + 32, 6), cz, cw, pc);
        } else if (!(oc & FXL__OC_CLIP)) {
            fxl__project_fast(v, fxl__asr64(o0 + 32, 6), fxl__asr64(o1 + 32, 6),
                              fxl__asr64(o3 + 32, 6), cz, cw, pc);
        } else {
            v->sx = cx;   /* never drawn: keeps its clip coordinates for the clipper */
            v->sy = cy;
            v->sz = cz;
        }
        return oc;
    } else {
        int64_t o[4];
        o[0] = o0; o[1] = o1; o[2] = o2; o[3] = o3;
        fxl__vertex_general(f, v, o);
        return v->clip;
    }
}

/* The loop of fxl__verts_plain, for per-vertex colours (percolor: colors) or one colour (c0).
 * The q24 matrix's linear part is multiplied as 64-bit values, with no sign extension per
 * product: |m| < 2^31 (fxl__mm24) and |q16| <= 2^31 give fxl__row30_24's 32 x 32-bit
 * products exactly (< 2^62). It is read from m in the loop and the translation, already
 * times 2^6 (|t| < 2^45: < 2^51), from a local copy through a pointer the compiler cannot
 * see through (FXL__OPAQUE): both as memory operands of the products and sums, which cost
 * no instruction of their own, instead of values held in registers (copied into locals,
 * gcc spilled them to the stack and reloaded each by an instruction of its own). The
 * colour is read after the vertex's stores (which could alias it), so it is not held in a
 * register across them. Colour and outcode are stored last, side by
 * side: on little-endian hosts with gcc or clang as one word (r, g, b, clip at increasing
 * addresses: a byte swap of c << 8). */
FXL__INLINE void fxl__verts_plain_loop(const fxl__frame_t *f, const int64_t *m, const q16_vec3_t *pos,
                                       const fxl_color_t *colors, fxl_color_t c0, fxl_vertex_t *v,
                                       uint32_t nv, const int percolor)
{
    fxl__pconst_t pc;
    int64_t t[4];
    const int64_t *tp = t;
    uint32_t i;
    int k;
    fxl__pconst(f, &pc);
    FXL__OPAQUE(pc.zh);   /* one multiply per depth, not a constant's shifts and subtraction */
    for (k = 0; k < 4; k++)
        t[k] = m[12 + k] * 64;
    FXL__OPAQUE(tp);
    for (i = 0; i < nv; i++) {
        fxl_vertex_t *const vi = v + i;
        const int64_t x = pos[i].x, y = pos[i].y, z = pos[i].z;
        fxl_color_t cc;
        unsigned oc = fxl__vertex_q30(
            f, vi,
            fxl__asr64(m[0] * x, 10) + fxl__asr64(m[4] * y, 10) + fxl__asr64(m[8] * z, 10) + tp[0],
            fxl__asr64(m[1] * x, 10) + fxl__asr64(m[5] * y, 10) + fxl__asr64(m[9] * z, 10) + tp[1],
            fxl__asr64(m[2] * x, 10) + fxl__asr64(m[6] * y, 10) + fxl__asr64(m[10] * z, 10) + tp[2],
            fxl__asr64(m[3] * x, 10) + fxl__asr64(m[7] * y, 10) + fxl__asr64(m[11] * z, 10) + tp[3], &pc);
        cc = percolor ? colors[i] : c0;
#if defined(__GNUC__) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
        {
            uint32_t wd = __builtin_bswap32((uint32_t)cc << 8) | ((uint32_t)oc << 24);
            memcpy(&vi->r, &wd, 4);
        }
#else
        vi->r = FXL_RED(cc);
        vi->g = FXL_GREEN(cc);
        vi->b = FXL_BLUE(cc);
        vi->clip = (uint8_t)oc;
#endif
    }
}

/* Its copies for per-vertex colours and for one colour: functions of their own, so that the
 * loop keeps its pointers and constants in registers (inlined into fxl_render_frame, they
 * were spilled to the stack). */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void fxl__verts_plain_c(const fxl__frame_t *f, const int64_t *m, const q16_vec3_t *pos,
                               const fxl_color_t *colors, fxl_vertex_t *v, uint32_t nv)
{
    fxl__verts_plain_loop(f, m, pos, colors, 0, v, nv, 1);
}
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void fxl__verts_plain_1(const fxl__frame_t *f, const int64_t *m, const q16_vec3_t *pos,
                               fxl_color_t c0, fxl_vertex_t *v, uint32_t nv)
{
    fxl__verts_plain_loop(f, m, pos, NULL, c0, v, nv, 0);
}

/* The vertex loop of an object that needs neither normals, skinning nor texture coordinates,
 * under the q24 transform (xm->hp): the general loop's values with its per-vertex tests and
 * most of its live state gone. */
FXL__INLINE void fxl__verts_plain(const fxl__frame_t *f, const int64_t *m, const q16_vec3_t *pos,
                                  const fxl_color_t *colors, fxl_color_t c0, fxl_vertex_t *v, uint32_t nv)
{
    if (colors)
        fxl__verts_plain_c(f, m, pos, colors, v, nv);
    else
        fxl__verts_plain_1(f, m, pos, c0, v, nv);
}
#endif

/* ------------------------------------------------------------------ lighting */
#if FXL_LIGHTING
static const q16_vec3_t fxl__zero3 = { 0, 0, 0 };
/* Unit vector along (x, y, z) (any scale), within 2^-16 per component. The vector is scaled
 * so its largest component is in [2^22, 2^23): the squared length then fits 2^48, its integer
 * square root (Newton, from a power-of-two seed above it) 2^24, and c * 2^16 / |v| is exact
 * to rounding. The zero vector stays zero. */
static q16_vec3_t fxl__normalize64(int64_t x, int64_t y, int64_t z)
{
    uint64_t m = 0, a, s2, rt, nx;
    int b, s;
    q16_vec3_t o;
    a = x < 0 ? (uint64_t)-x : (uint64_t)x; if (a > m) m = a;
    a = y < 0 ? (uint64_t)-y : (uint64_t)y; if (a > m) m = a;
    a = z < 0 ? (uint64_t)-z : (uint64_t)z; if (a > m) m = a;
    if (m == 0)
        return q16_vec3(0, 0, 0);
    b = fxl__bitlen64(m);
    s = b - 23;
    if (s > 0) {
        x = fxl__asr64(x, (unsigned)s); y = fxl__asr64(y, (unsigned)s); z = fxl__asr64(z, (unsigned)s);
    } else if (s < 0) {
        x *= (int64_t)1 << -s; y *= (int64_t)1 << -s; z *= (int64_t)1 << -s;
    }
    s2 = (uint64_t)(x * x) + (uint64_t)(y * y) + (uint64_t)(z * z);
    rt = (uint64_t)1 << ((fxl__bitlen64(s2) + 1) / 2);
    for (;;) {
        nx = (rt + FXL__UDIV64(s2, rt)) / 2;
        if (nx >= rt)
            break;
        rt = nx;
    }
    if (rt == 0)
        rt = 1;
    o.x = (q16_t)FXL__SDIV64(x * 65536 + (x >= 0 ? (int64_t)rt / 2 : -(int64_t)rt / 2), rt);
    o.y = (q16_t)FXL__SDIV64(y * 65536 + (y >= 0 ? (int64_t)rt / 2 : -(int64_t)rt / 2), rt);
    o.z = (q16_t)FXL__SDIV64(z * 65536 + (z >= 0 ? (int64_t)rt / 2 : -(int64_t)rt / 2), rt);
    return o;
}

/* Dot product of two unit vectors (|components| <= 2^16 + 2): exact, then rounded. */
static inline q16_t fxl__dot_unit(q16_vec3_t a, q16_vec3_t b)
{
    int64_t d = FXL__MUL32(a.x, b.x) + FXL__MUL32(a.y, b.y) + FXL__MUL32(a.z, b.z);
    return (q16_t)fxl__asr64(d + 32768, 16);
}

#if FXL_SPECULAR
static q16_t fxl__powi(q16_t b, unsigned e)
{
    q16_t r = Q16_ONE;
    while (e) {
        if (e & 1u)
            r = q16_mul(r, b);
        b = q16_mul(b, b);
        e >>= 1;
    }
    return r;
}
#endif
#endif

/* ------------------------------------------------------------------ binning */
/* Zero-area and backface culling, the triangle's row and column range, and its record in
 * the bucket of its first band. a, b, c are vertices i0, i1, i2 of the buffer, projected:
 * |sx|, |sy| <= 2^21, so differences fit 32 bits and the doubled area 2^44. room: the caller
 * knows the record buffer has room (no test of the count). */
FXL__INLINE void fxl__emit_v(fxl__frame_t *f, const fxl_vertex_t *a, const fxl_vertex_t *b,
                             const fxl_vertex_t *c, uint32_t i0, uint32_t i1, uint32_t i2,
                             const int onebucket, const int room)
{
    fxl_renderer_t *r = f->r;
    int32_t ax = a->sx, ay = a->sy, bx = b->sx, by = b->sy, cx = c->sx, cy = c->sy;
#if defined(__OPTIMIZE_SIZE__)   /* the same products, as 32 x 32 bits */
    int64_t area = FXL__MUL32(bx - ax, cy - ay) - FXL__MUL32(cx - ax, by - ay);
#else
    int64_t area = (int64_t)(bx - ax) * (cy - ay) - (int64_t)(cx - ax) * (by - ay);
#endif
    uint32_t tmp, k, n;
    int32_t t32, xmin, xmax, y0, y1, x0, x1;
    fxl_tri_t *t;
    if (area == 0) {
        r->stats.tris_culled_zero_area++;
        return;
    }
    /* area < 0: counter-clockwise in NDC (y up), clockwise on screen: front */
#if FXL__PLAIN
    if ((area ^ f->cull_x) > f->cull_lim) {
#else
    if (area < 0 ? f->drop_neg : f->drop_pos) {
#endif
        r->stats.tris_culled_backface++;
        return;
    }
#if FXL__PLAIN
    xmin = ax < bx ? ax : bx;   /* before the sort here: fewer values live across it */
    xmax = ax < bx ? bx : ax;
    if (cx < xmin) xmin = cx;
    if (cx > xmax) xmax = cx;
    /* vertices by screen y (a stable sorting network on (y, vertex)); their indices from
     * the addresses afterwards (a, b, c are vertices i0, i1, i2 of the buffer), so that the
     * indices need no registers until the record is written */
    {
        const fxl_vertex_t *tv;
        (void)tmp;   /* i0, i1, i2 are not read before they are set below */
        if (by < ay) { t32 = ay; ay = by; by = t32; tv = a; a = b; b = tv; }
        if (cy < by) { t32 = by; by = cy; cy = t32; tv = b; b = c; c = tv; }
        if (by < ay) { t32 = ay; ay = by; by = t32; tv = a; a = b; b = tv; }
        i0 = (uint32_t)(a - f->verts);
        i1 = (uint32_t)(b - f->verts);
        i2 = (uint32_t)(c - f->verts);
    }
#else
    /* vertices by screen y (a stable sorting network on (y, index)) */
    if (by < ay) { t32 = ay; ay = by; by = t32; tmp = i0; i0 = i1; i1 = tmp; }
    if (cy < by) { t32 = by; by = cy; cy = t32; tmp = i1; i1 = i2; i2 = tmp; }
    if (by < ay) { t32 = ay; ay = by; by = t32; tmp = i0; i0 = i1; i1 = tmp; }
    xmin = ax < bx ? ax : bx;
    xmax = ax < bx ? bx : ax;
    if (cx < xmin) xmin = cx;
    if (cx > xmax) xmax = cx;
#endif
    /* Rows whose centre is in [ymin, ymax), columns whose centre is in [xmin, xmax), in
     * internal units (|value| < 2^23, so 32 bits): ceil((t - HI) / SI) with SI = 2^SIB is
     * (t - HI + SI - 1) >> SIB = (t + HI - 1) >> SIB. */
    y0 = fxl__asr32(ay * FXL__K + (int32_t)FXL__HI - 1, FXL__SIB);
    y1 = fxl__asr32(cy * FXL__K + (int32_t)FXL__HI - 1, FXL__SIB);
    x0 = fxl__asr32(xmin * FXL__K + (int32_t)FXL__HI - 1, FXL__SIB);
    x1 = fxl__asr32(xmax * FXL__K + (int32_t)FXL__HI - 1, FXL__SIB);
    if (y0 < 0) y0 = 0;
    if (x0 < 0) x0 = 0;
#if FXL__PLAIN
    if (y1 > f->th) y1 = f->th;
    if (x1 > f->tw) x1 = f->tw;
#else
    if (y1 > r->target.height) y1 = r->target.height;
    if (x1 > r->target.width) x1 = r->target.width;
#endif
    if (y0 >= y1 || x0 >= x1) {
        r->stats.tris_culled_zero_area++;
        return;
    }
    n = f->tri_used;
    if (!room && n >= r->tri_cap) {
        r->stats.tris_dropped++;
        f->status = FXL_ERR_TRIS_FULL;
        return;
    }
#if FXL__PLAIN
    t = f->tnext;
    f->tnext = t + 1;
#else
    t = &r->tris[n];
#endif
    t->v[0] = i0; t->v[1] = i1; t->v[2] = i2;
#if FXL__PLAIN && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    {   /* the object and y0, y1 and x0 as two words (0 <= y0 < y1 <= H, 0 <= x0 < x1 <= W) */
        const uint32_t w0 = f->obj32 | (uint32_t)y0 << 16, w1 = (uint32_t)y1 | (uint32_t)x0 << 16;
        memcpy(&t->obj, &w0, 4);
        memcpy(&t->y1, &w1, 4);
        t->x1 = (int16_t)x1;
    }
#else
    t->obj = f->obj;
    t->y0 = (int16_t)y0; t->y1 = (int16_t)y1;
    t->x0 = (int16_t)x0; t->x1 = (int16_t)x1;
#endif
    /* appended to its bucket (one store through the bucket's last link); the list's end is
     * set when the bands begin */
#if FXL_BANDS
#if !FXL__PLAIN   /* 64-bit hosts at -O2: the band walk reads y1 instead (fxl__band_walk) */
    t->band_last = (uint16_t)fxl__udiv(&f->band_div, (uint32_t)y1 - 1u);
#endif
    k = onebucket ? 0u : fxl__udiv(&f->bucket_div, (uint32_t)y0);
#else
    t->band_last = 0;   /* one band, one bucket */
    (void)onebucket;
    k = 0;
#endif
    *f->bt[k] = n;
    f->bt[k] = &t->next;
    f->tri_used = n + 1u;
#if !FXL__PLAIN   /* 64-bit hosts at -O2: the count of records, set once after the objects */
    r->stats.tris_binned++;
#endif
    if (x0 < f->bx0) f->bx0 = x0;
    if (y0 < f->by0) f->by0 = y0;
    if (x1 > f->bx1) f->bx1 = x1;
    if (y1 > f->by1) f->by1 = y1;
}

#if FXL_CLIP || !FXL__FAST
/* The same for buffer indices (the clipper's polygons). */
static void fxl__emit(fxl__frame_t *f, uint32_t i0, uint32_t i1, uint32_t i2)
{
    const fxl_vertex_t *v = f->r->verts;
    fxl__emit_v(f, &v[i0], &v[i1], &v[i2], i0, i1, i2, 0, 0);
}
#endif

/* ------------------------------------------------------------------ clipping */
#if FXL_CLIP
/* Clip coordinates of mesh vertex i of the current object, skinned as fxl__do_object
 * skins it (the position does not depend on the normal). */
static void fxl__clip_coords(const fxl__frame_t *f, uint32_t i, q16_t *c)
{
    int64_t o[4];
    int k;
    q16_vec3_t p = f->o->mesh->positions[i];
#if FXL_SKINNING
    if (f->o->skin)
        p = fxl_skin_vertex_raw(f->o->skin->bones, &f->o->skin->weights[i], p, NULL, NULL);
#endif
#if defined(__OPTIMIZE_SIZE__)
    (void)k;
    fxl__clip_p(f, FXL_SKINNING ? &p : &f->o->mesh->positions[i], o, c);
#else
    fxl__xform(&f->xm, p, o);
    for (k = 0; k < 4; k++)
        c[k] = fxl__clip16(o[k]);
#endif
}

/* A vertex of the polygon being clipped: its clip coordinates and its index in the buffer. */
typedef struct {
    q16_t c[4];
    uint32_t i;
} fxl__pv_t;

/* Built for size, one copy for every coordinate and attribute (gcc would inline it at each). */
#if defined(__GNUC__) && defined(__OPTIMIZE_SIZE__)
__attribute__((noinline))
#endif
static int32_t fxl__lerp30(int32_t a, int32_t b, int64_t t)
{
    int64_t d = (int64_t)b - a;             /* < 2^32; t <= 2^30: product < 2^62 */
    return fxl__sat32((int64_t)a + fxl__asr64(d * t + (1 << 29), 30));
}

/* New vertex o on the segment from inside vertex a (da >= 0) to outside b (db < 0). Always
 * computed from the inside end, so an edge shared by two triangles clips identically. */
static int fxl__intersect(fxl__frame_t *f, const fxl__pv_t *a, const fxl__pv_t *b, int64_t da,
                          int64_t db, fxl__pv_t *o)
{
    fxl_renderer_t *r = f->r;
    fxl_vertex_t *n;
    int64_t num = da, den = da - db, t;
    int k;
    if (f->vert_used >= r->vert_cap)
        return -1;
    while (den >= ((int64_t)1 << 32)) {
        num >>= 1;
        den >>= 1;
    }
    t = den > 0 ? FXL__SDIV64(num << 30, den) : 0;   /* num <= den < 2^32 */
    for (k = 0; k < 4; k++)
        o->c[k] = fxl__lerp30(a->c[k], b->c[k], t);
    n = &r->verts[f->vert_used];
    /* until fxl__clip_tri projects it, the new vertex keeps its clip x, y, z in sx, sy, sz;
     * its outcode is not needed (the planes are tested by distance) */
    n->sx = o->c[0];
    n->sy = o->c[1];
    n->sz = o->c[2];
    n->cw = o->c[3];
#if FXL_TEXTURE
    if (f->mat->texture) {   /* only a textured material sets and reads u, v */
        n->u = fxl__lerp30(r->verts[a->i].u, r->verts[b->i].u, t);
        n->v = fxl__lerp30(r->verts[a->i].v, r->verts[b->i].v, t);
    }
#endif
#if FXL_GOURAUD   /* else every triangle is drawn in its material's colour */
    n->r = (uint8_t)fxl__lerp30(r->verts[a->i].r, r->verts[b->i].r, t);
    n->g = (uint8_t)fxl__lerp30(r->verts[a->i].g, r->verts[b->i].g, t);
    n->b = (uint8_t)fxl__lerp30(r->verts[a->i].b, r->verts[b->i].b, t);
#endif
    o->i = f->vert_used++;
    return 0;
}

/* The triangle clipped against near, far and the four guard-band planes in turn (a plane no
 * vertex is outside leaves the polygon as it is), then drawn as a fan. */
FXL__OWN_FN
static void fxl__clip_tri(fxl__frame_t *f, uint32_t i0, uint32_t i1, uint32_t i2)
{
    fxl_renderer_t *r = f->r;
    fxl__pv_t pv[2][FXL__POLY_MAX + 3];
    int64_t d[FXL__POLY_MAX + 3];
    int n = 3, p, k, cur = 0;
    uint32_t first_new = f->vert_used;
    pv[0][0].i = i0;
    pv[0][1].i = i1;
    pv[0][2].i = i2;
    for (k = 0; k < 3; k++) {
        fxl__pv_t *q = &pv[0][k];
#if defined(__OPTIMIZE_SIZE__)
        /* built for size, every vertex's rebuilt: a vertex with a CLIP bit holds the same
         * values (fxl__vertex_general stored them from the same fxl__clip_p) */
        fxl__clip_coords(f, q->i - f->base, q->c);
#else
        const fxl_vertex_t *v = &r->verts[q->i];
        if (v->clip & FXL__OC_CLIP) {
            q->c[0] = v->sx; q->c[1] = v->sy; q->c[2] = v->sz; q->c[3] = v->cw;
        } else {
            fxl__clip_coords(f, q->i - f->base, q->c);   /* sx, sy, sz are screen values */
        }
#endif
    }
    for (p = 0; p < 6 && n >= 3; p++) {
        const fxl__pv_t *in = pv[cur];
        fxl__pv_t *out = pv[cur ^ 1];
        int m = 0, any_out = 0;
        for (k = 0; k < n; k++) {
            d[k] = fxl__plane_dist(f, p, in[k].c);
            any_out |= d[k] < 0;
        }
#if !defined(__OPTIMIZE_SIZE__)   /* built for size, the copy below leaves it as it is */
        if (!any_out)
            continue;
#else
        (void)any_out;
#endif
        for (k = 0; k < n; k++) {
            int k2 = k + 1 == n ? 0 : k + 1;
            if (d[k] >= 0)
                out[m++] = in[k];
            if ((d[k] >= 0) != (d[k2] >= 0)) {
                int a = d[k] >= 0 ? k : k2, b = d[k] >= 0 ? k2 : k;
                if (fxl__intersect(f, &in[a], &in[b], d[a], d[b], &out[m++]) != 0) {
                    r->stats.tris_dropped++;
                    f->status = FXL_ERR_VERTS_FULL;
                    return;
                }
            }
        }
        n = m;
        cur ^= 1;
    }
    if (n < 3)
        return;
    for (k = (int)first_new; k < (int)f->vert_used; k++)
        fxl__project(f, &r->verts[k]);
    for (k = 1; k + 1 < n; k++)
        fxl__emit(f, pv[cur][0].i, pv[cur][k].i, pv[cur][k + 1].i);
}
#endif

/* ------------------------------------------------------------------ objects */
#if FXL_CULL_OBJECTS
static inline uint32_t fxl__abs32u(int32_t v) { return v < 0 ? 0u - (uint32_t)v : (uint32_t)v; }
static int fxl__sphere_culled(const fxl__frame_t *f, const q16_mat4_t *view, const fxl_object_t *o)
{
    const q16_t *P = f->scene->camera.proj.m;
    const fxl_mesh_t *mesh = o->mesh;
    q16_mat4_t mv;
    q16_t cx, cy, cz;
    uint64_t scale2 = 0;
    uint32_t scale, e;
    uint64_t rad;
    int c, p;
    /* The test in view space: view * model rounded once to q16 (the camera's and the
     * object's translations cancel there, however far both are from the world's origin),
     * the frustum's planes from the projection alone, whose coefficients are exact. */
    q16_mat4_mul(&mv, view, &o->model);
    cx = fxl__row(mv.m, 0, mesh->bound_center.x, mesh->bound_center.y, mesh->bound_center.z);
    cy = fxl__row(mv.m, 1, mesh->bound_center.x, mesh->bound_center.y, mesh->bound_center.z);
    cz = fxl__row(mv.m, 2, mesh->bound_center.x, mesh->bound_center.y, mesh->bound_center.z);
    for (c = 0; c < 3; c++) {
        uint64_t s = 0;
        int k;
        for (k = 0; k < 3; k++)
            s += (uint64_t)((int64_t)mv.m[c * 4 + k] * mv.m[c * 4 + k]) >> 2;
        if (s > scale2)
            scale2 = s;
    }
    scale = q16_isqrt64(scale2, NULL);                      /* Q15 */
    rad = ((uint64_t)(uint32_t)mesh->bound_radius * scale) >> 15;   /* Q16, < 2^48 */
    rad += 2;
    if (rad > ((uint64_t)1 << 40))
        rad = (uint64_t)1 << 40;
    /* what rounding view * model to q16 can move the centre by, in q16 units: each
     * coefficient by half a unit (|c| / 2^17 for the three, a half for the translation),
     * and the row's own rounding; the same for the three coordinates */
    e = (fxl__abs32u(mesh->bound_center.x) >> 17) + (fxl__abs32u(mesh->bound_center.y) >> 17) +
        (fxl__abs32u(mesh->bound_center.z) >> 17) + 3;
    /* Planes row3 +- row_i of P in view space, (a, b, c, d) Q16, halved so that every
     * product below stays under 2^62. */
    for (p = 0; p < 6; p++) {
        int i = p >> 1, sgn = (p & 1) ? -1 : 1;
        int64_t a = fxl__asr64((int64_t)P[3] + sgn * (int64_t)P[i], 1);
        int64_t b = fxl__asr64((int64_t)P[7] + sgn * (int64_t)P[4 + i], 1);
        int64_t cc = fxl__asr64((int64_t)P[11] + sgn * (int64_t)P[8 + i], 1);
        int64_t d = fxl__asr64((int64_t)P[15] + sgn * (int64_t)P[12 + i], 1);
        /* dist in Q15 (of the halved plane): terms < 2^46 */
        int64_t dist = fxl__asr64(a * cx, 17) + fxl__asr64(b * cy, 17) + fxl__asr64(cc * cz, 17) +
                       fxl__asr64(d, 1);
        uint64_t n2 = (uint64_t)(a * a) + (uint64_t)(b * b) + (uint64_t)(cc * cc);   /* < 2^64 */
        uint64_t nrm = q16_isqrt64(n2, NULL);               /* |normal| of the halved plane, Q16 */
        /* the centre's error times the plane's coefficients, in Q15, plus the floors */
        const uint64_t err = ((uint64_t)((a < 0 ? -a : a) + (b < 0 ? -b : b) + (cc < 0 ? -cc : cc)) *
                              e >> 17) + 4u;
        uint64_t lim;
        if (nrm > ((uint64_t)1 << 36))
            nrm = (uint64_t)1 << 36;
        /* the radius times |normal| (twice what the Q15 distance needs: a margin), exactly:
         * a far plane of a large far / near ratio has a normal of a few Q16 units, which a
         * product of truncated factors would make 0 (culling objects that reach into the
         * frustum); both partial products < 2^61 */
        lim = (rad >> 16) * nrm + (((rad & 0xFFFFu) * nrm) >> 16);
        if (dist < 0 && (uint64_t)(-dist) > lim + err)
            return 1;
    }
    return 0;
}
#endif

/* The limits of a q24 composite: elements of the linear part and w row below 2^31, of the
 * translation below 2^45. */
static int fxl__in24(int64_t v, int c)
{
    const int64_t lim = (int64_t)1 << (c < 3 ? 31 : 45);
    return v < lim && v > -lim;
}

/* out = a * b (column-major 4x4, 64-bit elements: a's q16, b's below 2^45), each product
 * shifted right by 2, each sum rounded and shifted right by sh. Returns 0 when a product
 * could pass 2^62 (|a| below 2^17 takes any b, below 2^24 a b up to 2^38, else up to 2^31:
 * two q16 matrices always pass) or an element of the result leaves fxl__in24's limits. */
static int fxl__mm24(const int64_t *a, const int64_t *b, int64_t *out, unsigned sh)
{
    int r, c, k;
    uint64_t m = 0, lim;
    for (k = 0; k < 16; k++)
        m |= (uint64_t)(a[k] < 0 ? -a[k] : a[k]);
    lim = (m >> 17) == 0 ? (uint64_t)1 << 45 : (m >> 24) == 0 ? (uint64_t)1 << 38 : (uint64_t)1 << 31;
    for (k = 0; k < 16; k++)
        if ((uint64_t)(b[k] < 0 ? -b[k] : b[k]) > lim)
            return 0;
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++) {
            int64_t sum = 0;
            for (k = 0; k < 4; k++)
                sum += fxl__asr64(a[k * 4 + r] * b[c * 4 + k], 2);
            out[c * 4 + r] = fxl__asr64(sum + ((int64_t)1 << (sh - 1)), sh);
            if (!fxl__in24(out[c * 4 + r], c))
                return 0;
        }
    return 1;
}

/* An object's composite proj * view * model (xm->hp, mvp24; mvp when not hp), formed as
 * proj * (view * model): view * model is exact before its one rounding, so the camera's and
 * the object's translations cancel there however far both are from the world's origin
 * (rounding proj * view first, its linear part's error times the model's translation moved
 * vertices by tenths of a pixel 12,000 units out, and its q16 translation saturated from
 * 32,768 units over the projection's scale). In q24 (hp = 1; the q16 product loses up to
 * 2^-17 per element, which near a 5 cm near plane moves a vertex by ~0.1 px): view * model
 * (q16 products, Q30 sums to Q24), then proj times that (Q38 sums to Q24). Where an element
 * leaves q24's limits (a linear part of 128 or more, a translation of 2^21 units), the q16
 * products in the same order. */
static void fxl__composite(const q16_mat4_t *P, const q16_mat4_t *V, const q16_mat4_t *M, fxl__xfm_t *xm)
{
    int64_t a[16], b[16], vm[16];
    int k;
    for (k = 0; k < 16; k++) {
        a[k] = V->m[k];
        b[k] = M->m[k];
    }
    xm->hp = fxl__mm24(a, b, vm, 6);
    for (k = 0; k < 16; k++)
        a[k] = P->m[k];
    if (xm->hp)
        xm->hp = fxl__mm24(a, vm, xm->mvp24, 14);
    if (!xm->hp) {
        q16_mat4_t t;
        q16_mat4_mul(&t, V, M);
        q16_mat4_mul(&xm->mvp, P, &t);
    }
}

#if FXL_LIGHTING
/* How an object's normals reach view space. General: nm is the cofactor matrix of the upper
 * 3x3 A of view * model (row-major, = det A * inverse transpose, sign-corrected, scaled to
 * |elements| < 2^30), and each transformed normal is normalized. Fast (A = s R with R
 * orthogonal: a rotation, maybe mirrored, times a uniform scale): the inverse transpose is
 * A / s^2, so n_view = (A / s) n is already unit for a unit n; n14 holds A / s in Q14 and a
 * normal costs 9 32-bit products: |n14 elements| <= 2^14 (1 + 2^-13) and |n| <= 2^16 (1 +
 * 2^-13) bound each product by 2^30 (1 + 2^-12), and a row's sum by |row| |n| (Cauchy-
 * Schwarz) < 2^31. */
typedef struct {
    int32_t nm[9];
    int32_t n14[9];
    int fast;
} fxl__nrm_t;

/* Gram-matrix tolerance of the fast path: |a_i . a_j - s^2 delta_ij| <= s^2 2^-14 for the
 * columns a_i of A. With the unit test below (|n|^2 within 2^-13) and the Q14 rounding of
 * A / s, |n_view| is within 2^-12 of 1: n.l is off by less than 1/30 colour level. */
static void fxl__normal_fast(fxl__nrm_t *nt, const q16_t *a)
{
    int64_t g[3][3], lim, s, s2;
    int i, j, k;
    nt->fast = 0;
    for (k = 0; k < 12; k++)
        if ((k & 3) != 3 && (a[k] >= (1 << 24) || a[k] <= -(1 << 24)))
            return;   /* an element >= 256: the Gram sums below would exceed 2^50 */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)   /* Q32, |terms| < 2^48 */
            g[i][j] = (int64_t)a[i * 4] * a[j * 4] + (int64_t)a[i * 4 + 1] * a[j * 4 + 1] +
                      (int64_t)a[i * 4 + 2] * a[j * 4 + 2];
    s2 = g[0][0];
    if (s2 < ((int64_t)1 << 24))
        return;   /* scale below 1/16: too few bits for the tolerance */
    lim = s2 >> 14;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            int64_t e = g[i][j] - (i == j ? s2 : 0);
            if (e > lim || e < -lim)
                return;
        }
    s = (int64_t)q16_isqrt64((uint64_t)s2, NULL);   /* Q16, >= 2^12 */
    s = FXL__SDIV64((int64_t)1 << 44, s);       /* 2^28 / s in Q16, < 2^32 */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)   /* row i, column j: A(i, j) = a[j * 4 + i]; < 2^56 */
            nt->n14[i * 3 + j] = (int32_t)fxl__asr64((int64_t)a[j * 4 + i] * s + ((int64_t)1 << 29), 30);
    nt->fast = 1;
}

/* nm n normalized (|terms| < 2^61). */
static q16_vec3_t fxl__normal_slow(const int32_t *nm, q16_vec3_t n)
{
    int64_t e[3];
    int k;
    for (k = 0; k < 3; k++, nm += 3)
        e[k] = (int64_t)nm[0] * n.x + (int64_t)nm[1] * n.y + (int64_t)nm[2] * n.z;
    return fxl__normalize64(e[0], e[1], e[2]);
}

/* The view-space unit normal of object normal n. */
FXL__INLINE q16_vec3_t fxl__eye_normal(const fxl__nrm_t *nt, q16_vec3_t n)
{
    const int32_t *m;
    uint32_t ax = n.x < 0 ? 0u - (uint32_t)n.x : (uint32_t)n.x;
    uint32_t ay = n.y < 0 ? 0u - (uint32_t)n.y : (uint32_t)n.y;
    uint32_t az = n.z < 0 ? 0u - (uint32_t)n.z : (uint32_t)n.z;
    if (nt->fast && (ax | ay | az) < (1u << 17)) {
        /* |n|^2 in Q28 from the components in Q14 (each < 2^15: the sum fits 32 bits),
         * within 2^-13 of 1 (the Q14 truncation only makes the test stricter) */
        uint32_t d2 = (ax >> 2) * (ax >> 2) + (ay >> 2) * (ay >> 2) + (az >> 2) * (az >> 2);
        if (d2 - ((1u << 28) - (1u << 15)) <= (1u << 16)) {
            q16_vec3_t o;
            m = nt->n14;
            o.x = fxl__asr32(m[0] * n.x + m[1] * n.y + m[2] * n.z + 8192, 14);
            o.y = fxl__asr32(m[3] * n.x + m[4] * n.y + m[5] * n.z + 8192, 14);
            o.z = fxl__asr32(m[6] * n.x + m[7] * n.y + m[8] * n.z + 8192, 14);
            return o;
        }
    }
    return fxl__normal_slow(nt->nm, n);
}

#if FXL_SPECULAR
/* The specular term of a lit vertex at object point p with view-space unit normal n, added
 * to the 8.8 colour (lr, lg, lb): per light that reaches the vertex (n.l > 0), (n.h)^shininess
 * (or (r.e)^shininess, FXL_SPECULAR_PHONG) times the light and the specular colour. Out of
 * the vertex loop: a material without specular never comes here. */
static void fxl__specular(const fxl__frame_t *f, const q16_mat4_t *mv, const fxl_material_t *mat,
                          q16_vec3_t p, q16_vec3_t n, int64_t *l)
{
    int64_t sa[3] = { 0, 0, 0 };
    q16_vec3_t eye = q16_vec3(0, 0, 0);
    int have_eye = 0, k, ch;
    for (k = 0; k < f->nlights; k++) {
        q16_vec3_t h;
        q16_t nh, s;
        if (fxl__dot_unit(n, f->light_dir[k]) <= 0)
            continue;
        if (!have_eye) {
            q16_t px = fxl__row(mv->m, 0, p.x, p.y, p.z);
            q16_t py = fxl__row(mv->m, 1, p.x, p.y, p.z);
            q16_t pz = fxl__row(mv->m, 2, p.x, p.y, p.z);
            eye = fxl__normalize64(-(int64_t)px, -(int64_t)py, -(int64_t)pz);
            have_eye = 1;
        }
#if FXL_SPECULAR_PHONG
        /* Phong: the light's direction reflected about n, against the eye */
        h = q16_vec3_reflect(q16_vec3_neg(f->light_dir[k]), n);
        nh = fxl__dot_unit(h, eye);
#else
        h = fxl__normalize64((int64_t)eye.x + f->light_dir[k].x, (int64_t)eye.y + f->light_dir[k].y,
                             (int64_t)eye.z + f->light_dir[k].z);
        nh = fxl__dot_unit(n, h);
#endif
        if (nh > 0) {
            s = fxl__powi(nh, mat->shininess ? mat->shininess : 1u);
            for (ch = 0; ch < 3; ch++)
                sa[ch] += ((int64_t)s * f->light_rgb[k][ch]) >> 16;
        }
    }
    for (ch = 0; ch < 3; ch++)   /* specular channel ch: bits 16, 8, 0 of the colour */
        l[ch] += (sa[ch] * (int64_t)((mat->specular >> (16 - 8 * ch)) & 0xFFu)) >> 8;
}
#endif
#endif

FXL__OWN_FN
static void fxl__do_object(fxl__frame_t *f, const q16_mat4_t *view, const fxl_object_t *o)
{
    fxl_renderer_t *r = f->r;
    const fxl_mesh_t *mesh = o->mesh;
    const fxl_material_t *mat = o->material;
#if FXL__FAST
    fxl__xfm_t xl;
#endif
    const fxl__xfm_t *xm;
    uint32_t base, i, nv = mesh->vertex_count;
    const int shade = mat->state.shade;
    const q16_vec3_t *normals = mesh->normals;
    const fxl_color_t *colors = FXL_GOURAUD && shade != FXL_SHADE_FLAT ? mesh->colors : NULL;
#if FXL_SKINNING
    const fxl_skin_t *skin = o->skin;
#endif
#if FXL_TEXTURE
    const fxl_uv_t *uvs = mesh->uvs;
#endif
#if FXL_LIGHTING
    q16_mat4_t mv;
    fxl__nrm_t nt;
    const int lit = shade == FXL_SHADE_LIT && normals;
#if FXL_SPECULAR
    const int spec = lit && mat->specular != 0;
#endif
#if FXL_TEXTURE
    /* sphere-map coordinates only matter to a textured material */
    const int envmap = shade == FXL_SHADE_ENVMAP && normals && mat->texture;
    const int need_n = lit || envmap;
#else
    const int need_n = lit;
#endif
#endif
#if FXL_TEXTURE
    const int want_uv = mat->texture != NULL;
#endif
    fxl__pconst_t pc;

    if (f->vert_used + nv > r->vert_cap || f->vert_used + nv < f->vert_used) {
        r->stats.tris_dropped += mesh->tri_count;
        f->status = FXL_ERR_VERTS_FULL;
        return;
    }
#if FXL__FAST
    fxl__composite(&f->scene->camera.proj, view, &o->model, &xl);
    xl.sh = 0;
    xl.sh = fxl__clip_shift(f, &xl, o);
    f->xm = xl;   /* for the clipper; the loop below reads the local copy */
    xm = &xl;
#else
    fxl__composite(&f->scene->camera.proj, view, &o->model, &f->xm);   /* f->xm: for the clipper */
    if (!f->xm.hp)   /* the q16 composite where fxl__xform reads it */
        for (i = 0; i < 16; i++)
            f->xm.mvp24[i] = (int64_t)f->xm.mvp.m[i] * (i < 12 ? 1 : 256);
    f->xm.sh = 0;
    f->xm.sh = fxl__clip_shift(f, &f->xm, o);
    xm = &f->xm;  /* no copy: in builds for size, a call to memcpy */
#endif
    f->o = o;
    f->base = f->vert_used;
#if FXL_LIGHTING
    nt.fast = 0;
    if ((shade == FXL_SHADE_LIT || shade == FXL_SHADE_ENVMAP) && normals) {
        /* Normal matrix up to a positive scale: the cofactor matrix of the upper 3x3 of
         * view * model (= det * inverse transpose), sign-corrected, exact in Q32. */
        const q16_t *a;
        int64_t det, big = 0, cof[9];
        int cof_shift = 0;
        q16_mat4_mul(&mv, view, &o->model);
        a = mv.m;
#define A_(rr, cc) ((int64_t)a[(cc) * 4 + (rr)])
        for (i = 0; i < 9; i++) {
            int rr = (int)i / 3, cc = (int)i % 3;
            int r1 = (rr + 1) % 3, r2 = (rr + 2) % 3, c1 = (cc + 1) % 3, c2 = (cc + 2) % 3;
            cof[i] = fxl__asr64(A_(r1, c1) * A_(r2, c2), 2) - fxl__asr64(A_(r1, c2) * A_(r2, c1), 2);
        }
        for (i = 0; i < 9; i++) {
            int64_t m = cof[i] < 0 ? -cof[i] : cof[i];
            if (m > big)
                big = m;
        }
        while ((big >> cof_shift) >= ((int64_t)1 << 30))
            cof_shift++;
        for (i = 0; i < 9; i++)
            nt.nm[i] = (int32_t)fxl__asr64(cof[i], (unsigned)cof_shift);
        /* sign of det = row 0 . cofactors of row 0; terms < 2^61 after the shift */
        det = fxl__asr64(A_(0, 0) * nt.nm[0], 2) + fxl__asr64(A_(0, 1) * nt.nm[1], 2) +
              fxl__asr64(A_(0, 2) * nt.nm[2], 2);
#undef A_
        if (det < 0)
            for (i = 0; i < 9; i++)
                nt.nm[i] = -nt.nm[i];
#if FXL_SKINNING
        if (!skin)   /* skinned normals are blended, not unit: always normalized */
#endif
            fxl__normal_fast(&nt, a);
    }
#else
    (void)view;
    (void)normals;
#endif
    base = f->base;
#if FXL__PLAIN
#if FXL_SKINNING
    if (!skin)
#endif
#if FXL_LIGHTING
    if (!need_n)
#endif
#if FXL_TEXTURE
    if (!want_uv)
#endif
    if (xm->hp && !xm->sh) {
        fxl__verts_plain(f, xm->mvp24, mesh->positions, colors, mat->color, &r->verts[base], nv);
        f->vert_used += nv;
        r->stats.vertices_transformed += nv;
        return;
    }
#endif
    fxl__pconst(f, &pc);
    for (i = 0; i < nv; i++) {
        fxl_vertex_t *v = &r->verts[base + i];
        q16_vec3_t p = mesh->positions[i];
        int64_t o4[4];
#if defined(__OPTIMIZE_SIZE__)
        q16_t c4[4];
#endif
        fxl_color_t cc = colors ? colors[i] : mat->color;
#if FXL_LIGHTING
        q16_vec3_t n_in = need_n ? normals[i] : fxl__zero3;
#endif
        /* A skinned vertex is blended here, straight into the post-transform buffer. */
#if FXL_SKINNING
        if (skin) {   /* the normal is normalized after the normal matrix below */
#if FXL_LIGHTING
            p = fxl_skin_vertex_raw(skin->bones, &skin->weights[i], p, need_n ? &n_in : NULL,
                                    need_n ? &n_in : NULL);
#else
            p = fxl_skin_vertex_raw(skin->bones, &skin->weights[i], p, NULL, NULL);
#endif
        }
#endif
#if defined(__OPTIMIZE_SIZE__)   /* xm is f->xm here */
        (void)xm;
        fxl__clip_p(f, FXL_SKINNING || FXL_LIGHTING ? &p : &mesh->positions[i], o4, c4);
#else
        fxl__xform(xm, p, o4);
#endif
        /* Common case: no saturation (FXL__FAST30); anything else takes fxl__vertex_general, which computes the same
         * values the long way. */
        if (FXL__FAST && (((uint64_t)(o4[0] + FXL__FAST30) | (uint64_t)(o4[1] + FXL__FAST30) |
              (uint64_t)(o4[2] + FXL__FAST30) | (uint64_t)(o4[3] + FXL__FAST30)) >> 45) == 0) {
            int32_t cx = (int32_t)fxl__asr64(o4[0] + 8192, 14), cy = (int32_t)fxl__asr64(o4[1] + 8192, 14);
            int32_t cz = (int32_t)fxl__asr64(o4[2] + 8192, 14), cw = (int32_t)fxl__asr64(o4[3] + 8192, 14);
            /* inside the x, y, z = +-w box (cw within +-2^30 here, so -cw fits): outcode 0
             * without the guard-band test */
            const int in = cx >= -cw && cx <= cw && cy >= -cw && cy <= cw && cz >= -cw && cz <= cw;
            uint8_t oc = in ? 0u : fxl__outcode(f, cx, cy, cz, cw);
            v->cw = cw;
            v->clip = oc;
            if (in && cw >= FXL__IN_W) {
                fxl__project_in(v, fxl__asr64(o4[0] + 32, 6), fxl__asr64(o4[1] + 32, 6),
                                fxl__asr64(o4[3] + 32, 6), cz, cw, &pc);
            } else if (!(oc & FXL__OC_CLIP)) {
                fxl__project_fast(v, fxl__asr64(o4[0] + 32, 6), fxl__asr64(o4[1] + 32, 6),
                                  fxl__asr64(o4[3] + 32, 6), cz, cw, &pc);
            } else {
                v->sx = cx;   /* never drawn: keeps its clip coordinates for the clipper */
                v->sy = cy;
                v->sz = cz;
            }
        } else {
#if defined(__OPTIMIZE_SIZE__)
            fxl__vertex_general(f, v, o4, c4);
#else
            fxl__vertex_general(f, v, o4);
#endif
        }
#if FXL_TEXTURE
        if (want_uv) {   /* only a textured material reads u, v */
            if (uvs) {
                v->u = uvs[i].u;
                v->v = uvs[i].v;
            } else {
                v->u = v->v = 0;
            }
#if FXL_LIGHTING
            if (envmap) {
                /* sphere map: texture coordinates from the eye-space reflection vector */
                q16_vec3_t ep = q16_vec3(fxl__row(mv.m, 0, p.x, p.y, p.z), fxl__row(mv.m, 1, p.x, p.y, p.z),
                                         fxl__row(mv.m, 2, p.x, p.y, p.z));
                fxl_envmap_sphere_uv(ep, fxl__eye_normal(&nt, n_in), &v->u, &v->v);
            }
#endif
        }
#endif
#if FXL_LIGHTING
        if (lit) {
            q16_vec3_t n = fxl__eye_normal(&nt, n_in);
            int64_t l[3];
            int k;
            q16_t cr = (q16_t)FXL_RED(cc) << 8, cg = (q16_t)FXL_GREEN(cc) << 8, cb = (q16_t)FXL_BLUE(cc) << 8;
            l[0] = f->ambient_rgb[0]; l[1] = f->ambient_rgb[1]; l[2] = f->ambient_rgb[2];
            for (k = 0; k < f->nlights; k++) {
                q16_t nl = fxl__dot_unit(n, f->light_dir[k]);
                if (nl <= 0)
                    continue;
                l[0] += FXL__MUL32(nl, f->light_rgb[k][0]) >> 16;
                l[1] += FXL__MUL32(nl, f->light_rgb[k][1]) >> 16;
                l[2] += FXL__MUL32(nl, f->light_rgb[k][2]) >> 16;
            }
            /* colour 8.8 * light Q16 -> 8.8, plus specular colour * s; l < (1 + lights) 2^16
             * fits 32 bits */
            l[0] = FXL__MUL32(cr, l[0]) >> 16;
            l[1] = FXL__MUL32(cg, l[1]) >> 16;
            l[2] = FXL__MUL32(cb, l[2]) >> 16;
#if FXL_SPECULAR
            if (spec)
                fxl__specular(f, &mv, mat, p, n, l);
#endif
            cr = (q16_t)(l[0] > 0xFF00 ? 0xFF00 : l[0]);
            cg = (q16_t)(l[1] > 0xFF00 ? 0xFF00 : l[1]);
            cb = (q16_t)(l[2] > 0xFF00 ? 0xFF00 : l[2]);
            /* 8.8 (at most 0xFF00) rounded to the nearest level */
            v->r = (uint8_t)((cr + 0x80) >> 8);
            v->g = (uint8_t)((cg + 0x80) >> 8);
            v->b = (uint8_t)((cb + 0x80) >> 8);
            continue;
        }
#endif
#if FXL_GOURAUD   /* else no triangle reads a vertex colour */
        v->r = FXL_RED(cc);
        v->g = FXL_GREEN(cc);
        v->b = FXL_BLUE(cc);
#else
        (void)cc;
#endif
    }
    f->vert_used += nv;
    r->stats.vertices_transformed += nv;
}

#if FXL__PLAIN
/* The triangle loop of 64-bit hosts at -O2 from triangle t0 on, with no call in it (so that
 * every register can serve the loop, none has to survive a call): returns the index of the
 * first triangle that needs clipping (fxl__do_tris clips it and resumes), or the count.
 * f is restrict: the loop reaches the records, the vertices and the renderer's counters
 * through pointers read from the frame, never the frame itself (its bucket links may point
 * into f->bh, which the loop only writes through them and never reads through f), so gcc
 * need not reload the frame's fields after each record's stores. */
FXL__INLINE uint32_t fxl__tris_run(fxl__frame_t *restrict f, const fxl_object_t *o, uint32_t base, uint32_t t0,
                                   const int onebucket, const int room)
{
    fxl_renderer_t *r = f->r;
    const fxl_mesh_t *mesh = o->mesh;
    const fxl_vertex_t *vb = r->verts + base;
    const uint32_t nvc = mesh->vertex_count, ntri = mesh->tri_count;
    const uint16_t *ix = mesh->indices + 3u * t0, *const end = mesh->indices + 3u * ntri;
    for (; ix != end; ix += 3) {
        uint32_t a = ix[0], b = ix[1], c = ix[2];
        const fxl_vertex_t *va, *vv, *vc;
        unsigned ca, cb, cc;
        /* a | b | c is at least each of them: below nvc, all three are */
        if ((a | b | c) >= nvc && (a >= nvc || b >= nvc || c >= nvc)) {
            f->status = FXL_ERR_MESH;
            r->stats.tris_dropped++;
            continue;
        }
        va = vb + a; vv = vb + b; vc = vb + c;
        ca = va->clip; cb = vv->clip; cc = vc->clip;
        if ((ca | cb | cc) != 0) {   /* else the common case: all inside the frustum */
            if (ca & cb & cc & FXL__OC_FRUSTUM) {
                r->stats.tris_culled_frustum++;
                continue;
            }
            if ((ca | cb | cc) & FXL__OC_CLIP) {
#if FXL_CLIP
                return (uint32_t)(ix - mesh->indices) / 3u;
#else
                r->stats.tris_culled_frustum++;   /* would need clipping: not drawn */
                continue;
#endif
            }
        }
        fxl__emit_v(f, va, vv, vc, a + base, b + base, c + base, onebucket, room);
    }
    return ntri;
}

/* Its copies for one bucket (every frame of one band: no bucket product) and for several,
 * each also with room (the records left, tri_cap - tri_used, are at least the triangles
 * left, so no record needs the test of the count: fxl__emit_v's room); functions of their
 * own, so that each loop gets its own registers. */
#if defined(__GNUC__)
#define FXL__TRIS_NOINLINE __attribute__((noinline))
#else
#define FXL__TRIS_NOINLINE
#endif
#define FXL__TRIS_RUN(name, one, room) \
    FXL__TRIS_NOINLINE static uint32_t name(fxl__frame_t *restrict f, const fxl_object_t *o, \
                                            uint32_t base, uint32_t t0) \
    { return fxl__tris_run(f, o, base, t0, one, room); }
FXL__TRIS_RUN(fxl__tris_run1, 1, 0)
FXL__TRIS_RUN(fxl__tris_run1r, 1, 1)
FXL__TRIS_RUN(fxl__tris_runb, 0, 0)
FXL__TRIS_RUN(fxl__tris_runbr, 0, 1)
#undef FXL__TRIS_RUN
#undef FXL__TRIS_NOINLINE
#endif

#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
__attribute__((noinline))   /* out of fxl_render_frame: its registers for its own loop */
#endif
static void fxl__do_tris(fxl__frame_t *f, const fxl_object_t *o, uint32_t base)
{
#if FXL__PLAIN
    const fxl_mesh_t *mesh = o->mesh;
    uint32_t t = 0;
#if FXL_BANDS
    const int one = f->bucket_div.m == 0u;   /* one bucket (fxl_render_frame sets m = 0) */
#else
    const int one = 1;
#endif
    f->drop_neg = o->material->state.cull == FXL_CULL_FRONT;
    f->drop_pos = o->material->state.cull == FXL_CULL_BACK;
    /* back: area > 0; front: ~area > -1, that is area < 0; none: never (|area| < 2^45) */
    f->cull_x = f->drop_neg ? -1 : 0;
    f->cull_lim = f->drop_neg ? -1 : f->drop_pos ? 0 : INT64_MAX;
    f->tw = f->r->target.width;   /* the triangle loop's copies (fxl__frame_t) */
    f->th = f->r->target.height;
    f->obj32 = f->obj;
    f->tnext = &f->r->tris[f->tri_used];
    f->verts = f->r->verts;
    for (;;) {
        /* room for every remaining triangle's record (tri_used <= tri_cap): no test per record */
        const int room = mesh->tri_count - t <= f->r->tri_cap - f->tri_used;
        t = one ? (room ? fxl__tris_run1r(f, o, base, t) : fxl__tris_run1(f, o, base, t))
                : (room ? fxl__tris_runbr(f, o, base, t) : fxl__tris_runb(f, o, base, t));
        if (t >= mesh->tri_count)
            break;
#if FXL_CLIP
        const uint16_t *ix = mesh->indices + 3u * t;
        f->r->stats.tris_clipped++;
        fxl__clip_tri(f, ix[0] + base, ix[1] + base, ix[2] + base);
#endif
        t++;
    }
#else
    fxl_renderer_t *r = f->r;
    const fxl_mesh_t *mesh = o->mesh;
    const fxl_vertex_t *vb = r->verts + base;
    const uint16_t *ix = mesh->indices;
    const uint32_t nvc = mesh->vertex_count, ntri = mesh->tri_count;
    uint32_t t;
    f->drop_neg = o->material->state.cull == FXL_CULL_FRONT;
    f->drop_pos = o->material->state.cull == FXL_CULL_BACK;
    for (t = 0; t < ntri; t++, ix += 3) {
        uint32_t a = ix[0], b = ix[1], c = ix[2];
        const fxl_vertex_t *va, *vv, *vc;
        unsigned ca, cb, cc;
        if (a >= nvc || b >= nvc || c >= nvc) {
            f->status = FXL_ERR_MESH;
            r->stats.tris_dropped++;
            continue;
        }
        va = vb + a; vv = vb + b; vc = vb + c;
        ca = va->clip; cb = vv->clip; cc = vc->clip;
        if ((ca | cb | cc) != 0) {   /* else the common case: all inside the frustum */
            if (ca & cb & cc & FXL__OC_FRUSTUM) {
                r->stats.tris_culled_frustum++;
                continue;
            }
            if ((ca | cb | cc) & FXL__OC_CLIP) {
#if FXL_CLIP
                r->stats.tris_clipped++;
                fxl__clip_tri(f, a + base, b + base, c + base);
#else
                r->stats.tris_culled_frustum++;   /* would need clipping: not drawn */
#endif
                continue;
            }
        }
#if FXL__FAST
        fxl__emit_v(f, va, vv, vc, a + base, b + base, c + base, 0, 0);
#else
        fxl__emit(f, a + base, b + base, c + base);
#endif
    }
#endif
}

/* ------------------------------------------------------------------ rectangles */
/* One dirty rectangle and no change tracking: this frame's rectangle is one bounding box of
 * every triangle binned, kept across the objects (fxl_render_frame). */
#define FXL__ONE_RECT (FXL_DIRTY_MAX == 1 && !FXL_TRACK_OBJECTS)

static int fxl__rect_empty(fxl_rect_t a) { return a.w <= 0 || a.h <= 0; }
#if FXL_DIRTY_MAX > 1
static fxl_rect_t fxl__rect_union(fxl_rect_t a, fxl_rect_t b)
{
    fxl_rect_t u;
    int x1 = a.x + a.w > b.x + b.w ? a.x + a.w : b.x + b.w;
    int y1 = a.y + a.h > b.y + b.h ? a.y + a.h : b.y + b.h;
    u.x = a.x < b.x ? a.x : b.x;
    u.y = a.y < b.y ? a.y : b.y;
    u.w = (int16_t)(x1 - u.x);
    u.h = (int16_t)(y1 - u.y);
    return u;
}
static int fxl__rect_overlap(fxl_rect_t a, fxl_rect_t b)
{
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}
static int32_t fxl__area(fxl_rect_t a) { return (int32_t)a.w * a.h; }
#endif

#if FXL_DIRTY_MAX == 1
/* One rectangle: the general merging below always ends in the union (stored field by field:
 * no call to memcpy). a by address: no copy of it to take apart. */
static void fxl__rect_add1(fxl_rect_t *list, uint8_t *count, const fxl_rect_t *a)
{
    int x0 = a->x, y0 = a->y, x1 = a->x + a->w, y1 = a->y + a->h;
    if (a->w <= 0 || a->h <= 0)
        return;
    if (*count) {
        if (list->x < x0) x0 = list->x;
        if (list->y < y0) y0 = list->y;
        if (list->x + list->w > x1) x1 = list->x + list->w;
        if (list->y + list->h > y1) y1 = list->y + list->h;
    }
    list->x = (int16_t)x0;
    list->y = (int16_t)y0;
    list->w = (int16_t)(x1 - x0);
    list->h = (int16_t)(y1 - y0);
    *count = 1;
}
static inline void fxl__rect_add(fxl_rect_t *list, uint8_t *count, fxl_rect_t a)
{
    fxl__rect_add1(list, count, &a);
}
#else
/* Adds a rectangle, keeping the list disjoint and at most FXL_DIRTY_MAX long. */
static void fxl__rect_add(fxl_rect_t *list, uint8_t *count, fxl_rect_t a)
{
    int i, merged = 1;
    if (fxl__rect_empty(a))
        return;
    while (merged) {
        merged = 0;
        for (i = 0; i < *count; i++) {
            if (fxl__rect_overlap(list[i], a)) {
                a = fxl__rect_union(a, list[i]);
                list[i] = list[--*count];
                merged = 1;
                break;
            }
        }
    }
    if (*count < FXL_DIRTY_MAX) {
        list[(*count)++] = a;
        return;
    }
    {
        int best = 0;
        int32_t cost = INT32_MAX;
        fxl_rect_t u;
        for (i = 0; i < *count; i++) {
            int32_t c = fxl__area(fxl__rect_union(list[i], a)) - fxl__area(list[i]);
            if (c < cost) { cost = c; best = i; }
        }
        u = fxl__rect_union(list[best], a);
        list[best] = list[--*count];
        fxl__rect_add(list, count, u);
    }
}
#endif

/* A rectangle made dirty this frame, aligned to the format's pixel packing (GRAY4: pairs of
 * columns; MONO1: pages of 8 rows). */
static void fxl__dirty_add(fxl_renderer_t *r, fxl_rect_t a)
{
    const fxl_target_t *tg = &r->target;
    int x1 = a.x + a.w, y1 = a.y + a.h;
    if (fxl__rect_empty(a))
        return;
    if (FXL__FMT_IS(tg->format, FXL_FMT_MONO1, FXL_ENABLE_MONO1)) {
        a.y = (int16_t)(a.y & ~7);
        y1 = (y1 + 7) & ~7;
        if (y1 > tg->height) y1 = tg->height;
        a.h = (int16_t)(y1 - a.y);
    } else if (FXL__FMT_IS(tg->format, FXL_FMT_GRAY4, FXL_ENABLE_GRAY4)) {
        a.x = (int16_t)(a.x & ~1);
        x1 = (x1 + 1) & ~1;
        if (x1 > tg->width) x1 = tg->width;
        a.w = (int16_t)(x1 - a.x);
    }
    fxl__rect_add(r->dirty, &r->dirty_count, a);
}

#if FXL_TRACK_OBJECTS
/* ------------------------------------------------------------------ change tracking */
/* Two independent 32-bit hashes of everything an object's pixels depend on, except data the
 * scene points to (vertex data, texels, palettes: fxl_renderer_invalidate after changing
 * those in place). Two lanes of 32 bits: a changed object goes unnoticed with probability
 * about 2^-64 per frame. */
typedef struct { uint32_t a, b; } fxl__sig_t;

static void fxl__sig_u32(fxl__sig_t *h, uint32_t v)
{
    h->a = (h->a ^ v) * 0x01000193u;          /* FNV-1a prime, a word at a time */
    h->b = (h->b + v) * 0x9E3779B1u;          /* golden-ratio multiplier, then a fold */
    h->b ^= h->b >> 15;
}
static void fxl__sig_ptr(fxl__sig_t *h, const void *p)
{
    uintptr_t u = (uintptr_t)p;
    fxl__sig_u32(h, (uint32_t)u);
    if (sizeof u > 4)
        fxl__sig_u32(h, (uint32_t)((u >> 16) >> 16));
}
static void fxl__sig_q16s(fxl__sig_t *h, const q16_t *v, unsigned n)
{
    unsigned k;
    for (k = 0; k < n; k++)
        fxl__sig_u32(h, (uint32_t)v[k]);
}
static void fxl__sig_vec3(fxl__sig_t *h, q16_vec3_t v)
{
    fxl__sig_u32(h, (uint32_t)v.x);
    fxl__sig_u32(h, (uint32_t)v.y);
    fxl__sig_u32(h, (uint32_t)v.z);
}

/* The camera, lights and ambient: the seed of every object's hash. */
static fxl__sig_t fxl__sig_scene(const fxl_scene_t *s)
{
    fxl__sig_t h = { 0x811C9DC5u, 0x2545F491u };
    unsigned k, nl = s->light_count < FXL_MAX_LIGHTS ? s->light_count : FXL_MAX_LIGHTS;
    fxl__sig_q16s(&h, s->camera.view.m, 16);
    fxl__sig_q16s(&h, s->camera.proj.m, 16);
    fxl__sig_u32(&h, nl);
    for (k = 0; k < nl; k++) {
        fxl__sig_vec3(&h, s->lights[k].dir);
        fxl__sig_u32(&h, s->lights[k].color);
    }
    fxl__sig_u32(&h, s->ambient);
    return h;
}

static fxl__sig_t fxl__sig_object(fxl__sig_t h, const fxl_object_t *o)
{
    const fxl_mesh_t *m = o->mesh;
    const fxl_material_t *mt = o->material;
    fxl__sig_ptr(&h, m);
    fxl__sig_ptr(&h, m->positions);
    fxl__sig_ptr(&h, m->colors);
    fxl__sig_ptr(&h, m->normals);
    fxl__sig_ptr(&h, m->uvs);
    fxl__sig_ptr(&h, m->indices);
    fxl__sig_u32(&h, (uint32_t)m->vertex_count << 16 | m->tri_count);
    fxl__sig_vec3(&h, m->bound_center);
    fxl__sig_u32(&h, (uint32_t)m->bound_radius);
    fxl__sig_q16s(&h, o->model.m, 16);
    fxl__sig_ptr(&h, o->skin);   /* skinned to rigid: redrawn, though the rest is the same */
    fxl__sig_ptr(&h, mt);
    fxl__sig_u32(&h, mt->color);
    fxl__sig_u32(&h, mt->specular);
    fxl__sig_u32(&h, (uint32_t)mt->shininess << 24 | (uint32_t)mt->state.depth_test << 16 |
                         (uint32_t)mt->state.depth_write << 12 | (uint32_t)mt->state.cull << 8 |
                         (uint32_t)mt->state.shade << 4 | mt->state.persp);
    fxl__sig_ptr(&h, mt->texture);
    if (mt->texture) {
        const fxl_texture_t *t = mt->texture;
        fxl__sig_ptr(&h, t->texels);
        fxl__sig_ptr(&h, t->palette);
        fxl__sig_u32(&h, (uint32_t)t->width << 16 | t->height);
        fxl__sig_u32(&h, (uint32_t)t->palette_count << 16 | (uint32_t)t->format << 8 |
                             (uint32_t)t->filter << 4 | t->wrap);
    }
    return h;
}

/* Object i of this frame, with its pixels rect (empty if none): when it is new, changed,
 * skinned or the frame redraws everything, both its old and its new pixels are dirty. */
static void fxl__track(fxl_renderer_t *r, uint32_t i, const fxl_object_t *o, fxl__sig_t sig,
                       fxl_rect_t rect)
{
    int known = i < r->track_count;
    if (!known || o->skin || sig.a != r->track[i].sig[0] || sig.b != r->track[i].sig[1]) {
        fxl__dirty_add(r, rect);
        if (known)
            fxl__dirty_add(r, r->track[i].rect);
    }
    r->track[i].sig[0] = sig.a;
    r->track[i].sig[1] = sig.b;
    r->track[i].rect = rect;
}
#endif

/* ------------------------------------------------------------------ bands */
#if FXL_BANDS
/* Stable merge sort of a list by first band (key = y0 / band_rows), for buckets of more
 * than one band. */
static uint32_t fxl__msort_band(fxl_tri_t *tris, uint32_t head, const fxl__udiv_t *bd)
{
    uint32_t insize = 1;
    if (head == FXL__NIL)
        return head;
    for (;;) {
        uint32_t p = head, tail = FXL__NIL, nmerges = 0;
        head = FXL__NIL;
        while (p != FXL__NIL) {
            uint32_t q = p, psize = 0, qsize = insize, e;
            nmerges++;
            while (psize < insize && q != FXL__NIL) { psize++; q = tris[q].next; }
            while (psize > 0 || (qsize > 0 && q != FXL__NIL)) {
                if (psize == 0) { e = q; q = tris[q].next; qsize--; }
                else if (qsize == 0 || q == FXL__NIL) { e = p; p = tris[p].next; psize--; }
                else if (fxl__udiv(bd, (uint32_t)tris[p].y0) <= fxl__udiv(bd, (uint32_t)tris[q].y0)) {
                    e = p; p = tris[p].next; psize--;
                }
                else { e = q; q = tris[q].next; qsize--; }
                if (tail == FXL__NIL) head = e; else tris[tail].next = e;
                tail = e;
            }
            p = q;
        }
        tris[tail].next = FXL__NIL;
        if (nmerges <= 1)
            return head;
        insize *= 2;
    }
}
#endif

#if FXL_BANDS
/* The triangles that may start in band nb (> 0 bands so far: the rest of the current bucket;
 * a bucket of several bands is sorted by band when its first band is reached). */
static uint32_t fxl__band_pend(fxl__frame_t *f, uint32_t *pend, uint32_t *bucket, uint32_t *next_bucket,
                               uint32_t nb)
{
    if (f->per == 1u)
        return f->bh[nb];
    if (nb == *next_bucket) {   /* its first band */
        *pend = fxl__msort_band(f->r->tris, f->bh[(*bucket)++], &f->band_div);
        *next_bucket += f->per;
    }
    return *pend;
}

/* One walk per band: draws band b's list (head, in submission order) into rg when draw is
 * set, and returns band b + 1's: without the triangles whose last band is b, with those of
 * list p whose first band is b + 1 merged in by index (submission order). *pend is left with
 * the rest of p (buckets of several bands; with one band per bucket, per1, all of p joins).
 * FXL__NIL, the end of a list, is above every index. */
FXL__INLINE uint32_t fxl__band_walk(const fxl__frame_t *f, fxl__region_t *rg, uint32_t head, uint32_t p,
                                    uint32_t *pend, uint32_t b, const int draw, const int per1)
{
    fxl_tri_t *tris = f->r->tris;
    uint32_t a = head, rest = FXL__NIL, *tail = &head;
    const uint32_t nb = b + 1u;
#if FXL__PLAIN
    const int32_t yend = (int32_t)nb * f->r->target.band_rows;   /* band b's end row */
    size_t ts = sizeof(fxl_tri_t);   /* a record's address: one multiply (FXL__OPAQUE) */
    FXL__OPAQUE(ts);
#define FXL__TRI(i) ((fxl_tri_t *)(void *)((char *)tris + (size_t)(i) * ts))
#else
#define FXL__TRI(i) (&tris[i])
#endif
    if (!per1 && p != FXL__NIL && fxl__udiv(&f->band_div, (uint32_t)FXL__TRI(p)->y0) != nb) {
        rest = p;
        p = FXL__NIL;
    }
    for (;;) {
        while (p < a) {   /* the joining triangles before a */
            *tail = p;
            tail = &FXL__TRI(p)->next;
            p = *tail;
            if (!per1 && p != FXL__NIL && fxl__udiv(&f->band_div, (uint32_t)FXL__TRI(p)->y0) != nb) {
                rest = p;
                p = FXL__NIL;
            }
        }
#if FXL__WIDE
        /* p >= a here, and p == a only when both lists have ended (no triangle is in both):
         * on 64-bit hosts the comparison that ended the joins decides it (one instruction
         * less per triangle and band; on the Cortex-M0 it saved nothing and took 4 bytes more
         * at -Os) */
        if (p == a)
            break;
#else
        if (a == FXL__NIL)
            break;
#endif
        {
            fxl_tri_t *t = FXL__TRI(a);
#if FXL__PLAIN   /* band_last = floor((y1 - 1) / band_rows) > b exactly when y1 > yend */
            if (t->y1 > yend) {   /* stays: linked before it is drawn, its next kept */
#else
            if (t->band_last > b) {   /* stays: linked before it is drawn, its next kept */
#endif
                *tail = a;
                tail = &t->next;
            }
            if (draw)
                FXL__RASTER(rg, t);
            a = t->next;   /* not changed by the drawing nor, yet, by the linking */
        }
    }
#undef FXL__TRI
    *tail = FXL__NIL;
    *pend = rest;
    return head;
}

static uint32_t fxl__band_next(const fxl__frame_t *f, fxl__region_t *rg, uint32_t head, uint32_t p,
                               uint32_t *pend, uint32_t b)
{
#if !FXL__FAST   /* one copy, which never draws (the bands draw their lists themselves) */
    (void)rg;
    return fxl__band_walk(f, NULL, head, p, pend, b, 0, f->per == 1u);
#endif
    if (f->per != 1u)
        return fxl__band_walk(f, rg, head, p, pend, b, rg != NULL, 0);
    if (rg)
        return fxl__band_walk(f, rg, head, p, pend, b, 1, 1);
    return fxl__band_walk(f, rg, head, p, pend, b, 0, 1);
}
#endif

/* The stage clock, when there is one (0 otherwise). */
static uint32_t fxl__now(const fxl_renderer_t *r)
{
    return r->clock ? r->clock(r->clock_user) : 0u;
}
/* Adds the time since *t0 to a stage and restarts the count at now (with a clock). */
static void fxl__lap(fxl_renderer_t *r, uint32_t *t0, int stage)
{
    if (r->clock) {
        uint32_t t1 = r->clock(r->clock_user);
        r->stats.time[stage] += t1 - *t0;
        *t0 = t1;
    }
}

static void fxl__flush(fxl_renderer_t *r, const fxl__region_t *rg)
{
    const fxl_target_t *t = &r->target;
    fxl_rect_t rect;
    const uint8_t *px;
    uint32_t row = rg->y0 - rg->band_y0, bytes;
    uint32_t t0 = 0;
    rect.x = (int16_t)rg->x0;
    rect.y = (int16_t)rg->y0;
    rect.w = (int16_t)(rg->x1 - rg->x0);
    rect.h = (int16_t)(rg->y1 - rg->y0);
    if (FXL__FMT_IS(t->format, FXL_FMT_MONO1, FXL_ENABLE_MONO1)) {
        px = rg->color + (row >> 3) * rg->stride + (uint32_t)rg->x0;
        bytes = (uint32_t)rect.w * (((uint32_t)rect.h + 7u) / 8u);
    } else if (FXL__FMT_IS(t->format, FXL_FMT_GRAY4, FXL_ENABLE_GRAY4)) {
        px = rg->color + row * rg->stride + (uint32_t)rg->x0 / 2u;
        bytes = ((uint32_t)rect.w + 1u) / 2u * (uint32_t)rect.h;
    } else {
        uint32_t bpp = FXL__ROW_BYTES(1, t->format);
        px = rg->color + row * rg->stride + (uint32_t)rg->x0 * bpp;
        bytes = bpp * (uint32_t)rect.w * (uint32_t)rect.h;
    }
    r->stats.bytes_flushed += bytes;
    r->stats.flush_calls++;
    if (!t->flush)
        return;
    t0 = fxl__now(r);
    t->flush(t->flush_user, &rect, px, rg->stride);
    fxl__lap(r, &t0, FXL_STAGE_FLUSH);
}

#if defined(__GNUC__) && defined(__OPTIMIZE_SIZE__)
__attribute__((noinline))   /* built for size: its own returns, not long branches out of the frame */
#endif
static int fxl__check_scene(const fxl_scene_t *s)
{
    uint32_t i;
    if (s->object_count && !s->objects)
        return FXL_ERR_ARG;
    if (s->light_count && !s->lights)
        return FXL_ERR_ARG;
    for (i = 0; i < s->object_count; i++) {
        const fxl_object_t *o = &s->objects[i];
        if (!o->mesh || !o->material)
            return FXL_ERR_ARG;
        if (o->mesh->tri_count && (!o->mesh->indices || !o->mesh->positions))
            return FXL_ERR_MESH;
        if (o->mesh->vertex_count && !o->mesh->positions)
            return FXL_ERR_MESH;
#if FXL_SKINNING
        if (o->skin && (!o->skin->weights || !o->skin->bones ||
                        o->skin->vertex_count < o->mesh->vertex_count ||
                        fxl_skin_check(o->skin) != FXL_SKIN_OK))
            return FXL_ERR_MESH;   /* a bone out of range, more than 4, weights above one */
#else
        if (o->skin)
            return FXL_ERR_ARG;   /* skinning compiled out (FXL_SKINNING 0) */
#endif
        if (o->material->state.cull > FXL_CULL_FRONT || o->material->state.shade > FXL_SHADE_ENVMAP ||
            o->material->state.persp > FXL_PERSP_AFFINE)
            return FXL_ERR_ARG;
    }
    return FXL_OK;
}

#if FXL_TEXTURE
static int fxl__check_texture(const fxl_texture_t *t)
{
    if (!t->texels || t->width == 0 || t->height == 0 || t->width > 1024 || t->height > 1024 ||
        (t->width & (t->width - 1)) || (t->height & (t->height - 1)) || t->format > FXL_TEX_GRAY8 ||
        (t->format == FXL_TEX_PAL8 && (!t->palette || t->palette_count == 0)))
        return FXL_ERR_TEXTURE;
    return FXL_OK;
}
#endif

int fxl_render_frame(fxl_renderer_t *r, const fxl_scene_t *scene)
{
    fxl__frame_t f;
    const fxl_target_t *tg;
    uint32_t i, t0;
    int need_depth = 0, rc;
#if FXL__TRI_FN
    int textured = 0;   /* an object of the scene has a texture: FXL__RASTER's choice */
#endif
    fxl_rect_t cur[FXL_DIRTY_MAX];
    uint8_t ncur = 0;
    uint32_t nbands, b;
#if FXL_TRACK_OBJECTS
    fxl__sig_t gsig;
#endif

    if (!r || !scene)
        return FXL_ERR_ARG;
    fxl__zero(&r->stats, sizeof r->stats);   /* a refused frame's stats say it drew nothing */
    rc = fxl__check_scene(scene);
    if (rc != FXL_OK)
        return rc;
    tg = &r->target;
    /* every other field of f is set before it is read */
    f.r = r;
    f.scene = scene;
    f.vert_used = f.tri_used = 0;
    f.status = FXL_OK;
    for (i = 0; i < FXL__BUCKETS; i++)
        f.bt[i] = &f.bh[i];
#if FXL_BANDS
    nbands = FXL__UDIV32((uint32_t)tg->height + tg->band_rows - 1u, tg->band_rows);
    f.per = (nbands + FXL__BUCKETS - 1u) / FXL__BUCKETS;
    fxl__udiv_init(&f.band_div, tg->band_rows);
    /* band_rows * per <= 4096: per > 1 only with more than 32 bands, band_rows < height / 32 */
    if (nbands > 1)
        fxl__udiv_init(&f.bucket_div, (uint32_t)tg->band_rows * f.per);
    else
        f.bucket_div.m = f.bucket_div.s = 0;   /* one bucket */
#else
    nbands = 1;   /* band_div and bucket_div are not used */
    f.per = 1;
#endif
#if !defined(__OPTIMIZE_SIZE__)   /* built for size, fxl__plane_dist forms them */
    f.gw = (int64_t)tg->width + 2 * (int64_t)FXL_GUARD_PX;
    f.gh = (int64_t)tg->height + 2 * (int64_t)FXL_GUARD_PX;
#endif
    t0 = fxl__now(r);

#if FXL_LIGHTING
    f.nlights = scene->light_count < FXL_MAX_LIGHTS ? scene->light_count : FXL_MAX_LIGHTS;
    for (i = 0; i < (uint32_t)f.nlights; i++) {
        const fxl_light_t *L = &scene->lights[i];
        const q16_t *V = scene->camera.view.m;
        /* the view's rotation applied to the direction (Q30, translation removed) */
        int64_t x = fxl__row30(V, 0, L->dir.x, L->dir.y, L->dir.z) - (int64_t)V[12] * 16384;
        int64_t y = fxl__row30(V, 1, L->dir.x, L->dir.y, L->dir.z) - (int64_t)V[13] * 16384;
        int64_t z = fxl__row30(V, 2, L->dir.x, L->dir.y, L->dir.z) - (int64_t)V[14] * 16384;
        f.light_dir[i] = fxl__normalize64(x, y, z);
        f.light_rgb[i][0] = (q16_t)(FXL_RED(L->color) * 65536u / 255u);
        f.light_rgb[i][1] = (q16_t)(FXL_GREEN(L->color) * 65536u / 255u);
        f.light_rgb[i][2] = (q16_t)(FXL_BLUE(L->color) * 65536u / 255u);
    }
    f.ambient_rgb[0] = (q16_t)(FXL_RED(scene->ambient) * 65536u / 255u);
    f.ambient_rgb[1] = (q16_t)(FXL_GREEN(scene->ambient) * 65536u / 255u);
    f.ambient_rgb[2] = (q16_t)(FXL_BLUE(scene->ambient) * 65536u / 255u);
#endif

#if FXL_TRACK_OBJECTS
    gsig = fxl__sig_scene(scene);
#endif
    r->dirty_count = 0;
#if FXL__ONE_RECT   /* one box for the frame */
    f.bx0 = f.by0 = INT32_MAX;
    f.bx1 = f.by1 = INT32_MIN;
#endif
    for (i = 0; i < scene->object_count; i++) {
        const fxl_object_t *o = &scene->objects[i];
        uint32_t base;
#if FXL__ONE_RECT
        uint32_t tris0;
#else
        fxl_rect_t orect;   /* the object's pixels this frame */
        orect.x = orect.y = orect.w = orect.h = 0;   /* field by field: no call to memset */
#endif
        do {
#if FXL_TEXTURE
            if (o->material->texture && fxl__check_texture(o->material->texture) != FXL_OK) {
                f.status = FXL_ERR_TEXTURE;
                r->stats.tris_dropped += o->mesh->tri_count;
                break;
            }
#if FXL__TRI_FN
            if (o->material->texture)
                textured = 1;
#endif
#endif
            if (o->mesh->tri_count == 0 || o->mesh->vertex_count == 0)
                break;
#if FXL_CULL_OBJECTS
            /* a skinned pose may leave the bind-pose bound */
            if (!o->skin && fxl__sphere_culled(&f, &scene->camera.view, o)) {
                r->stats.objects_culled++;
                break;
            }
#endif
            r->stats.objects_drawn++;
            r->stats.tris_in += o->mesh->tri_count;
            f.obj = (uint16_t)i;
            f.mat = o->material;
            base = f.vert_used;
            fxl__do_object(&f, &scene->camera.view, o);
            if (f.vert_used == base)
                break;   /* buffer full */
            fxl__lap(r, &t0, FXL_STAGE_TRANSFORM);
#if FXL__ONE_RECT   /* the object has pixels when it binned a triangle */
            tris0 = f.tri_used;
            fxl__do_tris(&f, o, base);
            if (f.tri_used != tris0 && (o->material->state.depth_test || o->material->state.depth_write))
                need_depth = 1;
#else
            f.bx0 = f.by0 = INT32_MAX;
            f.bx1 = f.by1 = INT32_MIN;
            fxl__do_tris(&f, o, base);
            if (f.bx0 <= f.bx1) {
                orect.x = (int16_t)f.bx0; orect.y = (int16_t)f.by0;
                orect.w = (int16_t)(f.bx1 - f.bx0); orect.h = (int16_t)(f.by1 - f.by0);
                if (o->material->state.depth_test || o->material->state.depth_write)
                    need_depth = 1;
            }
#endif
            fxl__lap(r, &t0, FXL_STAGE_SETUP);
        } while (0);
#if FXL_TRACK_OBJECTS
        if (i < FXL_TRACK_OBJECTS) {
            fxl__track(r, i, o, fxl__sig_object(gsig, o), orect);
            continue;
        }
#endif
#if !FXL__ONE_RECT
        fxl__rect_add(cur, &ncur, orect);   /* untracked: dirty this frame and the next */
#endif
    }
#if FXL__ONE_RECT
    /* the union of the objects' rectangles (each the bounding box of its binned triangles,
     * none empty): the bounding box of every triangle binned, stored field by field */
    if (f.bx0 <= f.bx1) {
        cur[0].x = (int16_t)f.bx0;
        cur[0].y = (int16_t)f.by0;
        cur[0].w = (int16_t)(f.bx1 - f.bx0);
        cur[0].h = (int16_t)(f.by1 - f.by0);
        ncur = 1;
    }
#endif
#if FXL__PLAIN
    r->stats.tris_binned = f.tri_used;   /* every record is one binned triangle (fxl__emit_v) */
#endif
#if FXL_DEPTH_BITS
    if (need_depth && !tg->depth && f.status == FXL_OK)
        f.status = FXL_ERR_NO_DEPTH;
#else
    if (need_depth && f.status == FXL_OK)
        f.status = FXL_ERR_NO_DEPTH;
#endif

    /* Dirty rectangles: the old and new pixels of the tracked objects that changed (added
     * above), this frame's and last frame's pixels of the untracked ones, and the last
     * pixels of tracked objects that are gone. */
    {
        uint8_t k;
#if FXL_TRACK_OBJECTS
        uint32_t tracked = scene->object_count < FXL_TRACK_OBJECTS ? scene->object_count
                                                                   : FXL_TRACK_OBJECTS;
        for (i = tracked; i < r->track_count; i++)
            fxl__dirty_add(r, r->track[i].rect);
        r->track_count = (uint8_t)tracked;
#endif
#if FXL_DIRTY_MAX == 1   /* at most one of each: no loops */
        if (ncur)
            fxl__dirty_add(r, cur[0]);
        if (r->prev_count)
            fxl__dirty_add(r, r->prev[0]);
        (void)k;
#else
        for (k = 0; k < ncur; k++)
            fxl__dirty_add(r, cur[k]);
        for (k = 0; k < r->prev_count; k++)
            fxl__dirty_add(r, r->prev[k]);
#endif
        if (r->full_redraw || r->prev_clear != scene->clear_color) {
            fxl_rect_t s;
            s.x = 0; s.y = 0; s.w = (int16_t)tg->width; s.h = (int16_t)tg->height;
            r->dirty[0] = s;
            r->dirty_count = 1;
        }
#if FXL_DIRTY_MAX == 1
        if (ncur)
            r->prev[0] = cur[0];   /* no call to memcpy */
#else
        memcpy(r->prev, cur, sizeof cur[0] * ncur);
#endif
        r->prev_count = ncur;
        /* a frame that left something out is redrawn whole next time */
        r->full_redraw = f.status != FXL_OK;
        r->prev_clear = scene->clear_color;
    }

    /* Bands: the active list (linked by next, in submission order) holds the triangles
     * whose rows meet the band; it is rebuilt at each band by one merge of the surviving
     * ones with those that start there. */
    for (i = 0; i < FXL__BUCKETS; i++)
        *f.bt[i] = FXL__NIL;
    {
    uint32_t head = f.bh[0];
#if FXL_BANDS
    uint32_t pend = FXL__NIL;   /* the rest of the current bucket */
    uint32_t bucket = 0, next_bucket = 0;
    if (nbands > 1)   /* band 0's list: the ones whose first band is 0 */
        head = fxl__band_next(&f, NULL, FXL__NIL, fxl__band_pend(&f, &pend, &bucket, &next_bucket, 0),
                              &pend, UINT32_MAX);
#endif
    for (b = 0; b < nbands; b++) {
        fxl__region_t rg;
        int by0 = (int)(b * tg->band_rows), by1 = by0 + tg->band_rows;
        uint8_t d, last = 0;
        int drawn = 0;
        if (by1 > tg->height)
            by1 = tg->height;
        r->stats.bands++;
#if FXL__TRI_FN
        rg.tri = textured ? fxl__raster_tri : fxl__raster_tri_nt;
#endif
        rg.scene = scene;
        rg.r = r;
        rg.color = tg->color;
        rg.depth = tg->depth;
        rg.stride = FXL__ROW_BYTES(tg->width, tg->format);
        rg.band_y0 = by0;
        rg.width = tg->width;
        rg.format = tg->format;
#if FXL_BANDS && FXL__FAST
        for (d = 0; d < r->dirty_count; d++)   /* the last rectangle that meets the band */
            if (r->dirty[d].y < by1 && r->dirty[d].y + r->dirty[d].h > by0)
                last = d;
#else
        (void)last;
#endif
        for (d = 0; d < r->dirty_count; d++) {
            fxl_rect_t dr = r->dirty[d];
            uint32_t ti;
            rg.x0 = dr.x;
            rg.x1 = dr.x + dr.w;
            rg.y0 = dr.y > by0 ? dr.y : by0;
            rg.y1 = dr.y + dr.h < by1 ? dr.y + dr.h : by1;
            if (rg.y0 >= rg.y1)
                continue;
            fxl__clear_region(&rg, scene->clear_color, need_depth);
#if FXL_BANDS && FXL__FAST
            if (d == last && b + 1u < nbands) {
                /* the band's last rectangle: drawn by the walk that makes the next band's list */
                head = fxl__band_next(&f, &rg, head,
                                      fxl__band_pend(&f, &pend, &bucket, &next_bucket, b + 1u), &pend, b);
                drawn = 1;
            } else
#endif
            {
#if FXL__PLAIN   /* a record's address: one multiply (FXL__OPAQUE) */
                const fxl_tri_t *t;
                size_t ts = sizeof(fxl_tri_t);
                FXL__OPAQUE(ts);
                for (ti = head; ti != FXL__NIL; ti = t->next) {
                    t = (const fxl_tri_t *)(const void *)((const char *)r->tris + (size_t)ti * ts);
                    FXL__RASTER(&rg, t);
                }
#else
                for (ti = head; ti != FXL__NIL; ti = r->tris[ti].next)
                    FXL__RASTER(&rg, &r->tris[ti]);
#endif
            }
            fxl__lap(r, &t0, FXL_STAGE_RASTER);
            fxl__flush(r, &rg);
            t0 = fxl__now(r);
        }
#if FXL_BANDS
        if (!drawn && b + 1u < nbands)   /* nothing drawn in this band: the list moves on alone */
            head = fxl__band_next(&f, NULL, head,
                                  fxl__band_pend(&f, &pend, &bucket, &next_bucket, b + 1u), &pend, b);
#else
        (void)drawn;
#endif
    }
    }
    return f.status;
}
