/*
 * app_can_boot.c - app_can_init: defaults of the CAN side and the boot load
 * of the stored calibration (not per sample).
 */
#include "sins/app.h"
#include "sins/app_can.h"
#include "sins_hal.h"

void app_can_init(sins_app_t *app)
{
    app_can_t *x = &app->ext;
    const sins_board_info_t *bi = hal_board_info();
    canp_init(&x->can, NULL);
    calmode_cfg_t cfg;
    calmode_cfg_default(&cfg, bi->rate_hz, bi->accel_lsb_per_g);
    calmode_init(&x->cal, &cfg, app->nom_accel.present, app->nom_gyro.present);
    sins_cal_t cal;
    x->boot_rc = store_load(&cal, &x->store);
    if (x->boot_rc >= 0) {
        x->boot_rc = app_load_cal(app, &cal);
    }
}
