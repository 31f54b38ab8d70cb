/* render_bench: renders one benchmark scene with one configuration, for callgrind and wall
 * time. The timed call is fxl_render_frame() (the float baseline: fxf_render_frame()):
 *
 *   valgrind --tool=callgrind --toggle-collect=fxl_render_frame \
 *       build/bench/host/d16-r0-sp8-t8/render_bench --scene large12 --size 320x240
 *
 * Frames before the measured one (--warm N, and frame 0 of --move) run too; the counts are
 * zeroed (CALLGRIND_ZERO_STATS) just before the measured frame, so callgrind's total is that
 * one frame, clears and flush callback included (the callback only counts bytes unless
 * --ppm asks for the image).
 *
 * Options: --list (scene names) --scene NAME --size WxH --format rgb565|rgb888 --band ROWS --persp exact|subdiv|affine
 *   --cull none|back|front --shade flat|gouraud|lit --depth 0|1 --texture 0 --move --float
 *   --ghosts (a copy of every object behind the camera, culled by its bounding sphere)
 *   --warm N --wall N (repeat the measured frame N times, print the median ns) --ppm FILE
 *   --verts FILE (screen positions: renderer and double reference, one vertex a line)
 *   --ref-ppm FILE (the same scene from the double reference rasterizer, tests/ref)
 * Prints one JSON object: the status, the frame's statistics and the vertex error. */
#define _POSIX_C_SOURCE 199309L
#include "bench_common.h"
#include "ref/ref_fxl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <valgrind/callgrind.h>

static int pick(const char *v, const char *const *names, int n, const char *opt)
{
    int i;
    for (i = 0; i < n; i++)
        if (strcmp(v, names[i]) == 0)
            return i;
    fprintf(stderr, "render_bench: bad value '%s' for %s\n", v, opt);
    exit(2);
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void write_ppm(const char *path, const uint8_t *img, int w, int h)
{
    FILE *f = fopen(path, "wb");
    if (!f) {
        fprintf(stderr, "render_bench: cannot write %s\n", path);
        exit(1);
    }
    fprintf(f, "P6\n%d %d\n255\n", w, h);
    fwrite(img, 3, (size_t)w * (size_t)h, f);
    fclose(f);
}

/* Vertices of object o start at some index of the renderer's vertex buffer: objects are
 * stored in order, but culled objects take no room and clipping appends new vertices after
 * each object. Finds the start at or after `from` whose first projectable vertices agree with
 * the reference within 1 px; -1 when there is none (the object was culled). */
static int64_t find_base(const ref_scene_t *rs, int o, const fxl_mesh_t *m, uint32_t from,
                         double sub)
{
    const fxl_renderer_t *r = bench_renderer();
    uint32_t b;
    for (b = from; b + m->vertex_count <= r->vert_cap && b <= from + 4096u; b++) {
        int i, ok = 1, tried = 0;
        for (i = 0; i < m->vertex_count && tried < 4; i++) {
            double sx, sy;
            const fxl_vertex_t *v = &r->verts[b + (uint32_t)i];
            if (!ref_project(rs, o, i, r->target.width, r->target.height, &sx, &sy) ||
                fabs(sx) > 4.0 * r->target.width || fabs(sy) > 4.0 * r->target.height)
                continue;
            tried++;
            if (fabs(v->sx / sub - sx) > 1.0 || fabs(v->sy / sub - sy) > 1.0) {
                ok = 0;
                break;
            }
        }
        if (ok && tried > 0)
            return b;
    }
    return -1;
}

/* Compares every transformed mesh vertex with its position from the double reference
 * (ref_project: the same Q16.16 inputs in double), skipping vertices that the reference
 * puts behind the near plane or beyond the far plane and those more than one screen size
 * outside the viewport (the renderer clips those in clip space instead of snapping them). */
static void vertex_error(const ref_scene_t *rs, const char *path, double *maxe, double *meane,
                         int *count)
{
    const fxl_renderer_t *r = bench_renderer();
    const fxl_scene_t *s = bench_scene();
    uint32_t next = 0;
    int o, i, n = 0;
    double sum = 0, mx = 0, sub = (double)(1 << FXL_SUBPIXEL_BITS);
    FILE *f = path ? fopen(path, "w") : NULL;
    for (o = 0; o < s->object_count; o++) {
        const fxl_mesh_t *m = s->objects[o].mesh;
        int64_t base = find_base(rs, o, m, next, sub);
        if (base < 0)
            continue;
        for (i = 0; i < m->vertex_count; i++) {
            const fxl_vertex_t *v = &r->verts[base + i];
            double sx, sy, e;
            if (!ref_project(rs, o, i, r->target.width, r->target.height, &sx, &sy))
                continue;
            if (sx < -(double)r->target.width || sx > 2.0 * r->target.width ||
                sy < -(double)r->target.height || sy > 2.0 * r->target.height)
                continue;
            e = hypot(v->sx / sub - sx, v->sy / sub - sy);
            if (f)
                fprintf(f, "%d %d %.6f %.6f %.6f %.6f\n", o, i, v->sx / sub, v->sy / sub, sx, sy);
            sum += e;
            if (e > mx)
                mx = e;
            n++;
        }
        next = (uint32_t)base + m->vertex_count;
    }
    if (f)
        fclose(f);
    *maxe = mx;
    *meane = n ? sum / n : 0;
    *count = n;
}

int main(int argc, char **argv)
{
    static const char *const fmts[] = { "rgb565le", "rgb565", "rgb888" };
    static const char *const persp[] = { "exact", "subdiv", "affine" };
    static const char *const cull[] = { "none", "back", "front" };
    static const char *const shade[] = { "flat", "gouraud", "lit" };
    int32_t opts[BO_COUNT];
    const char *ppm = NULL, *verts = NULL, *ref_ppm = NULL;
    ref_fxl_t ref;
    int warm = 0, wall = 0, i, rc, frame = 0;
    double *times = NULL, vmax = 0, vmean = 0;
    int vcount = 0;
    const fxl_stats_t *st;

    bench_default_opts(opts);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int takes = 1;
        if (strcmp(a, "--list") == 0) {
            for (i = 0; i < bench_scene_count; i++)
                printf("%s\n", bench_scene_names[i]);
            return 0;
        }
        if (strcmp(a, "--move") == 0) { opts[BO_MOVE] = 1; takes = 0; }
        else if (strcmp(a, "--ghosts") == 0) { opts[BO_GHOSTS] = 1; takes = 0; }
        else if (strcmp(a, "--float") == 0) { opts[BO_FLOAT] = 1; takes = 0; }
        else if (!v) { fprintf(stderr, "render_bench: %s needs a value\n", a); return 2; }
        else if (strcmp(a, "--scene") == 0) {
            opts[BO_SCENE] = bench_scene_index(v);
            if (opts[BO_SCENE] < 0) { fprintf(stderr, "render_bench: unknown scene %s\n", v); return 2; }
        } else if (strcmp(a, "--size") == 0) {
            int w, h;
            if (sscanf(v, "%dx%d", &w, &h) != 2) { fprintf(stderr, "render_bench: bad size %s\n", v); return 2; }
            opts[BO_W] = w; opts[BO_H] = h;
        } else if (strcmp(a, "--format") == 0) opts[BO_FORMAT] = pick(v, fmts, 3, a);
        else if (strcmp(a, "--band") == 0) opts[BO_BAND] = atoi(v);
        else if (strcmp(a, "--persp") == 0) opts[BO_PERSP] = pick(v, persp, 3, a);
        else if (strcmp(a, "--cull") == 0) opts[BO_CULL] = pick(v, cull, 3, a);
        else if (strcmp(a, "--shade") == 0) opts[BO_SHADE] = pick(v, shade, 3, a);
        else if (strcmp(a, "--depth") == 0) opts[BO_DEPTH] = atoi(v);
        else if (strcmp(a, "--texture") == 0) opts[BO_TEXTURE] = atoi(v);
        else if (strcmp(a, "--warm") == 0) warm = atoi(v);
        else if (strcmp(a, "--wall") == 0) wall = atoi(v);
        else if (strcmp(a, "--ppm") == 0) ppm = v;
        else if (strcmp(a, "--verts") == 0) verts = v;
        else if (strcmp(a, "--ref-ppm") == 0) ref_ppm = v;
        else { fprintf(stderr, "render_bench: unknown option %s\n", a); return 2; }
        i += takes;
    }
    rc = bench_init(opts);
    if (rc != 0) {
        printf("{\"status\": %d}\n", rc);
        return 1;
    }
    if (opts[BO_MOVE] && warm < 1)
        warm = 1;
    /* Capture from the first frame: with dirty rectangles a later frame only delivers what
     * changed, and the image is assembled from every flush. */
    bench_set_capture(ppm != NULL);
    for (i = 0; i < warm; i++)
        bench_frame(frame++);
    if (!opts[BO_MOVE] && !opts[BO_FLOAT])
        bench_invalidate();
    CALLGRIND_ZERO_STATS;
    rc = bench_frame(frame);
    CALLGRIND_STOP_INSTRUMENTATION;
    if (ppm)
        write_ppm(ppm, bench_image(), (int)opts[BO_W], (int)opts[BO_H]);
    bench_set_capture(0);
    if (wall > 0) {
        times = (double *)malloc(sizeof(double) * (size_t)wall);
        if (!times)
            return 1;
        for (i = 0; i < wall; i++) {
            double t0;
            if (opts[BO_MOVE]) {   /* frame to frame: the object moves from frame-1 to frame */
                bench_frame(frame - 1);
                t0 = now_ns();
                bench_frame(frame);
            } else {
                if (!opts[BO_FLOAT])
                    bench_invalidate();
                t0 = now_ns();
                bench_frame(frame);
            }
            times[i] = now_ns() - t0;
        }
        qsort(times, (size_t)wall, sizeof(double), cmp_d);
    }
    if (ref_from_fxl(&ref, bench_scene()) != 0) {
        fprintf(stderr, "render_bench: reference scene out of memory\n");
        return 1;
    }
    if (!opts[BO_FLOAT])
        vertex_error(&ref.scene, verts, &vmax, &vmean, &vcount);
    if (ref_ppm) {
        static uint8_t img[BENCH_MAX_W * BENCH_MAX_H * 3];
        ref_render(&ref.scene, (int)opts[BO_W], (int)opts[BO_H], img, NULL);
        write_ppm(ref_ppm, img, (int)opts[BO_W], (int)opts[BO_H]);
    }
    ref_fxl_free(&ref);
    st = &bench_renderer()->stats;
    printf("{\"status\": %d, \"scene\": \"%s\", \"w\": %d, \"h\": %d, \"subpixel_bits\": %d, "
           "\"depth_bits\": %d, \"clear_color\": %u, \"flushed_bytes\": %u, \"wall_ns_median\": %.0f, \"wall_ns_min\": %.0f, \"wall_runs\": %d, "
           "\"vert_err_max_px\": %.6f, \"vert_err_mean_px\": %.6f, \"verts_compared\": %d",
           rc, bench_scene_names[opts[BO_SCENE]], (int)opts[BO_W], (int)opts[BO_H],
           FXL_SUBPIXEL_BITS, FXL_DEPTH_BITS, (unsigned)bench_scene()->clear_color, bench_flushed_bytes(),
           wall > 0 ? times[wall / 2] : 0.0, wall > 0 ? times[0] : 0.0, wall, vmax, vmean, vcount);
    if (!opts[BO_FLOAT])
        printf(", \"stats\": {\"objects_drawn\": %u, \"objects_culled\": %u, \"vertices_transformed\": %u, "
               "\"tris_in\": %u, \"tris_culled_backface\": %u, \"tris_culled_zero_area\": %u, "
               "\"tris_culled_frustum\": %u, \"tris_clipped\": %u, \"tris_dropped\": %u, "
               "\"tris_binned\": %u, \"tris_drawn\": %u, \"pixels_tested\": %u, \"pixels_written\": %u, "
               "\"pixels_cleared\": %u, \"bytes_flushed\": %u, \"flush_calls\": %u, \"bands\": %u, "
               "\"dirty_count\": %u}, \"checksum\": %u",
               st->objects_drawn, st->objects_culled, st->vertices_transformed, st->tris_in,
               st->tris_culled_backface, st->tris_culled_zero_area, st->tris_culled_frustum,
               st->tris_clipped, st->tris_dropped, st->tris_binned, st->tris_drawn,
               st->pixels_tested, st->pixels_written, st->pixels_cleared, st->bytes_flushed,
               st->flush_calls, st->bands, (unsigned)bench_renderer()->dirty_count,
               (unsigned)bench_checksum());
    printf("}\n");
    free(times);
    return rc == 0 ? 0 : 1;
}
