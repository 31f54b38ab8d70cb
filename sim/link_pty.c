/* The simulator's pty link: a raw pty whose slave the host opens like a serial port. */
#define _XOPEN_SOURCE 700
#define _DEFAULT_SOURCE
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "sim_link.h"

/* Closes what the open got so far; the caller exits with status 3. */
static int pty_fail(sim_link_t *l, int slave, const char *what)
{
    if (what)
        perror(what);
    if (slave >= 0)
        close(slave);
    if (l->fd >= 0)
        close(l->fd);
    l->fd = -1;
    return -1;
}

int sim_link_open_pty(sim_link_t *l, char *path, size_t path_cap)
{
    struct termios t;
    const char *name;
    int slave, fl;
    l->listen_fd = -1;
    l->fd = posix_openpt(O_RDWR | O_NOCTTY);
    if (l->fd < 0 || grantpt(l->fd) != 0 || unlockpt(l->fd) != 0 || !(name = ptsname(l->fd)))
        return pty_fail(l, -1, "fixel-sim: pty");
    if (strlen(name) + 1 > path_cap) {
        fprintf(stderr, "fixel-sim: pty: the name %s is too long\n", name);
        return pty_fail(l, -1, NULL);
    }
    strcpy(path, name);
    /* Raw mode on the line (no echo, no CR/LF mapping, 8 bits): what tty.setraw does. The
     * simulator keeps one slave descriptor open, so the pty survives a host that closes and
     * reopens it (a disconnect, then a resume). A line left cooked would change the bytes, so
     * a failure to set it ends the open. */
    slave = open(path, O_RDWR | O_NOCTTY);
    if (slave < 0 || tcgetattr(slave, &t) != 0)
        return pty_fail(l, slave, "fixel-sim: pty slave");
    cfmakeraw(&t);
    if (tcsetattr(slave, TCSANOW, &t) != 0)
        return pty_fail(l, slave, "fixel-sim: pty raw mode");
    fl = fcntl(l->fd, F_GETFL);
    if (fl < 0 || fcntl(l->fd, F_SETFL, fl | O_NONBLOCK) != 0)
        return pty_fail(l, slave, "fixel-sim: pty non-blocking");
    /* the extra slave descriptor is deliberately kept for the life of the process */
    return 0;
}
