/*
 * app_cal.c - putting a calibration in force (not per sample: uses double).
 */
#include <math.h>
#include <string.h>

#include "sins/app.h"

#include "app_priv.h"
#include "sins/fdi_cal.h"
#include "sins/scratch.h"
#include "sins_hal.h"

#define APP_PI 3.14159265358979323846

static uint8_t app_present(sins_sensor_id_t first)
{
    uint8_t m = 0u;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        if (hal_sensor((sins_sensor_id_t)((uint32_t)first + j)) != NULL) {
            m = (uint8_t)(m | (1u << j));
        }
    }
    return m;
}

/* Coefficients from cal for one quad, or nominal ones when has is false. */
static int32_t app_quad_coef(const cal_quad_t *q, bool has, const cal_nominal_t *nom,
                             uint32_t frac, quad_coef_t *out)
{
    if (!has) {
        /* cold-path scratch (sins/scratch.h: owner app_quad_coef) */
        cal_quad_t *const ideal = &sins_scratch.u.load.u.ideal;
        memset(ideal, 0, sizeof *ideal);
        cal_quad_nominal(ideal, nom);
        q = ideal;
    }
    return cal_quad_to_coef(q, nom, frac, out);
}

int32_t app_init(sins_app_t *app)
{
    const sins_board_info_t *bi = hal_board_info();
    app_sensors_bind();
    app->nom_accel.present = app_present(SINS_SENSOR_AX);
    app->nom_gyro.present = app_present(SINS_SENSOR_GX);
    if ((app->nom_accel.present & 7u) != 7u) {
        return -SINS_ENOENT;
    }
    app->nom_accel.scale_nom = bi->accel_lsb_per_g / bi->g_mps2;
    app->nom_accel.fs_counts = bi->accel_fs_counts;
    app->nom_gyro.scale_nom = bi->gyro_lsb_per_dps * 180.0 / APP_PI;
    app->nom_gyro.fs_counts = bi->gyro_fs_counts;

    app->avail = SINS_OUT_ACCEL;
    if ((app->nom_accel.present & (1u << QUAD_D)) != 0u) {
        app->avail |= SINS_OUT_RA;
    }
    if ((app->nom_gyro.present & 7u) == 7u) {
        app->avail |= SINS_OUT_GYRO;
        if ((app->nom_gyro.present & (1u << QUAD_D)) != 0u) {
            app->avail |= SINS_OUT_RG;
        }
    } else {
        app->nom_gyro.present = 0u; /* an incomplete gyro triad is not used */
    }
    app->cal_valid = false;
    app->flags_extra = 0u;
    app->samples = 0u;
    app->fault_gpio = false;
    fdi_reset(&app->fdi); /* FDI needs a calibration: off until one is loaded */
    hal_gpio_write(SINS_GPIO_FAULT, false);
    int32_t rc = app_quad_coef(NULL, false, &app->nom_accel, SINS_ACCEL_FRAC, &app->accel);
    if (rc >= 0) {
        rc = app_quad_coef(NULL, false, &app->nom_gyro, SINS_GYRO_FRAC, &app->gyro);
    }
    if (rc >= 0) {
        app_can_init(app); /* CAN side; loads the stored calibration */
    }
    return rc;
}

int32_t app_load_cal(sins_app_t *app, const sins_cal_t *cal)
{
    if (!(cal->g_mps2 > 9.7 && cal->g_mps2 < 9.9)) {
        return -SINS_ECAL_G;
    }
    /* cold-path scratch (sins/scratch.h: owner app_load_cal) */
    quad_coef_t *const a = &sins_scratch.u.load.a;
    quad_coef_t *const g = &sins_scratch.u.load.g;
    int32_t rc = app_quad_coef(&cal->accel, cal->has_accel, &app->nom_accel, SINS_ACCEL_FRAC, a);
    if (rc < 0) {
        return rc;
    }
    rc = app_quad_coef(&cal->gyro, cal->has_gyro, &app->nom_gyro, SINS_GYRO_FRAC, g);
    if (rc < 0) {
        return rc;
    }
    rc = fdi_load(&app->fdi, cal, &app->nom_accel, &app->nom_gyro, hal_board_info()->rate_hz);
    if (rc < 0) {
        /* keep the previous state: rebuild FDI for the calibration in force */
        if (app->cal_valid) {
            (void)fdi_load(&app->fdi, &app->cal, &app->nom_accel, &app->nom_gyro,
                           hal_board_info()->rate_hz);
        } else {
            fdi_reset(&app->fdi);
        }
        return rc;
    }
    app->accel = *a;
    app->gyro = *g;
    app->cal = *cal;
    app->cal_valid = true;
    return SINS_OK;
}
