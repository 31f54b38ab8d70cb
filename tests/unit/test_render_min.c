/* The renderer built with features switched off (see golden.mk for the flags): depth,
 * textures, lighting, bands and every format but RGB565 compiled out. What is off must be
 * refused with a clear status, and what is left must still draw correctly. */
#include <stdlib.h>
#include <string.h>

#include "fxt.h"
#include "gutil.h"
#include "scenes.h"

#if FXL_DEPTH_BITS || FXL_TEXTURE || FXL_LIGHTING || FXL_BANDS || FXL_ENABLE_RGB888 || !FXL_ENABLE_RGB565
#error "test_render_min expects the reduced configuration of golden.mk"
#endif

static scene_buf_t sb;

static void test_disabled_features_refused(void)
{
    gu_target_t t;
    FXT_CHECK_EQ_I(fxl_format_enabled(FXL_FMT_RGB888), 0);
    FXT_CHECK_EQ_I(fxl_format_enabled(FXL_FMT_RGB565_BE), 1);
    FXT_CHECK_EQ_I(fxl_depth_band_bytes(320, 16), 0);
    scene_build(&sb, SCENE_CUBE, 64, 48, 0);
    FXT_CHECK_EQ_I(gu_open(&t, 64, 48, FXL_FMT_RGB888, 0, 256, 256), FXL_ERR_FORMAT);
    gu_close(&t);
    FXT_CHECK_EQ_I(gu_open(&t, 64, 48, FXL_FMT_RGB565_LE, 16, 256, 256), FXL_ERR_SIZE);   /* no bands */
    gu_close(&t);
}

/* Fans without depth: exact coverage still holds (no pixel twice, none missed inside is
 * checked by test_render; here: the fan is drawn and every pixel at most once). */
static void test_draws_without_depth(void)
{
    gu_target_t t;
    int i, drawn = 0, rc;
    scene_build(&sb, SCENE_FAN48, 160, 120, 0);
    for (i = 0; i < sb.scene.object_count; i++)
        sb.materials[i].state.depth_test = sb.materials[i].state.depth_write = 0;
    FXT_CHECK_EQ_I(gu_open(&t, 160, 120, FXL_FMT_RGB565_BE, 0, scene_vert_cap(&sb), scene_tri_cap(&sb)), FXL_OK);
    rc = gu_render(&t, &sb.scene);
    FXT_CHECK_EQ_I(rc, FXL_OK);
    FXT_CHECK(gu_guards_ok(&t));
    for (i = 0; i < 160 * 120; i++)
        drawn += t.r.stats.pixels_written > 0 && (t.frame[2 * i] != t.frame[0] || t.frame[2 * i + 1] != t.frame[1]);
    FXT_CHECK(t.r.stats.pixels_written > 2000);
    FXT_CHECK(drawn > 2000);
    /* a material asking for depth: drawn without it, and said so */
    scene_build(&sb, SCENE_CUBE, 160, 120, 0);
    FXT_CHECK_EQ_I(gu_render(&t, &sb.scene), FXL_ERR_NO_DEPTH);
    FXT_CHECK(t.r.stats.pixels_written > 1000);
    gu_close(&t);
}

/* Without textures the post-transform vertex is 20 bytes: 256 of them are 5 KB. */
static void test_vertex_size(void)
{
    FXT_CHECK_EQ_I((int)sizeof(fxl_vertex_t), 20);
    FXT_CHECK_EQ_I((int)sizeof(fxl_vertex_t[256]), 5120);
}

int main(void)
{
    FXT_RUN(test_vertex_size);
    FXT_RUN(test_disabled_features_refused);
    FXT_RUN(test_draws_without_depth);
    return fxt_done("render-min");
}
