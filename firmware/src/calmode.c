/*
 * calmode.c - calibration mode state machine and per-sample pose
 * statistics (see calmode.h). Per-sample path: integer only.
 */
#include "sins/calmode.h"

#include <string.h>

static int32_t calmode_clip_dev(int32_t m, int32_t ref)
{
    const int64_t d = (int64_t)m - ref;
    if (d > CALMODE_DEV_MAX) {
        return CALMODE_DEV_MAX;
    }
    if (d < -CALMODE_DEV_MAX) {
        return -CALMODE_DEV_MAX;
    }
    return (int32_t)d;
}

static void calmode_blk_reset(calmode_t *cm)
{
    cm->blk_n = 0u;
    for (uint32_t j = 0u; j < 4u; j++) {
        cm->blk_sum[j] = 0;
        cm->blk_sq[j] = 0;
        cm->blk_ref[j] = 0;
    }
}

static void calmode_acc_reset(calmode_acc_t *a)
{
    a->n = 0u;
    for (uint32_t j = 0u; j < CALMODE_NS; j++) {
        a->ref[j] = 0;
        a->sum[j] = 0;
        a->sumsq[j] = 0;
    }
}

static void calmode_run_reset(calmode_run_t *r)
{
    for (uint32_t j = 0u; j < 4u; j++) {
        r->s[j] = 0;
    }
    for (uint32_t j = 0u; j < 3u; j++) {
        r->w[j] = 0;
        r->cone[j] = 0;
    }
    r->n = 0u;
    r->bad = false;
}

/* A new calibration: no turns, no chain. */
static void calmode_turns_reset(calmode_t *cm)
{
    calmode_run_reset(&cm->run);
    cm->run_avg = cm->run;
    cm->have_prev = false;
    cm->n_turns = 0u;
}

static int32_t calmode_clip_g(int32_t c)
{
    const int32_t lim = 524288; /* 2^19: the 20-bit data's range */
    return c > lim ? lim : (c < -lim ? -lim : c);
}

/* One sample into the running turn (integer; bounds in calmode.h). */
static void calmode_run_add(calmode_run_t *r, const int32_t raw_g[4])
{
    if (r->bad) {
        return;
    }
    if (r->n >= CALMODE_TURN_N_MAX) {
        r->bad = true;
        return;
    }
    int32_t c[4];
    for (uint32_t j = 0u; j < 4u; j++) {
        c[j] = calmode_clip_g(raw_g[j]);
    }
    /* the coning term with the sum before this sample: S_{k-1} / 256 <= 2^21 */
    const int64_t sx = (int64_t)r->s[0] / CALMODE_CONE_DIV;
    const int64_t sy = (int64_t)r->s[1] / CALMODE_CONE_DIV;
    const int64_t sz = (int64_t)r->s[2] / CALMODE_CONE_DIV;
    r->cone[0] += sy * c[2] - sz * c[1];
    r->cone[1] += sz * c[0] - sx * c[2];
    r->cone[2] += sx * c[1] - sy * c[0];
    r->n++;
    for (uint32_t j = 0u; j < 4u; j++) {
        const int32_t v = r->s[j] + c[j]; /* |s| <= 2^28 before: no overflow */
        if (v > CALMODE_TURN_S_MAX || v < -CALMODE_TURN_S_MAX) {
            r->bad = true;
        }
        r->s[j] = v;
    }
    for (uint32_t j = 0u; j < 3u; j++) {
        r->w[j] += (int64_t)r->n * c[j];
    }
}

/* A capture's averaging ended still (pose in, repeated or tilted): the turn
 * since the previous one is recorded, and a new one starts. */
static void calmode_turn_end(calmode_t *cm, const calmode_acc_t *a)
{
    int32_t m[3];
    for (uint32_t j = 0u; j < 3u; j++) {
        /* Q8 mean: |ref| < 2^20, |sum / n| <= 2^15: < 2^29 */
        m[j] = (int32_t)((int64_t)a->ref[j] * 256 + (a->sum[j] * 256) / (int64_t)a->n);
    }
    if (cm->have_prev && !cm->run_avg.bad && cm->run_avg.n > 0u && cm->n_turns < CALMODE_TURNS_MAX) {
        calmode_turn_t *t = &cm->turn[cm->n_turns];
        t->run = cm->run_avg;
        /* distinct members of *cm: memcpy (GCC made the loop a memmove,
         * 256 bytes of flash for this alone) */
        memcpy(t->ga_q8, cm->prev_q8, sizeof t->ga_q8);
        memcpy(t->gb_q8, m, sizeof t->gb_q8);
        cm->n_turns++;
    }
    for (uint32_t j = 0u; j < 3u; j++) {
        cm->prev_q8[j] = m[j];
    }
    cm->have_prev = true;
    calmode_run_reset(&cm->run);
}

void calmode_init(calmode_t *cm, const calmode_cfg_t *cfg, uint8_t present_a, uint8_t present_g)
{
    cm->cfg = *cfg;
    if (cm->cfg.win < 1u) {
        cm->cfg.win = 1u;
    }
    if (cm->cfg.win > CALMODE_WIN_MAX) {
        cm->cfg.win = CALMODE_WIN_MAX;
    }
    if (cm->cfg.avg_n < 1u) {
        cm->cfg.avg_n = 1u;
    }
    if (cm->cfg.progress_step < 1u || cm->cfg.progress_step > 100u) {
        cm->cfg.progress_step = 25u;
    }
    cm->present_a = present_a;
    cm->present_g = present_g;
    cm->state = CALMODE_IDLE;
    cm->mask = 0u;
    cm->percent = 0u;
    cm->next_pct = 0u;
    cm->wait_n = 0u;
    cm->have_blk0 = false;
    cm->still = false;
    cm->watch_n = 0u;
    cm->fit_t = 0u;
    cm->fit_iter = 0u;
    calmode_blk_reset(cm);
    calmode_acc_reset(&cm->cur);
    calmode_turns_reset(cm);
}

int32_t calmode_command(calmode_t *cm, const canp_cmd_t *cmd, canp_reply_t *rep)
{
    rep->code = cmd->cmd;
    rep->err = CANP_OK;
    rep->aux = 0u;
    rep->payload = 0u;
    switch (cmd->cmd) {
    case CANP_CMD_ENTER:
        if (cm->state != CALMODE_IDLE) {
            rep->err = CANP_ERR_STATE;
        } else {
            cm->state = CALMODE_READY;
            cm->mask = 0u;
            cm->percent = 0u;
            calmode_turns_reset(cm);
        }
        return 1;
    case CANP_CMD_CAPTURE:
        if (cm->state == CALMODE_WAIT_STILL || cm->state == CALMODE_AVERAGING ||
            cm->state == CALMODE_FITTING) {
            rep->err = CANP_ERR_BUSY;
        } else if (cm->state != CALMODE_READY) {
            rep->err = CANP_ERR_STATE;
        } else {
            cm->state = CALMODE_WAIT_STILL;
            cm->wait_n = 0u;
            cm->percent = 0u;
            calmode_blk_reset(cm);
        }
        return 1;
    case CANP_CMD_ABORT:
        cm->state = CALMODE_IDLE;
        cm->mask = 0u;
        cm->percent = 0u;
        calmode_turns_reset(cm);
        return 1;
    case CANP_CMD_STATUS:
        rep->aux = (uint8_t)cm->state;
        rep->payload = (cm->mask & 0x3Fu) | ((cm->percent & 0x7Fu) << 8u) |
                       ((cm->n_turns & 0xFFu) << 16u);
        return 1;
    default:
        return 0;
    }
}

/* Feed one sample into the stillness block; returns 1 when a block just
 * completed still, -1 when it completed moving, 0 otherwise. On completion
 * sums[j] is the block's sum of counts (|m| < 2^24, n <= 2^12: < 2^36). */
static int32_t calmode_block(calmode_t *cm, const int32_t raw_a[4], int64_t sums[4])
{
    if (cm->blk_n == 0u) {
        for (uint32_t j = 0u; j < 4u; j++) {
            cm->blk_ref[j] = raw_a[j];
        }
    }
    for (uint32_t j = 0u; j < 4u; j++) {
        const int64_t d = calmode_clip_dev(raw_a[j], cm->blk_ref[j]);
        cm->blk_sum[j] += d;
        cm->blk_sq[j] += d * d;
    }
    cm->blk_n++;
    if (cm->blk_n < cm->cfg.win) {
        return 0;
    }
    /* n^2 var = n sumsq - sum^2; |d| <= 2^15, n <= 2^12: n sumsq < 2^54. */
    const int64_t n = (int64_t)cm->blk_n;
    bool still = true;
    for (uint32_t j = 0u; j < 4u; j++) {
        if ((cm->present_a & (1u << j)) != 0u &&
            n * cm->blk_sq[j] - cm->blk_sum[j] * cm->blk_sum[j] > cm->cfg.var_max * n * n) {
            still = false;
        }
        sums[j] = cm->blk_sum[j] + n * cm->blk_ref[j];
    }
    calmode_blk_reset(cm);
    cm->still = still;
    return still ? 1 : -1;
}

/* Which pose the averaged means show: 0..5 (+x,-x,+y,-y,+z,-z) or -1. */
static int32_t calmode_pose_of(const calmode_t *cm, const calmode_acc_t *a)
{
    int32_t found = -1;
    for (uint32_t i = 0u; i < 3u; i++) {
        bool ok = true;
        int64_t mi = 0;
        for (uint32_t j = 0u; j < 3u; j++) {
            const int64_t m = (int64_t)a->ref[j] + a->sum[j] / (int64_t)a->n;
            const int64_t am = m < 0 ? -m : m;
            if (j == i) {
                mi = m;
                ok = ok && am >= cm->cfg.up_min && am <= cm->cfg.up_max;
            } else {
                ok = ok && am <= cm->cfg.side_max;
            }
        }
        if (ok) {
            found = (int32_t)(2u * i + (mi < 0 ? 1u : 0u));
        }
    }
    return found;
}

static int32_t calmode_pose_done(calmode_t *cm, uint8_t err, int32_t pose, canp_reply_t *ev)
{
    cm->state = CALMODE_READY;
    ev->code = CANP_EV_POSE;
    ev->err = err;
    ev->aux = pose < 0 ? 0xFFu : (uint8_t)pose;
    ev->payload = (cm->mask & 0x3Fu) | ((cm->n_turns & 0xFFu) << 8u);
    return 1;
}

static int32_t calmode_progress(calmode_t *cm, uint32_t phase, canp_reply_t *ev)
{
    ev->code = CANP_EV_PROGRESS;
    ev->err = CANP_OK;
    ev->aux = (uint8_t)phase;
    ev->payload = cm->percent;
    return 1;
}

int32_t calmode_sample(calmode_t *cm, const int32_t raw_a[4], const int32_t raw_g[4],
                       canp_reply_t *ev)
{
    if (cm->have_prev && cm->state >= CALMODE_READY && cm->state <= CALMODE_AVERAGING) {
        calmode_run_add(&cm->run, raw_g); /* the turn since the last still capture */
    }
    if (cm->state == CALMODE_WAIT_STILL) {
        cm->wait_n++;
        int64_t sums[4];
        const int32_t b = calmode_block(cm, raw_a, sums);
        if (b > 0) {
            cm->run_avg = cm->run; /* a turn ends where the averaging starts */
            cm->state = CALMODE_AVERAGING;
            cm->have_blk0 = false;
            calmode_acc_reset(&cm->cur);
            cm->percent = 0u;
            cm->next_pct = cm->cfg.progress_step;
            return calmode_progress(cm, CALMODE_PHASE_AVG, ev);
        }
        if (cm->wait_n >= cm->cfg.timeout_n) {
            return calmode_pose_done(cm, CANP_ERR_TIMEOUT, -1, ev);
        }
        return 0;
    }
    if (cm->state != CALMODE_AVERAGING) {
        if (cm->state == CALMODE_IDLE) {
            if (cm->watch_n == 0u) { /* not armed: no test, no stale verdict */
                if (cm->blk_n != 0u || cm->still) {
                    calmode_blk_reset(cm);
                    cm->still = false;
                }
                return 0;
            }
            cm->watch_n--;
        }
        int64_t idle[4];
        (void)calmode_block(cm, raw_a, idle); /* stillness outside a capture (calmode_still) */
        return 0;
    }
    int64_t sums[4];
    const int32_t b = calmode_block(cm, raw_a, sums);
    if (b < 0) {
        return calmode_pose_done(cm, CANP_ERR_MOVING, -1, ev);
    }
    if (b > 0 && !cm->have_blk0) {
        for (uint32_t j = 0u; j < 4u; j++) {
            cm->blk0_sum[j] = sums[j];
        }
        cm->have_blk0 = true;
    } else if (b > 0) {
        const int64_t lim = (int64_t)cm->cfg.drift_max * (int64_t)cm->cfg.win;
        for (uint32_t j = 0u; j < 4u; j++) {
            const int64_t dd = sums[j] - cm->blk0_sum[j];
            if ((cm->present_a & (1u << j)) != 0u && (dd > lim || dd < -lim)) {
                return calmode_pose_done(cm, CANP_ERR_MOVING, -1, ev);
            }
        }
    }
    calmode_acc_t *a = &cm->cur;
    if (a->n == 0u) {
        for (uint32_t j = 0u; j < 4u; j++) {
            a->ref[j] = raw_a[j];
            a->ref[4u + j] = raw_g[j];
        }
    }
    for (uint32_t j = 0u; j < CALMODE_NS; j++) {
        const int32_t m = j < 4u ? raw_a[j] : raw_g[j - 4u];
        const int64_t d = calmode_clip_dev(m, a->ref[j]);
        a->sum[j] += d;
        a->sumsq[j] += d * d;
    }
    a->n++;
    cm->percent = (uint32_t)(((uint64_t)a->n * 100u) / cm->cfg.avg_n);
    if (a->n < cm->cfg.avg_n) {
        if (cm->percent >= cm->next_pct) {
            cm->next_pct += cm->cfg.progress_step;
            return calmode_progress(cm, CALMODE_PHASE_AVG, ev);
        }
        return 0;
    }
    calmode_turn_end(cm, a); /* still: gravity known, whatever the pose */
    const int32_t pose = calmode_pose_of(cm, a);
    if (pose < 0) {
        return calmode_pose_done(cm, CANP_ERR_TILTED, -1, ev);
    }
    if ((cm->mask & (1u << (uint32_t)pose)) != 0u) {
        return calmode_pose_done(cm, CANP_ERR_REPEATED, pose, ev);
    }
    cm->pose[pose] = *a;
    cm->mask |= 1u << (uint32_t)pose;
    return calmode_pose_done(cm, CANP_OK, pose, ev);
}
