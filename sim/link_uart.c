/* The UART model over a pty or socket fd (see sim_link.h). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "sim_link.h"

void sim_link_tcp_setup(int fd);

double sim_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void sleep_us(uint32_t us)
{
    struct timespec ts;
    ts.tv_sec = us / 1000000u;
    ts.tv_nsec = (long)(us % 1000000u) * 1000L;
    nanosleep(&ts, NULL);
}

/* TCP: the device has one UART, so one host at a time. A host that connects while another is
 * served waits in waiting_fd: the other may be leaving (its close not read yet), and then the
 * new one is served with its HELLO. If the other stays, the new one is closed after
 * SIM_LINK_BUSY_S: its host tool sees the connection reset at once instead of a HELLO that goes
 * unanswered for its whole timeout. */
static void accept_host(sim_link_t *l)
{
    struct pollfd p;
    if (l->listen_fd < 0)
        return;
    if (l->fd < 0 && l->waiting_fd >= 0) {
        l->fd = l->waiting_fd;
        l->waiting_fd = -1;
        l->hup = 0;
        return;
    }
    if (l->waiting_fd >= 0 && sim_now() - l->waiting_t >= SIM_LINK_BUSY_S) {
        close(l->waiting_fd);
        l->waiting_fd = -1;
    }
    p.fd = l->listen_fd;
    p.events = POLLIN;
    if (poll(&p, 1, 0) <= 0)
        return;
    if (l->fd < 0) {
        l->fd = accept(l->listen_fd, NULL, NULL);
        if (l->fd >= 0)
            sim_link_tcp_setup(l->fd);
        l->hup = 0;
    } else if (l->waiting_fd < 0) {
        l->waiting_fd = accept(l->listen_fd, NULL, NULL);
        if (l->waiting_fd >= 0)
            sim_link_tcp_setup(l->waiting_fd);
        l->waiting_t = sim_now();
    } else {
        int fd = accept(l->listen_fd, NULL, NULL);   /* a third: the second already waits */
        if (fd >= 0)
            close(fd);
    }
}

static void host_gone(sim_link_t *l)
{
    if (l->listen_fd >= 0 && l->fd >= 0) {
        close(l->fd);
        l->fd = -1;
    }
    l->hup = 1;
}

/* A write to the recording failed (a full disk, an I/O error): nothing more is written and
 * the error is kept for the caller, which stops, since the file no longer holds what arrived. */
static void record_failed(sim_link_t *l)
{
    l->record_err = errno ? errno : EIO;
    l->record = NULL;
}

/* Bytes of buf[0..n) arrive at the UART: faults, recording, the ring or an overrun. */
static void arrive(sim_link_t *l, const uint8_t *buf, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        uint8_t b = buf[i];
        l->rx_total++;
        if (l->flip_every && l->rx_total % l->flip_every == 0)
            b ^= (uint8_t)(1u << (l->rx_total / l->flip_every % 8u));
        if (l->record)
            fputc(b, l->record);
        if (l->count == l->cap) {
            l->lost++;
            continue;
        }
        l->ring[(l->head + l->count) % l->cap] = b;
        l->count++;
    }
}

/* The wire delivers at most rate bytes/s, whatever the device is doing meanwhile (a UART
 * receives while the CPU is busy): the allowance grows with time while bytes are waiting, and
 * is reset when the wire runs dry (an idle wire saves nothing up). */
uint32_t sim_link_pump(sim_link_t *l)
{
    uint8_t buf[4096];
    uint32_t moved = 0;
    double now = sim_now();
    accept_host(l);
    if (l->fd < 0)
        return 0;
    if (l->rate)
        l->budget += (now - l->last_t) * (double)l->rate;
    l->last_t = now;
    while (moved < (1u << 16)) {
        size_t want = sizeof buf;
        ssize_t n;
        if (l->rate) {
            if (l->budget < 1.0)
                break;
            if ((double)want > l->budget)
                want = (size_t)l->budget;
        }
        n = read(l->fd, buf, want);
        if (n == 0 && l->listen_fd >= 0) {
            host_gone(l);
            break;
        }
        if (n <= 0) {
            if (n < 0 && errno == EIO)
                l->hup = 1; /* pty: no host has the slave open */
            l->budget = 0;
            break;
        }
        arrive(l, buf, (size_t)n);
        moved += (uint32_t)n;
        if (l->rate)
            l->budget -= (double)n;
        if ((size_t)n < want) {
            l->budget = 0;
            break;
        }
    }
    if (l->record && moved && (fflush(l->record) != 0 || ferror(l->record)))
        record_failed(l);
    return moved;
}

void sim_link_wait(sim_link_t *l, int ms)
{
    struct pollfd p[2];
    int n = 0;
    if (l->fd >= 0) {
        p[n].fd = l->fd;
        p[n].events = POLLIN;
        n++;
    }
    if (l->listen_fd >= 0 && l->fd < 0) {
        p[n].fd = l->listen_fd;
        p[n].events = POLLIN;
        n++;
    }
    if (l->rate && l->fd >= 0) {
        /* throttled: come back when the wire has delivered more */
        if (ms > 1)
            ms = 1;
    }
    if (n == 0 || (l->hup && l->listen_fd < 0)) {
        /* a pty whose host has gone: poll() would report POLLHUP at once, so just sleep */
        sleep_us((uint32_t)ms * 1000u);
        l->hup = 0;
        return;
    }
    poll(p, (nfds_t)n, ms);
}

static size_t link_read(void *ctx, uint8_t *buf, size_t n)
{
    sim_link_t *l = (sim_link_t *)ctx;
    size_t got = 0;
    int frame_end = 0;
    if (l->count == 0)
        sim_link_pump(l);
    while (got < n && l->count && !(l->frames_capped && l->frames_left == 0)) {
        uint8_t b = l->ring[l->head];
        l->head = (l->head + 1u) % l->cap;
        l->count--;
        buf[got++] = b;
        if (b != 0) {
            l->in_frame = 1;
        } else if (l->in_frame) {
            l->in_frame = 0;
            if (l->frames_capped)
                l->frames_left--;
        }
        if (b == 0 && l->delay_us) {
            frame_end = 1;
            break; /* a slow device: one frame at a time, then the delay */
        }
    }
    if (frame_end)
        sleep_us(l->delay_us);
    return got;
}

/* Throttled transmit: books the next `chunk` bytes on the wire after what is already on it,
 * and waits (receiving meanwhile) until their last byte would have arrived at the host; only
 * then are they handed over. A wire that was idle saves nothing up. */
static void tx_wait(sim_link_t *l, size_t chunk)
{
    double now = sim_now();
    if (l->tx_t < now)
        l->tx_t = now;
    l->tx_t += (double)chunk / (double)l->rate;
    while (now < l->tx_t) {
        double left = l->tx_t - now;
        sleep_us(left > 0.001 ? 1000u : (uint32_t)(left * 1e6) + 1u);
        sim_link_pump(l);
        now = sim_now();
    }
}

static size_t link_write(void *ctx, const uint8_t *buf, size_t n)
{
    sim_link_t *l = (sim_link_t *)ctx;
    size_t done = 0, booked = 0;
    int stalls = 0;
    /* rate set: bytes go out in slices of about 1 ms of wire time */
    size_t slice = l->rate ? (l->rate / 1000u ? l->rate / 1000u : 1u) : n;
    l->tx_frames++;
    if (l->fd < 0)
        return 0;
    if (l->drop_every && l->tx_frames % l->drop_every == 0) {
        if (l->rate)
            tx_wait(l, n); /* lost on the wire, after taking its time there */
        return n;
    }
    while (done < n) {
        size_t want = n - done;
        ssize_t w;
        if (l->rate) {
            if (booked == done) {
                booked = done + (want < slice ? want : slice);
                tx_wait(l, booked - done);
            }
            want = booked - done;
        }
        w = write(l->fd, buf + done, want);
        if (w > 0) {
            done += (size_t)w;
            continue;
        }
        if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
            struct pollfd p;
            p.fd = l->fd;
            p.events = POLLOUT;
            /* the host is not reading: give it a while, then drop like an unread UART */
            if (poll(&p, 1, 100) <= 0 && ++stalls >= 2)
                break;
            /* keep receiving meanwhile so the host is never blocked on us */
            sim_link_pump(l);
            continue;
        }
        if (l->listen_fd >= 0)
            host_gone(l);
        break;
    }
    return done;
}

static uint32_t link_lost(void *ctx)
{
    return ((sim_link_t *)ctx)->lost;
}

int sim_link_init(sim_link_t *l, uint32_t rx_capacity, hal_link_t *hal)
{
    if (rx_capacity == 0)
        return -1;
    l->ring = (uint8_t *)malloc(rx_capacity);
    if (!l->ring)
        return -1;
    l->cap = rx_capacity;
    l->head = l->count = 0;
    l->lost = 0;
    l->budget = 0;
    l->last_t = sim_now();
    hal->ctx = l;
    hal->read = link_read;
    hal->write = link_write;
    hal->lost = link_lost;
    hal->rx_capacity = rx_capacity;
    return 0;
}

void sim_link_close(sim_link_t *l)
{
    if (l->fd >= 0)
        close(l->fd);
    if (l->listen_fd >= 0 && l->waiting_fd >= 0)
        close(l->waiting_fd);
    if (l->listen_fd >= 0)
        close(l->listen_fd);
    l->fd = l->listen_fd = -1;
    free(l->ring);
    l->ring = NULL;
    l->record = NULL; /* the caller's stream: it closes it */
}
