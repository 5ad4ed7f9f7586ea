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

/* The interval's end: the corrections converted and added, the means. Out
 * of line: inlined, the sums and counters it reads stay live across the
 * per-sample step, whose 64-bit adds then go through the stack (about 12
 * instructions per sample, docs/performance.md). */
__attribute__((noinline)) static void incr_finish(incr_state_t *s, const sins_output_t *o, sins_interval_t *iv)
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

/* Bits 20..51 of a 64-bit two's complement value as an int32: floor(x / 2^20)
 * for |x| < 2^51 (the operand of the cross products), from the two words
 * with unsigned shifts only (the same value as fx_asr_b(x, 20)). */
static inline int32_t incr_op(int64_t x)
{
    const uint64_t u = (uint64_t)x;
    return (int32_t)(((uint32_t)u >> INCR_OP_SHIFT) | ((uint32_t)(u >> 32u) << (32u - INCR_OP_SHIFT)));
}

/* floor(x / 2) of an int32 without a right shift of a negative value. */
static inline int32_t incr_half(int32_t x)
{
    return (int32_t)(((uint32_t)x + 0x80000000u) >> 1u) - 0x40000000;
}

/* One axis of the sample: the exact trapezoidal increments into the wide
 * interval sums (alpha, ups), and the 32-bit operands of the cross
 * products (a, m, b, v: see incr_step), the next sample's dth/6 in d6. */
typedef struct {
    int32_t a; /* alpha_{k-1} + dth_{k-1}/6 */
    int32_t m; /* alpha_{k-1} + dth_k/2 */
    int32_t b; /* dth_k */
    int32_t v; /* dv_k */
} incr_ops_t;

SINS_ALWAYS_INLINE incr_ops_t incr_axis(incr_state_t *s, uint32_t i, q31_t w, q31_t f, int32_t h)
{
    incr_ops_t r;
    const int64_t dth = (int64_t)s->w_prev[i] * h + (int64_t)w * h; /* |.| < 2^32 h */
    const int64_t dv = (int64_t)s->f_prev[i] * h + (int64_t)f * h;
    s->w_prev[i] = w;
    s->f_prev[i] = f;
    const int64_t al64 = s->alpha[i];
    const int32_t al = incr_op(al64);
    s->alpha[i] = al64 + dth;
    s->ups[i] += dv;
    r.b = incr_op(dth);
    r.v = incr_op(dv);
    r.a = al + s->d6[i];
    r.m = al + incr_half(r.b);
    /* dth/6 (floor), the high word of b * K: 32 x 32 -> 64, one multiply */
    s->d6[i] = (int32_t)(uint32_t)((uint64_t)((int64_t)r.b * INCR_K_SIXTH) >> 32u);
    return r;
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

    /* Per sample only 32-bit operands and 32 x 32 -> 64 multiply-accumulates
     * into the interval's wide sums (SMLAL pairs); each sum is converted
     * once, at the interval's end (incr_finish). */
    const incr_ops_t x = incr_axis(s, 0u, o->gyro_q10_21[0], o->accel_q11_20[0], h);
    const incr_ops_t y = incr_axis(s, 1u, o->gyro_q10_21[1], o->accel_q11_20[1], h);
    const incr_ops_t z = incr_axis(s, 2u, o->gyro_q10_21[2], o->accel_q11_20[2], h);
    /* coning: (alpha + dth_prev/6) x dth; rotation + sculling: (alpha + dth/2) x dv.
     * Each accumulator takes a product and a negated one (|operand| < 2^31:
     * the negation is defined), so that each is two multiply-accumulates. */
    s->beta[0] = s->beta[0] + (int64_t)y.a * z.b + (int64_t)(-z.a) * y.b;
    s->beta[1] = s->beta[1] + (int64_t)z.a * x.b + (int64_t)(-x.a) * z.b;
    s->beta[2] = s->beta[2] + (int64_t)x.a * y.b + (int64_t)(-y.a) * x.b;
    s->gam[0] = s->gam[0] + (int64_t)y.m * z.v + (int64_t)(-z.m) * y.v;
    s->gam[1] = s->gam[1] + (int64_t)z.m * x.v + (int64_t)(-x.m) * z.v;
    s->gam[2] = s->gam[2] + (int64_t)x.m * y.v + (int64_t)(-y.m) * x.v;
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
