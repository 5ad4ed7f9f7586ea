/*
 * app_can.h - the application's CAN side: command handling, calibration
 * mode and output frames (canp.h, calmode.h), and loading the stored
 * calibration at boot (store.h). Hooked into app_init / app_step.
 */
#ifndef SINS_APP_CAN_H
#define SINS_APP_CAN_H

#include "calmode.h"
#include "canp.h"
#include "store.h"

#define APP_CAN_RX_MAX 4u /* received frames handled per sample, at most */

typedef struct {
    canp_t can;
    calmode_t cal;
    store_info_t store;
    int32_t boot_rc; /* store_load / app_load_cal result at boot */
} app_can_t;

struct sins_app;

/* At the end of app_init: protocol and calibration mode with their defaults
 * (canp base CANP_BASE_DEFAULT, decimation CANP_DECIM_DEFAULT), then the
 * newest valid stored calibration is put in force (app_load_cal); without
 * one, flag 15 stays set. Not per sample. */
void app_can_init(struct sins_app *app);

/* Per sample, from app_step with both quads' raw counts: up to
 * APP_CAN_RX_MAX received frames decoded and acted on, calibration mode
 * fed, output frames published. Integer only except COMPUTE / COMMIT /
 * READ_CAL, which run on their command (calmode_compute, store_write,
 * app_load_cal: bounded, not every sample). */
void app_can_step(struct sins_app *app, const int32_t raw_a[4], const int32_t raw_g[4],
                  const struct sins_output *out);

#endif /* SINS_APP_CAN_H */
