/*
 * admit.h - the one admission path of a calibration. A calibration is
 * judged once, here: the range checks of every field, the conversion into
 * the fixed-point coefficient sets, and a dry run of the FDI and lever-arm
 * set-up in scratch memory. Every user calls cal_admit: the application
 * (app_load_cal, the board's COMPUTE and COMMIT, the boot load), sins-replay,
 * sins-calib's self-check and the fuzz oracle. What it admits, pipe_build
 * then puts into a pipeline configuration without a possible failure.
 *
 * Not per sample (double). O(1), no allocation; uses the cold-path scratch
 * (not reentrant: one application thread).
 */
#ifndef SINS_ADMIT_H
#define SINS_ADMIT_H

#include "cal.h"
#include "pipeline.h"
#include "sins_types.h"

/* The board a calibration is admitted for: the nominal description of both
 * quads and the sample rate (from hal_board_info and hal_sensor, or a
 * recording's metadata). */
typedef struct {
    cal_nominal_t accel;
    cal_nominal_t gyro; /* present 0: no gyro triad (an incomplete one is not used) */
    uint32_t rate_hz;   /* 1..FDI_RATE_MAX_HZ */
} cal_board_t;

/*
 * Fill *b from a board description: nominal scales (cal_scale_nom_*), full
 * scales, the sensors present (bit j: sensor j of the quad), the rate. An
 * incomplete gyro triad counts as none. Returns 0, or -SINS_ENOENT without
 * a complete accel triad. (A scale or full scale out of range fails the
 * coefficient conversion with -SINS_EINVAL, a rate out of range the
 * admission.)
 */
int32_t cal_board_init(cal_board_t *b, uint32_t rate_hz, double accel_lsb_per_g,
                       double gyro_lsb_per_dps, double g_mps2, int32_t accel_fs_counts,
                       int32_t gyro_fs_counts, uint8_t present_a, uint8_t present_g);

/* SINS_OUT_* that board b can produce (triads and diagonals present). */
uint8_t cal_board_avail(const cal_board_t *b);

/*
 * Judge cal for board b: 0 when it is admitted, else the negated error of
 * the first check that fails (-SINS_ECAL_G, -SINS_ECAL_*, -SINS_EINVAL) with
 * *where (may be NULL) naming the field: triad "accel"/"gyro" or NULL, the
 * sins-cal/1 key and the index. Changes nothing but the scratch.
 */
int32_t cal_admit(const sins_cal_t *cal, const cal_board_t *b, cal_where_t *where);

/*
 * Build the pipeline configuration of an admitted calibration into *cfg and
 * reset *st. cal NULL: the nominal configuration (ideal coefficients, FDI
 * and lever arm off). Returns what cal_admit returns; on an error *cfg is
 * partly written (the caller admits first: then it cannot fail).
 */
int32_t pipe_build(const sins_cal_t *cal, const cal_board_t *b, pipe_cfg_t *cfg, pipe_state_t *st);

#endif /* SINS_ADMIT_H */
