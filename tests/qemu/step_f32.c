/*
 * step_f32.c - float32 comparison build of the per-sample path (see
 * step_f32.h): the application's reads (app_read) and saturation flags
 * (pipe_sat_flags), a float quad instead of quad_run.
 */
#include "step_f32.h"

#include "sins/flags.h"

void quad_f32_from_coef(const quad_coef_t *qc, uint32_t frac, quad_f32_t *qf)
{
    const double n = (double)(qc->shift + frac);
    double sc = 1.0;
    for (double k = 0.0; k < n; k += 1.0) {
        sc *= 0.5;
    }
    const double bias = 4611686018427387904.0 + (double)(UINT64_C(1) << (qc->shift - 1u));
    for (uint32_t i = 0u; i < QUAD_N; i++) {
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            qf->c[i][j] = (float)((double)qc->c[i][j] * sc);
        }
        qf->o[i] = (float)(((double)qc->o[i] - bias) * sc);
    }
    qf->out_max = (float)(2147483647.0 / (double)(UINT32_C(1) << frac));
    qf->fs_counts = qc->fs_counts;
    qf->has_resid = qc->has_resid;
}

static inline int32_t f32_clip_in(int32_t v, int32_t fs, uint32_t *st)
{
    if (v >= fs) {
        *st |= QUAD_IN_SAT;
        return fs;
    }
    if (v <= -fs) {
        *st |= QUAD_IN_SAT;
        return -fs;
    }
    return v;
}

static inline float f32_row(const float c[QUAD_N], float o, const float m[QUAD_N], float mx,
                            uint32_t *st)
{
    float y = o + c[0] * m[0] + c[1] * m[1] + c[2] * m[2] + c[3] * m[3];
    if (y > mx) {
        *st |= QUAD_OUT_SAT;
        return mx;
    }
    if (y < -mx) {
        *st |= QUAD_OUT_SAT;
        return -mx;
    }
    return y;
}

uint32_t quad_run_f32(const quad_f32_t *qf, const int32_t raw[QUAD_N], quad_f32_out_t *out)
{
    uint32_t st = 0u;
    float m[QUAD_N];
    for (uint32_t j = 0u; j < 3u; j++) {
        m[j] = (float)f32_clip_in(raw[j], qf->fs_counts, &st);
    }
    m[QUAD_D] = qf->has_resid ? (float)f32_clip_in(raw[QUAD_D], qf->fs_counts, &st) : 0.0f;
    for (uint32_t i = 0u; i < 3u; i++) {
        out->x[i] = f32_row(qf->c[i], qf->o[i], m, qf->out_max, &st);
    }
    out->r = f32_row(qf->c[QUAD_ROW_R], qf->o[QUAD_ROW_R], m, qf->out_max, &st);
    return st;
}

void app_step_f32(sins_app_t *app, const quad_f32_t *fa, const quad_f32_t *fg,
                  sins_output_f32_t *out)
{
    pipe_in_t in;
    quad_f32_out_t xa;
    quad_f32_out_t xg;
    app_read(&in); /* the application's own reads */
    const uint32_t sa = quad_run_f32(fa, in.raw_a, &xa);
    const uint32_t sg = quad_run_f32(fg, in.raw_g, &xg);
    const uint8_t avail = app_pipe(app)->avail;
    out->t_us = in.t_us;
    for (uint32_t i = 0u; i < 3u; i++) {
        out->accel[i] = xa.x[i];
        out->gyro[i] = xg.x[i];
    }
    out->ra = xa.r;
    out->rg = xg.r;
    out->flags = in.flags | (app_cal(app) != NULL ? 0u : SINS_F_NO_CAL) |
                 pipe_sat_flags(sa, sg, avail);
    out->avail = avail;
}
