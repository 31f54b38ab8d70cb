/* The bootloader: receives a firmware image over the protocol into flash, verifies it by
 * hash and makes it bootable, so that a power cut at any moment leaves a bootable image.
 *
 * FLASH LAYOUT (over a hal_flash_t region of N pages of P bytes):
 *
 *   page 0, 1   commit records, used in turn. Record seq s lives on page s % 2. The bootable
 *               image is the valid record with the highest seq whose image hash checks.
 *   page 2      the upload session: a header (size, hash, board id, target slot, CRC) and
 *               one progress mark per slot page, then a "verified" mark. Marks are one
 *               program unit each, programmed once from 0xFF to 0x00, never rewritten.
 *   slot A, B   (N - 3) / 2 pages each, from page 3. An upload always goes into the slot that
 *               is not bootable, so the bootable image is never touched until it is replaced.
 *
 * WHY A POWER CUT IS SAFE (every step is one flash operation; see tests/unit/test_boot.c,
 * which cuts power at every one of them):
 *   - IMAGE_BEGIN erases page 2 and programs a new header: a torn header fails its CRC, so
 *     there is no session and the host starts again from 0.
 *   - IMAGE_WRITE erases a slot page when it reaches its start, programs the data, and then
 *     the page's progress mark. After a cut the next offset is the start of the first
 *     unmarked page: a page is only marked after all its data is programmed.
 *   - IMAGE_VERIFY hashes the slot and programs the verified mark only on a match.
 *   - IMAGE_COMMIT needs the verified mark. It erases the older commit page and programs a
 *     record with seq + 1 pointing at the new slot. Until that record's CRC is complete, the
 *     old record (on the other page, untouched) still wins; afterwards the new one does.
 *     A session whose slot is the bootable one is ignored, so a cut before the session
 *     page is cleared is harmless.
 *
 * Memory: fxl_boot_t is the caller's, 120 bytes plus a pointer (124 on a 32-bit MCU, 128 on
 * a 64-bit host; boot.c checks it at compile time); nothing allocates. Hashing reads flash
 * through a 64-byte stack buffer.
 */
#ifndef FIXEL_BOOT_H
#define FIXEL_BOOT_H

#include <stdint.h>

#include "fixel/hal_flash.h"

/* Wire-visible status codes: byte 0 of the replies to IMAGE_BEGIN, IMAGE_WRITE, IMAGE_VERIFY
 * and IMAGE_COMMIT (u8 status, u8[3] 0, u32 next offset: boot_proto.h). IMAGE_STATUS's reply
 * starts with its flags instead, and REBOOT has no reply. */
typedef enum fxl_boot_status {
    FXL_BOOT_OK = 0,
    FXL_BOOT_ENOSESSION = 1,   /* IMAGE_WRITE/VERIFY/COMMIT without IMAGE_BEGIN */
    FXL_BOOT_EOFFSET = 2,      /* write not at the next offset; the reply says which */
    FXL_BOOT_ETOOBIG = 3,      /* image larger than a slot, or a write past its end */
    FXL_BOOT_EBOARD = 4,       /* image built for another board */
    FXL_BOOT_EHASHTYPE = 5,    /* unknown hash type */
    FXL_BOOT_EALIGN = 6,       /* write length not a multiple of the program unit */
    FXL_BOOT_EINCOMPLETE = 7,  /* verify before every byte was written */
    FXL_BOOT_EVERIFY = 8,      /* the hash of what was written does not match */
    FXL_BOOT_ENOTVERIFIED = 9, /* commit of an image that was not verified */
    FXL_BOOT_EFLASH = 10,      /* the flash failed */
    FXL_BOOT_ELAYOUT = 11,     /* the flash region is too small for the layout, or its pages
                                * are not whole programming units */
    FXL_BOOT_EARG = 12         /* malformed request */
} fxl_boot_status_t;

#define FXL_BOOT_HASH_CRC32  1u  /* CRC-32 (IEEE 802.3, as zlib.crc32), 4 bytes little-endian */
#define FXL_BOOT_HASH_SHA256 2u  /* SHA-256, 32 bytes */
#define FXL_BOOT_HASH_MAX    32u

/* A firmware image as IMAGE_BEGIN describes it. */
typedef struct fxl_boot_image {
    uint32_t size;
    uint32_t board_id;
    uint8_t hash_type;                  /* FXL_BOOT_HASH_* */
    uint8_t hash[FXL_BOOT_HASH_MAX];    /* hash_len() bytes used, the rest zero */
} fxl_boot_image_t;

typedef struct fxl_boot {
    const hal_flash_t *flash;
    uint32_t board_id;
    uint32_t slot_pages;        /* pages per slot */
    uint32_t mark_size;         /* bytes per mark: the flash's program unit */
    /* the bootable image, from the winning commit record */
    uint8_t have_active;
    uint8_t active_slot;
    uint32_t active_seq;
    fxl_boot_image_t active;
    /* the upload in progress */
    uint8_t have_session;
    uint8_t session_slot;
    uint8_t session_verified;
    uint8_t session_lost;       /* the last fxl_boot_open could not read the session page */
    uint32_t next;              /* next offset the upload expects */
    fxl_boot_image_t session;
    /* FXL_BOOT_OK, or what the last fxl_boot_open failed with: fxl_boot_begin refuses */
    uint8_t fault;
} fxl_boot_t;

/* Everything IMAGE_STATUS reports. */
typedef struct fxl_boot_info {
    uint32_t board_id;
    uint32_t slot_size;          /* the largest image that fits */
    uint8_t have_active;         /* a bootable image exists */
    uint8_t active_slot;         /* 0 = A, 1 = B */
    uint32_t active_seq;
    fxl_boot_image_t active;
    uint8_t have_session;        /* an upload is in progress */
    uint8_t session_verified;
    uint8_t session_lost;        /* the last fxl_boot_open could not read the upload in
                                  * progress: IMAGE_BEGIN starts again from 0 */
    uint32_t next;               /* next offset to send (resume from here) */
    fxl_boot_image_t session;
    uint8_t fault;               /* the last fxl_boot_open failed (FXL_BOOT_EFLASH ...) */
} fxl_boot_info_t;

/* Read the layout and the commit records from flash (what a reset does). The bootable
 * image is chosen here: the newest valid record whose image hash matches.
 * Returns FXL_BOOT_OK, FXL_BOOT_ELAYOUT or FXL_BOOT_EFLASH (a read failed, also one while
 * hashing a candidate image). On a failure nothing is known of what flash holds: the state
 * reports no image and fxl_boot_begin refuses with that status (so no upload can go into a
 * slot that holds the bootable image) until an fxl_boot_open succeeds. A read of the upload
 * session that fails is not such a failure: the bootable image is known and uploads go into
 * the other slot, so the open succeeds with no session and session_lost set (the upload in
 * progress, if there was one, starts again from 0; IMAGE_STATUS says so). */
int fxl_boot_open(fxl_boot_t *b, const hal_flash_t *flash, uint32_t board_id);

/* Bytes of hash for a hash type, 0 when unknown. */
uint32_t fxl_boot_hash_len(uint8_t hash_type);

/* IMAGE_BEGIN: start an upload, or resume the one in progress when img matches it.
 * *next gets the offset to send next (0 for a new upload). */
int fxl_boot_begin(fxl_boot_t *b, const fxl_boot_image_t *img, uint32_t *next);

/* IMAGE_WRITE: len bytes at offset, which must be the next offset. Lengths are multiples
 * of the flash program unit except for the image's last chunk. *next gets the new next
 * offset (also on FXL_BOOT_EOFFSET, so the host can resynchronise). */
int fxl_boot_write(fxl_boot_t *b, uint32_t offset, const uint8_t *data, uint32_t len,
                   uint32_t *next);

/* IMAGE_VERIFY: hash the written image; on a match it is marked verified, on a mismatch
 * the session is dropped so the next IMAGE_BEGIN starts from 0 (FXL_BOOT_EVERIFY). A read
 * that fails while hashing is FXL_BOOT_EFLASH and keeps the session: IMAGE_VERIFY may be
 * asked again, and after a reset IMAGE_BEGIN of the same image resumes at its end. */
int fxl_boot_verify(fxl_boot_t *b);

/* IMAGE_COMMIT: make the verified upload the bootable image. */
int fxl_boot_commit(fxl_boot_t *b);

/* IMAGE_STATUS. */
void fxl_boot_info(const fxl_boot_t *b, fxl_boot_info_t *out);

/* Where the bootable image starts in the flash region (byte address) and its size;
 * returns 0 when there is none. A board's boot stub jumps to it. */
int fxl_boot_active_region(const fxl_boot_t *b, uint32_t *addr, uint32_t *size);

/* Hashing, exposed for tests and for the host-side vectors. */
typedef struct fxl_sha256 {
    uint32_t h[8];
    uint64_t len;
    uint8_t buf[64];
    uint32_t fill;
} fxl_sha256_t;
void fxl_sha256_init(fxl_sha256_t *s);
void fxl_sha256_update(fxl_sha256_t *s, const uint8_t *data, uint32_t len);
void fxl_sha256_final(fxl_sha256_t *s, uint8_t out[32]);
/* CRC-32 (IEEE, reflected, init and xor-out 0xFFFFFFFF), continuable: pass 0 to start. */
uint32_t fxl_boot_crc32(uint32_t crc, const uint8_t *data, uint32_t len);

#endif
