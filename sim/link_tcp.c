/* The simulator's TCP link: listens on host:port and serves one host at a time. */
#define _POSIX_C_SOURCE 200809L
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "sim_link.h"

/* Closes the listening socket (an open that fails leaves nothing open); the caller exits with
 * status 3. */
static int tcp_fail(sim_link_t *l)
{
    close(l->listen_fd);
    l->listen_fd = -1;
    return -1;
}

int sim_link_open_tcp(sim_link_t *l, const char *host, int port)
{
    struct sockaddr_in a;
    int one = 1;
    l->fd = l->waiting_fd = -1;
    l->listen_fd = socket(AF_INET, SOCK_STREAM, 0);
    if (l->listen_fd < 0)
        return -1;
    setsockopt(l->listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    if (inet_pton(AF_INET, host, &a.sin_addr) != 1) {
        fprintf(stderr, "fixel-sim: bad address %s\n", host);
        return tcp_fail(l);
    }
    if (bind(l->listen_fd, (struct sockaddr *)&a, sizeof a) != 0 || listen(l->listen_fd, 1) != 0) {
        perror("fixel-sim: tcp");
        return tcp_fail(l);
    }
    return 0;
}

/* Called by the UART model on each accepted connection. */
void sim_link_tcp_setup(int fd);
void sim_link_tcp_setup(int fd)
{
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
}
