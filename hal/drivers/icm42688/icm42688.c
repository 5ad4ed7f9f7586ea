/*
 * icm42688.c - the ICM-42688-P driver (see icm42688.h). Portable C11,
 * integer only, no allocation.
 */
#include "icm42688.h"

#define ICM_SOFT_RESET 0x01u
#define ICM_FIFO_FLUSH 0x02u
#define ICM_BANK(n) ((uint8_t)(n))

/* Bank 0 configuration, in the order written. */
#define ICM_INTF_CONFIG0_VAL 0x33u /* big-endian count and data, I2C off */
#define ICM_AFSR_OFF 0x40u         /* INTF_CONFIG1[7:6] = 01: adaptive full scale range off */
#define ICM_AFSR_MASK 0xC0u
#define ICM_RTC_MODE 0x04u
#define ICM_CLKSEL_MASK 0x03u
#define ICM_CLKSEL_PLL 0x01u
/* INTF_CONFIG1 reset value 0x91 (AFSR 10, bit 4 reserved set, CLKSEL 01):
 * the driver changes AFSR, RTC_MODE and CLKSEL and keeps the other bits
 * (read-modify-write as ArduPilot's Invensensev3 does: (v & 0x3F) | 0x40). */
#define ICM_INTF_CONFIG1_RESET 0x91u
#define ICM_INTF_CONFIG1_OWN (ICM_AFSR_MASK | ICM_RTC_MODE | ICM_CLKSEL_MASK)
#define ICM_GYRO_AAF_DIS 0x02u /* GYRO_CONFIG_STATIC2 bit 1 */
#define ICM_GYRO_NF_DIS 0x01u  /* GYRO_CONFIG_STATIC2 bit 0 */
#define ICM_INT_CONFIG_VAL 0x03u   /* INT1 push-pull, active high, pulsed */
#define ICM_INT_CONFIG1_VAL 0x00u  /* INT_ASYNC_RESET 0 (the datasheet requires it) */
#define ICM_INT_SOURCE0_VAL 0x08u  /* UI_DRDY_INT1_EN */
#define ICM_FIFO_CONFIG1_VAL 0x17u /* HIRES, TEMP, GYRO, ACCEL */
#define ICM_FIFO_RESUME_PARTIAL_RD 0x40u
#define ICM_FIFO_CONFIG_VAL 0x40u  /* stream-to-FIFO */
#define ICM_PIN9_CLKIN 0x04u       /* INTF_CONFIG5[2:1] = 10 */

/* The checked registers: bank 0, in the order of dev->expect. */
static const uint8_t icm_checked[ICM_N_CHECKED] = {
    ICM_INTF_CONFIG0, ICM_INTF_CONFIG1, ICM_INT_CONFIG,   ICM_INT_CONFIG1, ICM_INT_SOURCE0,
    ICM_FIFO_CONFIG1, ICM_FIFO_CONFIG,  ICM_GYRO_CONFIG0, ICM_ACCEL_CONFIG0, ICM_PWR_MGMT0,
};

void icm_cfg_default(icm_cfg_t *cfg, bool clkin)
{
    cfg->clkin = clkin;
    cfg->odr = 6u; /* 1 kHz */
    cfg->aaf_delt = 6u;
    cfg->aaf_deltsqr = 36u;
    cfg->aaf_bitshift = 10u;
    cfg->partial_rd = false;
}

void icm_bind(icm_dev_t *d, const icm_bus_t *bus, const icm_cfg_t *cfg)
{
    d->bus = *bus;
    d->cfg = *cfg;
    d->whoami = 0u;
    d->int_status = 0u;
    d->check_idx = 0u;
    d->check_fails = 0u;
    d->good_run = 0u;
    d->read_fails = 0u;
    d->up = false;
    const uint8_t odr = (uint8_t)(cfg->odr & 0x0Fu);
    const uint8_t v[ICM_N_CHECKED] = {
        ICM_INTF_CONFIG0_VAL,
        /* the reserved bits as after reset; icm_configure keeps what the chip has */
        (uint8_t)((ICM_INTF_CONFIG1_RESET & (uint8_t)~ICM_INTF_CONFIG1_OWN) | ICM_AFSR_OFF |
                  (cfg->clkin ? ICM_RTC_MODE : 0u) | ICM_CLKSEL_PLL),
        ICM_INT_CONFIG_VAL,
        ICM_INT_CONFIG1_VAL,
        ICM_INT_SOURCE0_VAL,
        (uint8_t)(ICM_FIFO_CONFIG1_VAL | (cfg->partial_rd ? ICM_FIFO_RESUME_PARTIAL_RD : 0u)),
        ICM_FIFO_CONFIG_VAL,
        odr, /* GYRO_FS_SEL 000: +-2000 dps */
        odr, /* ACCEL_FS_SEL 000: +-16 g */
        ICM_PWR_MGMT0_ON,
    };
    for (uint32_t i = 0u; i < ICM_N_CHECKED; i++) {
        d->expect[i] = v[i];
    }
}

int32_t icm_read_reg(const icm_dev_t *d, uint8_t reg, uint8_t *val)
{
    const uint8_t tx[2] = {(uint8_t)(reg | ICM_READ), 0u};
    uint8_t rx[2] = {0u, 0u};
    const int32_t rc = d->bus.ops->xfer(d->bus.ctx, tx, rx, 2u);
    *val = rx[1];
    return rc;
}

int32_t icm_write_reg(const icm_dev_t *d, uint8_t reg, uint8_t val)
{
    const uint8_t tx[2] = {(uint8_t)(reg & 0x7Fu), val};
    return d->bus.ops->xfer(d->bus.ctx, tx, NULL, 2u);
}

/* Write and read back; -SINS_EIO on a mismatch. */
static int32_t icm_set(const icm_dev_t *d, uint8_t reg, uint8_t val)
{
    uint8_t got = 0u;
    if (icm_write_reg(d, reg, val) < 0 || icm_read_reg(d, reg, &got) < 0 || got != val) {
        return -SINS_EIO;
    }
    return SINS_OK;
}

/* Read-modify-write of the bits in mask; checked. */
static int32_t icm_set_bits(const icm_dev_t *d, uint8_t reg, uint8_t mask, uint8_t val)
{
    uint8_t cur = 0u;
    if (icm_read_reg(d, reg, &cur) < 0) {
        return -SINS_EIO;
    }
    return icm_set(d, reg, (uint8_t)((cur & (uint8_t)~mask) | (val & mask)));
}

static int32_t icm_bank(const icm_dev_t *d, uint8_t bank)
{
    return icm_set(d, ICM_REG_BANK_SEL, ICM_BANK(bank));
}

/* Banks 1 and 2: the anti-alias filters, CLKIN. */
static int32_t icm_init_banks(const icm_dev_t *d)
{
    const icm_cfg_t *c = &d->cfg;
    const uint8_t dsq_lo = (uint8_t)(c->aaf_deltsqr & 0xFFu);
    const uint8_t shift_hi = (uint8_t)(((uint32_t)c->aaf_bitshift << 4) | ((c->aaf_deltsqr >> 8) & 0x0Fu));
    int32_t rc = icm_bank(d, 1u);
    rc = rc < 0 ? rc : icm_set_bits(d, ICM_B1_GYRO_CONFIG_STATIC2, ICM_GYRO_AAF_DIS | ICM_GYRO_NF_DIS,
                                    0x00u); /* AAF and notch on */
    rc = rc < 0 ? rc : icm_set_bits(d, ICM_B1_GYRO_CONFIG_STATIC3, 0x3Fu, c->aaf_delt);
    rc = rc < 0 ? rc : icm_set(d, ICM_B1_GYRO_CONFIG_STATIC4, dsq_lo);
    rc = rc < 0 ? rc : icm_set(d, ICM_B1_GYRO_CONFIG_STATIC5, shift_hi);
    if (c->clkin) {
        rc = rc < 0 ? rc : icm_set_bits(d, ICM_B1_INTF_CONFIG5, 0x06u, ICM_PIN9_CLKIN);
    }
    rc = rc < 0 ? rc : icm_bank(d, 2u);
    rc = rc < 0 ? rc : icm_set_bits(d, ICM_B2_ACCEL_CONFIG_STATIC2, 0x7Fu, (uint8_t)(c->aaf_delt << 1));
    rc = rc < 0 ? rc : icm_set(d, ICM_B2_ACCEL_CONFIG_STATIC3, dsq_lo);
    rc = rc < 0 ? rc : icm_set(d, ICM_B2_ACCEL_CONFIG_STATIC4, shift_hi);
    rc = rc < 0 ? rc : icm_bank(d, 0u);
    return rc;
}

int32_t icm_configure(icm_dev_t *d)
{
    d->up = false;
    d->check_fails = 0u;
    d->good_run = 0u;
    d->read_fails = 0u;
    d->check_idx = 0u;
    (void)icm_write_reg(d, ICM_REG_BANK_SEL, 0u);
    if (icm_write_reg(d, ICM_DEVICE_CONFIG, ICM_SOFT_RESET) < 0) {
        return -SINS_EIO;
    }
    d->bus.ops->delay_us(d->bus.ctx, 1000u); /* datasheet: 1 ms after a soft reset */
    if (icm_read_reg(d, ICM_WHO_AM_I, &d->whoami) < 0) {
        return -SINS_EIO;
    }
    if (d->whoami != ICM_WHO_AM_I_VALUE) {
        return -SINS_ENOENT;
    }
    if (icm_read_reg(d, ICM_INT_STATUS, &d->int_status) < 0 ||
        (d->int_status & ICM_INT_RESET_DONE) == 0u) {
        return -SINS_EIO; /* the reset did not complete */
    }
    /* the sensors stay off while configuring: PWR_MGMT0 resets to 0 */
    int32_t rc = icm_init_banks(d);
    /* bank 0 in the order of icm_checked, PWR_MGMT0 (the last) left to icm_start;
     * INTF_CONFIG1 read-modify-write of the bits the driver owns */
    for (uint32_t i = 0u; i + 1u < ICM_N_CHECKED && rc >= 0; i++) {
        const uint8_t mask = icm_checked[i] == ICM_INTF_CONFIG1 ? ICM_INTF_CONFIG1_OWN : 0xFFu;
        rc = icm_set_bits(d, icm_checked[i], mask, d->expect[i]);
    }
    /* the reserved bits as this chip has them, for the health checks */
    rc = rc < 0 ? rc : icm_read_reg(d, ICM_INTF_CONFIG1, &d->expect[ICM_CHECK_INTF_CONFIG1]);
    return rc < 0 ? -SINS_EIO : SINS_OK;
}

int32_t icm_start(const icm_dev_t *d)
{
    return icm_set(d, ICM_PWR_MGMT0, ICM_PWR_MGMT0_ON) < 0 ? -SINS_EIO : SINS_OK;
}

int32_t icm_align(icm_dev_t *d)
{
    if (icm_write_reg(d, ICM_SIGNAL_PATH_RESET, ICM_SIGNAL_PATH_ALIGN) < 0) {
        return -SINS_EIO;
    }
    d->up = true;
    return SINS_OK;
}

int32_t icm_init(icm_dev_t *d)
{
    int32_t rc = icm_configure(d);
    if (rc < 0) {
        return rc;
    }
    if (icm_start(d) < 0) {
        return -SINS_EIO;
    }
    d->bus.ops->delay_us(d->bus.ctx, ICM_GYRO_STARTUP_US);
    return icm_align(d);
}

void icm_fifo_cmd(uint8_t tx[ICM_FIFO_XFER_LEN])
{
    tx[0] = (uint8_t)(ICM_INT_STATUS | ICM_READ);
    for (uint32_t i = 1u; i < ICM_FIFO_XFER_LEN; i++) {
        tx[i] = 0u;
    }
}

int32_t icm_fifo_head(const uint8_t rx[ICM_FIFO_HEAD_LEN], uint8_t *int_status)
{
    *int_status = rx[1];
    const uint32_t count = ((uint32_t)rx[2] << 8) | rx[3];
    if (count % ICM_PKT_LEN != 0u || count > ICM_FIFO_BYTES) {
        return -SINS_EIO; /* all ones (no chip), not whole packets, beyond the FIFO */
    }
    return (int32_t)(count / ICM_PKT_LEN);
}

uint8_t icm_fifo_data_cmd(void)
{
    return (uint8_t)(ICM_FIFO_DATA | ICM_READ);
}

int32_t icm_read_lost(const icm_dev_t *d, uint16_t *lost)
{
    const uint8_t tx[3] = {(uint8_t)(ICM_FIFO_LOST_PKT0 | ICM_READ), 0u, 0u};
    uint8_t rx[3] = {0u, 0u, 0u};
    const int32_t rc = d->bus.ops->xfer(d->bus.ctx, tx, rx, 3u);
    *lost = (uint16_t)(((uint32_t)rx[2] << 8) | rx[1]);
    return rc < 0 ? -SINS_EIO : SINS_OK;
}

int32_t icm_fifo_flush(const icm_dev_t *d)
{
    return icm_write_reg(d, ICM_SIGNAL_PATH_RESET, ICM_FIFO_FLUSH) < 0 ? -SINS_EIO : SINS_OK;
}

uint32_t icm_tmst_delta(uint16_t prev, uint16_t now, uint32_t expect_us)
{
    uint32_t d = (uint32_t)(uint16_t)(now - prev);
    /* the nearest to expect_us: add wraps while that brings it closer */
    while (d + 32768u <= expect_us && d <= UINT32_MAX - 65536u) {
        d += 65536u;
    }
    return d;
}

int32_t icm_temp_cdeg(int16_t raw)
{
    /* T = raw / 132.48 + 25 C: cdeg = raw * 10000 / 13248 + 2500, rounded */
    const int32_t n = (int32_t)raw * 10000;
    const int32_t q = (n >= 0 ? n + 6624 : n - 6624) / 13248;
    return q + 2500;
}

/* The 20-bit container from its high 16 bits (big-endian at p) and the
 * nibble, sign-extended. */
static int32_t icm_20(const uint8_t *p, uint32_t nib)
{
    const uint32_t u = ((uint32_t)p[0] << 12) | ((uint32_t)p[1] << 4) | (nib & 0x0Fu);
    /* sign-extend bit 19 without a signed shift */
    return (int32_t)(u ^ 0x80000u) - (int32_t)0x80000;
}

/* A container's data bits (19:zb) as a count: an arithmetic shift right by
 * zb done as a floor division of the offset value (no signed shift); the
 * dropped bits are 0 on a working chip. */
static int32_t icm_drop(int32_t v20, uint32_t zb)
{
    const uint32_t off = (uint32_t)(v20 + (int32_t)0x80000); /* 0 .. 2^20 - 1 */
    return (int32_t)(off >> zb) - (int32_t)(0x80000u >> zb);
}

int32_t icm_pkt_decode(const uint8_t *p, icm_sample_t *s)
{
    if ((p[0] & 0x80u) != 0u) {
        return 0; /* HEADER_MSG: FIFO empty */
    }
    if ((p[0] & ICM_PKT_HEADER_MASK) != ICM_PKT_HEADER_OK) {
        return -SINS_EIO;
    }
    for (uint32_t j = 0u; j < 3u; j++) {
        const uint32_t ext = p[17u + j];
        const int32_t a20 = icm_20(&p[1u + 2u * j], ext >> 4);
        const int32_t g20 = icm_20(&p[7u + 2u * j], ext);
        if (a20 == ICM_PKT_INVALID || g20 == ICM_PKT_INVALID) {
            return -SINS_EIO; /* the invalid-sample marker, checked on the container */
        }
        s->accel[j] = icm_drop(a20, ICM_ACCEL_ZERO_BITS);
        s->gyro[j] = icm_drop(g20, ICM_GYRO_ZERO_BITS);
    }
    s->temp_cdeg = icm_temp_cdeg((int16_t)(uint16_t)(((uint32_t)p[13] << 8) | p[14]));
    s->tmst = (uint16_t)(((uint32_t)p[15] << 8) | p[16]);
    return 1;
}

int32_t icm_fifo_decode(const uint8_t rx[ICM_FIFO_XFER_LEN], icm_sample_t s[ICM_FIFO_PKTS],
                        uint32_t *backlog, uint8_t *int_status)
{
    *int_status = rx[1];
    *backlog = 0u;
    const uint32_t count = ((uint32_t)rx[2] << 8) | rx[3];
    if (count == 0xFFFFu || count % ICM_PKT_LEN != 0u) {
        return -SINS_EIO; /* all ones (no chip) or not whole packets */
    }
    const uint32_t avail = count / ICM_PKT_LEN;
    const uint32_t n = avail < ICM_FIFO_PKTS ? avail : ICM_FIFO_PKTS;
    /* cppcheck-suppress knownConditionTrueFalse ; it follows a caller's zeroed buffer */
    for (uint32_t k = 0u; k < n; k++) {
        if (icm_pkt_decode(&rx[4u + k * ICM_PKT_LEN], &s[k]) != 1) {
            return -SINS_EIO;
        }
    }
    *backlog = count - n * ICM_PKT_LEN;
    return (int32_t)n;
}

void icm_check_next(icm_dev_t *d, uint8_t tx[2], uint8_t *reg_index)
{
    const uint8_t i = d->check_idx;
    tx[0] = (uint8_t)(icm_checked[i] | ICM_READ);
    tx[1] = 0u;
    *reg_index = i;
    d->check_idx = (uint8_t)((i + 1u) % ICM_N_CHECKED);
}

int32_t icm_note_read(icm_dev_t *d, bool ok)
{
    if (ok) {
        d->read_fails = 0u;
        return 0;
    }
    if (d->read_fails < 255u) {
        d->read_fails++;
    }
    return d->read_fails >= ICM_CHECK_FAILS ? 1 : 0;
}

int32_t icm_check_result(icm_dev_t *d, uint8_t reg_index, uint8_t value)
{
    if (reg_index < ICM_N_CHECKED && d->expect[reg_index] == value) {
        if (d->good_run < 255u) {
            d->good_run++;
        }
        if (d->good_run >= ICM_N_CHECKED) {
            d->check_fails = 0u;
        }
        return 0;
    }
    d->good_run = 0u;
    if (d->check_fails < 255u) {
        d->check_fails++;
    }
    return d->check_fails >= ICM_CHECK_FAILS ? 1 : 0;
}
