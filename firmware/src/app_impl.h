/*
 * app_impl.h (private to firmware/src) - what the application's files share:
 * app_step.c and app_can.c (per sample), app_cold.c (init, admission, idle).
 */
#ifndef SINS_APP_IMPL_H
#define SINS_APP_IMPL_H

#include "sins/app.h"

/* Look up hal_sensor() for every id once (app_init), so that the per-sample
 * step reads through a cached table. O(SINS_SENSOR_COUNT). */
void app_sensors_bind(void);

/* Encode one reply and hand it to the HAL (counted in app->st). */
void app_reply(sins_app_t *app, const canp_reply_t *r);

/* app_can.c, called by app_step: before the pipeline, the received frames
 * (at most APP_CAN_RX_MAX) and the calibration mode's sample (so that flag
 * 14 is right on this very sample); after it, the output frames of an
 * interval that this sample closed (iv; NULL when none). */
void app_can_rx(sins_app_t *app, const int32_t raw_a[QUAD_N], const int32_t raw_g[QUAD_N]);
void app_can_tx(sins_app_t *app, const sins_output_t *out, const sins_interval_t *iv);

/* app_can.c, called by app_step while the raw stream is on: this
 * sample's raw counts (in), its saturation flags (out) and the sites'
 * temperatures into the interval's sums; the frames of an interval that
 * this sample closed. */
void app_raw_sample(sins_app_t *app, const pipe_in_t *in, const sins_output_t *out);

/* app_dcan.c: the DroneCAN mode. Init (node ID, unique ID; an all-zero
 * uid takes the default); a received frame (a GetNodeInfo request is
 * answered; 1 when the frame was DroneCAN's); the frames of a closed
 * interval (RawIMU, sins.FdiStatus, at 1 Hz GlobalTimeSync and NodeStatus). */
void app_dcan_init(sins_app_t *app, uint8_t node_id, const uint8_t uid[16]);
int32_t app_dcan_rx(sins_app_t *app, const sins_can_frame_t *f);
void app_dcan_tx(sins_app_t *app, const sins_output_t *out, const sins_interval_t *iv);

/* Hand one frame to the HAL (counted in app->st). */
void app_send(sins_app_t *app, const sins_can_frame_t *f);

/* app_cold.c: the swap (an admitted calibration into the pipeline in
 * force), and admit, write, swap (COMMIT and the upload's end: cal is
 * admitted with *where (may be NULL), written to the store with the output
 * configuration in force, then swapped in; rep gets err CANP_OK with aux
 * the slot and payload the sequence, CANP_ERR_CALCHECK or CANP_ERR_NVM).
 * Returns 0 or the negated error (the admission's, -SINS_EIO). */
void app_swap(sins_app_t *app, const sins_cal_t *cal);
int32_t app_commit_cal(sins_app_t *app, const sins_cal_t *cal, cal_where_t *where, canp_reply_t *rep);

/* upload.c (sins/upload.h): per sample, a command that needs the unlock
 * (COMPUTE, COMMIT, UPLOAD begin) is judged: 1 when it may run, 0 with
 * *rep filled for a refusal; UNLOCK answered; a data frame queued. Between
 * samples (app_idle): the queued data, the session's timeout, UPLOAD's
 * begin and end; upload_close when another owner needs the scratch. */
int32_t upload_gate(sins_app_t *app, const canp_cmd_t *cmd, canp_reply_t *rep);
void upload_unlock(sins_app_t *app, canp_reply_t *rep);
void upload_rx(sins_app_t *app, const sins_can_frame_t *f);
void upload_idle(sins_app_t *app);
void upload_cmd(sins_app_t *app, uint8_t aux, uint32_t arg, canp_reply_t *rep);
void upload_close(sins_app_t *app, uint8_t why);

#endif /* SINS_APP_IMPL_H */
