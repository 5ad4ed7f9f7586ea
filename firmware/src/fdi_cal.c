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
#include "dmath.h"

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

/* ---- Floors: what the calibration cannot know (docs/fdi.md, "Floors").
 * Each test's tolerance is the noise the calibration measured plus a floor
 * from the calibration's own residuals (sins-cal/1 "resid": the parity
 * residual and |x| - g left over its still poses) and from the thermal
 * fit's residual per sensor ("thermal.resid", counts). Without them every
 * floor is 0 and the thresholds are the noise's alone. ---- */

/* sum_j (a[j] b[j])^2 over n entries (the floors' root-sum-squares). */
static double fdi_ss(const double *a, const double *b, uint32_t n)
{
    double v = 0.0;
    for (uint32_t j = 0u; j < n; j++) {
        const double t = a[j] * b[j];
        v += t * t;
    }
    return v;
}

/* The floors of one quad with rows cn (output units per count): the parity
 * residual's (the calibration's parity residual and each sensor's thermal
 * residual through the residual row), and the two terms of the gravity
 * test's for the leave-k-out triads x + g_k r, whose error is the triad's
 * plus g_k times the residual's: ex2 = (|x| - g left by the calibration)^2
 * + the thermal residuals through the triad's rows (bounding the error's
 * projection on any direction), root-sum-square; then the floor of triad k
 * is sqrt(ex2 + |g_k|^2 parity^2) (fdi_build_quad). */
typedef sins_scratch_floor_t fdi_floor_t; /* tres (counts), parity (output units), ex2 */

static void fdi_floors(const cal_quad_t *q, double cn[QUAD_N][QUAD_N], fdi_floor_t *f)
{
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        f->tres[j] = q->has_thermal ? q->thermal.resid[j] : 0.0;
    }
    const double rp = q->has_resid ? q->resid.parity : 0.0;
    const double rn = q->has_resid ? q->resid.norm : 0.0;
    f->parity = sqrt(rp * rp + fdi_ss(cn[QUAD_ROW_R], f->tres, QUAD_N));
    f->ex2 = rn * rn + fdi_ss(cn[0], f->tres, QUAD_N) + fdi_ss(cn[1], f->tres, QUAD_N) +
             fdi_ss(cn[2], f->tres, QUAD_N);
}

/* The single-sample threshold in sigma_r for a residual bias of up to beta
 * sigma_r: k' = k + sqrt(beta^2 + c^2) - c (c = FDI_FLOOR_C), which keeps
 * the two-sided false-alarm rate at or below that of k without a bias
 * (about k + 2.6 beta^2 for small beta, k + beta - 0.13 for large). */
static double fdi_thr_k(double beta)
{
    const double c = FDI_FLOOR_C;
    return (double)FDI_K_THR_X100 / 100.0 + sqrt(beta * beta + c * c) - c;
}

/* A gyro quad whose axes were never calibrated: K the identity and Kp the
 * ideal diagonal 1/sqrt(3), bit for bit (a six-position calibration keeps
 * the gyro axes it was given; the nominal quad has them; sins-cal/1 writes
 * doubles with 17 digits, so they read back exactly). */
static bool fdi_axes_nominal(const cal_quad_t *q)
{
    const double d = 1.0 / sqrt(3.0);
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            uint64_t u; /* compared as bits: one integer compare each */
            memcpy(&u, &q->K[i][j], sizeof u);
            if (u != (i == j ? UINT64_C(0x3FF0000000000000) : 0u)) {
                return false;
            }
        }
    }
    uint64_t ud;
    memcpy(&ud, &d, sizeof ud);
    for (uint32_t i = 0u; i < 3u; i++) {
        uint64_t u;
        memcpy(&u, &q->Kp[i], sizeof u);
        if (u != ud) {
            return false;
        }
    }
    return true;
}

/* The allowance of a gyro residual for nominal axes, per rad/s of |w|_1:
 * each sensor's axis and scale off by up to FDI_NOMINAL_AXIS_UNC (relative)
 * through the residual row (sum_j |c_rj| s_j: 2.73 for the board's
 * geometry); 0 for calibrated axes. */
static double fdi_rate_unc(const cal_quad_t *q, const double cr[QUAD_N])
{
    if (!fdi_axes_nominal(q)) {
        return 0.0;
    }
    double e = 0.0;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        e += fabs(cr[j]) * q->scale[j];
    }
    return FDI_NOMINAL_AXIS_UNC * e;
}

/* ceil(x) for 0 <= x < 2^31, exactly, as an int32 (through dmath_llround). */
static int32_t fdi_ceil(double x)
{
    int32_t v = (int32_t)dmath_llround(x);
    return ((double)v < x) ? v + 1 : v;
}

static int32_t fdi_q(double v, int bits, double lim, int32_t *out)
{
    const double x = dmath_ldexp(v, bits);
    if (!(fabs(x) < lim)) {
        return -SINS_ECAL_FIXED;
    }
    *out = (int32_t)dmath_llround(x);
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
    double(*const mv)[LEVER_TERMS] = sins_scratch.u.load.step.fdi.mv;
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
#if defined(__GNUC__)
__attribute__((noinline)) /* its frame beside, not in, fdi_build_quad's (stack budget) */
#endif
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
    const double wmax = dmath_fmin(1048576.0, dmath_floor((2147483647.0 - (double)d->thr_q) * 65536.0 / (sq + 1.0)));
    const double a = dmath_fmin(vb * q32, wmax * wmax);
    const double c = dmath_fmin(vk * q32 * dmath_ldexp(1.0, (int)FDI_BLOCK_LOG2) / (double)rate_hz, 1099511627776.0);
    double nmax = dmath_floor(FDI_WANDER_T_MAX_S * (double)rate_hz / dmath_ldexp(1.0, (int)FDI_BLOCK_LOG2));
    if (c > 0.0) {
        nmax = dmath_fmin(nmax, dmath_ceil((wmax * wmax - a) / c));
    } else {
        nmax = 0.0;
    }
    d->wan_a_q32 = (uint64_t)dmath_llround(a);
    d->wan_c_q32 = (uint64_t)dmath_llround(c);
    d->wan_n_max = (uint32_t)dmath_fmax(0.0, nmax);
    d->wan_max_q16 = (int32_t)dmath_fmax(0.0, wmax);
    d->sig_q = (int32_t)dmath_llround(sq);
    d->wander = true;
}

/* The detection's thresholds of a quad with a diagonal (sins/fdi.h
 * fdi_quad_par_t): the single-sample threshold and the CUSUM reference from
 * the residual's noise and its floor, the z scaling, and for a gyro with
 * nominal axes the rate allowance. 0 or -SINS_ECAL_NOISE / -SINS_ECAL_FIXED
 * with *where. */
static int32_t fdi_build_detect(fdi_quad_par_t *d, const cal_quad_t *q, double cn[QUAD_N][QUAD_N],
                                const double sig[QUAD_N], uint32_t frac, bool gyro,
                                const fdi_floor_t *fl, cal_where_t *where)
{
    /* Residual noise: sigma_r^2 = sum_j (c_rj sigma_j)^2, in output units. */
    const double s2 = fdi_ss(cn[QUAD_ROW_R], sig, QUAD_N);
    const double sq = dmath_ldexp(sqrt(s2), (int)frac);
    /* the floor in sigma_r: the threshold and the CUSUM reference allow
     * for a residual bias of that size (fdi_floor_parity) */
    const double beta = dmath_ldexp(fl->parity, (int)frac) / sq;
    const double kthr = fdi_thr_k(beta);
    if (!(sq >= 1.0) || !(sq * kthr < 2147483647.0) || !(beta < FDI_FLOOR_MAX)) {
        return fdi_fail(where, -SINS_ECAL_NOISE, beta < FDI_FLOOR_MAX ? "noise" : "resid", -1);
    }
    d->thr_q = (int32_t)dmath_llround(sq * kthr);
    d->cus_k_q16 = (int32_t)dmath_llround(dmath_ldexp((double)FDI_CUSUM_K_Q16 / 65536.0 + beta, 16));
    if (gyro) {
        /* nominal gyro axes: allowance per rad/s of |w|_1, in Q16 */
        d->runc_q16 = (int32_t)dmath_llround(dmath_ldexp(fdi_rate_unc(q, cn[QUAD_ROW_R]), 16));
    }
    /* the noise refinement (fdi.c fdi_refine) learns from the residual's own
     * spread: not where the rate allowance shrinks it in turns */
    d->refine = d->runc_q16 == 0;
    /* z: r clipped to 17 sigma_r, shifted left by sh (still < 2^31), times
     * isig_m, high word: z = r 2^16 / sigma_r. */
    const double rcl = 17.0 * sq;
    d->rclip = rcl < 2147483647.0 ? fdi_ceil(rcl) : 2147483647;
    uint32_t sh = 0u;
    while (sh < 30u && dmath_ldexp((double)d->rclip, (int)sh + 1) < 2147483647.0) {
        sh++;
    }
    d->isig_sh = sh;
    const double m = dmath_ldexp(1.0, 48 - (int)sh) / sq;
    if (!(m >= 1.0 && m < 2147483647.0)) {
        return fdi_fail(where, -SINS_ECAL_FIXED, "noise", -1);
    }
    d->isig_m = (int32_t)dmath_llround(m);
    return SINS_OK;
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
    sins_scratch_fdi_t *const s = &sins_scratch.u.load.step.fdi;
    memset(s, 0, sizeof *s);
    fdi_quad_par_t *const d = dry ? &s->par : &out->p;
    double(*const cn)[QUAD_N] = s->cn;
    double *const on = s->on;
    cal_quad_rows(q, diag, cn, on);
    fdi_floor_t *const fl = &s->floor;
    fdi_floors(q, cn, fl);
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
    const double blk = dmath_ldexp(1.0, (int)FDI_BLOCK_LOG2);
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        d->d2_thr[j] = fdi_ceil(3.0 * sqrt(6.0) * sig[j]);
        double p = 1.0 / (2.0 * sig[j] * sqrt(SINS_PI));
        p = p < 0.9 ? p : 0.9; /* p > 0: fmin without its 78 bytes */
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
        d->bsum_q4[j] = (int64_t)dmath_llround(16.0 * blk * q->bias[j]);
        /* quiet bound: Earth rate, 5 sigma of the block mean, the floor of 3
         * thermal-fit residuals (the bias the model may miss) */
        d->tol_lo_q4[j] = (int64_t)dmath_llround(
            16.0 * blk * (FDI_EARTH_RATE_RADS * q->scale[j] + 5.0 * sm + 3.0 * fl->tres[j]));
        d->tol_still_q4[j] = (int64_t)dmath_llround(16.0 * blk * FDI_STILL_RATE_RADS * q->scale[j]);
    }
    if (!diag) {
        /* no parity, no reconfiguration (alt[k].ok false); the lever arm
         * stays without coefficients (lever_cfg_t zero) */
        return SINS_OK;
    }
    int32_t rc0 = fdi_build_detect(d, q, cn, sig, frac, gyro, fl, where);
    if (rc0 < 0) {
        return rc0;
    }
    {
        /* the bias wander allowance over the floored threshold (issue 16) */
        const double sr = sqrt(fdi_ss(cn[QUAD_ROW_R], sig, QUAD_N));
        fdi_wander_build(q, cn, sr, dmath_ldexp(sr, (int)frac), rate_hz, d);
    }
    static const double one[QUAD_N] = {1.0, 1.0, 1.0, 1.0};
    const double rr = fdi_ss(cn[QUAD_ROW_R], one, QUAD_N);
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
        double gk[3];
        for (uint32_t i = 0u; i < 3u; i++) {
            double num = 0.0;
            for (uint32_t j = 0u; j < QUAD_N; j++) {
                num += (ca[i][j] - cn[i][j]) * cn[QUAD_ROW_R][j];
            }
            gk[i] = num / rr;
            rc = fdi_q(gk[i], 16, 1073741824.0, &alt->gk_q16[i]);
            if (rc < 0) {
                return fdi_fail(where, rc, "K", (int32_t)k);
            }
            for (uint32_t b = 0u; b < 3u; b++) {
                double v = 0.0;
                for (uint32_t j = 0u; j < QUAD_N; j++) {
                    v += ca[i][j] * ca[b][j] * sig[j] * sig[j];
                }
                v = dmath_ldexp(v / blk, (int)frac + (int)frac); /* Q(2F) of the block mean */
                v = dmath_ldexp(v, 40 - 2 * (int)frac);          /* as Q40 in output units^2 */
                if (!(v < 1099511627776.0)) {
                    return fdi_fail(where, -SINS_ECAL_NOISE, "noise", -1);
                }
                alt->cov_q40[i][b] = (int64_t)dmath_llround(v);
            }
        }
        if (fdi_q(sqrt(fl->ex2 + fdi_ss(gk, one, 3u) * fl->parity * fl->parity), 20, 2147483647.0,
                  &alt->gfloor_q20) < 0) {
            return fdi_fail(where, -SINS_ECAL_FIXED, "resid", -1);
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
