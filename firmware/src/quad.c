/*
 * quad.c - per-sample fixed-point correction and parity residual.
 * Part of the per-sample path: integer only (checked by the build).
 *
 * Written for the Cortex-M4 (docs/performance.md): inputs are range-checked
 * with one unsigned compare, the four rows are unrolled with the counts in
 * registers (one SMLAL per coefficient), and the shift, bias and output
 * clip work on the two 32-bit words (shift < 32, the usual case). The result is bit-identical to the reference form
 *   y = (acc >> shift) - 2^(62 - shift), clipped to +-INT32_MAX.
 */
#include "sins/quad.h"

/* The row's in-range test, which nearly always holds: the compiler keeps
 * the clip out of line (a branch, not a predicated block). */
#if defined(__GNUC__)
#define QUAD_LIKELY(c) __builtin_expect(!!(c), 1)
#else
#define QUAD_LIKELY(c) (c)
#endif

#ifndef QUAD_NATIVE_64 /* tests set it to 0 to run the word-wise rows on the host */
#if UINTPTR_MAX > 0xFFFFFFFFu
#define QUAD_NATIVE_64 1
#else
#define QUAD_NATIVE_64 0
#endif
#endif

/* Clip a raw count to +-fs, raising QUAD_IN_SAT at or beyond it.
 * v + fs - 1 (mod 2^32) lies in [0, 2 fs - 2] exactly when |v| < fs;
 * fsm1 = fs - 1 and span = 2 fs - 2 are taken once per call. */
static inline int32_t quad_clip_in(int32_t v, int32_t fs, uint32_t fsm1, uint32_t span, uint32_t *st)
{
    if ((uint32_t)v + fsm1 <= span) {
        return v;
    }
    *st |= QUAD_IN_SAT;
    return v >= fs ? fs : -fs;
}

/* Reference row (any shift in [1, 61]). The biased offset keeps acc in
 * (0, 2^63), so the shift is done on an unsigned value and the bias
 * 2^62 / 2^shift is taken off afterwards. */
static q31_t quad_row_ref(const q31_t c[QUAD_N], q63_t o, const int32_t m[QUAD_N], uint32_t shift,
                          uint32_t *st)
{
    q63_t acc = o;
    acc += (q63_t)c[0] * m[0];
    acc += (q63_t)c[1] * m[1];
    acc += (q63_t)c[2] * m[2];
    acc += (q63_t)c[3] * m[3];
    const q63_t y = (q63_t)((uint64_t)acc >> shift) - (q63_t)(UINT64_C(1) << (62u - shift));
    if (y > INT32_MAX) {
        *st |= QUAD_OUT_SAT;
        return INT32_MAX;
    }
    if (y < -INT32_MAX) {
        *st |= QUAD_OUT_SAT;
        return -INT32_MAX;
    }
    return (q31_t)y;
}

/* Row with shift s in [1, 31]. hb = 2^(s-1) - 2^30 (mod 2^32) is added to
 * the offset's high word: it takes off the offset's bias 2^62 and adds
 * 2^(31+s), so acc' = acc - 2^62 + 2^(31+s), in (-2^62, 2^63) (acc in
 * (0, 2^63), quad.h), and y = floor(acc' / 2^s) - 2^31 exactly (2^62 and
 * 2^(31+s) are multiples of 2^s). y is in [-2^31, 2^31) exactly when
 * acc' is in [0, 2^(32+s)), i.e. when hi >> s is 0; then its biased value
 * yb = y + 2^31 is the word (lo >> s) | (hi << (32 - s)), and y = -2^31
 * (yb = 0) clips to -INT32_MAX. Outside, the sign of acc' (hi's top bit)
 * gives the clip's. Per row on the Cortex-M4, after the multiply-adds: two
 * tests (their branches) and five data instructions (lsr, lsl, orr, the
 * bias off y, the store). */
static inline q31_t quad_row_fast(const q31_t c[QUAD_N], q63_t o, int32_t m0, int32_t m1,
                                  int32_t m2, int32_t m3, uint32_t s, uint32_t k, uint32_t hb,
                                  uint32_t *st)
{
    const uint64_t ou = (uint64_t)o;
    q63_t acc = (q63_t)(((uint64_t)((uint32_t)(ou >> 32) + hb) << 32) | (uint32_t)ou);
    acc += (q63_t)c[0] * m0;
    acc += (q63_t)c[1] * m1;
    acc += (q63_t)c[2] * m2;
    acc += (q63_t)c[3] * m3;
    const uint32_t lo = (uint32_t)(uint64_t)acc;
    const uint32_t hi = (uint32_t)((uint64_t)acc >> 32);
    const uint32_t yb = (lo >> s) | (hi << k);
    if (QUAD_LIKELY(yb != 0u && (hi >> s) == 0u)) {
        /* |y| <= INT32_MAX here: the conversion is exact */
        const uint32_t y = yb ^ 0x80000000u;
        return (y & 0x80000000u) != 0u ? -(q31_t)(0u - y) : (q31_t)y;
    }
    *st |= QUAD_OUT_SAT;
    if ((hi >> s) == 0u) { /* y = -2^31 */
        return -INT32_MAX;
    }
    return (hi & 0x80000000u) != 0u ? -INT32_MAX : INT32_MAX;
}

uint32_t quad_run(const quad_coef_t *qc, const int32_t raw[QUAD_N], quad_out_t *out)
{
    uint32_t st = 0u;
    const int32_t fs = qc->fs_counts;
    const uint32_t fsm1 = (uint32_t)fs - 1u;
    const uint32_t span = 2u * fsm1;
    const int32_t m0 = quad_clip_in(raw[0], fs, fsm1, span, &st);
    const int32_t m1 = quad_clip_in(raw[1], fs, fsm1, span, &st);
    const int32_t m2 = quad_clip_in(raw[2], fs, fsm1, span, &st);
    /* A missing diagonal sensor has zero coefficients; its count is not read. */
    int32_t v3 = raw[QUAD_D];
    if (!qc->has_resid) {
        v3 = 0; /* clips to 0 without a flag (fs >= 1) */
    }
    const int32_t m3 = quad_clip_in(v3, fs, fsm1, span, &st);
    const uint32_t s = qc->shift;
    /* 64-bit machines shift the 64-bit accumulator natively: the reference
     * rows are the fast ones there. The word-wise rows are for 32-bit cores;
     * both give the same bits (tests/qemu: test_quad_exact, and the host vs
     * Cortex-M replays). */
    if (s - 1u >= 31u || QUAD_NATIVE_64) { /* s = 0 (out of spec) or s >= 32 */
        const int32_t m[QUAD_N] = {m0, m1, m2, m3};
        for (uint32_t i = 0u; i < 3u; i++) {
            out->x[i] = quad_row_ref(qc->c[i], qc->o[i], m, s, &st);
        }
        out->r = quad_row_ref(qc->c[QUAD_ROW_R], qc->o[QUAD_ROW_R], m, s, &st);
        return st;
    }
    const uint32_t hb = (1u << (s - 1u)) - 0x40000000u; /* 2^(s-1) - 2^30 mod 2^32 */
    const uint32_t k = 32u - s;
    out->x[0] = quad_row_fast(qc->c[0], qc->o[0], m0, m1, m2, m3, s, k, hb, &st);
    out->x[1] = quad_row_fast(qc->c[1], qc->o[1], m0, m1, m2, m3, s, k, hb, &st);
    out->x[2] = quad_row_fast(qc->c[2], qc->o[2], m0, m1, m2, m3, s, k, hb, &st);
    out->r = quad_row_fast(qc->c[QUAD_ROW_R], qc->o[QUAD_ROW_R], m0, m1, m2, m3, s, k, hb, &st);
    return st;
}
