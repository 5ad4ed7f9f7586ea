/*
 * calmode_cal.c - the parts of calibration mode that use double: defaults,
 * COMPUTE (through cal_six_compute) and the READ_CAL pages. Never per sample.
 */
#include <math.h>
#include <string.h>

#include "sins/calmode.h"
#include "scratch.h"
#include "dmath.h"

void calmode_cfg_default(calmode_cfg_t *cfg, uint32_t rate_hz, double accel_counts_per_g)
{
    const uint32_t r = rate_hz > 0u ? rate_hz : 1u;
    cfg->win = r / 10u > 0u ? r / 10u : 1u;
    cfg->avg_n = 2u * r;
    cfg->timeout_n = 30u * r;
    /* sigma 10 counts at 4096 LSB/g (2.4 mg), the same in g at any scale:
     * a 20-bit 8192 LSB/g board's own noise (about 12 counts) is still */
    const double k = accel_counts_per_g / 4096.0;
    cfg->var_max = (int64_t)dmath_llround(100.0 * k * k);
    if (cfg->var_max < 1) {
        cfg->var_max = 1;
    }
    cfg->up_min = (int32_t)dmath_llround(0.9 * accel_counts_per_g);
    cfg->up_max = (int32_t)dmath_llround(1.1 * accel_counts_per_g);
    cfg->side_max = (int32_t)dmath_llround(sin(10.0 * SINS_PI / 180.0) * accel_counts_per_g);
    cfg->drift_max = (int32_t)dmath_llround(0.002 * accel_counts_per_g);
    if (cfg->drift_max < 2) {
        cfg->drift_max = 2;
    }
    cfg->progress_step = 25u;
    cfg->rate_hz = r;
}

static void calmode_to_pose(const calmode_acc_t *a, cal_pose_t *p)
{
    const double n = (double)a->n;
    for (uint32_t j = 0u; j < CALMODE_NS; j++) {
        const double mean_d = (double)a->sum[j] / n;
        double var = (double)a->sumsq[j] / n - mean_d * mean_d;
        if (var < 0.0) {
            var = 0.0;
        }
        if (j < 4u) {
            p->mean_a[j] = (double)a->ref[j] + mean_d;
            p->var_a[j] = var;
        } else {
            p->mean_g[j - 4u] = (double)a->ref[j] + mean_d;
            p->var_g[j - 4u] = var;
        }
    }
    p->n = a->n;
}

int32_t calmode_compute(calmode_t *cm, const cal_nominal_t *nom_a, const cal_nominal_t *nom_g,
                        const sins_cal_t *prev, double g_mps2, canp_reply_t *rep)
{
    rep->code = CANP_CMD_COMPUTE;
    rep->err = CANP_OK;
    rep->aux = 0xFFu;
    rep->payload = 0u;
    if (cm->state == CALMODE_FITTING) {
        rep->err = CANP_ERR_BUSY;
        return 1;
    }
    if (cm->state != CALMODE_READY && cm->state != CALMODE_COMPUTED) {
        rep->err = CANP_ERR_STATE;
        return 1;
    }
    if ((cm->mask & 0x3Fu) != 0x3Fu) {
        rep->err = CANP_ERR_INCOMPLETE;
        return 1;
    }
    /* Cold-path scratch (scratch.h: owner calmode_compute), off the stack
     * (1 KiB image budget); not reentrant (one application thread). */
    cal_pose_t *const poses = sins_scratch.u.calmode.poses;
    memset(poses, 0, sizeof sins_scratch.u.calmode.poses);
    /* The result is computed in place: cm->result is used only in state
     * CALMODE_COMPUTED, which a failed compute does not reach. */
    sins_cal_t *out = &cm->result;
    for (uint32_t p = 0u; p < CAL_SIX_POSES; p++) {
        calmode_to_pose(&cm->pose[p], &poses[p]);
    }
    memset(out, 0, sizeof *out);
    memset(&cm->rep, 0, sizeof cm->rep);
    const int32_t rc = cal_six_compute_into(poses, g_mps2, CAL_EQ9_TOL_MPS2, nom_a, nom_g, prev, out,
                                            &cm->rep);
    const double e = cm->rep.max_abs_err_mps2 * 1e6;
    rep->payload = (e >= 0.0 && e < 4294967295.0) ? (uint32_t)dmath_llround(e) : UINT32_MAX;
    if (cm->rep.worst_pose >= 0 && cm->rep.worst_pose < (int32_t)CAL_SIX_POSES) {
        rep->aux = (uint8_t)cm->rep.worst_pose;
    }
    if (rc == -SINS_ECAL_EQ9) {
        rep->err = CANP_ERR_EQ9;
        cm->state = CALMODE_READY;
        return 1;
    }
    if (rc < 0) {
        calmode_refuse(cm, rep);
        return 1;
    }
    /* the gyros from the turns (calmode_gyro.c): the reply when the fit ends */
    cm->fit_rep = *rep;
    if (calmode_gyro_begin(cm, nom_g) == 1) {
        cm->state = CALMODE_FITTING;
        return 0;
    }
    cm->state = CALMODE_COMPUTED;
    return 1;
}

void calmode_refuse(calmode_t *cm, canp_reply_t *rep)
{
    rep->err = CANP_ERR_CALCHECK;
    cm->state = CALMODE_READY;
}

/* Page order per quad (23 pages): K row-major (9), Kp (3), K0 (3), scale (4),
 * bias (4). Page 0: g; 1..23 accel; 24..46 gyro. */
static double calmode_quad_page(const cal_quad_t *q, uint32_t k)
{
    if (k < 9u) {
        return q->K[k / 3u][k % 3u];
    }
    if (k < 12u) {
        return q->Kp[k - 9u];
    }
    if (k < 15u) {
        return q->K0[k - 12u];
    }
    if (k < 19u) {
        return q->scale[k - 15u];
    }
    return q->bias[k - 19u];
}

uint32_t calmode_cal_page(const sins_cal_t *cal, uint32_t page)
{
    double v = 0.0;
    if (page == 0u) {
        v = cal->g_mps2;
    } else if (page < 24u) {
        v = calmode_quad_page(&cal->accel, page - 1u);
    } else if (page < CANP_CAL_PAGES) {
        v = calmode_quad_page(&cal->gyro, page - 24u);
    }
    const float f = (float)v;
    uint32_t bits;
    memcpy(&bits, &f, sizeof bits);
    return bits;
}
