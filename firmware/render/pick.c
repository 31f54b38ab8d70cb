/* Picking by ray casting (see pick.h). */
#include <stddef.h>
#include "fixel/pick.h"

static uint64_t pick_uabs(int64_t v)
{
    return v < 0 ? 0u - (uint64_t)v : (uint64_t)v;
}

/* m * (x, y, z, 1) with every product exact and each row summed in 64 bits (Q32).
 * Entries of a view-projection inverse and NDC inputs (|v| <= 1) keep each product far
 * below 2^62. */
static void pick_xform64(const q16_mat4_t *m, q16_t x, q16_t y, q16_t z, int64_t out[4])
{
    int r;
    for (r = 0; r < 4; r++)
        out[r] = q16_mul64(m->m[r], x) + q16_mul64(m->m[4 + r], y) + q16_mul64(m->m[8 + r], z)
               + (int64_t)m->m[12 + r] * 65536;
}

/* Q32 -> Q16 keeping 16 more bits than the rounding needs: values stay exact enough for
 * the cross products below, which are then exact. */
static int32_t pick_q16(int64_t v)
{
    uint64_t m = (pick_uabs(v) + 0x8000u) >> 16;
    if (m > (uint64_t)INT32_MAX)
        m = INT32_MAX;
    return v < 0 ? -(int32_t)m : (int32_t)m;
}

static int pick_ray_inv(const q16_mat4_t *inv, uint16_t width, uint16_t height, q16_t sx,
                        q16_t sy, q16_ray_t *ray)
{
    q16_t xn, yn;
    int64_t hn[4], hm[4], d64[3];
    int32_t n[4], m[4];
    uint64_t big;
    unsigned s = 0;
    q16_vec3_t d;
    /* NDC: x = 2 sx / width - 1, y = 1 - 2 sy / height (screen y down, NDC y up). */
    if (!q16_ratio64(2 * (int64_t)sx - (int64_t)width * 65536, (int64_t)width * 65536, &xn)
        || !q16_ratio64((int64_t)height * 65536 - 2 * (int64_t)sy, (int64_t)height * 65536, &yn))
        return FXL_ERR_ARG;
    pick_xform64(inv, xn, yn, -Q16_ONE, hn);   /* near plane */
    pick_xform64(inv, xn, yn, 0, hm);          /* halfway in NDC depth */
    if (hn[3] == 0 || hm[3] == 0)
        return FXL_ERR_ARG;
    if (!q16_ratio64(hn[0], hn[3], &ray->o.x) || !q16_ratio64(hn[1], hn[3], &ray->o.y)
        || !q16_ratio64(hn[2], hn[3], &ray->o.z))
        return FXL_ERR_ARG;
    /* Direction m.xyz / m.w - n.xyz / n.w, up to the positive factor n.w m.w:
     * m.xyz n.w - n.xyz m.w, exact from the Q16-rounded homogeneous points. */
    {
        int k;
        for (k = 0; k < 4; k++) {
            n[k] = pick_q16(hn[k]);
            m[k] = pick_q16(hm[k]);
        }
        if ((n[3] < 0) != (m[3] < 0))
            return FXL_ERR_ARG;
        for (k = 0; k < 3; k++)
            d64[k] = q16_mul64(m[k], n[3]) - q16_mul64(n[k], m[3]);
        if (n[3] < 0)
            for (k = 0; k < 3; k++)
                d64[k] = -d64[k];
    }
    big = pick_uabs(d64[0]);
    if (pick_uabs(d64[1]) > big) big = pick_uabs(d64[1]);
    if (pick_uabs(d64[2]) > big) big = pick_uabs(d64[2]);
    if (big == 0)
        return FXL_ERR_ARG;
    while ((big >> s) >= ((uint64_t)1 << 30))
        s++;
    {
        /* scale to under 2^30 (any positive factor keeps the direction), then unit length */
        int32_t c[3];
        int k;
        for (k = 0; k < 3; k++) {
            uint64_t mag = pick_uabs(d64[k]) >> s;
            c[k] = d64[k] < 0 ? -(int32_t)mag : (int32_t)mag;
        }
        d = q16_vec3_normalize(q16_vec3(c[0], c[1], c[2]));
    }
    ray->d = q16_vec3(d.x * FXL_PICK_DIR_LEN, d.y * FXL_PICK_DIR_LEN, d.z * FXL_PICK_DIR_LEN);
    return FXL_OK;
}

int fxl_pick_ray(const fxl_camera_t *cam, uint16_t width, uint16_t height, q16_t sx, q16_t sy,
                 q16_ray_t *ray)
{
    q16_mat4_t vp, inv;
    if (!cam || !ray || width == 0 || height == 0)
        return FXL_ERR_ARG;
    q16_mat4_mul(&vp, &cam->proj, &cam->view);
    if (q16_mat4_inverse(&inv, &vp) != 0)
        return FXL_ERR_ARG;
    return pick_ray_inv(&inv, width, height, sx, sy, ray);
}

/* Sign of the determinant of the upper 3x3 (a mirroring model matrix flips the winding). */
static int pick_mirrored(const q16_mat4_t *m)
{
    q16_vec3_t c0 = q16_vec3(m->m[0], m->m[1], m->m[2]);
    q16_vec3_t c1 = q16_vec3(m->m[4], m->m[5], m->m[6]);
    q16_vec3_t c2 = q16_vec3(m->m[8], m->m[9], m->m[10]);
    return q16_vec3_dot(c0, q16_vec3_cross(c1, c2)) < 0;
}

static q16_vec3_t pick_vertex(const fxl_object_t *o, uint16_t i)
{
#if FXL_SKINNING
    if (o->skin)
        return fxl_skin_vertex_raw(o->skin->bones, &o->skin->weights[i], o->mesh->positions[i],
                                   NULL, NULL);
#endif
    return o->mesh->positions[i];
}

/* The nearest hit of ray in scene; objs (may be NULL: computed here) holds the inverses. */
static void pick_core(const fxl_scene_t *scene, const q16_mat4_t *vp, const q16_ray_t *ray,
                      const fxl_pick_obj_t *objs, uint32_t flags, fxl_pick_hit_t *hit)
{
    q16_t best = Q16_MAX;
    uint16_t i;
    for (i = 0; i < scene->object_count; i++) {
        const fxl_object_t *o = &scene->objects[i];
        const fxl_mesh_t *mesh = o->mesh;
        fxl_pick_obj_t local;
        const fxl_pick_obj_t *po;
        q16_ray_t r;
        q16_ray_prep_t prep;
        q16_ray_cull_t cull = Q16_RAY_CULL_NONE;
        uint32_t k;
        int skinned;
        if (!mesh || !mesh->positions || !mesh->indices)
            continue;
        skinned = o->skin != NULL;
#if FXL_SKINNING
        if (skinned && (o->skin->vertex_count < mesh->vertex_count || !o->skin->bones
                        || !o->skin->weights))
            continue;
#else
        if (skinned)
            continue;
#endif
        if (objs) {
            po = &objs[i];
        } else {
            local.ok = q16_mat4_inverse_affine(&local.inv, &o->model) == 0;
            local.mirrored = (uint8_t)pick_mirrored(&o->model);
            po = &local;
        }
        if (!po->ok)
            continue;
        r.o = q16_mat4_transform_point(&po->inv, ray->o);
        r.d = q16_mat4_transform_dir(&po->inv, ray->d);
        /* The bind-pose bound says nothing about a skinned pose. */
        if (!(flags & FXL_PICK_NO_SPHERE) && !skinned) {
            q16_t tn;
            if (!q16_ray_sphere(&r, mesh->bound_center, mesh->bound_radius, &tn) || tn >= best)
                continue;
        }
        if (o->material && o->material->state.cull != FXL_CULL_NONE) {
            int back = o->material->state.cull == FXL_CULL_BACK;
            if (po->mirrored)
                back = !back;
            cull = back ? Q16_RAY_CULL_BACK : Q16_RAY_CULL_FRONT;
        }
        q16_ray_prepare(&prep, &r);
        for (k = 0; k < mesh->tri_count; k++) {
            const uint16_t *ix = &mesh->indices[3 * k];
            q16_ray_hit_t h;
            if (ix[0] >= mesh->vertex_count || ix[1] >= mesh->vertex_count
                || ix[2] >= mesh->vertex_count)
                continue;   /* the renderer drops such triangles too */
            if (q16_ray_triangle(&prep, pick_vertex(o, ix[0]), pick_vertex(o, ix[1]),
                                 pick_vertex(o, ix[2]), cull, best, &h)) {
                best = h.t;
                hit->object = i;
                hit->triangle = k;
                hit->b0 = h.b0;
                hit->b1 = h.b1;
                hit->b2 = h.b2;
            }
        }
    }
    if (hit->object >= 0) {
        q16_vec4_t c;
        q16_vec3_t e;
        hit->point = q16_ray_at(ray, best);
        /* Beyond the far plane the rasterizer draws nothing, and every other hit is farther. */
        c = q16_mat4_transform_point4(vp, hit->point);
        if (c.z > c.w) {
            hit->object = -1;
            return;
        }
        e = q16_mat4_transform_point(&scene->camera.view, hit->point);
        hit->depth = -e.z;
        hit->t = q16_mul_sat(best, Q16(FXL_PICK_DIR_LEN));
    }
}

static void pick_clear(fxl_pick_hit_t *hit)
{
    hit->object = -1;
    hit->triangle = 0;
    hit->b0 = hit->b1 = hit->b2 = 0;
    hit->t = hit->depth = 0;
    hit->point = q16_vec3(0, 0, 0);
}

int fxl_pick(const fxl_scene_t *scene, uint16_t width, uint16_t height, int x, int y,
             uint32_t flags, fxl_pick_hit_t *hit)
{
    q16_mat4_t vp, inv;
    q16_ray_t ray;
    if (!scene || !hit || x < 0 || y < 0 || x >= width || y >= height)
        return FXL_ERR_ARG;
    pick_clear(hit);
    q16_mat4_mul(&vp, &scene->camera.proj, &scene->camera.view);
    if (q16_mat4_inverse(&inv, &vp) != 0
        || pick_ray_inv(&inv, width, height, (q16_t)(x * 65536 + 0x8000),
                        (q16_t)(y * 65536 + 0x8000), &ray) != FXL_OK)
        return FXL_ERR_ARG;
    pick_core(scene, &vp, &ray, NULL, flags, hit);
    return FXL_OK;
}

int fxl_pick_prepare(fxl_pick_ctx_t *ctx, const fxl_scene_t *scene, uint16_t width,
                     uint16_t height, fxl_pick_obj_t *objs)
{
    uint16_t i;
    if (!ctx || !scene || width == 0 || height == 0 || (!objs && scene->object_count))
        return FXL_ERR_ARG;
    q16_mat4_mul(&ctx->vp, &scene->camera.proj, &scene->camera.view);
    if (q16_mat4_inverse(&ctx->inv_vp, &ctx->vp) != 0)
        return FXL_ERR_ARG;
    for (i = 0; i < scene->object_count; i++) {
        objs[i].ok = q16_mat4_inverse_affine(&objs[i].inv, &scene->objects[i].model) == 0;
        objs[i].mirrored = (uint8_t)pick_mirrored(&scene->objects[i].model);
    }
    ctx->scene = scene;
    ctx->width = width;
    ctx->height = height;
    ctx->objs = objs;
    return FXL_OK;
}

int fxl_pick_at(const fxl_pick_ctx_t *ctx, int x, int y, uint32_t flags, fxl_pick_hit_t *hit)
{
    q16_ray_t ray;
    if (!ctx || !hit || x < 0 || y < 0 || x >= ctx->width || y >= ctx->height)
        return FXL_ERR_ARG;
    pick_clear(hit);
    if (pick_ray_inv(&ctx->inv_vp, ctx->width, ctx->height, (q16_t)(x * 65536 + 0x8000),
                     (q16_t)(y * 65536 + 0x8000), &ray) != FXL_OK)
        return FXL_ERR_ARG;
    pick_core(ctx->scene, &ctx->vp, &ray, ctx->objs, flags, hit);
    return FXL_OK;
}
