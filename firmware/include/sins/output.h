/*
 * output.h - one processed sample, as every target hands it on: the
 * corrected triads, both parity residuals, the flag word and which fields
 * are valid. Produced by the per-sample pipeline (pipeline.h), formatted by
 * fmt.h, encoded by canp.h, consumed by hal_output() (sins_hal.h).
 */
#ifndef SINS_OUTPUT_H
#define SINS_OUTPUT_H

#include "sins_types.h"

#define SINS_OUT_ACCEL 1u /* accel triad present: accel fields valid */
#define SINS_OUT_GYRO 2u  /* gyro triad present: gyro fields valid */
#define SINS_OUT_RA 4u    /* accel diagonal present (and not reconfigured away): ra valid */
#define SINS_OUT_RG 8u    /* gyro diagonal present (and not reconfigured away): rg valid */

typedef struct sins_output {
    uint64_t t_us;         /* sample time, microseconds (hal_time_us) */
    q31_t accel_q11_20[3]; /* specific force, m/s^2 * 2^20 */
    q31_t gyro_q10_21[3];  /* rate, rad/s * 2^21 */
    q31_t ra_q11_20;       /* accel parity residual, m/s^2 * 2^20 */
    q31_t rg_q10_21;       /* gyro parity residual, rad/s * 2^21 */
    uint32_t flags;        /* SINS_F_* (sins/flags.h) */
    uint8_t avail;         /* SINS_OUT_* */
} sins_output_t;

/*
 * One output interval (sins/incr.h): the increments and means of the
 * samples since the previous interval's last sample, as every target hands
 * them on (hal_output_interval, the CAN encoders). Increments are exact
 * integer sums in decimal-micro units with binary fractions:
 *   dtheta_q22: rad * 10^6 * 2^22 (urad, 22 fraction bits; 2.4e-13 rad),
 *   dv_q21:     m/s * 10^6 * 2^21 (um/s, 21 fraction bits; 4.8e-13 m/s).
 * Means are in the per-sample output formats; avail as sins_output_t
 * (ANDed over the interval), flags ORed over it.
 */
typedef struct sins_interval {
    uint64_t t_us;          /* the interval's last sample, microseconds (hal_time_us) */
    uint32_t dt_us;         /* its length: t_us minus the previous interval's last sample */
    uint32_t n;             /* samples in the interval */
    q63_t dtheta_q22[3];    /* rotation vector of the attitude change (coning corrected) */
    q63_t dv_q21[3];        /* velocity increment in the body frame at the interval's start */
    q31_t accel_q11_20[3];  /* mean specific force over the interval, m/s^2 * 2^20 */
    q31_t gyro_q10_21[3];   /* mean rate over the interval, rad/s * 2^21 */
    q31_t ra_q11_20;        /* mean accel parity residual of the interval's samples */
    q31_t rg_q10_21;        /* mean gyro parity residual */
    uint32_t flags;         /* SINS_F_* ORed over the interval's samples */
    uint8_t avail;          /* SINS_OUT_* ANDed over the interval's samples */
} sins_interval_t;

#endif /* SINS_OUTPUT_H */
