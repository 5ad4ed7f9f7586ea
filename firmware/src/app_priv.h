/*
 * app_priv.h - internals shared by app.c and app_cal.c (not an API).
 */
#ifndef SINS_APP_PRIV_H
#define SINS_APP_PRIV_H

/* Look up hal_sensor() for every id once (called by app_init), so that the
 * per-sample step reads through a cached table. O(SINS_SENSOR_COUNT). */
void app_sensors_bind(void);

#endif
