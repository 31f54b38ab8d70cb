/* sim/outfile.c's symlink following, with readlink replaced for one link: Linux keeps no
 * symlink target past 4,095 bytes, other file systems may, and readlink(2) cuts what does not
 * fit in its buffer and returns the byte count cut to, with no error. Such a target must be
 * refused, never written as the shorter path it was cut to. */
#define _XOPEN_SOURCE 700
#include "fxt.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

/* A link whose real target is FAKE_MARK reads as fake_target (kernel semantics: cut to the
 * buffer's size, no NUL, the length returned). */
#define FAKE_MARK "fake-long-target"
static char fake_target[8192];

static ssize_t test_readlink(const char *path, char *buf, size_t size);
#define readlink test_readlink
#include "../../sim/outfile.c"
#undef readlink

static ssize_t test_readlink(const char *path, char *buf, size_t size)
{
    char real[64];
    ssize_t n = readlink(path, real, sizeof real - 1u);
    size_t len = strlen(fake_target);
    if (n < 0 || (size_t)n != strlen(FAKE_MARK) || memcmp(real, FAKE_MARK, (size_t)n) != 0)
        return readlink(path, buf, size);
    if (len > size)
        len = size;
    memcpy(buf, fake_target, len);
    return (ssize_t)len;
}

static char dir[64];

static void enter_dir(void)
{
    strcpy(dir, "/tmp/fxl_outfile_XXXXXX");
    if (!mkdtemp(dir) || chdir(dir) != 0) {
        perror(dir);
        exit(1);
    }
}

/* "./" repeated, then NAME: LEN bytes in all (LEN - strlen(NAME) even) */
static void dots_then(char *out, size_t len, const char *name)
{
    size_t i, n = strlen(name);
    for (i = 0; i + n < len; i += 2u)
        memcpy(out + i, "./", 2u);
    strcpy(out + len - n, name);
}

static int exists(const char *p)
{
    struct stat st;
    return lstat(p, &st) == 0;
}

/* A dangling link whose target, 4,110 bytes, cut at 4,095 names another link, l2x, to abc.ppm
 * (a cut path itself is too long for the temporary beside it; one that leads on through a
 * link with an absolute target is not): abc.ppm was created and written */
static void test_cut_target_refused(void)
{
    char abc[128];
    sim_out_t o;
    int rc;
    dots_then(fake_target, 4095u, "l2x");
    strcat(fake_target, "-not-this.ppm");
    snprintf(abc, sizeof abc, "%s/abc.ppm", dir);
    FXT_CHECK(symlink(FAKE_MARK, "long.ppm") == 0);
    FXT_CHECK(symlink(abc, "l2x") == 0);
    errno = 0;
    rc = sim_out_open(&o, "long.ppm");
    if (rc == 0) {
        fputs("P6\n1 1\n255\nabc", o.f);
        sim_out_commit(&o);
    }
    FXT_CHECK_EQ_I(rc, -1);
    FXT_CHECK_EQ_I(errno, ENAMETOOLONG);
    FXT_CHECK(!exists("abc.ppm"));
    FXT_CHECK(exists("long.ppm"));
    remove("abc.ppm");
    remove("l2x");
    remove("long.ppm");
}

/* A long target that fits is followed whole (4,001 bytes: the temporary beside it, .abc.ppm.PID.K.tmp,
 * must fit in PATH_MAX too) */
static void test_long_target_followed(void)
{
    static char target[4096];
    sim_out_t o;
    struct stat st;
    dots_then(target, 4001u, "abc.ppm");
    FXT_CHECK(symlink(target, "edge.ppm") == 0);
    FXT_CHECK_EQ_I(sim_out_open(&o, "edge.ppm"), 0);
    if (o.f) {
        fputs("P6\n1 1\n255\nabc", o.f);
        FXT_CHECK_EQ_I(sim_out_commit(&o), 0);
    }
    FXT_CHECK(lstat("edge.ppm", &st) == 0 && S_ISLNK(st.st_mode));
    FXT_CHECK(stat("abc.ppm", &st) == 0 && S_ISREG(st.st_mode) && st.st_size == 14);
    remove("abc.ppm");
    remove("edge.ppm");
}

int main(void)
{
    enter_dir();
    FXT_RUN(test_cut_target_refused);
    FXT_RUN(test_long_target_followed);
    if (chdir("/") != 0 || rmdir(dir) != 0)
        perror(dir);
    return fxt_done("sim_outfile");
}
