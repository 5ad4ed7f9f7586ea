/*
 * imu_spi.h - the board's two ICM-42688-P chips read through their FIFOs,
 * over any transport of the portable driver (hal/drivers/icm42688): chip A
 * gives accel and gyro x, y, z, chip B (optional) the diagonal sensors on
 * its x axis, as on the SINS board. The Linux HAL runs it on spidev
 * (spidev_bus.h) with data-ready on a GPIO line; it knows nothing of
 * either, so the host tests run it on a fake bus.
 *
 * Every wake-up (a data-ready edge, or the data-ready line silent for a
 * while) calls imu_spi_service(), which reads the WHOLE FIFO of each chip:
 * a late wake-up (a descheduled process, a lost edge) loses no sample as
 * long as the FIFO (102 packets, ~100 ms at 1 kHz) holds them. Each packet
 * becomes one sample, queued for imu_spi_pop():
 *   - time: from chip A's FIFO timestamps (16-bit, 1 us): the first sample
 *     at t0 (given) or at its wake-up time less its age in the FIFO, then
 *     each one the timestamp step later; packets lost to a full FIFO
 *     (FIFO_LOST_PKT) resolve the step's wraps. After a re-initialisation
 *     of chip A (its clock restarts) the step is the wall time elapsed.
 *   - chip B's packet of the same instant: chip B is aligned to chip A
 *     (drain A, flush B, A still empty: no sample instant in between), then
 *     paired by time offset, so that a packet lost on one chip only shifts
 *     nothing. Chip B's timestamps are unwrapped as chip A's (its own lost
 *     count resolving the wraps), so that a packet of either chip that
 *     waited across a stall longer than 32 ms still pairs by its true time; a chip A sample without its chip B packet has read
 *     errors on A0 and G0 (flag 18), as on the board.
 *   - temperatures: chip A's in each sample, chip B's with its packet.
 * Health, as on the board: one configured register checked per wake-up
 * (alternating chips), bad FIFO reads counted; ICM_CHECK_FAILS in a row ask
 * for a re-initialisation (icm_init, then the alignment). A chip that does
 * not come back is retried (chip A every IMU_SPI_RETRY_US, chip B every
 * IMU_SPI_B_RETRY samples); while chip B is down, A0 and G0 read as errors;
 * while chip A is down there are no samples.
 *
 * No allocation (the caller owns imu_spi_t, ~40 KiB); not thread-safe.
 * Cost per wake-up: two or three transfers per chip, plus the check.
 */
#ifndef SINS_IMU_SPI_H
#define SINS_IMU_SPI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "icm42688/icm42688.h"
#include "sins_hal.h"

#ifdef __cplusplus
extern "C" {
#endif

#define IMU_SPI_QUEUE 256u      /* samples read, not yet taken (> two full FIFOs) */
#define IMU_SPI_BQ 128u         /* chip B packets waiting for chip A's */
#define IMU_SPI_RETRY_US 100000u /* a chip A that does not come back: retried this often */
#define IMU_SPI_B_RETRY 100u    /* a chip B that does not come back: retried every N samples */

enum { IMU_CHIP_A = 0, IMU_CHIP_B = 1, IMU_CHIPS = 2 };

typedef struct {
    int32_t v[SINS_SENSOR_COUNT]; /* counts, in sensor id order (0 where err) */
    uint32_t err;                 /* bit i: sensor id i has no reading */
    int32_t temp_a;               /* chip A, centi-degrees C */
    int32_t temp_b;               /* chip B (valid when temp_b_ok) */
    bool temp_b_ok;
    uint64_t t_us;
} imu_sample_t;

typedef struct {
    uint64_t packets[IMU_CHIPS];     /* FIFO packets read */
    uint64_t reads;                  /* FIFO reads of chip A */
    uint64_t empty_reads;            /* of those, with nothing in the FIFO */
    uint32_t max_backlog;            /* most packets one read of chip A gave */
    uint64_t fifo_full[IMU_CHIPS];   /* reads that found the FIFO full */
    uint64_t lost[IMU_CHIPS];        /* packets lost to a full FIFO (FIFO_LOST_PKT) */
    uint64_t read_errors[IMU_CHIPS]; /* FIFO reads no working chip gives */
    uint64_t check_fails[IMU_CHIPS]; /* configured registers found changed */
    uint64_t reinits[IMU_CHIPS];     /* re-initialisations that brought the chip back */
    uint64_t init_fails[IMU_CHIPS];  /* initialisations that failed */
    uint64_t b_missing;              /* chip A samples without chip B's packet */
    uint64_t b_dropped;              /* chip B packets without chip A's */
    uint64_t aligns;                 /* chip B aligned to chip A */
    uint64_t queue_dropped;          /* samples dropped: the queue was full */
} imu_spi_stats_t;

typedef void (*imu_spi_log_t)(const char *msg);

typedef struct {
    icm_bus_t bus[IMU_CHIPS];
    const char *name[IMU_CHIPS]; /* for messages (device paths) */
    bool has_b;                  /* chip B configured */
    bool clkin;                  /* both chips sample on a 32 kHz CLKIN (RTC mode) */
    bool t0_set;                 /* the first sample's time is t0_us */
    uint64_t t0_us;
    imu_spi_log_t log;           /* state changes (NULL: none) */
} imu_spi_cfg_t;

typedef struct {
    imu_spi_cfg_t cfg;
    icm_dev_t dev[IMU_CHIPS];
    bool up[IMU_CHIPS];
    bool down_logged[IMU_CHIPS];
    uint64_t retry_us;
    uint32_t b_since_try;
    uint16_t lost_prev[IMU_CHIPS];
    uint8_t check_chip;
    /* chip B's packets waiting for chip A's, each with its time on chip
     * B's own clock (64-bit us, its timestamps unwrapped as chip A's) */
    icm_sample_t bq[IMU_SPI_BQ];
    uint64_t bq_t[IMU_SPI_BQ];
    uint32_t bq_head, bq_n;
    bool need_align;
    bool need_off;
    int64_t off; /* chip B time - chip A time of one instant */
    int32_t pend[IMU_CHIPS]; /* packets lost (FIFO_LOST_PKT) not yet seen as gaps in the
                              * timestamps; negative: gaps seen before the counter said so */
    bool tb_ok;  /* chip B's clock followed since the last alignment */
    uint16_t tb_tmst_prev;
    uint64_t tb_prev;
    /* time */
    bool t_ok;
    bool tmst_ok;
    uint16_t tmst_prev;
    uint64_t t_prev;
    uint64_t wall_prev;
    /* samples */
    imu_sample_t q[IMU_SPI_QUEUE];
    uint32_t q_head, q_n;
    imu_spi_stats_t st;
    icm_sample_t pk[ICM_FIFO_MAX_PKTS];  /* chip A's packets of one read */
    icm_sample_t pkb[ICM_FIFO_MAX_PKTS]; /* chip B's */
    uint8_t tx[ICM_FIFO_HEAD_LEN + ICM_FIFO_BYTES];
    uint8_t rx[ICM_FIFO_HEAD_LEN + ICM_FIFO_BYTES];
} imu_spi_t;

/*
 * Initialise both chips (icm_init) and align them; the FIFOs start empty.
 * 0; -SINS_ENOENT (a WHO_AM_I that is not the ICM-42688-P's, or nothing
 * answering) or -SINS_EIO (the chip did not come up), with
 * "DEVICE: reason" in err.
 */
int32_t imu_spi_start(imu_spi_t *m, const imu_spi_cfg_t *cfg, char *err, size_t errlen);

/* Read the FIFOs (see above) at wall time now_us (the edge's timestamp,
 * or now); returns the samples queued. */
uint32_t imu_spi_service(imu_spi_t *m, uint64_t now_us);

/* The oldest queued sample: true, or false when none is queued. */
bool imu_spi_pop(imu_spi_t *m, imu_sample_t *s);

uint32_t imu_spi_pending(const imu_spi_t *m);

#ifdef __cplusplus
}
#endif

#endif /* SINS_IMU_SPI_H */
