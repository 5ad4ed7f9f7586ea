/*
 * app_cold.c - the application's cold path (see sins/app.h): start-up and
 * the boot load of the stored calibration, putting a calibration in force
 * through the one admission (sins/admit.h), and the idle work between
 * samples: COMPUTE, COMMIT (admit, then write, then swap) and READ_CAL.
 * Not per sample: uses double.
 */
#include <string.h>

#include "sins/app.h"

#include "sins/flags.h"
#include "sins/skew_cal.h"
#include "sins_hal.h"

#include "app_impl.h"

void app_config_default(app_config_t *cfg)
{
    cfg->can_base = CANP_BASE_DEFAULT;
    cfg->can_decim = CANP_DECIM_DEFAULT;
    cfg->cal_avg_ms = 0u;
    cfg->can_proto = APP_PROTO_SINS;
    cfg->node_id = DCAN_NODE_ID_DEFAULT;
    for (uint32_t i = 0u; i < 16u; i++) {
        cfg->uid[i] = 0u;
    }
    cfg->out_fixed = false;
    cfg->node_fixed = false;
}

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

/* The swap: the admitted calibration cal into the pipeline in force. */
void app_swap(sins_app_t *app, const sins_cal_t *cal)
{
    if (pipe_build(cal, &app->board, &app->pipe, &app->ps) < 0) {
        /* cannot happen after cal_admit (the same deterministic walk);
         * should it, nominal coefficients and flag 15, never a half set */
        (void)pipe_build(NULL, &app->board, &app->pipe, &app->ps);
        app->cal_valid = false;
        return;
    }
    if (cal != &app->cal) {
        app->cal = *cal;
    }
    app->cal_valid = true;
}

int32_t app_load_cal(sins_app_t *app, const sins_cal_t *cal, cal_where_t *where)
{
    const int32_t rc = cal_admit(cal, &app->board, where);
    if (rc < 0) {
        return rc;
    }
    app_swap(app, cal);
    return SINS_OK;
}

int32_t app_init(sins_app_t *app, const app_config_t *cfg)
{
    memset(app, 0, sizeof *app);
    static app_config_t defaults; /* off the stack: the boot path is the image's deepest */
    if (cfg == NULL) {
        app_config_default(&defaults);
        cfg = &defaults;
    }
    const sins_board_info_t *bi = hal_board_info();
    app_sensors_bind();
    int32_t rc = cal_board_init(&app->board, bi->rate_hz, bi->accel_lsb_per_g, bi->gyro_lsb_per_dps,
                                bi->g_mps2, bi->accel_fs_counts, bi->gyro_fs_counts,
                                app_present(SINS_SENSOR_AX), app_present(SINS_SENSOR_GX));
    if (rc < 0) {
        return rc;
    }
    if (cfg->can_base > 0x7FFu - CANP_OFF_REPLY) {
        return -SINS_EINVAL;
    }
    hal_gpio_write(SINS_GPIO_FAULT, false);
    rc = pipe_build(NULL, &app->board, &app->pipe, &app->ps); /* flag 15 until a calibration */
    if (rc < 0) {
        return rc;
    }
    const canp_cfg_t cc = {cfg->can_base};
    canp_init(&app->can, &cc);
    app->decim = cfg->can_decim;
    if (cfg->can_decim != 0u && incr_config(&app->incr_cfg, bi->rate_hz, cfg->can_decim) < 0) {
        return -SINS_EINVAL; /* an interval longer than INCR_T_MAX_US */
    }
    incr_reset(&app->incr);
    if (cfg->can_proto > APP_PROTO_DRONECAN || cfg->node_id < 1u || cfg->node_id > DCAN_NODE_ID_MAX) {
        return -SINS_EINVAL;
    }
    app->proto = cfg->can_proto;
    app_dcan_init(app, (uint8_t)cfg->node_id, cfg->uid);
    calmode_cfg_t mc;
    calmode_cfg_default(&mc, bi->rate_hz, bi->accel_lsb_per_g);
    if (cfg->cal_avg_ms != 0u) {
        const uint64_t n = (uint64_t)bi->rate_hz * cfg->cal_avg_ms / 1000u;
        if (n < 1u || n > UINT32_MAX) {
            return -SINS_EINVAL;
        }
        mc.avg_n = (uint32_t)n;
    }
    calmode_init(&app->calm, &mc, app->board.accel.present, app->board.gyro.present);
    /* The newest valid stored calibration, through the admission. The
     * calibration mode's result buffer is free at boot: load into it. */
    sins_cal_t *stored = &app->calm.result;
    app->st.boot_rc = store_load(stored, &app->st.store);
    app->out_stored = app->st.store.out_cfg;
    if (app->st.boot_rc >= 0) {
        app->st.boot_rc = app_load_cal(app, stored, NULL);
    }
    /* a stored output configuration wins over the target's defaults (not
     * over options it was given explicitly); one impossible here is left */
    if (!cfg->out_fixed && STORE_OUT_SET(app->out_stored)) {
        (void)app_set_output(app, STORE_OUT_PROTO(app->out_stored), STORE_OUT_DECIM(app->out_stored));
    }
    if (!cfg->node_fixed && app->st.store.node_id != 0u) {
        app->dc.node_id = app->st.store.node_id; /* store_load checked it: 1..DCAN_NODE_ID_MAX */
    }
    return SINS_OK;
}

int32_t app_set_output(sins_app_t *app, uint32_t proto, uint32_t decim)
{
    const uint32_t rate = hal_board_info()->rate_hz;
    incr_cfg_t ic = {0};
    if (proto > APP_PROTO_DRONECAN || decim > INCR_N_MAX ||
        (decim != 0u && incr_config(&ic, rate, decim) < 0)) {
        return -SINS_EINVAL;
    }
    if (canp_bus_load_permille(proto, rate, decim, app->raw.n) > CANP_LOAD_MAX_PERMILLE) {
        return -SINS_ENOSPC;
    }
    app->decim = decim;
    app->incr_cfg = ic;
    incr_reset(&app->incr);
    if (proto != app->proto) {
        app->proto = proto;
        app_dcan_init(app, app->dc.node_id, app->dc.uid); /* GlobalTimeSync and NodeStatus first */
        app->sync_started = false;                  /* SYNC and TEMP first */
        app->prev_sync_us = 0u;
    }
    return SINS_OK;
}

/* CONFIG: a read (aux CANP_CFG_KEEP, arg 0) or a change, applied now and
 * kept in the store with the calibration in force (an uncalibrated board
 * applies it until reset and stores it with its first COMMIT). aux bit 0
 * the protocol, bits 1-7 the DroneCAN node ID (0 keep). Reply: aux bit 0
 * stored, bits 1-7 the node ID in force; payload decimation bits 0-15,
 * protocol 16-17, bus load in per mille 20-31. */
static void app_config_cmd(sins_app_t *app, uint8_t aux, uint32_t arg, canp_reply_t *rep)
{
    const uint32_t rate = hal_board_info()->rate_hz;
    const bool keep = aux == CANP_CFG_KEEP;
    uint32_t proto = keep ? app->proto : CANP_CFG_PROTO(aux);
    const uint32_t node_req = keep ? 0u : CANP_CFG_NODE(aux); /* 0: keep */
    uint32_t node = node_req != 0u ? node_req : app->dc.node_id;
    uint32_t decim = app->decim;
    rep->code = CANP_CMD_CONFIG;
    rep->err = CANP_OK;
    rep->aux = 0u;
    const uint32_t d = arg & 0xFFFFu;
    const uint32_t hz = arg >> 16u;
    if (d != 0u) {
        decim = d;
    } else if (hz != 0u) {
        decim = hz <= rate && rate % hz == 0u ? rate / hz : 0u; /* 0: refused below */
    } else {
        /* keep the decimation */
    }
    const bool change = proto != app->proto || decim != app->decim || node != app->dc.node_id;
    if (change) {
        int32_t rc = (hz != 0u && decim == 0u) || node > DCAN_NODE_ID_MAX ? -SINS_EINVAL : SINS_OK;
        if (rc == SINS_OK && (proto != app->proto || decim != app->decim)) {
            rc = app_set_output(app, proto, decim);
        }
        if (rc == SINS_OK && node != app->dc.node_id) {
            app_dcan_init(app, (uint8_t)node, app->dc.uid); /* a new node: NodeStatus first */
        }
        if (rc < 0) {
            rep->err = rc == -SINS_ENOSPC ? CANP_ERR_LOAD : CANP_ERR_RANGE;
            proto = app->proto;
            decim = app->decim;
        } else {
            const uint16_t w = STORE_OUT_WORD(proto, decim);
            /* the node ID goes into the store once one was asked for */
            const uint8_t nw = node_req != 0u || app->st.store.node_id != 0u ? app->dc.node_id : 0u;
            store_info_t info;
            if (app->cal_valid && app->st.store.slot >= 0 && store_write_cfg(&app->cal, w, nw, &info) == SINS_OK) {
                app->st.store = info;
                app->out_stored = w;
            } else if (app->cal_valid && app->st.store.slot >= 0) {
                rep->err = CANP_ERR_NVM; /* in force, but not kept */
            } else {
                app->out_pending = true; /* nothing stored to carry it: COMMIT stores it */
            }
        }
    }
    const uint8_t ns = app->st.store.node_id;
    rep->aux = (uint8_t)((STORE_OUT_SET(app->out_stored) &&
                                  app->out_stored == STORE_OUT_WORD(app->proto, app->decim) &&
                                  (ns == 0u || ns == app->dc.node_id)
                              ? 1u
                              : 0u) |
                         ((uint32_t)app->dc.node_id << 1u));
    rep->payload = (decim & 0xFFFFu) | ((proto & 3u) << 16u) |
                   ((canp_bus_load_permille(proto, rate, decim, app->raw.n) & 0xFFFu) << 20u);
}

int32_t app_set_raw(sins_app_t *app, uint32_t n)
{
    if (n == 0u) {
        app->raw.n = 0u;
        app->raw.k = 0u;
        return SINS_OK;
    }
    /* a sum of n samples must fit its int26 field: n x full scale */
    const uint64_t fs = app->board.accel.fs_counts > app->board.gyro.fs_counts ? (uint64_t)app->board.accel.fs_counts
                                                                               : (uint64_t)app->board.gyro.fs_counts;
    if (n > CANP_RAW_N_MAX || fs > (uint64_t)APP_RAW_COUNT_MAX || (uint64_t)n * fs > (uint64_t)CANP_RAW_SUM_MAX) {
        return -SINS_EINVAL;
    }
    if (canp_bus_load_permille(app->proto, hal_board_info()->rate_hz, app->decim, n) > CANP_LOAD_MAX_PERMILLE) {
        return -SINS_ENOSPC;
    }
    app->raw.n = n;
    app->raw.k = 0u;
    app->raw.flags = CANP_RAW_F_START;
    return SINS_OK;
}

/* RAW: start (aux N) or stop (aux 0) the raw stream. Reply: aux the N in
 * force, payload the bus load in per mille with it (of the refused
 * combination on a refusal). */
static void app_raw_cmd(sins_app_t *app, uint8_t aux, canp_reply_t *rep)
{
    const int32_t rc = app_set_raw(app, aux);
    rep->code = CANP_CMD_RAW;
    rep->err = rc == SINS_OK ? CANP_OK : (rc == -SINS_ENOSPC ? CANP_ERR_LOAD : CANP_ERR_RANGE);
    rep->aux = (uint8_t)app->raw.n;
    rep->payload = canp_bus_load_permille(app->proto, hal_board_info()->rate_hz, app->decim,
                                          rc == SINS_OK ? app->raw.n : aux);
}

int32_t app_commit_cal(sins_app_t *app, const sins_cal_t *cal, cal_where_t *where, canp_reply_t *rep)
{
    const int32_t rc = cal_admit(cal, &app->board, where);
    if (rc < 0) {
        rep->err = CANP_ERR_CALCHECK;
        return rc;
    }
    store_info_t info;
    /* the output configuration in force goes with it when one was set */
    const uint16_t w = STORE_OUT_SET(app->out_stored) || app->out_pending
                           ? STORE_OUT_WORD(app->proto, app->decim)
                           : (uint16_t)STORE_OUT_NONE;
    const uint8_t nw = app->st.store.node_id != 0u || app->out_pending ? app->dc.node_id : 0u;
    if (store_write_cfg(cal, w, nw, &info) < 0) {
        rep->err = CANP_ERR_NVM;
        return -SINS_EIO;
    }
    app->out_stored = w;
    app->out_pending = false;
    app->st.store = info;
    app_swap(app, cal);
    rep->aux = (uint8_t)info.slot;
    rep->payload = info.seq;
    return SINS_OK;
}

/* COMMIT: admit, then write, then swap. A refused calibration never reaches
 * the store, and the pipeline in force survives a refusal or a failed
 * write. */
static void app_commit(sins_app_t *app, canp_reply_t *rep)
{
    calmode_t *cm = &app->calm;
    rep->code = CANP_CMD_COMMIT;
    rep->err = CANP_OK;
    rep->aux = 0u;
    rep->payload = 0u;
    if (cm->state != CALMODE_COMPUTED) {
        rep->err = CANP_ERR_STATE;
        return;
    }
    if (app_commit_cal(app, &cm->result, NULL, rep) < 0) {
        return;
    }
    cm->state = CALMODE_IDLE;
    cm->mask = 0u;
}

/* COMPUTE's result, the gyros' too: the one admission (what COMMIT would
 * put in force must pass it), the reply, and after an accepted one the
 * gyro fit's EV_GYRO. */
static void app_computed(sins_app_t *app, canp_reply_t *rep)
{
    if (rep->err == CANP_OK && cal_admit(&app->calm.result, &app->board, NULL) < 0) {
        calmode_refuse(&app->calm, rep);
    }
    app_reply(app, rep);
    if (rep->err == CANP_OK) {
        app_reply(app, &app->calm.gyro_ev);
    }
}

uint32_t app_idle(sins_app_t *app)
{
    app_pending_t *p = &app->pending;
    const uint32_t n = p->n;
    skew_idle(&app->pipe.skew, &app->ps.skew); /* a completed block's skew fit (sins/skew_cal.h) */
    upload_idle(app); /* the data frames received before the commands (an UPLOAD end) */
    for (uint32_t i = 0u; i < n; i++) {
        const uint8_t cmd = p->cmd[i];
        canp_reply_t rep;
        if (cmd != CANP_CMD_READ_CAL && cmd != CANP_CMD_UPLOAD && cmd != CANP_CMD_RAW) {
            upload_close(app, UPLOAD_WHY_INTERRUPTED); /* they use the scratch too */
        }
        if (cmd == CANP_CMD_UPLOAD) {
            upload_cmd(app, p->aux[i], p->arg[i], &rep);
        } else if (cmd == CANP_CMD_COMPUTE) {
            if (calmode_compute(&app->calm, &app->board.accel, &app->board.gyro,
                                app->cal_valid ? &app->cal : NULL, hal_board_info()->g_mps2,
                                &rep) == 0) {
                continue; /* the gyro fit runs: its end replies (app_fit_step) */
            }
            app_computed(app, &rep);
            continue;
        } else if (cmd == CANP_CMD_COMMIT) {
            app_commit(app, &rep);
        } else if (cmd == CANP_CMD_CONFIG && calmode_fitting(&app->calm)) {
            rep.code = cmd; /* the fit holds the scratch that the store writes through */
            rep.err = CANP_ERR_BUSY;
            rep.aux = 0u;
            rep.payload = 0u;
        } else if (cmd == CANP_CMD_CONFIG) {
            app_config_cmd(app, p->aux[i], p->arg[i], &rep);
        } else if (cmd == CANP_CMD_RAW) {
            app_raw_cmd(app, p->aux[i], &rep);
        } else { /* CANP_CMD_READ_CAL */
            rep.code = cmd;
            rep.aux = p->aux[i];
            rep.err = app->cal_valid ? CANP_OK : CANP_ERR_NO_CAL;
            rep.payload = app->cal_valid ? calmode_cal_page(&app->cal, p->aux[i]) : 0u;
        }
        app_reply(app, &rep);
    }
    p->n = 0u;
    if (calmode_fitting(&app->calm)) { /* one step of COMPUTE's gyro fit */
        canp_reply_t rep;
        if (calmode_fit_step(&app->calm, &app->board.gyro, &rep, &app->calm.gyro_ev) == 1) {
            app_computed(app, &rep);
        }
    }
    return n;
}

int32_t app_skew_ns(const sins_app_t *app, int32_t *sd_ns)
{
    return skew_estimate_ns(&app->ps.skew, sd_ns);
}

const sins_cal_t *app_cal(const sins_app_t *app)
{
    return app->cal_valid ? &app->cal : NULL;
}

const pipe_cfg_t *app_pipe(const sins_app_t *app)
{
    return &app->pipe;
}

const fdi_status_t *app_fdi_status(const sins_app_t *app)
{
    return &app->ps.fdi.st;
}

const cal_board_t *app_board(const sins_app_t *app)
{
    return &app->board;
}

const calmode_t *app_calmode(const sins_app_t *app)
{
    return &app->calm;
}

const app_stats_t *app_stats(const sins_app_t *app)
{
    return &app->st;
}

const canp_stats_t *app_can_stats(const sins_app_t *app)
{
    return &app->can.st;
}
