/* The send side of a board's UART link, bounded. The link is the only way to the host, so a
 * UART that stops taking bytes (its clock gated off, TX disabled, a CTS line held, an
 * emulator's back-pressure from a host that does not read) must not hang the device loop:
 * it keeps rendering, and answers again once the UART takes bytes.
 *
 * A working UART without flow control frees a place within one character time of the last
 * write. Each wait for a place is bounded by the time of the board's longest frame
 * (PROTO_WIRE_BYTES of its max_payload) at its baud rate, counted in polls of at least one
 * core cycle each, so a line held for less than a whole frame is waited for. When a wait
 * gives up, the rest of the frame is dropped (hal_link.h: write returns less than n),
 * board_uart_tx.dropped counts it and the link is stalled: the frames after it wait only
 * BOARD_UART_STALL_CHARS character times for their first byte, so a dead UART costs one long
 * bound, then a short one a frame. The first byte that goes out ends the stall. The host
 * resynchronises on the next frame delimiter and asks again for what it missed (PROTOCOL.md,
 * Timeouts). */
#ifndef BOARD_UART_TX_H
#define BOARD_UART_TX_H

#include <stddef.h>
#include <stdint.h>

#include "fixel/proto.h"

typedef struct board_uart_tx {
    volatile uint32_t dropped;   /* frames cut short or dropped because the UART was stuck */
    volatile uint32_t stalled;   /* the last frame was: the next one waits the short bound */
} board_uart_tx_t;

/* Each board's send state, for a debugger (there is no protocol field for it). */
extern board_uart_tx_t board_uart_tx;

/* Polls that last at least `chars` character times (8N1: 10 bits) at `baud`, one poll taking
 * at least one cycle of a `cpu_hz` core. */
#define BOARD_UART_SPIN(cpu_hz, baud, chars) ((uint32_t)(chars) * 10u * ((cpu_hz) / (baud)))
#define BOARD_UART_FRAME_SPIN(cpu_hz, baud, max_payload) \
    BOARD_UART_SPIN(cpu_hz, baud, PROTO_WIRE_BYTES(max_payload))
#define BOARD_UART_STALL_CHARS 4u

/* Writes buf[0..n) to *data, each byte once (*status & mask) == ready, waiting at most
 * frame_spin polls for a place (stall_spin for the first byte of a stalled link). Returns
 * how many bytes went out. */
static inline size_t board_uart_send(board_uart_tx_t *tx, const volatile uint32_t *status,
                                     uint32_t mask, uint32_t ready, volatile uint32_t *data,
                                     const uint8_t *buf, size_t n, uint32_t frame_spin,
                                     uint32_t stall_spin)
{
    uint32_t bound = tx->stalled ? stall_spin : frame_spin;
    for (size_t i = 0; i < n; i++) {
        for (uint32_t spin = bound; (*status & mask) != ready; ) {
            if (--spin == 0) {
                tx->stalled = 1u;
                tx->dropped++;
                return i;
            }
        }
        *data = buf[i];
        bound = frame_spin;
    }
    tx->stalled = 0u;
    return n;
}

#endif
