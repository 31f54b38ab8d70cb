/* Picking against the rasterizer on the renderer's golden scenes (tests/scenes): each scene
 * is drawn with a distinct flat colour per object (its geometry, matrices, culling and depth
 * state unchanged), so the frame is an object-id image; then every pixel is picked. A pixel
 * may disagree only within 1 px of an edge of the id image (silhouettes, intersection
 * curves), and at most 0.1 % of the pixels may disagree. */
#include <stdlib.h>
#include "fxt.h"
#include "fixel/pick.h"
#include "scenes.h"
#include "ref_fxl.h"

static scene_buf_t sb;

static fxl_color_t id_color(int i)
{
    return FXL_RGB(30 + 45 * (i % 5), 30 + 45 * ((i / 5) % 5), 60 + 60 * (i / 25));
}

static int color_id(fxl_color_t c, int n)
{
    int i;
    if (c == 0)
        return -1;
    for (i = 0; i < n; i++)
        if (id_color(i) == c)
            return i;
    return -2;
}

static void check(int which, int w, int h)
{
    static uint8_t color[1024 * 768 * 3];
    static uint16_t depth[1024 * 768 * 2];
    static int ids[1024 * 768], refids[1024 * 768];
    static uint8_t refrgb[1024 * 768 * 3];
    static fxl_pick_obj_t objs[SCENE_MAX_OBJECTS];
    fxl_vertex_t *verts;
    fxl_tri_t *tris;
    fxl_renderer_t r;
    fxl_target_t t;
    fxl_pick_ctx_t ctx;
    int i, x, y, differ = 0, differ_both = 0, inner = 0, covered = 0, unknown = 0;
    FXT_CHECK_EQ_I(scene_build(&sb, which, w, h, 0), 0);
    for (i = 0; i < sb.scene.object_count; i++) {
        sb.materials[i].color = id_color(i);
        sb.materials[i].specular = 0;
        sb.materials[i].texture = NULL;
        sb.materials[i].state.shade = FXL_SHADE_FLAT;
        /* one material per object, so the colour names the object */
        FXT_CHECK(sb.objects[i].material == &sb.materials[i]);
    }
    sb.scene.clear_color = 0;
    verts = malloc(sizeof *verts * scene_vert_cap(&sb));
    tris = malloc(sizeof *tris * scene_tri_cap(&sb));
    memset(&t, 0, sizeof t);
    t.width = (uint16_t)w;
    t.height = (uint16_t)h;
    t.format = FXL_FMT_RGB888;
    t.band_rows = (uint16_t)h;
    t.color = color;
    t.depth = depth;
    FXT_CHECK_EQ_I(fxl_renderer_init(&r, &t, verts, scene_vert_cap(&sb), tris, scene_tri_cap(&sb)), FXL_OK);
    FXT_CHECK_EQ_I(fxl_render_frame(&r, &sb.scene), FXL_OK);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            ids[y * w + x] = color_id(fxl_get_pixel(color, (uint16_t)w, FXL_FMT_RGB888, x, y),
                                      sb.scene.object_count);
            unknown += ids[y * w + x] == -2;
            covered += ids[y * w + x] >= 0;
        }
    /* the double reference rasterizer (tests/ref) on the same id scene: it has no vertex
     * snapping, so where it sides with the pick the rasterizer's subpixel grid made the
     * difference */
    {
        ref_fxl_t rf;
        FXT_CHECK_EQ_I(ref_from_fxl(&rf, &sb.scene), 0);
        ref_render(&rf.scene, w, h, refrgb, NULL);
        ref_fxl_free(&rf);
        for (y = 0; y < h; y++)
            for (x = 0; x < w; x++) {
                int k = (y * w + x) * 3;
                refids[y * w + x] = color_id(FXL_RGB(refrgb[k], refrgb[k + 1], refrgb[k + 2]),
                                             sb.scene.object_count);
            }
    }
    FXT_CHECK_EQ_I(fxl_pick_prepare(&ctx, &sb.scene, (uint16_t)w, (uint16_t)h, objs), FXL_OK);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            fxl_pick_hit_t hit;
            int id = ids[y * w + x], dx, dy, edge = 0;
            FXT_CHECK(fxl_pick_at(&ctx, x, y, 0, &hit) == FXL_OK);
            if (hit.object == id)
                continue;
            differ++;
            if (hit.object != refids[y * w + x])
                differ_both++;
            for (dy = -1; dy <= 1; dy++)
                for (dx = -1; dx <= 1; dx++) {
                    int xx = x + dx, yy = y + dy;
                    if (xx >= 0 && yy >= 0 && xx < w && yy < h && ids[yy * w + xx] != id)
                        edge = 1;
                }
            if (!edge && ++inner <= 5)
                printf("    %s: pixel (%d, %d) raster %d pick %d\n", scene_name(which), x, y, id,
                       hit.object);
        }
    printf("  %-12s %4dx%-4d %2d objects: %6d covered, %4d differ (%.4f %%), %d not near an edge,"
           " %d also differ from the double reference\n", scene_name(which), w, h,
           sb.scene.object_count, covered, differ, 100.0 * differ / (w * h), inner, differ_both);
    FXT_CHECK_EQ_I(unknown, 0);
    FXT_CHECK_EQ_I(inner, 0);
    /* At most 0.1 % may differ from the rasterizer. */
    FXT_CHECK_MSG(differ * 1000 <= w * h,
                  "%s: %d of %d pixels differ (%d also from the reference)", scene_name(which), differ,
                  w * h, differ_both);
    FXT_CHECK(covered > 0);
    free(verts);
    free(tris);
}

static void test_golden_scenes(void)
{
    /* the sizes of tests/golden, and the 320x240 panel */
    check(SCENE_CUBE, 128, 96);
    check(SCENE_DEMO, 160, 120);
    check(SCENE_TEXTURED, 128, 96);
    check(SCENE_HEIGHTFIELD, 128, 96);
    check(SCENE_FAN48, 128, 96);
    check(SCENE_DEMO, 128, 64);
    check(SCENE_DEMO, 320, 240);
    check(SCENE_NEEDLES, 320, 240);
    check(SCENE_BIG12, 320, 240);
    check(SCENE_HEIGHTFIELD, 320, 240);
    check(SCENE_SPHERES, 320, 240);
}

int main(void)
{
    FXT_RUN(test_golden_scenes);
    return fxt_done("pick-golden");
}
