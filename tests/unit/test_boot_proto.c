/* Bootloader messages through fxl_boot_handler, over the RAM flash and the simulator's
 * file-backed flash (which must keep the NOR rules across reopen). */
#define _POSIX_C_SOURCE 200809L
#include "fxt.h"
#include "flash_ram.h"

#include <unistd.h>

#include "fixel/boot_proto.h"
#include "../../sim/flash_file.h"

#define BOARD 0x51u

static uint8_t reply_buf[256];

static proto_err_t call(fxl_boot_proto_t *bp, uint8_t type, const uint8_t *p, uint32_t n,
                        fxl_app_reply_t *r)
{
    proto_header_t h;
    memset(&h, 0, sizeof h);
    h.type = type;
    h.length = (uint16_t)n;
    memset(r, 0, sizeof *r);
    r->type = (uint8_t)(type | PROTO_REPLY);
    r->payload = reply_buf;
    r->cap = sizeof reply_buf;
    return fxl_boot_handler(bp, NULL, &h, p, r);
}

static void begin_payload(uint8_t *p, uint32_t size, uint32_t crc)
{
    memset(p, 0, 16);
    proto_put32(p, size);
    proto_put32(p + 4, BOARD);
    p[8] = FXL_BOOT_HASH_CRC32;
    proto_put32(p + 12, crc);
}

/* A whole update through the handler; returns the status of the first failing step. */
static int update(fxl_boot_proto_t *bp, const uint8_t *img, uint32_t n, uint32_t chunk)
{
    fxl_app_reply_t r;
    uint8_t p[16], w[4 + 252];
    uint32_t off;
    begin_payload(p, n, fxl_boot_crc32(0, img, n));
    if (call(bp, PROTO_IMAGE_BEGIN, p, 16, &r) != PROTO_OK || r.len != 8 || reply_buf[0])
        return 100 + reply_buf[0];
    off = proto_get32(reply_buf + 4);
    while (off < n) {
        uint32_t len = n - off < chunk ? n - off : chunk;
        proto_put32(w, off);
        memcpy(w + 4, img + off, len);
        if (call(bp, PROTO_IMAGE_WRITE, w, 4 + len, &r) != PROTO_OK || reply_buf[0])
            return 200 + reply_buf[0];
        off = proto_get32(reply_buf + 4);
    }
    if (call(bp, PROTO_IMAGE_VERIFY, NULL, 0, &r) != PROTO_OK || reply_buf[0])
        return 300 + reply_buf[0];
    if (call(bp, PROTO_IMAGE_COMMIT, NULL, 0, &r) != PROTO_OK || reply_buf[0])
        return 400 + reply_buf[0];
    return 0;
}

static void test_messages_over_ram_flash(void)
{
    static flash_ram_t fr;
    static uint8_t img[3000];
    hal_flash_t fl;
    fxl_boot_t b;
    fxl_boot_proto_t bp = {&b, 0};
    fxl_app_reply_t r;
    uint8_t p[16], four[4] = {0, 0, 0, 0};
    uint32_t i;
    for (i = 0; i < sizeof img; i++)
        img[i] = (uint8_t)(i * 7u + (i >> 5));
    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);

    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_STATUS, NULL, 0, &r), PROTO_OK);
    FXT_CHECK_EQ_I(r.len, FXL_BOOT_STATUS_BYTES);
    FXT_CHECK_EQ_I(reply_buf[0], 0);
    FXT_CHECK_EQ_I(proto_get32(reply_buf + 4), BOARD);
    FXT_CHECK_EQ_I(proto_get32(reply_buf + 8), 16 * 256);
    FXT_CHECK_EQ_I(proto_get32(reply_buf + 28), 256);

    /* malformed requests are ERRORs, refused ones are replies with a status */
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_BEGIN, p, 5, &r), PROTO_E_LENGTH);
    FXT_CHECK(r.msg != NULL);
    begin_payload(p, 3000, 0);
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_BEGIN, p, 15, &r), PROTO_E_LENGTH);
    p[8] = 7;
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_BEGIN, p, 16, &r), PROTO_OK);
    FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_EHASHTYPE);
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_WRITE, four, 4, &r), PROTO_E_LENGTH);
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_STATUS, four, 4, &r), PROTO_E_LENGTH);
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_COMMIT, NULL, 0, &r), PROTO_OK);
    FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_ENOSESSION);
    FXT_CHECK_EQ_I(call(&bp, 0x4E, NULL, 0, &r), PROTO_E_TYPE);

    FXT_CHECK_EQ_I(update(&bp, img, sizeof img, 200), 0);
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_STATUS, NULL, 0, &r), PROTO_OK);
    FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_F_ACTIVE);
    FXT_CHECK_EQ_I(proto_get32(reply_buf + 12), 1);
    FXT_CHECK_EQ_I(proto_get32(reply_buf + 16), sizeof img);
    FXT_CHECK_EQ_I(proto_get32(reply_buf + 32), fxl_boot_crc32(0, img, sizeof img));

    FXT_CHECK_EQ_I(bp.reboot_requested, 0);
    FXT_CHECK_EQ_I(call(&bp, PROTO_REBOOT, four, 4, &r), PROTO_OK);
    FXT_CHECK_EQ_I(r.len, 0);
    FXT_CHECK_EQ_I(bp.reboot_requested, 1);
}

static void test_file_flash_keeps_nor_rules_and_state(void)
{
    char path[] = "/tmp/fixel-flash-XXXXXX";
    int fd = mkstemp(path);
    sim_flash_file_t ff;
    hal_flash_t fl;
    fxl_boot_t b;
    fxl_boot_proto_t bp = {&b, 0};
    static uint8_t img[5000];
    uint8_t v[4], a[4] = {0xF0, 0x0F, 0xAA, 0xFF}, c[4] = {0x3C, 0xFF, 0x0F, 0x00};
    uint32_t i;
    FXT_CHECK(fd >= 0);
    close(fd);
    for (i = 0; i < sizeof img; i++)
        img[i] = (uint8_t)(i ^ (i >> 3));
    FXT_CHECK_EQ_I(sim_flash_file_open(&ff, &fl, path, 1024, 23), 0);
    FXT_CHECK_EQ_I(fl.read(fl.ctx, 5000, v, 4), HAL_FLASH_OK);
    FXT_CHECK_EQ_I(v[0] & v[1] & v[2] & v[3], 0xFF); /* created erased */
    FXT_CHECK_EQ_I(fl.program(fl.ctx, 8192, a, 4), HAL_FLASH_OK);
    FXT_CHECK_EQ_I(fl.program(fl.ctx, 8192, c, 4), HAL_FLASH_OK);
    FXT_CHECK_EQ_I(fl.read(fl.ctx, 8192, v, 4), HAL_FLASH_OK);
    for (i = 0; i < 4; i++)
        FXT_CHECK_EQ_I(v[i], a[i] & c[i]);
    FXT_CHECK_EQ_I(fl.program(fl.ctx, 1022, a, 4), HAL_FLASH_EINVAL); /* crosses a page */
    FXT_CHECK_EQ_I(fl.erase(fl.ctx, 23), HAL_FLASH_EINVAL);
    FXT_CHECK_EQ_I(fl.erase(fl.ctx, 8), HAL_FLASH_OK);
    FXT_CHECK_EQ_I(fl.read(fl.ctx, 8192, v, 4), HAL_FLASH_OK);
    FXT_CHECK_EQ_I(v[0] & v[1] & v[2] & v[3], 0xFF);

    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(update(&bp, img, sizeof img, 252), 0);
    sim_flash_file_close(&ff);
    /* reopen: the image is still the bootable one */
    FXT_CHECK_EQ_I(sim_flash_file_open(&ff, &fl, path, 1024, 23), 0);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(b.have_active, 1);
    FXT_CHECK_EQ_I(b.active.size, sizeof img);
    sim_flash_file_close(&ff);
    /* a file of another size is refused with a message */
    FXT_CHECK_EQ_I(sim_flash_file_open(&ff, &fl, path, 1024, 24), -1);
    unlink(path);
}

/* Reserved bytes must be 0 (boot_proto.h): IMAGE_BEGIN with any of its three set is refused
 * with status FXL_BOOT_EARG before anything is erased, REBOOT with a non-zero argument with
 * ERROR PROTO_E_ARG and no reboot. A later field can then give them a meaning without an old
 * bootloader taking such a request for something else. */
static void test_reserved_bytes_must_be_zero(void)
{
    static flash_ram_t fr;
    hal_flash_t fl;
    fxl_boot_t b;
    fxl_boot_proto_t bp = {&b, 0};
    fxl_app_reply_t r;
    uint8_t p[16], arg[4] = {0, 0, 0, 0};
    int i;
    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    for (i = 9; i < 12; i++) {
        long erases = fr.erases, programs = fr.programs;
        begin_payload(p, 3000, 1234);
        p[i] = 0x80;
        memset(reply_buf, 0xEE, sizeof reply_buf);
        FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_BEGIN, p, 16, &r), PROTO_OK);
        FXT_CHECK_EQ_I(r.len, FXL_BOOT_RESULT_BYTES);
        FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_EARG);
        FXT_CHECK_EQ_I(proto_get32(reply_buf + 4), 0);
        FXT_CHECK_EQ_I(b.have_session, 0);
        FXT_CHECK(fr.erases == erases && fr.programs == programs);
    }
    begin_payload(p, 3000, 1234);
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_BEGIN, p, 16, &r), PROTO_OK);
    FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_OK);
    FXT_CHECK_EQ_I(b.have_session, 1);
    for (i = 0; i < 4; i++) {
        memset(arg, 0, sizeof arg);
        arg[i] = 1;
        FXT_CHECK_EQ_I(call(&bp, PROTO_REBOOT, arg, 4, &r), PROTO_E_ARG);
        FXT_CHECK(r.msg != NULL);
        FXT_CHECK_EQ_I(bp.reboot_requested, 0);
    }
}

/* IMAGE_STATUS after a reset whose read of the session page failed: no upload, and the flag
 * that says one may have been lost (it used to look like a flash with no upload at all). */
static void test_status_reports_a_session_it_could_not_read(void)
{
    static flash_ram_t fr;
    static uint8_t img[1000];
    hal_flash_t fl;
    fxl_boot_t b;
    fxl_boot_proto_t bp = {&b, 0};
    fxl_app_reply_t r;
    uint8_t p[16];
    memset(img, 0x5A, sizeof img);
    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    begin_payload(p, sizeof img, fxl_boot_crc32(0, img, sizeof img));
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_BEGIN, p, 16, &r), PROTO_OK);
    FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_OK);
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_STATUS, NULL, 0, &r), PROTO_OK);
    FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_F_SESSION);

    flash_ram_power_on(&fr);
    fr.cut_at = 2; /* reads 0 and 1 are the commit records (none), 2 the session header */
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    flash_ram_power_on(&fr);
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_STATUS, NULL, 0, &r), PROTO_OK);
    FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_F_SESSION_LOST);
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_BEGIN, p, 16, &r), PROTO_OK); /* taken, from 0 */
    FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_OK);
    FXT_CHECK_EQ_I(proto_get32(reply_buf + 4), 0);

    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK); /* a reset that reads it */
    FXT_CHECK_EQ_I(call(&bp, PROTO_IMAGE_STATUS, NULL, 0, &r), PROTO_OK);
    FXT_CHECK_EQ_I(reply_buf[0], FXL_BOOT_F_SESSION);
}

int main(void)
{
    FXT_RUN(test_messages_over_ram_flash);
    FXT_RUN(test_file_flash_keeps_nor_rules_and_state);
    FXT_RUN(test_reserved_bytes_must_be_zero);
    FXT_RUN(test_status_reports_a_session_it_could_not_read);
    return fxt_done("boot-proto");
}
