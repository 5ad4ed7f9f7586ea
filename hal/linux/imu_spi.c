/*
 * imu_spi.c - the two ICM-42688-P chips through their FIFOs (see imu_spi.h).
 */
#include "imu_spi.h"

#include <stdio.h>
#include <string.h>

#define IMU_HALF_PERIOD ((int32_t)(ICM_PERIOD_US / 2u))
#define IMU_ALIGN_TRIES 4u
#define IMU_ERR_B ((1u << SINS_SENSOR_A0) | (1u << SINS_SENSOR_G0))

static const char chip_letter[IMU_CHIPS] = {'A', 'B'};

static void logf_chip(const imu_spi_t *m, uint32_t c, const char *what)
{
    if (m->cfg.log == NULL) {
        return;
    }
    char msg[400];
    (void)snprintf(msg, sizeof msg, "chip %c (%s): %s", chip_letter[c],
                   m->cfg.name[c] != NULL ? m->cfg.name[c] : "?", what);
    m->cfg.log(msg);
}

static int32_t xfer(const imu_spi_t *m, uint32_t c, const uint8_t *tx, uint8_t *rx, uint32_t n)
{
    const icm_bus_t *b = &m->dev[c].bus;
    return b->ops->xfer(b->ctx, tx, rx, n);
}

/*
 * Read chip c's whole FIFO into pk[]: the head with the first packet in one
 * transfer, the rest in a burst from FIFO_DATA; the lost-packet counter
 * when the FIFO was full. Returns the packets (0..ICM_FIFO_MAX_PKTS) with
 * *lost the packets lost since the previous read, or -SINS_EIO.
 */
static int32_t rd_fifo(imu_spi_t *m, uint32_t c, icm_sample_t *pk, uint32_t *lost)
{
    *lost = 0u;
    uint8_t *tx = m->tx;
    uint8_t *rx = m->rx;
    memset(tx, 0, ICM_FIFO_XFER_LEN);
    icm_fifo_cmd(tx);
    const uint32_t first_len = ICM_FIFO_HEAD_LEN + ICM_PKT_LEN;
    if (xfer(m, c, tx, rx, first_len) < 0) {
        return -SINS_EIO;
    }
    uint8_t is = 0u;
    const int32_t n = icm_fifo_head(rx, &is);
    if (n < 0) {
        return -SINS_EIO;
    }
    if (n >= 1 && icm_pkt_decode(&rx[ICM_FIFO_HEAD_LEN], &pk[0]) != 1) {
        return -SINS_EIO;
    }
    if (n > 1) {
        const uint32_t len = 1u + (uint32_t)(n - 1) * ICM_PKT_LEN;
        memset(tx, 0, len);
        tx[0] = icm_fifo_data_cmd();
        if (xfer(m, c, tx, rx, len) < 0) {
            return -SINS_EIO;
        }
        for (int32_t k = 1; k < n; k++) {
            if (icm_pkt_decode(&rx[1u + (uint32_t)(k - 1) * ICM_PKT_LEN], &pk[k]) != 1) {
                return -SINS_EIO;
            }
        }
    }
    if ((is & ICM_INT_FIFO_FULL) != 0u || (uint32_t)n >= ICM_FIFO_MAX_PKTS) {
        uint16_t v = 0u;
        if (icm_read_lost(&m->dev[c], &v) < 0) {
            return -SINS_EIO;
        }
        *lost = (uint16_t)(v - m->lost_prev[c]);
        m->lost_prev[c] = v;
        m->st.fifo_full[c]++;
        m->st.lost[c] += *lost;
    }
    m->st.packets[c] += (uint64_t)n;
    return n;
}

/* The step from timestamp prev to now, its wraps resolved by the packets
 * known lost and not yet seen (*pend), which the step then accounts for.
 * The counter can lag the gaps (a read stalled between its two transfers
 * while the FIFO overflowed): the gap is then seen first, *pend goes
 * negative, and the counter's later delta pays it back. */
static uint32_t tmst_step(int32_t *pend, uint16_t prev, uint16_t now)
{
    const uint32_t ahead = *pend > 0 ? (uint32_t)*pend : 0u;
    const uint32_t d = icm_tmst_delta(prev, now, (ahead + 1u) * ICM_PERIOD_US);
    const int32_t seen = (int32_t)((d + ICM_PERIOD_US / 2u) / ICM_PERIOD_US) - 1;
    *pend -= seen > 0 ? seen : 0;
    if (*pend < -65536) {
        *pend = -65536;
    }
    return d;
}

/* The FIFO count of chip c only (INT_STATUS read with it). */
static int32_t rd_count(const imu_spi_t *m, uint32_t c)
{
    uint8_t tx[ICM_FIFO_HEAD_LEN] = {(uint8_t)(ICM_INT_STATUS | ICM_READ), 0u, 0u, 0u};
    uint8_t rx[ICM_FIFO_HEAD_LEN] = {0u, 0u, 0u, 0u};
    uint8_t is = 0u;
    if (xfer(m, c, tx, rx, ICM_FIFO_HEAD_LEN) < 0) {
        return -SINS_EIO;
    }
    return icm_fifo_head(rx, &is);
}

static void q_push(imu_spi_t *m, const imu_sample_t *s)
{
    if (m->q_n == IMU_SPI_QUEUE) {
        m->q_head = (m->q_head + 1u) % IMU_SPI_QUEUE; /* the oldest goes */
        m->q_n--;
        m->st.queue_dropped++;
    }
    m->q[(m->q_head + m->q_n) % IMU_SPI_QUEUE] = *s;
    m->q_n++;
}

/* Chip B's packet of chip A's sample s (its time t_a on chip A's clock)
 * into s, or read errors on A0, G0. */
static void pair_b(imu_spi_t *m, uint64_t t_a, imu_sample_t *s)
{
    bool ok = false;
    if (m->up[IMU_CHIP_B] && !m->need_align) {
        while (m->bq_n > 0u) {
            const icm_sample_t *b = &m->bq[m->bq_head];
            const uint64_t t_b = m->bq_t[m->bq_head];
            if (m->need_off) {
                m->off = (int64_t)(t_b - t_a); /* the first pair after the alignment */
                m->need_off = false;
            }
            const int64_t d = (int64_t)(t_b - t_a) - m->off;
            if (d < -(int64_t)IMU_HALF_PERIOD) { /* older than a: chip A lost its partner */
                m->bq_head = (m->bq_head + 1u) % IMU_SPI_BQ;
                m->bq_n--;
                m->st.b_dropped++;
                continue;
            }
            if (d <= (int64_t)IMU_HALF_PERIOD) {
                s->v[SINS_SENSOR_A0] = b->accel[0];
                s->v[SINS_SENSOR_G0] = b->gyro[0];
                s->temp_b = b->temp_cdeg;
                s->temp_b_ok = true;
                m->off += d; /* follows a free-running chip B */
                m->bq_head = (m->bq_head + 1u) % IMU_SPI_BQ;
                m->bq_n--;
                ok = true;
            }
            break; /* newer than a: a has no partner */
        }
    }
    if (!ok) {
        s->err |= IMU_ERR_B;
        m->st.b_missing++;
    }
}

/* Chip B's packets pb[0..n) behind the ones waiting, with their times. */
static void queue_b(imu_spi_t *m, const icm_sample_t *pb, int32_t n, uint32_t lost)
{
    m->pend[IMU_CHIP_B] += (int32_t)lost;
    for (int32_t k = 0; k < n; k++) {
        uint64_t t = 0u;
        if (m->tb_ok) {
            t = m->tb_prev + tmst_step(&m->pend[IMU_CHIP_B], m->tb_tmst_prev, pb[k].tmst);
        }
        m->tb_ok = true;
        m->tb_tmst_prev = pb[k].tmst;
        m->tb_prev = t;
        if (m->bq_n == IMU_SPI_BQ) {
            m->bq_head = (m->bq_head + 1u) % IMU_SPI_BQ;
            m->bq_n--;
            m->st.b_dropped++;
        }
        const uint32_t at = (m->bq_head + m->bq_n) % IMU_SPI_BQ;
        m->bq[at] = pb[k];
        m->bq_t[at] = t;
        m->bq_n++;
    }
}

/* Chip A's packets pk[0..n) as samples, with their times and chip B's. */
static void emit(imu_spi_t *m, const icm_sample_t *pk, int32_t n, uint32_t lost, uint64_t now_us)
{
    m->pend[IMU_CHIP_A] += (int32_t)lost;
    for (int32_t k = 0; k < n; k++) {
        const icm_sample_t *a = &pk[k];
        uint64_t t;
        if (!m->t_ok) {
            t = m->cfg.t0_set ? m->cfg.t0_us
                              : now_us - (uint64_t)(uint16_t)(pk[n - 1].tmst - a->tmst);
            m->t_ok = true;
        } else if (!m->tmst_ok) {
            /* chip A was re-initialised: its clock restarted; the wall time tells */
            const uint64_t el = now_us > m->wall_prev ? now_us - m->wall_prev : 0u;
            t = m->t_prev + (el > ICM_PERIOD_US ? el : ICM_PERIOD_US);
        } else {
            t = m->t_prev + tmst_step(&m->pend[IMU_CHIP_A], m->tmst_prev, a->tmst);
        }
        m->tmst_ok = true;
        m->tmst_prev = a->tmst;
        m->t_prev = t;
        m->wall_prev = now_us;
        imu_sample_t s;
        memset(&s, 0, sizeof s);
        for (uint32_t j = 0u; j < 3u; j++) {
            s.v[SINS_SENSOR_AX + j] = a->accel[j];
            s.v[SINS_SENSOR_GX + j] = a->gyro[j];
        }
        s.temp_a = a->temp_cdeg;
        s.t_us = t;
        if (m->cfg.has_b) {
            pair_b(m, t, &s);
        }
        q_push(m, &s);
    }
}

/*
 * Align chip B to chip A: drain A (its packets queued when keep_a, else
 * dropped), flush B, and check that A is still empty: no sample instant
 * fell between, so the next packet of each is the same instant. true when
 * aligned (or nothing to align).
 */
static bool align(imu_spi_t *m, bool keep_a, uint64_t now_us)
{
    if (!m->cfg.has_b || !m->up[IMU_CHIP_B]) {
        m->need_align = false;
        return true;
    }
    for (uint32_t i = 0u; i < IMU_ALIGN_TRIES; i++) {
        uint32_t lost = 0u;
        const int32_t n = rd_fifo(m, IMU_CHIP_A, m->pk, &lost);
        if (n < 0) {
            return false;
        }
        if (keep_a) {
            m->need_align = true; /* these have no chip B partner */
            emit(m, m->pk, n, lost, now_us);
        }
        if (icm_fifo_flush(&m->dev[IMU_CHIP_B]) < 0) {
            return false;
        }
        m->lost_prev[IMU_CHIP_B] = 0u;
        m->bq_n = 0u;
        m->tb_ok = false; /* chip B's clock followed afresh from its next packet */
        m->pend[IMU_CHIP_B] = 0;
        const int32_t c = rd_count(m, IMU_CHIP_A);
        if (c < 0) {
            return false;
        }
        if (c == 0) {
            m->need_align = false;
            m->need_off = true;
            m->st.aligns++;
            return true;
        }
    }
    m->need_align = true;
    return false;
}

/* icm_init of chip c with the messages a failure deserves; 0 or the error. */
static int32_t chip_init(imu_spi_t *m, uint32_t c, char *err, size_t errlen)
{
    icm_cfg_t cfg;
    icm_cfg_default(&cfg, m->cfg.clkin);
    cfg.partial_rd = true; /* the count is read first; packets arriving meanwhile stay for the next read */
    icm_bind(&m->dev[c], &m->cfg.bus[c], &cfg);
    const int32_t rc = icm_init(&m->dev[c]);
    m->up[c] = rc == SINS_OK;
    m->lost_prev[c] = 0u;
    if (c == IMU_CHIP_A) {
        m->tmst_ok = false; /* its timestamp counter restarts */
    }
    m->pend[c] = 0;
    if (rc == SINS_OK || err == NULL) {
        return rc;
    }
    const char *name = m->cfg.name[c] != NULL ? m->cfg.name[c] : "?";
    const uint8_t w = m->dev[c].whoami;
    if (rc == -SINS_ENOENT && (w == 0xFFu || w == 0x00u)) {
        (void)snprintf(err, errlen,
                       "%s: no ICM-42688-P answers (WHO_AM_I reads 0x%02X): check the wiring, "
                       "chip select and power",
                       name, (unsigned)w);
    } else if (rc == -SINS_ENOENT) {
        (void)snprintf(err, errlen, "%s: WHO_AM_I 0x%02X: not an ICM-42688-P (0x%02X)", name,
                       (unsigned)w, (unsigned)ICM_WHO_AM_I_VALUE);
    } else {
        (void)snprintf(err, errlen,
                       "%s: the ICM-42688-P did not come up (a transfer failed, no RESET_DONE, "
                       "or a register did not keep its value)",
                       name);
    }
    return rc;
}

int32_t imu_spi_start(imu_spi_t *m, const imu_spi_cfg_t *cfg, char *err, size_t errlen)
{
    memset(m, 0, sizeof *m);
    m->cfg = *cfg;
    for (uint32_t c = 0u; c < (cfg->has_b ? 2u : 1u); c++) {
        const int32_t rc = chip_init(m, c, err, errlen);
        if (rc < 0) {
            return rc;
        }
    }
    if (!align(m, false, 0u)) {
        m->need_align = true; /* sample instants kept coming: tried again on the first wake-up */
    }
    return SINS_OK;
}

/* Chip c initialised again: count, log, realign. */
static void reinit_done(imu_spi_t *m, uint32_t c, uint64_t now_us, const char *what)
{
    m->st.reinits[c]++;
    m->down_logged[c] = false;
    logf_chip(m, c, what);
    if (c == IMU_CHIP_A) {
        /* A's clock restarted: B is aligned again, its waiting packets go */
        m->bq_n = 0u;
        (void)align(m, false, now_us);
    } else {
        (void)align(m, true, now_us);
    }
}

/* Re-initialise chip c (after ICM_CHECK_FAILS), realign, log. */
static void reinit(imu_spi_t *m, uint32_t c, uint64_t now_us, const char *why)
{
    char msg[300];
    (void)snprintf(msg, sizeof msg, "%s: re-initialising", why);
    logf_chip(m, c, msg);
    char err[256];
    if (chip_init(m, c, err, sizeof err) == SINS_OK) {
        reinit_done(m, c, now_us, "re-initialised");
        return;
    }
    m->st.init_fails[c]++;
    m->retry_us = now_us + IMU_SPI_RETRY_US;
    m->b_since_try = 0u;
    if (!m->down_logged[c]) {
        m->down_logged[c] = true;
        (void)snprintf(msg, sizeof msg, "down (%s); retrying", err);
        logf_chip(m, c, msg);
    }
}

/* A chip that was down: try again. */
static void retry(imu_spi_t *m, uint32_t c, uint64_t now_us)
{
    char err[256];
    if (chip_init(m, c, err, sizeof err) == SINS_OK) {
        reinit_done(m, c, now_us, "back: re-initialised");
        return;
    }
    m->st.init_fails[c]++;
    m->retry_us = now_us + IMU_SPI_RETRY_US;
}

/* One configured register of one chip (alternating), as on the board. */
static void check_one(imu_spi_t *m, uint64_t now_us)
{
    const uint32_t c = m->check_chip;
    if (m->cfg.has_b) {
        m->check_chip = (uint8_t)(m->check_chip ^ 1u);
    }
    if (!m->up[c]) {
        return;
    }
    uint8_t tx[2];
    uint8_t rx[2] = {0xFFu, 0xFFu};
    uint8_t idx = 0u;
    icm_check_next(&m->dev[c], tx, &idx);
    if (xfer(m, c, tx, rx, 2u) < 0) {
        rx[1] = 0xFFu;
    }
    if (idx < ICM_N_CHECKED && m->dev[c].expect[idx] != rx[1]) {
        m->st.check_fails[c]++;
    }
    if (icm_check_result(&m->dev[c], idx, rx[1]) != 0) {
        reinit(m, c, now_us, "configuration lost (register checks failed)");
    }
}

/* A FIFO read that failed: counted; ICM_CHECK_FAILS in a row re-initialise. */
static void bad_read(imu_spi_t *m, uint32_t c, uint64_t now_us)
{
    m->st.read_errors[c]++;
    if (icm_note_read(&m->dev[c], false) != 0) {
        reinit(m, c, now_us, "not answering (bad FIFO reads)");
    }
}

uint32_t imu_spi_service(imu_spi_t *m, uint64_t now_us)
{
    const uint32_t before = m->q_n;
    const uint64_t dropped = m->st.queue_dropped;
    if (!m->up[IMU_CHIP_A]) {
        if (now_us >= m->retry_us) {
            retry(m, IMU_CHIP_A, now_us);
        }
        if (!m->up[IMU_CHIP_A]) {
            return 0u;
        }
    }
    if (m->cfg.has_b && !m->up[IMU_CHIP_B] && m->b_since_try >= IMU_SPI_B_RETRY) {
        m->b_since_try = 0u;
        retry(m, IMU_CHIP_B, now_us);
    }
    if (m->need_align) {
        (void)align(m, true, now_us);
    }
    uint32_t lost = 0u;
    const int32_t n = rd_fifo(m, IMU_CHIP_A, m->pk, &lost);
    if (n < 0) {
        bad_read(m, IMU_CHIP_A, now_us);
        return m->q_n - before;
    }
    (void)icm_note_read(&m->dev[IMU_CHIP_A], true);
    m->st.reads++;
    if (n == 0) {
        m->st.empty_reads++;
    }
    if ((uint32_t)n > m->st.max_backlog) {
        m->st.max_backlog = (uint32_t)n;
    }
    if (m->cfg.has_b && m->up[IMU_CHIP_B]) {
        /* chip B's packets go behind the ones waiting for their chip A partner */
        uint32_t lost_b = 0u;
        const int32_t nb = rd_fifo(m, IMU_CHIP_B, m->pkb, &lost_b);
        if (nb < 0) {
            bad_read(m, IMU_CHIP_B, now_us);
        } else {
            (void)icm_note_read(&m->dev[IMU_CHIP_B], true);
            queue_b(m, m->pkb, nb, lost_b);
        }
    }
    emit(m, m->pk, n, lost, now_us);
    if (m->cfg.has_b && !m->up[IMU_CHIP_B]) {
        m->b_since_try += (uint32_t)n;
    }
    check_one(m, now_us);
    return m->q_n - before + (uint32_t)(m->st.queue_dropped - dropped);
}

bool imu_spi_pop(imu_spi_t *m, imu_sample_t *s)
{
    if (m->q_n == 0u) {
        return false;
    }
    *s = m->q[m->q_head];
    m->q_head = (m->q_head + 1u) % IMU_SPI_QUEUE;
    m->q_n--;
    return true;
}

uint32_t imu_spi_pending(const imu_spi_t *m)
{
    return m->q_n;
}
