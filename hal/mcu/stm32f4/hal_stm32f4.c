/*
 * hal_stm32f4.c - sins_hal.h on the SINS board (STM32F405/407 at 168 MHz).
 * Wiring and bring-up: docs/board.md; registers: stm32f4_regs.h.
 *
 * Start-up order (hal_init): FAULT/STATUS lines, watchdog (frozen under a
 * debugger), clocks, SysTick and DWT, the reset cause, CAN (first, so that
 * a board with a dead sensor still reports on the bus), the 32 kHz CLKIN
 * of both sensors (TIM1 CH1, PA8), SPI1 and the two ICM-42688-P through
 * the portable driver (hal/drivers/icm42688), then DMA and EXTI.
 *
 * Sensors: chip A on CS PA4 (accel and gyro x, y, z), chip B on CS PA3
 * (its x axis on the board diagonal: a0, g0). Both run in RTC mode on the
 * one CLKIN, which gives them one frequency, not one sampling instant (TDK
 * FAQ "How to Synchronize both Frequency and Phase of ICM-4268x devices
 * using External Clock sources"): they are brought up in lock-step (both
 * configured with the sensors off, the sensors started, then the signal
 * paths reset, each pair written just after one CLKIN edge, chip B then
 * chip A, interrupts masked), and a chip re-initialised alone is realigned
 * with the other the same way (chips_bring_up). Chip A's INT1 (PC4,
 * EXTI4) marks a sample: the EXTI ISR starts a chain of DMA transfers on
 * SPI1 (DMA2 stream 0 ch 3 RX, stream 3 ch 3 TX): chip A's FIFO, chip B's
 * FIFO, a FIFO flush where a backlog was found, and one configured
 * register of one chip (the health check); the last completion decodes the
 * packets (18-bit accel, 19-bit gyro counts) into a ring of samples for
 * hal_wait_sample.
 * CAN: bxCAN1 on PA11/PA12 at 1 Mbit/s with a software transmit queue
 * (TX-complete interrupt, a deadline per frame). FAULT PB0, STATUS PB1.
 * Store: flash sectors 10 and 11 (2 x 128 KiB at 0x080C0000), one slot each,
 * erased with interrupts masked by a loop in RAM that feeds the watchdog.
 * Time: DWT cycle counter, 168 cycles per microsecond.
 */
#include <string.h>

#include "hal_stm32f4.h"
#include "sins/cal.h"
#include "sins/upload.h"
#include "icm42688/icm42688.h"
#include "sins_hal.h"
#include "stm32f4_irq.h"
#include "stm32f4_regs.h"

#define HCLK_HZ 168000000u
#define CYC_PER_US (HCLK_HZ / 1000000u)
#define CYC_PER_MS (HCLK_HZ / 1000u)
/* CLKIN: TIM1 counts the APB2 timer clock (HCLK: APB2 = HCLK / 2, timers
 * x2, RM0090 6.2) and wraps every CLKIN_DIV counts: 168 MHz / 5250 =
 * 32.000 kHz. In RTC mode the chips' ODR follows CLKIN (icm42688.h: one
 * sample per ICM_RTC_CLKS_PER_SAMPLE CLKIN periods at code 6): the sample
 * period in core cycles and the rate are derived from it, exactly. */
#define TIMCLK_HZ HCLK_HZ
#define CLKIN_DIV 5250u
#define SAMPLE_CYC (ICM_RTC_CLKS_PER_SAMPLE * CLKIN_DIV * (HCLK_HZ / TIMCLK_HZ))
#define SAMPLE_HZ (HCLK_HZ / SAMPLE_CYC)
_Static_assert(HCLK_HZ % SAMPLE_CYC == 0u, "the sample rate must be a whole number of Hz");
/* The first counts after a CLKIN edge (TIM1 CNT from 0, PWM 1: the output
 * rises at 0) in which a lock-step write pair may start: 2 us, so that both
 * writes (about 3 us) end well before the next edge 31.25 us later. */
#define CLKIN_EDGE_WINDOW (2u * (TIMCLK_HZ / 1000000u))
#define SAMPLE_TIMEOUT_MS 5u   /* five periods at 1 kHz: chip A's data-ready has stopped */
#define DRDY_REINITS_MAX 3u    /* consecutive re-initialisations of chip A without a sample: fatal */
#define CHIP_B_RETRY 100u      /* samples between attempts to bring a failed chip B back */

#define NVM_BASE 0x080C0000u
#define NVM_SECTOR_SIZE 0x20000u
#define NVM_FIRST_SECTOR 10u
#define NVM_SIZE (2u * NVM_SECTOR_SIZE)

#define CAN_CMD_ID 0x110u   /* canp base 0x100 + command offset 0x10 */
#define CAN_CMD_MASK 0x7F0u /* accepts 0x110..0x11F, standard data frames */
#define CAN_DCAN_SRV_BIT (1u << (7u + 3u)) /* a 29-bit identifier's bit 7 in the RIR / FR layout */
#define CAN_TXQ_LEN 16u     /* software queue behind the three mailboxes */
#define CAN_TX_DEADLINE_MS 10u /* a frame not on the bus within this is dropped (one output interval) */

#define CS_A_PIN 4u  /* PA4 */
#define CS_B_PIN 3u  /* PA3 */
#define INT_A_PIN 4u /* PC4 */
#define CLKIN_PIN 8u /* PA8, TIM1_CH1 (AF1) */

#define RING_LEN 4u /* samples decoded, not yet taken */

enum { CHIP_A = 0, CHIP_B = 1, CHIP_N = 2 };

typedef struct {
    int32_t v[SINS_SENSOR_COUNT];
    uint32_t err; /* bit i: sensor id i failed */
    uint32_t t_cyc;
} stm32_sample_t;

/* The per-sample transfer chain (ISR context). */
enum { STEP_FIFO_A, STEP_FIFO_B, STEP_FLUSH_A, STEP_FLUSH_B, STEP_CHECK, STEP_DONE };

static struct {
    volatile uint32_t ms; /* SysTick milliseconds */
    volatile uint32_t busy;
    volatile uint32_t step;
    volatile uint32_t cur;
    volatile uint32_t t_cyc_drdy;
    volatile uint32_t head; /* ring: written by the ISR */
    uint32_t tail;          /* ring: read by hal_wait_sample */
    volatile uint32_t backlog[CHIP_N];
    volatile int32_t npk[CHIP_N];
    volatile uint8_t check_chip;
    volatile uint8_t check_reg;
    volatile uint8_t want_init[CHIP_N];
    volatile int32_t temp_cdeg[CHIP_N];
    volatile bool temp_ok[CHIP_N]; /* a FIFO packet has brought the chip's temperature */
    stm32_diag_t diag;
    uint32_t t_cyc_last;
    uint32_t t_cyc_rem;
    uint64_t t_us;
    stm32_sample_t latched;
    uint32_t drdy_reinits;
    uint32_t b_retry;
    int32_t init_rc;
    uint8_t reset_flags;
    bool can_ok;
    bool b_was_up;
} st;

static volatile stm32_sample_t ring[RING_LEN];
/* The packets of the sample in flight, decoded by the DMA ISR (all the
 * sample interrupts share one priority: never two at once). */
static icm_sample_t dec[CHIP_N][ICM_FIFO_PKTS];
static icm_dev_t chips[CHIP_N];
static volatile uint8_t chip_up[CHIP_N];

static uint8_t spi_tx_fifo[ICM_FIFO_XFER_LEN];
static volatile uint8_t spi_rx_fifo[CHIP_N][ICM_FIFO_XFER_LEN];
static volatile uint8_t spi_tx_small[2];
static volatile uint8_t spi_rx_small[2];

/* Transmit queue: frames with their deadline (DWT cycles), ring. */
static struct {
    sins_can_frame_t f[CAN_TXQ_LEN];
    uint32_t deadline[CAN_TXQ_LEN];
    uint32_t mb_deadline[3];
    uint32_t head;
    uint32_t n;
} txq;

static const sins_board_info_t board_info = {
    .rate_hz = SAMPLE_HZ,
    .accel_lsb_per_g = ICM_ACCEL_LSB_PER_G,
    .gyro_lsb_per_dps = ICM_GYRO_LSB_PER_DPS,
    .g_mps2 = SINS_G_DEFAULT,
    .accel_fs_counts = ICM_ACCEL_FS_COUNTS,
    .gyro_fs_counts = ICM_GYRO_FS_COUNTS,
};

/* ---- small helpers ---- */

static void irq_enable(uint32_t irq, uint8_t prio)
{
    NVIC_IPR_BYTE(irq) = prio;
    NVIC_ISER(irq / 32u) = 1u << (irq % 32u);
}

static void irq_disable(uint32_t irq)
{
    NVIC_ICER(irq / 32u) = 1u << (irq % 32u);
    __asm__ volatile("dsb\n\tisb" ::: "memory");
}

/* Wait: short ones on the cycle counter, from 1 ms on SysTick with WFI;
 * the watchdog is fed (start-up delays exceed its 100 ms). */
static void delay_us(uint32_t us)
{
    if (us >= 1000u) {
        const uint32_t t0 = st.ms;
        const uint32_t n = (us + 999u) / 1000u;
        /* cppcheck-suppress [duplicateExpression, unsignedPositive] ; st.ms is volatile (SysTick) */
        while (st.ms - t0 <= n) {
            IWDG_KR = IWDG_KEY_RELOAD;
            __asm__ volatile("wfi");
        }
        return;
    }
    const uint32_t t0 = DWT_CYCCNT;
    while (DWT_CYCCNT - t0 < us * CYC_PER_US) {
        IWDG_KR = IWDG_KEY_RELOAD;
    }
}

static void gpio_mode(uint32_t base, uint32_t pin, uint32_t mode, uint32_t af)
{
    GPIO_MODER(base) = (GPIO_MODER(base) & ~(3u << (2u * pin))) | (mode << (2u * pin));
    GPIO_OSPEEDR(base) |= 2u << (2u * pin); /* fast */
    if (pin < 8u) {
        GPIO_AFRL(base) = (GPIO_AFRL(base) & ~(0xFu << (4u * pin))) | (af << (4u * pin));
    } else {
        const uint32_t p = pin - 8u;
        GPIO_AFRH(base) = (GPIO_AFRH(base) & ~(0xFu << (4u * p))) | (af << (4u * p));
    }
}

static void gpio_set(uint32_t base, uint32_t pin, bool level)
{
    GPIO_BSRR(base) = level ? (1u << pin) : (1u << (pin + 16u));
}

void stm32_fatal(void)
{
    __asm__ volatile("cpsid i" ::: "memory");
    gpio_set(GPIOB_BASE, 0u, true);
    for (;;) {
        /* no kick: the independent watchdog resets the board */
    }
}

/* ---- clocks (RM0090 6.3.1-6.3.3, 3.5.1) ---- */

static int32_t clock_init(void)
{
    RCC_APB1ENR |= RCC_APB1ENR_PWR;
    PWR_CR |= PWR_CR_VOS; /* scale 1: needed above 144 MHz */
    RCC_CR |= RCC_CR_HSEON;
    uint32_t n = 0u;
    while ((RCC_CR & RCC_CR_HSERDY) == 0u) {
        if (++n > 1000000u) {
            return -SINS_EIO;
        }
    }
    /* HSE 8 MHz / M 8 = 1 MHz; x N 336 = 336 MHz VCO; / P 2 = 168 MHz; / Q 7 = 48 MHz */
    RCC_PLLCFGR = 8u | (336u << 6) | RCC_PLLCFGR_SRC_HSE | (7u << 24); /* PLLP = 0: / 2 */
    RCC_CR |= RCC_CR_PLLON;
    n = 0u;
    while ((RCC_CR & RCC_CR_PLLRDY) == 0u) {
        if (++n > 1000000u) {
            return -SINS_EIO;
        }
    }
    /* 5 wait states at 168 MHz and 2.7-3.6 V (RM0090 table 10), ART on */
    FLASH_ACR = FLASH_ACR_LATENCY_5WS | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN;
    while ((FLASH_ACR & 7u) != FLASH_ACR_LATENCY_5WS) {
    }
    /* AHB 168 MHz, APB1 42 MHz, APB2 84 MHz (timers on APB2 at 168 MHz) */
    RCC_CFGR = RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2 | RCC_CFGR_SW_PLL;
    while ((RCC_CFGR & RCC_CFGR_SWS_MASK) != RCC_CFGR_SWS_PLL) {
    }
    return SINS_OK;
}

static void timers_init(void)
{
    DEMCR |= 1u << 24; /* TRCENA */
    DWT_LAR = 0xC5ACCE55u;
    DWT_CYCCNT = 0u;
    DWT_CTRL |= 1u; /* CYCCNTENA */
    SYST_RVR = HCLK_HZ / 1000u - 1u;
    SYST_CVR = 0u;
    SYST_CSR = 7u; /* processor clock, interrupt, enable */
}

void stm32_systick_handler(void)
{
    st.ms++;
}

/* 32 kHz on PA8 (TIM1 CH1, PWM 50 %): the CLKIN of both sensors, so that
 * they sample on one clock (RTC mode; ODR = CLKIN / 32 = SAMPLE_HZ). */
static void clkin_init(void)
{
    RCC_APB2ENR |= RCC_APB2ENR_TIM1;
    gpio_mode(GPIOA_BASE, CLKIN_PIN, GPIO_MODE_AF, 1u);
    TIM1_PSC = 0u;
    TIM1_ARR = CLKIN_DIV - 1u; /* 5249 */
    TIM1_CCR1 = CLKIN_DIV / 2u;
    TIM1_CCMR1 = TIM_CCMR1_OC1M_PWM1 | TIM_CCMR1_OC1PE;
    TIM1_CCER = TIM_CCER_CC1E;
    TIM1_BDTR = TIM_BDTR_MOE;
    TIM1_EGR = TIM_EGR_UG;
    TIM1_CR1 = TIM_CR1_CEN;
}

/* ---- SPI1 and the sensors' transport (polled outside the sample chain) ---- */

static void cs(uint32_t chip, bool active)
{
    gpio_set(GPIOA_BASE, chip == CHIP_A ? CS_A_PIN : CS_B_PIN, !active);
}

static uint8_t spi_byte(uint8_t b)
{
    while ((SPI1_SR & SPI_SR_TXE) == 0u) {
    }
    SPI1_DR = b;
    while ((SPI1_SR & SPI_SR_RXNE) == 0u) {
    }
    return (uint8_t)SPI1_DR;
}

static int32_t stm32_icm_xfer(void *ctx, const uint8_t *tx, uint8_t *rx, uint32_t n)
{
    const uint32_t chip = (uint32_t)(uintptr_t)ctx;
    cs(chip, true);
    for (uint32_t i = 0u; i < n; i++) {
        const uint8_t r = spi_byte(tx[i]);
        if (rx != NULL) {
            rx[i] = r;
        }
    }
    while ((SPI1_SR & SPI_SR_BSY) != 0u) {
    }
    cs(chip, false);
    return SINS_OK;
}

static void stm32_icm_delay(void *ctx, uint32_t us)
{
    (void)ctx;
    delay_us(us);
}

static const icm_bus_ops_t stm32_icm_bus = {stm32_icm_xfer, stm32_icm_delay};

static void spi_init(void)
{
    RCC_APB2ENR |= RCC_APB2ENR_SPI1 | RCC_APB2ENR_SYSCFG;
    RCC_AHB1ENR |= RCC_AHB1ENR_DMA2;
    for (uint32_t pin = 5u; pin <= 7u; pin++) {
        gpio_mode(GPIOA_BASE, pin, GPIO_MODE_AF, 5u);
    }
    gpio_set(GPIOA_BASE, CS_A_PIN, true);
    gpio_set(GPIOA_BASE, CS_B_PIN, true);
    gpio_mode(GPIOA_BASE, CS_A_PIN, GPIO_MODE_OUT, 0u);
    gpio_mode(GPIOA_BASE, CS_B_PIN, GPIO_MODE_OUT, 0u);
    /* master, mode 3, 21 MHz, software NSS, 8-bit frames */
    SPI1_CR1 = SPI_CR1_MSTR | SPI_CR1_CPOL | SPI_CR1_CPHA | SPI_CR1_BR_DIV4 | SPI_CR1_SSM |
               SPI_CR1_SSI | SPI_CR1_SPE;
}

/* Return just after a CLKIN edge: out of the current edge window first,
 * then into the next one (interrupts masked by the caller). */
static void clkin_edge_wait(void)
{
    while (TIM1_CNT < CLKIN_EDGE_WINDOW) {
    }
    while (TIM1_CNT >= CLKIN_EDGE_WINDOW) {
    }
}

/* TDK's lock-step procedure (polled SPI; the sample chain must be idle):
 * the chips in mask (bit 0 A, bit 1 B) reset and configured with the
 * sensors off (icm_configure), their sensors started in step (PWR_MGMT0),
 * the gyro start-up, then the signal paths of those and of the running
 * chips in align reset in step (SIGNAL_PATH_RESET ABORT_AND_RESET, FIFO
 * flush). In step: chip B then chip A, both just after one CLKIN edge with
 * interrupts masked, so that both take the write on the same next edge.
 * chip_up follows; a sensor that did not start is found by the register
 * checks (PWR_MGMT0 is one of them). */
static void chips_bring_up(uint32_t mask, uint32_t align)
{
    static const uint8_t step_reg[2] = {ICM_PWR_MGMT0, ICM_SIGNAL_PATH_RESET};
    static const uint8_t step_val[2] = {ICM_PWR_MGMT0_ON, ICM_SIGNAL_PATH_ALIGN};
    icm_cfg_t icfg;
    icm_cfg_default(&icfg, true);
    uint32_t cfg = 0u;
    for (uint32_t c = 0u; c < CHIP_N; c++) {
        const icm_bus_t bus = {&stm32_icm_bus, (void *)(uintptr_t)c};
        if ((mask & (1u << c)) != 0u) {
            icm_bind(&chips[c], &bus, &icfg);
            cfg |= icm_configure(&chips[c]) == SINS_OK ? 1u << c : 0u;
        }
    }
    uint32_t m = cfg;
    for (uint32_t k = 0u; k < 2u && cfg != 0u; k++) {
        __asm__ volatile("cpsid i" ::: "memory");
        clkin_edge_wait();
        for (uint32_t c = CHIP_N; c-- > 0u;) { /* chip B first */
            if ((m & (1u << c)) != 0u) {
                (void)icm_write_reg(&chips[c], step_reg[k], step_val[k]);
            }
        }
        __asm__ volatile("cpsie i" ::: "memory");
        if (k == 0u) {
            stm32_icm_delay(NULL, ICM_GYRO_STARTUP_US);
            m = cfg | (align & ~mask);
        }
    }
    for (uint32_t c = 0u; c < CHIP_N; c++) {
        if ((mask & (1u << c)) != 0u) {
            chip_up[c] = (uint8_t)((cfg >> c) & 1u);
        }
    }
}

/* ---- the per-sample DMA chain ---- */

/* One transfer on SPI1 by DMA: RX stream first, then TX. ISR context. */
static void burst_start(uint32_t chip, const volatile uint8_t *tx, volatile uint8_t *rx, uint32_t n)
{
    st.cur = chip;
    DMA2_LIFCR = DMA_S0_ALL | DMA_S3_ALL;
    DMA_SM0AR(0u) = (uint32_t)(uintptr_t)rx;
    DMA_SM0AR(3u) = (uint32_t)(uintptr_t)tx;
    DMA_SNDTR(0u) = n;
    DMA_SNDTR(3u) = n;
    cs(chip, true);
    DMA_SCR(0u) |= DMA_SCR_EN;
    DMA_SCR(3u) |= DMA_SCR_EN;
}

static void dma_init(void)
{
    icm_fifo_cmd(spi_tx_fifo);
    DMA_SCR(0u) = 0u;
    DMA_SCR(3u) = 0u;
    DMA_SPAR(0u) = SPI1_DR_ADDR;
    DMA_SPAR(3u) = SPI1_DR_ADDR;
    DMA_SCR(0u) = DMA_SCR_CHSEL(3) | DMA_SCR_MINC | DMA_SCR_TCIE | DMA_SCR_TEIE;
    DMA_SCR(3u) = DMA_SCR_CHSEL(3) | DMA_SCR_MINC | DMA_SCR_DIR_M2P;
    SPI1_CR2 = SPI_CR2_RXDMAEN | SPI_CR2_TXDMAEN;
    irq_enable(IRQ_DMA2_STREAM0, 0x40u);
}

static void exti_init(void)
{
    gpio_mode(GPIOC_BASE, INT_A_PIN, GPIO_MODE_IN, 0u);
    SYSCFG_EXTICR2 = (SYSCFG_EXTICR2 & ~0xFu) | 2u; /* EXTI4 <- port C */
    EXTI_RTSR |= 1u << INT_A_PIN;
    EXTI_PR = 1u << INT_A_PIN;
    EXTI_IMR |= 1u << INT_A_PIN;
    irq_enable(IRQ_EXTI4, 0x40u); /* same priority as the DMA and CAN: no nesting */
}

/* The next free ring slot (ISR context, or the thread with interrupts
 * masked), or NULL when the ring is full (an overrun). ring_commit() makes
 * it visible to hal_wait_sample. */
static volatile stm32_sample_t *ring_slot(void)
{
    if (st.head - st.tail >= RING_LEN) {
        st.diag.overruns++;
        return NULL;
    }
    return &ring[st.head % RING_LEN];
}

static void ring_commit(void)
{
    st.head = st.head + 1u;
}

/* A sample of read errors (a chip silent, a DMA error) at time t_cyc. */
static void ring_push_error(uint32_t err, uint32_t t_cyc)
{
    volatile stm32_sample_t *s = ring_slot();
    if (s == NULL) {
        return;
    }
    for (uint32_t i = 0u; i < SINS_SENSOR_COUNT; i++) {
        s->v[i] = 0;
    }
    s->err = err;
    s->t_cyc = t_cyc;
    ring_commit();
}

#define ERR_CHIP_A 0x77u /* sensor ids AX AY AZ GX GY GZ */
#define ERR_CHIP_B 0x88u /* A0 G0 */

/* Both chips' packets (decoded in chain_fifo_done) into samples (ISR
 * context, at the end of the chain). */
static void chain_finish(void)
{
    const int32_t na = st.npk[CHIP_A];
    const int32_t nb = st.npk[CHIP_B];
    if (nb > 0) {
        st.temp_cdeg[CHIP_B] = dec[CHIP_B][nb - 1].temp_cdeg;
        st.temp_ok[CHIP_B] = true;
    }
    if (na <= 0) {
        ring_push_error(ERR_CHIP_A | ERR_CHIP_B, st.t_cyc_drdy);
        return;
    }
    st.temp_cdeg[CHIP_A] = dec[CHIP_A][na - 1].temp_cdeg;
    st.temp_ok[CHIP_A] = true;
    for (int32_t k = 0; k < na; k++) {
        volatile stm32_sample_t *s = ring_slot();
        if (s == NULL) {
            return;
        }
        const icm_sample_t *a = &dec[CHIP_A][k];
        for (uint32_t j = 0u; j < 3u; j++) {
            s->v[SINS_SENSOR_AX + j] = a->accel[j];
            s->v[SINS_SENSOR_GX + j] = a->gyro[j];
        }
        const bool b_ok = k < nb;
        s->v[SINS_SENSOR_A0] = b_ok ? dec[CHIP_B][k].accel[0] : 0;
        s->v[SINS_SENSOR_G0] = b_ok ? dec[CHIP_B][k].gyro[0] : 0;
        s->err = b_ok ? 0u : ERR_CHIP_B;
        s->t_cyc = st.t_cyc_drdy - (uint32_t)(na - 1 - k) * SAMPLE_CYC;
        ring_commit();
    }
}

/* Decode one chip's FIFO read: its packets, backlog and health. */
static void chain_fifo_done(uint32_t chip)
{
    uint32_t bl = 0u;
    uint8_t is = 0u;
    const int32_t n = icm_fifo_decode((const uint8_t *)spi_rx_fifo[chip], dec[chip], &bl, &is);
    st.npk[chip] = n;
    st.backlog[chip] = n < 0 ? 0u : bl;
    if (n > 0 && bl > 0u) {
        st.diag.overruns += bl / ICM_PKT_LEN; /* a late read: older packets are flushed */
    }
    if ((is & ICM_INT_FIFO_FULL) != 0u) {
        st.diag.fifo_full++;
    }
    /* a chip that gave nothing, or what no chip gives, counts towards a re-init */
    if (icm_note_read(&chips[chip], n > 0) != 0) {
        st.want_init[chip] = 1u;
    }
}

/* Start the next transfer of the chain, or finish it. ISR context. */
static void chain_next(void)
{
    for (;;) {
        const uint32_t step = st.step;
        st.step = step + 1u;
        switch (step) {
        case STEP_FIFO_A:
            burst_start(CHIP_A, spi_tx_fifo, spi_rx_fifo[CHIP_A], ICM_FIFO_XFER_LEN);
            return;
        case STEP_FIFO_B:
            if (chip_up[CHIP_B] != 0u && st.want_init[CHIP_B] == 0u) {
                burst_start(CHIP_B, spi_tx_fifo, spi_rx_fifo[CHIP_B], ICM_FIFO_XFER_LEN);
                return;
            }
            st.npk[CHIP_B] = 0;
            st.backlog[CHIP_B] = 0u;
            break;
        case STEP_FLUSH_A:
        case STEP_FLUSH_B: {
            const uint32_t chip = step - STEP_FLUSH_A;
            if (st.backlog[chip] > 0u) {
                spi_tx_small[0] = ICM_SIGNAL_PATH_RESET;
                spi_tx_small[1] = 0x02u; /* FIFO_FLUSH */
                burst_start(chip, spi_tx_small, spi_rx_small, 2u);
                return;
            }
            break;
        }
        case STEP_CHECK: {
            const uint32_t chip = st.check_chip;
            if (chip_up[chip] != 0u && st.want_init[chip] == 0u) {
                uint8_t tx[2];
                uint8_t idx = 0u;
                icm_check_next(&chips[chip], tx, &idx);
                st.check_reg = idx;
                spi_tx_small[0] = tx[0];
                spi_tx_small[1] = tx[1];
                burst_start(chip, spi_tx_small, spi_rx_small, 2u);
                return;
            }
            break;
        }
        default:
            chain_finish();
            st.check_chip = (uint8_t)(st.check_chip ^ 1u);
            st.busy = 0u;
            return;
        }
    }
}

void stm32_exti4_handler(void)
{
    EXTI_PR = 1u << INT_A_PIN;
    if (st.busy != 0u || chip_up[CHIP_A] == 0u) {
        st.diag.overruns++;
        return;
    }
    st.busy = 1u;
    st.t_cyc_drdy = DWT_CYCCNT;
    st.step = STEP_FIFO_A;
    chain_next();
}

void stm32_dma2_s0_handler(void)
{
    const uint32_t isr = DMA2_LISR;
    DMA2_LIFCR = DMA_S0_ALL | DMA_S3_ALL;
    while ((SPI1_SR & SPI_SR_BSY) != 0u) {
    }
    cs(st.cur, false);
    if ((isr & (DMA_S0_TEIF | DMA_S3_TEIF)) != 0u) {
        /* transfer error: this sample is lost, with its read errors */
        DMA_SCR(0u) &= ~DMA_SCR_EN;
        DMA_SCR(3u) &= ~DMA_SCR_EN;
        st.diag.dma_errors++;
        ring_push_error(ERR_CHIP_A | ERR_CHIP_B, st.t_cyc_drdy);
        st.busy = 0u;
        return;
    }
    const uint32_t done = st.step - 1u;
    if (done == STEP_FIFO_A) {
        chain_fifo_done(CHIP_A);
    } else if (done == STEP_FIFO_B) {
        chain_fifo_done(CHIP_B);
    } else if (done == STEP_CHECK) {
        const uint32_t chip = st.check_chip;
        if (icm_check_result(&chips[chip], st.check_reg, spi_rx_small[1]) != 0) {
            st.want_init[chip] = 1u;
        }
    } else {
        /* a flush: nothing to decode */
    }
    chain_next();
}

/* ---- sensor operations ---- */

typedef struct {
    uint32_t idx; /* sensor id */
} stm32_sensor_ctx_t;

static int32_t stm32_sensor_read(void *ctx, int32_t *counts)
{
    const stm32_sensor_ctx_t *c = ctx;
    *counts = st.latched.v[c->idx];
    return (st.latched.err & (1u << c->idx)) == 0u ? SINS_OK : -SINS_EIO;
}

static stm32_sensor_ctx_t sensor_ctx[SINS_SENSOR_COUNT] = {
    {SINS_SENSOR_AX}, {SINS_SENSOR_AY}, {SINS_SENSOR_AZ}, {SINS_SENSOR_A0},
    {SINS_SENSOR_GX}, {SINS_SENSOR_GY}, {SINS_SENSOR_GZ}, {SINS_SENSOR_G0},
};

/* The four sensors of the quad starting at ctx's (AX or GX) in one call
 * (sins_hal.h read_quad): counts as latched, 0 where a read failed. */
static uint32_t stm32_sensor_read_quad(void *ctx, int32_t counts[4])
{
    const stm32_sensor_ctx_t *c = ctx;
    const int32_t *v = &st.latched.v[c->idx];
    const uint32_t err = (st.latched.err >> c->idx) & 15u;
    counts[0] = v[0];
    counts[1] = v[1];
    counts[2] = v[2];
    counts[3] = v[3];
    return err;
}

static const sins_sensor_ops_t stm32_sensor_ops = {stm32_sensor_read, stm32_sensor_read_quad};
static const sins_sensor_t sensors[SINS_SENSOR_COUNT] = {
    {&stm32_sensor_ops, &sensor_ctx[0]}, {&stm32_sensor_ops, &sensor_ctx[1]},
    {&stm32_sensor_ops, &sensor_ctx[2]}, {&stm32_sensor_ops, &sensor_ctx[3]},
    {&stm32_sensor_ops, &sensor_ctx[4]}, {&stm32_sensor_ops, &sensor_ctx[5]},
    {&stm32_sensor_ops, &sensor_ctx[6]}, {&stm32_sensor_ops, &sensor_ctx[7]},
};

const sins_board_info_t *hal_board_info(void)
{
    return &board_info;
}

const sins_sensor_t *hal_sensor(sins_sensor_id_t id)
{
    if ((uint32_t)id >= SINS_SENSOR_COUNT) {
        return NULL;
    }
    /* chip B holds only the diagonal sensors: missing at start-up, they are absent */
    if ((id == SINS_SENSOR_A0 || id == SINS_SENSOR_G0) && chip_up[CHIP_B] == 0u) {
        return NULL;
    }
    return &sensors[id];
}

/* ---- bxCAN1 (RM0090 32.7.7 bit timing, 32.7.4 filters) ---- */

static int32_t can_init(void)
{
    RCC_APB1ENR |= RCC_APB1ENR_CAN1;
    gpio_mode(GPIOA_BASE, 11u, GPIO_MODE_AF, 9u);
    gpio_mode(GPIOA_BASE, 12u, GPIO_MODE_AF, 9u);
    CAN_MCR = (CAN_MCR & ~CAN_MCR_SLEEP) | CAN_MCR_INRQ;
    uint32_t n = 0u;
    while ((CAN_MSR & CAN_MSR_INAK) == 0u) {
        if (++n > 1000000u) {
            return -SINS_EIO;
        }
    }
    CAN_MCR |= CAN_MCR_ABOM | CAN_MCR_TXFP;
    /* 42 MHz / BRP 3 = 14 MHz: 1 + TS1 11 + TS2 2 = 14 tq = 1 Mbit/s, sample at 85.7 % */
    CAN_BTR = (1u << 20) | (10u << 16) | (3u - 1u); /* SJW = 0: 1 tq */
    CAN_FMR |= CAN_FMR_FINIT;
    CAN_FA1R &= ~1u;
    CAN_FM1R &= ~1u;  /* bank 0: mask mode */
    CAN_FS1R |= 1u;   /* 32-bit */
    CAN_FFA1R &= ~1u; /* to FIFO 0 */
    CAN_FR1(0u) = CAN_CMD_ID << 21;
    CAN_FR2(0u) = (CAN_CMD_MASK << 21) | CAN_RIR_IDE | CAN_RIR_RTR;
    /* bank 1: DroneCAN service transfers (29-bit, service bit 7 set: a
     * GetNodeInfo request); the application checks the destination */
    CAN_FM1R &= ~2u;
    CAN_FS1R |= 2u;
    CAN_FFA1R &= ~2u;
    CAN_FR1(1u) = CAN_DCAN_SRV_BIT | CAN_RIR_IDE;
    CAN_FR2(1u) = CAN_DCAN_SRV_BIT | CAN_RIR_IDE | CAN_RIR_RTR;
    CAN_FA1R |= 3u;
    CAN_FMR &= ~CAN_FMR_FINIT;
    CAN_MCR &= ~CAN_MCR_INRQ;
    n = 0u;
    while ((CAN_MSR & CAN_MSR_INAK) != 0u) {
        if (++n > 1000000u) {
            return -SINS_EIO; /* no bus: 11 recessive bits never seen */
        }
    }
    CAN_IER = CAN_IER_TMEIE;
    irq_enable(IRQ_CAN1_TX, 0x40u);
    return SINS_OK;
}

static uint32_t can_word(const uint8_t *d)
{
    return (uint32_t)d[0] | ((uint32_t)d[1] << 8) | ((uint32_t)d[2] << 16) |
           ((uint32_t)d[3] << 24);
}

static bool expired(uint32_t deadline, uint32_t now)
{
    return (int32_t)(now - deadline) > 0;
}

/* An 11-bit identifier, or SINS_CAN_EFF with a 29-bit one. */
static bool can_id_ok(uint32_t id)
{
    return (id & SINS_CAN_EFF) != 0u ? (id & ~(SINS_CAN_EFF | SINS_CAN_EFF_MASK)) == 0u : id <= 0x7FFu;
}

static void can_load(uint32_t m, const sins_can_frame_t *f, uint32_t deadline)
{
    txq.mb_deadline[m] = deadline;
    CAN_TDTR(m) = f->dlc;
    CAN_TDLR(m) = can_word(&f->data[0]);
    CAN_TDHR(m) = can_word(&f->data[4]);
    if ((f->id & SINS_CAN_EFF) != 0u) { /* DroneCAN: EXID in bits 3-31, IDE */
        CAN_TIR(m) = ((f->id & SINS_CAN_EFF_MASK) << 3) | CAN_RIR_IDE | CAN_TIR_TXRQ;
    } else {
        CAN_TIR(m) = (f->id << 21) | CAN_TIR_TXRQ;
    }
}

/* Completed mailboxes counted, frames past their deadline aborted or
 * dropped, empty mailboxes refilled from the queue in order (TXFP: the
 * mailboxes leave in request order). CAN TX interrupt masked or ISR. */
static void can_service(void)
{
    const uint32_t now = DWT_CYCCNT;
    uint32_t tsr = CAN_TSR;
    for (uint32_t m = 0u; m < 3u; m++) {
        const uint32_t rq = CAN_TSR_RQCP0 << (8u * m);
        if ((tsr & rq) != 0u) {
            if ((tsr & (CAN_TSR_TXOK0 << (8u * m))) != 0u) {
                st.diag.tx_sent++;
            } else {
                st.diag.tx_drops++; /* aborted: past its deadline */
            }
            CAN_TSR = rq;
        } else if ((tsr & (CAN_TSR_TME0 << m)) == 0u && expired(txq.mb_deadline[m], now)) {
            CAN_TSR = CAN_TSR_ABRQ0 << (8u * m); /* completes as not sent */
        } else {
            /* pending and in time, or empty */
        }
    }
    tsr = CAN_TSR;
    for (uint32_t m = 0u; m < 3u && txq.n > 0u; m++) {
        /* empty, and its completion counted: a new request would clear an
         * RQCP not yet seen (an abort just requested above), losing the count */
        if ((tsr & (CAN_TSR_TME0 << m)) == 0u || (tsr & (CAN_TSR_RQCP0 << (8u * m))) != 0u) {
            continue;
        }
        while (txq.n > 0u) {
            const uint32_t i = txq.head;
            txq.head = (i + 1u) % CAN_TXQ_LEN;
            txq.n--;
            if (!expired(txq.deadline[i], now)) {
                can_load(m, &txq.f[i], txq.deadline[i]);
                break;
            }
            st.diag.tx_drops++;
        }
    }
}

void stm32_can1_tx_handler(void)
{
    can_service();
}

/* An empty mailbox whose completion has been counted, when nothing waits
 * in the queue (the queue keeps request order); 3: none. */
static uint32_t can_free_mailbox(void)
{
    const uint32_t tsr = CAN_TSR;
    for (uint32_t k = 0u; k < 3u && txq.n == 0u; k++) {
        if ((tsr & (CAN_TSR_TME0 << k)) != 0u && (tsr & (CAN_TSR_RQCP0 << (8u * k))) == 0u) {
            return k;
        }
    }
    return 3u;
}

/* One frame to a mailbox or the queue. first: the board's own reports
 * (BOOT, DIAG, HEALTH) go first: at the head of the queue, behind only
 * the frames already in the mailboxes, with a deadline of 100 ms (a 1 Hz
 * report is still worth its bus time then), and when the queue is full
 * the newest queued frame makes room (counted as dropped): a loaded bus
 * must not starve the very frames that report the loss. Otherwise at the
 * tail with the 10 ms deadline, refused when the queue is full. */
static int32_t can_send(const sins_can_frame_t *f, bool first)
{
    if (!can_id_ok(f->id) || f->dlc > 8u) {
        return -SINS_EINVAL;
    }
    if (!st.can_ok) {
        return -SINS_EIO;
    }
    irq_disable(IRQ_CAN1_TX);
    can_service();
    int32_t rc = SINS_OK;
    const uint32_t deadline = DWT_CYCCNT + (first ? 10u : 1u) * CAN_TX_DEADLINE_MS * CYC_PER_MS;
    const uint32_t m = can_free_mailbox();
    if (m < 3u) {
        can_load(m, f, deadline);
    } else if (first) {
        if (txq.n == CAN_TXQ_LEN) {
            txq.n--; /* the newest queued frame gives way */
            st.diag.tx_drops++;
        }
        txq.head = (txq.head + CAN_TXQ_LEN - 1u) % CAN_TXQ_LEN;
        txq.f[txq.head] = *f;
        txq.deadline[txq.head] = deadline;
        txq.n++;
    } else if (txq.n < CAN_TXQ_LEN) {
        const uint32_t i = (txq.head + txq.n) % CAN_TXQ_LEN;
        txq.f[i] = *f;
        txq.deadline[i] = deadline;
        txq.n++;
    } else {
        st.diag.tx_drops++;
        st.diag.tx_refused++;
        rc = -SINS_EBUSY;
    }
    irq_enable(IRQ_CAN1_TX, 0x40u);
    return rc;
}

int32_t hal_can_send(const sins_can_frame_t *f)
{
    return can_send(f, false);
}

int32_t stm32_can_send_first(const sins_can_frame_t *f)
{
    return can_send(f, true);
}

/* The HAL's drops for the application's STATUS flag (sins_hal.h). The
 * frames refused above are counted by the application itself, so only the
 * ones dropped after they were accepted are reported. */
uint32_t hal_can_tx_dropped(void)
{
    return st.diag.tx_drops - st.diag.tx_refused;
}

int32_t hal_can_recv(sins_can_frame_t *f)
{
    if (!st.can_ok || (CAN_RF0R & CAN_RF0R_FMP0) == 0u) {
        return 0;
    }
    const uint32_t rir = CAN_RI0R;
    const uint32_t lo = CAN_RDL0R;
    const uint32_t hi = CAN_RDH0R;
    f->id = (rir & CAN_RIR_IDE) != 0u ? (((rir >> 3) & SINS_CAN_EFF_MASK) | SINS_CAN_EFF) : (rir >> 21);
    f->dlc = (uint8_t)(CAN_RDT0R & 0xFu);
    if (f->dlc > 8u) {
        f->dlc = 8u;
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        f->data[i] = (uint8_t)(lo >> (8u * i));
        f->data[4u + i] = (uint8_t)(hi >> (8u * i));
    }
    CAN_RF0R = CAN_RF0R_RFOM0;
    return 1;
}

bool stm32_can_idle(void)
{
    const uint32_t all = CAN_TSR_TME0 | (CAN_TSR_TME0 << 1) | (CAN_TSR_TME0 << 2);
    return !st.can_ok || (txq.n == 0u && (CAN_TSR & all) == all);
}

/* ---- GPIO ---- */

void hal_gpio_write(sins_gpio_t pin, bool level)
{
    gpio_set(GPIOB_BASE, pin == SINS_GPIO_FAULT ? 0u : 1u, level);
}

/* ---- independent watchdog (RM0090 21.3): LSI 32 kHz / 32 = 1 kHz, 100 ms ---- */

static void iwdg_init(void)
{
    DBGMCU_APB1_FZ |= DBGMCU_APB1_FZ_IWDG; /* stopped while a debugger halts the core */
    /* CYCCNT times the samples and the core sleeps in WFI between them:
     * keep its clock running in sleep (docs/board.md) */
    DBGMCU_CR |= DBGMCU_CR_DBG_SLEEP;
    IWDG_KR = IWDG_KEY_UNLOCK;
    IWDG_PR = 3u;
    IWDG_RLR = 100u;
    IWDG_KR = IWDG_KEY_RELOAD;
    IWDG_KR = IWDG_KEY_START;
}

void hal_watchdog_kick(void)
{
    IWDG_KR = IWDG_KEY_RELOAD;
}

/* ---- flash store (RM0090 3.6: sector erase, programming) ---- */

/* One flash operation, started and waited for from RAM: while the flash is
 * busy every fetch from it stalls the core, so the instruction that sets
 * STRT (or programs a byte) and the wait must not be in flash. The loop
 * feeds the watchdog. The caller masks interrupts around an erase (the
 * vector table and handlers are in flash). Returns FLASH_SR's error bits.
 * Nothing here may reach flash: no calls, constants in the RAM literal pool. */
__attribute__((section(".ramfunc"), noinline, long_call)) static uint32_t flash_op_ram(
    uint32_t cr, volatile uint8_t *dst, uint8_t val)
{
    if (dst == NULL) {
        FLASH_CR = cr;
        FLASH_CR = cr | FLASH_CR_STRT;
    } else {
        FLASH_CR = cr;
        *dst = val;
    }
    while ((FLASH_SR & FLASH_SR_BSY) != 0u) {
        IWDG_KR = IWDG_KEY_RELOAD;
    }
    const uint32_t err = FLASH_SR & FLASH_SR_ERRORS;
    FLASH_SR = FLASH_SR_ERRORS | FLASH_SR_EOP;
    return err;
}

static void flash_unlock(void)
{
    if ((FLASH_CR & FLASH_CR_LOCK) != 0u) {
        FLASH_KEYR = FLASH_KEY1;
        FLASH_KEYR = FLASH_KEY2;
    }
    FLASH_SR = FLASH_SR_ERRORS | FLASH_SR_EOP;
}

/* Lock, and reset the ART data cache, which may hold the old contents of
 * the lines just erased or programmed (RM0090 3.5.2). */
static void flash_lock(void)
{
    FLASH_CR = FLASH_CR_LOCK;
    FLASH_ACR &= ~FLASH_ACR_DCEN;
    FLASH_ACR |= FLASH_ACR_DCRST;
    FLASH_ACR &= ~FLASH_ACR_DCRST;
    FLASH_ACR |= FLASH_ACR_DCEN;
}

uint32_t hal_nvm_size(void)
{
    return NVM_SIZE;
}

static bool nvm_range(uint32_t addr, uint32_t len)
{
    return addr <= NVM_SIZE && len <= NVM_SIZE - addr;
}

/* A sector erase takes 1 s typical, 2 s at most (128 KiB, x32; DS8626
 * table 40): interrupts are masked for its length (outside flight: the
 * calibration mode), the watchdog fed from RAM. Samples meanwhile are
 * lost (counted as overruns when the FIFO is read again). */
int32_t hal_nvm_erase(uint32_t addr, uint32_t len)
{
    if (!nvm_range(addr, len) || addr % NVM_SECTOR_SIZE != 0u || len == 0u) {
        return -SINS_EINVAL;
    }
    flash_unlock();
    uint32_t err = 0u;
    for (uint32_t a = addr; a < addr + len && err == 0u; a += NVM_SECTOR_SIZE) {
        const uint32_t snb = NVM_FIRST_SECTOR + a / NVM_SECTOR_SIZE;
        __asm__ volatile("cpsid i" ::: "memory");
        err = flash_op_ram(FLASH_CR_PSIZE_X32 | FLASH_CR_SER | (snb << FLASH_CR_SNB_SHIFT), NULL, 0u);
        __asm__ volatile("cpsie i" ::: "memory");
    }
    flash_lock();
    return err == 0u ? SINS_OK : -SINS_EIO;
}

int32_t hal_nvm_write(uint32_t addr, const void *src, uint32_t len)
{
    if (!nvm_range(addr, len)) {
        return -SINS_EINVAL;
    }
    const uint8_t *s = src;
    flash_unlock();
    uint32_t err = 0u;
    for (uint32_t i = 0u; i < len && err == 0u; i++) {
        err = flash_op_ram(FLASH_CR_PSIZE_X8 | FLASH_CR_PG,
                           (volatile uint8_t *)(uintptr_t)(NVM_BASE + addr + i), s[i]);
    }
    flash_lock();
    if (err == 0u && memcmp((const void *)(uintptr_t)(NVM_BASE + addr), src, len) != 0) {
        err = 1u; /* a bit that was not erased */
    }
    return err == 0u ? SINS_OK : -SINS_EIO;
}

int32_t hal_nvm_read(uint32_t addr, void *dst, uint32_t len)
{
    if (!nvm_range(addr, len)) {
        return -SINS_EINVAL;
    }
    memcpy(dst, (const void *)(uintptr_t)(NVM_BASE + addr), len);
    return SINS_OK;
}

/* ---- life cycle and time ---- */

int32_t hal_init(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOA | RCC_AHB1ENR_GPIOB | RCC_AHB1ENR_GPIOC;
    gpio_set(GPIOB_BASE, 0u, false);
    gpio_set(GPIOB_BASE, 1u, false);
    gpio_mode(GPIOB_BASE, 0u, GPIO_MODE_OUT, 0u);
    gpio_mode(GPIOB_BASE, 1u, GPIO_MODE_OUT, 0u);
    iwdg_init();
    st.reset_flags = (uint8_t)(RCC_CSR >> RCC_CSR_FLAGS_SHIFT);
    RCC_CSR |= RCC_CSR_RMVF;
    st.init_rc = clock_init();
    if (st.init_rc < 0) {
        return st.init_rc;
    }
    timers_init();
    /* CAN first: a board whose sensors fail still says so on the bus.
     * Without a bus the IMU still runs (sends then fail with -SINS_EIO). */
    st.can_ok = can_init() == SINS_OK;
    clkin_init();
    spi_init();
    delay_us(1000u); /* CLKIN running before the chips are switched to it (TDK step 1) */
    chips_bring_up((1u << CHIP_A) | (1u << CHIP_B), 0u);
    hal_watchdog_kick();
    st.b_was_up = chip_up[CHIP_B] != 0u;
    if (chip_up[CHIP_A] == 0u) {
        st.init_rc = -SINS_EIO;
        return st.init_rc; /* no triads: nothing to run */
    }
    dma_init();
    exti_init();
    st.t_cyc_last = DWT_CYCCNT;
    st.init_rc = SINS_OK;
    return SINS_OK;
}

/* Re-initialise a chip from the thread: the sample chain stopped, polled
 * SPI, the chip configured and started, then both chips' signal paths
 * reset in step (the other chip too, when up: a chip restarted alone
 * would sample at an arbitrary offset from it), then the chain back.
 * Counted; the samples meanwhile are lost. Chip A's data-ready kept coming
 * while EXTI4 was masked in the NVIC: the EXTI latched it (PR) and so did
 * the NVIC (its pending bit stays set when PR is cleared, ARMv7-M B3.4):
 * both are cleared, or a stale, mis-timed interrupt would start the chain
 * the moment EXTI4 is enabled again. */
static void chip_reinit(uint32_t chip)
{
    irq_disable(IRQ_EXTI4);
    while (st.busy != 0u) {
    }
    st.diag.reinits++;
    st.want_init[chip] = 0u;
    const uint32_t other = chip ^ 1u;
    chips_bring_up(1u << chip, chip_up[other] != 0u ? 1u << other : 0u);
    EXTI_PR = 1u << INT_A_PIN;
    NVIC_ICPR(IRQ_EXTI4 / 32u) = 1u << (IRQ_EXTI4 % 32u);
    irq_enable(IRQ_EXTI4, 0x40u);
}

int32_t hal_wait_sample(void)
{
    uint32_t t0 = st.ms;
    for (;;) {
        if (st.head != st.tail) {
            break;
        }
        for (uint32_t c = 0u; c < CHIP_N; c++) {
            if (st.want_init[c] != 0u) {
                chip_reinit(c);
                t0 = st.ms;
            }
        }
        if (st.ms - t0 > SAMPLE_TIMEOUT_MS) {
            /* chip A's data-ready stopped: a sample of read errors, then a re-init */
            if (++st.drdy_reinits > DRDY_REINITS_MAX) {
                return -SINS_EIO;
            }
            __asm__ volatile("cpsid i" ::: "memory");
            ring_push_error(ERR_CHIP_A | ERR_CHIP_B, DWT_CYCCNT);
            __asm__ volatile("cpsie i" ::: "memory");
            st.want_init[CHIP_A] = 1u;
            break;
        }
        __asm__ volatile("wfi");
    }
    __asm__ volatile("cpsid i" ::: "memory");
    const volatile stm32_sample_t *s = &ring[st.tail % RING_LEN];
    for (uint32_t i = 0u; i < SINS_SENSOR_COUNT; i++) {
        st.latched.v[i] = s->v[i];
    }
    st.latched.err = s->err;
    const uint32_t t = s->t_cyc;
    st.tail++;
    __asm__ volatile("cpsie i" ::: "memory");
    if ((st.latched.err & ERR_CHIP_A) == 0u) {
        st.drdy_reinits = 0u;
    }
    /* chip B was there at start-up and failed since: try again now and then */
    if (st.b_was_up && chip_up[CHIP_B] == 0u && ++st.b_retry >= CHIP_B_RETRY) {
        st.b_retry = 0u;
        st.want_init[CHIP_B] = 1u;
    }
    /* 64-bit microseconds from the 32-bit cycle counter (wraps every 25.6 s) */
    st.t_cyc_rem += t - st.t_cyc_last;
    st.t_cyc_last = t;
    st.t_us += st.t_cyc_rem / CYC_PER_US;
    st.t_cyc_rem %= CYC_PER_US;
    return SINS_OK;
}

uint64_t hal_time_us(void)
{
    return st.t_us;
}

/* The unlock nonce (sins_hal.h): the MCU's 96-bit device ID (RM0090 39.1),
 * the latched sample's microsecond time and k, through the mix: another
 * board, another boot or another instant give another nonce (a recorded
 * session replayed later does not unlock). */
uint32_t hal_nonce(uint32_t k)
{
    const volatile uint32_t *uid = (const volatile uint32_t *)0x1FFF7A10u;
    uint32_t h = upload_nonce_mix(k);
    for (uint32_t i = 0u; i < 3u; i++) {
        h = upload_nonce_mix(h ^ uid[i]);
    }
    h = upload_nonce_mix(h ^ (uint32_t)st.t_us);
    return upload_nonce_mix(h ^ (uint32_t)(st.t_us >> 32u));
}

int32_t hal_temp_read(sins_site_t s, int32_t *cdeg)
{
    /* chip A holds the axis sensors x, y, z, chip B the diagonal: the last
     * temperature word of each chip's FIFO (it changes slowly) */
    const uint32_t chip = (s == SINS_SITE_0) ? CHIP_B : CHIP_A;
    if ((uint32_t)s >= (uint32_t)SINS_SITE_COUNT || !st.temp_ok[chip]) {
        return -SINS_ENOENT;
    }
    *cdeg = st.temp_cdeg[chip];
    return SINS_OK;
}

void hal_output(const struct sins_output *o)
{
    (void)o; /* on the board the outputs leave as CAN frames */
}

/* ---- the board's own reports (hal_stm32f4.h) ---- */

void stm32_boot_info(stm32_boot_t *b)
{
    b->reset_flags = st.reset_flags;
    b->whoami_a = chips[CHIP_A].whoami;
    b->whoami_b = chips[CHIP_B].whoami;
    b->chip_a_up = chip_up[CHIP_A] != 0u;
    b->chip_b_up = chip_up[CHIP_B] != 0u;
    b->can_ok = st.can_ok;
    b->init_rc = st.init_rc;
}

void stm32_diag(stm32_diag_t *d)
{
    *d = st.diag;
    const uint32_t esr = CAN_ESR;
    d->tec = (uint8_t)((esr >> CAN_ESR_TEC_SHIFT) & 0xFFu);
    d->rec = (uint8_t)((esr >> CAN_ESR_REC_SHIFT) & 0xFFu);
    d->bus_off = (esr & CAN_ESR_BOFF) != 0u;
    d->temp_cdeg[0] = st.temp_cdeg[CHIP_A];
    d->temp_cdeg[1] = st.temp_cdeg[CHIP_B];
}

void hal_output_interval(const struct sins_interval *iv)
{
    (void)iv; /* on the board the intervals leave as CAN frames */
}
