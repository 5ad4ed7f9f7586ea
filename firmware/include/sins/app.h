/*
 * app.h - the sins-imu application: per data-ready event read the eight
 * sensors, run the per-sample pipeline (pipeline.h), drive the FAULT line,
 * handle the CAN commands and the calibration mode, publish the output
 * frames, hand the record to hal_output. Between samples (app_idle): the
 * commands that use double or storage. Written once against hal/sins_hal.h;
 * runs unchanged on every target.
 *
 * Files: app_step.c (the per-sample step and loop: integer only, in the
 * banned-token scan) and app_cold.c (init, the boot load, admission and
 * COMMIT, the idle work). Memory: one caller-owned sins_app_t (static on
 * the board); no heap. Its fields are the application's own: other modules
 * read it through the functions below.
 */
#ifndef SINS_APP_H
#define SINS_APP_H

#include "admit.h"
#include "cal.h"
#include "calmode.h"
#include "canp.h"
#include "dcan.h"
#include "incr.h"
#include "output.h"
#include "pipeline.h"
#include "sins_types.h"
#include "store.h"
#include "upload.h"

#define APP_CAN_RX_MAX 4u /* received frames handled per sample, at most */

/* What the target sets at start-up (app_config_default gives the board's). */
typedef struct {
    uint32_t can_base;   /* first CAN identifier (canp.h), CANP_BASE_DEFAULT */
    uint32_t can_decim;  /* output frames every can_decim samples; 0: replies only */
    uint32_t cal_avg_ms; /* calibration mode: averaging time per pose; 0: default (2 s) */
    uint32_t can_proto;  /* APP_PROTO_SINS (docs/can.md) or APP_PROTO_DRONECAN */
    uint32_t node_id;    /* DroneCAN node ID 1..DCAN_NODE_ID_MAX */
    uint8_t uid[16];     /* DroneCAN unique ID (GetNodeInfo); all zero: the default */
    bool out_fixed;      /* true: can_decim and can_proto win over a stored output
                            configuration (a target given them explicitly) */
    bool node_fixed;     /* true: node_id wins over a stored node ID (given explicitly) */
} app_config_t;

#define APP_PROTO_SINS 0u
#define APP_PROTO_DRONECAN 1u

/* The DroneCAN side's state (app_dcan.c). */
typedef struct {
    uint8_t node_id;
    uint8_t uid[16];
    uint8_t tid_raw;         /* transfer IDs, per data type */
    uint8_t tid_fdi;
    uint8_t tid_status;
    uint8_t tid_sync;
    bool started;            /* the first interval has been sent */
    uint64_t next_1hz_us;    /* time of the next NodeStatus and GlobalTimeSync */
    uint64_t prev_sync_us;   /* when the previous GlobalTimeSync was queued (0: none yet) */
    uint32_t last_flags;     /* the last interval's flags (NodeStatus, GetNodeInfo) */
    uint8_t buf[DCAN_PAYLOAD_MAX]; /* the payload being sent (here, not on the sample stack) */
} app_dcan_t;

/* Counters for the target's report. */
typedef struct {
    uint32_t tx;         /* frames the HAL queued */
    uint32_t tx_drop;    /* frames the HAL refused (queue full) */
    int32_t boot_rc;     /* store_load / admission result at boot (0: a stored calibration in force) */
    store_info_t store;  /* the store slot in force */
    uint64_t samples;    /* samples processed */
} app_stats_t;

/* The raw stream (CMD RAW, docs/can.md "Raw capture"): the sums of the
 * interval being accumulated. n 0: off (then nothing per sample but one
 * test). Counts clipped to +-APP_RAW_COUNT_MAX before summing (255 of them
 * stay below 2^31), temperatures to +-32767 centi-degrees. */
#define APP_RAW_COUNT_MAX (1 << 23)
typedef struct {
    uint32_t n;          /* decimation in force, 0 off */
    uint32_t k;          /* samples in the interval so far */
    int32_t sum[2u * QUAD_N]; /* sensor-id order: accel x, y, z, 0, gyro x, y, z, 0 */
    int32_t tsum[4];     /* centi-degrees C */
    uint32_t have;       /* sites with a temperature in every sample so far */
    uint32_t flags;      /* CANP_RAW_F_* */
} app_raw_t;

/* The commands waiting for app_idle (COMPUTE, COMMIT, READ_CAL, CONFIG). */
typedef struct {
    uint8_t cmd[APP_CAN_RX_MAX]; /* CANP_CMD_* */
    uint8_t aux[APP_CAN_RX_MAX]; /* READ_CAL: the page; CONFIG: the protocol and node ID */
    uint32_t arg[APP_CAN_RX_MAX]; /* CONFIG: decimation / rate */
    uint8_t n;
} app_pending_t;

typedef struct sins_app {
    pipe_cfg_t pipe;         /* the pipeline configuration in force */
    pipe_state_t ps;         /* its state */
    cal_board_t board;       /* nominal description (hal_board_info, hal_sensor) */
    sins_cal_t cal;          /* calibration in force (valid if cal_valid) */
    bool cal_valid;
    bool fault_gpio;         /* level last written to SINS_GPIO_FAULT */
    uint32_t decim;          /* output interval in samples (app_config_t), 0: no output frames */
    incr_cfg_t incr_cfg;     /* the output interval (sins/incr.h); n 0 when decim is 0 */
    incr_state_t incr;       /* its increments and means so far */
    sins_interval_t iv;      /* the last closed interval */
    uint32_t proto;          /* APP_PROTO_* in force */
    app_dcan_t dc;           /* DroneCAN side */
    uint64_t next_sync_us;   /* sins protocol: time of the next SYNC and TEMP frames */
    uint64_t prev_sync_us;   /* when the previous SYNC was queued (0: none yet) */
    bool sync_started;       /* the first SYNC has been sent */
    uint16_t out_stored;     /* the output configuration word in the store (STORE_OUT_NONE) */
    bool out_pending;        /* a CONFIG applied but not stored yet (the next COMMIT stores it) */
    uint32_t drops_seen;     /* tx_drop + hal_can_tx_dropped() at the last STATUS frame */
    uint32_t events;         /* flags 18, 21 seen since the last STATUS frame */
    canp_t can;              /* protocol codec state */
    calmode_t calm;          /* calibration mode */
    app_pending_t pending;
    app_raw_t raw;           /* the raw stream */
    app_stats_t st;
    upload_lock_t lock;      /* the unlock handshake (sins/upload.h) */
    upload_t up;             /* the upload session */
} sins_app_t;

/* The board's configuration: base CANP_BASE_DEFAULT, decimation
 * CANP_DECIM_DEFAULT, the default averaging. */
void app_config_default(app_config_t *cfg);

/*
 * Initialise from hal_board_info() and hal_sensor() with cfg (NULL: the
 * defaults): nominal coefficients, flag 15, then the newest valid stored
 * calibration through the admission (app_stats_t.boot_rc says how it
 * went). Call after hal_init(). Returns 0 or a negated error (-SINS_ENOENT
 * without an accel triad, -SINS_EINVAL for a bad board description or cfg).
 */
int32_t app_init(sins_app_t *app, const app_config_t *cfg);

/*
 * Put a calibration in force: cal_admit (sins/admit.h), then the swap
 * (pipe_build). On a refusal returns its -SINS_ECAL_* (and *where, may be
 * NULL, names the field); the calibration, coefficients and FDI state in
 * force are untouched. Not per sample (double).
 */
int32_t app_load_cal(sins_app_t *app, const sins_cal_t *cal, cal_where_t *where);

/* One sample: read the latched sensors, handle received CAN frames and the
 * calibration mode, run the pipeline, fill *out, publish, hal_output.
 * Integer only, bounded time. */
void app_step(sins_app_t *app, sins_output_t *out);

/* The latched sample as the pipeline's input: the eight counts through the
 * sensors' operations (a missing or failing sensor reads 0; a failure sets
 * its read_err bit and flag 18), the time. What app_step reads; exported for
 * the float32 comparison build. Integer only, O(1). */
void app_read(pipe_in_t *in);

/*
 * Put an output configuration in force (CAN CONFIG, docs/can.md): proto
 * APP_PROTO_*, decim 0..INCR_N_MAX (0: no output frames). The interval
 * being integrated is discarded and the next starts at the next sample.
 * Returns 0, -SINS_EINVAL (impossible: an interval longer than
 * INCR_T_MAX_US, a bad protocol) or -SINS_ENOSPC (the bus load of the
 * combination above CANP_LOAD_MAX_PERMILLE); nothing changes on an error.
 * Not per sample.
 */
int32_t app_set_output(sins_app_t *app, uint32_t proto, uint32_t decim);

/*
 * Start (n 1..CANP_RAW_N_MAX) or stop (n 0) the raw stream (CAN RAW,
 * docs/can.md): the first interval starts with the next sample. Returns 0,
 * -SINS_EINVAL (n above CANP_RAW_N_MAX, n times a sensor's full scale
 * beyond CANP_RAW_SUM_MAX, or a full scale beyond APP_RAW_COUNT_MAX) or -SINS_ENOSPC (the bus load with the output
 * in force above CANP_LOAD_MAX_PERMILLE); nothing changes on an error. Not
 * per sample.
 */
int32_t app_set_raw(sins_app_t *app, uint32_t n);

/* Between samples: run the queued COMPUTE, COMMIT, READ_CAL and CONFIG commands and
 * send their replies. Bounded (APP_CAN_RX_MAX commands); not per sample.
 * Returns the commands run. */
uint32_t app_idle(sins_app_t *app);

/* The loop: hal_wait_sample, app_step, app_idle, hal_watchdog_kick until the
 * source ends. Returns 0 at the end of data or the negated error that
 * stopped it. */
int32_t app_run(sins_app_t *app);

/* Read-only views. */
const sins_cal_t *app_cal(const sins_app_t *app); /* in force, or NULL (flag 15) */
const pipe_cfg_t *app_pipe(const sins_app_t *app);
/* The inter-chip skew estimated from the samples (chip B after chip A,
 * ns; 0 until significant), *sd_ns its standard deviation (0: none yet;
 * sd_ns may be NULL). docs/fdi.md "Inter-chip skew". */
int32_t app_skew_ns(const sins_app_t *app, int32_t *sd_ns);
const fdi_status_t *app_fdi_status(const sins_app_t *app);
const cal_board_t *app_board(const sins_app_t *app);
const calmode_t *app_calmode(const sins_app_t *app);
const app_stats_t *app_stats(const sins_app_t *app);
const canp_stats_t *app_can_stats(const sins_app_t *app); /* the codec's receive counters */

#endif /* SINS_APP_H */
