/*
 * quad.h - one sensor quad (three axis sensors x, y, z and the diagonal
 * sensor 0): coupling-matrix correction and parity residual, in fixed point.
 *
 * Per sample (quad_run):
 *   x = K^-1 D^-1 (m_xyz - b_xyz)
 *   r = (m_0 - b_0)/s_0 - K0 D^-1 (m_xyz - b_xyz)
 * Both are affine in the raw counts m, so the coefficient set holds one row
 * per output (x, y, z, r) of four coefficients c[j] and an offset o:
 *   out = round((o + sum_j c[j] * m[j]) / 2^(n - F))
 * with the coefficients in Q(n) (value * 2^n, n chosen per quad at load time
 * so that the largest |c| is in [2^29, 2^30)), the offset in Q(n) biased by
 * 2^62 and by half an output LSB (see docs/fixed-point.md), and F the output
 * fraction bits: SINS_ACCEL_FRAC (20) for accel, SINS_GYRO_FRAC (21) for gyro.
 *
 * Scaling and overflow: raw counts are clipped to +-fs_counts (< 2^24) and
 * the clip raises QUAD_IN_SAT; the 64-bit accumulator cannot overflow (load
 * time guarantees |o| + sum |c| fs < 2^62); an output beyond int32 is
 * clipped and raises QUAD_OUT_SAT. Rounding is to nearest, ties upward.
 */
#ifndef SINS_QUAD_H
#define SINS_QUAD_H

#include "sins_types.h"

#define SINS_ACCEL_FRAC 20u /* accel output and residual: Q11.20 m/s^2 */
#define SINS_GYRO_FRAC 21u  /* gyro output and residual: Q10.21 rad/s */

#define QUAD_X 0u
#define QUAD_Y 1u
#define QUAD_Z 2u
#define QUAD_D 3u /* the diagonal sensor, "0" in the method's notation */
#define QUAD_N 4u
#define QUAD_ROW_R 3u /* the residual row */

#define QUAD_FS_MAX 16777215 /* largest accepted full scale, 2^24 - 1 */

/* quad_run result bits */
#define QUAD_IN_SAT 1u  /* a raw count reached +-fs_counts and was clipped */
#define QUAD_OUT_SAT 2u /* an output or the residual was clipped to int32 */

typedef struct {
    q31_t c[QUAD_N][QUAD_N]; /* [row x,y,z,r][sensor x,y,z,0], Q(n) per count */
    q63_t o[QUAD_N];         /* offsets, Q(n), + 2^62 + 2^(shift-1) */
    uint32_t shift;          /* n - F, in [1, 61] */
    int32_t fs_counts;       /* saturation threshold, counts, in [1, 2^24) */
    bool has_resid;          /* the diagonal sensor is there: r is computed */
} quad_coef_t;

typedef struct {
    q31_t x[3]; /* corrected triad, Q(F) */
    q31_t r;    /* parity residual, Q(F); 0 when !has_resid */
} quad_out_t;

/*
 * One sample through the quad. raw: four raw counts (x, y, z, 0; a missing
 * sensor's count is ignored). Returns QUAD_IN_SAT | QUAD_OUT_SAT bits.
 * Integer only, constant time (16 multiply-accumulates), no allocation.
 */
uint32_t quad_run(const quad_coef_t *qc, const int32_t raw[QUAD_N], quad_out_t *out);

#endif /* SINS_QUAD_H */
