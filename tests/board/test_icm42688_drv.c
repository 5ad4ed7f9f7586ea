/*
 * test_icm42688_drv.c - the portable ICM-42688-P driver (hal/drivers) on
 * the host, against a fake bus: a register file with banks, WHO_AM_I, soft
 * reset and RESET_DONE, and faults to inject (a wrong WHO_AM_I, no
 * RESET_DONE, a register that does not keep its value, all ones). The FIFO
 * decoding against packets built here bit by bit from the datasheet's
 * layout (20-bit containers holding 18-bit accel in bits 19:2 and 19-bit
 * gyro in bits 19:1, sign, the invalid marker, an empty FIFO), the
 * temperature, the health checks, the lock-step bring-up calls.
 * The same driver against the full chip model runs in the board image
 * (tests/board/test_board.py).
 */
#include <stdio.h>
#include <string.h>

#include "icm42688/icm42688.h"

static int fails;
#define CHECK(c, what)                                                                            \
    do {                                                                                          \
        if (!(c)) {                                                                               \
            printf("FAIL %s (line %d)\n", what, __LINE__);                                        \
            fails++;                                                                              \
        } else {                                                                                  \
            printf("ok   %s\n", what);                                                            \
        }                                                                                         \
    } while (0)

typedef struct {
    uint8_t regs[4][128];
    uint8_t whoami;
    bool reset_done;
    int stuck_reg;  /* this bank-0 register ignores writes (-1: none) */
    bool all_ones;
    uint32_t delays_us;
} fake_t;

static int32_t fake_xfer(void *ctx, const uint8_t *tx, uint8_t *rx, uint32_t n)
{
    fake_t *f = ctx;
    const bool rd = (tx[0] & 0x80u) != 0u;
    uint8_t a = (uint8_t)(tx[0] & 0x7Fu);
    for (uint32_t i = 1u; i < n; i++, a++) {
        const uint8_t bank = f->regs[0][ICM_REG_BANK_SEL] & 3u;
        uint8_t v = 0u;
        if (rd) {
            if (a == ICM_WHO_AM_I && bank == 0u) {
                v = f->whoami;
            } else if (a == ICM_INT_STATUS && bank == 0u) {
                v = f->reset_done ? ICM_INT_RESET_DONE : 0u;
            } else {
                v = a == ICM_REG_BANK_SEL ? f->regs[0][a] : f->regs[bank][a];
            }
        } else if (a == ICM_REG_BANK_SEL) {
            f->regs[0][a] = tx[i];
        } else if (!(bank == 0u && (int)a == f->stuck_reg)) {
            f->regs[bank][a] = tx[i];
        }
        if (rx != NULL) {
            rx[i] = f->all_ones ? 0xFFu : v;
        }
    }
    if (rx != NULL) {
        rx[0] = f->all_ones ? 0xFFu : 0u;
    }
    return SINS_OK;
}

static void fake_delay(void *ctx, uint32_t us)
{
    ((fake_t *)ctx)->delays_us += us;
}

static const icm_bus_ops_t fake_ops = {fake_xfer, fake_delay};

static int32_t init_with(fake_t *f, icm_dev_t *d, bool clkin)
{
    icm_cfg_t cfg;
    icm_cfg_default(&cfg, clkin);
    const icm_bus_t bus = {&fake_ops, f};
    icm_bind(d, &bus, &cfg);
    return icm_init(d);
}

static void fake_default(fake_t *f)
{
    memset(f, 0, sizeof *f);
    f->whoami = ICM_WHO_AM_I_VALUE;
    f->reset_done = true;
    f->stuck_reg = -1;
    f->regs[1][ICM_B1_GYRO_CONFIG_STATIC2] = 0xA0u;
    f->regs[0][ICM_INTF_CONFIG1] = 0x91u;
}

/* One packet 4 with the given 20-bit container values (raw, as the chip sends them). */
static void put_pkt(uint8_t *p, const int32_t a[3], const int32_t g[3], int16_t temp, uint16_t ts)
{
    p[0] = 0x78u;
    for (uint32_t j = 0u; j < 3u; j++) {
        const uint32_t ua = (uint32_t)a[j] & 0xFFFFFu;
        const uint32_t ug = (uint32_t)g[j] & 0xFFFFFu;
        p[1u + 2u * j] = (uint8_t)(ua >> 12);
        p[2u + 2u * j] = (uint8_t)(ua >> 4);
        p[7u + 2u * j] = (uint8_t)(ug >> 12);
        p[8u + 2u * j] = (uint8_t)(ug >> 4);
        p[17u + j] = (uint8_t)(((ua & 0xFu) << 4) | (ug & 0xFu));
    }
    p[13] = (uint8_t)((uint16_t)temp >> 8);
    p[14] = (uint8_t)((uint16_t)temp & 0xFFu);
    p[15] = (uint8_t)(ts >> 8);
    p[16] = (uint8_t)(ts & 0xFFu);
}

int main(void)
{
    fake_t f;
    icm_dev_t d;

    fake_default(&f);
    CHECK(init_with(&f, &d, true) == SINS_OK && d.up, "init: up");
    CHECK(f.regs[0][ICM_INTF_CONFIG1] == 0x55u,
          "init: AFSR off (INTF_CONFIG1[7:6] = 01), RTC mode, PLL clock, reserved bit 4 of the reset value 0x91 kept");
    CHECK(f.regs[0][ICM_SIGNAL_PATH_RESET] == 0x0Au, "init: SIGNAL_PATH_RESET ABORT_AND_RESET | FIFO_FLUSH last");
    fake_default(&f);
    f.regs[0][ICM_INTF_CONFIG1] = 0x99u; /* another reserved bit set on this chip */
    CHECK(init_with(&f, &d, false) == SINS_OK && f.regs[0][ICM_INTF_CONFIG1] == 0x59u && d.expect[1] == 0x59u,
          "init: INTF_CONFIG1 read-modify-write keeps every bit it does not own (bit 3 too), checked as read");
    fake_default(&f);
    f.regs[1][ICM_B1_GYRO_CONFIG_STATIC2] = 0xA3u; /* GYRO_AAF_DIS (bit 1) and GYRO_NF_DIS (bit 0) set */
    CHECK(init_with(&f, &d, true) == SINS_OK && f.regs[1][ICM_B1_GYRO_CONFIG_STATIC2] == 0xA0u,
          "init: GYRO_CONFIG_STATIC2 bit 1 GYRO_AAF_DIS and bit 0 GYRO_NF_DIS cleared, bits 7:2 kept");
    {
        fake_t fa;
        fake_t fb;
        icm_dev_t da;
        icm_dev_t db;
        icm_cfg_t cfg;
        icm_cfg_default(&cfg, true);
        fake_default(&fa);
        fake_default(&fb);
        const icm_bus_t ba = {&fake_ops, &fa};
        const icm_bus_t bb = {&fake_ops, &fb};
        icm_bind(&da, &ba, &cfg);
        icm_bind(&db, &bb, &cfg);
        const bool conf = icm_configure(&da) == SINS_OK && icm_configure(&db) == SINS_OK;
        CHECK(conf && fa.regs[0][ICM_PWR_MGMT0] == 0u && fb.regs[0][ICM_PWR_MGMT0] == 0u && !da.up,
              "lock-step: icm_configure leaves the sensors off (both configured in sleep)");
        CHECK(icm_start(&db) == SINS_OK && icm_start(&da) == SINS_OK && fa.regs[0][ICM_PWR_MGMT0] == 0x0Fu &&
                  fb.regs[0][ICM_PWR_MGMT0] == 0x0Fu,
              "lock-step: icm_start turns both on, low-noise");
        CHECK(icm_align(&db) == SINS_OK && icm_align(&da) == SINS_OK && da.up && db.up &&
                  fa.regs[0][ICM_SIGNAL_PATH_RESET] == 0x0Au,
              "lock-step: icm_align resets both signal paths (ABORT_AND_RESET) and marks them up");
    }
    fake_default(&f);
    CHECK(init_with(&f, &d, true) == SINS_OK, "init: again");
    CHECK(f.regs[0][ICM_FIFO_CONFIG1] == 0x17u && f.regs[0][ICM_FIFO_CONFIG] == 0x40u,
          "init: FIFO in stream mode, 20-bit packets with temperature");
    CHECK(f.regs[0][ICM_GYRO_CONFIG0] == 0x06u && f.regs[0][ICM_ACCEL_CONFIG0] == 0x06u,
          "init: +-2000 dps, +-16 g, 1 kHz");
    CHECK(f.regs[0][ICM_PWR_MGMT0] == 0x0Fu && f.regs[0][ICM_INT_SOURCE0] == 0x08u &&
              f.regs[0][ICM_INT_CONFIG] == 0x03u && f.regs[0][ICM_INT_CONFIG1] == 0x00u,
          "init: both low-noise, data ready on INT1 push-pull active high, INT_ASYNC_RESET 0");
    CHECK((f.regs[1][ICM_B1_GYRO_CONFIG_STATIC2] & 3u) == 0u && f.regs[1][ICM_B1_GYRO_CONFIG_STATIC3] == 6u &&
              f.regs[1][ICM_B1_GYRO_CONFIG_STATIC4] == 36u && f.regs[1][ICM_B1_GYRO_CONFIG_STATIC5] == 0xA0u,
          "init: gyro anti-alias filter at 258 Hz (DELT 6, DELTSQR 36, BITSHIFT 10)");
    CHECK(f.regs[2][ICM_B2_ACCEL_CONFIG_STATIC2] == 12u && f.regs[2][ICM_B2_ACCEL_CONFIG_STATIC3] == 36u &&
              f.regs[2][ICM_B2_ACCEL_CONFIG_STATIC4] == 0xA0u,
          "init: accel anti-alias filter at 258 Hz");
    CHECK(((f.regs[1][ICM_B1_INTF_CONFIG5] >> 1) & 3u) == 2u, "init: pin 9 is CLKIN");
    CHECK(f.regs[0][ICM_REG_BANK_SEL] == 0u, "init: back in bank 0");
    CHECK(f.delays_us >= 31000u, "init: 1 ms after the reset, 30 ms gyro start-up");

    fake_default(&f);
    f.whoami = 0x12u;
    CHECK(init_with(&f, &d, true) == -SINS_ENOENT && d.whoami == 0x12u && !d.up,
          "init: a wrong WHO_AM_I is -SINS_ENOENT, the value kept for the boot report");
    fake_default(&f);
    f.reset_done = false;
    CHECK(init_with(&f, &d, true) == -SINS_EIO && !d.up, "init: RESET_DONE missing is -SINS_EIO");
    fake_default(&f);
    f.stuck_reg = ICM_GYRO_CONFIG0;
    CHECK(init_with(&f, &d, true) == -SINS_EIO, "init: a register that does not read back is -SINS_EIO");
    fake_default(&f);
    f.all_ones = true;
    CHECK(init_with(&f, &d, true) == -SINS_ENOENT && d.whoami == 0xFFu, "init: a bus reading all ones");

    /* FIFO decoding */
    uint8_t rx[ICM_FIFO_XFER_LEN];
    memset(rx, 0, sizeof rx);
    /* containers as the datasheet lays them out: accel count << 2, gyro count << 1 */
    const int32_t a0[3] = {131071 * 4, -131071 * 4, 8192 * 4};
    const int32_t g0[3] = {-1 * 2, 131 * 2, -262143 * 2};
    const int32_t a1[3] = {1 * 4, -2 * 4, 3 * 4};
    const int32_t g1[3] = {0, 7 * 2, -7 * 2};
    rx[1] = 0x08u;
    rx[2] = 0u;
    rx[3] = (uint8_t)(2u * ICM_PKT_LEN);
    put_pkt(&rx[4], a0, g0, 0, 1000u);
    put_pkt(&rx[4u + ICM_PKT_LEN], a1, g1, 1325, 2000u);
    icm_sample_t s[ICM_FIFO_PKTS];
    uint32_t backlog = 99u;
    uint8_t is = 0u;
    int32_t n = icm_fifo_decode(rx, s, &backlog, &is);
    CHECK(n == 2 && backlog == 0u && is == 0x08u, "FIFO: two packets, no backlog");
    CHECK(s[0].accel[0] == 131071 && s[0].accel[1] == -131071 && s[0].accel[2] == 8192 &&
              s[0].gyro[0] == -1 && s[0].gyro[1] == 131 && s[0].gyro[2] == -262143,
          "FIFO: 18-bit accel (bits 19:2) and 19-bit gyro (bits 19:1): full scale, 1 g = 8192, 1 dps = 131, sign");
    CHECK(s[1].accel[1] == -2 && s[1].gyro[2] == -7 && s[1].tmst == 2000u, "FIFO: the second packet");
    CHECK(s[0].temp_cdeg == 2500 && s[1].temp_cdeg == 3500, "FIFO: temperature 25.00 C and 35.00 C (1325 / 132.48 + 25)");
    rx[3] = (uint8_t)(5u * ICM_PKT_LEN);
    n = icm_fifo_decode(rx, s, &backlog, &is);
    CHECK(n == 2 && backlog == 3u * ICM_PKT_LEN, "FIFO: five packets waiting: two read, a backlog of three");
    rx[3] = 0u;
    n = icm_fifo_decode(rx, s, &backlog, &is);
    CHECK(n == 0, "FIFO: empty");
    rx[3] = 7u;
    CHECK(icm_fifo_decode(rx, s, &backlog, &is) == -SINS_EIO, "FIFO: a count not of whole packets");
    memset(rx, 0xFF, sizeof rx);
    CHECK(icm_fifo_decode(rx, s, &backlog, &is) == -SINS_EIO, "FIFO: all ones (no chip)");
    memset(rx, 0, sizeof rx);
    rx[3] = ICM_PKT_LEN;
    const int32_t bad[3] = {ICM_PKT_INVALID, 0, 0};
    put_pkt(&rx[4], bad, g0, 0, 0u);
    CHECK(icm_fifo_decode(rx, s, &backlog, &is) == -SINS_EIO, "FIFO: the invalid-sample marker -524288");
    const int32_t badg[3] = {0, ICM_PKT_INVALID, 0};
    put_pkt(&rx[4], a1, badg, 0, 0u);
    CHECK(icm_fifo_decode(rx, s, &backlog, &is) == -SINS_EIO, "FIFO: the invalid-sample marker on a gyro axis");
    const int32_t amin[3] = {-524284, 0, 0};
    const int32_t gmin[3] = {-524286, 0, 0};
    put_pkt(&rx[4], amin, gmin, 0, 0u);
    CHECK(icm_fifo_decode(rx, s, &backlog, &is) == 1 && s[0].accel[0] == -131071 && s[0].gyro[0] == -262143,
          "FIFO: the most negative valid containers are counts, not the marker");
    rx[4] = 0x68u;
    CHECK(icm_fifo_decode(rx, s, &backlog, &is) == -SINS_EIO, "FIFO: a 16-bit packet header where 20-bit is configured");
    CHECK(icm_temp_cdeg(-1325) == 1500 && icm_temp_cdeg(1) == 2501, "temperature: rounding both ways");

    /* health checks */
    fake_default(&f);
    (void)init_with(&f, &d, true);
    uint32_t asked = 0u;
    for (uint32_t k = 0u; k < 3u * ICM_N_CHECKED; k++) {
        uint8_t tx[2];
        uint8_t idx = 0u;
        icm_check_next(&d, tx, &idx);
        uint8_t rxb[2] = {0u, 0u};
        (void)fake_xfer(&f, tx, rxb, 2u);
        asked += (uint32_t)icm_check_result(&d, idx, rxb[1]);
    }
    CHECK(asked == 0u, "checks: a healthy chip passes every register, three rounds");
    f.regs[0][ICM_PWR_MGMT0] = 0u; /* the chip reset itself: sensors off */
    uint32_t first = 0u;
    for (uint32_t k = 0u; k < 3u * ICM_N_CHECKED && first == 0u; k++) {
        uint8_t tx[2];
        uint8_t idx = 0u;
        icm_check_next(&d, tx, &idx);
        uint8_t rxb[2] = {0u, 0u};
        (void)fake_xfer(&f, tx, rxb, 2u);
        if (icm_check_result(&d, idx, rxb[1]) != 0) {
            first = k + 1u;
        }
    }
    CHECK(first > 0u && first <= 3u * ICM_N_CHECKED, "checks: one register lost asks for a re-init within three rounds");
    CHECK(icm_note_read(&d, false) == 0 && icm_note_read(&d, false) == 0 && icm_note_read(&d, false) == 1,
          "reads: three bad FIFO reads in a row ask for a re-init");
    CHECK(icm_note_read(&d, true) == 0 && icm_note_read(&d, false) == 0, "reads: a good read clears the count");

    printf("%d failed\n", fails);
    return fails != 0 ? 1 : 0;
}
