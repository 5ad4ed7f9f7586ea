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

#ifndef QUAD_NATIVE_64 /* tests set it to 0 to run the word-wise rows on the host */
#if UINTPTR_MAX > 0xFFFFFFFFu
#define QUAD_NATIVE_64 1
#else
#define QUAD_NATIVE_64 0
#endif
#endif

/* Clip a raw count to +-fs, raising QUAD_IN_SAT at or beyond it.
 * v + fs - 1 (mod 2^32) lies in [0, 2 fs - 2] exactly when |v| < fs. */
static inline int32_t quad_clip_in(int32_t v, int32_t fs, uint32_t *st)
{
    if ((uint32_t)v + (uint32_t)(fs - 1) <= (uint32_t)(2 * fs - 2)) {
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

/* Arithmetic shift right of a word taken as two's complement, in unsigned
 * arithmetic only (GCC emits one ASR for it). */
static inline uint32_t quad_asr(uint32_t v, uint32_t s)
{
    return (v & 0x80000000u) != 0u ? ~(~v >> s) : v >> s;
}

/* Row with shift s < 32. The offset's bias 2^62 is taken off its high word
 * first (2^62 is a multiple of 2^s, so y = floor(acc' / 2^s) exactly, with
 * acc' = acc - 2^62 signed); y's low word comes from both words of acc', its
 * high word is asr(hi, s), and y fits when that is the sign of the low word
 * and the low word is not INT32_MIN. */
static inline q31_t quad_row_fast(const q31_t c[QUAD_N], q63_t o, int32_t m0, int32_t m1,
                                  int32_t m2, int32_t m3, uint32_t s, uint32_t *st)
{
    q63_t acc = o - (q63_t)(UINT64_C(1) << 62);
    acc += (q63_t)c[0] * m0;
    acc += (q63_t)c[1] * m1;
    acc += (q63_t)c[2] * m2;
    acc += (q63_t)c[3] * m3;
    const uint32_t lo = (uint32_t)(uint64_t)acc;
    const uint32_t hi = (uint32_t)((uint64_t)acc >> 32);
    const uint32_t yl = (lo >> s) | ((hi << 1) << (31u - s));
    const uint32_t yh = quad_asr(hi, s);
    if (yh == quad_asr(yl, 31u) && yl != 0x80000000u) {
        /* |y| <= INT32_MAX here: both conversions are exact */
        return (yl & 0x80000000u) != 0u ? -(q31_t)(0u - yl) : (q31_t)yl;
    }
    *st |= QUAD_OUT_SAT;
    return (yh & 0x80000000u) != 0u ? -INT32_MAX : INT32_MAX;
}

uint32_t quad_run(const quad_coef_t *qc, const int32_t raw[QUAD_N], quad_out_t *out)
{
    uint32_t st = 0u;
    const int32_t fs = qc->fs_counts;
    const int32_t m0 = quad_clip_in(raw[0], fs, &st);
    const int32_t m1 = quad_clip_in(raw[1], fs, &st);
    const int32_t m2 = quad_clip_in(raw[2], fs, &st);
    /* A missing diagonal sensor has zero coefficients; its count is not read. */
    int32_t v3 = raw[QUAD_D];
    if (!qc->has_resid) {
        v3 = 0; /* clips to 0 without a flag (fs >= 1) */
    }
    const int32_t m3 = quad_clip_in(v3, fs, &st);
    const uint32_t s = qc->shift;
    /* 64-bit machines shift the 64-bit accumulator natively: the reference
     * rows are the fast ones there. The word-wise rows are for 32-bit cores;
     * both give the same bits (tests/qemu: test_quad_exact, and the host vs
     * Cortex-M replays). */
    if (s >= 32u || QUAD_NATIVE_64) {
        const int32_t m[QUAD_N] = {m0, m1, m2, m3};
        for (uint32_t i = 0u; i < 3u; i++) {
            out->x[i] = quad_row_ref(qc->c[i], qc->o[i], m, s, &st);
        }
        out->r = quad_row_ref(qc->c[QUAD_ROW_R], qc->o[QUAD_ROW_R], m, s, &st);
        return st;
    }
    out->x[0] = quad_row_fast(qc->c[0], qc->o[0], m0, m1, m2, m3, s, &st);
    out->x[1] = quad_row_fast(qc->c[1], qc->o[1], m0, m1, m2, m3, s, &st);
    out->x[2] = quad_row_fast(qc->c[2], qc->o[2], m0, m1, m2, m3, s, &st);
    out->r = quad_row_fast(qc->c[QUAD_ROW_R], qc->o[QUAD_ROW_R], m0, m1, m2, m3, s, &st);
    return st;
}
