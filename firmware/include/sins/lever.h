/*
 * lever.h - lever-arm compensation of the accelerometer quad: its own step
 * between the quad correction and the fault detector (pipeline.h).
 *
 * Each accelerometer reads the specific force at its own position r_i:
 *   f_i = f + wdot x r_i + w x (w x r_i)
 * so the corrected triad and the residual carry a linear combination of the
 * six rate products w_a w_b and of the angular acceleration. The step
 * subtracts it through precomputed coefficients (built with the FDI
 * configuration, fdi_cal.h), one set per accel reconfiguration (set 0
 * normal, 1 + k without sensor k).
 *
 * Per sample (lever_step, integer only, 279 Cortex-M4 instructions on the
 * budget mix, docs/performance.md):
 *   w: the gyro triad Q10.21 rad/s, clipped to 40 rad/s, rounded to Q10
 *   (|w10| <= 40960); rate products Q20 (rad/s)^2, |.| <= 1600 * 2^20;
 *   wdot: the rate change per sample, Q24 rad/s, low-passed
 *   dw += (d - dw)/4 (|.| < 2^30.4); coefficients Q24 m on the products,
 *   Q20 m*Hz on wdot (the rate folded in at load), each |c| < 2^27: every
 *   product is Q44 and < 2^58, nine of them < 2^62; the correction is the
 *   sum >> 24, Q20 m/s^2, and the outputs saturate (never wrap).
 */
#ifndef SINS_LEVER_H
#define SINS_LEVER_H

#include "quad.h"
#include "sins_types.h"

#define LEVER_SETS 5u  /* set 0: all four accelerometers; 1 + k: without sensor k */
#define LEVER_TERMS 9u /* wxx wyy wzz wxy wxz wyz (Q24 m), dwx dwy dwz (Q20 m*Hz) */

/* Configuration (load time). on false: the pipeline skips the step. */
typedef struct {
    int32_t c[LEVER_SETS][QUAD_N][LEVER_TERMS]; /* [set][row x,y,z,r][term] */
    bool on;
} lever_cfg_t;

/* State (per sample). Zero after a load. */
typedef struct {
    bool w_ok;           /* w_prev holds a rate */
    int32_t w_prev[3];   /* last gyro rate, Q21 rad/s (clipped) */
    int32_t wdot_q24[3]; /* filtered rate change per sample, Q24 rad/s */
} lever_state_t;

/* Subtract the lever-arm terms from qa (triad and residual) using the gyro
 * output qg and the coefficient set of the isolated accel sensor iso
 * (FDI_NONE: all four). Called when c->on. Integer only, O(1). */
void lever_step(const lever_cfg_t *c, lever_state_t *s, uint8_t iso, const quad_out_t *qg,
                quad_out_t *qa);

#endif /* SINS_LEVER_H */
