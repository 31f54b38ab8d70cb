/* Scenes generated for the benchmark goals (bench_scenes.c). */
#ifndef BENCH_SCENES_H
#define BENCH_SCENES_H

#include "fixel/render.h"

extern const char *const bench_gen_names[];
extern const int bench_gen_count;
/* Fills s (static storage; one scene at a time) for a w x h target. Returns 0, -1 for a bad
 * index. */
int bench_scenes_build(int idx, uint16_t w, uint16_t h, fxl_scene_t *s);
/* Places the moving cube of "move" and "moveclear" for frame n. */
void bench_scenes_move(fxl_scene_t *s, int n);

#endif
