/* sim/link_tcp.c's error paths: an open that fails leaves no socket open and the link's
 * descriptors at -1, so the caller's sim_link_close has nothing left to close (a port in use
 * and a bad address left the listening socket open). */
#define _POSIX_C_SOURCE 200809L
#include "fxt.h"

#include <errno.h>
#include <fcntl.h>

#include "../../sim/link_tcp.c"

/* The descriptor the next open would get: the lowest one free */
static int next_fd(void)
{
    int fd = dup(0);
    if (fd >= 0)
        close(fd);
    return fd;
}

static int is_open(int fd) { return fcntl(fd, F_GETFD) != -1 || errno != EBADF; }

/* A socket listening on 127.0.0.1 at a port the kernel picks; its port in *port */
static int listen_any(int *port)
{
    struct sockaddr_in a;
    socklen_t len = sizeof a;
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || bind(fd, (struct sockaddr *)&a, sizeof a) != 0 || listen(fd, 1) != 0 ||
        getsockname(fd, (struct sockaddr *)&a, &len) != 0) {
        if (fd >= 0)
            close(fd);
        return -1;
    }
    *port = ntohs(a.sin_port);
    return fd;
}

static void test_port_in_use_closes_socket(void)
{
    sim_link_t l;
    int port = 0, busy = listen_any(&port), probe;
    if (busy < 0)
        FXT_SKIP("no loopback TCP here");
    probe = next_fd();
    memset(&l, 0, sizeof l);
    FXT_CHECK_EQ_I(sim_link_open_tcp(&l, "127.0.0.1", port), -1);
    FXT_CHECK_EQ_I(l.listen_fd, -1);
    FXT_CHECK_EQ_I(l.fd, -1);
    FXT_CHECK_MSG(!is_open(probe), "descriptor %d left open", probe);
    FXT_CHECK_EQ_I(next_fd(), probe);
    close(busy);
}

static void test_bad_address_closes_socket(void)
{
    sim_link_t l;
    int probe = next_fd();
    memset(&l, 0, sizeof l);
    FXT_CHECK_EQ_I(sim_link_open_tcp(&l, "256.1.1.1", 5555), -1);
    FXT_CHECK_EQ_I(l.listen_fd, -1);
    FXT_CHECK_MSG(!is_open(probe), "descriptor %d left open", probe);
    FXT_CHECK_EQ_I(next_fd(), probe);
}

/* ... and one that succeeds listens on the descriptor it keeps */
static void test_open_listens(void)
{
    sim_link_t l;
    int port = 0, busy = listen_any(&port);
    if (busy < 0)
        FXT_SKIP("no loopback TCP here");
    close(busy);   /* a port that was just free */
    memset(&l, 0, sizeof l);
    FXT_CHECK_EQ_I(sim_link_open_tcp(&l, "127.0.0.1", port), 0);
    FXT_CHECK(l.listen_fd >= 0 && is_open(l.listen_fd));
    if (l.listen_fd >= 0)
        close(l.listen_fd);
}

int main(void)
{
    FXT_RUN(test_port_in_use_closes_socket);
    FXT_RUN(test_bad_address_closes_socket);
    FXT_RUN(test_open_listens);
    return fxt_done("sim_link");
}
