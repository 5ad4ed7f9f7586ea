/*
 * step_f32.h - a float32 build of the per-sample path (app_step with a
 * float quad), for the instruction-count comparison only: it is not the
 * product and is linked into the QEMU test image alone.
 */
#ifndef SINS_STEP_F32_H
#define SINS_STEP_F32_H

#include "sins/app.h"

typedef struct {
    float c[QUAD_N][QUAD_N]; /* output units per count */
    float o[QUAD_N];         /* output units */
    float out_max;           /* clip of the outputs, output units */
    int32_t fs_counts;
    bool has_resid;
} quad_f32_t;

typedef struct {
    float x[3];
    float r;
} quad_f32_out_t;

/* Float coefficients equivalent to the fixed-point set (not per sample). */
void quad_f32_from_coef(const quad_coef_t *qc, uint32_t frac, quad_f32_t *qf);

uint32_t quad_run_f32(const quad_f32_t *qf, const int32_t raw[QUAD_N], quad_f32_out_t *out);

typedef struct {
    uint64_t t_us;
    float accel[3]; /* m/s^2 */
    float gyro[3];  /* rad/s */
    float ra;
    float rg;
    uint32_t flags;
    uint8_t avail;
} sins_output_f32_t;

/* app_step's reads and flags with quad_run_f32 for both quads (no FDI, no
 * lever arm); no hal_output (excluded from the count anyway). */
void app_step_f32(sins_app_t *app, const quad_f32_t *fa, const quad_f32_t *fg,
                  sins_output_f32_t *out);

#endif
