/* The simulator's link hal: a pty or a TCP socket, with the behaviour of a real UART modelled
 * on top (a pty moves bytes as fast as the host writes them and buffers ~14 KB on its own):
 *   - a receive ring of rx_capacity bytes, and bytes that find it full are lost (overrun);
 *   - a byte rate (bytes/s, 0 = unthrottled) at which the wire delivers into the ring, and
 *     at which it carries what the device sends (a write returns once its last byte would
 *     have left the UART, as a blocking UART driver does; reception goes on meanwhile);
 *   - fault switches: flip one bit of every Nth byte received, drop every Nth frame sent,
 *     a processing delay per received frame (a slow device).
 * Everything received can also be recorded to a file (the scene stream `play` renders). */
#ifndef SIM_LINK_H
#define SIM_LINK_H

#include <stdint.h>
#include <stdio.h>

#include "fixel/hal_link.h"

typedef struct sim_link {
    int fd;                 /* pty master or connected socket; -1 when no host */
    int listen_fd;          /* TCP: listening socket, else -1 */
    int waiting_fd;         /* TCP: a second host, held while the first may be leaving, else -1 */
    double waiting_t;       /* when it came */
    uint8_t *ring;
    uint32_t cap, head, count;
    uint32_t lost;
    uint32_t rate;          /* bytes/s, 0 = unthrottled */
    double budget;          /* bytes the wire may still deliver now */
    double last_t;
    double tx_t;            /* when the transmit wire is free again (rate set) */
    uint32_t flip_every, drop_every, delay_us;
    uint32_t rx_total, tx_frames;
    /* While frames_capped, read hands over at most frames_left more frames (bytes ended by a
     * 0x00), then nothing until the cap is set again: serve's --reset-after N resets after
     * exactly N frames, not after whatever else came in while the device read on. */
    int frames_capped;
    uint32_t frames_left;
    int in_frame;           /* a byte other than 0x00 handed over since the last 0x00 */
    FILE *record;           /* the caller's: every byte received is written here, or NULL */
    int record_err;         /* errno of a failed write to record (then no longer used), or 0 */
    int hup;                /* the host went away */
} sim_link_t;

/* Opens a pty in raw mode (cfmakeraw); *path gets the slave's name. 0, or -1 after a message,
 * with nothing left open (fd -1). */
int sim_link_open_pty(sim_link_t *l, char *path, size_t path_cap);
/* Listens on host:port (one host at a time; a new one is accepted after the old leaves, and
 * one that comes while a host stays connected is closed after SIM_LINK_BUSY_S seconds).
 * 0, or -1 after a message (a bad address, a port in use), with nothing left open (listen_fd
 * and fd -1). */
#define SIM_LINK_BUSY_S 0.3
int sim_link_open_tcp(sim_link_t *l, const char *host, int port);
/* Sets up the ring and the hal. rx_capacity > 0. */
int sim_link_init(sim_link_t *l, uint32_t rx_capacity, hal_link_t *hal);
/* Moves what the wire delivers by now from the fd into the ring (at most rate allows).
 * Returns the bytes moved. */
uint32_t sim_link_pump(sim_link_t *l);
/* Waits up to ms milliseconds for input (or for the rate to allow more). */
void sim_link_wait(sim_link_t *l, int ms);
void sim_link_close(sim_link_t *l);
double sim_now(void);

#endif
