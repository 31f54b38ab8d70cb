/* Receive ring buffer between a UART interrupt and the device loop (one producer, one
 * consumer, no locks: each index is written by one side only). When the ring is full the
 * interrupt leaves bytes in the UART's FIFO and masks itself, so the sender is held back
 * instead of bytes being dropped; board_ring_read() unmasks it once there is room. */
#ifndef BOARD_UART_RING_H
#define BOARD_UART_RING_H

#include <stddef.h>
#include <stdint.h>

#define BOARD_RING_BYTES 1024u   /* a power of two */

typedef struct board_ring {
    uint8_t buf[BOARD_RING_BYTES];
    volatile uint32_t head;      /* written by the interrupt */
    volatile uint32_t tail;      /* written by the loop */
    volatile uint32_t lost;      /* bytes the UART reported lost (overrun) */
} board_ring_t;

/* The indices are volatile, the bytes are not: without a barrier the compiler may move a
 * byte's store after the head that publishes it, or a byte's load after the tail that gives
 * its slot back. One core, so no DMB: the interrupt sees the program order. */
#define BOARD_RING_BARRIER() __asm__ volatile("" ::: "memory")

static inline int board_ring_full(const board_ring_t *r)
{
    return r->head - r->tail >= BOARD_RING_BYTES;
}

static inline void board_ring_put(board_ring_t *r, uint8_t b)
{
    r->buf[r->head & (BOARD_RING_BYTES - 1u)] = b;
    BOARD_RING_BARRIER();
    r->head = r->head + 1u;
}

static inline size_t board_ring_read(board_ring_t *r, uint8_t *out, size_t n)
{
    size_t k = 0;
    uint32_t tail = r->tail;
    while (k < n && tail != r->head) {
        out[k++] = r->buf[tail & (BOARD_RING_BYTES - 1u)];
        tail++;
    }
    BOARD_RING_BARRIER();
    r->tail = tail;
    return k;
}

#endif
