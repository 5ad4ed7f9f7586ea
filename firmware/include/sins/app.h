/*
 * app.h - the sins-imu application: per data-ready event read the eight
 * sensors, correct both quads, compute both parity residuals, publish.
 * Written once against hal/sins_hal.h; runs unchanged on every target.
 *
 * Memory: one caller-owned sins_app_t (static on the board); no heap.
 */
#ifndef SINS_APP_H
#define SINS_APP_H

#include "app_can.h"
#include "cal.h"
#include "quad.h"
#include "sins_types.h"

#define SINS_OUT_ACCEL 1u /* accel triad present: accel fields valid */
#define SINS_OUT_GYRO 2u  /* gyro triad present: gyro fields valid */
#define SINS_OUT_RA 4u    /* accel diagonal present: ra valid */
#define SINS_OUT_RG 8u    /* gyro diagonal present: rg valid */

typedef struct sins_output {
    uint64_t t_us;
    q31_t accel_q11_20[3]; /* specific force, m/s^2 * 2^20 */
    q31_t gyro_q10_21[3];  /* rate, rad/s * 2^21 */
    q31_t ra_q11_20;       /* accel parity residual, m/s^2 * 2^20 */
    q31_t rg_q10_21;       /* gyro parity residual, rad/s * 2^21 */
    uint32_t flags;        /* SINS_F_* (sins/flags.h) */
    uint8_t avail;         /* SINS_OUT_* */
} sins_output_t;

typedef struct sins_app {
    quad_coef_t accel;       /* coefficients in force */
    quad_coef_t gyro;
    cal_nominal_t nom_accel; /* from the board / recording */
    cal_nominal_t nom_gyro;
    sins_cal_t cal;          /* calibration in force (valid if cal_valid) */
    bool cal_valid;
    uint8_t avail;           /* SINS_OUT_* that this board can produce */
    uint32_t flags_extra;    /* flags set by the modes (e.g. SINS_F_CAL_MODE) */
    uint64_t samples;        /* samples processed */
    app_can_t ext;           /* CAN, calibration mode, store (app_can.h) */
} sins_app_t;

/*
 * Initialise from hal_board_info() and hal_sensor(): nominal coefficients,
 * flag 15 set until a calibration is loaded. Call after hal_init().
 * Returns 0 or a negated error (-SINS_ENOENT without an accel triad).
 */
int32_t app_init(sins_app_t *app);

/*
 * Put a calibration in force. Checks it (cal_quad_check, g range) and
 * converts it; on any error returns -SINS_ECAL_* and keeps the previous
 * coefficients and calibration. Not per sample (uses double).
 */
int32_t app_load_cal(sins_app_t *app, const sins_cal_t *cal);

/* One sample: read the latched sensors, correct, check parity, fill *out and
 * hand it to hal_output. Integer only, constant time. */
void app_step(sins_app_t *app, sins_output_t *out);

/* The loop: hal_wait_sample, app_step, until the source ends.
 * Returns 0 at the end of data or the negated error that stopped it. */
int32_t app_run(sins_app_t *app);

#endif /* SINS_APP_H */
