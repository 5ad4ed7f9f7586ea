/*
 * therm_cal.c - the thermal compensation's configuration, built when a
 * calibration is admitted (see sins/therm_cal.h). Cold path: double, only
 * correctly rounded operations (+, -, *, /, and dmath.h's exact ldexp, frexp, llround), so the
 * host and the Cortex-M derive the same integers.
 */
#include "sins/therm_cal.h"

#include <math.h>
#include <string.h>

#include "fx.h"
#include "scratch.h"
#include "dmath.h"

static int32_t therm_fail(cal_where_t *w, int32_t err, int32_t index)
{
    if (w != NULL) {
        w->field = "thermal";
        w->index = index;
    }
    return err;
}

/*
 * One polynomial of the model (deg terms c[k] dT^(k+1)) as P(u), u = dT/256:
 * a[k] = c[k] 256^(k+1), quantised into one Q(m) (the largest |a| in
 * [2^29, 2^30), m at most 62; all zero: m 30) into *p, and into *pa with
 * |a| (for the bound). false when m would be negative (a coefficient
 * outside its Q format).
 */
static bool therm_poly(const double c[CAL_POLY_MAX], uint8_t deg, therm_poly_t *p, therm_poly_t *pa)
{
    double maxabs = 0.0;
    for (uint32_t k = 0u; k < deg && k < THERM_DEG_MAX; k++) {
        maxabs = dmath_fmax(maxabs, fabs(dmath_ldexp(c[k], 8 * (int)(k + 1u))));
    }
    const int e = dmath_frexp_exp(maxabs); /* 0: e 0, m 30 */
    const int m = 30 - e;
    p->m = (uint8_t)(m > 62 ? 62 : m);
    pa->m = p->m;
    for (uint32_t k = 0u; k < THERM_DEG_MAX; k++) {
        const int32_t v = (k < deg) ? (int32_t)dmath_llround(dmath_ldexp(c[k], 8 * (int)(k + 1u) + (int)p->m)) : 0;
        p->a[k] = v; /* |v| <= 2^30 */
        pa->a[k] = v < 0 ? -v : v;
    }
    return m >= 0;
}

int32_t therm_build_quad(const cal_quad_t *q, const cal_nominal_t *nom, therm_quad_cfg_t *out,
                         cal_where_t *where)
{
    /* the result in place, or (a check) in the cold-path scratch
     * (scratch.h: owner therm_build_quad, under the admission); on a
     * refusal *out is partly written (the admission's rule) */
    therm_quad_cfg_t *const t = out != NULL ? out : &sins_scratch.u.load.step.therm;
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
    t->tref_q38 = (int64_t)dmath_llround(dmath_ldexp(m->t_ref_c, 38));
    /* the clamping range in centi-degrees (rounded: within 0.005 C of the
     * model's), and the largest |u| the board computes there: the integer u
     * of therm_update at both ends, plus 2 LSB */
    t->tmin_cdeg = (int32_t)dmath_llround(m->t_min_c * 100.0);
    t->tmax_cdeg = (int32_t)dmath_llround(m->t_max_c * 100.0);
    int64_t umax = 0;
    for (uint32_t e = 0u; e < 2u; e++) {
        const int64_t u = fx_asr((int64_t)(e == 0u ? t->tmin_cdeg : t->tmax_cdeg) * THERM_U_MUL - t->tref_q38,
                                 THERM_U_SHIFT);
        umax = (u < 0 ? -u : u) > umax ? (u < 0 ? -u : u) : umax;
    }
    umax += 2; /* < 185/256 of 2^30 */
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        if ((nom->present & (1u << j)) == 0u) {
            continue;
        }
        /* The bounds: the board's own integer Horner (therm_eval) of the
         * absolute quantised coefficients at umax bounds |P| at every
         * temperature of the range (monotone in u and in each coefficient,
         * its rounding included). With |P_s| <= 1/16, g <= 16/15 and
         * |1 - g| <= 1/15, so |h| <= |bias| / 15 + 16/15 |P_b|
         * < 2^24 / 15 + 2^21 * 16/15 < 2^22 = THERM_H_MAX_COUNTS for every
         * bias within full scale (< 2^24): h needs no check of its own. The
         * fit residual (an FDI floor) must be >= 0. */
        therm_poly_t ab;
        therm_poly_t as;
        if (!therm_poly(m->bias_poly[j], m->bias_deg[j], &t->pb[j], &ab) ||
            !therm_poly(m->scale_poly[j], m->scale_deg[j], &t->ps[j], &as)) {
            return therm_fail(where, -SINS_ECAL_FIXED, (int32_t)j);
        }
        if (therm_eval(&as, (int32_t)umax, 30u) > (INT64_C(1) << 26) || /* 1/16 in Q30 */
            therm_eval(&ab, (int32_t)umax, 16u) >= (INT64_C(1) << 37) || /* 2^21 counts in Q16 */
            !(m->resid[j] >= 0.0 && m->resid[j] < THERM_PB_MAX_COUNTS)) {
            return therm_fail(where, -SINS_ECAL_THERMAL, (int32_t)j);
        }
        t->bias_q16[j] = (int64_t)dmath_llround(dmath_ldexp(q->bias[j], 16)); /* |bias| < fs < 2^24 */
    }
    return SINS_OK;
}
