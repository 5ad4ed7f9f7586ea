/*
 * app.c - the per-sample application step and loop (per-sample path:
 * integer only, checked by the build).
 */
#include "sins/app.h"

#include "app_priv.h"

#include "sins/flags.h"
#include "sins_hal.h"

/* hal_sensor() of every id, looked up once by app_init (app_sensors_bind)
 * rather than per sample; NULL for an absent sensor. One HAL per image. */
static const sins_sensor_t *app_sensors[SINS_SENSOR_COUNT];
/* Per quad (0 accel, 1 gyro): its first sensor when the HAL offers
 * read_quad and all four sensors are present, else NULL (per-sensor reads). */
static const sins_sensor_t *app_quads[2];

void app_sensors_bind(void)
{
    for (uint32_t i = 0u; i < SINS_SENSOR_COUNT; i++) {
        app_sensors[i] = hal_sensor((sins_sensor_id_t)i);
    }
    uint32_t first = 0u;
    for (uint32_t q = 0u; q < 2u; q++) {
        const sins_sensor_t *const *s = &app_sensors[first];
        const bool all = s[0] != NULL && s[1] != NULL && s[2] != NULL && s[3] != NULL;
        app_quads[q] = (all && s[0]->ops->read_quad != NULL) ? s[0] : NULL;
        first += QUAD_N;
    }
}

/* Read one quad's four sensors (ids first..first+3); a missing or failing
 * sensor reads 0 and a failure raises SINS_F_READ_ERROR and bit j of *err. */
static inline uint32_t app_read_quad(uint32_t first, int32_t raw[QUAD_N], uint32_t *err)
{
    const sins_sensor_t *b = app_quads[first / QUAD_N];
    if (b != NULL) { /* one call for the quad (sins_hal.h read_quad) */
        const uint32_t e = b->ops->read_quad(b->ctx, raw) & 15u;
        *err = e;
        return (e != 0u) ? SINS_F_READ_ERROR : 0u;
    }
    uint32_t flags = 0u;
    *err = 0u;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        const sins_sensor_t *s = app_sensors[first + j];
        raw[j] = 0;
        if (s != NULL && s->ops->read(s->ctx, &raw[j]) < 0) {
            raw[j] = 0;
            flags |= SINS_F_READ_ERROR;
            *err |= 1u << j;
        }
    }
    return flags;
}

void app_step(sins_app_t *app, sins_output_t *out)
{
    int32_t raw_a[QUAD_N];
    int32_t raw_g[QUAD_N];
    uint32_t err_a;
    uint32_t err_g;
    quad_out_t qa;
    quad_out_t qg;
    uint32_t flags = app->flags_extra | (app->cal_valid ? 0u : SINS_F_NO_CAL);

    /* FDI picks the coefficient set (normal, or without an isolated sensor). */
    flags |= app_read_quad((uint32_t)SINS_SENSOR_AX, raw_a, &err_a);
    const uint32_t sa = quad_run(fdi_coef(&app->fdi, FDI_ACCEL, &app->accel), raw_a, &qa);
    flags |= app_read_quad((uint32_t)SINS_SENSOR_GX, raw_g, &err_g);
    const uint32_t sg = quad_run(fdi_coef(&app->fdi, FDI_GYRO, &app->gyro), raw_g, &qg);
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
    /* Lever arm (qa in place), detection, isolation; reconfigured quads have
     * no parity left: their residual is not published. */
    flags |= fdi_step(&app->fdi, out->t_us, raw_a, raw_g, err_a | (err_g << 4), &qa, &qg);
    uint8_t avail = app->avail;
    if ((flags & SINS_F_ACCEL_RECONF) != 0u) {
        avail = (uint8_t)(avail & ~SINS_OUT_RA);
    }
    if ((flags & SINS_F_GYRO_RECONF) != 0u) {
        avail = (uint8_t)(avail & ~SINS_OUT_RG);
    }
    const bool fault = (flags & SINS_F_FAULT_LINE_MASK) != 0u;
    if (fault != app->fault_gpio) {
        hal_gpio_write(SINS_GPIO_FAULT, fault);
        app->fault_gpio = fault;
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        out->accel_q11_20[i] = qa.x[i];
        out->gyro_q10_21[i] = qg.x[i];
    }
    out->ra_q11_20 = qa.r;
    out->rg_q10_21 = qg.r;
    out->flags = flags;
    out->avail = avail;
    app->samples++;
    app_can_step(app, raw_a, raw_g, out);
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
        (void)app_can_idle(app);
        hal_watchdog_kick();
    }
}
