/* libFuzzer on the bootloader's message handler over a RAM flash that loses power on
 * demand. Input: a script of steps
 *   0x00-0x3F  message 0x40 + (b & 7), then u16 length (capped), then that many payload bytes
 *   0x40-0x7F  reset: the bootloader state is read again from flash
 *   0x80-0xFF  power cut at the next (b & 31)-th flash operation, then a reset
 * Invariants: no crash or sanitizer report; a reply fits its buffer and carries a known
 * status; and the image committed before the script stays bootable unless the script itself
 * committed another verified image. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define FLASH_RAM_MAX 16384u
#include "flash_ram.h"

#include "fixel/boot_proto.h"

#define BOARD 0xB007u

static flash_ram_t fr;
static hal_flash_t fl;
static fxl_boot_t boot;
static fxl_boot_proto_t bp;
static uint8_t base_mem[FLASH_RAM_MAX];
static uint8_t base_prog[FLASH_RAM_MAX];
static uint8_t image[1500];
static uint8_t image_crc[4];
static int ready;

static void setup_once(void)
{
    uint32_t i, next, off;
    fxl_boot_image_t img;
    flash_ram_init(&fr, &fl, 256, 35, 4);
    for (i = 0; i < sizeof image; i++)
        image[i] = (uint8_t)(i * 31u + 7u);
    memset(&img, 0, sizeof img);
    img.size = sizeof image;
    img.board_id = BOARD;
    img.hash_type = FXL_BOOT_HASH_CRC32;
    proto_put32(img.hash, fxl_boot_crc32(0, image, sizeof image));
    memcpy(image_crc, img.hash, 4);
    if (fxl_boot_open(&boot, &fl, BOARD) != FXL_BOOT_OK || fxl_boot_begin(&boot, &img, &next) != FXL_BOOT_OK)
        abort();
    for (off = 0; off < sizeof image; off += 100)
        if (fxl_boot_write(&boot, off, image + off, sizeof image - off < 100 ? sizeof image - off : 100, &next) != FXL_BOOT_OK)
            abort();
    if (fxl_boot_verify(&boot) != FXL_BOOT_OK || fxl_boot_commit(&boot) != FXL_BOOT_OK)
        abort();
    memcpy(base_mem, fr.mem, sizeof base_mem);
    memcpy(base_prog, fr.programmed, sizeof base_prog);
    ready = 1;
}

static void reopen(void)
{
    flash_ram_power_on(&fr);
    if (fxl_boot_open(&boot, &fl, BOARD) != FXL_BOOT_OK)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static uint8_t payload[300], reply_buf[256];
    size_t i = 0;
    int committed_other = 0;
    if (!ready)
        setup_once();
    memcpy(fr.mem, base_mem, sizeof base_mem);
    memcpy(fr.programmed, base_prog, sizeof base_prog);
    reopen();
    bp.boot = &boot;
    bp.reboot_requested = 0;
    while (i < size) {
        uint8_t op = data[i++];
        if (op < 0x40) {
            proto_header_t h;
            fxl_app_reply_t r;
            uint32_t n = 0;
            proto_err_t err;
            if (i + 2 <= size) {
                n = (uint32_t)(data[i] | (data[i + 1] << 8)) % sizeof payload;
                i += 2;
            }
            if (n > size - i)
                n = (uint32_t)(size - i);
            memcpy(payload, data + i, n);
            i += n;
            memset(&h, 0, sizeof h);
            h.type = (uint8_t)(0x40u + (op & 7u));
            h.length = (uint16_t)n;
            memset(&r, 0, sizeof r);
            r.payload = reply_buf;
            r.cap = sizeof reply_buf;
            err = fxl_boot_handler(&bp, NULL, &h, payload, &r);
            if (r.len > r.cap)
                abort();
            if (err == PROTO_OK && r.len == FXL_BOOT_RESULT_BYTES && reply_buf[0] > FXL_BOOT_EARG)
                abort();
            if (err == PROTO_OK && h.type == PROTO_IMAGE_COMMIT && reply_buf[0] == FXL_BOOT_OK)
                committed_other = 1;
        } else if (op < 0x80) {
            reopen();
        } else {
            fr.cut_at = fr.ops + (op & 31);
            /* run the next step (if any) against the failing flash, then power on */
        }
        if (fr.dead)
            reopen();
    }
    reopen();
    if (!boot.have_active)
        abort(); /* a bootable image was lost */
    if (!committed_other && (boot.active.size != sizeof image || memcmp(boot.active.hash, image_crc, 4) != 0))
        abort(); /* the old image stopped being the bootable one without a commit */
    return 0;
}
