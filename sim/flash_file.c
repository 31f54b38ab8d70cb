/* File-backed NOR flash for the simulator (see flash_file.h). */
#define _POSIX_C_SOURCE 200809L
#include "flash_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int io_all(int fd, uint8_t *buf, uint32_t n, off_t at, int write_it)
{
    while (n > 0) {
        ssize_t k = write_it ? pwrite(fd, buf, n, at) : pread(fd, buf, n, at);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0) {
            if (k == 0)
                errno = EIO;   /* nothing moved, and no error said why */
            return -1;
        }
        buf += k;
        n -= (uint32_t)k;
        at += k;
    }
    return 0;
}

/* Counts an erase or program; the one that is cut happens only in part. */
static int is_cut(sim_flash_file_t *f)
{
    f->ops++;
    return f->cut_after > 0 && f->ops == f->cut_after;
}

static void power_off(void)
{
    fprintf(stderr, "fixel-sim: flash power cut\n");
    fflush(stderr);
    _exit(137);
}

static int ff_erase(void *ctx, uint32_t page)
{
    sim_flash_file_t *f = (sim_flash_file_t *)ctx;
    uint8_t buf[4096];
    uint32_t n = f->page_size;
    if (page >= f->page_count || n > sizeof buf)
        return HAL_FLASH_EINVAL;
    memset(buf, 0xFF, n);
    if (is_cut(f)) {
        (void)io_all(f->fd, buf, n / 2u, (off_t)page * f->page_size, 1);
        power_off();
    }
    return io_all(f->fd, buf, n, (off_t)page * f->page_size, 1) == 0 ? HAL_FLASH_OK : HAL_FLASH_EIO;
}

static int ff_program(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len)
{
    sim_flash_file_t *f = (sim_flash_file_t *)ctx;
    uint8_t buf[4096];
    uint32_t i;
    if (len == 0 || len > sizeof buf || (uint64_t)addr + len > (uint64_t)f->page_size * f->page_count ||
        addr / f->page_size != (addr + len - 1u) / f->page_size)
        return HAL_FLASH_EINVAL;
    if (io_all(f->fd, buf, len, (off_t)addr, 0) != 0)
        return HAL_FLASH_EIO;
    for (i = 0; i < len; i++)
        buf[i] &= data[i]; /* programming only clears bits */
    if (is_cut(f)) {
        (void)io_all(f->fd, buf, len / 2u, (off_t)addr, 1);
        power_off();
    }
    return io_all(f->fd, buf, len, (off_t)addr, 1) == 0 ? HAL_FLASH_OK : HAL_FLASH_EIO;
}

static int ff_read(void *ctx, uint32_t addr, uint8_t *out, uint32_t len)
{
    sim_flash_file_t *f = (sim_flash_file_t *)ctx;
    if ((uint64_t)addr + len > (uint64_t)f->page_size * f->page_count)
        return HAL_FLASH_EINVAL;
    return io_all(f->fd, out, len, (off_t)addr, 0) == 0 ? HAL_FLASH_OK : HAL_FLASH_EIO;
}

int sim_flash_file_open(sim_flash_file_t *f, hal_flash_t *hal, const char *path,
                        uint32_t page_size, uint32_t page_count)
{
    struct stat st;
    uint64_t size = (uint64_t)page_size * page_count;
    int created = 0;
    memset(f, 0, sizeof *f);
    f->fd = open(path, O_RDWR);
    if (f->fd < 0 && errno == ENOENT) {
        f->fd = open(path, O_RDWR | O_CREAT | O_EXCL, 0644);
        created = f->fd >= 0;
    }
    if (f->fd < 0) {
        fprintf(stderr, "fixel-sim: cannot open flash file %s: %s\n", path, strerror(errno));
        return -1;
    }
    if (fstat(f->fd, &st) != 0) {
        fprintf(stderr, "fixel-sim: cannot stat %s: %s\n", path, strerror(errno));
        close(f->fd);
        return -1;
    }
    if (st.st_size == 0) {
        uint8_t ff[1024];
        uint64_t at;
        memset(ff, 0xFF, sizeof ff);
        for (at = 0; at < size; at += sizeof ff)
            if (io_all(f->fd, ff, (uint32_t)(size - at < sizeof ff ? size - at : sizeof ff),
                       (off_t)at, 1) != 0) {
                /* a full disk or a size limit part way: the file is taken back to what it
                 * was (none, or empty), or the next start would refuse it for its size */
                int e = errno ? errno : EIO;
                fprintf(stderr, "fixel-sim: cannot write flash file %s: %s\n", path, strerror(e));
                if (created)
                    (void)unlink(path);
                else
                    (void)ftruncate(f->fd, 0);
                close(f->fd);
                return -1;
            }
    } else if ((uint64_t)st.st_size != size) {
        fprintf(stderr, "fixel-sim: flash file %s is %lld bytes, expected %llu\n", path,
                (long long)st.st_size, (unsigned long long)size);
        close(f->fd);
        return -1;
    }
    f->page_size = page_size;
    f->page_count = page_count;
    hal->ctx = f;
    hal->page_size = page_size;
    hal->page_count = page_count;
    hal->prog_align = 4;
    hal->erase = ff_erase;
    hal->program = ff_program;
    hal->read = ff_read;
    {
        /* a plain decimal count, or the tests that set it would pass without a cut */
        const char *cut = getenv("FIXEL_SIM_FLASH_CUT");
        if (cut && *cut) {
            char *end;
            errno = 0;
            f->cut_after = strtol(cut, &end, 10);
            if (errno || *end || cut[0] < '0' || cut[0] > '9') {
                fprintf(stderr, "fixel-sim: FIXEL_SIM_FLASH_CUT=%s is not an operation count\n", cut);
                close(f->fd);
                f->fd = -1;
                return -1;
            }
        }
    }
    return 0;
}

void sim_flash_file_close(sim_flash_file_t *f)
{
    if (f->fd >= 0)
        close(f->fd);
    f->fd = -1;
}
