/*
 * app_can.c - CAN commands, calibration mode and output frames of the
 * application (see app_can.h).
 */
#include "sins/app_can.h"

#include "sins/app.h"
#include "sins/flags.h"
#include "sins_hal.h"

static void app_can_reply(app_can_t *x, const canp_reply_t *r)
{
    sins_can_frame_t f;
    canp_encode_reply(&x->can, r, &f);
    if (hal_can_send(&f) < 0) {
        x->can.st.tx_drop++;
    } else {
        x->can.st.tx++;
    }
}

static void app_can_commit(sins_app_t *app, canp_reply_t *rep)
{
    app_can_t *x = &app->ext;
    rep->code = CANP_CMD_COMMIT;
    rep->err = CANP_OK;
    rep->aux = 0u;
    rep->payload = 0u;
    if (x->cal.state != CALMODE_COMPUTED) {
        rep->err = CANP_ERR_STATE;
        return;
    }
    store_info_t info;
    if (store_write(&x->cal.result, &info) < 0) {
        rep->err = CANP_ERR_NVM;
        return;
    }
    x->store = info;
    if (app_load_cal(app, &x->cal.result) < 0) {
        rep->err = CANP_ERR_CALCHECK;
        return;
    }
    x->cal.state = CALMODE_IDLE;
    x->cal.mask = 0u;
    rep->aux = (uint8_t)info.slot;
    rep->payload = info.seq;
}

static void app_can_command(sins_app_t *app, const canp_cmd_t *cmd)
{
    app_can_t *x = &app->ext;
    canp_reply_t rep;
    if (calmode_command(&x->cal, cmd, &rep) == 0) {
        switch (cmd->cmd) {
        case CANP_CMD_COMPUTE:
            calmode_compute(&x->cal, hal_board_info()->g_mps2, &app->nom_accel, &app->nom_gyro,
                            app->cal_valid ? &app->cal : NULL, &rep);
            break;
        case CANP_CMD_COMMIT:
            app_can_commit(app, &rep);
            break;
        default: /* CANP_CMD_READ_CAL */
            rep.code = cmd->cmd;
            rep.aux = cmd->aux;
            rep.err = app->cal_valid ? CANP_OK : CANP_ERR_NO_CAL;
            rep.payload = app->cal_valid ? calmode_cal_page(&app->cal, cmd->aux) : 0u;
            break;
        }
    }
    app_can_reply(x, &rep);
}

void app_can_step(sins_app_t *app, const int32_t raw_a[4], const int32_t raw_g[4],
                  const sins_output_t *out)
{
    app_can_t *x = &app->ext;
    sins_can_frame_t f;
    canp_cmd_t cmd;
    for (uint32_t k = 0u; k < APP_CAN_RX_MAX && hal_can_recv(&f) == 1; k++) {
        if (canp_rx(&x->can, &f, &cmd) == 1) {
            app_can_command(app, &cmd);
        }
    }
    canp_reply_t ev;
    if (calmode_sample(&x->cal, raw_a, raw_g, &ev) == 1) {
        app_can_reply(x, &ev);
    }
    if (calmode_active(&x->cal)) {
        app->flags_extra |= SINS_F_CAL_MODE;
    } else {
        app->flags_extra &= ~SINS_F_CAL_MODE;
    }
    (void)canp_publish(&x->can, out, x->cal.state, x->cal.mask, x->cal.percent);
}
