/* The driver side of the hal_bus contract: busy flag, waiting and the flush-done notice. */
#include "fixel/hal_bus.h"

#include <stddef.h>

void hal_bus_init(hal_bus_t *bus, const hal_bus_ops_t *ops, void *ctx)
{
    bus->ops = ops;
    bus->ctx = ctx;
    bus->busy = 0;
    bus->notify = 0;
    bus->on_done = NULL;
    bus->on_done_user = NULL;
}

void hal_bus_set_done(hal_bus_t *bus, void (*on_done)(void *user), void *user)
{
    bus->on_done = on_done;
    bus->on_done_user = user;
}

void hal_bus_ready(hal_bus_t *bus)
{
    bus->busy = 0;
    if (bus->notify) {
        bus->notify = 0;
        if (bus->on_done)
            bus->on_done(bus->on_done_user);
    }
}

int hal_bus_wait(hal_bus_t *bus)
{
    while (bus->busy) {
        if (bus->ops->idle && bus->ops->idle(bus->ctx)) {
            /* The bus gave up and stopped the transfer, so no hal_bus_ready will come for
             * it: complete it here (busy cleared, on_done if it ended a flush). */
            hal_bus_ready(bus);
            return HAL_BUS_ETIMEDOUT;
        }
    }
    return HAL_BUS_OK;
}

int hal_bus_cmd(hal_bus_t *bus, const uint8_t *bytes, uint32_t n)
{
    int rc = hal_bus_wait(bus);
    return rc != HAL_BUS_OK ? rc : bus->ops->cmd(bus->ctx, bytes, n);
}

int hal_bus_data(hal_bus_t *bus, const uint8_t *bytes, uint32_t n, int last)
{
    int rc = hal_bus_wait(bus);
    if (rc != HAL_BUS_OK || n == 0) {
        /* Nothing to send, or the previous transfer timed out and this one is not started:
         * a flush that ends here completes now. */
        if (last && bus->on_done)
            bus->on_done(bus->on_done_user);
        return rc;
    }
    bus->notify = (uint8_t)(last != 0);
    bus->busy = 1;
    rc = bus->ops->data(bus->ctx, bytes, n);
    if (rc != HAL_BUS_OK) {
        /* The transfer never started: nothing will complete it, so complete it here. */
        hal_bus_ready(bus);
    }
    return rc;
}

void hal_bus_delay_ms(hal_bus_t *bus, uint32_t ms)
{
    if (bus->ops->delay_ms)
        bus->ops->delay_ms(bus->ctx, ms);
}

int hal_bus_data_rows(hal_bus_t *bus, const uint8_t *rows, uint32_t row_bytes, uint32_t h,
                      uint32_t stride)
{
    uint32_t r;
    int rc;
    if (stride == row_bytes || h == 1)
        return hal_bus_data(bus, rows, row_bytes * h, 1);
    for (r = 0; r < h; r++)
        if ((rc = hal_bus_data(bus, rows + r * stride, row_bytes, r + 1 == h)) != HAL_BUS_OK) {
            /* The rows after it are not sent: complete the flush now (a failed last row
             * was completed by hal_bus_data). */
            if (r + 1 < h)
                (void)hal_bus_data(bus, NULL, 0, 1);
            return rc;
        }
    return HAL_BUS_OK;
}
