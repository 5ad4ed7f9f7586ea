/*
 * gsens.h - the gyro g-sensitivity compensation (issue 23; sins-cal/1
 * gyro.gsens, docs/fixed-point.md "g-sensitivity"): the pipeline's gyro
 * input stage. Gyro i reads m_i = s_i (u_i . omega + g_i . f) + b_i; per
 * sample each reading is corrected by d_i = s_i g_i . f counts before the
 * quad,
 *   m'_i = m_i - round(sum_j k_ij f_j),  k_ij = s_i g_ij (counts per m/s^2),
 * f the accel quad's corrected triad of the same sample (Q11.20 m/s^2,
 * before the lever-arm step), so that the gyro output, the parity residual
 * and the fault detector's gyro counts all see m'. The coefficients are
 * folded at load time (gsens_fold, cold path, sins/admit.h); the per-sample
 * work is twelve 32x32 multiply-accumulates (three 64-bit accumulators'
 * worth per gyro: SMULL, SMLAL, SMLAL on the Cortex-M4).
 *
 * Q formats: k_q20 = k * 2^20 (Q11.20 counts per m/s^2, sum_j |k_q20| <
 * 2^31: sum_j |k_ij| < 2048 counts per m/s^2, load-checked); the sum
 * sum_j k_q20 f_q20 (Q40 counts, |.| < 2^62) is taken in one 64-bit
 * accumulator; its high word is d in Q23.8 counts (floor), so
 * d_q8 = floor(sum / 2^32) + 2^7 (|d_q8| < 2^30) and
 * m' = m - floor(d_q8 / 2^8): d rounded to the nearest count (the floor of
 * the high word costs less than 1 / 256 count).
 *
 * Saturation: a gyro whose raw count is at or beyond its full scale
 * raises QUAD_IN_SAT here (its corrected count may lie inside); the quad
 * then also flags a corrected count at or beyond full scale. Integer only,
 * constant time, no allocation.
 */
#ifndef SINS_GSENS_H
#define SINS_GSENS_H

#include "quad.h"
#include "sins_types.h"

#define GSENS_K_FRAC 20u /* k: Q11.20 counts per m/s^2 */
#define GSENS_D_FRAC 8u  /* d: Q23.8 counts */

typedef struct {
    q31_t k_q20[QUAD_N][3]; /* [gyro x, y, z, 0][body x, y, z]: s_i g_ij, Q11.20 counts per m/s^2 */
    int32_t fs_counts;      /* the gyros' full scale, counts, in [1, 2^24) */
    bool on;                /* the calibration has a g-sensitivity (and the board gyros) */
} gsens_cfg_t;

/* floor(x / 2^s) of a signed value without a right shift of a negative one
 * (GCC emits one arithmetic shift for it). */
static inline int64_t gsens_asr64(int64_t x, uint32_t s)
{
    return (x < 0) ? ~(~x >> s) : (x >> s);
}

static inline int32_t gsens_asr32(int32_t x, uint32_t s)
{
    return (x < 0) ? ~(~x >> s) : (x >> s);
}

/* One gyro's correction in Q23.8 counts, rounding half included:
 * floor(sum_j k_j f_j / 2^32) + 2^7 (one 64-bit accumulator: SMULL, SMLAL,
 * SMLAL on the Cortex-M4; |sum| < 2^62). */
static inline int32_t gsens_d_q8(const q31_t k[3], q31_t f0, q31_t f1, q31_t f2)
{
    const int64_t acc = (int64_t)k[0] * f0 + (int64_t)k[1] * f1 + (int64_t)k[2] * f2;
    return (int32_t)gsens_asr64(acc, 32u) + (int32_t)(1u << (GSENS_D_FRAC - 1u));
}

/* r - d modulo 2^32, without a signed overflow or an out-of-range
 * conversion (the compiler emits one subtraction). Exact when |r| < 2^30
 * (every count within a full scale < 2^24; |d| < 2^22); a count beyond
 * that is flagged by gsens_sat and may wrap. */
static inline int32_t gsens_sub(int32_t r, int32_t d)
{
    const uint32_t u = ((uint32_t)r - (uint32_t)d) ^ 0x80000000u;
    return (int32_t)((int64_t)u - INT64_C(0x80000000));
}

/* Clip flag of a raw count: at or beyond +-fs (fs >= 1). */
static inline uint32_t gsens_sat(int32_t v, uint32_t fsm1, uint32_t span)
{
    return (uint32_t)v + fsm1 > span ? QUAD_IN_SAT : 0u;
}

/*
 * The gyro input stage: m[i] = raw[i] - round(k_i . f) counts, f the accel
 * triad (Q11.20). Returns QUAD_IN_SAT when a raw count is at or beyond the
 * gyros' full scale. Per sample (gsens.c: a function of its own, where its
 * twelve coefficients and three forces get registers of their own).
 */
uint32_t gsens_apply(const gsens_cfg_t *c, const q31_t f_q20[3], const int32_t raw[QUAD_N], int32_t m[QUAD_N]);

#endif /* SINS_GSENS_H */
