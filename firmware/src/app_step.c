/*
 * app_step.c - the application's per-sample step and loop (per-sample
 * path: integer only, checked by the build). See sins/app.h.
 */
#include "sins/app.h"

#include "sins/flags.h"
#include "sins_hal.h"

#include "app_impl.h"

/* The sensor ids run quad by quad in the order of the quads' inputs, and
 * the FDI quad index is the quad's position: app_read_quad(first) and the
 * read_err bits (4 * quad + j) rely on it. */
_Static_assert(SINS_SENSOR_AY == SINS_SENSOR_AX + QUAD_Y && SINS_SENSOR_AZ == SINS_SENSOR_AX + QUAD_Z &&
                   SINS_SENSOR_A0 == SINS_SENSOR_AX + QUAD_D && SINS_SENSOR_GX == SINS_SENSOR_AX + QUAD_N &&
                   SINS_SENSOR_G0 == SINS_SENSOR_GX + QUAD_D && SINS_SENSOR_COUNT == 2u * QUAD_N,
               "sensor ids: accel x, y, z, 0 then gyro x, y, z, 0");
_Static_assert(FDI_ACCEL == (uint32_t)SINS_SENSOR_AX / QUAD_N && FDI_GYRO == (uint32_t)SINS_SENSOR_GX / QUAD_N,
               "FDI quad index = sensor id / QUAD_N");
_Static_assert((uint32_t)SINS_SITE_COUNT == THERM_SITES && (uint32_t)SINS_SITE_0 == QUAD_D,
               "temperature site j = sensor j of each quad");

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
 * sensor reads 0; returns the mask of failed reads (bit j). */
static inline uint32_t app_read_quad(uint32_t first, int32_t raw[QUAD_N])
{
    const sins_sensor_t *b = app_quads[first / QUAD_N];
    if (b != NULL) { /* one call for the quad (sins_hal.h read_quad) */
        return b->ops->read_quad(b->ctx, raw) & 15u;
    }
    uint32_t err = 0u;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        const sins_sensor_t *s = app_sensors[first + j];
        raw[j] = 0;
        if (s != NULL && s->ops->read(s->ctx, &raw[j]) < 0) {
            raw[j] = 0;
            err |= 1u << j;
        }
    }
    return err;
}

/* The latched sample: both quads, the read errors (flag 18), the time. */
SINS_ALWAYS_INLINE void app_read_in(pipe_in_t *in)
{
    const uint32_t ea = app_read_quad((uint32_t)SINS_SENSOR_AX, in->raw_a);
    const uint32_t eg = app_read_quad((uint32_t)SINS_SENSOR_GX, in->raw_g);
    in->read_err = ea | (eg << 4);
    in->flags = (in->read_err != 0u) ? SINS_F_READ_ERROR : 0u;
    in->t_us = hal_time_us();
}

void app_read(pipe_in_t *in)
{
    app_read_in(in);
}

/* The site temperatures, on the samples where the pipeline wants them
 * (pipe_temp_due: once every THERM_PERIOD samples with a thermal model).
 * A site whose read fails has none (compensated at t_ref_c, flagged). */
static void app_read_temps(pipe_in_t *in)
{
    uint32_t ok = 0u;
    for (uint32_t s = 0u; s < THERM_SITES; s++) {
        in->temp_cdeg[s] = 0;
        if (hal_temp_read((sins_site_t)s, &in->temp_cdeg[s]) >= 0) {
            ok |= 1u << s;
        }
    }
    in->temp_ok = ok;
}

/* After the pipeline: the output interval's increments and means
 * (sins/incr.h), the CAN frames of a closed interval, the record and the
 * interval to the HAL. Not inlined: the budgets count it apart
 * (scripts/mcu_budgets.sh). */
__attribute__((noinline)) static void app_publish(sins_app_t *app, const sins_output_t *out)
{
    const bool closed = incr_step(&app->incr_cfg, &app->incr, out, &app->iv) != 0u;
    app_can_tx(app, out, closed ? &app->iv : NULL);
    hal_output(out);
    if (closed) {
        hal_output_interval(&app->iv);
    }
}

void app_step(sins_app_t *app, sins_output_t *out)
{
    pipe_in_t in;
    app_read_in(&in);
    app_can_rx(app, in.raw_a, in.raw_g);
    in.flags |= (app->cal_valid ? 0u : SINS_F_NO_CAL) |
                (calmode_active(&app->calm) ? SINS_F_CAL_MODE : 0u);
    /* right before the pipeline, whose own test of the same flag the
     * compiler then folds into this one (docs/performance.md) */
    if (pipe_temp_due(&app->pipe, &app->ps)) {
        app_read_temps(&in);
    }
    pipe_step(&app->pipe, &app->ps, &in, out);
    const bool fault = (out->flags & SINS_F_FAULT_LINE_MASK) != 0u;
    if (fault != app->fault_gpio) {
        hal_gpio_write(SINS_GPIO_FAULT, fault);
        app->fault_gpio = fault;
    }
    app->st.samples++;
    app_publish(app, out);
    if (app->raw.n != 0u) { /* the raw stream (CMD RAW): off, one test per sample */
        app_raw_sample(app, &in, out);
    }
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
        (void)app_idle(app);
        hal_watchdog_kick();
    }
}
