/*
 * therm_cal.c - the thermal compensation's configuration, built when a
 * calibration is admitted (see sins/therm_cal.h). Cold path: double, only
 * correctly rounded operations (+, -, *, /, ldexp, frexp, llround), so the
 * host and the Cortex-M derive the same integers.
 */
#include "sins/therm_cal.h"

#include <math.h>
#include <string.h>

#include "scratch.h"

static int32_t therm_fail(cal_where_t *w, int32_t err, int32_t index)
{
    if (w != NULL) {
        w->field = "thermal";
        w->index = index;
    }
    return err;
}

/* c (degrees C, in [-60, 125]) in centi-degrees, rounded up (dir 1) or
 * down (dir -1): the integer range lies inside the model's. */
static int32_t therm_cdeg(double c, int dir)
{
    const double x = c * 100.0;
    int32_t v = (int32_t)llround(x);
    if (dir > 0 && (double)v < x) {
        v++;
    } else if (dir < 0 && (double)v > x) {
        v--;
    }
    return v;
}

/* The polynomial in u = dT / 256 of the coefficients in dT (deg terms):
 * a[k] = c[k] 256^(k+1); the rest 0. */
static void therm_in_u(const double c[CAL_POLY_MAX], uint8_t deg, double a[THERM_DEG_MAX])
{
    double w = 256.0;
    for (uint32_t k = 0u; k < THERM_DEG_MAX; k++) {
        a[k] = (k < deg && k < CAL_POLY_MAX) ? c[k] * w : 0.0;
        w *= 256.0;
    }
}

/* sum_k |a[k]| umax^(k+1): a bound on |P(u)| for |u| <= umax */
static double therm_bound(const double a[THERM_DEG_MAX], double umax)
{
    double b = 0.0;
    double p = umax;
    for (uint32_t k = 0u; k < THERM_DEG_MAX; k++) {
        b += fabs(a[k]) * p;
        p *= umax;
    }
    return b;
}

/* Quantise a[] into one Q(m): the largest |a| in [2^29, 2^30) (m at most
 * 62; all zero: m 30). -SINS_ECAL_FIXED when m would be negative. The
 * quantised values go back into a[] (what the board evaluates). */
static int32_t therm_quant(double a[THERM_DEG_MAX], therm_poly_t *p)
{
    double maxabs = 0.0;
    for (uint32_t k = 0u; k < THERM_DEG_MAX; k++) {
        maxabs = fmax(maxabs, fabs(a[k]));
    }
    int m = 30;
    if (maxabs > 0.0) {
        int e = 0;
        (void)frexp(maxabs, &e);
        m = 30 - e;
    }
    if (m < 0) {
        return -SINS_ECAL_FIXED;
    }
    m = m > 62 ? 62 : m;
    p->m = (uint8_t)m;
    for (uint32_t k = 0u; k < THERM_DEG_MAX; k++) {
        const long long v = llround(ldexp(a[k], m));
        p->a[k] = (int32_t)v; /* |v| <= 2^30 */
        a[k] = ldexp((double)v, -m);
    }
    return SINS_OK;
}

int32_t therm_build_quad(const cal_quad_t *q, const cal_nominal_t *nom, therm_quad_cfg_t *out,
                         cal_where_t *where)
{
    /* the result in place, or (a check) in the cold-path scratch
     * (scratch.h: owner therm_build_quad, under the admission); on a
     * refusal *out is partly written (the admission's rule) */
    therm_quad_cfg_t *const t = out != NULL ? out : &sins_scratch.u.load.therm;
    memset(t, 0, sizeof *t);
    if (!q->has_thermal || nom->present == 0u) {
        return SINS_OK;
    }
    const cal_thermal_t *m = &q->thermal;
    /* the range within [-60, 125] C and not empty (NaN fails) */
    if (!(m->t_min_c >= CAL_T_MIN_C && m->t_max_c <= CAL_T_MAX_C && m->t_min_c < m->t_max_c)) {
        return therm_fail(where, -SINS_ECAL_THERMAL, -1);
    }
    t->on = true;
    t->present = nom->present;
    t->tref_q38 = (int64_t)llround(ldexp(m->t_ref_c, 38));
    /* the clamping range in centi-degrees, inside [t_min_c, t_max_c] */
    t->tmin_cdeg = therm_cdeg(m->t_min_c, 1);
    t->tmax_cdeg = therm_cdeg(m->t_max_c, -1);
    if (t->tmin_cdeg > t->tmax_cdeg) {
        return therm_fail(where, -SINS_ECAL_THERMAL, -1);
    }
    /* the largest |u| the board computes: |dT| / 256 at the range's ends,
     * plus the integer u's error (< 2 LSB of Q30) */
    const double d0 = fabs((double)t->tmin_cdeg / 100.0 - m->t_ref_c);
    const double d1 = fabs((double)t->tmax_cdeg / 100.0 - m->t_ref_c);
    const double umax = fmax(d0, d1) / 256.0 + ldexp(1.0, -29);
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        if ((nom->present & (1u << j)) == 0u) {
            continue;
        }
        double ab[THERM_DEG_MAX];
        double as[THERM_DEG_MAX];
        therm_in_u(m->bias_poly[j], m->bias_deg[j], ab);
        therm_in_u(m->scale_poly[j], m->scale_deg[j], as);
        if (therm_quant(ab, &t->pb[j]) < 0 || therm_quant(as, &t->ps[j]) < 0) {
            return therm_fail(where, -SINS_ECAL_FIXED, (int32_t)j);
        }
        /* the bounds, on the quantised coefficients (Horner's rounding adds
         * at most 3 LSB of Q(m): far inside the margins). With |P_s| <= 1/16,
         * g <= 16/15 and |1 - g| <= 1/15, so |h| <= |bias| / 15 + 16/15 |P_b|
         * < 2^24 / 15 + 2^21 * 16/15 < 2^22 = THERM_H_MAX_COUNTS for every
         * bias within full scale (< 2^24): h needs no check of its own. The
         * fit residuals (FDI floors) must be >= 0. */
        if (!(therm_bound(as, umax) <= THERM_PS_MAX) || !(therm_bound(ab, umax) < THERM_PB_MAX_COUNTS) ||
            !(m->resid[j] >= 0.0 && m->resid[j] < THERM_PB_MAX_COUNTS)) {
            return therm_fail(where, -SINS_ECAL_THERMAL, (int32_t)j);
        }
        t->bias_q8[j] = (int64_t)llround(ldexp(q->bias[j], 8)); /* |bias| < fs < 2^24 */
    }
    return SINS_OK;
}
