/* Fixel: a fixed-point 3D renderer for microcontroller displays.
 *
 * CONVENTIONS (every other header relies on these; they match OpenGL, so any GL renderer is
 * a valid reference):
 *
 *        +y                    World: right-handed. Camera looks down -z, +y up.
 *         |                    Vectors are columns: p' = M p, the rightmost matrix acts first.
 *         |                    Matrices are stored column-major: m[col * 4 + row].
 *         +------ +x           Clip space as GL: -w <= x, y, z <= w; NDC z = -1 at near, +1 at far.
 *        /                     NDC y is up; screen y is down: row 0 is the top of the display.
 *      +z (towards viewer)     Pixel (x, y) has its centre at (x + 0.5, y + 0.5).
 *                              Fill rule: top-left; a pixel whose centre lies exactly on a top
 *                              or left edge is drawn, on a bottom or right edge it is not.
 *                              Front faces are counter-clockwise in NDC (GL_CCW).
 *
 * NUMBERS: positions, matrices and normals are Q16.16 (q16_t, see q16.h). Products are exact
 * in 64 bits and rounded once. Screen coordinates keep subpixel bits (FXL_SUBPIXEL_BITS).
 * Overflow is prevented by stated ranges; where a value is saturated, the function says so.
 *
 * MEMORY: nothing here allocates. Every buffer is the caller's; size queries say how much.
 */
#ifndef FIXEL_H
#define FIXEL_H

#include "fixel/fixel_config.h"
#include "fixel/q16.h"
#include "fixel/vec.h"
#include "fixel/mat4.h"
#include "fixel/quat.h"
#include "fixel/render.h"

#endif
