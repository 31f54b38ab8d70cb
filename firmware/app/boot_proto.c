/* Bootloader messages over the device loop's handler hook (fixel/boot_proto.h). */
#include "fixel/boot_proto.h"

#include <string.h>

size_t fxl_boot_encode_status(const fxl_boot_t *b, uint8_t *out, size_t cap)
{
    fxl_boot_info_t info;
    if (cap < FXL_BOOT_STATUS_BYTES)
        return 0;
    fxl_boot_info(b, &info);
    memset(out, 0, FXL_BOOT_STATUS_BYTES);
    out[0] = (uint8_t)((info.have_active ? FXL_BOOT_F_ACTIVE : 0u) |
                       (info.have_session ? FXL_BOOT_F_SESSION : 0u) |
                       (info.session_verified ? FXL_BOOT_F_VERIFIED : 0u) |
                       (info.fault ? FXL_BOOT_F_FAULT : 0u) |
                       (info.session_lost ? FXL_BOOT_F_SESSION_LOST : 0u));
    out[1] = info.active_slot;
    out[2] = info.active.hash_type;
    out[3] = info.session.hash_type;
    proto_put32(out + 4, info.board_id);
    proto_put32(out + 8, info.slot_size);
    proto_put32(out + 12, info.active_seq);
    proto_put32(out + 16, info.active.size);
    proto_put32(out + 20, info.next);
    proto_put32(out + 24, info.session.size);
    proto_put32(out + 28, b->flash ? b->flash->page_size : 0u);
    memcpy(out + 32, info.active.hash, FXL_BOOT_HASH_MAX);
    memcpy(out + 64, info.session.hash, FXL_BOOT_HASH_MAX);
    return FXL_BOOT_STATUS_BYTES;
}

static proto_err_t result(fxl_app_reply_t *reply, int status, uint32_t next)
{
    if (reply->cap < FXL_BOOT_RESULT_BYTES)
        return PROTO_E_NO_MEMORY;
    memset(reply->payload, 0, FXL_BOOT_RESULT_BYTES);
    reply->payload[0] = (uint8_t)status;
    proto_put32(reply->payload + 4, next);
    reply->len = FXL_BOOT_RESULT_BYTES;
    return PROTO_OK;
}

proto_err_t fxl_boot_handler(void *user, struct fxl_app *app, const proto_header_t *h,
                             const uint8_t *payload, fxl_app_reply_t *reply)
{
    fxl_boot_proto_t *bp = (fxl_boot_proto_t *)user;
    fxl_boot_t *b = bp->boot;
    uint32_t n = h->length, next = 0;
    int st;
    (void)app;

    switch (h->type) {
    case PROTO_IMAGE_BEGIN: {
        fxl_boot_image_t img;
        uint32_t hl;
        if (n < 12u) {
            reply->msg = "IMAGE_BEGIN: short payload";
            return PROTO_E_LENGTH;
        }
        memset(&img, 0, sizeof img);
        img.size = proto_get32(payload);
        img.board_id = proto_get32(payload + 4);
        img.hash_type = payload[8];
        hl = fxl_boot_hash_len(img.hash_type);
        if (hl == 0)
            return result(reply, FXL_BOOT_EHASHTYPE, 0);
        if (n != 12u + hl) {
            reply->msg = "IMAGE_BEGIN: length does not match the hash type";
            return PROTO_E_LENGTH;
        }
        if (payload[9] | payload[10] | payload[11])
            return result(reply, FXL_BOOT_EARG, 0); /* reserved: 0, before anything is erased */
        memcpy(img.hash, payload + 12, hl);
        st = fxl_boot_begin(b, &img, &next);
        return result(reply, st, next);
    }
    case PROTO_IMAGE_WRITE:
        if (n < 5u) {
            reply->msg = "IMAGE_WRITE: no data";
            return PROTO_E_LENGTH;
        }
        st = fxl_boot_write(b, proto_get32(payload), payload + 4, n - 4u, &next);
        return result(reply, st, next);
    case PROTO_IMAGE_STATUS:
        if (n != 0) {
            reply->msg = "IMAGE_STATUS takes no payload";
            return PROTO_E_LENGTH;
        }
        reply->len = fxl_boot_encode_status(b, reply->payload, reply->cap);
        return reply->len ? PROTO_OK : PROTO_E_NO_MEMORY;
    case PROTO_IMAGE_VERIFY:
    case PROTO_IMAGE_COMMIT:
        if (n != 0) {
            reply->msg = "IMAGE_VERIFY/COMMIT take no payload";
            return PROTO_E_LENGTH;
        }
        st = h->type == PROTO_IMAGE_VERIFY ? fxl_boot_verify(b) : fxl_boot_commit(b);
        return result(reply, st, b->have_session ? b->next : 0u);
    case PROTO_REBOOT:
        if (n != 4u) {
            reply->msg = "REBOOT: u32 0 expected";
            return PROTO_E_LENGTH;
        }
        if (proto_get32(payload) != 0) {
            reply->msg = "REBOOT argument must be 0";
            return PROTO_E_ARG;
        }
        bp->reboot_requested = 1;
        reply->len = 0;
        return PROTO_OK;
    default:
        reply->msg = "unknown bootloader message";
        return PROTO_E_TYPE;
    }
}
