/* hal_bus: the contract between a display driver and the wire to its controller (SPI with a
 * D/C# pin, I2C with control bytes, a parallel bus, a simulator's model).
 *
 * A driver speaks in two kinds of bytes: command bytes and data bytes. How the controller
 * tells them apart is the bus's business (the D/C# GPIO on 4-wire SPI, the 0x00/0x40 control
 * byte on I2C), so one driver serves every wiring.
 *
 * Data transfers may be asynchronous, LVGL style, so a bus can use DMA:
 *   - ops->data() starts sending and may return at once; the bytes must stay untouched until
 *     the bus calls hal_bus_ready() (from its DMA-complete interrupt, or before returning if it
 *     is synchronous). The bus takes one data transfer at a time.
 *   - ops->cmd() is short and blocking; a driver only calls it after hal_bus_wait().
 * Drivers call the wrappers below, never the ops directly: they keep the busy flag and the
 * completion notice ("flush ready") in one place.
 *
 * A completion that never comes (a DMA channel set up wrong, a bus error that stops the
 * engine, a panel unplugged from a bus with flow control) would leave hal_bus_wait spinning
 * for ever. The contract has no clock, so the bound is the bus's: its idle hook returns
 * non-zero to give up (after a deadline on its own clock, or a count of its calls). The bus
 * has then stopped the transfer and calls no hal_bus_ready for it; hal_bus_wait completes
 * it in its place (busy cleared, on_done once if it ended a flush) and returns
 * HAL_BUS_ETIMEDOUT, which the wrappers and drivers pass on like a bus error. With no idle
 * hook, or one that always returns 0, the wait has no bound.
 *
 * A bus implementation fills in hal_bus_ops_t and calls hal_bus_init(); see
 * firmware/hal/README.md for a template.
 */
#ifndef FIXEL_HAL_BUS_H
#define FIXEL_HAL_BUS_H

#include <stdint.h>

#define HAL_BUS_OK      0
#define HAL_BUS_EIO    (-2)
#define HAL_BUS_ETIMEDOUT (-3)  /* a transfer did not complete: the idle hook gave up */

typedef struct hal_bus_ops {
    /* Send n command bytes (D/C# low). Blocking. */
    int (*cmd)(void *ctx, const uint8_t *bytes, uint32_t n);
    /* Start sending n data bytes (D/C# high); call hal_bus_ready() when the buffer is free. */
    int (*data)(void *ctx, const uint8_t *bytes, uint32_t n);
    /* Sleep for ms milliseconds (reset and init sequences). NULL: no delay (simulators). */
    void (*delay_ms)(void *ctx, uint32_t ms);
    /* Called while a driver waits for a transfer to finish: service a polled DMA, or WFI.
     * Returns 0 to keep waiting; non-zero gives the transfer up, after the bus has stopped it
     * (no hal_bus_ready follows for it). NULL: busy-wait on the flag that the completion
     * interrupt clears, with no bound. */
    int (*idle)(void *ctx);
} hal_bus_ops_t;

typedef struct hal_bus {
    const hal_bus_ops_t *ops;
    void *ctx;
    volatile uint8_t busy;      /* a data transfer is in flight */
    volatile uint8_t notify;    /* call on_done when the transfer in flight completes */
    void (*on_done)(void *user);/* a flush has completed: its pixels may be reused */
    void *on_done_user;
} hal_bus_t;

/* Set up a bus object around an implementation. */
void hal_bus_init(hal_bus_t *bus, const hal_bus_ops_t *ops, void *ctx);

/* Who hears that a flush has completed (the renderer's flush-ready). NULL for nobody. */
void hal_bus_set_done(hal_bus_t *bus, void (*on_done)(void *user), void *user);

/* For bus implementations: the data transfer in flight has completed. Interrupt-safe. */
void hal_bus_ready(hal_bus_t *bus);

/* For drivers: wait until no data transfer is in flight. HAL_BUS_OK, or HAL_BUS_ETIMEDOUT
 * when the idle hook gave the transfer up (it is completed all the same: see above). */
int hal_bus_wait(hal_bus_t *bus);
/* Send command bytes (waits for data in flight first; a timed-out wait sends nothing). */
int hal_bus_cmd(hal_bus_t *bus, const uint8_t *bytes, uint32_t n);
/* Start a data transfer (waits for the previous one). last != 0: this transfer ends a flush,
 * so on_done is called when it completes. n == 0 with last completes the flush at once. A
 * timed-out wait for the previous transfer sends nothing and returns HAL_BUS_ETIMEDOUT; with
 * last it completes the flush at once too. */
int hal_bus_data(hal_bus_t *bus, const uint8_t *bytes, uint32_t n, int last);
/* The pixels of a flush, h rows of row_bytes each, stride bytes apart: one transfer when they
 * are contiguous (stride == row_bytes or h == 1), else one a row; the final one is last.
 * A failed row ends the flush: the rows after it are not sent and on_done fires once. */
int hal_bus_data_rows(hal_bus_t *bus, const uint8_t *rows, uint32_t row_bytes, uint32_t h,
                      uint32_t stride);
/* Sleep through the bus's delay hook (no-op when it has none). */
void hal_bus_delay_ms(hal_bus_t *bus, uint32_t ms);

#endif
