/* The bootloader core against a RAM flash that keeps NOR rules and loses power on demand. */
#include "fxt.h"
#include "flash_ram.h"

#include "fixel/boot.h"

#define BOARD 0x6965u

static flash_ram_t fr;
static hal_flash_t fl;
static uint8_t snapshot[FLASH_RAM_MAX], snap_prog[FLASH_RAM_MAX];
/* Image buffers shared by the tests (this program also runs on a 64 KB board under QEMU). */
static uint8_t a[5000], c[5000];

/* An image of n pseudo-random bytes (seeded), with its hash. */
static void make_image(uint8_t *buf, uint32_t n, uint32_t seed, uint8_t type, fxl_boot_image_t *img)
{
    uint32_t i;
    for (i = 0; i < n; i++) {
        seed = seed * 1664525u + 1013904223u;
        buf[i] = (uint8_t)(seed >> 24);
    }
    memset(img, 0, sizeof *img);
    img->size = n;
    img->board_id = BOARD;
    img->hash_type = type;
    if (type == FXL_BOOT_HASH_SHA256) {
        fxl_sha256_t s;
        fxl_sha256_init(&s);
        fxl_sha256_update(&s, buf, n);
        fxl_sha256_final(&s, img->hash);
    } else {
        uint32_t c = fxl_boot_crc32(0, buf, n);
        img->hash[0] = (uint8_t)c;
        img->hash[1] = (uint8_t)(c >> 8);
        img->hash[2] = (uint8_t)(c >> 16);
        img->hash[3] = (uint8_t)(c >> 24);
    }
}

/* Upload from offset `from` in chunks; returns the first non-OK status (or OK). */
static int upload_from(fxl_boot_t *b, const uint8_t *buf, uint32_t n, uint32_t from, uint32_t chunk)
{
    uint32_t off = from, next;
    while (off < n) {
        uint32_t len = n - off < chunk ? n - off : chunk;
        int rc = fxl_boot_write(b, off, buf + off, len, &next);
        if (rc != FXL_BOOT_OK)
            return rc;
        if (next != off + len)
            return -100;
        off = next;
    }
    return FXL_BOOT_OK;
}

static int full_update(fxl_boot_t *b, const uint8_t *buf, const fxl_boot_image_t *img, uint32_t chunk)
{
    uint32_t next;
    int rc = fxl_boot_begin(b, img, &next);
    if (rc == FXL_BOOT_OK)
        rc = upload_from(b, buf, img->size, next, chunk);
    if (rc == FXL_BOOT_OK)
        rc = fxl_boot_verify(b);
    if (rc == FXL_BOOT_OK)
        rc = fxl_boot_commit(b);
    return rc;
}

static int active_is(const fxl_boot_t *b, const fxl_boot_image_t *img, const uint8_t *buf)
{
    uint32_t addr, size;
    if (!fxl_boot_active_region(b, &addr, &size) || size != img->size)
        return 0;
    if (memcmp(b->active.hash, img->hash, FXL_BOOT_HASH_MAX) != 0)
        return 0;
    return memcmp(fr.mem + addr, buf, size) == 0;
}

static void hexhash(const uint8_t *h, char *out)
{
    int i;
    for (i = 0; i < 32; i++)
        sprintf(out + 2 * i, "%02x", h[i]);
}

static void test_sha256_vectors(void)
{
    /* FIPS 180-2 examples, computed independently (e.g. sha256sum). */
    static const char *abc = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
    static const char *two = "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1";
    static const char *empty = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";
    static const char *mil = "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";
    const char *msg2 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    fxl_sha256_t s;
    uint8_t h[32], buf[1001];
    char hex[65];
    int i;

    fxl_sha256_init(&s);
    fxl_sha256_update(&s, (const uint8_t *)"abc", 3);
    fxl_sha256_final(&s, h);
    hexhash(h, hex);
    FXT_CHECK_MSG(strcmp(hex, abc) == 0, "abc -> %s", hex);

    fxl_sha256_init(&s);
    fxl_sha256_update(&s, (const uint8_t *)msg2, (uint32_t)strlen(msg2));
    fxl_sha256_final(&s, h);
    hexhash(h, hex);
    FXT_CHECK_MSG(strcmp(hex, two) == 0, "two-block -> %s", hex);

    fxl_sha256_init(&s);
    fxl_sha256_final(&s, h);
    hexhash(h, hex);
    FXT_CHECK_MSG(strcmp(hex, empty) == 0, "empty -> %s", hex);

    memset(buf, 'a', sizeof buf);
    fxl_sha256_init(&s);
    for (i = 0; i < 1000; i++) /* a million 'a' in uneven pieces */
        fxl_sha256_update(&s, buf, i % 2 ? 999 : 1001);
    fxl_sha256_final(&s, h);
    hexhash(h, hex);
    FXT_CHECK_MSG(strcmp(hex, mil) == 0, "million a -> %s", hex);
}

static void test_crc32_vectors(void)
{
    FXT_CHECK_EQ_I(fxl_boot_crc32(0, (const uint8_t *)"123456789", 9), 0xCBF43926u);
    FXT_CHECK_EQ_I(fxl_boot_crc32(0, (const uint8_t *)"", 0), 0);
    /* continuable: two pieces give the same as one */
    FXT_CHECK_EQ_I(fxl_boot_crc32(fxl_boot_crc32(0, (const uint8_t *)"1234", 4),
                                  (const uint8_t *)"56789", 5),
                   0xCBF43926u);
}

static void test_layout_rejects_small_flash(void)
{
    fxl_boot_t b;
    flash_ram_init(&fr, &fl, 256, 4, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_ELAYOUT);
    flash_ram_init(&fr, &fl, 128, 20, 8); /* 8 slot pages: their marks do not fit one page */
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_ELAYOUT);
    flash_ram_init(&fr, &fl, 256, 35, 3);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_ELAYOUT);
    /* pages that are not whole programming units: a piece inside the image would be padded
     * as if it were the image's end */
    flash_ram_init(&fr, &fl, 260, 20, 8);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_ELAYOUT);
    flash_ram_init(&fr, &fl, 264, 20, 8);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
}

static void test_fresh_then_two_updates(void)
{
    fxl_boot_image_t ia, ic;
    fxl_boot_t b;
    fxl_boot_info_t info;

    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(b.have_active, 0);
    fxl_boot_info(&b, &info);
    FXT_CHECK_EQ_I(info.slot_size, 16 * 256);

    make_image(a, 3000, 1, FXL_BOOT_HASH_SHA256, &ia);
    FXT_CHECK_EQ_I(full_update(&b, a, &ia, 100), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ia, a));
    FXT_CHECK_EQ_I(b.active_slot, 0);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ia, a));
    FXT_CHECK_EQ_I(b.active_seq, 1);
    FXT_CHECK_EQ_I(b.have_session, 0);

    make_image(c, 3500, 2, FXL_BOOT_HASH_CRC32, &ic);
    FXT_CHECK_EQ_I(full_update(&b, c, &ic, 256), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ic, c));
    FXT_CHECK_EQ_I(b.active_slot, 1);
    FXT_CHECK_EQ_I(b.active_seq, 2);

    /* a third update goes back into slot A and wins by sequence number */
    FXT_CHECK_EQ_I(full_update(&b, a, &ia, 64), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ia, a));
    FXT_CHECK_EQ_I(b.active_slot, 0);
    FXT_CHECK_EQ_I(b.active_seq, 3);
    FXT_CHECK_EQ_I(fr.reprograms, 0);
}

static void test_bad_requests(void)
{
    fxl_boot_image_t ia, ib;
    fxl_boot_t b;
    uint32_t next;

    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    make_image(a, 1000, 7, FXL_BOOT_HASH_SHA256, &ia);

    FXT_CHECK_EQ_I(fxl_boot_write(&b, 0, a, 16, &next), FXL_BOOT_ENOSESSION);
    FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_ENOSESSION);
    FXT_CHECK_EQ_I(fxl_boot_commit(&b), FXL_BOOT_ENOSESSION);

    ib = ia; ib.board_id = 1;
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ib, &next), FXL_BOOT_EBOARD);
    ib = ia; ib.hash_type = 9;
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ib, &next), FXL_BOOT_EHASHTYPE);
    ib = ia; ib.size = 0;
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ib, &next), FXL_BOOT_EARG);
    make_image(c, 5000, 8, FXL_BOOT_HASH_CRC32, &ib);
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ib, &next), FXL_BOOT_ETOOBIG);

    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ia, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(next, 0);
    FXT_CHECK_EQ_I(fxl_boot_write(&b, 8, a, 16, &next), FXL_BOOT_EOFFSET);
    FXT_CHECK_EQ_I(next, 0);
    FXT_CHECK_EQ_I(fxl_boot_write(&b, 0, a, 10, &next), FXL_BOOT_EALIGN);
    FXT_CHECK_EQ_I(fxl_boot_write(&b, 0, a, 1001, &next), FXL_BOOT_ETOOBIG);
    FXT_CHECK_EQ_I(fxl_boot_write(&b, 0, a, 400, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(next, 400);
    FXT_CHECK_EQ_I(fxl_boot_write(&b, 0, a, 400, &next), FXL_BOOT_EOFFSET); /* a replay */
    FXT_CHECK_EQ_I(next, 400);
    FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_EINCOMPLETE);
    FXT_CHECK_EQ_I(fxl_boot_commit(&b), FXL_BOOT_ENOTVERIFIED);
    /* the last chunk may be any length */
    FXT_CHECK_EQ_I(fxl_boot_write(&b, 400, a + 400, 600, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_commit(&b), FXL_BOOT_ENOTVERIFIED);
    FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_commit(&b), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ia, a));
}

/* A read that fails at a reset: the state must not offer a slot for the next upload, since
 * either slot may hold the bootable image. The newest image is in slot B here, the older in
 * slot A; a failed hash read of B fell back to A (or to no image), so an upload went into B. */
static void test_read_failure_at_open_refuses_uploads(void)
{
    fxl_boot_image_t ia, ic;
    fxl_boot_t b;
    fxl_boot_info_t info;
    uint32_t next = 99;
    long cut, writes;

    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    make_image(a, 3000, 21, FXL_BOOT_HASH_SHA256, &ia);
    make_image(c, 2000, 22, FXL_BOOT_HASH_CRC32, &ic);
    FXT_CHECK_EQ_I(full_update(&b, a, &ia, 256), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(full_update(&b, c, &ic, 256), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(b.active_slot, 1);
    writes = fr.erases + fr.programs;

    /* operation 0 and 1 read the commit records, 2 is the first read of slot B's image */
    for (cut = 0; cut <= 2; cut++) {
        flash_ram_power_on(&fr);
        fr.cut_at = cut;
        FXT_CHECK_MSG(fxl_boot_open(&b, &fl, BOARD) == FXL_BOOT_EFLASH, "read %ld failed unseen", cut);
        flash_ram_power_on(&fr); /* the flash reads again, but nothing was read at the reset */
        FXT_CHECK_EQ_I(b.have_active, 0);
        fxl_boot_info(&b, &info);
        FXT_CHECK_EQ_I(info.have_active, 0);
        FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ia, &next), FXL_BOOT_EFLASH);
        FXT_CHECK_EQ_I(next, 0);
        FXT_CHECK_EQ_I(fxl_boot_write(&b, 0, a, 256, &next), FXL_BOOT_ENOSESSION);
    }
    FXT_CHECK_EQ_I(fr.erases + fr.programs, writes); /* nothing was erased or programmed */
    flash_ram_power_on(&fr);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ic, c));
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ia, &next), FXL_BOOT_OK); /* into slot A */
    FXT_CHECK_EQ_I(b.session_slot, 0);
}

/* A flash whose reads fail for a while and then work again (a marginal supply, a bus
 * glitch): fail_reads counts down the reads to fail, after skip_reads good ones. Erase and
 * program go straight to the RAM flash. */
static hal_flash_t flaky;
static long skip_reads, fail_reads;

static int flaky_read(void *ctx, uint32_t addr, uint8_t *out, uint32_t len)
{
    if (skip_reads > 0)
        skip_reads--;
    else if (fail_reads > 0) {
        fail_reads--;
        return HAL_FLASH_EIO;
    }
    return fl.read(ctx, addr, out, len);
}

static void flaky_init(void)
{
    flaky = fl;
    flaky.read = flaky_read;
    skip_reads = 0;
    fail_reads = 0;
}

/* A read that fails while verifying is not a hash that does not match: the session stays,
 * so the host can ask again, and after a reset the upload resumes at its end. */
static void test_read_failure_at_verify_keeps_session(void)
{
    fxl_boot_image_t ia;
    fxl_boot_t b;
    uint32_t next;
    long writes;

    flash_ram_init(&fr, &fl, 256, 35, 4);
    flaky_init();
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &flaky, BOARD), FXL_BOOT_OK);
    make_image(a, 3000, 31, FXL_BOOT_HASH_SHA256, &ia);
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ia, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(upload_from(&b, a, ia.size, 0, 256), FXL_BOOT_OK);
    writes = fr.erases + fr.programs;

    skip_reads = 5; /* the hash fails part way through the image */
    fail_reads = 1;
    FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_EFLASH);
    FXT_CHECK_EQ_I(b.have_session, 1);
    FXT_CHECK_EQ_I(b.session_verified, 0);
    FXT_CHECK_EQ_I(b.next, ia.size);
    FXT_CHECK_EQ_I(fr.erases + fr.programs, writes); /* the session page was not erased */

    fail_reads = 1; /* and once at the first read */
    FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_EFLASH);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &flaky, BOARD), FXL_BOOT_OK); /* reset */
    FXT_CHECK_EQ_I(b.have_session, 1);
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ia, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(next, ia.size);
    FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_commit(&b), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ia, a));
}

/* A read of the session page that fails at a reset loses the upload in progress (it starts
 * again from 0), never the bootable image, and says so rather than reporting no upload. */
static void test_read_failure_of_the_session_is_reported(void)
{
    fxl_boot_image_t ia, ic;
    fxl_boot_t b;
    fxl_boot_info_t info;
    uint32_t next, addr, size;
    long cut;

    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    make_image(a, 1000, 41, FXL_BOOT_HASH_CRC32, &ia);
    make_image(c, 3000, 42, FXL_BOOT_HASH_CRC32, &ic);
    FXT_CHECK_EQ_I(full_update(&b, a, &ia, 256), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ic, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_write(&b, 0, c, 1100, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(b.session_lost, 0);

    /* reads 0, 1: commit records; 2 .. 17: the bootable image (1000 bytes in 64s); 18: the
     * session header, 19 .. 23 its page marks (1100 bytes: four set), 24 the verified mark */
    for (cut = 18; cut <= 24; cut++) {
        flash_ram_power_on(&fr);
        fr.cut_at = cut;
        FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
        flash_ram_power_on(&fr);
        FXT_CHECK(active_is(&b, &ia, a));
        FXT_CHECK_MSG(b.have_session == 0 && b.session_lost == 1, "cut %ld: session %d lost %d",
                      cut, b.have_session, b.session_lost);
        fxl_boot_info(&b, &info);
        FXT_CHECK_EQ_I(info.session_lost, 1);
        FXT_CHECK_EQ_I(info.have_active, 1);
        FXT_CHECK_EQ_I(fxl_boot_active_region(&b, &addr, &size), 1);
    }
    /* the next reset that reads it finds the upload again */
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(b.session_lost, 0);
    FXT_CHECK_EQ_I(b.have_session, 1);
    FXT_CHECK_EQ_I(b.next, 1024);
    /* lost or not, an upload is taken, into the slot that is not bootable */
    flash_ram_power_on(&fr);
    fr.cut_at = 18;
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    flash_ram_power_on(&fr);
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ic, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(next, 0);
    FXT_CHECK_EQ_I(b.session_slot, 1 - b.active_slot);
    FXT_CHECK_EQ_I(upload_from(&b, c, ic.size, 0, 256), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_commit(&b), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ic, c));
}

static void test_wrong_hash_is_never_bootable(void)
{
    fxl_boot_image_t ia, ic;
    fxl_boot_t b;
    uint32_t next;

    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    make_image(a, 2000, 3, FXL_BOOT_HASH_SHA256, &ia);
    FXT_CHECK_EQ_I(full_update(&b, a, &ia, 128), FXL_BOOT_OK);

    make_image(c, 2000, 4, FXL_BOOT_HASH_SHA256, &ic);
    c[1234] ^= 0x10; /* the data sent differs from what the header promised */
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ic, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(upload_from(&b, c, ic.size, 0, 128), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_EVERIFY);
    FXT_CHECK_EQ_I(fxl_boot_commit(&b), FXL_BOOT_ENOSESSION);
    FXT_CHECK(active_is(&b, &ia, a));
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ia, a));
    FXT_CHECK_EQ_I(b.have_session, 0);
    /* a fresh begin starts over at 0 */
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ic, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(next, 0);
}

static void test_corrupt_active_falls_back(void)
{
    fxl_boot_image_t ia, ic;
    fxl_boot_t b;
    uint32_t addr, size;

    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    make_image(a, 2000, 5, FXL_BOOT_HASH_CRC32, &ia);
    make_image(c, 2100, 6, FXL_BOOT_HASH_CRC32, &ic);
    FXT_CHECK_EQ_I(full_update(&b, a, &ia, 200), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(full_update(&b, c, &ic, 200), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ic, c));
    FXT_CHECK(fxl_boot_active_region(&b, &addr, &size));
    fr.mem[addr + 77] ^= 0x01; /* a bit rots in the bootable image */
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ia, a));
    FXT_CHECK_EQ_I(b.active_seq, 1);
}

static void test_resume_after_reset(void)
{
    fxl_boot_image_t ia;
    fxl_boot_t b;
    uint32_t next;

    flash_ram_init(&fr, &fl, 256, 35, 4);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    make_image(a, 3000, 9, FXL_BOOT_HASH_SHA256, &ia);
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ia, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_write(&b, 0, a, 1100, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK); /* reset */
    FXT_CHECK_EQ_I(b.have_session, 1);
    FXT_CHECK_EQ_I(b.next, 1024); /* the first page not completely written */
    FXT_CHECK_EQ_I(fxl_boot_begin(&b, &ia, &next), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(next, 1024);
    FXT_CHECK_EQ_I(upload_from(&b, a, ia.size, next, 300), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK); /* reset after verify */
    FXT_CHECK_EQ_I(b.session_verified, 1);
    FXT_CHECK_EQ_I(fxl_boot_commit(&b), FXL_BOOT_OK);
    FXT_CHECK(active_is(&b, &ia, a));
    FXT_CHECK_EQ_I(fr.reprograms, 0);
}

/* Cut power at every flash operation of an update (and a second time while resuming):
 * after each cut the old image or (once its record is complete) the new one boots, never
 * neither, and the resumed upload finishes with the new image bootable. */
static void power_loss_sweep(uint32_t page, uint32_t pages, uint32_t align, uint32_t chunk,
                             uint8_t type)
{
    fxl_boot_image_t ia, ic;
    fxl_boot_t b;
    long total, k, commit_ops = -1;
    uint32_t na = 5 * page + 17, nc = 7 * page - 40;
    int new_seen = 0, old_seen = 0;

    flash_ram_init(&fr, &fl, page, pages, align);
    make_image(a, na, 11, type, &ia);
    make_image(c, nc, 12, type, &ic);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(full_update(&b, a, &ia, chunk), FXL_BOOT_OK);
    memcpy(snapshot, fr.mem, sizeof snapshot);
    memcpy(snap_prog, fr.programmed, sizeof snap_prog);

    /* How many operations a clean update takes, from power on (open included). */
    flash_ram_power_on(&fr);
    FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
    FXT_CHECK_EQ_I(full_update(&b, c, &ic, chunk), FXL_BOOT_OK);
    total = fr.ops;
    FXT_CHECK(total > 20);

    for (k = 0; k < total; k++) {
        int rc;
        uint32_t next;
        memcpy(fr.mem, snapshot, sizeof snapshot);
        memcpy(fr.programmed, snap_prog, sizeof snap_prog);
        flash_ram_power_on(&fr);
        fr.seed = (uint32_t)k * 2654435761u + 1u;
        fr.cut_at = k;
        rc = fxl_boot_open(&b, &fl, BOARD);
        if (rc == FXL_BOOT_OK)
            rc = full_update(&b, c, &ic, chunk);
        /* Only the last operation, clearing the finished session, may fail unseen. */
        FXT_CHECK_MSG(rc != FXL_BOOT_OK || k == total - 1, "cut %ld: the update did not see it", k);

        flash_ram_power_on(&fr);
        FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
        if (active_is(&b, &ia, a)) {
            old_seen = 1;
            FXT_CHECK_MSG(commit_ops < 0 || k < commit_ops, "cut %ld: old image after new", k);
        } else if (active_is(&b, &ic, c)) {
            new_seen = 1;
            if (commit_ops < 0)
                commit_ops = k;
        } else {
            FXT_CHECK_MSG(0, "cut %ld: no bootable image", k);
            continue;
        }
        if (b.have_session) {
            FXT_CHECK_MSG(b.next % page == 0 || b.next == nc, "cut %ld: next %u", k,
                          (unsigned)b.next);
        }
        /* Resume, losing power once more somewhere in it, then resume again. */
        fr.cut_at = (long)(flash_ram_rand(&fr) % (uint32_t)total);
        rc = full_update(&b, c, &ic, chunk);
        flash_ram_power_on(&fr);
        FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
        FXT_CHECK_MSG(active_is(&b, &ia, a) || active_is(&b, &ic, c), "cut %ld+: none boots", k);
        if (!active_is(&b, &ic, c)) {
            rc = fxl_boot_begin(&b, &ic, &next);
            FXT_CHECK_EQ_I(rc, FXL_BOOT_OK);
            FXT_CHECK(next <= nc);
            FXT_CHECK_EQ_I(upload_from(&b, c, nc, next, chunk), FXL_BOOT_OK);
            FXT_CHECK_EQ_I(fxl_boot_verify(&b), FXL_BOOT_OK);
            FXT_CHECK_EQ_I(fxl_boot_commit(&b), FXL_BOOT_OK);
            FXT_CHECK_EQ_I(fxl_boot_open(&b, &fl, BOARD), FXL_BOOT_OK);
        }
        FXT_CHECK_MSG(active_is(&b, &ic, c), "cut %ld: resumed update did not boot", k);
    }
    FXT_CHECK(old_seen && new_seen);
    FXT_CHECK_EQ_I(fr.reprograms, 0);
    printf("  %ld cut points (page %u, unit %u, chunk %u): the new image boots from cut %ld on\n",
           total, (unsigned)page, (unsigned)align, (unsigned)chunk, commit_ops);
}

static void test_power_loss_sha256_unit4(void) { power_loss_sweep(256, 35, 4, 100, FXL_BOOT_HASH_SHA256); }
static void test_power_loss_crc32_unit1(void) { power_loss_sweep(128, 67, 1, 77, FXL_BOOT_HASH_CRC32); }
static void test_power_loss_sha256_unit8(void) { power_loss_sweep(512, 19, 8, 512, FXL_BOOT_HASH_SHA256); }

int main(void)
{
    FXT_RUN(test_sha256_vectors);
    FXT_RUN(test_crc32_vectors);
    FXT_RUN(test_layout_rejects_small_flash);
    FXT_RUN(test_fresh_then_two_updates);
    FXT_RUN(test_bad_requests);
    FXT_RUN(test_read_failure_at_open_refuses_uploads);
    FXT_RUN(test_read_failure_at_verify_keeps_session);
    FXT_RUN(test_read_failure_of_the_session_is_reported);
    FXT_RUN(test_wrong_hash_is_never_bootable);
    FXT_RUN(test_corrupt_active_falls_back);
    FXT_RUN(test_resume_after_reset);
    FXT_RUN(test_power_loss_sha256_unit4);
    FXT_RUN(test_power_loss_crc32_unit1);
    FXT_RUN(test_power_loss_sha256_unit8);
    return fxt_done("boot");
}
