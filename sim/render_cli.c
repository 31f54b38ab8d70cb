/* fixel-sim render --demo | --scene NAME [-o out.ppm] [--width W] [--height H]
 *                  [--format rgb565le|rgb565be|rgb888|gray8|gray4|mono1] [--bands N | --band-rows N]
 *                  [--frame N] [--persp exact|subdiv|affine] [--stats]
 * fixel-sim render STREAM ...: fixel-sim play (serve.c)
 *
 * Draws through the renderer's band buffers and flush callback, exactly as a board does,
 * into a frame image; gray and mono formats are expanded to RGB for the PPM. */
#include "render_cli.h"
#include "serve.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/fixel.h"
#include "ppm.h"
#include "scenes.h"

typedef struct {
    uint8_t *frame;
    uint16_t w, h;
    fxl_format_t fmt;
} panel_t;

static void panel_flush(void *user, const fxl_rect_t *rect, const uint8_t *px, uint32_t stride)
{
    panel_t *p = (panel_t *)user;
    uint32_t fstride = fxl_row_bytes(p->w, p->fmt);
    int rows, y;
    uint32_t x0, n;
    switch (p->fmt) {
    case FXL_FMT_MONO1:
        rows = (rect->h + 7) / 8;
        for (y = 0; y < rows; y++)
            memcpy(p->frame + (uint32_t)(rect->y / 8 + y) * fstride + (uint32_t)rect->x,
                   px + (uint32_t)y * stride, (size_t)rect->w);
        return;
    case FXL_FMT_GRAY4:
        x0 = (uint32_t)rect->x / 2u;
        n = ((uint32_t)rect->w + 1u) / 2u;
        break;
    default:
        x0 = (uint32_t)rect->x * fxl_row_bytes(1, p->fmt);
        n = (uint32_t)rect->w * fxl_row_bytes(1, p->fmt);
        break;
    }
    for (y = 0; y < rect->h; y++)
        memcpy(p->frame + (uint32_t)(rect->y + y) * fstride + x0, px + (uint32_t)y * stride, n);
}

static int usage(void)
{
    fprintf(stderr,
            "usage: fixel-sim render (--demo | --scene NAME) [-o out.ppm] [--width W] [--height H]\n"
            "         [--format rgb565le|rgb565be|rgb888|gray8|gray4|mono1] [--bands N] [--frame N]\n"
            "         (rgb565 is rgb565le, as in serve and play)\n"
            "         [--persp exact|subdiv|affine] [--stats]\n"
            "       fixel-sim render STREAM [-o out.ppm] [panel options]\n"
            "         a recorded host->device stream, as fixel-sim play STREAM (see play --help;\n"
            "         STREAM - is standard input)\n"
            "  --bands N, --band-rows N  rows rendered at once, 0..%d (default 0: the whole frame\n"
            "  in one band, as a number past the height); serve and play take both spellings and\n"
            "  the same range\n"
            "  -o FILE, --output FILE  the image (default out.ppm): it goes to a temporary file\n"
            "  beside FILE, renamed over it once complete. FILE - is standard output (refused\n"
            "  when a terminal); --stats then goes to stderr, so that stdout holds the image alone.\n"
            "  Exit status: 0 ok, 1 the frame could not be rendered, 2 a bad argument, 4 out.ppm\n"
            "  could not be written (an older file keeps what it held), or --stats could not be\n"
            "  written to standard output.\n"
            "scenes:", FXL_MAX_DIM);
    {
        int i;
        for (i = 0; i < SCENE_COUNT; i++)
            fprintf(stderr, " %s", scene_name(i));
    }
    fprintf(stderr, "\n");
    return 2;
}

/* A decimal number lo..hi (lo >= 0), digits only, as serve and play read theirs: strtol
 * alone let " 16" and "+16" through */
static int parse_int(const char *s, int lo, int hi, int *out)
{
    char *end;
    long v;
    if (*s < '0' || *s > '9')
        return -1;
    v = strtol(s, &end, 10);
    if (*end != '\0' || v < lo || v > hi)
        return -1;
    *out = (int)v;
    return 0;
}

/* The options that take a number, and those that take a word (a name or a file) */
static int number_opt(const char *a)
{
    return strcmp(a, "--width") == 0 || strcmp(a, "--height") == 0 || strcmp(a, "--bands") == 0 ||
           strcmp(a, "--band-rows") == 0 || strcmp(a, "--frame") == 0;
}

static int text_opt(const char *a)
{
    return strcmp(a, "--scene") == 0 || strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0 ||
           strcmp(a, "--format") == 0 || strcmp(a, "--persp") == 0;
}

int fxl_sim_render_main(int argc, char **argv)
{
    static scene_buf_t sb;
    const char *out = "out.ppm";
    int scene = -1, w = 320, h = 240, fmt = FXL_FMT_RGB888, bands = 0, frame = 0, persp = -1;
    int stats = 0, i, rc, x, y, status = 0;
    panel_t panel;
    fxl_renderer_t r;
    fxl_target_t tg;
    fxl_vertex_t *verts;
    fxl_tri_t *tris;
    uint8_t *color, *depth, *rgb;
    /* render FILE: a recorded protocol stream (serve.c); render -: one on stdin */
    if (argc > 1 && (argv[1][0] != '-' || strcmp(argv[1], "-") == 0))
        return fxl_sim_play_main(argc, argv);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage();
            return 0;   /* as play --help and serve --help */
        } else if (strcmp(a, "--demo") == 0) {
            scene = SCENE_DEMO;
        } else if (strcmp(a, "--stats") == 0) {
            stats = 1;
        } else if (!v) {
            fprintf(stderr, "fixel-sim render: %s: missing value or unknown option\n", a);
            return usage();
        } else if ((number_opt(a) || text_opt(a)) && fxl_sim_dash_value("render", a, v, number_opt(a))) {
            return 2;
        } else if (strcmp(a, "--scene") == 0) {
            scene = scene_find(v);
            if (scene < 0) {
                fprintf(stderr, "fixel-sim render: unknown scene '%s'\n", v);
                return usage();
            }
            i++;
        } else if (strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0) {
            out = v;
            i++;
        } else if (number_opt(a)) {
            int n;
            /* --frame and --bands (--band-rows, serve's and play's spelling) may be 0: the
             * whole frame in one band */
            int lo = a[2] == 'f' || a[2] == 'b' ? 0 : 1;
            if (parse_int(v, lo, a[2] == 'f' ? 100000 : FXL_MAX_DIM, &n) != 0) {
                if (a[2] == 'b')   /* the range serve and play take too */
                    fprintf(stderr, "fixel-sim render: bad value '%s' for %s (rows 0..%d)\n", v, a,
                            (int)FXL_MAX_DIM);
                else
                    fprintf(stderr, "fixel-sim render: bad value '%s' for %s\n", v, a);
                return 2;
            }
            if (a[2] == 'w') w = n; else if (a[2] == 'h') h = n; else if (a[2] == 'b') bands = n; else frame = n;
            i++;
        } else if (strcmp(a, "--format") == 0) {
            int k = fxl_sim_parse_format(v);
            if (k < 0) {
                fprintf(stderr, "fixel-sim render: unknown or disabled format '%s'\n", v);
                return 2;
            }
            fmt = k;
            i++;
        } else if (strcmp(a, "--persp") == 0) {
            persp = strcmp(v, "exact") == 0 ? FXL_PERSP_EXACT : strcmp(v, "subdiv") == 0 ? FXL_PERSP_SUBDIV
                  : strcmp(v, "affine") == 0 ? FXL_PERSP_AFFINE : -2;
            if (persp == -2) {
                fprintf(stderr, "fixel-sim render: bad --persp '%s'\n", v);
                return 2;
            }
            i++;
        } else {
            fprintf(stderr, "fixel-sim render: unknown option '%s'\n", a);
            return usage();
        }
    }
    if (scene < 0)
        return usage();
    if (!fxl_sim_stdout_ok("render", out))
        return 2;
    if (bands == 0 || bands > h)
        bands = h;
    if (fmt == FXL_FMT_MONO1 && bands % 8 && bands != h)
        bands = (bands + 7) & ~7;
    if (bands > h)
        bands = h;
    scene_build(&sb, scene, w, h, frame);
    if (persp >= 0)
        for (i = 0; i < sb.scene.object_count; i++)
            sb.materials[i].state.persp = (uint8_t)persp;

    panel.w = (uint16_t)w; panel.h = (uint16_t)h; panel.fmt = (fxl_format_t)fmt;
    panel.frame = calloc(fxl_band_bytes((uint16_t)w, (uint16_t)h, panel.fmt) + 1u, 1);
    color = malloc(fxl_band_bytes((uint16_t)w, (uint16_t)bands, panel.fmt) + 1u);
    depth = malloc(fxl_depth_band_bytes((uint16_t)w, (uint16_t)bands) + 1u);
    verts = malloc(sizeof *verts * scene_vert_cap(&sb));
    tris = malloc(sizeof *tris * scene_tri_cap(&sb));
    rgb = malloc((size_t)w * (size_t)h * 3u);
    if (!panel.frame || !color || !depth || !verts || !tris || !rgb) {
        fprintf(stderr, "fixel-sim render: out of memory\n");
        status = 1;
        goto done;
    }
    memset(&tg, 0, sizeof tg);
    tg.width = (uint16_t)w; tg.height = (uint16_t)h; tg.format = (uint8_t)fmt;
    tg.band_rows = (uint16_t)bands;
    tg.color = color;
    tg.depth = fxl_depth_band_bytes((uint16_t)w, (uint16_t)bands) ? depth : NULL;
    tg.flush = panel_flush;
    tg.flush_user = &panel;
    rc = fxl_renderer_init(&r, &tg, verts, scene_vert_cap(&sb), tris, scene_tri_cap(&sb));
    if (rc == FXL_OK)
        rc = fxl_render_frame(&r, &sb.scene);
    if (rc != FXL_OK) {
        fprintf(stderr, "fixel-sim render: %s\n", fxl_status_str(rc));
        status = 1;
        goto done;
    }
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            fxl_color_t c = fxl_get_pixel(panel.frame, (uint16_t)w, panel.fmt, x, y);
            rgb[((size_t)y * (size_t)w + (size_t)x) * 3u] = FXL_RED(c);
            rgb[((size_t)y * (size_t)w + (size_t)x) * 3u + 1u] = FXL_GREEN(c);
            rgb[((size_t)y * (size_t)w + (size_t)x) * 3u + 2u] = FXL_BLUE(c);
        }
    if (fxl_sim_write_ppm(out, rgb, w, h) != 0) {
        fprintf(stderr, "fixel-sim render: cannot write %s: %s\n", fxl_sim_out_name(out), strerror(errno));
        status = 4;
        goto done;
    }
    if (stats) {
        const fxl_stats_t *s = &r.stats;
        FILE *sf = strcmp(out, "-") == 0 ? stderr : stdout;   /* stdout holds the image */
        fprintf(sf, "scene %s %dx%d %s bands of %d rows\n", scene_name(scene), w, h, fxl_sim_format_names[fmt], bands);
        fprintf(sf, "objects drawn %u culled %u; vertices %u; triangles in %u, backface %u, zero-area %u, "
               "frustum %u, clipped %u, binned %u, dropped %u\n",
               s->objects_drawn, s->objects_culled, s->vertices_transformed, s->tris_in,
               s->tris_culled_backface, s->tris_culled_zero_area, s->tris_culled_frustum,
               s->tris_clipped, s->tris_binned, s->tris_dropped);
        fprintf(sf, "pixels tested %u written %u cleared %u; flushed %u bytes in %u calls\n",
               s->pixels_tested, s->pixels_written, s->pixels_cleared, s->bytes_flushed, s->flush_calls);
        /* --stats > stats.txt on a full disk: status 0 and an empty stats.txt */
        if (sf == stdout && (fflush(stdout) != 0 || ferror(stdout))) {
            fprintf(stderr, "fixel-sim render: cannot write --stats to standard output: %s\n",
                    strerror(errno ? errno : EIO));
            status = 4;
        }
    }
done:
    free(panel.frame); free(color); free(depth); free(verts); free(tris); free(rgb);
    return status;
}
