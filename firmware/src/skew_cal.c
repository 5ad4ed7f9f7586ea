/*
 * skew_cal.c - the inter-chip skew's cold side (sins/skew.h): K0 at load,
 * and between samples the fit of a completed block (double: not on the
 * per-sample path). docs/fdi.md "Inter-chip skew".
 */
#include "sins/skew_cal.h"

#include <math.h>
#include <string.h>

#include "sins/cal.h"
#include "sins/fdi.h"
#include "sins/fdi_cal.h"
#include "dmath.h"

/* The compensation is switched on when the skew's own estimate (the
 * centred derivative, which shares no sample's noise with r) is this many
 * standard deviations from 0 and the predictor's fit explains a chi-square
 * (SKEW_TAPS degrees of freedom) of at least SKEW_F_ON: with no skew
 * neither happens (P < 1e-20), so r stays untouched bit for bit. */
#define SKEW_T_ON 10.0
#define SKEW_F_ON 100.0
#define SKEW_H2_MAX 16.0 /* sum h_k^2 <= 16 alpha^2 */
#define SKEW_RIDGE 0x1p-10 /* Gram matrix diagonal * (1 + 2^-7, then x 8 while not positive definite) */

/* K0 = -c_r,xyz C_xyz^-1 (both rows in the quad's Q(n): the scale cancels). */
static bool skew_k0(const quad_coef_t *q, int32_t k0_q30[3])
{
    double m[3][3];
    double inv[3][3];
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            m[i][j] = dmath_ldexp((double)q->c[i][j], -30);
        }
    }
    if (cal_inv3((const double(*)[3])m, inv) == 0.0) {
        return false;
    }
    for (uint32_t j = 0u; j < 3u; j++) {
        double k = 0.0;
        for (uint32_t i = 0u; i < 3u; i++) {
            k -= dmath_ldexp((double)q->c[QUAD_ROW_R][i], -30) * inv[i][j];
        }
        if (!(fabs(k) < 1.9)) {
            return false;
        }
        k0_q30[j] = (int32_t)dmath_llround(dmath_ldexp(k, 30));
    }
    return true;
}

/* sigma^2 of K0 x's noise in Q(F)^2: the residual row's x, y, z part
 * with the calibration's noise (counts). */
static int64_t skew_ny2(const quad_coef_t *q, const cal_quad_t *cq, bool gyro)
{
    double v = 0.0;
    for (uint32_t j = 0u; j < 3u; j++) {
        const double c = dmath_ldexp((double)q->c[QUAD_ROW_R][j], -(int)q->shift);
        const double nz = fdi_noise_counts(cq, j, gyro);
        v += c * c * nz * nz;
    }
    return (v > 0.0 && v < 0x1p40) ? (int64_t)dmath_llround(v) : 0;
}

void skew_build(const quad_coef_t *accel, const quad_coef_t *gyro, const cal_quad_t *ca, const cal_quad_t *cg,
                uint32_t rate_hz, skew_cfg_t *c)
{
    memset(c, 0, sizeof *c);
    c->rate_hz = rate_hz;
    if (rate_hz == 0u) {
        return;
    }
    if (ca != NULL && accel->has_resid && skew_k0(accel, c->q[FDI_ACCEL].k0_q30)) {
        c->q[FDI_ACCEL].on = true;
        c->q[FDI_ACCEL].ny2 = skew_ny2(accel, ca, false);
    }
    if (cg != NULL && gyro->has_resid && skew_k0(gyro, c->q[FDI_GYRO].k0_q30)) {
        c->q[FDI_GYRO].on = true;
        c->q[FDI_GYRO].ny2 = skew_ny2(gyro, cg, true);
    }
    c->on = c->q[FDI_ACCEL].on || c->q[FDI_GYRO].on;
}

#define SKEW_TRI(i, j) ((i) * ((i) + 1u) / 2u + (j)) /* packed lower triangle, j <= i */

/* Solve G h = b (G symmetric positive definite, its lower triangle packed
 * in g, overwritten by the Cholesky factor); false when G is not positive
 * definite. */
static bool skew_chol(double g[SKEW_TAPS * (SKEW_TAPS + 1u) / 2u], const double b[SKEW_TAPS],
                      double h[SKEW_TAPS])
{
    const uint32_t n = SKEW_TAPS;
    for (uint32_t j = 0u; j < n; j++) {
        double d = g[SKEW_TRI(j, j)];
        for (uint32_t k = 0u; k < j; k++) {
            d -= g[SKEW_TRI(j, k)] * g[SKEW_TRI(j, k)];
        }
        if (!(d > 0.0)) {
            return false;
        }
        g[SKEW_TRI(j, j)] = sqrt(d);
        for (uint32_t i = j + 1u; i < n; i++) {
            double v = g[SKEW_TRI(i, j)];
            for (uint32_t k = 0u; k < j; k++) {
                v -= g[SKEW_TRI(i, k)] * g[SKEW_TRI(j, k)];
            }
            g[SKEW_TRI(i, j)] = v / g[SKEW_TRI(j, j)];
        }
    }
    for (uint32_t i = 0u; i < n; i++) { /* L z = b, z in h */
        double v = b[i];
        for (uint32_t k = 0u; k < i; k++) {
            v -= g[SKEW_TRI(i, k)] * h[k];
        }
        h[i] = v / g[SKEW_TRI(i, i)];
    }
    for (uint32_t ii = n; ii-- > 0u;) { /* L^T h = z */
        double v = h[ii];
        for (uint32_t k = ii + 1u; k < n; k++) {
            v -= g[SKEW_TRI(k, ii)] * h[k];
        }
        h[ii] = v / g[SKEW_TRI(ii, ii)];
    }
    return true;
}

static void skew_fit(const skew_cfg_t *cfg, const skew_quad_cfg_t *c, skew_quad_state_t *s)
{
    const int64_t *sm = s->s;
    const double n = (double)sm[SKEW_S_N];
    const double rr = (double)sm[SKEW_S_RR];
    const double rd = (double)sm[SKEW_S_RD];
    const double dd = (double)sm[SKEW_S_DD];
    bool sig = false;
    double alpha_sig = 0.0;
    s->tau_ns = 0;
    s->tau_sd_ns = 0;
    if (n > 2.0 * SKEW_BLOCK - 1.0 && dd > 0.0 && rr > 0.0) {
        /* the skew's own estimate: alpha = tau / T from r_{n-3} against the
         * centred derivative at n - 3 (no sample in common with r_{n-3}) */
        const double alpha = rd / dd;
        const double var_e = dmath_fmax(rr - alpha * rd, rr * 1e-6) / n;
        const double sd = sqrt(var_e / dd);
        const double per_ns = 1e9 / (double)cfg->rate_hz;
        if (fabs(alpha) > SKEW_T_ON * sd && fabs(alpha) < 1.0) {
            sig = true;
            alpha_sig = alpha;
            s->tau_ns = (int32_t)dmath_llround(alpha * per_ns);
            s->tau_sd_ns = (int32_t)dmath_fmax(1.0, dmath_round(sd * per_ns));
        }
    }
    bool on = false;
    bool solved = false;
    double h[SKEW_TAPS] = {0};
    if (sig) {
        /* the Gram matrix from the decimated lag products (Toeplitz): not
         * positive definite by construction, so the ridge grows until it is */
        /* ridge = SKEW_RIDGE 8^t, below 1 */
        for (uint32_t t = 0u; !solved && dmath_ldexp(SKEW_RIDGE, (int)(3u * t)) < 1.0; t++) {
            const double ridge = dmath_ldexp(SKEW_RIDGE, (int)(3u * t));
            double g[SKEW_TAPS * (SKEW_TAPS + 1u) / 2u];
            double b[SKEW_TAPS];
            for (uint32_t i = 0u; i < SKEW_TAPS; i++) {
                for (uint32_t j = 0u; j <= i; j++) {
                    g[SKEW_TRI(i, j)] = (double)sm[SKEW_S_R + i - j];
                }
                g[SKEW_TRI(i, i)] *= 1.0 + ridge;
                b[i] = (double)sm[SKEW_S_C + i];
            }
            /* r carries -K0 x's noise, dy_0 +K0 x's noise: their expected
             * product (sigma_y^2 per sum, the calibration's noise) taken out */
            b[0] += n * (double)c->ny2;
            if (skew_chol(g, b, h)) {
                solved = true;
                double expl = 0.0;
                double h2 = 0.0;
                for (uint32_t i = 0u; i < SKEW_TAPS; i++) {
                    expl += b[i] * h[i];
                    h2 += h[i] * h[i];
                }
                const double var = (rr - expl) / n;
                on = var > 0.0 && expl / var > SKEW_F_ON;
                /* a predictor of a skew alpha has gains of order alpha (sum
                 * h^2 about 3 alpha^2 on the vibrating flights): a fit far
                 * beyond (an ill-conditioned block) is not taken */
                solved = solved && h2 <= SKEW_H2_MAX * alpha_sig * alpha_sig;
            }
        }
    }
    if (sig && (!solved || !on)) {
        return; /* keep the predictor in force (none yet: off) */
    }
    s->comp = false;
    for (uint32_t i = 0u; i < SKEW_TAPS; i++) {
        double v = on ? dmath_ldexp(h[i], 24) : 0.0;
        v = dmath_fmin(dmath_fmax(v, -(double)SKEW_H_MAX_Q24), (double)SKEW_H_MAX_Q24);
        s->h_q24[i] = (int32_t)dmath_llround(v);
        s->comp = s->comp || s->h_q24[i] != 0;
    }
}

void skew_idle(const skew_cfg_t *c, skew_state_t *s)
{
    for (uint32_t q = 0u; q < 2u; q++) {
        skew_quad_state_t *qs = &s->q[q];
        if (!c->q[q].on || !qs->ready) {
            continue;
        }
        skew_fit(c, &c->q[q], qs);
        for (uint32_t i = 0u; i < SKEW_S_COUNT; i++) { /* forget: 1/8 per block */
            qs->s[i] -= qs->s[i] / 8;
        }
        qs->ready = false;
    }
}

int32_t skew_estimate_ns(const skew_state_t *s, int32_t *sd_ns)
{
    double wsum = 0.0;
    double v = 0.0;
    for (uint32_t q = 0u; q < 2u; q++) {
        const skew_quad_state_t *qs = &s->q[q];
        if (qs->tau_sd_ns > 0) {
            const double w = 1.0 / ((double)qs->tau_sd_ns * (double)qs->tau_sd_ns);
            wsum += w;
            v += w * (double)qs->tau_ns;
        }
    }
    if (!(wsum > 0.0)) {
        if (sd_ns != NULL) {
            *sd_ns = 0;
        }
        return 0;
    }
    if (sd_ns != NULL) {
        *sd_ns = (int32_t)dmath_fmax(1.0, dmath_round(1.0 / sqrt(wsum)));
    }
    return (int32_t)dmath_llround(v / wsum);
}
