/*
 * incr.c - navigation increments per output interval (see sins/incr.h and
 * docs/increments.md). Per-sample path: integer only, checked by the build.
 */
#include "sins/incr.h"

#include "sins/flags.h"
#include "sins/quad.h"

#include "fx.h"

/* (2^-2 urad)^2 / 2 -> urad Q22: 2^17 / 10^6 = 0.131072, as C / 2^32. */
#define INCR_K_BETA UINT32_C(562949953)
/* 2^-2 urad * 2^-1 um/s -> um/s Q21: 2^18 / 10^6 = 0.262144, as C / 2^32. */
#define INCR_K_GAMMA UINT32_C(1125899907)
/* 1/6 as a Q0.32 multiplier (rounded up: x * K >> 32 == x / 6 within 1). */
#define INCR_K_SIXTH UINT32_C(715827883)

int32_t incr_config(incr_cfg_t *c, uint32_t rate_hz, uint32_t n)
{
    if (n == 0u || n > INCR_N_MAX || rate_hz == 0u) {
        return -SINS_EINVAL;
    }
    const uint32_t dt_max = (2000000u + rate_hz - 1u) / rate_hz;
    if ((uint64_t)n * dt_max > INCR_T_MAX_US) {
        return -SINS_EINVAL;
    }
    c->n = n;
    c->dt_max_us = dt_max;
    return SINS_OK;
}

/* A new interval's sums (the previous sample, d6 and the time stay). */
static void incr_open(incr_state_t *s)
{
    for (uint32_t i = 0u; i < 3u; i++) {
        s->alpha[i] = 0;
        s->beta[i] = 0;
        s->ups[i] = 0;
        s->gam[i] = 0;
    }
    s->ra_sum = 0;
    s->rg_sum = 0;
    s->t_len = 0u;
    s->k = 0u;
    s->flags = 0u;
    s->avail = 0xFFu;
}

void incr_reset(incr_state_t *s)
{
    incr_open(s);
    for (uint32_t i = 0u; i < 3u; i++) {
        s->d6[i] = 0;
        s->w_prev[i] = 0;
        s->f_prev[i] = 0;
    }
    s->t_prev = 0u;
    s->have_prev = false;
}

/* x * k / 2^32, rounded to nearest, for |x| < 2^63 and k < 2^31: the high
 * and low words apart, so nothing overflows. */
static int64_t incr_mul_q32(int64_t x, uint32_t k)
{
    const bool neg = x < 0;
    const uint64_t m = neg ? (uint64_t)0 - (uint64_t)x : (uint64_t)x;
    const uint64_t hi = (m >> 32u) * k;                    /* < 2^62 */
    const uint64_t lo = ((m & 0xFFFFFFFFu) * k + (UINT64_C(1) << 31u)) >> 32u;
    const int64_t r = (int64_t)(hi + lo);
    return neg ? -r : r;
}

/* x / d rounded to nearest (ties away from zero), 0 < d < 2^20, saturated
 * to the 32-bit range. Long division in three 32-bit steps (the hardware
 * divide; no 64-bit division routine): exact for |x| < 2^52. */
static int32_t incr_div(int64_t x, uint32_t d)
{
    const bool neg = x < 0;
    const uint64_t m = (neg ? (uint64_t)0 - (uint64_t)x : (uint64_t)x) + d / 2u;
    if ((m >> 52u) != 0u) {
        return neg ? -INT32_MAX : INT32_MAX;
    }
    uint32_t a = (uint32_t)(m >> 20u);
    uint64_t q = a / d;
    uint32_t r = a % d;
    a = (r << 10u) | (uint32_t)((m >> 10u) & 1023u); /* r < 2^20: no overflow */
    q = (q << 10u) | (a / d);
    r = a % d;
    a = (r << 10u) | (uint32_t)(m & 1023u);
    q = (q << 10u) | (a / d);
    const int64_t v = q > (uint64_t)INT32_MAX ? INT32_MAX : (int64_t)q;
    return neg ? (int32_t)-v : (int32_t)v;
}

/* The interval's end: the corrections converted and added, the means. */
static void incr_finish(incr_state_t *s, const sins_output_t *o, sins_interval_t *iv)
{
    const uint32_t t2 = 2u * s->t_len; /* < 2^20: t_len <= INCR_T_MAX_US */
    for (uint32_t i = 0u; i < 3u; i++) {
        iv->dtheta_q22[i] = s->alpha[i] + incr_mul_q32(s->beta[i], INCR_K_BETA);
        iv->dv_q21[i] = s->ups[i] + incr_mul_q32(s->gam[i], INCR_K_GAMMA);
        /* trapezoidal means over the interval (the latest sample when it has no length) */
        iv->gyro_q10_21[i] = t2 != 0u ? incr_div(s->alpha[i], t2) : o->gyro_q10_21[i];
        iv->accel_q11_20[i] = t2 != 0u ? incr_div(s->ups[i], t2) : o->accel_q11_20[i];
    }
    iv->ra_q11_20 = incr_div(s->ra_sum, s->k);
    iv->rg_q10_21 = incr_div(s->rg_sum, s->k);
    iv->t_us = o->t_us;
    iv->dt_us = s->t_len;
    iv->n = s->k;
    iv->flags = s->flags;
    iv->avail = s->avail;
    incr_open(s);
}

uint32_t incr_step(const incr_cfg_t *c, incr_state_t *s, const sins_output_t *o,
                   sins_interval_t *iv)
{
    if (c->n == 0u) {
        return 0u;
    }
    /* the step: 0 at the very start, clipped to dt_max_us (samples lost) */
    uint64_t h64 = s->have_prev ? o->t_us - s->t_prev : 0u;
    if (h64 > c->dt_max_us) {
        h64 = c->dt_max_us;
        s->flags |= SINS_F_LATE;
    }
    const int32_t h = (int32_t)h64;
    s->t_prev = o->t_us;
    s->have_prev = true;
    s->t_len += (uint32_t)h;

    int64_t dth[3];
    int64_t dv[3];
    int32_t a[3]; /* alpha_{k-1} + dth_{k-1}/6 */
    int32_t m[3]; /* alpha_{k-1} + dth_k/2 */
    int32_t b[3]; /* dth_k */
    int32_t v[3]; /* dv_k */
    for (uint32_t i = 0u; i < 3u; i++) {
        const q31_t w = o->gyro_q10_21[i];
        const q31_t f = o->accel_q11_20[i];
        dth[i] = (int64_t)s->w_prev[i] * h + (int64_t)w * h;
        dv[i] = (int64_t)s->f_prev[i] * h + (int64_t)f * h;
        s->w_prev[i] = w;
        s->f_prev[i] = f;
        const int32_t al = (int32_t)fx_asr_b(s->alpha[i], INCR_OP_SHIFT);
        b[i] = (int32_t)fx_asr_b(dth[i], INCR_OP_SHIFT);
        v[i] = (int32_t)fx_asr_b(dv[i], INCR_OP_SHIFT);
        a[i] = al + s->d6[i];
        m[i] = al + (int32_t)fx_asr_b(b[i], 1u);
        s->d6[i] = (int32_t)fx_asr_b((int64_t)b[i] * INCR_K_SIXTH, 32u);
    }
    /* coning: (alpha + dth_prev/6) x dth; rotation + sculling: (alpha + dth/2) x dv */
    s->beta[0] += (int64_t)a[1] * b[2] - (int64_t)a[2] * b[1];
    s->beta[1] += (int64_t)a[2] * b[0] - (int64_t)a[0] * b[2];
    s->beta[2] += (int64_t)a[0] * b[1] - (int64_t)a[1] * b[0];
    s->gam[0] += (int64_t)m[1] * v[2] - (int64_t)m[2] * v[1];
    s->gam[1] += (int64_t)m[2] * v[0] - (int64_t)m[0] * v[2];
    s->gam[2] += (int64_t)m[0] * v[1] - (int64_t)m[1] * v[0];
    for (uint32_t i = 0u; i < 3u; i++) {
        s->alpha[i] += dth[i];
        s->ups[i] += dv[i];
    }
    s->ra_sum += o->ra_q11_20;
    s->rg_sum += o->rg_q10_21;
    s->flags |= o->flags;
    s->avail &= o->avail;
    s->k++;
    if (s->k < c->n) {
        return 0u;
    }
    incr_finish(s, o, iv);
    return 1u;
}
