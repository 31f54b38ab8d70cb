/* Panel drivers against controller models: the model's RAM must equal the framebuffer, and
 * a dirty-rectangle flush must send exactly the bytes of its window. */
#include "fxt.h"
#include "fake_bus.h"
#include "panel_models.h"

#include "fixel/drivers/i2c_bus.h"
#include "fixel/drivers/ili9341.h"
#include "fixel/drivers/ssd0323.h"
#include "fixel/drivers/ssd1306.h"
#include "fixel/drivers/st7789.h"

static uint8_t fb[320 * 320 * 2];
static uint8_t band[320 * 320 * 2];
static uint32_t rng = 1;

static uint8_t rnd(void)
{
    rng = rng * 1103515245u + 12345u;
    return (uint8_t)(rng >> 16);
}

static void fill_random(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; i++)
        fb[i] = rnd();
}

/* Copies the rows [y, y + h) of a framebuffer with row_bytes per row into the band buffer
 * (as the renderer would have drawn them) and flushes rect; the band is scribbled over when
 * flush returns, so a driver that kept sending from it afterwards would be caught.
 * first_byte: offset of the rectangle's first pixel within a row. */
static void flush_rect(fxl_flush_fn flush, void *user, fxl_rect_t r, uint32_t row_bytes,
                       uint32_t first_byte, uint32_t src_row)
{
    uint32_t rows = (uint32_t)r.h;
    memcpy(band, fb + src_row * row_bytes, rows * row_bytes);
    flush(user, &r, band + first_byte, row_bytes);
    memset(band, 0xEE, rows * row_bytes);
}

/* ------------------------------------------------------------------ DCS panels */

static int dcs_ram_matches(const dcs_model_t *m, const dcs_panel_t *p, uint32_t *bad_x, uint32_t *bad_y)
{
    uint32_t x, y;
    for (y = 0; y < p->cfg.height; y++)
        for (x = 0; x < p->cfg.width; x++) {
            const uint8_t *px = fb + (y * p->cfg.width + x) * 2u;
            uint16_t want = p->cfg.format == FXL_FMT_RGB565_BE ? (uint16_t)(px[0] << 8 | px[1])
                                                               : (uint16_t)(px[1] << 8 | px[0]);
            int idx = dcs_model_ram_index(m, x + p->cfg.col_offset, y + p->cfg.row_offset);
            if (idx < 0 || m->ram[idx] != want) {
                *bad_x = x;
                *bad_y = y;
                return 0;
            }
        }
    return 1;
}

static void dcs_full_frame(dcs_panel_t *p, fake_bus_t *bus, fxl_flush_fn flush, uint32_t band_rows)
{
    uint32_t y, rb = p->cfg.width * 2u, expect = 0;
    fake_bus_reset_counts(bus);
    for (y = 0; y < p->cfg.height; y += band_rows) {
        uint32_t rows = p->cfg.height - y < band_rows ? p->cfg.height - y : band_rows;
        fxl_rect_t r;
        r.x = 0; r.y = (int16_t)y; r.w = (int16_t)p->cfg.width; r.h = (int16_t)rows;
        flush_rect(flush, p, r, rb, 0, y);
        expect += 3u + 8u + rb * rows;
    }
    FXT_CHECK_EQ_I(bus->cmd_bytes + bus->data_bytes, expect);
}

static void test_st7789_init_sequence(void)
{
    static dcs_model_t m;
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 0);
    st7789_config_240x240(&cfg);
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
    FXT_CHECK_EQ_I(m.asleep, 0);
    FXT_CHECK_EQ_I(m.display_on, 1);
    FXT_CHECK_EQ_I(m.colmod, 0x55);
    FXT_CHECK_EQ_I(m.inverted, 1);
    FXT_CHECK_EQ_I(m.madctl, 0);
    FXT_CHECK(bus.delays_ms >= 270);
}

static void test_st7789_init_without_delays_is_caught(void)
{
    static dcs_model_t m;
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    dcs_model_init(&m, 240, 320);
    /* a bus whose delay hook does nothing: the model sees SLPOUT right after SWRESET */
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, NULL, 0);
    st7789_config_240x240(&cfg);
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    FXT_CHECK(m.errors > 0);
}

static void test_st7789_frame_in_bands(void)
{
    static dcs_model_t m;
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    uint32_t bx = 0, by = 0;
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 0);
    st7789_config_240x240(&cfg);
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    fill_random(240 * 240 * 2);
    dcs_full_frame(&lcd, &bus, st7789_flush, 16);
    FXT_CHECK_MSG(dcs_ram_matches(&m, &lcd, &bx, &by), "pixel (%u, %u) differs", bx, by);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
    FXT_CHECK_EQ_I(bus.done_calls, 15); /* one flush-done per band */
}

static void test_st7789_dirty_rects_exact_bytes_async(void)
{
    static dcs_model_t m;
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    uint32_t bx = 0, by = 0, i, expect = 0, rb = 240 * 2;
    /* {x, y, w, h} and the part that is on the panel */
    static const int16_t rects[][4] = {{10, 20, 31, 17}, {200, 300, 40, 20}, {0, 0, 1, 1},
                                       {239, 5, 1, 9}, {230, 310, 30, 30}, {-5, 100, 12, 3}};
    static const int16_t onscreen[][2] = {{31, 17}, {40, 20}, {1, 1}, {1, 9}, {10, 10}, {7, 3}};
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 1);
    st7789_config_240x320(&cfg);
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    fill_random(240 * 320 * 2);
    dcs_full_frame(&lcd, &bus, st7789_flush, 40);
    FXT_CHECK_MSG(dcs_ram_matches(&m, &lcd, &bx, &by), "full frame: pixel (%u, %u)", bx, by);

    fake_bus_reset_counts(&bus);
    for (i = 0; i < sizeof rects / sizeof rects[0]; i++) {
        fxl_rect_t r;
        int32_t y, x;
        int32_t y0 = rects[i][1] < 0 ? 0 : rects[i][1];
        r.x = rects[i][0]; r.y = rects[i][1]; r.w = rects[i][2]; r.h = rects[i][3];
        /* change the pixels inside the rectangle (on the panel) only */
        for (y = y0; y < r.y + r.h && y < 320; y++)
            for (x = r.x < 0 ? 0 : r.x; x < r.x + r.w && x < 240; x++) {
                fb[(y * 240 + x) * 2] = rnd();
                fb[(y * 240 + x) * 2 + 1] = rnd();
            }
        /* the band starts at the rectangle's first on-screen row; pixels -> its first pixel,
         * which for a rectangle starting left of the panel lies before the row: point at
         * x = 0 and shift the rectangle accordingly */
        {
            fxl_rect_t rr = r;
            int32_t rows = onscreen[i][1];
            if (rr.x < 0) { rr.w = (int16_t)(rr.w + rr.x); rr.x = 0; }
            rr.y = (int16_t)y0;
            rr.h = (int16_t)rows;
            flush_rect(st7789_flush, &lcd, rr, rb, (uint32_t)rr.x * 2u, (uint32_t)y0);
        }
        expect += 11u + (uint32_t)onscreen[i][0] * (uint32_t)onscreen[i][1] * 2u;
    }
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, expect);
    FXT_CHECK_MSG(dcs_ram_matches(&m, &lcd, &bx, &by), "dirty: pixel (%u, %u)", bx, by);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

static void test_st7789_little_endian_band_via_scratch_async(void)
{
    static dcs_model_t m;
    static uint8_t scratch[240 * 4];
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    uint32_t bx = 0, by = 0;
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 1);
    st7789_config_240x240(&cfg);
    cfg.format = FXL_FMT_RGB565_LE;
    cfg.scratch = scratch;
    cfg.scratch_bytes = 100; /* smaller than a row: rows go out in several pieces */
    FXT_CHECK(dcs_scratch_bytes(240) == sizeof scratch);
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    fill_random(240 * 240 * 2);
    dcs_full_frame(&lcd, &bus, st7789_flush, 24);
    FXT_CHECK_MSG(dcs_ram_matches(&m, &lcd, &bx, &by), "pixel (%u, %u)", bx, by);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

static void test_st7789_mirrored_240x240_uses_row_offset(void)
{
    static dcs_model_t m;
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    uint32_t x, y, bad = 0;
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 0);
    st7789_config_240x240(&cfg);
    cfg.madctl = DCS_MADCTL_MY | DCS_MADCTL_MX; /* rotated 180 degrees */
    cfg.row_offset = 80;
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    fill_random(240 * 240 * 2);
    dcs_full_frame(&lcd, &bus, st7789_flush, 60);
    /* independent of the model's mapping: logical (x, y + 80) lands at RAM column 239 - x,
     * row 319 - (y + 80), i.e. the visible 240 rows of a 240x240 glass wired to rows 0..239 */
    for (y = 0; y < 240; y++)
        for (x = 0; x < 240; x++) {
            const uint8_t *px = fb + (y * 240 + x) * 2u;
            if (m.ram[(319u - (y + 80u)) * 240u + (239u - x)] != (uint16_t)(px[0] << 8 | px[1]))
                bad++;
        }
    FXT_CHECK_EQ_I(bad, 0);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

/* Each quarter turn of a 240x240 and a 135x240 module: every pixel must land on the glass
 * (its part of the 240x320 RAM), turned clockwise by the right amount. Expected addresses are
 * written from the glass's geometry, not from MADCTL; the MADCTL and offsets of a turn are
 * those of the ST7789V address-direction table (MX mirrors the physical column and MY the
 * physical row, after MV), as widely used modules are driven: 240x240 turned three times is
 * MV|MY with column offset 80, not row offset 80. */
static void st7789_turn_case(void (*config)(st7789_config_t *), uint32_t gw, uint32_t gh,
                             uint32_t c0, uint32_t r0, uint8_t turns)
{
    static dcs_model_t m;
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    uint32_t x, y, bad = 0, bx = 0, by = 0;
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 0);
    config(&cfg);
    st7789_config_rotate(&cfg, turns);
    FXT_CHECK_EQ_I(cfg.width, turns & 1u ? gh : gw);
    FXT_CHECK_EQ_I(cfg.height, turns & 1u ? gw : gh);
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    FXT_CHECK_EQ_I(m.madctl, cfg.madctl);
    fill_random((uint32_t)cfg.width * cfg.height * 2u);
    dcs_full_frame(&lcd, &bus, st7789_flush, 40);
    for (y = 0; y < cfg.height; y++)
        for (x = 0; x < cfg.width; x++) {
            const uint8_t *px = fb + (y * cfg.width + x) * 2u;
            uint32_t col, row; /* on the glass, from its top-left corner */
            switch (turns) {
            case 0: col = x; row = y; break;
            case 1: col = gw - 1u - y; row = x; break;
            case 2: col = gw - 1u - x; row = gh - 1u - y; break;
            default: col = y; row = gh - 1u - x; break;
            }
            if (m.ram[(r0 + row) * 240u + c0 + col] != (uint16_t)(px[0] << 8 | px[1]))
                bad++;
        }
    FXT_CHECK_MSG(bad == 0, "%ux%u turned %u: %u pixels off the glass or misplaced", gw, gh,
                  turns, bad);
    FXT_CHECK_MSG(dcs_ram_matches(&m, &lcd, &bx, &by), "model: pixel (%u, %u)", bx, by);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

static void test_st7789_quarter_turns_land_on_the_glass(void)
{
    static dcs_model_t m;
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    uint32_t x, y, bad = 0;
    uint8_t t;
    for (t = 0; t < 4; t++) {
        st7789_turn_case(st7789_config_240x240, 240, 240, 0, 0, t);
        st7789_turn_case(st7789_config_135x240, 135, 240, 52, 40, t);
        st7789_turn_case(st7789_config_240x320, 240, 320, 0, 0, t);
    }
    /* the same, set by hand as the table in st7789.h gives it: 240x240 turned three times */
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 0);
    st7789_config_240x240(&cfg);
    cfg.madctl = DCS_MADCTL_MV | DCS_MADCTL_MY;
    cfg.col_offset = 80;
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    fill_random(240 * 240 * 2);
    dcs_full_frame(&lcd, &bus, st7789_flush, 60);
    for (y = 0; y < 240; y++)
        for (x = 0; x < 240; x++) {
            const uint8_t *px = fb + (y * 240 + x) * 2u;
            if (m.ram[(239u - x) * 240u + y] != (uint16_t)(px[0] << 8 | px[1]))
                bad++;
        }
    FXT_CHECK_EQ_I(bad, 0);
}

static void test_ili9341_landscape(void)
{
    static dcs_model_t m;
    fake_bus_t bus;
    ili9341_t lcd;
    ili9341_config_t cfg;
    uint32_t x, y, bad = 0, bx = 0, by = 0;
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 1);
    ili9341_config_320x240(&cfg);
    FXT_CHECK_EQ_I(ili9341_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    FXT_CHECK_EQ_I(m.madctl, DCS_MADCTL_MV | DCS_MADCTL_BGR);
    FXT_CHECK_EQ_I(m.colmod, 0x55);
    FXT_CHECK_EQ_I(m.display_on, 1);
    fill_random(320 * 240 * 2);
    dcs_full_frame(&lcd, &bus, ili9341_flush, 16);
    FXT_CHECK_MSG(dcs_ram_matches(&m, &lcd, &bx, &by), "pixel (%u, %u)", bx, by);
    /* MV: screen x runs along RAM rows, screen y along RAM columns */
    for (y = 0; y < 240; y++)
        for (x = 0; x < 320; x++) {
            const uint8_t *px = fb + (y * 320 + x) * 2u;
            if (m.ram[x * 240u + y] != (uint16_t)(px[0] << 8 | px[1]))
                bad++;
        }
    FXT_CHECK_EQ_I(bad, 0);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

/* The RAM is 240 columns by 320 rows; MADCTL MV exchanges which of them CASET and RASET
 * address (ST7789V CASET/RASET restrictions, ILI9341 8.2.20/8.2.21: addresses past the end
 * are ignored). A visible area that does not fit the orientation is refused at init. */
static void test_dcs_init_checks_area_against_orientation(void)
{
    static dcs_model_t m;
    fake_bus_t bus;
    ili9341_t lcd;
    ili9341_config_t cfg;
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 0);

    ili9341_config_320x240(&cfg);
    cfg.madctl = DCS_MADCTL_BGR;            /* landscape size without the exchange */
    FXT_CHECK_EQ_I(ili9341_init(&lcd, &bus.bus, &cfg), HAL_BUS_EIO);
    ili9341_config_240x320(&cfg);
    cfg.madctl |= DCS_MADCTL_MV;            /* portrait size with the exchange */
    FXT_CHECK_EQ_I(ili9341_init(&lcd, &bus.bus, &cfg), HAL_BUS_EIO);
    st7789_config_240x240(&cfg);
    cfg.col_offset = 80;                    /* columns 80..319: only 240 exist without MV */
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_EIO);
    FXT_CHECK_EQ_I(bus.cmd_bytes, 0);       /* nothing sent for a refused configuration */

    /* the ones that fit, up to the last address each way */
    ili9341_config_320x240(&cfg);
    FXT_CHECK_EQ_I(ili9341_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    ili9341_config_240x320(&cfg);
    FXT_CHECK_EQ_I(ili9341_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    st7789_config_240x240(&cfg);
    cfg.madctl = DCS_MADCTL_MV;
    cfg.col_offset = 80;                    /* under MV, x runs along the 320 rows */
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    st7789_config_240x240(&cfg);
    cfg.row_offset = 80;
    FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

/* A fake bus whose fail_at-th operation (cmd or data, counted from 0) fails without sending:
 * a wire that reports an error (an SPI or DMA fault, a NAKed I2C transfer). */
typedef struct failing_bus {
    fake_bus_t f;               /* first: the fake's ops take this as their context */
    uint32_t ops, fail_at;
} failing_bus_t;

static int failing_cmd(void *ctx, const uint8_t *b, uint32_t n)
{
    failing_bus_t *fb = (failing_bus_t *)ctx;
    if (fb->ops++ == fb->fail_at)
        return HAL_BUS_EIO;
    return fake_bus_cmd(ctx, b, n);
}

static int failing_data(void *ctx, const uint8_t *b, uint32_t n)
{
    failing_bus_t *fb = (failing_bus_t *)ctx;
    if (fb->ops++ == fb->fail_at)
        return HAL_BUS_EIO;
    return fake_bus_data(ctx, b, n);
}

static const hal_bus_ops_t failing_ops = {failing_cmd, failing_data, fake_bus_delay, fake_bus_idle};

/* A flush that meets a bus error returns it and still completes (on_done once): a port that
 * double-buffers bands waits for on_done before it reuses a band, and would wait forever.
 * Every operation of the flush fails in turn: the window commands and parameters, a middle
 * row of a rectangle narrower than its band, a middle piece of a little-endian row. */
static void test_dcs_flush_bus_error_completes(void)
{
    static dcs_model_t m;
    static uint8_t scratch[16];
    failing_bus_t fb;
    st7789_t lcd;
    st7789_config_t cfg;
    fxl_rect_t r = {10, 20, 6, 3};
    uint32_t le, async, k, failed, sent0;
    for (le = 0; le < 2; le++)
        for (async = 0; async < 2; async++) {
            failed = 0;
            for (k = 0; k < 64; k++) {
                int rc;
                dcs_model_init(&m, 240, 320);
                fake_bus_init(&fb.f, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, (int)async);
                hal_bus_init(&fb.f.bus, &failing_ops, &fb);
                hal_bus_set_done(&fb.f.bus, fake_bus_count_done, &fb.f);
                fb.ops = 0;
                fb.fail_at = 0xFFFFFFFFu;
                st7789_config_240x240(&cfg);
                if (le) {
                    cfg.format = FXL_FMT_RGB565_LE;
                    cfg.scratch = scratch;
                    cfg.scratch_bytes = sizeof scratch; /* 8-byte pieces: a 12-byte row is two */
                }
                FXT_CHECK_EQ_I(st7789_init(&lcd, &fb.f.bus, &cfg), HAL_BUS_OK);
                sent0 = lcd.bytes_sent;
                fake_bus_reset_counts(&fb.f);
                fb.ops = 0;
                fb.fail_at = k;
                rc = dcs_flush_start(&lcd, &r, band, 240u * 2u); /* stride > row: one transfer a row */
                hal_bus_wait(&fb.f.bus);
                /* only a flush that went out whole counts as sent */
                FXT_CHECK_MSG(lcd.flushes == (rc == HAL_BUS_OK) &&
                              lcd.bytes_sent == sent0 + (rc == HAL_BUS_OK ? 11u + 6u * 2u * 3u : 0u),
                              "le %u async %u, op %u fails: rc %d, flushes %u, bytes_sent +%u", le,
                              async, k, rc, (unsigned)lcd.flushes, (unsigned)(lcd.bytes_sent - sent0));
                FXT_CHECK_MSG(fb.f.done_calls == 1, "le %u async %u, op %u fails: on_done %u times",
                              le, async, k, fb.f.done_calls);
                FXT_CHECK_MSG(fb.f.bus.busy == 0, "le %u async %u, op %u fails: bus left busy",
                              le, async, k);
                if (fb.ops <= k) { /* every operation went out: nothing left to fail */
                    FXT_CHECK_EQ_I(rc, HAL_BUS_OK);
                    FXT_CHECK_EQ_I(lcd.errors, 0);
                    break;
                }
                FXT_CHECK_MSG(rc == HAL_BUS_EIO, "le %u async %u, op %u fails: rc %d", le, async, k, rc);
                FXT_CHECK_MSG(lcd.errors == 1, "le %u async %u, op %u fails: errors %u", le,
                              async, k, (unsigned)lcd.errors);
                /* through the fxl_flush_fn, which drops the return value: counted there too */
                fake_bus_reset_counts(&fb.f);
                fb.ops = 0;
                dcs_flush(&lcd, &r, band, 240u * 2u);
                FXT_CHECK_MSG(fb.f.done_calls == 1 && lcd.errors == 2,
                              "le %u async %u, op %u fails in dcs_flush: on_done %u, errors %u",
                              le, async, k, fb.f.done_calls, (unsigned)lcd.errors);
                failed++;
            }
            /* CASET, 4, RASET, 4, RAMWR, then 3 rows (BE) or 3 x 2 pieces (LE) */
            FXT_CHECK_EQ_I(failed, le ? 11u : 8u);
        }
    /* A command the bus refused is not counted as sent: SWRESET fails, init stops there. */
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&fb.f, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 0);
    hal_bus_init(&fb.f.bus, &failing_ops, &fb);
    fb.ops = 0;
    fb.fail_at = 0;
    st7789_config_240x240(&cfg);
    FXT_CHECK_EQ_I(st7789_init(&lcd, &fb.f.bus, &cfg), HAL_BUS_EIO);
    FXT_CHECK_EQ_I(lcd.bytes_sent, 0);
}

/* ------------------------------------------------------------------ SSD1306 */

static int ssd1306_matches(const ssd1306_model_t *m)
{
    return memcmp(m->ram, fb, 8 * 128) == 0;
}

static void ssd1306_case(int async)
{
    static ssd1306_model_t m;
    fake_bus_t bus;
    ssd1306_t oled;
    ssd1306_config_t cfg;
    uint32_t p, expect = 0, i;
    static const int16_t rects[][4] = {{0, 8, 128, 16}, {5, 40, 17, 8}, {120, 56, 20, 8}};
    ssd1306_model_init(&m);
    ssd1306_config_128x64(&cfg);
    fake_bus_init(&bus, &m, ssd1306_model_cmd, ssd1306_model_data, ssd1306_model_delay, async);
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_OK);
    FXT_CHECK_EQ_I(m.display_on, 1);
    FXT_CHECK_EQ_I(m.charge_pump, 1);
    FXT_CHECK_EQ_I(m.mode, 2);
    fill_random(8 * 128);
    fake_bus_reset_counts(&bus);
    for (p = 0; p < 8; p += 2) { /* bands of 16 rows = 2 pages */
        fxl_rect_t r = {0, 0, 128, 16};
        r.y = (int16_t)(p * 8);
        flush_rect(ssd1306_flush, &oled, r, 128, 0, p);
        expect += 2u * (3u + 128u);
    }
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, expect);
    FXT_CHECK(ssd1306_matches(&m));

    fake_bus_reset_counts(&bus);
    expect = 0;
    for (i = 0; i < sizeof rects / sizeof rects[0]; i++) {
        fxl_rect_t r;
        uint32_t pages, w, x, pg;
        r.x = rects[i][0]; r.y = rects[i][1]; r.w = rects[i][2]; r.h = rects[i][3];
        w = (uint32_t)(r.x + r.w > 128 ? 128 - r.x : r.w);
        pages = (uint32_t)r.h / 8u;
        for (pg = 0; pg < pages; pg++)
            for (x = 0; x < w; x++)
                fb[((uint32_t)r.y / 8u + pg) * 128u + (uint32_t)r.x + x] = rnd();
        flush_rect(ssd1306_flush, &oled, r, 128, (uint32_t)r.x, (uint32_t)r.y / 8u);
        expect += pages * (3u + w);
    }
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, expect);
    FXT_CHECK(ssd1306_matches(&m));
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

static void test_ssd1306_frame_and_dirty_rects(void) { ssd1306_case(0); }
static void test_ssd1306_frame_and_dirty_rects_async(void) { ssd1306_case(1); }

/* DBh takes one of the three VCOMH levels the datasheet lists; 0x40 (in many module
 * vendors' sample code) is not one of them. */
static void test_ssd1306_init_vcomh_level(void)
{
    static ssd1306_model_t m;
    fake_bus_t bus;
    ssd1306_t oled;
    ssd1306_config_t cfg;
    ssd1306_model_init(&m);
    ssd1306_config_128x64(&cfg);
    m.vcomh = 0xFF;
    fake_bus_init(&bus, &m, ssd1306_model_cmd, ssd1306_model_data, ssd1306_model_delay, 0);
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_OK);
    FXT_CHECK_EQ_I(m.vcomh, 0x20);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

static void test_ssd1306_rejects_rect_off_page(void)
{
    static ssd1306_model_t m;
    fake_bus_t bus;
    ssd1306_t oled;
    ssd1306_config_t cfg;
    fxl_rect_t r = {0, 3, 10, 8};
    ssd1306_model_init(&m);
    ssd1306_config_128x64(&cfg);
    fake_bus_init(&bus, &m, ssd1306_model_cmd, ssd1306_model_data, ssd1306_model_delay, 0);
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_OK);
    fake_bus_reset_counts(&bus);
    ssd1306_flush(&oled, &r, band, 128);
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, 0);
    FXT_CHECK_EQ_I(oled.rejected, 1);
    FXT_CHECK_EQ_I(bus.done_calls, 1); /* the flush still completes */
}

/* What the glass shows equals the width x height MONO1 framebuffer (row_bytes = width). */
static int ssd1306_glass_matches(const ssd1306_model_t *m, uint32_t *bad_x, uint32_t *bad_y)
{
    uint32_t x, y, w = m->glass.width;
    for (y = 0; y < m->glass.height; y++)
        for (x = 0; x < w; x++)
            if (ssd1306_model_pixel(m, x, y) != ((fb[(y / 8u) * w + x] >> (y % 8u)) & 1)) {
                *bad_x = x;
                *bad_y = y;
                return 0;
            }
    return 1;
}

/* Modules smaller than 128x64 show the middle of the controller's RAM: u8g2's 64x32 and
 * 64x48 drivers write from column 32, its 72x40 one from column 28, and scan 48 or 40 COM
 * lines. Each config frames its glass: a frame in one-page bands and a dirty rectangle
 * past the right edge land on the glass, and no RAM column outside it is written. */
static void test_ssd1306_small_glass_col_offset(void)
{
    static ssd1306_model_t m;
    static uint8_t before[8 * 128];
    static const struct {
        const char *name;
        void (*preset)(ssd1306_config_t *cfg);
        uint8_t mux, start_line;        /* 0: as the preset */
        ssd1306_glass_t glass;
    } cases[] = {
        {"64x32", ssd1306_config_64x32, 0, 0, {64, 32, 32, 16, 0x12}},
        {"64x32 mux 32", ssd1306_config_64x32, 32, 0, {64, 32, 32, 0, 0x12}},
        {"64x32 mux 64 start 48", ssd1306_config_64x32, 64, 48, {64, 32, 32, 16, 0x12}},
        {"64x48", ssd1306_config_64x48, 0, 0, {64, 48, 32, 0, 0x12}},
        {"72x40", ssd1306_config_72x40, 0, 0, {72, 40, 28, 0, 0x12}},
        {"128x32", ssd1306_config_128x32, 0, 0, {128, 32, 0, 0, 0x02}},
        {"128x64", ssd1306_config_128x64, 0, 0, {128, 64, 0, 0, 0x12}},
    };
    uint32_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fake_bus_t bus;
        ssd1306_t oled;
        ssd1306_config_t cfg;
        uint32_t w = cases[i].glass.width, pages = cases[i].glass.height / 8u, p, c, x;
        uint32_t bx = 0, by = 0, outside = 0;
        fxl_rect_t edge;
        ssd1306_model_init(&m);
        m.glass = cases[i].glass;
        memcpy(before, m.ram, sizeof before);
        fake_bus_init(&bus, &m, ssd1306_model_cmd, ssd1306_model_data, ssd1306_model_delay, 1);
        cases[i].preset(&cfg);
        if (cases[i].mux) cfg.mux = cases[i].mux;
        if (cases[i].start_line) cfg.start_line = cases[i].start_line;
        FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_OK);
        fill_random(w * pages);
        for (p = 0; p < pages; p++) {
            fxl_rect_t r = {0, 0, 0, 8};
            r.y = (int16_t)(p * 8u);
            r.w = (int16_t)w;
            flush_rect(ssd1306_flush, &oled, r, w, 0, p);
        }
        for (x = w - 5u; x < w; x++)
            fb[w + x] = rnd();
        edge.x = (int16_t)(w - 5u); edge.y = 8; edge.w = 20; edge.h = 8;
        flush_rect(ssd1306_flush, &oled, edge, w, w - 5u, 1);
        FXT_CHECK_MSG(ssd1306_glass_matches(&m, &bx, &by), "%s: glass pixel (%u, %u) differs",
                      cases[i].name, (unsigned)bx, (unsigned)by);
        for (p = 0; p < 8; p++)
            for (c = 0; c < 128; c++)
                if ((c < cases[i].glass.seg_first || c >= cases[i].glass.seg_first + w) &&
                    m.ram[p * 128u + c] != before[p * 128u + c])
                    outside++;
        FXT_CHECK_MSG(outside == 0, "%s: %u RAM bytes written off the glass", cases[i].name,
                      (unsigned)outside);
        FXT_CHECK_MSG(m.errors == 0, "%s: model: %s", cases[i].name, m.last_error);
    }
}

/* Configs the controller cannot show: past RAM column 127, a height the page flush cannot
 * address, a multiplex ratio outside 16..64 or below the height, a bad start line or DAh. */
static void test_ssd1306_init_checks_config(void)
{
    static ssd1306_model_t m;
    fake_bus_t bus;
    ssd1306_t oled;
    ssd1306_config_t cfg;
    ssd1306_model_init(&m);
    fake_bus_init(&bus, &m, ssd1306_model_cmd, ssd1306_model_data, ssd1306_model_delay, 0);
    ssd1306_config_72x40(&cfg);
    cfg.col_offset = 57;
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_EIO);
    cfg.col_offset = 56;
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_OK);
    ssd1306_config_64x32(&cfg);
    cfg.height = 36;
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_EIO);
    ssd1306_config_64x32(&cfg);
    cfg.mux = 24;
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_EIO);
    cfg.mux = 65;
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_EIO);
    ssd1306_config_64x32(&cfg);
    cfg.start_line = 64;
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_EIO);
    ssd1306_config_64x32(&cfg);
    cfg.com_pins = 0x13;
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, &cfg), HAL_BUS_EIO);
    FXT_CHECK_EQ_I(ssd1306_init(&oled, NULL, &cfg), HAL_BUS_EIO);
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &bus.bus, NULL), HAL_BUS_EIO);
}

/* An I2C wire into the SSD1306 model: each transaction is START, address byte (write), the
 * control byte, the payload, as the SSD1306 datasheet (8.1.5) frames it; a decoder routes
 * the payload by the control byte's D/C# bit. Bytes on the wire are counted. */
typedef struct i2c_wire {
    ssd1306_model_t *m;
    uint32_t wire_bytes, transactions, bad;
    uint32_t nack_at;   /* the transaction (counting from 1) the display does not ACK; 0: none */
} i2c_wire_t;

static int i2c_wire_write(void *ctx, uint8_t addr7, uint8_t control, const uint8_t *p, uint32_t n)
{
    i2c_wire_t *w = (i2c_wire_t *)ctx;
    uint32_t i;
    w->transactions++;
    if (w->nack_at != 0 && w->transactions == w->nack_at)
        return -1;      /* address or a byte not acknowledged: the write failed */
    w->wire_bytes += 2u + n;
    if (addr7 != 0x3C || (control & 0xBFu) != 0) { /* Co = 0: a stream of one kind */
        w->bad++;
        return -1;
    }
    for (i = 0; i < n; i++) {
        if (control & 0x40u)
            ssd1306_model_data(w->m, p[i]);
        else
            ssd1306_model_cmd(w->m, p[i]);
    }
    return 0;
}

static void test_ssd1306_over_i2c(void)
{
    static ssd1306_model_t m;
    i2c_wire_t wire = {&m, 0, 0, 0, 0};
    i2c_bus_t i2c;
    ssd1306_t oled;
    ssd1306_config_t cfg;
    uint32_t p, before;
    fxl_rect_t r = {40, 16, 30, 16};
    ssd1306_model_init(&m);
    ssd1306_config_128x64(&cfg);
    i2c_bus_init(&i2c, i2c_wire_write, &wire, 0x3C);
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &i2c.bus, &cfg), HAL_BUS_OK);
    FXT_CHECK_EQ_I(m.display_on, 1);
    fill_random(8 * 128);
    for (p = 0; p < 8; p++) {
        fxl_rect_t band_r = {0, 0, 128, 8};
        band_r.y = (int16_t)(p * 8);
        flush_rect(ssd1306_flush, &oled, band_r, 128, 0, p);
    }
    FXT_CHECK(ssd1306_matches(&m));
    /* a dirty rectangle of two pages: per page one command and one data transaction */
    for (p = 2; p < 4; p++)
        memset(fb + p * 128 + 40, (int)rnd(), 30);
    before = wire.wire_bytes;
    flush_rect(ssd1306_flush, &oled, r, 128, 40, 2);
    FXT_CHECK_EQ_I(wire.wire_bytes - before, 2u * ((2u + 3u) + (2u + 30u)));
    FXT_CHECK(ssd1306_matches(&m));
    FXT_CHECK_EQ_I(wire.bad, 0);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

static void count_done(void *user)
{
    (*(uint32_t *)user)++;
}

/* A NACK on any transfer of a two-page flush (B0 cmd, page 0 data, B1 cmd, page 1 data):
 * the error comes back, nothing more is sent, the flush still completes once (a port that
 * waits for on_done before reusing its band must not wait forever) and it is counted. */
static void test_ssd1306_i2c_nack_ends_flush(void)
{
    static ssd1306_model_t m;
    i2c_wire_t wire = {&m, 0, 0, 0, 0};
    i2c_bus_t i2c;
    ssd1306_t oled;
    ssd1306_config_t cfg;
    uint32_t done = 0, k;
    fxl_rect_t r = {0, 16, 128, 16};
    ssd1306_model_init(&m);
    ssd1306_config_128x64(&cfg);
    i2c_bus_init(&i2c, i2c_wire_write, &wire, 0x3C);
    hal_bus_set_done(&i2c.bus, count_done, &done);
    FXT_CHECK_EQ_I(ssd1306_init(&oled, &i2c.bus, &cfg), HAL_BUS_OK);
    for (k = 1; k <= 4; k++) {
        done = 0;
        wire.transactions = 0;
        wire.nack_at = k;
        FXT_CHECK_EQ_I(ssd1306_flush_start(&oled, &r, band, 128), HAL_BUS_EIO);
        FXT_CHECK_MSG(wire.transactions == k, "NACK at %u: %u transactions", (unsigned)k,
                      (unsigned)wire.transactions);
        FXT_CHECK_MSG(done == 1, "NACK at %u: the flush completed %u times", (unsigned)k,
                      (unsigned)done);
        FXT_CHECK_EQ_I(oled.errors, k);
    }
    /* through the fxl_flush_fn too: counted, completed */
    done = 0;
    wire.transactions = 0;
    wire.nack_at = 3;
    ssd1306_flush(&oled, &r, band, 128);
    FXT_CHECK_EQ_I(done, 1);
    FXT_CHECK_EQ_I(oled.errors, 5);
    /* the next flush goes through */
    wire.nack_at = 0;
    done = 0;
    FXT_CHECK_EQ_I(ssd1306_flush_start(&oled, &r, band, 128), HAL_BUS_OK);
    FXT_CHECK_EQ_I(done, 1);
    FXT_CHECK_EQ_I(oled.errors, 5);
    FXT_CHECK_EQ_I(wire.bad, 0);
}

/* ------------------------------------------------------------------ SSD0323 */

static int ssd0323_matches(const ssd0323_model_t *m, uint32_t *bad)
{
    uint32_t i;
    for (i = 0; i < 64u * 64u; i++)
        if (m->ram[i] != fb[i]) {
            *bad = i;
            return 0;
        }
    return 1;
}

static void ssd0323_case(int async)
{
    static ssd0323_model_t m;
    fake_bus_t bus;
    ssd0323_t oled;
    uint32_t y, expect = 0, i, bad = 0;
    /* odd left and right edges widen to whole bytes */
    static const int16_t rects[][4] = {{5, 3, 10, 7}, {0, 0, 128, 1}, {127, 63, 1, 1},
                                       {64, 10, 2, 30}, {33, 40, 94, 24}};
    ssd0323_model_init(&m);
    fake_bus_init(&bus, &m, ssd0323_model_cmd, ssd0323_model_data, ssd0323_model_delay, async);
    FXT_CHECK_EQ_I(ssd0323_init(&oled, &bus.bus), HAL_BUS_OK);
    FXT_CHECK_EQ_I(m.display_on, 1);
    FXT_CHECK_EQ_I(m.dcdc, 1); /* ADh 0x03: else the panel has no VCC and stays dark */
    for (i = 64 * 64; i < 80 * 64; i++) /* the rows below the glass were cleared */
        if (m.ram[i] != 0) bad++;
    FXT_CHECK_EQ_I(bad, 0);
    fill_random(64 * 64);
    fake_bus_reset_counts(&bus);
    for (y = 0; y < 64; y += 8) {
        fxl_rect_t r = {0, 0, 128, 8};
        r.y = (int16_t)y;
        flush_rect(ssd0323_flush, &oled, r, 64, 0, y);
        expect += 6u + 64u * 8u;
    }
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, expect);
    FXT_CHECK_MSG(ssd0323_matches(&m, &bad), "byte %u differs", bad);

    fake_bus_reset_counts(&bus);
    expect = 0;
    for (i = 0; i < sizeof rects / sizeof rects[0]; i++) {
        fxl_rect_t r;
        uint32_t c0, c1, yy, c;
        r.x = rects[i][0]; r.y = rects[i][1]; r.w = rects[i][2]; r.h = rects[i][3];
        c0 = (uint32_t)r.x / 2u;
        c1 = (uint32_t)(r.x + r.w - 1) / 2u;
        for (yy = (uint32_t)r.y; yy < (uint32_t)(r.y + r.h); yy++)
            for (c = c0; c <= c1; c++)
                fb[yy * 64u + c] = rnd();
        flush_rect(ssd0323_flush, &oled, r, 64, c0, (uint32_t)r.y);
        expect += 6u + (c1 - c0 + 1u) * (uint32_t)r.h;
    }
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, expect);
    FXT_CHECK_MSG(ssd0323_matches(&m, &bad), "byte %u differs", bad);
    FXT_CHECK_MSG(m.errors == 0, "model: %s", m.last_error);
}

static void test_ssd0323_frame_and_dirty_rects(void) { ssd0323_case(0); }
static void test_ssd0323_frame_and_dirty_rects_async(void) { ssd0323_case(1); }

/* A bus error on any transfer of a flush sent a row at a time (the window command, then
 * three rows of 4 bytes 64 apart): the error comes back, nothing more is sent, the flush
 * completes once and is counted; sync and async buses. */
static void ssd0323_error_case(int async)
{
    static ssd0323_model_t m;
    fake_bus_t bus;
    ssd0323_t oled;
    uint32_t k;
    fxl_rect_t r = {8, 10, 8, 3};
    ssd0323_model_init(&m);
    fake_bus_init(&bus, &m, ssd0323_model_cmd, ssd0323_model_data, ssd0323_model_delay, async);
    FXT_CHECK_EQ_I(ssd0323_init(&oled, &bus.bus), HAL_BUS_OK);
    for (k = 1; k <= 4; k++) {
        fake_bus_reset_counts(&bus);
        bus.calls = 0;
        bus.fail_at = k;
        FXT_CHECK_EQ_I(ssd0323_flush_start(&oled, &r, band + 4, 64), HAL_BUS_EIO);
        hal_bus_wait(&bus.bus);
        FXT_CHECK_MSG(bus.calls == k, "error at %u: %u calls", (unsigned)k, (unsigned)bus.calls);
        FXT_CHECK_MSG(bus.done_calls == 1, "error at %u: the flush completed %u times",
                      (unsigned)k, (unsigned)bus.done_calls);
        FXT_CHECK_EQ_I(oled.errors, k);
    }
    fake_bus_reset_counts(&bus);
    bus.calls = 0;
    bus.fail_at = 2;
    ssd0323_flush(&oled, &r, band + 4, 64);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(oled.errors, 5);
    fake_bus_reset_counts(&bus);
    bus.fail_at = 0;
    ssd0323_flush(&oled, &r, band + 4, 64);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, 6u + 3u * 4u);
    FXT_CHECK_EQ_I(oled.errors, 5);
}

static void test_ssd0323_bus_error_ends_flush(void) { ssd0323_error_case(0); }
static void test_ssd0323_bus_error_ends_flush_async(void) { ssd0323_error_case(1); }

/* ------------------------------------------------------------------ stuck transfers */

/* A data transfer whose completion never comes (a DMA channel set up wrong, a panel gone from a
 * bus with flow control) used to hang the device in hal_bus_wait for ever. The bus's idle hook
 * gives up (here after 5 calls): the wait ends with HAL_BUS_ETIMEDOUT, the transfer is
 * completed in the bus's place (busy cleared, on_done once for a flush it ended), nothing more
 * is sent, and once the wire works again so do the next transfers. */
static void test_bus_wait_gives_up_on_a_stuck_transfer(void)
{
    static dcs_model_t m;
    static const uint8_t px[8] = {1, 2, 3, 4, 5, 6, 7, 8}, nop = 0x00;
    fake_bus_t bus;
    dcs_model_init(&m, 240, 320);
    fake_bus_init(&bus, &m, dcs_model_cmd, dcs_model_data, dcs_model_delay, 0);
    bus.stuck = 1;
    bus.give_up_after = 5;
    /* the flush's last transfer is stuck: the next command's wait gives up and completes it */
    FXT_CHECK_EQ_I(hal_bus_data(&bus.bus, px, 4, 1), HAL_BUS_OK);
    FXT_CHECK_EQ_I(bus.bus.busy, 1);
    FXT_CHECK_EQ_I(bus.done_calls, 0);
    FXT_CHECK_EQ_I(hal_bus_cmd(&bus.bus, &nop, 1), HAL_BUS_ETIMEDOUT);
    FXT_CHECK_EQ_I(bus.gave_up, 1);
    FXT_CHECK_EQ_I(bus.bus.busy, 0);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, 0);   /* the command was not sent */
    /* a middle transfer is stuck: the last one is not started, the flush completes once */
    fake_bus_reset_counts(&bus);
    FXT_CHECK_EQ_I(hal_bus_data(&bus.bus, px, 4, 0), HAL_BUS_OK);
    FXT_CHECK_EQ_I(hal_bus_data(&bus.bus, px + 4, 4, 1), HAL_BUS_ETIMEDOUT);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(bus.data_calls, 1);
    FXT_CHECK_EQ_I(bus.bus.busy, 0);
    /* rows a stride apart: row 0 is stuck, row 1 is not started, the flush completes once */
    fake_bus_reset_counts(&bus);
    FXT_CHECK_EQ_I(hal_bus_data_rows(&bus.bus, band, 4, 3, 64), HAL_BUS_ETIMEDOUT);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(bus.data_calls, 1);
    FXT_CHECK_EQ_I(bus.gave_up, 3);
    /* the wire works again: the next transfers go out and complete as before */
    bus.stuck = 0;
    fake_bus_reset_counts(&bus);
    FXT_CHECK_EQ_I(hal_bus_cmd(&bus.bus, &nop, 1), HAL_BUS_OK);
    FXT_CHECK_EQ_I(hal_bus_data_rows(&bus.bus, band, 4, 3, 64), HAL_BUS_OK);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, 1u + 3u * 4u);
    FXT_CHECK_EQ_I(bus.gave_up, 3);
}

/* Every driver passes the timeout on from each place it waits: its init sequence returns
 * HAL_BUS_ETIMEDOUT (the board then reports the panel as failed, FAULT_RECORD mode bit 1),
 * and a flush ends, counted in errors, completed once, with the bus free for the next one. */
static void test_drivers_report_a_stuck_bus(void)
{
    static dcs_model_t dm;
    static ssd1306_model_t sm;
    static ssd0323_model_t gm;
    static uint8_t scratch[16];
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    ssd1306_t s1306;
    ssd1306_config_t scfg;
    ssd0323_t s0323;
    fxl_rect_t r = {10, 20, 6, 3}, pages = {0, 16, 128, 16}, gr = {8, 10, 8, 3};
    uint32_t le;

    for (le = 0; le < 2; le++) {
        dcs_model_init(&dm, 240, 320);
        fake_bus_init(&bus, &dm, dcs_model_cmd, dcs_model_data, dcs_model_delay, 1);
        bus.give_up_after = 5;
        st7789_config_240x240(&cfg);
        if (le) {
            cfg.format = FXL_FMT_RGB565_LE;
            cfg.scratch = scratch;
            cfg.scratch_bytes = sizeof scratch;
        }
        bus.stuck = 1;   /* COLMOD's parameter never completes */
        FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_ETIMEDOUT);
        FXT_CHECK_EQ_I(bus.bus.busy, 0);
        bus.stuck = 0;
        FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
        bus.stuck = 1;   /* CASET's parameter never completes */
        fake_bus_reset_counts(&bus);
        FXT_CHECK_EQ_I(dcs_flush_start(&lcd, &r, band, 240u * 2u), HAL_BUS_ETIMEDOUT);
        FXT_CHECK_EQ_I(bus.done_calls, 1);
        FXT_CHECK_EQ_I(lcd.errors, 1);
        fake_bus_reset_counts(&bus);   /* through the fxl_flush_fn */
        st7789_flush(&lcd, &r, band, 240u * 2u);
        FXT_CHECK_EQ_I(bus.done_calls, 1);
        FXT_CHECK_EQ_I(lcd.errors, 2);
        FXT_CHECK_EQ_I(bus.bus.busy, 0);
        /* only the last transfer is stuck: st7789_flush's own wait gives up, counted */
        bus.stuck = 0;
        fake_bus_reset_counts(&bus);
        bus.stuck_from = le ? 2u + 6u : 2u + 3u;   /* CASET and RASET parameters, then rows */
        st7789_flush(&lcd, &r, band, 240u * 2u);
        FXT_CHECK_MSG(bus.done_calls == 1 && lcd.errors == 3 && bus.data_calls == bus.stuck_from,
                      "le %u: on_done %u, errors %u, %u transfers", le, bus.done_calls,
                      (unsigned)lcd.errors, bus.data_calls);
        bus.stuck = 0;
        bus.stuck_from = 0;
        fake_bus_reset_counts(&bus);
        st7789_flush(&lcd, &r, band, 240u * 2u);
        FXT_CHECK_EQ_I(bus.done_calls, 1);
        FXT_CHECK_EQ_I(lcd.errors, 3);
        FXT_CHECK_MSG(dm.errors == 0, "model: %s", dm.last_error);
    }

    ssd1306_model_init(&sm);
    ssd1306_config_128x64(&scfg);
    fake_bus_init(&bus, &sm, ssd1306_model_cmd, ssd1306_model_data, NULL, 1);
    bus.give_up_after = 5;
    FXT_CHECK_EQ_I(ssd1306_init(&s1306, &bus.bus, &scfg), HAL_BUS_OK);
    bus.stuck = 1;   /* page 2's data never completes: page 3's command times out */
    fake_bus_reset_counts(&bus);
    FXT_CHECK_EQ_I(ssd1306_flush_start(&s1306, &pages, band, 128), HAL_BUS_ETIMEDOUT);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(bus.data_calls, 1);
    FXT_CHECK_EQ_I(s1306.errors, 1);
    fake_bus_reset_counts(&bus);
    ssd1306_flush(&s1306, &pages, band, 128);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(s1306.errors, 2);
    bus.stuck = 0;
    fake_bus_reset_counts(&bus);
    ssd1306_flush(&s1306, &pages, band, 128);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(bus.data_bytes, 2u * 128u);
    FXT_CHECK_EQ_I(s1306.errors, 2);

    ssd0323_model_init(&gm);
    fake_bus_init(&bus, &gm, ssd0323_model_cmd, ssd0323_model_data, ssd0323_model_delay, 1);
    bus.give_up_after = 5;
    bus.stuck = 1;   /* the RAM clear's first row never completes */
    FXT_CHECK_EQ_I(ssd0323_init(&s0323, &bus.bus), HAL_BUS_ETIMEDOUT);
    FXT_CHECK_EQ_I(bus.data_calls, 1);
    bus.stuck = 0;
    FXT_CHECK_EQ_I(ssd0323_init(&s0323, &bus.bus), HAL_BUS_OK);
    bus.stuck = 1;   /* rows a stride apart: row 0 never completes */
    fake_bus_reset_counts(&bus);
    FXT_CHECK_EQ_I(ssd0323_flush_start(&s0323, &gr, band + 4, 64), HAL_BUS_ETIMEDOUT);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(s0323.errors, 1);
    fake_bus_reset_counts(&bus);
    ssd0323_flush(&s0323, &gr, band + 4, 64);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(s0323.errors, 2);
    bus.stuck = 0;
    fake_bus_reset_counts(&bus);
    ssd0323_flush(&s0323, &gr, band + 4, 64);
    FXT_CHECK_EQ_I(bus.done_calls, 1);
    FXT_CHECK_EQ_I(bus.cmd_bytes + bus.data_bytes, 6u + 3u * 4u);
    FXT_CHECK_EQ_I(s0323.errors, 2);
}

/* A flush cut short counts once, in errors: not also in flushes and bytes_sent as if the
 * bus had taken it. Each driver's flush, through its fxl_flush_fn, with its last transfer
 * given up by the bus (the flush function's own wait times out) and with a bus error in
 * its first transfer; then a good flush counts in flushes and bytes_sent alone. */
static void test_a_flush_cut_short_counts_once(void)
{
    static dcs_model_t dm;
    static ssd1306_model_t sm;
    static ssd0323_model_t gm;
    fake_bus_t bus;
    st7789_t lcd;
    st7789_config_t cfg;
    ssd1306_t s1306;
    ssd1306_config_t scfg;
    ssd0323_t s0323;
    fxl_rect_t r = {10, 20, 6, 3}, pages = {0, 16, 128, 16}, gr = {8, 10, 8, 3};
    uint32_t mode, b0;

    for (mode = 0; mode < 2; mode++) {   /* 0: the last transfer times out, 1: EIO */
        dcs_model_init(&dm, 240, 320);
        fake_bus_init(&bus, &dm, dcs_model_cmd, dcs_model_data, dcs_model_delay, 1);
        bus.give_up_after = 5;
        st7789_config_240x240(&cfg);
        FXT_CHECK_EQ_I(st7789_init(&lcd, &bus.bus, &cfg), HAL_BUS_OK);
        b0 = lcd.bytes_sent;
        fake_bus_reset_counts(&bus);
        bus.calls = 0;
        if (mode)
            bus.fail_at = 1;
        else
            bus.stuck_from = 2u + 3u;   /* CASET and RASET parameters, then the 3 rows */
        st7789_flush(&lcd, &r, band, 240u * 2u);
        FXT_CHECK_MSG(lcd.errors == 1 && lcd.flushes == 0 && lcd.bytes_sent == b0,
                      "st7789 %s: errors %u, flushes %u, bytes_sent +%u",
                      mode ? "EIO" : "timeout", (unsigned)lcd.errors, (unsigned)lcd.flushes,
                      (unsigned)(lcd.bytes_sent - b0));
        bus.stuck = 0;
        bus.stuck_from = bus.fail_at = 0;
        st7789_flush(&lcd, &r, band, 240u * 2u);
        FXT_CHECK_EQ_I(lcd.errors, 1);
        FXT_CHECK_EQ_I(lcd.flushes, 1);
        FXT_CHECK_EQ_I(lcd.bytes_sent - b0, 11u + 6u * 2u * 3u);

        ssd1306_model_init(&sm);
        ssd1306_config_128x64(&scfg);
        fake_bus_init(&bus, &sm, ssd1306_model_cmd, ssd1306_model_data, NULL, 1);
        bus.give_up_after = 5;
        FXT_CHECK_EQ_I(ssd1306_init(&s1306, &bus.bus, &scfg), HAL_BUS_OK);
        b0 = s1306.bytes_sent;
        bus.calls = 0;
        if (mode)
            bus.fail_at = 3;            /* page 3's command: page 2 was sent */
        else
            bus.stuck_from = 2;         /* page 3's data, the last */
        ssd1306_flush(&s1306, &pages, band, 128);
        FXT_CHECK_MSG(s1306.errors == 1 && s1306.flushes == 0 && s1306.bytes_sent == b0,
                      "ssd1306 %s: errors %u, flushes %u, bytes_sent +%u",
                      mode ? "EIO" : "timeout", (unsigned)s1306.errors,
                      (unsigned)s1306.flushes, (unsigned)(s1306.bytes_sent - b0));
        bus.stuck = 0;
        bus.stuck_from = bus.fail_at = 0;
        ssd1306_flush(&s1306, &pages, band, 128);
        FXT_CHECK_EQ_I(s1306.errors, 1);
        FXT_CHECK_EQ_I(s1306.flushes, 1);
        FXT_CHECK_EQ_I(s1306.bytes_sent - b0, 2u * (3u + 128u));

        ssd0323_model_init(&gm);
        fake_bus_init(&bus, &gm, ssd0323_model_cmd, ssd0323_model_data, ssd0323_model_delay, 1);
        bus.give_up_after = 5;
        FXT_CHECK_EQ_I(ssd0323_init(&s0323, &bus.bus), HAL_BUS_OK);
        b0 = s0323.bytes_sent;
        bus.calls = 0;
        fake_bus_reset_counts(&bus);
        if (mode)
            bus.fail_at = 1;            /* the window command */
        else
            bus.stuck_from = 3;         /* rows a stride apart: the third, the last */
        ssd0323_flush(&s0323, &gr, band + 4, 64);
        FXT_CHECK_MSG(s0323.errors == 1 && s0323.flushes == 0 && s0323.bytes_sent == b0,
                      "ssd0323 %s: errors %u, flushes %u, bytes_sent +%u",
                      mode ? "EIO" : "timeout", (unsigned)s0323.errors,
                      (unsigned)s0323.flushes, (unsigned)(s0323.bytes_sent - b0));
        bus.stuck = 0;
        bus.stuck_from = bus.fail_at = 0;
        ssd0323_flush(&s0323, &gr, band + 4, 64);
        FXT_CHECK_EQ_I(s0323.errors, 1);
        FXT_CHECK_EQ_I(s0323.flushes, 1);
        FXT_CHECK_EQ_I(s0323.bytes_sent - b0, 6u + 3u * 4u);
    }
}

int main(void)
{
    FXT_RUN(test_st7789_init_sequence);
    FXT_RUN(test_st7789_init_without_delays_is_caught);
    FXT_RUN(test_st7789_frame_in_bands);
    FXT_RUN(test_st7789_dirty_rects_exact_bytes_async);
    FXT_RUN(test_st7789_little_endian_band_via_scratch_async);
    FXT_RUN(test_st7789_mirrored_240x240_uses_row_offset);
    FXT_RUN(test_st7789_quarter_turns_land_on_the_glass);
    FXT_RUN(test_ili9341_landscape);
    FXT_RUN(test_dcs_init_checks_area_against_orientation);
    FXT_RUN(test_dcs_flush_bus_error_completes);
    FXT_RUN(test_ssd1306_frame_and_dirty_rects);
    FXT_RUN(test_ssd1306_frame_and_dirty_rects_async);
    FXT_RUN(test_ssd1306_init_vcomh_level);
    FXT_RUN(test_ssd1306_rejects_rect_off_page);
    FXT_RUN(test_ssd1306_small_glass_col_offset);
    FXT_RUN(test_ssd1306_init_checks_config);
    FXT_RUN(test_ssd1306_over_i2c);
    FXT_RUN(test_ssd1306_i2c_nack_ends_flush);
    FXT_RUN(test_ssd0323_frame_and_dirty_rects);
    FXT_RUN(test_ssd0323_frame_and_dirty_rects_async);
    FXT_RUN(test_ssd0323_bus_error_ends_flush);
    FXT_RUN(test_ssd0323_bus_error_ends_flush_async);
    FXT_RUN(test_bus_wait_gives_up_on_a_stuck_transfer);
    FXT_RUN(test_drivers_report_a_stuck_bus);
    FXT_RUN(test_a_flush_cut_short_counts_once);
    return fxt_done("drivers");
}
