/*
 * step_f32.c - float32 comparison build of the per-sample path (see
 * step_f32.h). Same sensor reads, clipping and flag logic as app.c.
 */
#include "step_f32.h"

#include "sins/flags.h"
#include "sins_hal.h"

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

static const sins_sensor_t *f32_sensors[SINS_SENSOR_COUNT];
static const sins_sensor_t *f32_quads[2]; /* as app.c: read_quad when offered */

void f32_sensors_bind(void)
{
    for (uint32_t i = 0u; i < SINS_SENSOR_COUNT; i++) {
        f32_sensors[i] = hal_sensor((sins_sensor_id_t)i);
    }
    uint32_t first = 0u;
    for (uint32_t q = 0u; q < 2u; q++) {
        const sins_sensor_t *const *s = &f32_sensors[first];
        const bool all = s[0] != NULL && s[1] != NULL && s[2] != NULL && s[3] != NULL;
        f32_quads[q] = (all && s[0]->ops->read_quad != NULL) ? s[0] : NULL;
        first += QUAD_N;
    }
}

static inline uint32_t f32_read_quad(uint32_t first, int32_t raw[QUAD_N])
{
    const sins_sensor_t *b = f32_quads[first / QUAD_N];
    if (b != NULL) {
        return ((b->ops->read_quad(b->ctx, raw) & 15u) != 0u) ? SINS_F_READ_ERROR : 0u;
    }
    uint32_t flags = 0u;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        const sins_sensor_t *s = f32_sensors[first + j];
        raw[j] = 0;
        if (s != NULL && s->ops->read(s->ctx, &raw[j]) < 0) {
            raw[j] = 0;
            flags |= SINS_F_READ_ERROR;
        }
    }
    return flags;
}

void app_step_f32(sins_app_t *app, const quad_f32_t *fa, const quad_f32_t *fg,
                  sins_output_f32_t *out)
{
    int32_t raw[QUAD_N];
    quad_f32_out_t xa;
    quad_f32_out_t xg;
    uint32_t flags = app->flags_extra | (app->cal_valid ? 0u : SINS_F_NO_CAL);
    flags |= f32_read_quad((uint32_t)SINS_SENSOR_AX, raw);
    const uint32_t sa = quad_run_f32(fa, raw, &xa);
    flags |= f32_read_quad((uint32_t)SINS_SENSOR_GX, raw);
    const uint32_t sg = quad_run_f32(fg, raw, &xg);
    if ((sa & QUAD_IN_SAT) != 0u) {
        flags |= SINS_F_ACCEL_SAT;
    }
    if ((sa & QUAD_OUT_SAT) != 0u) {
        flags |= SINS_F_ACCEL_SAT | SINS_F_ACCEL_OUT_SAT;
    }
    if ((app->avail & SINS_OUT_GYRO) != 0u) {
        if ((sg & QUAD_IN_SAT) != 0u) {
            flags |= SINS_F_GYRO_SAT;
        }
        if ((sg & QUAD_OUT_SAT) != 0u) {
            flags |= SINS_F_GYRO_SAT | SINS_F_GYRO_OUT_SAT;
        }
    }
    out->t_us = hal_time_us();
    for (uint32_t i = 0u; i < 3u; i++) {
        out->accel[i] = xa.x[i];
        out->gyro[i] = xg.x[i];
    }
    out->ra = xa.r;
    out->rg = xg.r;
    out->flags = flags;
    out->avail = app->avail;
    app->samples++;
}
