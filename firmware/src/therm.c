/*
 * therm.c - the thermal compensation's update and fold (see sins/therm.h).
 * Part of the per-sample path: integer only (checked by the build). The
 * bounds quoted are the ones the admission proves (therm_cal.c).
 */
#include "sins/therm.h"

#include "fx.h"

/* P(u) = ((a3 u + a2) u + a1) u of a polynomial in Q(m), u in Q30 with
 * |u| < 1 (every partial sum below |a1| + |a2| + |a3| < 3 * 2^30, every
 * product below 2^62; each step rounds to nearest), returned as
 * round(P 2^f) (f 16 or 30; the admission bounds it: |P_b| < 2^37 in Q16,
 * |P_s| <= 2^26 in Q30). Shifting left (m < f) multiplies |acc| < 3 * 2^30
 * by at most 2^30: no overflow. */
int64_t therm_eval(const therm_poly_t *p, int32_t u_q30, uint32_t f)
{
    int64_t acc = 0;
    for (uint32_t k = THERM_DEG_MAX; k-- > 0u;) {
        acc = fx_asr((acc + p->a[k]) * u_q30 + (INT64_C(1) << 29), 30u);
    }
    const uint32_t m = p->m;
    if (m > f) {
        return fx_asr(acc + (INT64_C(1) << (m - f - 1u)), m - f);
    }
    return acc * (INT64_C(1) << (f - m));
}

/* round(a b / 2^30) for |a| < 2^40, |b| < 2^31, in two partial products
 * (a = ah 2^16 + al, al in [0, 2^16): |ah b| < 2^55, al b < 2^47), with
 * two roundings: within one LSB. */
static int64_t therm_mul30(int64_t a, int32_t b)
{
    const int64_t ah = fx_asr(a, 16u);
    const int64_t al = a - ah * 65536;
    const int64_t t = ah * b + fx_asr(al * b + (INT64_C(1) << 15), 16u);
    return fx_asr(t + (INT64_C(1) << 13), 14u);
}

void therm_update(const therm_cfg_t *c, therm_state_t *s, const int32_t temp_cdeg[THERM_SITES],
                  uint32_t temp_ok, int64_t tb_a_q4[QUAD_N], int64_t tb_g_q4[QUAD_N])
{
    uint32_t flags = 0u;
    for (uint32_t q = 0u; q < 2u; q++) {
        const therm_quad_cfg_t *tq = &c->q[q];
        int64_t *tb = q == 0u ? tb_a_q4 : tb_g_q4;
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            int32_t g = INT32_C(1) << 30;
            int64_t h = 0;
            int64_t pb = 0;
            if (tq->on && (tq->present & (1u << j)) != 0u) {
                int32_t u = 0; /* no temperature: at t_ref_c */
                if ((temp_ok & (1u << j)) != 0u) {
                    int32_t t = temp_cdeg[j];
                    if (t < tq->tmin_cdeg || t > tq->tmax_cdeg) {
                        t = t < tq->tmin_cdeg ? tq->tmin_cdeg : tq->tmax_cdeg;
                        flags |= SINS_F_THERM_DEGRADED;
                    }
                    s->t_cdeg[j] = t;
                    /* |t| <= 12500, |tref| <= 125 * 2^38: below 2^46 */
                    u = (int32_t)fx_asr((int64_t)t * THERM_U_MUL - tq->tref_q38, THERM_U_SHIFT);
                } else {
                    flags |= SINS_F_THERM_DEGRADED;
                }
                pb = therm_eval(&tq->pb[j], u, 16u); /* |P_b| < 2^21 counts: < 2^37 */
                /* 1 + P_s in [15/16, 17/16] (Q30): g = 1 / (1 + P_s) rounded */
                const uint64_t d = (uint64_t)((INT64_C(1) << 30) + therm_eval(&tq->ps[j], u, 30u));
                g = (int32_t)(((UINT64_C(1) << 60) + d / 2u) / d);
                /* h = bias (1 - g) - g P_b, Q16: |bias| < 2^40 (Q16), |1 - g| <= 2^30 / 15,
                 * |P_b| < 2^37, g < 2^31 */
                h = therm_mul30(tq->bias_q16[j], (INT32_C(1) << 30) - g) - therm_mul30(pb, g);
            }
            s->g_q30[q][j] = g;
            s->h_q16[q][j] = h;
            s->pb_q16[q][j] = pb;
            /* the FDI's raw-count tests: 16 * 2^B counts per count (|.| < 2^50) */
            tb[j] = fx_asr(pb * (int64_t)(16u << FDI_BLOCK_LOG2) + (INT64_C(1) << 15), 16u);
        }
    }
    s->flags = flags;
    s->src[0] = NULL;
    s->src[1] = NULL;
    s->left = THERM_PERIOD;
}

void therm_fold(const therm_cfg_t *c, therm_state_t *s, uint32_t q, const quad_coef_t *src)
{
    (void)c;
    quad_coef_t *d = &s->cur[q & 1u];
    const int32_t *g = s->g_q30[q & 1u];
    const int64_t *h = s->h_q16[q & 1u];
    *d = *src;
    for (uint32_t i = 0u; i < QUAD_N; i++) {
        int64_t hi = 0;
        int64_t lo = 0;
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            const int64_t cij = src->c[i][j];
            /* |c| <= 2^30, g in [16/17, 16/15] 2^30: c g / 2^30 < 2^31 */
            d->c[i][j] = (q31_t)fx_asr(cij * g[j] + (INT64_C(1) << 29), 30u);
            /* c h / 2^16 with h = hh 2^16 + hl: |c hh| < 2^52, c hl < 2^46 */
            const int64_t hh = fx_asr(h[j], 16u);
            hi += cij * hh;
            lo += cij * (h[j] - hh * 65536);
        }
        /* sum c h rounded once: |.| < 2^54 */
        d->o[i] = src->o[i] + hi + fx_asr(lo + (INT64_C(1) << 15), 16u);
    }
    s->src[q & 1u] = src;
}
