/*
 * hal_stm32f4.c - sins_hal.h on the SINS board (STM32F405/407 at 168 MHz).
 *
 * Sensors: two ICM-42688-P on SPI1 (PA5 SCK, PA6 MISO, PA7 MOSI, AF5),
 * chip A on CS PA4 gives accel and gyro x, y, z; chip B on CS PA3 is mounted
 * with its x axis on the board diagonal and gives the diagonal accel (a0)
 * and gyro (g0) (docs/mcu.md). Chip A's INT1 (PC4, EXTI4) marks a sample:
 * the EXTI ISR starts a DMA burst read of chip A (DMA2 stream 0 ch 3 RX,
 * stream 3 ch 3 TX, RM0090 table 43), its completion ISR starts chip B,
 * and chip B's completion latches the eight counts for hal_wait_sample.
 * CAN: bxCAN1 on PA11/PA12 (AF9) at 1 Mbit/s. FAULT PB0, STATUS PB1.
 * Store: flash sectors 2 and 3 (2 x 16 KiB at 0x08008000), one slot each.
 * Time: DWT cycle counter, 168 cycles per microsecond.
 */
#include <string.h>

#include "icm42688.h"
#include "sins/app.h"
#include "sins_hal.h"
#include "stm32f4_irq.h"
#include "stm32f4_regs.h"

#define HCLK_HZ 168000000u
#define CYC_PER_US (HCLK_HZ / 1000000u)
#define SAMPLE_TIMEOUT_MS 5u /* five periods at 1 kHz */

#define NVM_BASE 0x08008000u
#define NVM_SECTOR_SIZE 0x4000u
#define NVM_FIRST_SECTOR 2u
#define NVM_SIZE (2u * NVM_SECTOR_SIZE)

#define CAN_CMD_ID 0x110u   /* canp base 0x100 + command offset 0x10 */
#define CAN_CMD_MASK 0x7F0u /* accepts 0x110..0x11F, standard data frames */

#define CS_A_PIN 4u /* PA4 */
#define CS_B_PIN 3u /* PA3 */
#define INT_A_PIN 4u /* PC4 */

enum { CHIP_A = 0, CHIP_B = 1, CHIP_N = 2 };

typedef struct {
    uint32_t idx; /* index in the latched counts */
    uint32_t chip;
} stm32_sensor_ctx_t;

static struct {
    volatile uint32_t ms;           /* SysTick milliseconds */
    volatile uint32_t seq;          /* samples completed by the DMA ISR */
    volatile uint32_t busy;         /* a burst is in flight */
    volatile uint32_t overruns;     /* data-ready while a burst was in flight */
    volatile uint32_t dma_errors;
    volatile uint32_t cur;          /* chip of the burst in flight */
    volatile uint32_t t_cyc_pending;
    volatile int32_t pending[SINS_SENSOR_COUNT];
    uint32_t consumed;
    uint32_t t_cyc_last;
    uint32_t t_cyc_rem;
    uint64_t t_us;
    int32_t latched[SINS_SENSOR_COUNT];
    bool chip_ok[CHIP_N];
    bool can_ok;
    bool running;
} st;

static volatile uint8_t spi_tx[ICM_BURST_LEN];
static volatile uint8_t spi_rx[CHIP_N][ICM_BURST_LEN];

static const sins_board_info_t board_info = {
    .rate_hz = 1000u,
    .accel_lsb_per_g = ICM_ACCEL_LSB_PER_G,
    .gyro_lsb_per_dps = ICM_GYRO_LSB_PER_DPS,
    .g_mps2 = SINS_G_DEFAULT,
    .accel_fs_counts = ICM_FS_COUNTS,
    .gyro_fs_counts = ICM_FS_COUNTS,
};

/* ---- small helpers ---- */

static void delay_us(uint32_t us)
{
    const uint32_t t0 = DWT_CYCCNT;
    while (DWT_CYCCNT - t0 < us * CYC_PER_US) {
        IWDG_KR = IWDG_KEY_RELOAD; /* start-up waits exceed the 100 ms watchdog */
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
    /* AHB 168 MHz, APB1 42 MHz, APB2 84 MHz */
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

/* ---- SPI1 and the ICM-42688-P (polled at start-up, DMA per sample) ---- */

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

static uint8_t icm_rw(uint32_t chip, uint8_t reg, uint8_t val)
{
    cs(chip, true);
    (void)spi_byte(reg);
    const uint8_t r = spi_byte(val);
    while ((SPI1_SR & SPI_SR_BSY) != 0u) {
    }
    cs(chip, false);
    return r;
}

static bool icm_init(uint32_t chip)
{
    (void)icm_rw(chip, ICM_REG_BANK_SEL, 0u);
    (void)icm_rw(chip, ICM_DEVICE_CONFIG, ICM_SOFT_RESET);
    delay_us(2000u);
    if (icm_rw(chip, ICM_WHO_AM_I | ICM_READ, 0u) != ICM_WHO_AM_I_VALUE) {
        return false;
    }
    (void)icm_rw(chip, ICM_INT_CONFIG, ICM_INT_CONFIG_VAL);
    (void)icm_rw(chip, ICM_INT_CONFIG1, ICM_INT_CONFIG1_VAL);
    (void)icm_rw(chip, ICM_INT_SOURCE0, ICM_INT_SOURCE0_VAL);
    (void)icm_rw(chip, ICM_GYRO_CONFIG0, ICM_GYRO_CONFIG0_VAL);
    (void)icm_rw(chip, ICM_ACCEL_CONFIG0, ICM_ACCEL_CONFIG0_VAL);
    (void)icm_rw(chip, ICM_PWR_MGMT0, ICM_PWR_MGMT0_VAL);
    delay_us(50000u); /* gyro start-up, 30 ms typical */
    return icm_rw(chip, ICM_GYRO_CONFIG0 | ICM_READ, 0u) == ICM_GYRO_CONFIG0_VAL;
}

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

/* Start the burst read of one chip: RX stream first, then TX. ISR context. */
static void burst_start(uint32_t chip)
{
    st.cur = chip;
    DMA2_LIFCR = DMA_S0_ALL | DMA_S3_ALL;
    DMA_SM0AR(0u) = (uint32_t)(uintptr_t)spi_rx[chip];
    DMA_SNDTR(0u) = ICM_BURST_LEN;
    DMA_SNDTR(3u) = ICM_BURST_LEN;
    cs(chip, true);
    DMA_SCR(0u) |= DMA_SCR_EN;
    DMA_SCR(3u) |= DMA_SCR_EN;
}

static void dma_init(void)
{
    spi_tx[0] = ICM_ACCEL_DATA_X1 | ICM_READ;
    DMA_SCR(0u) = 0u;
    DMA_SCR(3u) = 0u;
    DMA_SPAR(0u) = SPI1_DR_ADDR;
    DMA_SPAR(3u) = SPI1_DR_ADDR;
    DMA_SM0AR(3u) = (uint32_t)(uintptr_t)spi_tx;
    DMA_SCR(0u) = DMA_SCR_CHSEL(3) | DMA_SCR_MINC | DMA_SCR_TCIE | (1u << 2); /* TEIE */
    DMA_SCR(3u) = DMA_SCR_CHSEL(3) | DMA_SCR_MINC | DMA_SCR_DIR_M2P;
    SPI1_CR2 = SPI_CR2_RXDMAEN | SPI_CR2_TXDMAEN;
    NVIC_IPR_BYTE(IRQ_DMA2_STREAM0) = 0x40u;
    NVIC_ISER(IRQ_DMA2_STREAM0 / 32u) = 1u << (IRQ_DMA2_STREAM0 % 32u);
}

static void exti_init(void)
{
    gpio_mode(GPIOC_BASE, INT_A_PIN, GPIO_MODE_IN, 0u);
    SYSCFG_EXTICR2 = (SYSCFG_EXTICR2 & ~0xFu) | 2u; /* EXTI4 <- port C */
    EXTI_RTSR |= 1u << INT_A_PIN;
    EXTI_PR = 1u << INT_A_PIN;
    EXTI_IMR |= 1u << INT_A_PIN;
    NVIC_IPR_BYTE(IRQ_EXTI4) = 0x40u; /* same priority as the DMA: no nesting */
    NVIC_ISER(IRQ_EXTI4 / 32u) = 1u << (IRQ_EXTI4 % 32u);
}

void stm32_exti4_handler(void)
{
    EXTI_PR = 1u << INT_A_PIN;
    if (st.busy != 0u) {
        st.overruns++;
        return;
    }
    st.busy = 1u;
    st.t_cyc_pending = DWT_CYCCNT;
    burst_start(CHIP_A);
}

void stm32_dma2_s0_handler(void)
{
    const uint32_t isr = DMA2_LISR;
    DMA2_LIFCR = DMA_S0_ALL | DMA_S3_ALL;
    while ((SPI1_SR & SPI_SR_BSY) != 0u) {
    }
    const uint32_t chip = st.cur;
    cs(chip, false);
    if ((isr & DMA_S0_TEIF) != 0u) {
        st.dma_errors++;
        st.busy = 0u;
        return;
    }
    if (chip == CHIP_A) {
        burst_start(CHIP_B);
        return;
    }
    for (uint32_t j = 0u; j < 3u; j++) {
        st.pending[SINS_SENSOR_AX + j] = icm_sample(spi_rx[CHIP_A], j);
        st.pending[SINS_SENSOR_GX + j] = icm_sample(spi_rx[CHIP_A], 3u + j);
    }
    st.pending[SINS_SENSOR_A0] = icm_sample(spi_rx[CHIP_B], 0u);
    st.pending[SINS_SENSOR_G0] = icm_sample(spi_rx[CHIP_B], 3u);
    st.seq++;
    st.busy = 0u;
}

/* ---- sensor operations ---- */

static int32_t stm32_sensor_read(void *ctx, int32_t *counts)
{
    const stm32_sensor_ctx_t *c = ctx;
    *counts = st.latched[c->idx];
    return st.chip_ok[c->chip] ? SINS_OK : -SINS_EIO;
}

static stm32_sensor_ctx_t sensor_ctx[SINS_SENSOR_COUNT] = {
    {SINS_SENSOR_AX, CHIP_A}, {SINS_SENSOR_AY, CHIP_A}, {SINS_SENSOR_AZ, CHIP_A},
    {SINS_SENSOR_A0, CHIP_B}, {SINS_SENSOR_GX, CHIP_A}, {SINS_SENSOR_GY, CHIP_A},
    {SINS_SENSOR_GZ, CHIP_A}, {SINS_SENSOR_G0, CHIP_B},
};

/* The four sensors of the quad starting at ctx's (AX or GX) in one call:
 * x, y, z on chip A, the diagonal on chip B (sins_hal.h read_quad). */
static uint32_t stm32_sensor_read_quad(void *ctx, int32_t counts[4])
{
    const stm32_sensor_ctx_t *c = ctx;
    const int32_t *v = &st.latched[c->idx];
    uint32_t err = 0u;
    counts[0] = v[0];
    counts[1] = v[1];
    counts[2] = v[2];
    counts[3] = v[3];
    if (!st.chip_ok[CHIP_A]) {
        counts[0] = 0;
        counts[1] = 0;
        counts[2] = 0;
        err = 7u;
    }
    if (!st.chip_ok[CHIP_B]) {
        counts[3] = 0;
        err |= 8u;
    }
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
    /* chip B holds only the diagonal sensors: without it they are absent */
    if ((id == SINS_SENSOR_A0 || id == SINS_SENSOR_G0) && !st.chip_ok[CHIP_B]) {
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
    CAN_FA1R |= 1u;
    CAN_FMR &= ~CAN_FMR_FINIT;
    CAN_MCR &= ~CAN_MCR_INRQ;
    n = 0u;
    while ((CAN_MSR & CAN_MSR_INAK) != 0u) {
        if (++n > 1000000u) {
            return -SINS_EIO; /* no bus: 11 recessive bits never seen */
        }
    }
    return SINS_OK;
}

static uint32_t can_word(const uint8_t *d)
{
    return (uint32_t)d[0] | ((uint32_t)d[1] << 8) | ((uint32_t)d[2] << 16) |
           ((uint32_t)d[3] << 24);
}

int32_t hal_can_send(const sins_can_frame_t *f)
{
    if (f->id > 0x7FFu || f->dlc > 8u) {
        return -SINS_EINVAL;
    }
    if (!st.can_ok) {
        return -SINS_EIO;
    }
    const uint32_t tsr = CAN_TSR;
    for (uint32_t m = 0u; m < 3u; m++) {
        if ((tsr & (CAN_TSR_TME0 << m)) != 0u) {
            CAN_TDTR(m) = f->dlc;
            CAN_TDLR(m) = can_word(&f->data[0]);
            CAN_TDHR(m) = can_word(&f->data[4]);
            CAN_TIR(m) = (f->id << 21) | CAN_TIR_TXRQ;
            return SINS_OK;
        }
    }
    return -SINS_EBUSY;
}

int32_t hal_can_recv(sins_can_frame_t *f)
{
    if (!st.can_ok || (CAN_RF0R & CAN_RF0R_FMP0) == 0u) {
        return 0;
    }
    const uint32_t rir = CAN_RI0R;
    const uint32_t lo = CAN_RDL0R;
    const uint32_t hi = CAN_RDH0R;
    f->id = rir >> 21;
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

/* ---- GPIO ---- */

void hal_gpio_write(sins_gpio_t pin, bool level)
{
    gpio_set(GPIOB_BASE, pin == SINS_GPIO_FAULT ? 0u : 1u, level);
}

/* ---- independent watchdog (RM0090 21.3): LSI 32 kHz / 32 = 1 kHz, 100 ms ---- */

static void iwdg_init(void)
{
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

/* Wait for the end of a flash operation. Runs from RAM: code fetches from
 * flash stall while it erases, so this loop can keep the watchdog fed.
 * Returns the error bits of FLASH_SR. */
__attribute__((section(".ramfunc"), noinline, long_call)) static uint32_t flash_wait(void)
{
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

int32_t hal_nvm_erase(uint32_t addr, uint32_t len)
{
    if (!nvm_range(addr, len) || addr % NVM_SECTOR_SIZE != 0u || len == 0u) {
        return -SINS_EINVAL;
    }
    flash_unlock();
    uint32_t err = 0u;
    for (uint32_t a = addr; a < addr + len && err == 0u; a += NVM_SECTOR_SIZE) {
        const uint32_t snb = NVM_FIRST_SECTOR + a / NVM_SECTOR_SIZE;
        FLASH_CR = FLASH_CR_PSIZE_X32 | FLASH_CR_SER | (snb << FLASH_CR_SNB_SHIFT);
        FLASH_CR |= FLASH_CR_STRT;
        err = flash_wait();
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
    FLASH_CR = FLASH_CR_PSIZE_X8 | FLASH_CR_PG;
    uint32_t err = 0u;
    for (uint32_t i = 0u; i < len && err == 0u; i++) {
        *(volatile uint8_t *)(uintptr_t)(NVM_BASE + addr + i) = s[i];
        err = flash_wait();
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
    int32_t rc = clock_init();
    if (rc < 0) {
        return rc;
    }
    timers_init();
    spi_init();
    st.chip_ok[CHIP_A] = icm_init(CHIP_A);
    st.chip_ok[CHIP_B] = icm_init(CHIP_B);
    hal_watchdog_kick();
    if (!st.chip_ok[CHIP_A]) {
        return -SINS_EIO; /* no triads: nothing to run */
    }
    dma_init();
    exti_init();
    /* Without CAN the IMU still runs (outputs unsent, commands unheard);
     * sends then fail with -SINS_EIO. */
    st.can_ok = can_init() == SINS_OK;
    st.t_cyc_last = DWT_CYCCNT;
    st.running = true;
    return SINS_OK;
}

int32_t hal_wait_sample(void)
{
    const uint32_t t0 = st.ms;
    while (st.seq == st.consumed) {
        if (st.ms - t0 > SAMPLE_TIMEOUT_MS) {
            return -SINS_EIO;
        }
        __asm__ volatile("wfi");
    }
    __asm__ volatile("cpsid i" ::: "memory");
    for (uint32_t i = 0u; i < SINS_SENSOR_COUNT; i++) {
        st.latched[i] = st.pending[i];
    }
    const uint32_t t = st.t_cyc_pending;
    st.consumed = st.seq;
    __asm__ volatile("cpsie i" ::: "memory");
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

int32_t hal_temp_read(sins_site_t s, int32_t *cdeg)
{
    (void)s;
    (void)cdeg;
    return -SINS_ENOENT; /* the chips' temperature: the FIFO rework (docs/board.md) */
}

void hal_output(const struct sins_output *o)
{
    (void)o; /* on the board the outputs leave as CAN frames */
}

void hal_output_interval(const struct sins_interval *iv)
{
    (void)iv; /* on the board the intervals leave as CAN frames */
}
