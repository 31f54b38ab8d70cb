/* Test scenes for picking (and its benchmark): meshes built in code, one per object, with
 * a double-precision ray-cast reference. */
#ifndef PICK_SCENES_H
#define PICK_SCENES_H

#include "fixel/pick.h"

#define PS_MAX_W 1024
#define PS_MAX_H 768
#define PS_MAX_OBJ 40
#define PS_MAX_VERTS 6000
#define PS_MAX_TRIS 6000

enum { PS_OBJECTS = 0, PS_ORTHO = 1, PS_DENSE = 2, PS_COUNT = 3 };

typedef struct {
    fxl_scene_t    scene;
    fxl_object_t   objs[PS_MAX_OBJ];
    fxl_material_t mats[PS_MAX_OBJ];
    fxl_mesh_t     meshes[PS_MAX_OBJ];
    q16_vec3_t     pos[PS_MAX_VERTS];
    uint16_t       idx[3 * PS_MAX_TRIS];
    int nv, nt;
} ps_scene_t;

const char *ps_name(int which);
/* Builds scene `which` for a w x h target (the aspect ratio). */
void ps_build(ps_scene_t *s, int which, int w, int h);
/* A scene of about `tris` triangles in spheres spread over the view (for the benchmark). */
void ps_build_spheres(ps_scene_t *s, int spheres, int rings, int segs, int w, int h);
fxl_color_t ps_id_color(int i);
/* Object index of a colour, -1 for the clear colour (0), -2 for none. */
int ps_color_id(fxl_color_t c, int count);
void ps_viewproj_double(const fxl_camera_t *cam, double vp[16]);
/* Double ray cast at the centre of pixel (x, y): nearest object, triangle, barycentrics and
 * eye-space depth, with the culling and far plane rules of fxl_pick. 0 when nothing. */
int ps_ref_pick(const ps_scene_t *s, int w, int h, int x, int y, int *obj, int *tri, double b[3],
                double *depth);

/* World positions of the vertices of triangle tri of object obj (double model matrix). */
void ps_tri_world(const ps_scene_t *s, int obj, int tri, double P[3][3]);

#endif
