/* Internals shared by firmware/app/anim.c and pick.c (not a public header). */
#ifndef FXL_APP_ANIM_INT_H
#define FXL_APP_ANIM_INT_H

#include "fixel/app_anim.h"

/* Sets the ERROR text "text[n][tail]" and returns code. */
proto_err_t fxl__anim_fail(fxl_app_anim_t *a, fxl_app_reply_t *reply, proto_err_t code,
                           const char *text, int has_n, uint32_t n, const char *tail);
/* PICK. */
proto_err_t fxl__anim_pick_msg(fxl_app_anim_t *a, fxl_app_t *app, const uint8_t *p, size_t n,
                               fxl_app_reply_t *reply);

#endif
