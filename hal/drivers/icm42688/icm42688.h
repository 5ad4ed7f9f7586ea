/*
 * icm42688.h - portable driver of the TDK InvenSense ICM-42688-P 6-axis
 * IMU (datasheet DS-000347 rev 1.8): reset and configuration, FIFO packet
 * decoding (20-bit high-resolution data and temperature), register health
 * checks. Written once, used by every target: the board (hal/mcu/stm32f4:
 * SPI1 polled at start-up, DMA per sample) and Linux (spidev).
 *
 * The transport is a const table of operations plus a context (icm_bus_t):
 * a full-duplex transfer with chip select held for its whole length, and a
 * delay. Data-ready is the target's business (EXTI, a GPIO line); per sample
 * the target moves the bytes of icm_fifo_cmd() however it likes (DMA) and
 * hands what came back to icm_fifo_decode().
 *
 * Board configuration (icm_cfg_default): FIFO in stream mode with packet 4
 * (20-byte high-resolution packet: 20-bit containers, 16-bit temperature,
 * timestamp), accel +-16 g, gyro +-2000 dps, both 1 kHz low-noise,
 * anti-alias filter at 258 Hz (DELT 6, DELTSQR 36, BITSHIFT 10, datasheet
 * 5.3), AFSR off (INTF_CONFIG1[7:6] = 01, the other bits kept), INT1
 * push-pull active high pulsed on data ready, optional RTC mode with a
 * clock of 31-50 kHz on CLKIN (pin 9).
 *
 * The 20-bit container holds 18 bits of accel data (bits 19:2, bits 1:0
 * zero) and 19 bits of gyro data (bits 19:1, bit 0 zero): datasheet front
 * page ("19-bits of gyroscope data and 18-bits of accelerometer data"); PX4
 * icm42688p divides by 4 and 2, ArduPilot Invensensev3 scales the raw value
 * by 524288/16 and 524288/2000. The decoder drops the zero bits: native
 * counts are 8192 LSB/g (full scale 131071, +-16 g) and 131 LSB/dps (full
 * scale 262143, +-2000 dps), shared INTERFACES.md section 8.
 *
 * Two chips on one CLKIN share the clock, not the sampling instant (TDK FAQ
 * "How to Synchronize both Frequency and Phase of ICM-4268x devices using
 * External Clock sources"): the caller brings them up in lock-step with
 * icm_configure (both, sensors off), icm_start (both, back to back) and
 * icm_align (SIGNAL_PATH_RESET on both, back to back); icm_init does the
 * three for a single chip.
 *
 * No allocation; caller-owned icm_dev_t; every function O(1) but icm_init
 * (about 40 transfers and ~35 ms of delays). Errors: -SINS_EIO (bus, a
 * register that does not read back, RESET_DONE missing), -SINS_ENOENT
 * (WHO_AM_I wrong). Integer only.
 */
#ifndef SINS_ICM42688_H
#define SINS_ICM42688_H

#include "sins/sins_types.h"

/* ---- register map (user bank 0 unless named) ---- */
#define ICM_DEVICE_CONFIG 0x11u /* bit 0: SOFT_RESET_CONFIG */
#define ICM_INT_CONFIG 0x14u
#define ICM_FIFO_CONFIG 0x16u /* [7:6] FIFO_MODE: 01 stream */
#define ICM_INT_STATUS 0x2Du  /* read clears; bit 4 RESET_DONE, 3 DATA_RDY, 1 FIFO_FULL */
#define ICM_FIFO_COUNTH 0x2Eu
#define ICM_FIFO_DATA 0x30u
#define ICM_SIGNAL_PATH_RESET 0x4Bu /* bit 3: ABORT_AND_RESET, bit 1: FIFO_FLUSH */
#define ICM_INTF_CONFIG0 0x4Cu
#define ICM_INTF_CONFIG1 0x4Du /* [7:6] AFSR, bit 4 reserved (1), bit 2 RTC_MODE, [1:0] CLKSEL; reset 0x91 */
#define ICM_PWR_MGMT0 0x4Eu
#define ICM_GYRO_CONFIG0 0x4Fu
#define ICM_ACCEL_CONFIG0 0x50u
#define ICM_FIFO_CONFIG1 0x5Fu
#define ICM_INT_CONFIG1 0x64u
#define ICM_INT_SOURCE0 0x65u
#define ICM_FIFO_LOST_PKT0 0x6Cu /* packets lost to a full FIFO, low byte; 0x6D high byte */
#define ICM_WHO_AM_I 0x75u
#define ICM_REG_BANK_SEL 0x76u
#define ICM_B1_GYRO_CONFIG_STATIC2 0x0Bu /* bank 1; bit 1 GYRO_AAF_DIS, bit 0 GYRO_NF_DIS (PX4 register map) */
#define ICM_B1_GYRO_CONFIG_STATIC3 0x0Cu /* GYRO_AAF_DELT */
#define ICM_B1_GYRO_CONFIG_STATIC4 0x0Du /* GYRO_AAF_DELTSQR[7:0] */
#define ICM_B1_GYRO_CONFIG_STATIC5 0x0Eu /* [7:4] BITSHIFT, [3:0] DELTSQR[11:8] */
#define ICM_B1_INTF_CONFIG5 0x7Bu        /* [2:1] PIN9_FUNCTION: 10 CLKIN */
#define ICM_B2_ACCEL_CONFIG_STATIC2 0x03u /* bank 2; [6:1] ACCEL_AAF_DELT, bit 0 AAF_DIS */
#define ICM_B2_ACCEL_CONFIG_STATIC3 0x04u
#define ICM_B2_ACCEL_CONFIG_STATIC4 0x05u

#define ICM_READ 0x80u
#define ICM_WHO_AM_I_VALUE 0x47u
#define ICM_INT_RESET_DONE 0x10u
#define ICM_INT_FIFO_FULL 0x02u

/* ---- native units of the board configuration (after the zero bits are dropped) ---- */
#define ICM_ACCEL_LSB_PER_G 8192.0
#define ICM_GYRO_LSB_PER_DPS 131.0
#define ICM_ACCEL_FS_COUNTS 131071 /* 18-bit accel: +-16 g */
#define ICM_GYRO_FS_COUNTS 262143  /* 19-bit gyro: +-2000 dps */
#define ICM_ACCEL_ZERO_BITS 2u     /* container bits 1:0 always 0 */
#define ICM_GYRO_ZERO_BITS 1u      /* container bit 0 always 0 */

/* ---- RTC mode: the output data rate follows CLKIN ----
 * The ODR codes name the rates for a 32 kHz reference; on CLKIN the chip
 * derives them from the clock it is given: ODR = nominal * f_CLKIN / 32000
 * (code 6: f_CLKIN / 32). Confirmed by Betaflight's icm426xx driver
 * (ICM426XX_CLKIN_FREQ 32000) and SlimeVR's ICM-42688 driver ("ODR is
 * scaled by clock_rate/clock_reference", reference 32000 Hz); CLKIN range
 * 31-50 kHz (TDK FAQ above). The sample period in nanoseconds for a CLKIN
 * of clk_num / clk_den Hz at code 6: 32 clock periods. */
#define ICM_RTC_REF_HZ 32000u
#define ICM_RTC_CLKS_PER_SAMPLE 32u /* code 6 (1 kHz at the reference) */

/* FIFO packet 4: header, accel x y z (16 high bits), gyro x y z, temperature
 * (int16, T = raw / 132.48 + 25 C), timestamp (u16), then one byte per axis
 * holding the low 4 bits of accel [7:4] and gyro [3:0]. */
#define ICM_PKT_LEN 20u
#define ICM_PKT_HEADER_MASK 0xF0u
#define ICM_PKT_HEADER_OK 0x70u /* HEADER_MSG 0, ACCEL 1, GYRO 1, 20-bit 1 */
#define ICM_PKT_INVALID (-524288) /* the 20-bit value of an invalid sample */

/* The per-sample read: one transfer from INT_STATUS: the command byte,
 * INT_STATUS, FIFO_COUNTH, FIFO_COUNTL (bytes, big-endian), then up to
 * ICM_FIFO_PKTS packets from FIFO_DATA (the address stops there). */
#define ICM_FIFO_PKTS 2u
#define ICM_FIFO_XFER_LEN (4u + ICM_FIFO_PKTS * ICM_PKT_LEN)

/* The whole FIFO (a reader that takes every packet, e.g. Linux): 2 KiB,
 * 102 packets; the head of a read is the command byte, INT_STATUS and the
 * count (ICM_FIFO_HEAD_LEN bytes); a burst from FIFO_DATA (the address
 * stays there) takes the rest. The FIFO's 16-bit timestamp counts
 * microseconds (TMST_RES 0): ICM_PERIOD_US between packets at 1 kHz. */
#define ICM_FIFO_BYTES 2048u
#define ICM_FIFO_MAX_PKTS (ICM_FIFO_BYTES / ICM_PKT_LEN)
#define ICM_FIFO_HEAD_LEN 4u
#define ICM_PERIOD_US 1000u /* at the 32 kHz reference */

typedef struct {
    /* Full-duplex transfer of n bytes, chip select held throughout; rx may
     * equal NULL. 0 or -SINS_EIO. */
    int32_t (*xfer)(void *ctx, const uint8_t *tx, uint8_t *rx, uint32_t n);
    /* Wait at least us microseconds (a target may feed its watchdog). */
    void (*delay_us)(void *ctx, uint32_t us);
} icm_bus_ops_t;

typedef struct {
    const icm_bus_ops_t *ops;
    void *ctx;
} icm_bus_t;

typedef struct {
    bool clkin;          /* RTC mode: sample on the 32 kHz clock at CLKIN (pin 9) */
    uint8_t odr;         /* GYRO/ACCEL_ODR code: 6 = 1 kHz */
    uint8_t aaf_delt;    /* anti-alias filter (datasheet table 5.3) */
    uint16_t aaf_deltsqr;
    uint8_t aaf_bitshift;
    /* FIFO_CONFIG1 bit 6 FIFO_RESUME_PARTIAL_RD: a read that leaves packets
     * in the FIFO resumes where it stopped (a reader that takes the whole
     * count while new packets arrive); false (the board, which flushes any
     * backlog) in icm_cfg_default. */
    bool partial_rd;
} icm_cfg_t;

/* Registers checked while running, one per icm_check_next() call. */
#define ICM_N_CHECKED 10u
#define ICM_CHECK_INTF_CONFIG1 1u /* its index in expect[] */
/* Failed register checks (without a clean pass over all ICM_N_CHECKED in
 * between), or consecutive bad FIFO reads, before a re-initialisation is
 * asked for. */
#define ICM_CHECK_FAILS 3u

typedef struct {
    icm_bus_t bus;
    icm_cfg_t cfg;
    uint8_t whoami;       /* last WHO_AM_I read (0 before, 0xFF: bus floating) */
    uint8_t int_status;   /* INT_STATUS at the last init (RESET_DONE) */
    uint8_t check_idx;    /* next register to check */
    uint8_t check_fails;  /* failed register checks since the last clean pass over all of them */
    uint8_t good_run;     /* consecutive good checks */
    uint8_t read_fails;   /* consecutive bad FIFO reads */
    uint8_t expect[ICM_N_CHECKED]; /* the configured values of the checked registers */
    bool up;              /* configured and checked */
} icm_dev_t;

/* One decoded FIFO packet, native counts (accel 18-bit, gyro 19-bit), temperature in
 * centi-degrees Celsius (rounded), the chip's 16-bit timestamp. */
typedef struct {
    int32_t accel[3];
    int32_t gyro[3];
    int32_t temp_cdeg;
    uint16_t tmst;
} icm_sample_t;

/* The board configuration (above) with clkin as given, partial_rd false. */
void icm_cfg_default(icm_cfg_t *cfg, bool clkin);

/* Bind a device to its bus and configuration (not yet initialised). */
void icm_bind(icm_dev_t *d, const icm_bus_t *bus, const icm_cfg_t *cfg);

/* Soft reset, wait 1 ms, WHO_AM_I (-SINS_ENOENT when wrong; d->whoami
 * keeps it), RESET_DONE (-SINS_EIO when missing); the sensors stay off
 * (PWR_MGMT0 at its reset value 0: configured in sleep, TDK's procedure
 * step 1; ArduPilot turns them off for the same),
 * banks 1 and 2 (AAF, CLKIN), bank 0 (interface, AFSR off keeping
 * INTF_CONFIG1's other bits, interrupt, FIFO, scales and rates), every
 * written register read back (-SINS_EIO on a mismatch). The sensors stay
 * off: icm_start turns them on. 0 when configured. */
int32_t icm_configure(icm_dev_t *d);

/* The sensors on (PWR_MGMT0 low-noise, read back). No delay: the caller
 * starts both chips back to back, then waits ICM_GYRO_STARTUP_US. */
int32_t icm_start(const icm_dev_t *d);
#define ICM_GYRO_STARTUP_US 30000u /* datasheet: gyro start-up 30 ms */
#define ICM_PWR_MGMT0_ON 0x0Fu      /* gyro and accel low-noise */
/* SIGNAL_PATH_RESET: ABORT_AND_RESET (bit 3) | FIFO_FLUSH (bit 1), PX4's register map */
#define ICM_SIGNAL_PATH_ALIGN 0x0Au

/* SIGNAL_PATH_RESET with ABORT_AND_RESET and FIFO_FLUSH: the signal path
 * (decimation, filters) restarts on the next CLKIN edge and the FIFO is
 * emptied. Written to both chips back to back it leaves them sampling on
 * the same CLKIN edge, or one edge apart. Marks the device up. */
int32_t icm_align(icm_dev_t *d);

/* One chip alone: icm_configure, icm_start, gyro start-up, icm_align. */
int32_t icm_init(icm_dev_t *d);

/* Register read and write over the bus (bank 0 unless selected). */
int32_t icm_read_reg(const icm_dev_t *d, uint8_t reg, uint8_t *val);
int32_t icm_write_reg(const icm_dev_t *d, uint8_t reg, uint8_t val);

/* The per-sample transfer's transmit bytes (ICM_FIFO_XFER_LEN): the read
 * command at INT_STATUS, zeros after. */
void icm_fifo_cmd(uint8_t tx[ICM_FIFO_XFER_LEN]);

/*
 * Decode what the per-sample transfer returned (rx of ICM_FIFO_XFER_LEN):
 * up to ICM_FIFO_PKTS packets into s[], in FIFO order. *backlog gets the
 * bytes left in the FIFO after the ones read (the caller flushes and counts
 * them), *int_status INT_STATUS. Returns the packets decoded (0..2), or
 * -SINS_EIO for a read that cannot come from a working chip (a FIFO count
 * not a multiple of the packet, a bad header, an invalid sample marker,
 * all ones). O(1).
 */
int32_t icm_fifo_decode(const uint8_t rx[ICM_FIFO_XFER_LEN], icm_sample_t s[ICM_FIFO_PKTS],
                        uint32_t *backlog, uint8_t *int_status);

/* One packet (ICM_PKT_LEN bytes). 1 decoded, 0 empty (HEADER_MSG), or
 * -SINS_EIO (bad header or invalid marker). */
int32_t icm_pkt_decode(const uint8_t *p, icm_sample_t *s);

/* ---- reading the whole FIFO (every packet; the Linux HAL) ---- */

/* The head of a FIFO read, rx[0..3] of a transfer that started with
 * icm_fifo_cmd's command byte: *int_status = INT_STATUS; returns the whole
 * packets in the FIFO (0..ICM_FIFO_MAX_PKTS), or -SINS_EIO for a count no
 * working chip gives (all ones, not whole packets, beyond the FIFO). */
int32_t icm_fifo_head(const uint8_t rx[ICM_FIFO_HEAD_LEN], uint8_t *int_status);

/* The command byte of a burst read from FIFO_DATA (tx[0]; zeros after). */
uint8_t icm_fifo_data_cmd(void);

/* FIFO_LOST_PKT: packets lost to a full FIFO since the last flush or reset
 * (16 bits). 0 or -SINS_EIO. */
int32_t icm_read_lost(const icm_dev_t *d, uint16_t *lost);

/* SIGNAL_PATH_RESET FIFO_FLUSH: empties the FIFO (and its lost counter). */
int32_t icm_fifo_flush(const icm_dev_t *d);

/* Microseconds between two FIFO timestamps (16-bit, 1 us), the wraps
 * resolved by the delta expected (e.g. (lost + 1) * ICM_PERIOD_US): the
 * one of (now - prev) mod 65536 + k * 65536 nearest to it. */
uint32_t icm_tmst_delta(uint16_t prev, uint16_t now, uint32_t expect_us);

/* Temperature of a FIFO temperature word in centi-degrees (rounded). */
int32_t icm_temp_cdeg(int16_t raw);

/* The 2-byte transfer that reads the next checked register: tx[0] the read
 * command, tx[1] 0. Advances the register index. */
void icm_check_next(icm_dev_t *d, uint8_t tx[2], uint8_t *reg_index);

/* The result of that transfer (rx[1] the value), or of a per-sample FIFO
 * read (ok: it gave the packets expected): 1 when the failures ask for
 * icm_init (ICM_CHECK_FAILS), else 0. */
int32_t icm_check_result(icm_dev_t *d, uint8_t reg_index, uint8_t value);
int32_t icm_note_read(icm_dev_t *d, bool ok);

#endif /* SINS_ICM42688_H */
