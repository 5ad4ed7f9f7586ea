/*
 * fdi_cal.c - the FDI and lever-arm configuration, built when a calibration
 * is admitted (never per sample; uses double): thresholds from the
 * calibrated noise, reconstruction sets without each sensor, leave-one-out
 * gains and covariances for the gravity test, Earth-rate bounds, lever-arm
 * coefficients. Formats: sins/fdi.h, sins/lever.h, docs/fdi.md.
 */
#include "sins/fdi_cal.h"
#include "scratch.h"

#include <math.h>
#include <string.h>

static void fdi_axis(const cal_quad_t *q, uint32_t j, double u[3])
{
    for (uint32_t a = 0u; a < 3u; a++) {
        u[a] = (j < 3u) ? q->K[j][a] : q->Kp[a];
    }
}

/* Rows without sensor k: the triad from the other three (column k zero),
 * the residual row kept (all four sensors). Returns false when the three
 * remaining axes are (nearly) coplanar. */
static bool fdi_rows_alt(const cal_quad_t *q, uint32_t k, double cn[QUAD_N][QUAD_N],
                         const double on[QUAD_N], double c[QUAD_N][QUAD_N], double o[QUAD_N])
{
    memcpy(c, cn, sizeof(double) * QUAD_N * QUAD_N);
    memcpy(o, on, sizeof(double) * QUAD_N);
    if (k == QUAD_D) {
        return true; /* the normal triad does not use the diagonal sensor */
    }
    uint32_t rem[3];
    uint32_t n = 0u;
    double h[3][3];
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        if (j != k) {
            rem[n] = j;
            fdi_axis(q, j, h[n]);
            n++;
        }
    }
    double hinv[3][3] = {{0.0}};
    if (!(fabs(cal_inv3((const double(*)[3])h, hinv)) > 1e-3)) {
        return false;
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        o[i] = 0.0;
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            c[i][j] = 0.0;
        }
        for (uint32_t m = 0u; m < 3u; m++) {
            const uint32_t j = rem[m];
            c[i][j] = hinv[i][m] / q->scale[j];
            o[i] -= c[i][j] * q->bias[j];
        }
    }
    return true;
}

double fdi_noise_counts(const cal_quad_t *q, uint32_t j, bool gyro)
{
    if (q->has_noise) {
        return q->noise[j];
    }
    return (gyro ? FDI_NOISE_DEFAULT_GYRO_RADS : FDI_NOISE_DEFAULT_ACCEL_MPS2) * q->scale[j];
}

static int32_t fdi_q(double v, int bits, double lim, int32_t *out)
{
    const double x = ldexp(v, bits);
    if (!(fabs(x) < lim)) {
        return -SINS_ECAL_FIXED;
    }
    *out = (int32_t)llround(x);
    return SINS_OK;
}

static int32_t fdi_fail(cal_where_t *w, int32_t err, const char *field, int32_t index)
{
    if (w != NULL) {
        w->field = field;
        w->index = index;
    }
    return err;
}

/* Lever coefficients of one set of rows: Q24 m (|.| < 8 m) on the rate
 * products, Q20 m*Hz (|.| < 128 m*Hz: at 1 kHz, sensors within ~0.1 m of
 * their own axis line) on the per-sample rate change. */
static int32_t fdi_lever_set(const cal_quad_t *q, double c[QUAD_N][QUAD_N], uint32_t rate_hz,
                             int32_t lev[QUAD_N][LEVER_TERMS])
{
    /* cold-path scratch (scratch.h: owner fdi_lever_set) */
    double(*const mv)[LEVER_TERMS] = sins_scratch.u.load.fdi.mv;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        double u[3];
        fdi_axis(q, j, u);
        const double *r = q->pos_m[j];
        const double ur = u[0] * r[0] + u[1] * r[1] + u[2] * r[2];
        /* u.(w x (w x r)) = w^T (sym(u r^T) - (u.r) I) w; u.(wdot x r) = wdot.(r x u) */
        mv[j][0] = u[0] * r[0] - ur;
        mv[j][1] = u[1] * r[1] - ur;
        mv[j][2] = u[2] * r[2] - ur;
        mv[j][3] = u[0] * r[1] + u[1] * r[0];
        mv[j][4] = u[0] * r[2] + u[2] * r[0];
        mv[j][5] = u[1] * r[2] + u[2] * r[1];
        mv[j][6] = r[1] * u[2] - r[2] * u[1];
        mv[j][7] = r[2] * u[0] - r[0] * u[2];
        mv[j][8] = r[0] * u[1] - r[1] * u[0];
    }
    for (uint32_t i = 0u; i < QUAD_N; i++) {
        for (uint32_t m = 0u; m < LEVER_TERMS; m++) {
            double v = 0.0;
            for (uint32_t j = 0u; j < QUAD_N; j++) {
                v += c[i][j] * q->scale[j] * mv[j][m];
            }
            const int32_t rc = (m < 6u) ? fdi_q(v, 24, 134217728.0, &lev[i][m])
                                        : fdi_q(v * (double)rate_hz, 20, 134217728.0, &lev[i][m]);
            if (rc < 0) {
                return rc;
            }
        }
    }
    return SINS_OK;
}

/* The bias wander allowance (sins/fdi.h, docs/fdi.md section 1) from the
 * quad's noise model: sensor j's bias moves from its calibrated value by
 * sigma_wj(t)^2 = B_j^2 + K_j^2 t (SI units, t seconds since the load,
 * up to FDI_WANDER_T_MAX_S), independently per sensor, so the residual's
 * wander is sigma_wr^2 = sum_j (c_rj s_j)^2 sigma_wj^2; the allowance is
 * W = 3 sigma_wr / sigma_r (Q16), capped at 16 and where the threshold
 * would leave int32. sr: sigma_r in output units; sq: sigma_r, Q(F);
 * d->thr_q already set. Without "allan" the allowance stays off. */
static void fdi_wander_build(const cal_quad_t *q, double cn[QUAD_N][QUAD_N], double sr, double sq,
                             uint32_t rate_hz, fdi_quad_par_t *d)
{
    d->wander = false;
    if (!q->has_allan) {
        return;
    }
    double vb = 0.0;
    double vk = 0.0;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        const double c = cn[QUAD_ROW_R][j] * q->scale[j];
        vb += (c * q->allan.bias_instability[j]) * (c * q->allan.bias_instability[j]);
        vk += (c * q->allan.random_walk[j]) * (c * q->allan.random_walk[j]);
    }
    const double q32 = 9.0 * 4294967296.0 / (sr * sr); /* (3 / sigma_r)^2, Q32 */
    const double wmax = fmin(1048576.0, floor((2147483647.0 - (double)d->thr_q) * 65536.0 / (sq + 1.0)));
    const double a = fmin(vb * q32, wmax * wmax);
    const double c = fmin(vk * q32 * ldexp(1.0, (int)FDI_BLOCK_LOG2) / (double)rate_hz, 1099511627776.0);
    double nmax = floor(FDI_WANDER_T_MAX_S * (double)rate_hz / ldexp(1.0, (int)FDI_BLOCK_LOG2));
    if (c > 0.0) {
        nmax = fmin(nmax, ceil((wmax * wmax - a) / c));
    } else {
        nmax = 0.0;
    }
    d->wan_a_q32 = (uint64_t)llround(a);
    d->wan_c_q32 = (uint64_t)llround(c);
    d->wan_n_max = (uint32_t)fmax(0.0, nmax);
    d->wan_max_q16 = (int32_t)fmax(0.0, wmax);
    d->sig_q = (int32_t)llround(sq);
    d->wander = true;
}

int32_t fdi_build_quad(uint32_t qi, const cal_quad_t *q, const cal_nominal_t *nom,
                       uint32_t rate_hz, bool lever, fdi_quad_cfg_t *out, lever_cfg_t *lev,
                       cal_where_t *where)
{
    const bool gyro = qi == FDI_GYRO;
    const uint32_t frac = gyro ? SINS_GYRO_FRAC : SINS_ACCEL_FRAC;
    const bool diag = (nom->present & (1u << QUAD_D)) != 0u;
    const bool dry = out == NULL;
    /* Cold-path scratch (scratch.h: owner fdi_build_quad; the board's stack
     * budget is 1 KiB); the admission runs in the one application thread.
     * A dry run writes its results into the scratch sinks: the parameters,
     * one reconfiguration set and one lever set at a time. */
    sins_scratch_fdi_t *const s = &sins_scratch.u.load.fdi;
    memset(s, 0, sizeof *s);
    fdi_quad_par_t *const d = dry ? &s->par : &out->p;
    double(*const cn)[QUAD_N] = s->cn;
    double *const on = s->on;
    cal_quad_rows(q, diag, cn, on);
    double *const sig = s->sig;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        sig[j] = fdi_noise_counts(q, j, gyro);
        if (!(sig[j] > 0.0)) {
            return fdi_fail(where, -SINS_ECAL_NOISE, "noise", (int32_t)j);
        }
    }
    if (!dry) {
        memset(out, 0, sizeof *out);
    }
    d->enabled = true;
    d->present = nom->present;
    d->has_resid = diag;
    d->fs = nom->fs_counts;
    d->raw_sums = gyro;
    const double blk = ldexp(1.0, (int)FDI_BLOCK_LOG2);
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        d->d2_thr[j] = (int32_t)ceil(3.0 * sqrt(6.0) * sig[j]);
        double p = 1.0 / (2.0 * sig[j] * sqrt(SINS_PI));
        p = fmin(p, 0.9);
        /* a run of n equal counts has probability p^(n-1) < 1e-12: n is the
         * smallest with p^n <= 1e-12, i.e. ceil(12 ln 10 / -ln p), found by
         * multiplying (no log on the board: 1.2 KB of flash); whole
         * mini-blocks without change: one more than n needs */
        if (p > 0.5) {
            d->stuck_n[j] = UINT16_MAX; /* sigma < ~0.56 count: quantisation holds
                                           healthy counts still; stuck test off */
        } else {
            uint32_t n = 1u;
            for (double pn = p; pn > 1e-12 && n < 40u; n++) { /* p <= 1/2: n <= 40 */
                pn *= p;
            }
            const uint32_t mini = 1u << FDI_MINI_LOG2;
            const uint32_t blocks = (n + mini - 1u) / mini;
            d->stuck_n[j] = (uint16_t)(blocks < 2u ? 2u : (blocks > 12u ? 12u : blocks));
        }
        const double sm = sig[j] / sqrt(blk);
        d->bsum_q4[j] = (int64_t)llround(16.0 * blk * q->bias[j]);
        d->tol_lo_q4[j] = (int64_t)llround(16.0 * blk * (FDI_EARTH_RATE_RADS * q->scale[j] + 5.0 * sm));
        d->tol_still_q4[j] = (int64_t)llround(16.0 * blk * FDI_STILL_RATE_RADS * q->scale[j]);
    }
    if (!diag) {
        /* no parity, no reconfiguration (alt[k].ok false); the lever arm
         * stays without coefficients (lever_cfg_t zero) */
        return SINS_OK;
    }
    /* Residual noise: sigma_r^2 = sum_j (c_rj sigma_j)^2, in output units. */
    double s2 = 0.0;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        s2 += (cn[QUAD_ROW_R][j] * sig[j]) * (cn[QUAD_ROW_R][j] * sig[j]);
    }
    const double sq = ldexp(sqrt(s2), (int)frac);
    if (!(sq >= 1.0) || !(sq * FDI_K_THR_X100 / 100.0 < 2147483647.0)) {
        return fdi_fail(where, -SINS_ECAL_NOISE, "noise", -1);
    }
    d->thr_q = (int32_t)llround(sq * FDI_K_THR_X100 / 100.0);
    fdi_wander_build(q, cn, sqrt(s2), sq, rate_hz, d);
    /* z: r clipped to 17 sigma_r, shifted left by sh (still < 2^31), times
     * isig_m, high word: z = r 2^16 / sigma_r. */
    const double rcl = 17.0 * sq;
    d->rclip = (int32_t)fmin(2147483647.0, ceil(rcl));
    uint32_t sh = 0u;
    while (sh < 30u && ldexp((double)d->rclip, (int)sh + 1) < 2147483647.0) {
        sh++;
    }
    d->isig_sh = sh;
    const double m = ldexp(1.0, 48 - (int)sh) / sq;
    if (!(m >= 1.0 && m < 2147483647.0)) {
        return fdi_fail(where, -SINS_ECAL_FIXED, "noise", -1);
    }
    d->isig_m = (int32_t)llround(m);
    double rr = 0.0;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        rr += cn[QUAD_ROW_R][j] * cn[QUAD_ROW_R][j];
    }
    for (uint32_t k = 0u; k < QUAD_N; k++) {
        double(*const ca)[QUAD_N] = s->ca;
        double *const oa = s->oa;
        fdi_alt_t *const alt = dry ? &s->alt : &out->alt[k];
        alt->ok = fdi_rows_alt(q, k, cn, on, ca, oa);
        if (!alt->ok) {
            continue;
        }
        int32_t rc = cal_rows_to_coef(ca, oa, frac, nom->fs_counts, true, &alt->coef);
        if (rc < 0) {
            return fdi_fail(where, rc, "K", (int32_t)k);
        }
        for (uint32_t i = 0u; i < 3u; i++) {
            double num = 0.0;
            for (uint32_t j = 0u; j < QUAD_N; j++) {
                num += (ca[i][j] - cn[i][j]) * cn[QUAD_ROW_R][j];
            }
            rc = fdi_q(num / rr, 16, 1073741824.0, &alt->gk_q16[i]);
            if (rc < 0) {
                return fdi_fail(where, rc, "K", (int32_t)k);
            }
            for (uint32_t b = 0u; b < 3u; b++) {
                double v = 0.0;
                for (uint32_t j = 0u; j < QUAD_N; j++) {
                    v += ca[i][j] * ca[b][j] * sig[j] * sig[j];
                }
                v = ldexp(v / blk, (int)frac + (int)frac); /* Q(2F) of the block mean */
                v = ldexp(v, 40 - 2 * (int)frac);          /* as Q40 in output units^2 */
                if (!(v < 1099511627776.0)) {
                    return fdi_fail(where, -SINS_ECAL_NOISE, "noise", -1);
                }
                alt->cov_q40[i][b] = (int64_t)llround(v);
            }
        }
        if (lever) {
            rc = fdi_lever_set(q, ca, rate_hz, dry ? s->lev : lev->c[1u + k]);
            if (rc < 0) {
                return fdi_fail(where, rc, "pos_m", -1);
            }
        }
    }
    if (lever) {
        const int32_t rc = fdi_lever_set(q, cn, rate_hz, dry ? s->lev : lev->c[0]);
        if (rc < 0) {
            return fdi_fail(where, rc, "pos_m", -1);
        }
    }
    return SINS_OK;
}
