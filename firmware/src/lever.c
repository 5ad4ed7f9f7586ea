/*
 * lever.c - lever-arm compensation of the accelerometer quad (see
 * sins/lever.h for the formats and bounds). Per-sample path: integer only,
 * checked by the build.
 */
#include "sins/lever.h"

#include "sins/fdi.h"

#include "fx.h"

/* One coefficient set for all four accelerometers, one without each. */
_Static_assert(LEVER_SETS == 1u + QUAD_N, "lever sets: normal + one per sensor");

#define LEVER_W_MAX_Q21 83886080 /* |w| per axis clipped to 40 rad/s */

/* One row of the correction: sum of k[m] ft[m] over the nine terms (each
 * product < 2^58, the sum < 2^62: lever.h). */
SINS_ALWAYS_INLINE int64_t lever_row(const int32_t *k, const int32_t *ft)
{
    int64_t a = (int64_t)k[0] * ft[0];
    a += (int64_t)k[1] * ft[1];
    a += (int64_t)k[2] * ft[2];
    a += (int64_t)k[3] * ft[3];
    a += (int64_t)k[4] * ft[4];
    a += (int64_t)k[5] * ft[5];
    a += (int64_t)k[6] * ft[6];
    a += (int64_t)k[7] * ft[7];
    a += (int64_t)k[8] * ft[8];
    return a;
}

void lever_step(const lever_cfg_t *c, lever_state_t *s, uint8_t iso, const quad_out_t *qg,
                quad_out_t *qa)
{
    int32_t w[3];
    for (uint32_t i = 0u; i < 3u; i++) {
        w[i] = fx_clip(qg->x[i], LEVER_W_MAX_Q21);
    }
    if (!s->w_ok) {
        for (uint32_t i = 0u; i < 3u; i++) {
            s->w_prev[i] = w[i];
            s->wdot_q24[i] = 0;
        }
        s->w_ok = true;
    }
    int32_t ft[LEVER_TERMS];
    int32_t w10[3];
    for (uint32_t i = 0u; i < 3u; i++) {
        const int32_t d = (w[i] - s->w_prev[i]) * 8; /* Q24, |d| < 2^30.4 */
        const int32_t e = d / 2 - s->wdot_q24[i] / 2; /* (d - dw)/2 without overflow */
        s->wdot_q24[i] += e / 2;
        s->w_prev[i] = w[i];
        ft[6u + i] = s->wdot_q24[i];
        w10[i] = (int32_t)((uint32_t)(w[i] + LEVER_W_MAX_Q21 + 1024) >> 11) - (LEVER_W_MAX_Q21 >> 11);
    }
    ft[0] = w10[0] * w10[0];
    ft[1] = w10[1] * w10[1];
    ft[2] = w10[2] * w10[2];
    ft[3] = w10[0] * w10[1];
    ft[4] = w10[0] * w10[2];
    ft[5] = w10[1] * w10[2];
    const int32_t *k = &c->c[(iso == FDI_NONE) ? 0u : 1u + (iso & 3u)][0][0];
    /* row by row (rows are 9 apart: [row][term]), one 64-bit accumulator
     * at a time: nine multiply-accumulates each, no accumulator spilled */
    const int64_t a0 = lever_row(&k[0], ft);
    const int64_t a1 = lever_row(&k[9], ft);
    const int64_t a2 = lever_row(&k[18], ft);
    const int64_t a3 = lever_row(&k[27], ft);
    qa->x[0] = fx_sat32((int64_t)qa->x[0] - fx_asr_b(a0, 24u));
    qa->x[1] = fx_sat32((int64_t)qa->x[1] - fx_asr_b(a1, 24u));
    qa->x[2] = fx_sat32((int64_t)qa->x[2] - fx_asr_b(a2, 24u));
    qa->r = fx_sat32((int64_t)qa->r - fx_asr_b(a3, 24u));
}
