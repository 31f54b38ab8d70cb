/* hal_bus over I2C with control bytes (see fixel/drivers/i2c_bus.h). */
#include "fixel/drivers/i2c_bus.h"

#include <stddef.h>

static int i2c_cmd(void *ctx, const uint8_t *b, uint32_t n)
{
    i2c_bus_t *i = (i2c_bus_t *)ctx;
    return i->write(i->ctx, i->addr7, I2C_BUS_CONTROL_CMD, b, n) == 0 ? HAL_BUS_OK : HAL_BUS_EIO;
}

static int i2c_data(void *ctx, const uint8_t *b, uint32_t n)
{
    i2c_bus_t *i = (i2c_bus_t *)ctx;
    int rc = i->write(i->ctx, i->addr7, I2C_BUS_CONTROL_DATA, b, n) == 0 ? HAL_BUS_OK : HAL_BUS_EIO;
    if (rc == HAL_BUS_OK)
        hal_bus_ready(&i->bus);
    return rc;
}

static void i2c_delay(void *ctx, uint32_t ms)
{
    i2c_bus_t *i = (i2c_bus_t *)ctx;
    if (i->delay_ms)
        i->delay_ms(i->ctx, ms);
}

static const hal_bus_ops_t i2c_ops = {i2c_cmd, i2c_data, i2c_delay, NULL};

void i2c_bus_init(i2c_bus_t *i2c, i2c_bus_write_fn write, void *ctx, uint8_t addr7)
{
    i2c->write = write;
    i2c->ctx = ctx;
    i2c->addr7 = addr7;
    i2c->delay_ms = NULL;
    hal_bus_init(&i2c->bus, &i2c_ops, i2c);
}
