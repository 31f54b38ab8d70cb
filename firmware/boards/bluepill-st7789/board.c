/* Fixel on an STM32F103C8 "Blue Pill" with a 240x240 ST7789 IPS module: register level, no
 * vendor SDK. It cannot run under QEMU (no STM32F103 machine with this wiring), so it is
 * built and size-checked in CI; everything above this hal is the code that runs on the
 * emulated boards. Wiring and flashing: README.md.
 *   clock  HSE 8 MHz -> PLL x9 = 72 MHz, SysTick counts core cycles; without a working
 *          crystal HSI/2 -> PLL x16 = 64 MHz (board_clock_hsi)
 *   link   USART1 (PA9 TX, PA10 RX), 115200 8N1, RX interrupt into a ring buffer
 *   panel  SPI1 (PA5 SCK, PA7 MOSI) mode 3 at 36 MHz, D/C# PA3, RES PA2, CS PA4 */
#include <stddef.h>
#include <stdint.h>

#include "cortexm.h"
#include "board_app.h"
#include "board_cfg.h"
#include "fixel/app.h"
#include "fixel/drivers/st7789.h"
#include "fixel/hal_bus.h"
#include "uart_ring.h"
#include "uart_tx.h"

#define CPU_HZ 72000000u                   /* the most: HSE and PLL; the clock in use is board_cpu_hz */
#define HSE_PLL_HZ CPU_HZ
#define HSI_PLL_HZ 64000000u
#define HSI_HZ     8000000u
#define UART_BAUD  115200u

#define RCC_BASE   0x40021000u
#define RCC_CR     BOARD_REG32(RCC_BASE + 0x00u)
#define RCC_CFGR   BOARD_REG32(RCC_BASE + 0x04u)
#define RCC_APB2ENR BOARD_REG32(RCC_BASE + 0x18u)
#define FLASH_ACR  BOARD_REG32(0x40022000u)

#define GPIOA_BASE 0x40010800u
#define GPIOA_CRL  BOARD_REG32(GPIOA_BASE + 0x00u)
#define GPIOA_CRH  BOARD_REG32(GPIOA_BASE + 0x04u)
#define GPIOA_BSRR BOARD_REG32(GPIOA_BASE + 0x10u)

#define USART1_BASE 0x40013800u
#define USART1_SR  BOARD_REG32(USART1_BASE + 0x00u)
#define USART1_DR  BOARD_REG32(USART1_BASE + 0x04u)
#define USART1_BRR BOARD_REG32(USART1_BASE + 0x08u)
#define USART1_CR1 BOARD_REG32(USART1_BASE + 0x0Cu)
#define USART_SR_ORE  (1u << 3)
#define USART_SR_RXNE (1u << 5)
#define USART_SR_TXE  (1u << 7)
#define USART_CR1_RE   (1u << 2)
#define USART_CR1_TE   (1u << 3)
#define USART_CR1_RXNEIE (1u << 5)
#define USART_CR1_UE   (1u << 13)
#define USART1_IRQ 37u

#define SPI1_BASE 0x40013000u
#define SPI1_CR1  BOARD_REG32(SPI1_BASE + 0x00u)
#define SPI1_SR   BOARD_REG32(SPI1_BASE + 0x08u)
#define SPI1_DR   BOARD_REG32(SPI1_BASE + 0x0Cu)
#define SPI_SR_TXE  (1u << 1)
#define SPI_SR_BSY  (1u << 7)

#define PIN_RES 2u
#define PIN_DC  3u
#define PIN_CS  4u
#define PIN_SET(p) (GPIOA_BSRR = 1u << (p))
#define PIN_CLR(p) (GPIOA_BSRR = 1u << ((p) + 16u))

/* The USART1 interrupt is number 37: past the shared vector table's first eight, so this
 * board appends its own entries (section .isr_vector_ext follows .isr_vector). */
void USART1_IRQHandler(void);
void Default_Handler(void);
__attribute__((section(".isr_vector.ext"), used))
const board_vector_t bluepill_ext_vectors[USART1_IRQ + 1u - 8u] = {
    [USART1_IRQ - 8u] = USART1_IRQHandler,
};

/* ------------------------------------------------------------------ clock */
#define RCC_CR_HSEON  (1u << 16)
#define RCC_CR_HSERDY (1u << 17)
#define RCC_CR_PLLON  (1u << 24)
#define RCC_CR_PLLRDY (1u << 25)
#define RCC_CFGR_SW_MASK  0x3u
#define RCC_CFGR_SW_PLL   0x2u
#define RCC_CFGR_SWS_MASK 0xCu
#define RCC_CFGR_SWS_PLL  0x8u
#define RCC_CFGR_PLL_HSE_X9  ((7u << 18) | (1u << 16))   /* PLLMUL x9, PLLSRC HSE */
#define RCC_CFGR_PLL_HSI_X16 (14u << 18)                 /* PLLMUL x16, PLLSRC HSI/2 */
#define RCC_CFGR_PPRE1_DIV2  (4u << 8)                   /* APB1 at most 36 MHz */
#define FLASH_ACR_72MHZ 0x12u                             /* prefetch, two wait states */

/* The core clock in use, and whether the internal oscillator drives it: a board whose 8 MHz
 * crystal is missing or dead runs on HSI, through the PLL (64 MHz, the most HSI/2 gives) or,
 * should not even the PLL lock, on its 8 MHz. The UART baud rate, the delays and the device
 * loop's clock rate follow board_cpu_hz. Read them with a debugger: no protocol field
 * carries them. */
uint32_t board_cpu_hz = HSI_HZ;
uint8_t board_clock_hsi;

/* The waits below run on HSI (8 MHz, the reset clock), counted in polls of at least one
 * cycle. A crystal starts in about 2 ms (STM32F103x8 data sheet, tSU(HSE)): HSE_SPIN_MAX
 * waits at least 50 ms for it, and a board without one starts about 0.3 s late, on HSI. The
 * PLL locks within 200 us (tLOCK): PLL_SPIN_MAX is at least 1 ms. The switch to the PLL takes
 * a few cycles of each clock. */
#define HSE_SPIN_MAX (HSI_HZ / 20u)
#define PLL_SPIN_MAX (HSI_HZ / 1000u)
#define SW_SPIN_MAX 1024u

static int rcc_wait(const volatile uint32_t *reg, uint32_t mask, uint32_t want, uint32_t spin)
{
    while ((*reg & mask) != want)
        if (--spin == 0)
            return 0;
    return 1;
}

static void clock_init(void)
{
    RCC_CR |= RCC_CR_HSEON;
    int hse = rcc_wait(&RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY, HSE_SPIN_MAX);
    if (!hse)
        RCC_CR &= ~RCC_CR_HSEON;                /* no crystal: stay on HSI */
    FLASH_ACR = FLASH_ACR_72MHZ;                /* before the clock rises; right at any clock */
    RCC_CFGR = (hse ? RCC_CFGR_PLL_HSE_X9 : RCC_CFGR_PLL_HSI_X16) | RCC_CFGR_PPRE1_DIV2;
    RCC_CR |= RCC_CR_PLLON;
    if (rcc_wait(&RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY, PLL_SPIN_MAX)) {
        RCC_CFGR |= RCC_CFGR_SW_PLL;
        if (rcc_wait(&RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL, SW_SPIN_MAX))
            board_cpu_hz = hse ? HSE_PLL_HZ : HSI_PLL_HZ;
        else
            RCC_CFGR &= ~RCC_CFGR_SW_MASK;      /* back to HSI */
    }
    if (board_cpu_hz == HSI_HZ)
        RCC_CR &= ~(RCC_CR_PLLON | RCC_CR_HSEON);
    board_clock_hsi = board_cpu_hz != HSE_PLL_HZ;
    RCC_APB2ENR |= (1u << 2) | (1u << 12) | (1u << 14);   /* GPIOA, SPI1, USART1 */
}

static uint32_t clock_ticks(void *ctx)
{
    (void)ctx;
    return board_cycles();
}

/* ------------------------------------------------------------------ USART1 link */
static board_ring_t uart_rx;

void USART1_IRQHandler(void)
{
    uint32_t sr = USART1_SR;
    if (!(sr & USART_SR_RXNE)) {
        /* An overrun while the last good byte was being read leaves ORE set with nothing to
         * read (RM0008, USART overrun error). ORE raises this interrupt as long as it is set
         * and only SR then DR read clears it. */
        if (sr & USART_SR_ORE) {
            uart_rx.lost++;
            (void)USART1_DR;
        }
        return;
    }
    if (board_ring_full(&uart_rx)) {
        USART1_CR1 &= ~USART_CR1_RXNEIE;       /* leave the byte: the next read takes it */
        return;
    }
    if (sr & USART_SR_ORE)
        uart_rx.lost++;
    board_ring_put(&uart_rx, (uint8_t)USART1_DR);
}

static size_t link_read(void *ctx, uint8_t *buf, size_t n)
{
    (void)ctx;
    size_t k = board_ring_read(&uart_rx, buf, n);
    if (!board_ring_full(&uart_rx))
        USART1_CR1 |= USART_CR1_RXNEIE;
    return k;
}

/* A stuck USART1 drops the frame instead of hanging the loop (uart_tx.h). TXE comes within
 * one character time (6250 cycles at 115200 baud and 72 MHz) of the last write; a wait gives
 * up after a longest frame's time, PROTO_WIRE_BYTES(256) = 273 characters (about 24 ms, 1.7 M
 * polls), and a stalled link waits 4 characters for its first byte. On HSI the core is
 * slower and the same polls last longer. */
board_uart_tx_t board_uart_tx;
#define UART_FRAME_SPIN BOARD_UART_FRAME_SPIN(CPU_HZ, UART_BAUD, BOARD_MAX_PAYLOAD)
#define UART_STALL_SPIN BOARD_UART_SPIN(CPU_HZ, UART_BAUD, BOARD_UART_STALL_CHARS)

static size_t link_write(void *ctx, const uint8_t *buf, size_t n)
{
    (void)ctx;
    return board_uart_send(&board_uart_tx, &USART1_SR, USART_SR_TXE, USART_SR_TXE, &USART1_DR,
                           buf, n, UART_FRAME_SPIN, UART_STALL_SPIN);
}

static uint32_t link_lost(void *ctx)
{
    (void)ctx;
    return uart_rx.lost;
}

/* ------------------------------------------------------------------ SPI1 bus */
static hal_bus_t lcd_bus;

/* A status bit that never comes (SPI1's clock gated off, the peripheral wedged) must not
 * hang the device, so each wait for one is bounded. At SCK = 72 MHz / 2 a byte is 8 SCK, 16
 * core cycles, and no wait is longer than that: TXE comes within one byte of the previous
 * write, BSY clears within two (the shift register and DR). A poll takes at least one cycle,
 * so SPI_SPIN_MAX polls are at least 64 byte times, a margin of 32 over the longest wait.
 * Giving up costs one bound, about 1024 * 6 cycles (85 us), not one a byte: the send stops at
 * the first wait that fails, so the longest transfer (a 240 x 4 band, 1920 bytes, 0.43 ms)
 * ends early instead of hanging. The bus then returns HAL_BUS_EIO and the driver counts the
 * flush in its errors (or the init fails: board_panel_init_result). */
#define SPI_BYTE_CYCLES 16u
#define SPI_SPIN_MAX (64u * SPI_BYTE_CYCLES)

static int spi_wait(uint32_t bit, uint32_t want)
{
    for (uint32_t spin = SPI_SPIN_MAX; (SPI1_SR & bit) != want; )
        if (--spin == 0)
            return HAL_BUS_EIO;
    return HAL_BUS_OK;
}

static int spi_send(const uint8_t *bytes, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++) {
        if (spi_wait(SPI_SR_TXE, SPI_SR_TXE) != HAL_BUS_OK)
            return HAL_BUS_EIO;
        SPI1_DR = bytes[i];
    }
    return spi_wait(SPI_SR_BSY, 0);            /* last bit out before D/C# changes */
}

static int bus_cmd(void *ctx, const uint8_t *bytes, uint32_t n)
{
    (void)ctx;
    PIN_CLR(PIN_CS);
    PIN_CLR(PIN_DC);
    int rc = spi_send(bytes, n);
    PIN_SET(PIN_CS);
    return rc;
}

static int bus_data(void *ctx, const uint8_t *bytes, uint32_t n)
{
    PIN_CLR(PIN_CS);
    PIN_SET(PIN_DC);
    int rc = spi_send(bytes, n);
    PIN_SET(PIN_CS);
    if (rc == HAL_BUS_OK)
        hal_bus_ready((hal_bus_t *)ctx);       /* polled: done when it returns */
    return rc;                                 /* an error: hal_bus_data completes it */
}

static void bus_delay_ms(void *ctx, uint32_t ms)
{
    (void)ctx;
    uint32_t start = board_cycles();
    while (board_cycles() - start < ms * (board_cpu_hz / 1000u)) {
    }
}

static const hal_bus_ops_t spi_bus_ops = {bus_cmd, bus_data, bus_delay_ms, NULL};

static void gpio_spi_uart_init(void)
{
    /* PA2 RES, PA3 D/C#, PA4 CS: push-pull outputs 50 MHz; PA5 SCK, PA7 MOSI: alternate
     * function push-pull 50 MHz; PA6 (MISO) unused, input. */
    GPIOA_CRL = (GPIOA_CRL & 0x000000FFu) | 0xB4B33300u;
    /* PA9 USART1 TX: alternate push-pull; PA10 RX: floating input. */
    GPIOA_CRH = (GPIOA_CRH & ~0x00000FF0u) | 0x000004B0u;
    PIN_SET(PIN_CS);
    PIN_SET(PIN_DC);
    SPI1_CR1 = (1u << 9) | (1u << 8) | (1u << 2) | (0u << 3) | (1u << 1) | (1u << 0); /* SSM SSI MSTR f/2 CPOL CPHA */
    SPI1_CR1 |= 1u << 6;                       /* SPE */
    /* USART1 runs on APB2 = HCLK: 625 at 72 MHz, 556 at 64, 69 at 8 (115200 baud) */
    USART1_BRR = (board_cpu_hz + UART_BAUD / 2u) / UART_BAUD;
    USART1_CR1 = USART_CR1_UE | USART_CR1_TE | USART_CR1_RE | USART_CR1_RXNEIE;
    BOARD_REG32(0xE000E100u + 4u * (USART1_IRQ / 32u)) = 1u << (USART1_IRQ % 32u);
    hal_bus_init(&lcd_bus, &spi_bus_ops, &lcd_bus);
    /* Hardware reset of the panel. */
    PIN_CLR(PIN_RES);
    bus_delay_ms(NULL, 10);
    PIN_SET(PIN_RES);
    bus_delay_ms(NULL, 120);
}

/* ------------------------------------------------------------------ the loop */
/* 20 KB of RAM: 240-pixel bands of 4 rows (RGB565 1920 B, 16-bit depth 1920 B), small
 * scene limits. The size of what fxl_app_init carves out is checked at start-up. */
#define APP_MEM_BYTES BOARD_APP_MEM_BYTES
static uint8_t app_mem[APP_MEM_BYTES] __attribute__((aligned(8)));
static fxl_app_t app;
static st7789_t lcd;

int main(void)
{
    clock_init();
    board_systick_start();
    gpio_spi_uart_init();
    st7789_config_t lcd_cfg;
    st7789_config_240x240(&lcd_cfg);
    lcd_cfg.format = FXL_FMT_RGB565_BE;        /* straight from the band, no conversion */
    if (!board_fault_safe_mode())             /* faults in a row: no panel (cortexm.h) */
        board_panel_init_result(st7789_init(&lcd, &lcd_bus, &lcd_cfg));
    board_irq_on();

    fxl_app_config_t cfg;
    fxl_app_config_defaults(&cfg);
    cfg.link.read = link_read;
    cfg.link.write = link_write;
    cfg.link.lost = link_lost;
    cfg.link.rx_capacity = BOARD_RING_BYTES;
    cfg.clock.ticks = clock_ticks;
    cfg.clock.hz = board_cpu_hz;
    board_app_limits(&cfg);
    cfg.panel.flush = st7789_flush;
    cfg.panel.flush_user = &lcd;
    cfg.panel.errors = &lcd.errors;            /* STATS panel_errors */
    cfg.session_seed = (uint16_t)board_cycles();

    board_run_app(&app, &cfg, app_mem, sizeof app_mem);
}
