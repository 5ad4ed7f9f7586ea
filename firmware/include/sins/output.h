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

#endif /* SINS_OUTPUT_H */
