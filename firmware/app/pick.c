/* PICK over the wire: ray-cast picking of the device's current scene (fixel/app_anim.h). */
#include <string.h>
#include "fixel/app_anim.h"
#include "anim_int.h"
#include "app_int.h"

/* What DRAW_FRAME draws: an object it leaves out (a texture in its mesh slot, outside the
 * renderer's range) has no pixel to be picked at. */
static int drawn(const fxl_app_t *app, const fxl_app_object_t *o)
{
    return fxl__scene_drawn(app, o) > 0;
}

int fxl_app_pick(fxl_app_t *app, const fxl_app_anim_t *anim, int x, int y, uint32_t flags,
                 fxl_pick_hit_t *hit)
{
    fxl_scene_t scene;
    uint16_t i, count = 0;
    int st;
    if (!app || !hit)
        return FXL_ERR_ARG;
    /* The same objects the loop draws: used, visible, with a committed mesh, all of them
     * (max_objects entries). The draw list is scratch between frames. */
    for (i = 0; i < app->cfg.max_objects; i++) {
        const fxl_app_object_t *o = &app->objects[i];
        fxl_object_t *d;
        if (!drawn(app, o))
            continue;
        d = &app->draw_list[count];
        d->mesh = &app->meshes[o->mesh_id].mesh;
        d->model = o->model;
        d->material = &o->material;
        d->skin = fxl_app_anim_skin(anim, app, i);
        count++;
    }
    memset(&scene, 0, sizeof scene);
    scene.objects = app->draw_list;
    scene.object_count = count;
    scene.camera = app->camera;
    st = fxl_pick(&scene, app->cfg.panel.width, app->cfg.panel.height, x, y, flags, hit);
    if (st == FXL_OK && hit->object >= 0) {
        /* the entry's object id: the hit->object-th drawn object, in id order */
        int32_t k = hit->object;
        for (i = 0; i < app->cfg.max_objects; i++)
            if (drawn(app, &app->objects[i]) && k-- == 0)
                break;
        hit->object = (int32_t)i;
    }
    return st;
}

proto_err_t fxl__anim_pick_msg(fxl_app_anim_t *a, fxl_app_t *app, const uint8_t *p, size_t n,
                               fxl_app_reply_t *reply)
{
    fxl_pick_hit_t hit;
    uint16_t x, y;
    uint32_t flags;
    uint8_t *o = reply->payload;
    if (n != 8)
        return fxl__anim_fail(a, reply, PROTO_E_LENGTH, "PICK payload must be 8 bytes", 0, 0, NULL);
    x = proto_get16(p);
    y = proto_get16(p + 2);
    flags = proto_get32(p + 4);
    if (flags & ~(uint32_t)FXL_PICK_NO_SPHERE)
        return fxl__anim_fail(a, reply, PROTO_E_ARG, "PICK flags must be 0 or 1", 0, 0, NULL);
    if (x >= app->cfg.panel.width || y >= app->cfg.panel.height)
        return fxl__anim_fail(a, reply, PROTO_E_RANGE, "pixel outside the panel", 0, 0, NULL);
    if (reply->cap < PROTO_PICK_REPLY_BYTES)
        return fxl__anim_fail(a, reply, PROTO_E_NO_MEMORY, "reply buffer too small", 0, 0, NULL);
    if (fxl_app_pick(app, a, x, y, flags, &hit) != FXL_OK)
        return fxl__anim_fail(a, reply, PROTO_E_STATE, "no valid camera to pick with", 0, 0, NULL);
    memset(o, 0, PROTO_PICK_REPLY_BYTES);
    proto_put16(o, (uint16_t)(int16_t)hit.object);
    proto_put32(o + 4, hit.triangle);
    proto_put32(o + 8, (uint32_t)hit.b0);
    proto_put32(o + 12, (uint32_t)hit.b1);
    proto_put32(o + 16, (uint32_t)hit.b2);
    proto_put32(o + 20, (uint32_t)hit.t);
    proto_put32(o + 24, (uint32_t)hit.depth);
    proto_put32(o + 28, (uint32_t)hit.point.x);
    proto_put32(o + 32, (uint32_t)hit.point.y);
    proto_put32(o + 36, (uint32_t)hit.point.z);
    reply->len = PROTO_PICK_REPLY_BYTES;
    reply->type = (uint8_t)PROTO_PICK_REPLY;
    return PROTO_OK;
}
