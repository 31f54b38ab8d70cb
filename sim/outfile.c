/* Output files written through a temporary beside the target (outfile.h). */
#define _XOPEN_SOURCE 700 /* realpath, readlink, lstat, fchmod */
#include "outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* A symlink's target with its NUL fits in PATH_MAX (4096 on Linux): readlink fills a buffer that
 * size, and one that comes back full was cut (a longer target, on a file system that keeps one),
 * so the path would be another file's: refused with ENAMETOOLONG, as open() refuses such paths. */
#define LINK_MAX_BYTES 4096u

/* path with its symlinks followed as fopen would, also when the last one dangles (realpath
 * fails then): a malloc'd string, or NULL with errno set. */
static char *follow(const char *path)
{
    struct stat st;
    char *cur = malloc(strlen(path) + 1u), *link = NULL, *next;
    const char *slash;
    ssize_t n;
    size_t dir_len;
    int hops;
    if (!cur) {
        errno = ENOMEM;
        return NULL;
    }
    strcpy(cur, path);
    for (hops = 0; hops < 40; hops++) {
        if (lstat(cur, &st) != 0 || !S_ISLNK(st.st_mode))
            return cur;
        link = malloc(LINK_MAX_BYTES);
        if (!link)
            break;
        n = readlink(cur, link, LINK_MAX_BYTES);
        if (n < 0 || (size_t)n >= LINK_MAX_BYTES) {
            if (n >= 0)
                errno = ENAMETOOLONG;
            free(link);
            free(cur);
            return NULL;
        }
        link[n] = '\0';
        slash = strrchr(cur, '/');
        dir_len = link[0] != '/' && slash ? (size_t)(slash - cur) + 1u : 0u;
        next = malloc(dir_len + (size_t)n + 1u);
        if (!next)
            break;
        memcpy(next, cur, dir_len);
        strcpy(next + dir_len, link);
        free(link);
        link = NULL;
        free(cur);
        cur = next;
    }
    free(link);
    free(cur);
    errno = hops < 40 ? ENOMEM : ELOOP;
    return NULL;
}

static void forget(sim_out_t *o)
{
    free(o->tmp);
    free(o->target);
    o->tmp = o->target = NULL;
    o->f = NULL;
}

int sim_out_open(sim_out_t *o, const char *path)
{
    struct stat st;
    char *real = NULL;
    const char *target, *slash;
    size_t dir_len, cap;
    int k, fd = -1, e, exists;
    memset(o, 0, sizeof *o);
    if (strcmp(path, "-") == 0) {
        o->f = stdout;
        return 0;
    }
    exists = stat(path, &st) == 0;
    if (!exists && errno != ENOENT)
        return -1; /* a symlink loop, a directory not searchable: fopen would fail too */
    if (exists && !S_ISREG(st.st_mode)) {
        o->f = fopen(path, "wb");
        return o->f ? 0 : -1;
    }
    /* a dangling symlink: its target is created and the link kept, as fopen would */
    real = exists ? realpath(path, NULL) : follow(path);
    if (!real)   /* a link not followed: the temporary would have replaced the link itself */
        return -1;
    target = real;
    slash = strrchr(target, '/');
    dir_len = slash ? (size_t)(slash - target) + 1u : 0u;
    cap = strlen(target) + 48u;
    o->target = malloc(strlen(target) + 1u);
    o->tmp = malloc(cap);
    if (!o->target || !o->tmp) {
        free(real);
        forget(o);
        errno = ENOMEM;
        return -1;
    }
    strcpy(o->target, target);
    for (k = 0; k < 100 && fd < 0; k++) {
        snprintf(o->tmp, cap, "%.*s.%s.%ld.%d.tmp", (int)dir_len, target, target + dir_len,
                 (long)getpid(), k);
        fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
        if (fd < 0 && errno != EEXIST)
            break;
    }
    /* the file replaced keeps its rwx bits (set-id bits dropped, as a write would clear
     * them); a file system without modes refuses, and the bytes go all the same */
    if (fd >= 0 && exists)
        (void)fchmod(fd, st.st_mode & 0777);
    free(real);
    if (fd < 0) {
        e = errno;
        forget(o);
        errno = e;
        return -1;
    }
    o->f = fdopen(fd, "wb");
    if (!o->f) {
        e = errno;
        close(fd);
        remove(o->tmp);
        forget(o);
        errno = e;
        return -1;
    }
    return 0;
}

int sim_out_commit(sim_out_t *o)
{
    int e = 0;
    /* an error part way stays set in the stream even when the final flush succeeds */
    if (fflush(o->f) != 0 || ferror(o->f))
        e = errno ? errno : EIO;
    if (!e && o->tmp && fsync(fileno(o->f)) != 0)
        e = errno;
    if (o->f != stdout && fclose(o->f) != 0 && !e)   /* stdout: flushed, left open */
        e = errno ? errno : EIO;
    if (!e && o->tmp && rename(o->tmp, o->target) != 0)
        e = errno;
    if (e && o->tmp)
        remove(o->tmp);
    forget(o);
    if (e) {
        errno = e;
        return -1;
    }
    return 0;
}

void sim_out_discard(sim_out_t *o)
{
    if (o->f && o->f != stdout)
        fclose(o->f);
    if (o->tmp)
        remove(o->tmp);
    forget(o);
}
