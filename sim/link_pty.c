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

int sim_link_open_pty(sim_link_t *l, char *path, size_t path_cap)
{
    struct termios t;
    const char *name;
    int slave;
    l->listen_fd = -1;
    l->fd = posix_openpt(O_RDWR | O_NOCTTY);
    if (l->fd < 0 || grantpt(l->fd) != 0 || unlockpt(l->fd) != 0 || !(name = ptsname(l->fd))) {
        perror("fixel-sim: pty");
        return -1;
    }
    if (strlen(name) + 1 > path_cap)
        return -1;
    strcpy(path, name);
    /* Raw mode on the line (no echo, no CR/LF mapping, 8 bits): what tty.setraw does. The
     * simulator keeps one slave descriptor open, so the pty survives a host that closes and
     * reopens it (a disconnect, then a resume). */
    slave = open(path, O_RDWR | O_NOCTTY);
    if (slave < 0 || tcgetattr(slave, &t) != 0) {
        perror("fixel-sim: pty slave");
        return -1;
    }
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    fcntl(l->fd, F_SETFL, fcntl(l->fd, F_GETFL) | O_NONBLOCK);
    /* the extra slave descriptor is deliberately kept for the life of the process */
    return 0;
}
