/* hal_link: the contract between the device loop and the byte link to the host (a UART, USB
 * CDC, a pty or TCP socket in the simulator, a memory buffer in tests).
 *
 * Bytes in, bytes out, nothing else: framing, checksums and flow control are the protocol's
 * (firmware/proto). The link reports how many bytes its receive path can hold, because the
 * protocol's credit window is exactly that many bytes: a host that keeps no more than
 * rx_capacity unacknowledged bytes in flight never overruns the device.
 */
#ifndef FIXEL_HAL_LINK_H
#define FIXEL_HAL_LINK_H

#include <stddef.h>
#include <stdint.h>

typedef struct hal_link {
    void *ctx;
    /* Copy up to n received bytes into buf and return how many (0 when none). Never blocks. */
    size_t (*read)(void *ctx, uint8_t *buf, size_t n);
    /* Send n bytes; may block until all are queued (a UART waits for its FIFO). Returns n, or
     * less when the link is broken (the host is gone): the rest is dropped. */
    size_t (*write)(void *ctx, const uint8_t *buf, size_t n);
    /* Bytes lost so far by the receive path (overrun); NULL when it cannot tell. */
    uint32_t (*lost)(void *ctx);
    /* Bytes the receive path buffers between two read() calls of the device loop: the ring
     * buffer an ISR fills, plus the hardware FIFO. */
    uint32_t rx_capacity;
} hal_link_t;

#endif
