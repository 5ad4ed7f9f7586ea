/*
 * app.c - the per-sample application step and loop (per-sample path:
 * integer only, checked by the build).
 */
#include "sins/app.h"

#include "sins/flags.h"
#include "sins_hal.h"

/* Read one quad's four sensors (ids first..first+3); a missing or failing
 * sensor reads 0 and a failure raises SINS_F_READ_ERROR. */
static uint32_t app_read_quad(sins_sensor_id_t first, int32_t raw[QUAD_N])
{
    uint32_t flags = 0u;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        const sins_sensor_t *s = hal_sensor((sins_sensor_id_t)((uint32_t)first + j));
        raw[j] = 0;
        if (s != NULL && s->ops->read(s->ctx, &raw[j]) < 0) {
            raw[j] = 0;
            flags |= SINS_F_READ_ERROR;
        }
    }
    return flags;
}

void app_step(sins_app_t *app, sins_output_t *out)
{
    int32_t raw[QUAD_N];
    int32_t raw_g[QUAD_N];
    quad_out_t qa;
    quad_out_t qg;
    uint32_t flags = app->flags_extra | (app->cal_valid ? 0u : SINS_F_NO_CAL);

    flags |= app_read_quad(SINS_SENSOR_AX, raw);
    const uint32_t sa = quad_run(&app->accel, raw, &qa);
    flags |= app_read_quad(SINS_SENSOR_GX, raw_g);
    const uint32_t sg = quad_run(&app->gyro, raw_g, &qg);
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
        out->accel_q11_20[i] = qa.x[i];
        out->gyro_q10_21[i] = qg.x[i];
    }
    out->ra_q11_20 = qa.r;
    out->rg_q10_21 = qg.r;
    out->flags = flags;
    out->avail = app->avail;
    app->samples++;
    app_can_step(app, raw, raw_g, out);
    hal_output(out);
}

int32_t app_run(sins_app_t *app)
{
    sins_output_t out;
    for (;;) {
        const int32_t rc = hal_wait_sample();
        if (rc == -SINS_EEND) {
            return SINS_OK;
        }
        if (rc < 0) {
            return rc;
        }
        app_step(app, &out);
        hal_watchdog_kick();
    }
}
