/*
 * incr.h - navigation increments per output interval (docs/increments.md):
 * the angle increment (rotation vector of the attitude change, coning
 * corrected) and the velocity increment (specific force integrated in the
 * body frame at the interval's start, rotation and sculling corrected),
 * with the interval's means, its ORed flags and its exact length. Fed with
 * every sample's output record after pipe_step (sins/pipeline.h).
 *
 * Per sample k (rates w, specific force f of the output record, Q10.21 and
 * Q11.20; h = t_k - t_{k-1} in us):
 *   dth_k = (w_{k-1} + w_k) h      exact, urad Q22 (rad * 10^6 * 2^22)
 *   dv_k  = (f_{k-1} + f_k) h      exact, um/s Q21 (m/s * 10^6 * 2^21)
 *   beta  += 1/2 (alpha_{k-1} + dth_{k-1}/6) x dth_k     coning
 *   gamma += (alpha_{k-1} + dth_k/2) x dv_k              rotation + sculling
 *   alpha += dth_k, ups += dv_k
 * At the interval's end: dtheta = alpha + beta, dv = ups + gamma, means
 * alpha / T and ups / T (trapezoidal means over the interval, T its
 * length), residual means over its samples.
 *
 * Q formats and overflow: the cross products take 32-bit operands, the
 * accumulators shifted right by INCR_OP_SHIFT (20): angle operands in
 * 2^-2 urad (2.4e-7 rad), velocity operands in 2^-1 um/s. |w| < 2^31 and
 * |f| < 2^31 (the Q ranges) give |dth_k| <= 2^32 h; incr_config bounds an
 * interval to T <= INCR_T_MAX_US (400 ms: at most n samples of at most
 * dt_max_us each), so |alpha| <= 2^32 * 4e5 < 2^50.6, every operand is
 * below 2^30.8 (no saturation needed, none can happen), and each cross
 * accumulator stays below 2 * 2^30.8 * 2^30.6 < 2^62.5 (int64). A step
 * longer than dt_max_us (samples lost) is clipped to it and flags the
 * interval SINS_F_LATE.
 *
 * Integer only, no allocation, O(1) per sample (one interval's end: a
 * handful of 64-bit divisions). Per-sample path.
 */
#ifndef SINS_INCR_H
#define SINS_INCR_H

#include "output.h"
#include "sins_types.h"

#define INCR_OP_SHIFT 20u         /* accumulator -> 32-bit cross-product operand */
#define INCR_T_MAX_US 400000u     /* longest interval (n * dt_max_us), microseconds */
#define INCR_N_MAX 1000u          /* most samples per interval */

typedef struct {
    uint32_t n;         /* samples per interval (the output decimation); 0: off */
    uint32_t dt_max_us; /* longest step taken as it is: twice the nominal period */
} incr_cfg_t;

typedef struct {
    q63_t alpha[3];      /* sum of dth_k, urad Q22 */
    q63_t beta[3];       /* coning sum, (2^-2 urad)^2 */
    q63_t ups[3];        /* sum of dv_k, um/s Q21 */
    q63_t gam[3];        /* rotation + sculling sum, 2^-2 urad * 2^-1 um/s */
    q63_t ra_sum;        /* residual sums over the interval's samples */
    q63_t rg_sum;
    int32_t d6[3];       /* dth_{k-1} / 6, operand units */
    q31_t w_prev[3];     /* previous sample's rate, Q10.21 */
    q31_t f_prev[3];     /* previous sample's specific force, Q11.20 */
    uint64_t t_prev;     /* previous sample's time, us */
    uint32_t t_len;      /* length of the interval so far, us */
    uint32_t k;          /* samples in the interval so far */
    uint32_t flags;      /* ORed */
    uint8_t avail;       /* ANDed */
    bool have_prev;      /* a previous sample exists (not at the very start) */
} incr_state_t;

/* Configuration for n samples per interval at the nominal rate_hz: 0, or
 * -SINS_EINVAL when n is 0 or above INCR_N_MAX, rate_hz is 0, or n samples
 * of twice the nominal period exceed INCR_T_MAX_US. Not per sample. */
int32_t incr_config(incr_cfg_t *c, uint32_t rate_hz, uint32_t n);

/* Start afresh (the next sample opens the interval; no previous sample). */
void incr_reset(incr_state_t *s);

/* Take one sample's output record. Returns 1 when it closed an interval
 * (*iv filled; the next interval starts at this sample), else 0. With
 * c->n == 0 nothing happens (returns 0). */
uint32_t incr_step(const incr_cfg_t *c, incr_state_t *s, const sins_output_t *o,
                   sins_interval_t *iv);

#endif /* SINS_INCR_H */
