/*
 * app_can.c - the CAN side of the application's per-sample step (see
 * sins/app.h): received frames decoded and acted on, the calibration mode's
 * sample, the output frames at the configured decimation, the replies.
 * Per-sample path: integer only, checked by the build.
 */
#include "sins/app.h"

#include "sins/flags.h"
#include "sins_hal.h"

#include "app_impl.h"

/* calmode_sample's accumulators take the quads' counts in sensor-id order. */
_Static_assert(CALMODE_NS == (uint32_t)SINS_SENSOR_COUNT, "calibration mode: one accumulator per sensor");
/* canp_encode_outputs fills at most CANP_N_OUT frames: the four pairs, STATUS. */
_Static_assert(CANP_N_OUT == CANP_OFF_STATUS + 1u && CANP_OFF_RATE_Z + 1u == CANP_OFF_STATUS,
               "output frame offsets 0..4, STATUS last");
_Static_assert(CANP_N_NAV <= CANP_N_OUT && CANP_N_1HZ <= CANP_N_OUT, "one frame buffer for every kind");

/* The default of the optional HAL function (sins_hal.h): a target without
 * a transmit queue of its own drops nothing after accepting a frame. */
__attribute__((weak)) uint32_t hal_can_tx_dropped(void)
{
    return 0u;
}

void app_send(sins_app_t *app, const sins_can_frame_t *f)
{
    if (hal_can_send(f) < 0) {
        app->st.tx_drop++;
    } else {
        app->st.tx++;
    }
}

void app_reply(sins_app_t *app, const canp_reply_t *r)
{
    sins_can_frame_t f;
    canp_encode_reply(&app->can, r, &f);
    app_send(app, &f);
}

/* A received command: the calibration mode's own ones are answered now;
 * COMPUTE, COMMIT and READ_CAL (double, storage) wait for app_idle. */
static void app_command(sins_app_t *app, const canp_cmd_t *cmd)
{
    canp_reply_t rep;
    if (cmd->cmd == CANP_CMD_UNLOCK) {
        upload_unlock(app, &rep);
    } else if (upload_gate(app, cmd, &rep) == 0) {
        /* refused: no valid nonce, or the board is not still */
    } else if (calmode_command(&app->calm, cmd, &rep) == 0) {
        app_pending_t *p = &app->pending;
        bool busy = p->n >= APP_CAN_RX_MAX;
        for (uint32_t i = 0u; i < p->n; i++) {
            busy = busy || (cmd->cmd != CANP_CMD_READ_CAL && p->cmd[i] != CANP_CMD_READ_CAL);
        }
        if (!busy) {
            p->cmd[p->n] = cmd->cmd;
            p->aux[p->n] = cmd->aux;
            p->arg[p->n] = cmd->arg;
            p->n++;
            return;
        }
        rep.code = cmd->cmd;
        rep.aux = 0u;
        rep.payload = 0u;
        rep.err = CANP_ERR_STATE; /* one COMPUTE or COMMIT at a time */
    }
    app_reply(app, &rep);
}

/* Before the pipeline: received frames (at most APP_CAN_RX_MAX) and the
 * calibration mode's sample, so that flag 14 is right on this very sample. */
void app_can_rx(sins_app_t *app, const int32_t raw_a[QUAD_N], const int32_t raw_g[QUAD_N])
{
    sins_can_frame_t f;
    canp_cmd_t cmd;
    for (uint32_t k = 0u; k < APP_CAN_RX_MAX && hal_can_recv(&f) == 1; k++) {
        if ((f.id & SINS_CAN_EFF) != 0u) {
            (void)app_dcan_rx(app, &f); /* DroneCAN's (29-bit); the sins commands stay 11-bit */
        } else if (f.id == app->can.cfg.base + CANP_OFF_UPLOAD) {
            upload_rx(app, &f); /* an upload's data: queued for app_idle */
        } else if (canp_rx(&app->can, &f, &cmd) == 1) {
            app_command(app, &cmd);
        }
    }
    canp_reply_t ev;
    if (calmode_sample(&app->calm, raw_a, raw_g, &ev) == 1) {
        app_reply(app, &ev);
    }
}

/* The sins protocol's frames of a closed interval (a function of its own:
 * its frame buffers are not on the DroneCAN path's stack). */
static __attribute__((noinline)) void app_sins_tx(sins_app_t *app, const sins_interval_t *iv)
{
    /* since the last STATUS: a frame dropped (flag 28), a sensor event (29); CAN only */
    const uint32_t drops = app->st.tx_drop + hal_can_tx_dropped();
    const uint32_t extra = (drops != app->drops_seen ? SINS_F_TX_DROP : 0u) |
                           (app->events != 0u ? SINS_F_SENSOR_EVENT : 0u);
    app->drops_seen = drops;
    app->events = 0u;
    sins_output_t m;
    m.t_us = iv->t_us;
    for (uint32_t i = 0u; i < 3u; i++) {
        m.accel_q11_20[i] = iv->accel_q11_20[i];
        m.gyro_q10_21[i] = iv->gyro_q10_21[i];
    }
    m.ra_q11_20 = iv->ra_q11_20;
    m.rg_q10_21 = iv->rg_q10_21;
    m.flags = iv->flags | extra;
    m.avail = iv->avail;
    sins_can_frame_t f[CANP_N_OUT];
    const calmode_t *cm = &app->calm;
    /* the time reference first (1 Hz of the board clock, and the first
     * interval): the queueing time of the previous SYNC; the sites'
     * temperatures go last (TEMP), not time-critical */
    const bool tick = !app->sync_started || iv->t_us >= app->next_sync_us;
    if (tick) {
        canp_encode_sync(&app->can, app->prev_sync_us, &f[0]);
        app_send(app, &f[0]);
        app->prev_sync_us = iv->t_us;
        app->sync_started = true;
        app->next_sync_us = (iv->t_us - iv->t_us % 1000000u) + 1000000u;
    }
    uint32_t n = canp_encode_outputs(&app->can, &m, cm->state, cm->mask, cm->percent, f);
    for (uint32_t i = 0u; i < n; i++) {
        app_send(app, &f[i]);
    }
    n = canp_encode_nav(&app->can, iv, f);
    for (uint32_t i = 0u; i < n; i++) {
        app_send(app, &f[i]);
    }
    if (tick) {
        int32_t cdeg[4] = {0, 0, 0, 0};
        uint32_t have = 0u;
        for (uint32_t s = 0u; s < 4u; s++) {
            if (hal_temp_read((sins_site_t)s, &cdeg[s]) == SINS_OK) {
                have |= 1u << s;
            }
        }
        canp_encode_temp(&app->can, cdeg, have, &f[0]);
        app_send(app, &f[0]);
    }
}

/* After the pipeline: the output frames of each closed interval (every
 * cfg.can_decim samples): the interval's means and ORed flags. */
void app_can_tx(sins_app_t *app, const sins_output_t *out, const sins_interval_t *iv)
{
    app->events |= out->flags & (SINS_F_READ_ERROR | SINS_F_LATE);
    if (iv == NULL) {
        return;
    }
    if (app->proto == APP_PROTO_DRONECAN) {
        app_dcan_tx(app, out, iv);
        return;
    }
    app_sins_tx(app, iv);
}

/* v clipped to [-lim, lim]. */
static inline int32_t app_raw_clip(int32_t v, int32_t lim)
{
    return v > lim ? lim : (v < -lim ? -lim : v);
}

/* The raw stream (CMD RAW): one sample into the interval's sums; after n
 * samples the six frames go out (canp_encode_raw) and the next interval
 * starts. Counts are clipped to +-2^23 before summing (app_set_raw
 * refuses a full scale beyond it, so only a reading past full scale is
 * clipped), so that 255 of them stay within int32 (< 2^31); temperatures
 * to +-32767 centi-degrees. Not inlined: it costs nothing while the
 * stream is off (app_step tests n). */
__attribute__((noinline)) void app_raw_sample(sins_app_t *app, const pipe_in_t *in, const sins_output_t *out)
{
    app_raw_t *r = &app->raw;
    if (r->k == 0u) {
        const app_raw_t fresh = {.n = r->n, .have = 0x0Fu, .flags = r->flags & CANP_RAW_F_START};
        *r = fresh;
    }
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        r->sum[j] += app_raw_clip(in->raw_a[j], APP_RAW_COUNT_MAX);
        r->sum[QUAD_N + j] += app_raw_clip(in->raw_g[j], APP_RAW_COUNT_MAX);
    }
    for (uint32_t s = 0u; s < 4u; s++) {
        int32_t c = 0;
        if (hal_temp_read((sins_site_t)s, &c) == SINS_OK) {
            r->tsum[s] += app_raw_clip(c, 32767);
        } else {
            r->have &= ~(1u << s);
        }
    }
    r->flags |= (in->read_err != 0u ? CANP_RAW_F_READ_ERR : 0u) |
                ((out->flags & (SINS_F_ACCEL_SAT | SINS_F_GYRO_SAT)) != 0u ? CANP_RAW_F_SAT : 0u);
    if (++r->k < r->n) {
        return;
    }
    canp_raw_t m;
    for (uint32_t i = 0u; i < 2u * QUAD_N; i++) {
        m.sum[i] = r->sum[i];
    }
    const int32_t n = (int32_t)r->n; /* 1..255 */
    for (uint32_t s = 0u; s < 4u; s++) { /* the mean, rounded half away from zero: |tsum| < 2^23 */
        const int32_t t = r->tsum[s];
        const int32_t q = ((t < 0 ? -t : t) + n / 2) / n;
        m.temp_cdeg[s] = t < 0 ? -q : q;
    }
    m.have = r->have;
    m.t_us = in->t_us;
    m.n = r->n;
    m.flags = r->flags;
    sins_can_frame_t f[CANP_N_RAW];
    const uint32_t nf = canp_encode_raw(&app->can, &m, f);
    for (uint32_t i = 0u; i < nf; i++) {
        app_send(app, &f[i]);
    }
    r->k = 0u;
    r->flags = 0u;
}
