/* Internals shared by the device loop's files (not a public header). */
#ifndef FXL_APP_INT_H
#define FXL_APP_INT_H

#include "fixel/app.h"

/* Error texts built without printf. */
typedef struct fxl__msg {
    char buf[PROTO_MAX_MSG + 1];
    size_t len;
} fxl__msg_t;
void fxl__msg_init(fxl__msg_t *m);
void fxl__msg_str(fxl__msg_t *m, const char *s);
void fxl__msg_u32(fxl__msg_t *m, uint32_t v);

/* app_scene.c */
void fxl__scene_reset(fxl_app_t *app);
uint32_t fxl__scene_largest_gap(const fxl_app_t *app);
/* Does DRAW_FRAME hand the object to the renderer? 1 yes; 0 no (unused, hidden, no committed
 * triangle mesh); -1 no, left out for leaving the renderer's range. PICK asks the same. */
int fxl__scene_drawn(const fxl_app_t *app, const fxl_app_object_t *o);
proto_err_t fxl__scene_handle(fxl_app_t *app, const proto_header_t *h, const uint8_t *payload,
                              fxl_app_reply_t *reply);
void fxl__readback_flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride);

#endif
