/* The bootloader core: flash layout, upload session, verify and commit. See fixel/boot.h
 * for the layout and the argument why every power cut leaves a bootable image. */
#include "fixel/boot.h"

#include <stddef.h>
#include <string.h>

#define REC_MAGIC_COMMIT  0x434C5846u /* "FXLC" */
#define REC_MAGIC_SESSION 0x534C5846u /* "FXLS" */
#define REC_BYTES   56u  /* encoded record: a multiple of every program unit (1..8) */
#define MARKS_AT    64u  /* session page: marks start here */
#define PAGE_COMMIT0 0u
#define PAGE_SESSION 2u
#define FIRST_SLOT_PAGE 3u

#ifndef FXL_BOOT_CHECK_AT_OPEN
/* 1 (default): fxl_boot_open hashes each candidate image and skips one that does not match
 *   its record (costs one pass over the image at every reset).
 * 0: trust the newest valid record. */
#define FXL_BOOT_CHECK_AT_OPEN 1
#endif

/* boot.h states the size of fxl_boot_t: keep it true when a field is added (C99 has no
 * _Static_assert; a negative array size stops the build). */
typedef char fxl__boot_size_is_documented[sizeof(fxl_boot_t) == 120u + sizeof(const hal_flash_t *)
                                          ? 1 : -1];

typedef struct rec {
    uint32_t magic;
    uint32_t seq;
    uint8_t slot;
    fxl_boot_image_t img;
} rec_t;

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

uint32_t fxl_boot_hash_len(uint8_t hash_type)
{
    switch (hash_type) {
    case FXL_BOOT_HASH_CRC32: return 4u;
    case FXL_BOOT_HASH_SHA256: return 32u;
    default: return 0u;
    }
}

static void rec_encode(const rec_t *r, uint8_t out[REC_BYTES])
{
    memset(out, 0, REC_BYTES);
    put32(out + 0, r->magic);
    put32(out + 4, r->seq);
    out[8] = r->slot;
    out[9] = r->img.hash_type;
    put32(out + 12, r->img.size);
    put32(out + 16, r->img.board_id);
    memcpy(out + 20, r->img.hash, FXL_BOOT_HASH_MAX);
    put32(out + 52, fxl_boot_crc32(0, out, 52));
}

/* Returns 1 when the bytes hold a well-formed record with the given magic. */
static int rec_decode(const uint8_t in[REC_BYTES], uint32_t magic, rec_t *r)
{
    uint32_t hl;
    if (get32(in) != magic || get32(in + 52) != fxl_boot_crc32(0, in, 52))
        return 0;
    r->magic = magic;
    r->seq = get32(in + 4);
    r->slot = in[8];
    memset(&r->img, 0, sizeof r->img);
    r->img.hash_type = in[9];
    r->img.size = get32(in + 12);
    r->img.board_id = get32(in + 16);
    hl = fxl_boot_hash_len(r->img.hash_type);
    if (r->slot > 1 || hl == 0)
        return 0;
    memcpy(r->img.hash, in + 20, hl);
    return 1;
}

static int same_image(const fxl_boot_image_t *a, const fxl_boot_image_t *b)
{
    return a->size == b->size && a->board_id == b->board_id && a->hash_type == b->hash_type &&
           memcmp(a->hash, b->hash, fxl_boot_hash_len(a->hash_type)) == 0;
}

static uint32_t slot_addr(const fxl_boot_t *b, uint32_t slot)
{
    return (FIRST_SLOT_PAGE + slot * b->slot_pages) * b->flash->page_size;
}

static uint32_t slot_size(const fxl_boot_t *b)
{
    return b->slot_pages * b->flash->page_size;
}

static int fl_erase(const fxl_boot_t *b, uint32_t page)
{
    return b->flash->erase(b->flash->ctx, page) == HAL_FLASH_OK ? FXL_BOOT_OK : FXL_BOOT_EFLASH;
}

static int fl_program(const fxl_boot_t *b, uint32_t addr, const uint8_t *p, uint32_t n)
{
    return b->flash->program(b->flash->ctx, addr, p, n) == HAL_FLASH_OK ? FXL_BOOT_OK
                                                                        : FXL_BOOT_EFLASH;
}

static int fl_read(const fxl_boot_t *b, uint32_t addr, uint8_t *p, uint32_t n)
{
    return b->flash->read(b->flash->ctx, addr, p, n) == HAL_FLASH_OK ? FXL_BOOT_OK
                                                                     : FXL_BOOT_EFLASH;
}

/* A mark counts as set once any of its bits was cleared: it is only ever programmed after
 * the thing it records is complete, so even a torn mark program proves that. */
static int mark_read(const fxl_boot_t *b, uint32_t index, int *set)
{
    uint8_t m[8];
    uint32_t i;
    int rc = fl_read(b, PAGE_SESSION * b->flash->page_size + MARKS_AT + index * b->mark_size, m,
                     b->mark_size);
    *set = 0;
    for (i = 0; i < b->mark_size; i++)
        if (m[i] != 0xFFu)
            *set = 1;
    return rc;
}

static int mark_set(const fxl_boot_t *b, uint32_t index)
{
    static const uint8_t zeros[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    return fl_program(b, PAGE_SESSION * b->flash->page_size + MARKS_AT + index * b->mark_size,
                      zeros, b->mark_size);
}

/* Hash size bytes of flash from addr. */
static int hash_region(const fxl_boot_t *b, uint32_t addr, uint32_t size, uint8_t type,
                       uint8_t out[FXL_BOOT_HASH_MAX])
{
    uint8_t buf[64];
    fxl_sha256_t sha;
    uint32_t crc = 0, done = 0;
    memset(out, 0, FXL_BOOT_HASH_MAX);
    if (type == FXL_BOOT_HASH_SHA256)
        fxl_sha256_init(&sha);
    while (done < size) {
        uint32_t n = size - done < sizeof buf ? size - done : (uint32_t)sizeof buf;
        if (fl_read(b, addr + done, buf, n) != FXL_BOOT_OK)
            return FXL_BOOT_EFLASH;
        if (type == FXL_BOOT_HASH_SHA256)
            fxl_sha256_update(&sha, buf, n);
        else
            crc = fxl_boot_crc32(crc, buf, n);
        done += n;
    }
    if (type == FXL_BOOT_HASH_SHA256)
        fxl_sha256_final(&sha, out);
    else
        put32(out, crc);
    return FXL_BOOT_OK;
}

/* *match gets 1 when the slot holds img; a read that fails is FXL_BOOT_EFLASH, not a
 * mismatch. */
static int image_matches(const fxl_boot_t *b, uint32_t slot, const fxl_boot_image_t *img,
                         int *match)
{
    uint8_t h[FXL_BOOT_HASH_MAX];
    *match = 0;
    if (hash_region(b, slot_addr(b, slot), img->size, img->hash_type, h) != FXL_BOOT_OK)
        return FXL_BOOT_EFLASH;
    *match = memcmp(h, img->hash, fxl_boot_hash_len(img->hash_type)) == 0;
    return FXL_BOOT_OK;
}

static int image_fits(const fxl_boot_t *b, const fxl_boot_image_t *img)
{
    return img->size > 0 && img->size <= slot_size(b) && img->board_id == b->board_id;
}

/* Serial-number order, so a wrapped sequence number still compares right. */
static int seq_newer(uint32_t a, uint32_t b)
{
    return a != b && (uint32_t)(a - b) < 0x80000000u;
}

/* A read that fails here loses the upload in progress, never the bootable image: the next
 * IMAGE_BEGIN starts at 0 in the slot that is not bootable. session_lost reports it. */
static void load_session(fxl_boot_t *b)
{
    uint8_t raw[REC_BYTES];
    rec_t r;
    uint32_t pages, i;
    int set;

    b->have_session = 0;
    b->session_verified = 0;
    b->next = 0;
    if (fl_read(b, PAGE_SESSION * b->flash->page_size, raw, REC_BYTES) != FXL_BOOT_OK) {
        b->session_lost = 1;
        return;
    }
    if (!rec_decode(raw, REC_MAGIC_SESSION, &r) || !image_fits(b, &r.img))
        return;
    /* A session for the bootable slot is left over from a commit: it is finished. */
    if (b->have_active && r.slot == b->active_slot)
        return;
    if (!b->have_active && r.slot != 0)
        return;
    pages = (r.img.size + b->flash->page_size - 1) / b->flash->page_size;
    b->next = r.img.size;
    for (i = 0; i < pages; i++) {
        if (mark_read(b, i, &set) != FXL_BOOT_OK) {
            b->session_lost = 1;
            return;
        }
        if (!set) {
            b->next = i * b->flash->page_size;
            break;
        }
    }
    if (mark_read(b, b->slot_pages, &set) != FXL_BOOT_OK) {
        b->session_lost = 1;
        return;
    }
    b->session_verified = (uint8_t)(set && b->next == r.img.size);
    b->session = r.img;
    b->session_slot = r.slot;
    b->have_session = 1;
}

/* fxl_boot_open failed: what flash holds is unknown, so no slot is known to be free of the
 * bootable image, and fxl_boot_begin refuses with rc until an open succeeds. */
static int open_failed(fxl_boot_t *b, int rc)
{
    b->have_active = 0;
    b->have_session = 0;
    b->fault = (uint8_t)rc;
    return rc;
}

int fxl_boot_open(fxl_boot_t *b, const hal_flash_t *flash, uint32_t board_id)
{
    uint8_t raw[REC_BYTES];
    rec_t rec[2];
    int valid[2], order[2], k, match;
    uint32_t p;

    memset(b, 0, sizeof *b);
    b->flash = flash;
    b->board_id = board_id;
    if (flash->prog_align == 0 || flash->prog_align > 8 ||
        (flash->prog_align & (flash->prog_align - 1)) != 0 || flash->page_size < 128 ||
        flash->page_size % flash->prog_align != 0 || flash->page_count < FIRST_SLOT_PAGE + 2)
        return open_failed(b, FXL_BOOT_ELAYOUT);
    b->mark_size = flash->prog_align;
    b->slot_pages = (flash->page_count - FIRST_SLOT_PAGE) / 2;
    /* The session page must hold one mark per slot page plus the verified mark. */
    if (MARKS_AT + (b->slot_pages + 1) * b->mark_size > flash->page_size)
        return open_failed(b, FXL_BOOT_ELAYOUT);

    for (p = 0; p < 2; p++) {
        if (fl_read(b, (PAGE_COMMIT0 + p) * flash->page_size, raw, REC_BYTES) != FXL_BOOT_OK)
            return open_failed(b, FXL_BOOT_EFLASH);
        valid[p] = rec_decode(raw, REC_MAGIC_COMMIT, &rec[p]) && image_fits(b, &rec[p].img);
    }
    order[0] = (valid[1] && (!valid[0] || seq_newer(rec[1].seq, rec[0].seq))) ? 1 : 0;
    order[1] = 1 - order[0];
    for (k = 0; k < 2; k++) {
        const rec_t *r = &rec[order[k]];
        if (!valid[order[k]])
            continue;
        /* A read that fails is not a hash that does not match: falling back to the older
         * record would send the next upload into the newer image's slot. */
        if (FXL_BOOT_CHECK_AT_OPEN) {
            if (image_matches(b, r->slot, &r->img, &match) != FXL_BOOT_OK)
                return open_failed(b, FXL_BOOT_EFLASH);
            if (!match)
                continue;
        }
        b->have_active = 1;
        b->active_slot = r->slot;
        b->active_seq = r->seq;
        b->active = r->img;
        break;
    }
    load_session(b);
    return FXL_BOOT_OK;
}

int fxl_boot_begin(fxl_boot_t *b, const fxl_boot_image_t *img, uint32_t *next)
{
    uint8_t raw[REC_BYTES];
    rec_t r;
    uint8_t target = (uint8_t)(b->have_active ? 1u - b->active_slot : 0u);
    int rc;

    *next = 0;
    if (b->fault != FXL_BOOT_OK)
        return b->fault;
    if (fxl_boot_hash_len(img->hash_type) == 0)
        return FXL_BOOT_EHASHTYPE;
    if (img->board_id != b->board_id)
        return FXL_BOOT_EBOARD;
    if (img->size == 0)
        return FXL_BOOT_EARG;
    if (img->size > slot_size(b))
        return FXL_BOOT_ETOOBIG;
    if (b->have_session && b->session_slot == target && same_image(&b->session, img)) {
        *next = b->next;
        return FXL_BOOT_OK;
    }
    b->have_session = 0;
    memset(&r, 0, sizeof r);
    r.magic = REC_MAGIC_SESSION;
    r.slot = target;
    r.img = *img;
    memset(r.img.hash + fxl_boot_hash_len(img->hash_type), 0,
           FXL_BOOT_HASH_MAX - fxl_boot_hash_len(img->hash_type));
    rec_encode(&r, raw);
    rc = fl_erase(b, PAGE_SESSION);
    if (rc == FXL_BOOT_OK)
        rc = fl_program(b, PAGE_SESSION * b->flash->page_size, raw, REC_BYTES);
    if (rc != FXL_BOOT_OK)
        return rc;
    b->session = r.img;
    b->session_slot = target;
    b->session_verified = 0;
    b->next = 0;
    b->have_session = 1;
    return FXL_BOOT_OK;
}

int fxl_boot_write(fxl_boot_t *b, uint32_t offset, const uint8_t *data, uint32_t len,
                   uint32_t *next)
{
    const uint32_t P = b->flash->page_size, A = b->mark_size;
    uint32_t base;
    int rc;

    *next = b->next;
    if (!b->have_session)
        return FXL_BOOT_ENOSESSION;
    if (offset != b->next)
        return FXL_BOOT_EOFFSET;
    if (len > b->session.size - offset)
        return FXL_BOOT_ETOOBIG;
    if (len == 0)
        return FXL_BOOT_OK;
    if (len % A != 0 && offset + len != b->session.size)
        return FXL_BOOT_EALIGN;
    base = slot_addr(b, b->session_slot);
    while (len > 0) {
        uint32_t in_page = offset % P;
        uint32_t n = P - in_page < len ? P - in_page : len;
        uint32_t whole = n - n % A;
        if (in_page == 0 && (rc = fl_erase(b, (base + offset) / P)) != FXL_BOOT_OK)
            return rc;
        if (whole > 0 && (rc = fl_program(b, base + offset, data, whole)) != FXL_BOOT_OK)
            return rc;
        if (whole < n) {
            /* The image's last bytes: pad the final program unit with erased bytes. */
            uint8_t tail[8];
            memset(tail, 0xFF, sizeof tail);
            memcpy(tail, data + whole, n - whole);
            if ((rc = fl_program(b, base + offset + whole, tail, A)) != FXL_BOOT_OK)
                return rc;
        }
        offset += n;
        data += n;
        len -= n;
        b->next = offset;
        *next = offset;
        if ((offset % P == 0 || offset == b->session.size) &&
            (rc = mark_set(b, (offset - 1) / P)) != FXL_BOOT_OK)
            return rc;
    }
    return FXL_BOOT_OK;
}

int fxl_boot_verify(fxl_boot_t *b)
{
    int rc, match;
    if (!b->have_session)
        return FXL_BOOT_ENOSESSION;
    if (b->next != b->session.size)
        return FXL_BOOT_EINCOMPLETE;
    /* A read that fails says nothing of what was written: keep the session, so that the
     * host can ask again (or resume after a reset) without sending the image again. */
    if (image_matches(b, b->session_slot, &b->session, &match) != FXL_BOOT_OK)
        return FXL_BOOT_EFLASH;
    if (!match) {
        /* What is in flash is wrong: drop the session, so a new upload starts at 0. */
        b->have_session = 0;
        b->session_verified = 0;
        rc = fl_erase(b, PAGE_SESSION);
        return rc != FXL_BOOT_OK ? rc : FXL_BOOT_EVERIFY;
    }
    if (!b->session_verified && (rc = mark_set(b, b->slot_pages)) != FXL_BOOT_OK)
        return rc;
    b->session_verified = 1;
    return FXL_BOOT_OK;
}

int fxl_boot_commit(fxl_boot_t *b)
{
    uint8_t raw[REC_BYTES];
    rec_t r;
    int rc;

    if (!b->have_session)
        return FXL_BOOT_ENOSESSION;
    if (!b->session_verified)
        return FXL_BOOT_ENOTVERIFIED;
    memset(&r, 0, sizeof r);
    r.magic = REC_MAGIC_COMMIT;
    r.seq = b->have_active ? b->active_seq + 1u : 1u;
    r.slot = b->session_slot;
    r.img = b->session;
    rec_encode(&r, raw);
    /* The page for seq + 1 holds the record before the bootable one (or nothing). */
    rc = fl_erase(b, PAGE_COMMIT0 + (r.seq & 1u));
    if (rc == FXL_BOOT_OK)
        rc = fl_program(b, (PAGE_COMMIT0 + (r.seq & 1u)) * b->flash->page_size, raw, REC_BYTES);
    if (rc != FXL_BOOT_OK)
        return rc;
    b->have_active = 1;
    b->active_slot = r.slot;
    b->active_seq = r.seq;
    b->active = r.img;
    b->have_session = 0;
    b->session_verified = 0;
    b->next = 0;
    /* Tidy: a leftover session for the bootable slot is ignored anyway, so a failure here
     * does not undo the commit. */
    (void)fl_erase(b, PAGE_SESSION);
    return FXL_BOOT_OK;
}

void fxl_boot_info(const fxl_boot_t *b, fxl_boot_info_t *out)
{
    memset(out, 0, sizeof *out);
    out->board_id = b->board_id;
    out->fault = b->fault;
    out->slot_size = slot_size(b);
    out->have_active = b->have_active;
    out->active_slot = b->active_slot;
    out->active_seq = b->active_seq;
    if (b->have_active)
        out->active = b->active;
    out->have_session = b->have_session;
    out->session_lost = b->session_lost;
    out->session_verified = b->session_verified;
    out->next = b->have_session ? b->next : 0;
    if (b->have_session)
        out->session = b->session;
}

int fxl_boot_active_region(const fxl_boot_t *b, uint32_t *addr, uint32_t *size)
{
    if (!b->have_active)
        return 0;
    *addr = slot_addr(b, b->active_slot);
    *size = b->active.size;
    return 1;
}
