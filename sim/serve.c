/* fixel-sim serve: the simulator as a board. firmware/app's device loop, unchanged, over the
 * sim hal (sim_link.h: pty or TCP with a UART model; sim_clock.h; a virtual panel that keeps
 * what the flush callback sends, as a real display would).
 *
 * fixel-sim play FILE -o OUT.ppm: the same loop fed a recorded host->device stream (the scene
 * format is the wire format; FILE - is stdin); the panel after the stream is written as a PPM. */
#define _POSIX_C_SOURCE 200809L
#include <arpa/inet.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "fixel/app.h"
#include "fixel/app_anim.h"
#include "outfile.h"
#include "ppm.h"
#include "serve.h"
#include "sim_boot.h"
#include "sim_clock.h"
#include "sim_link.h"

typedef struct sim_opts {
    int use_pty;
    const char *tcp;
    uint32_t width, height, band_rows;
    int format;
    uint32_t rxbuf, rate, delay_us, flip_every, drop_every;
    uint32_t max_payload, mesh_bytes, reset_after, clock_step;
    const char *record;
    const char *flash;
    const char *out;
    const char *input;
} sim_opts_t;

typedef struct sim_panel {
    fxl_app_t *app;
    int width, height, format;
    uint32_t *fb;  /* 0xRRGGBB per pixel: what the panel shows */
} sim_panel_t;

static volatile sig_atomic_t g_stop, g_reset;

static void on_term(int sig) { (void)sig; g_stop = 1; }
static void on_usr1(int sig) { (void)sig; g_reset = 1; }

static void on_signal(int sig, void (*fn)(int), int flags)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = fn;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = flags;
    sigaction(sig, &sa, NULL);
}

const char *const fxl_sim_format_names[FXL_FMT_COUNT] = {
    "rgb565le", "rgb565be", "rgb888", "gray8", "gray4", "mono1"
};

int fxl_sim_parse_format(const char *s)
{
    int i;
    if (strcmp(s, "rgb565") == 0)   /* serve's and play's default name for rgb565le */
        s = "rgb565le";
    for (i = 0; i < FXL_FMT_COUNT; i++)
        if (strcmp(s, fxl_sim_format_names[i]) == 0)
            return fxl_format_enabled((fxl_format_t)i) ? i : -1;
    return -1;
}

/* Options of serve alone: the live link (its faults, rate and credit window), the recording
 * of it, the flash file and the resets. play feeds a recorded stream to the loop with no link,
 * so it refuses them rather than ignore them (play --drop-every 3 injected no fault). */
static int serve_only(const char *a)
{
    static const char *const names[] = { "--pty", "--tcp", "--rxbuf", "--rate", "--delay-us",
                                         "--flip-every", "--drop-every", "--reset-after",
                                         "--record", "--flash", "--clock-step" };
    size_t i;
    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(a, names[i]) == 0)
            return 1;
    return 0;
}

/* cmd is "serve", "play", or "render" for render STREAM (which is play) */
static void usage(const char *cmd)
{
    int play = strcmp(cmd, "serve") != 0;
    if (play)
        fprintf(stderr,
                "usage: fixel-sim play STREAM [-o OUT.ppm] [options]   (also: render STREAM)\n"
                "  Runs a recorded host->device byte stream through the device loop and writes\n"
                "  the panel (what the last DRAW_FRAME flushed) as a binary PPM. STREAM - reads\n"
                "  standard input, read once front to back (a pipe will do); a file named - is ./-\n"
                "  An empty STREAM is an error (status 2), not a blank frame.\n"
                "  -o FILE, --out FILE   the image (default out.ppm); also --output FILE, as render;\n"
                "                        FILE - is standard output (refused when a terminal)\n");
    else
        fprintf(stderr,
                "usage: fixel-sim serve (--pty | --tcp HOST:PORT) [options]\n"
                "  --pty                 serve on a new pty; its path is the first line printed\n"
                "  --tcp HOST:PORT       serve on TCP (one host at a time); HOST an IPv4 address\n"
                "                        (127.0.0.1, or 0.0.0.0 for every interface), PORT 1..65535\n");
    fprintf(stderr,
            "  --width N --height N  panel size (default 160 x 120)\n"
            "  --format F            rgb565 rgb565be rgb888 gray8 gray4 mono1 (default rgb565)\n"
            "  --band-rows N, --bands N  rows rendered at once, 0..%d (default 16; 0 or N past\n"
            "                        the height: the whole panel in one band; render takes both\n"
            "                        spellings and the same range)\n"
            "  --max-payload N       largest frame payload, 256..4096 (default 1024)\n"
            "  --mesh-bytes N        mesh store, 0..1073741824 (default 262144)\n", (int)FXL_MAX_DIM);
    if (play) {
        fprintf(stderr,
                "  serve's link options (receive buffer, byte rate, faults, resets, recording,\n"
                "  flash) are refused: a recorded stream has no link.\n"
                "Exit status: 0 ok, 2 a bad argument or an unreadable STREAM, 3 the device loop\n"
                "  could not be set up (memory), 4 OUT.ppm could not be written: it goes to a\n"
                "  temporary file beside it, renamed over it once complete, so an older file keeps\n"
                "  what it held. On stderr, a count of the stream's failed requests (if any) comes\n"
                "  first; the reason for status 2 or 4 is the last line.\n");
        return;
    }
    fprintf(stderr,
            "  --rxbuf N             receive buffer bytes = the credit window, 1..16777216\n"
            "                        (default 4096)\n"
            "  --rate N              link byte rate each way, bytes/s (0 = unthrottled; 921600 baud = 92160)\n"
            "  --delay-us N          processing delay per received frame (a slow device)\n"
            "  --flip-every N        flip one bit of every Nth byte received\n"
            "  --drop-every N        drop every Nth frame the device sends (lost ACKs)\n"
            "  --reset-after N       reset the device (new session) once, after N frames\n"
            "  --record FILE         write every byte received to FILE: to a temporary file\n"
            "                        beside it, renamed over FILE when serve stops (a write\n"
            "                        error stops serve with status 4 and FILE keeps what it held)\n"
            "  --flash FILE          bootloader flash kept in FILE (IMAGE_* messages, REBOOT)\n"
            "  --clock-step N        the stage clock advances N ticks at each read instead of\n"
            "                        following time (0: real time, 1 MHz): STATS times by count\n"
            "  SIGUSR1 resets the device (new session, empty scene); SIGTERM stops.\n"
            "Exit status: 0 ok, 2 a bad argument, 3 the board could not be set up (pty, TCP,\n"
            "  flash file, memory), 4 the --record stream could not be written: it goes to a\n"
            "  temporary file beside FILE, renamed over it once complete, so an older file keeps\n"
            "  what it held.\n");
}

int fxl_sim_dash_value(const char *cmd, const char *opt, const char *v, int numeric)
{
    /* -o '' was opened as a file named "" (ENOENT: "cannot write : No such file or
     * directory", status 4, as if the disk had failed); a number option's parser names it */
    if (v[0] == '\0' && !numeric) {
        fprintf(stderr, "fixel-sim %s: %s needs a value, not an empty word\n", cmd, opt);
        return 1;
    }
    if (v[0] != '-' || (numeric && v[1] >= '0' && v[1] <= '9'))
        return 0;
    if (strcmp(v, "-") == 0 && (strcmp(opt, "-o") == 0 || strcmp(opt, "--output") == 0 ||
                                strcmp(opt, "--out") == 0))
        return 0;   /* the image on standard output */
    if (numeric)
        fprintf(stderr, "fixel-sim %s: %s needs a number, and '%s' is an option\n", cmd, opt, v);
    else
        fprintf(stderr, "fixel-sim %s: %s needs a value, and '%s' is an option (a file whose "
                "name starts with '-': ./%s)\n", cmd, opt, v, v);
    return 1;
}

int fxl_sim_stdout_ok(const char *cmd, const char *out)
{
    if (strcmp(out, "-") != 0 || !isatty(STDOUT_FILENO))
        return 1;
    fprintf(stderr, "fixel-sim %s: -o -: standard output is a terminal, and the image is binary: "
            "redirect it to a file or a pipe, or give -o a file name\n", cmd);
    return 0;
}

const char *fxl_sim_out_name(const char *out)
{
    return strcmp(out, "-") == 0 ? "standard output" : out;
}

/* A decimal number 0..UINT32_MAX, nothing else (no sign, no trailing characters). */
static int parse_u32(const char *s, uint32_t *out)
{
    char *end;
    unsigned long v;
    if (*s < '0' || *s > '9')
        return -1;
    errno = 0;
    v = strtoul(s, &end, 10);
    if (*end != '\0' || errno == ERANGE || v > 0xFFFFFFFFul)
        return -1;
    *out = (uint32_t)v;
    return 0;
}

/* --tcp HOST:PORT into host (an IPv4 address, as the TCP link binds) and port 1..65535; -1
 * after a message naming the value. A malformed address is a bad argument, status 2: it was
 * "bad address", status 3, as if the board could not be set up. */
static int parse_tcp(const char *spec, char *host, size_t host_cap, uint32_t *port)
{
    const char *colon = strrchr(spec, ':'), *why = NULL;
    size_t hl = colon ? (size_t)(colon - spec) : 0;
    struct in_addr a;
    if (!colon || hl == 0)
        why = "wants HOST:PORT, e.g. 127.0.0.1:5555";
    else if (parse_u32(colon + 1, port) != 0 || *port == 0 || *port > 65535u)
        why = "the port is not 1..65535";
    else if (hl >= host_cap)
        why = "HOST is not an IPv4 address such as 127.0.0.1";
    if (!why) {
        memcpy(host, spec, hl);
        host[hl] = '\0';
        if (inet_pton(AF_INET, host, &a) != 1)
            why = "HOST is not an IPv4 address such as 127.0.0.1";
    }
    if (why) {
        fprintf(stderr, "fixel-sim serve: bad value '%s' for --tcp: %s\n", spec, why);
        return -1;
    }
    return 0;
}

/* The option's field, or NULL when A is not a number option (str_field: a text option) */
static uint32_t *num_field(sim_opts_t *o, const char *a)
{
    return strcmp(a, "--width") == 0 ? &o->width
         : strcmp(a, "--height") == 0 ? &o->height
         : strcmp(a, "--band-rows") == 0 || strcmp(a, "--bands") == 0 ? &o->band_rows  /* render's */
         : strcmp(a, "--rxbuf") == 0 ? &o->rxbuf
         : strcmp(a, "--rate") == 0 ? &o->rate
         : strcmp(a, "--delay-us") == 0 ? &o->delay_us
         : strcmp(a, "--flip-every") == 0 ? &o->flip_every
         : strcmp(a, "--drop-every") == 0 ? &o->drop_every
         : strcmp(a, "--max-payload") == 0 ? &o->max_payload
         : strcmp(a, "--mesh-bytes") == 0 ? &o->mesh_bytes
         : strcmp(a, "--reset-after") == 0 ? &o->reset_after
         : strcmp(a, "--clock-step") == 0 ? &o->clock_step : NULL;
}

static const char **str_field(sim_opts_t *o, const char *a)
{
    return strcmp(a, "--tcp") == 0 ? &o->tcp
         : strcmp(a, "--record") == 0 ? &o->record
         : strcmp(a, "--flash") == 0 ? &o->flash
         : strcmp(a, "-o") == 0 || strcmp(a, "--out") == 0 || strcmp(a, "--output") == 0 ? &o->out
         : NULL;
}

static int parse(int argc, char **argv, sim_opts_t *o)
{
    int i, play = strcmp(argv[0], "serve") != 0;
    memset(o, 0, sizeof *o);
    o->width = 160;
    o->height = 120;
    o->band_rows = 16;
    o->format = FXL_FMT_RGB565_LE;
    o->rxbuf = 4096;
    o->max_payload = 1024;
    o->mesh_bytes = 262144;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) { usage(argv[0]); exit(0); }
        if (play && serve_only(a)) {
            fprintf(stderr, "fixel-sim %s: %s is a serve option: a recorded stream has no link "
                    "(see fixel-sim serve --help)\n", argv[0], a);
            return -1;
        }
        if (!play && (strcmp(a, "-o") == 0 || strcmp(a, "--out") == 0 || strcmp(a, "--output") == 0)) {
            fprintf(stderr, "fixel-sim serve: %s is a play option: the host reads serve's panel "
                    "(fixel capture)\n", a);
            return -1;
        }
        if (strcmp(a, "--pty") == 0) { o->use_pty = 1; continue; }
        if (a[0] != '-' || a[1] == '\0') {   /* "-": the stream on stdin */
            if (!play) {
                fprintf(stderr, "fixel-sim serve: unexpected %s (a recorded stream is rendered by "
                        "fixel-sim play STREAM)\n", a);
                return -1;
            }
            if (o->input) { fprintf(stderr, "fixel-sim %s: unexpected %s\n", argv[0], a); return -1; }
            o->input = a;
            continue;
        }
        {
            uint32_t *n = num_field(o, a);
            const char **str = str_field(o, a);
            if (!n && !str && strcmp(a, "--format") != 0) {
                /* before the value: a last unknown word was "needs a value" */
                fprintf(stderr, "fixel-sim %s: unknown option %s\n", argv[0], a);
                usage(argv[0]);
                return -1;
            }
            if (!v) { fprintf(stderr, "fixel-sim %s: %s needs a value\n", argv[0], a); return -1; }
            if (fxl_sim_dash_value(argv[0], a, v, n != NULL))
                return -1;
            i++;
            if (str) {
                *str = v;
            } else if (!n) {
                o->format = fxl_sim_parse_format(v);
                if (o->format < 0) {   /* it was "fixel-sim: unknown --format", naming no value */
                    fprintf(stderr, "fixel-sim %s: unknown or disabled format '%s' (rgb565 "
                            "rgb565be rgb888 gray8 gray4 mono1)\n", argv[0], v);
                    return -1;
                }
            } else if (parse_u32(v, n) != 0 || (n == &o->band_rows && *n > FXL_MAX_DIM)) {
                /* bands: 0..FXL_MAX_DIM, as render takes them (it was any 32-bit count here) */
                if (n == &o->band_rows)
                    fprintf(stderr, "fixel-sim %s: bad value '%s' for %s (rows 0..%d)\n", argv[0], v, a,
                            (int)FXL_MAX_DIM);
                else
                    fprintf(stderr, "fixel-sim %s: bad value '%s' for %s\n", argv[0], v, a);
                return -1;
            }
        }
    }
    if (o->use_pty && o->tcp) {   /* the pty was served and --tcp ignored */
        fprintf(stderr, "fixel-sim serve: --pty or --tcp, not both\n");
        return -1;
    }
    if (o->width < 1 || o->height < 1 || o->width > FXL_MAX_DIM || o->height > FXL_MAX_DIM) {
        fprintf(stderr, "fixel-sim: panel size out of range\n");
        return -1;
    }
    if (o->max_payload < PROTO_DEFAULT_PAYLOAD || o->max_payload > PROTO_MAX_PAYLOAD) {
        fprintf(stderr, "fixel-sim: --max-payload must be %u..%u\n", PROTO_DEFAULT_PAYLOAD, PROTO_MAX_PAYLOAD);
        return -1;
    }
    if (o->mesh_bytes > (1u << 30)) {
        /* with the rest of the device memory, a larger store passes the 4 GiB the loop's
         * layout allows: it was "invalid configuration (max payload?)", status 3 */
        fprintf(stderr, "fixel-sim: --mesh-bytes must be 0..1073741824\n");
        return -1;
    }
    if (o->rxbuf == 0 || o->rxbuf > (1u << 24)) {
        fprintf(stderr, "fixel-sim: --rxbuf must be 1..16777216\n");
        return -1;
    }
    if (o->band_rows < 1 || o->band_rows > o->height)
        o->band_rows = o->height;
    if (o->format == FXL_FMT_MONO1 && o->band_rows % 8 && o->band_rows != o->height)
        o->band_rows = (o->band_rows + 7) / 8 * 8;
    if (o->band_rows > o->height)   /* MONO1 pages: rounded up past the panel, one band */
        o->band_rows = o->height;
    return 0;
}

/* The virtual panel: keeps each flushed rectangle, read from the band the loop rendered. */
static void panel_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    sim_panel_t *p = (sim_panel_t *)user;
    int band_y0 = rect->y / p->app->cfg.panel.band_rows * p->app->cfg.panel.band_rows;
    int x, y;
    (void)pixels;
    (void)stride;
    for (y = rect->y; y < rect->y + rect->h; y++)
        for (x = rect->x; x < rect->x + rect->w; x++)
            p->fb[(size_t)y * (size_t)p->width + (size_t)x] =
                fxl_get_pixel(p->app->band, (uint16_t)p->width, (fxl_format_t)p->format, x, y - band_y0);
}

static int write_ppm(const sim_panel_t *p, const char *path)
{
    size_t i, n = (size_t)p->width * (size_t)p->height;
    uint8_t *rgb = malloc(n * 3u);
    int rc;
    if (!rgb) {
        fprintf(stderr, "fixel-sim: out of memory for the %dx%d image\n", p->width, p->height);
        return -1;
    }
    for (i = 0; i < n; i++) {
        rgb[3u * i] = FXL_RED(p->fb[i]);
        rgb[3u * i + 1u] = FXL_GREEN(p->fb[i]);
        rgb[3u * i + 2u] = FXL_BLUE(p->fb[i]);
    }
    rc = fxl_sim_write_ppm(path, rgb, p->width, p->height);
    if (rc != 0)
        fprintf(stderr, "fixel-sim: cannot write %s: %s\n", fxl_sim_out_name(path), strerror(errno));
    free(rgb);
    return rc;
}

static uint16_t seed_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint16_t)((uint32_t)ts.tv_nsec ^ (uint32_t)getpid() ^ (uint32_t)ts.tv_sec);
}

/* Builds the app for the options; mem and fb are allocated here (the simulator is a host
 * program; the loop itself never allocates). */
static fxl_app_anim_t g_anim;

static int make_app(const sim_opts_t *o, fxl_app_t *app, const hal_link_t *link, sim_panel_t *panel,
                    void **mem, int replay)
{
    fxl_app_config_t cfg;
    size_t bytes;
    int rc;
    fxl_app_config_defaults(&cfg);
    cfg.link = *link;
    if (o->clock_step)
        sim_clock_init_step(&cfg.clock, o->clock_step);
    else
        sim_clock_init(&cfg.clock);
    cfg.panel.width = (uint16_t)o->width;
    cfg.panel.height = (uint16_t)o->height;
    cfg.panel.format = (uint8_t)o->format;
    cfg.panel.band_rows = (uint16_t)o->band_rows;
    cfg.panel.flush = panel_flush;
    cfg.panel.flush_user = panel;
    cfg.max_payload = (uint16_t)o->max_payload;
    cfg.max_meshes = 32;
    cfg.max_objects = 64;
    cfg.max_vertices = 65535;
    cfg.vert_cap = 131072;
    cfg.tri_cap = 131072;
    cfg.mesh_bytes = o->mesh_bytes;
    cfg.session_seed = seed_now();
    cfg.replay = (uint8_t)replay;
    bytes = fxl_app_mem_bytes(&cfg);
    if (bytes == 0) {
        fprintf(stderr, "fixel-sim: invalid configuration (max payload 256..4096?)\n");
        return -1;
    }
    *mem = malloc(bytes);
    panel->app = app;
    panel->width = o->width;
    panel->height = o->height;
    panel->format = o->format;
    panel->fb = (uint32_t *)calloc((size_t)o->width * (size_t)o->height, sizeof(uint32_t));
    if (!*mem || !panel->fb) {
        fprintf(stderr, "fixel-sim: out of memory for a %ux%u panel and %zu bytes of device "
                "memory\n", (unsigned)o->width, (unsigned)o->height, bytes);
        goto fail;
    }
    rc = fxl_app_init(app, &cfg, *mem, bytes);
    if (rc != FXL_OK) {
        fprintf(stderr, "fixel-sim: device loop init failed: %s\n", fxl_status_str(rc));
        goto fail;
    }
    /* skinned animation and picking: messages 0x50-0x5F */
    if (fxl_app_anim_attach(&g_anim, app) != FXL_OK) {
        fprintf(stderr, "fixel-sim: cannot add the animation handler\n");
        goto fail;
    }
    return 0;
fail:
    free(*mem);
    free(panel->fb);
    *mem = NULL;
    panel->fb = NULL;
    return -1;
}

int fxl_sim_serve_main(int argc, char **argv)
{
    sim_opts_t o;
    sim_link_t link;
    hal_link_t hal;
    static fxl_app_t app;
    static sim_boot_t boot;
    sim_panel_t panel;
    sim_out_t rec;
    void *mem = NULL;
    char path[256];
    uint32_t frames = 0;
    int reset_done = 0, rc = 0;
    if (parse(argc, argv, &o) != 0)
        return 2;
    if (!o.use_pty && !o.tcp) {
        usage(argv[0]);
        return 2;
    }
    memset(&link, 0, sizeof link);
    link.fd = link.listen_fd = -1;
    if (o.use_pty) {
        if (sim_link_open_pty(&link, path, sizeof path) != 0)
            return 3;   /* a failed open has closed what it opened, as the TCP one does */
    } else {
        char host[INET_ADDRSTRLEN];
        uint32_t port = 0;
        if (parse_tcp(o.tcp, host, sizeof host, &port) != 0)
            return 2;
        if (sim_link_open_tcp(&link, host, (int)port) != 0)
            return 3;
        snprintf(path, sizeof path, "socket://%s", o.tcp);
    }
    link.rate = o.rate;
    link.delay_us = o.delay_us;
    link.flip_every = o.flip_every;
    link.drop_every = o.drop_every;
    memset(&rec, 0, sizeof rec);
    if (o.record) {
        if (sim_out_open(&rec, o.record) != 0) {
            fprintf(stderr, "fixel-sim: --record %s: %s\n", o.record, strerror(errno));
            sim_link_close(&link);
            return 4;
        }
        link.record = rec.f;
    }
    if (sim_link_init(&link, o.rxbuf, &hal) != 0 || make_app(&o, &app, &hal, &panel, &mem, 0) != 0) {
        sim_link_close(&link);
        if (o.record)
            sim_out_discard(&rec);
        return 3;
    }
    if (o.flash && sim_boot_attach(&boot, &app, o.flash) != 0) {
        rc = 3;
        goto out;
    }
    /* sigaction, not signal(): in a strict C99/POSIX build signal() installs a handler for
     * one delivery only, so a second SIGUSR1 (a second reset) killed the simulator. TERM and
     * INT stay one-shot on purpose: a second one stops a simulator that hangs on its way out. */
    on_signal(SIGTERM, on_term, SA_RESETHAND);
    on_signal(SIGINT, on_term, SA_RESETHAND);
    on_signal(SIGUSR1, on_usr1, 0);
    signal(SIGPIPE, SIG_IGN);
    printf("%s\n", path);
    fflush(stdout);
    while (!g_stop) {
        uint32_t moved;
        int handled;
        if (g_reset || (o.reset_after && !reset_done && frames >= o.reset_after)) {
            g_reset = 0;
            reset_done = 1;
            link.count = 0; /* a reset loses what the UART held */
            fxl_app_restart(&app, (uint16_t)(fxl_app_session(&app) + seed_now()));
            fprintf(stderr, "fixel-sim: device reset, session %04x\n", fxl_app_session(&app));
        }
        /* a poll reads on through what comes in meanwhile (a host's next request, sent as soon
         * as the answer to the Nth frame arrived): capped, the reset comes after exactly N */
        link.frames_capped = o.reset_after && !reset_done;
        link.frames_left = link.frames_capped ? o.reset_after - frames : 0;
        moved = sim_link_pump(&link);
        if (link.record_err) /* the recording would not hold the session: stop, as it asked */
            break;
        handled = fxl_app_poll(&app);
        sim_boot_poll(&boot, &app);
        frames += (uint32_t)handled;
        if (!moved && !handled && link.count == 0)
            sim_link_wait(&link, 20);
    }
out:
    sim_link_close(&link);
    sim_boot_close(&boot);
    free(mem);
    free(panel.fb);
    if (o.record && (link.record_err || rc != 0)) {
        /* a recording that does not hold the whole session replaces nothing */
        sim_out_discard(&rec);
        if (link.record_err) {
            fprintf(stderr, "fixel-sim: --record %s: %s; nothing recorded, the file keeps what it "
                    "held\n", o.record, strerror(link.record_err));
            rc = 4;
        }
    } else if (o.record && sim_out_commit(&rec) != 0) {
        fprintf(stderr, "fixel-sim: --record %s: %s; nothing recorded, the file keeps what it held\n",
                o.record, strerror(errno));
        rc = 4;
    }
    return rc;
}

/* A link for play: input comes through fxl_app_feed, replies go nowhere. */
static size_t null_read(void *ctx, uint8_t *buf, size_t n) { (void)ctx; (void)buf; (void)n; return 0; }
static size_t null_write(void *ctx, const uint8_t *buf, size_t n) { (void)ctx; (void)buf; return n; }

int fxl_sim_play_main(int argc, char **argv)
{
    sim_opts_t o;
    hal_link_t hal;
    static fxl_app_t app;
    sim_panel_t panel;
    void *mem = NULL;
    uint8_t buf[4096];
    size_t n, total;
    FILE *f;
    const char *name;
    int rc, read_err, from_stdin;
    if (parse(argc, argv, &o) != 0)
        return 2;
    if (!o.out)
        o.out = "out.ppm";
    if (!o.input) {
        usage("play");
        return 2;
    }
    if (!fxl_sim_stdout_ok(argv[0], o.out))
        return 2;
    /* the stream first: a missing one was reported only after the device memory (up to a GiB
     * of mesh store) had been allocated, and as perror's bare "FILE: reason". "-" is stdin
     * (it was refused as an unknown option): the stream is read once, front to back, so a
     * pipe serves as well as a file. */
    from_stdin = strcmp(o.input, "-") == 0;
    name = from_stdin ? "standard input" : o.input;
    f = from_stdin ? stdin : fopen(o.input, "rb");
    if (!f) {
        fprintf(stderr, "fixel-sim %s: cannot read %s: %s\n", argv[0], name, strerror(errno));
        return 2;
    }
    memset(&hal, 0, sizeof hal);
    hal.read = null_read;
    hal.write = null_write;
    hal.rx_capacity = o.rxbuf;
    if (make_app(&o, &app, &hal, &panel, &mem, 1) != 0) {
        if (!from_stdin)
            fclose(f);
        return 3;
    }
    total = 0;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0) {
        fxl_app_feed(&app, buf, n);
        total += n;
    }
    read_err = ferror(f) ? errno : 0;
    if (!from_stdin)
        fclose(f);
    /* what the stream did first, then the reason for the status last: the count came after
     * "cannot write", as if the failed requests were why OUT.ppm was not written */
    if (app.stats[PROTO_STAT_ERRORS_SENT])
        fprintf(stderr, "fixel-sim %s: %u request(s) of the stream failed (last: %s)\n", argv[0],
                (unsigned)app.stats[PROTO_STAT_ERRORS_SENT], app.last_error.msg);
    if (read_err) {   /* a stream cut by a read error is not rendered */
        fprintf(stderr, "fixel-sim %s: cannot read %s: %s\n", argv[0], name, strerror(read_err));
        rc = 2;
    } else if (total == 0) {   /* an empty stream was played as a blank frame, status 0 */
        fprintf(stderr, "fixel-sim %s: %s is empty: no stream to play\n", argv[0], name);
        rc = 2;
    } else {
        rc = write_ppm(&panel, o.out) == 0 ? 0 : 4;
    }
    free(mem);
    free(panel.fb);
    return rc;
}
