/*
 * app_dcan.c - the application's DroneCAN mode (docs/can.md, "DroneCAN
 * mode"): what is sent when, through the codec sins/dcan.h. Per closed
 * output interval: uavcan.equipment.ahrs.RawIMU (its integrals the
 * interval's increments) and sins.FdiStatus; at 1 Hz of the board's clock
 * (the first interval, then every second): GlobalTimeSync (the board is
 * the bus's time master: its microsecond clock is the time base of every
 * timestamp it sends) and NodeStatus (health and mode from the FDI flags);
 * GetNodeInfo requests answered. Per-sample path: integer only.
 */
#include "sins/app.h"

#include "sins/flags.h"
#include "sins_hal.h"

#include "app_impl.h"

#define APP_SW_MAJOR 1u
#define APP_SW_MINOR 4u

_Static_assert(DCAN_RAW_IMU_LEN <= DCAN_PAYLOAD_MAX && DCAN_NODE_INFO_LEN <= DCAN_PAYLOAD_MAX,
               "the payload buffer holds every message");

void app_dcan_init(sins_app_t *app, uint8_t node_id, const uint8_t uid[16])
{
    app_dcan_t *d = &app->dc;
    static const uint8_t def[16] = {'s', 'i', 'n', 's', '-', 'i', 'm', 'u', 0, 0, 0, 0, 0, 0, 0, 1};
    bool zero = true;
    for (uint32_t i = 0u; i < 16u; i++) {
        zero = zero && uid[i] == 0u;
    }
    for (uint32_t i = 0u; i < 16u; i++) {
        d->uid[i] = zero ? def[i] : uid[i];
    }
    d->node_id = node_id;
    d->tid_raw = 0u;
    d->tid_fdi = 0u;
    d->tid_status = 0u;
    d->tid_sync = 0u;
    d->started = false;
    d->next_1hz_us = 0u;
    d->prev_sync_us = 0u;
    d->last_flags = 0u;
}

/* NodeStatus from the flags of the last interval: ERROR for an untrusted
 * output (a fault detected, not isolated) or a failed read, WARNING for an
 * isolated sensor, a reconfigured output, saturation, late samples or no
 * calibration; MAINTENANCE in calibration mode. */
static void app_dcan_status(const sins_app_t *app, uint64_t t_us, dcan_status_t *st)
{
    const uint32_t fl = app->dc.last_flags;
    const uint32_t err = SINS_F_ACCEL_UNTRUSTED | SINS_F_GYRO_UNTRUSTED | SINS_F_READ_ERROR |
                         SINS_F_ACCEL_PARITY | SINS_F_GYRO_PARITY;
    const uint32_t warn = (0xFFu << SINS_F_ACCEL_ISO_SHIFT) | SINS_F_ACCEL_RECONF | SINS_F_GYRO_RECONF |
                          SINS_F_ACCEL_SAT | SINS_F_GYRO_SAT | SINS_F_NO_CAL | SINS_F_LATE;
    st->uptime_s = (uint32_t)(t_us / 1000000u);
    st->health = (uint8_t)((fl & err) != 0u ? DCAN_HEALTH_ERROR : ((fl & warn) != 0u ? DCAN_HEALTH_WARNING : DCAN_HEALTH_OK));
    st->mode = (uint8_t)((fl & SINS_F_CAL_MODE) != 0u ? DCAN_MODE_MAINTENANCE
                                            : (app->dc.started ? DCAN_MODE_OPERATIONAL : DCAN_MODE_INITIALIZATION));
    st->vendor = (uint16_t)(fl & 0xFFFFu);
}

/* Every frame of one transfer to the HAL, in order. */
static void app_dcan_send(sins_app_t *app, const dcan_xfer_t *x)
{
    const uint32_t nf = DCAN_FRAMES(x->len);
    for (uint32_t i = 0u; i < nf; i++) {
        sins_can_frame_t f;
        dcan_frame(x, i, &f);
        app_send(app, &f);
    }
}

static void app_dcan_msg(sins_app_t *app, uint32_t prio, uint32_t type_id, uint64_t sig, uint8_t *tid,
                         const uint8_t *p, uint32_t len)
{
    const dcan_xfer_t x = {dcan_msg_id(prio, type_id, app->dc.node_id), sig, *tid, (uint16_t)len, p};
    app_dcan_send(app, &x);
    *tid = (uint8_t)((*tid + 1u) & 0x1Fu);
}

int32_t app_dcan_rx(sins_app_t *app, const sins_can_frame_t *f)
{
    uint8_t src = 0u;
    uint8_t tid = 0u;
    if (app->proto != APP_PROTO_DRONECAN || dcan_rx_node_info_req(f, app->dc.node_id, &src, &tid) != 1) {
        return 0;
    }
    uint8_t *p = app->dc.buf;
    dcan_status_t st;
    app_dcan_status(app, hal_time_us(), &st);
    const uint32_t n = dcan_node_info(&st, app->dc.uid, APP_SW_MAJOR, APP_SW_MINOR, p);
    const dcan_xfer_t x = {dcan_srv_id(DCAN_PRIO_SERVICE, DCAN_SRV_GET_NODE_INFO, false, src, app->dc.node_id),
                           DCAN_SIG_GET_NODE_INFO, tid, (uint16_t)n, p};
    app_dcan_send(app, &x);
    return 1;
}

void app_dcan_tx(sins_app_t *app, const sins_output_t *out, const sins_interval_t *iv)
{
    app_dcan_t *d = &app->dc;
    uint8_t *p = d->buf;
    const bool tick = !d->started || iv->t_us >= d->next_1hz_us;
    if (tick) { /* the time reference first: the transmission time of the previous one */
        const uint32_t n = dcan_time_sync(d->prev_sync_us, p);
        app_dcan_msg(app, DCAN_PRIO_TIME_SYNC, DCAN_ID_TIME_SYNC, DCAN_SIG_TIME_SYNC, &d->tid_sync, p, n);
        d->prev_sync_us = iv->t_us;
    }
    uint32_t n = dcan_raw_imu(iv, out, iv->t_us, p);
    app_dcan_msg(app, DCAN_PRIO_RAW_IMU, DCAN_ID_RAW_IMU, DCAN_SIG_RAW_IMU, &d->tid_raw, p, n);
    n = dcan_fdi_status(iv, p);
    app_dcan_msg(app, DCAN_PRIO_FDI_STATUS, DCAN_ID_FDI_STATUS, DCAN_SIG_FDI_STATUS, &d->tid_fdi, p, n);
    d->last_flags = iv->flags;
    if (tick) {
        d->started = true;
        dcan_status_t st;
        app_dcan_status(app, iv->t_us, &st);
        n = dcan_node_status(&st, p);
        app_dcan_msg(app, DCAN_PRIO_NODE_STATUS, DCAN_ID_NODE_STATUS, DCAN_SIG_NODE_STATUS, &d->tid_status, p, n);
        /* the next second of the board's clock (never more than one behind) */
        d->next_1hz_us = (iv->t_us - iv->t_us % 1000000u) + 1000000u;
    }
}
