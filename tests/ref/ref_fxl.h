/* Converts a Fixel scene (Q16.16, caller structs of render.h) into the reference
 * rasterizer's double-precision scene. Test code: it reads the scene's data only. */
#ifndef REF_FXL_H
#define REF_FXL_H

#include "fixel/render.h"
#include "ref.h"

typedef struct {
    ref_scene_t scene;
    ref_object_t *objs;
    ref_texture_t *texs;
    double *data;
    int *idx;
    uint8_t *texels;
} ref_fxl_t;

/* Returns 0, or -1 when out of memory. Free with ref_fxl_free. */
int ref_from_fxl(ref_fxl_t *out, const fxl_scene_t *s);
void ref_fxl_free(ref_fxl_t *r);

#endif
