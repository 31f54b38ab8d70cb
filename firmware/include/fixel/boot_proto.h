/* The bootloader's protocol messages (0x40-0x4F), served through the device loop's handler
 * hook:
 *
 *   fxl_boot_proto_t bp = {&boot, 0};
 *   fxl_app_add_handler(&app, PROTO_BOOT_FIRST, PROTO_BOOT_LAST, fxl_boot_handler, &bp,
 *                       PROTO_FEAT_BOOT);
 *   for (;;) { fxl_app_poll(&app); if (bp.reboot_requested) board_reset(); }
 *
 * Payloads (little-endian). Every request except REBOOT has a reply of type T | 0x80:
 *   IMAGE_BEGIN  0x40  u32 size, u32 board_id, u8 hash_type, u8[3] 0, hash (4 or 32 bytes)
 *   IMAGE_WRITE  0x41  u32 offset, data (1 .. max_payload - 4 bytes)
 *   IMAGE_VERIFY 0x43  (empty)
 *   IMAGE_COMMIT 0x44  (empty)
 *        reply:  u8 status (fxl_boot_status_t), u8[3] 0, u32 next offset        (8 bytes)
 *   IMAGE_STATUS 0x42  (empty)
 *        reply:  FXL_BOOT_STATUS_BYTES, see fxl_boot_encode_status
 *   REBOOT       0x45  u32 0: acknowledged, then the board resets (reboot_requested)
 * A malformed payload is answered by ERROR PROTO_E_LENGTH; a refused request is a reply
 * with a non-zero status, so the host always learns the next offset.
 * Reserved bytes (the 0s above) must be 0, so that a later version can give them a meaning:
 * IMAGE_BEGIN with any of its three set is refused with status FXL_BOOT_EARG (next offset 0)
 * before anything is erased, REBOOT with a non-zero argument with ERROR PROTO_E_ARG, and the
 * board does not reset. Replies have their reserved bytes 0.
 */
#ifndef FIXEL_BOOT_PROTO_H
#define FIXEL_BOOT_PROTO_H

#include <stddef.h>
#include <stdint.h>

#include "fixel/app.h"
#include "fixel/boot.h"
#include "fixel/proto.h"

#define PROTO_IMAGE_BEGIN   0x40u
#define PROTO_IMAGE_WRITE   0x41u
#define PROTO_IMAGE_STATUS  0x42u
#define PROTO_IMAGE_VERIFY  0x43u
#define PROTO_IMAGE_COMMIT  0x44u
#define PROTO_REBOOT        0x45u

#define FXL_BOOT_RESULT_BYTES 8u
#define FXL_BOOT_STATUS_BYTES 96u

/* IMAGE_STATUS reply flags */
#define FXL_BOOT_F_ACTIVE   0x01u  /* a bootable image exists */
#define FXL_BOOT_F_SESSION  0x02u  /* an upload is in progress */
#define FXL_BOOT_F_VERIFIED 0x04u  /* ... and it has been verified */
#define FXL_BOOT_F_FAULT    0x08u  /* flash could not be read at the last reset: no image is
                                    * known and IMAGE_BEGIN is refused (FXL_BOOT_EFLASH) */
#define FXL_BOOT_F_SESSION_LOST 0x10u /* the upload in progress could not be read at the last
                                       * reset: the bootable image is known, IMAGE_BEGIN
                                       * starts again from 0 */

typedef struct fxl_boot_proto {
    fxl_boot_t *boot;
    uint8_t reboot_requested;   /* set by REBOOT; the board resets after the ACK is out */
} fxl_boot_proto_t;

/* IMAGE_STATUS reply:
 *   0 u8 flags, 1 u8 active slot, 2 u8 active hash type, 3 u8 session hash type,
 *   4 u32 board id, 8 u32 slot size, 12 u32 active seq, 16 u32 active size,
 *   20 u32 next offset, 24 u32 session size, 28 u32 page size,
 *   32 active hash[32], 64 session hash[32]. */
size_t fxl_boot_encode_status(const fxl_boot_t *b, uint8_t *out, size_t cap);

/* fxl_app_handler_fn for PROTO_BOOT_FIRST..PROTO_BOOT_LAST; user is a fxl_boot_proto_t. */
proto_err_t fxl_boot_handler(void *user, struct fxl_app *app, const proto_header_t *h,
                             const uint8_t *payload, fxl_app_reply_t *reply);

#endif
