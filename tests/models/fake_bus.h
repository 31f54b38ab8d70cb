/* A hal_bus for tests: forwards command and data bytes to a controller model and counts
 * them. In async mode a data transfer completes only when the driver waits (the bus's idle
 * hook), and its bytes reach the model only then, the way a DMA engine reads the buffer
 * later: a driver that reuses a buffer too early shows up as a wrong panel image.
 * A stuck bus (stuck != 0) never completes a data transfer, like a DMA whose completion
 * interrupt does not come; its idle hook gives up after give_up_after calls (0: never).
 * stuck_from (from 1, 0: off) sets stuck when that data transfer starts. */
#ifndef FAKE_BUS_H
#define FAKE_BUS_H

#include <stdint.h>
#include <stddef.h>
#include <string.h>

#include "fixel/hal_bus.h"

typedef struct fake_bus {
    hal_bus_t bus;
    void *model;
    void (*on_cmd)(void *model, uint8_t b);
    void (*on_data)(void *model, uint8_t b);
    void (*on_delay)(void *model, uint32_t ms);
    int async;
    const uint8_t *pending;
    uint32_t pending_n;
    uint32_t cmd_bytes, data_bytes, data_calls, delays_ms, done_calls;
    uint32_t calls, fail_at;   /* cmd and data calls; the one numbered fail_at (from 1) fails */
    int stuck;
    uint32_t stuck_from, give_up_after, idle_calls, gave_up;
} fake_bus_t;

/* The call numbered fail_at fails (nothing reaches the model), as a bus error would. */
static int fake_bus_fails(fake_bus_t *f)
{
    return ++f->calls == f->fail_at;
}

static int fake_bus_cmd(void *ctx, const uint8_t *b, uint32_t n)
{
    fake_bus_t *f = (fake_bus_t *)ctx;
    uint32_t i;
    if (fake_bus_fails(f))
        return HAL_BUS_EIO;
    for (i = 0; i < n; i++)
        f->on_cmd(f->model, b[i]);
    f->cmd_bytes += n;
    return HAL_BUS_OK;
}

static void fake_bus_complete(fake_bus_t *f)
{
    uint32_t i;
    const uint8_t *b = f->pending;
    uint32_t n = f->pending_n;
    f->pending = NULL;
    f->pending_n = 0;
    for (i = 0; i < n; i++)
        f->on_data(f->model, b[i]);
    f->data_bytes += n;
    hal_bus_ready(&f->bus);
}

static int fake_bus_data(void *ctx, const uint8_t *b, uint32_t n)
{
    fake_bus_t *f = (fake_bus_t *)ctx;
    if (fake_bus_fails(f))
        return HAL_BUS_EIO;
    if (++f->data_calls == f->stuck_from)
        f->stuck = 1;
    f->pending = b;
    f->pending_n = n;
    if (!f->async && !f->stuck)
        fake_bus_complete(f);
    return HAL_BUS_OK;
}

static int fake_bus_idle(void *ctx)
{
    fake_bus_t *f = (fake_bus_t *)ctx;
    if (f->stuck) {
        if (f->give_up_after == 0 || ++f->idle_calls < f->give_up_after)
            return 0;
        f->idle_calls = 0;     /* stop the transfer: its bytes never arrive */
        f->pending = NULL;
        f->pending_n = 0;
        f->gave_up++;
        return 1;
    }
    if (f->pending_n)
        fake_bus_complete(f);
    return 0;
}

static void fake_bus_delay(void *ctx, uint32_t ms)
{
    fake_bus_t *f = (fake_bus_t *)ctx;
    f->delays_ms += ms;
    if (f->on_delay)
        f->on_delay(f->model, ms);
}

static void fake_bus_count_done(void *user)
{
    ((fake_bus_t *)user)->done_calls++;
}

static const hal_bus_ops_t fake_bus_ops = {fake_bus_cmd, fake_bus_data, fake_bus_delay, fake_bus_idle};
static const hal_bus_ops_t fake_bus_ops_nodelay = {fake_bus_cmd, fake_bus_data, NULL, fake_bus_idle};

static void fake_bus_init(fake_bus_t *f, void *model, void (*on_cmd)(void *, uint8_t),
                          void (*on_data)(void *, uint8_t), void (*on_delay)(void *, uint32_t),
                          int async)
{
    memset(f, 0, sizeof *f);
    f->model = model;
    f->on_cmd = on_cmd;
    f->on_data = on_data;
    f->on_delay = on_delay;
    f->async = async;
    hal_bus_init(&f->bus, on_delay ? &fake_bus_ops : &fake_bus_ops_nodelay, f);
    hal_bus_set_done(&f->bus, fake_bus_count_done, f);
}

static void fake_bus_reset_counts(fake_bus_t *f)
{
    f->cmd_bytes = f->data_bytes = f->data_calls = f->delays_ms = f->done_calls = 0;
}

#endif
