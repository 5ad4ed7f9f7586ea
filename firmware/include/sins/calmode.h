/*
 * calmode.h - the board's calibration mode (six-position method, entered
 * over CAN; docs/calmode.md).
 *
 * Per sample (calmode_sample, integer only): a block stillness test
 * (variance of each accel count over blocks of cfg.win samples, compared
 * with cfg.var_max counts^2, and the drift of each block's mean from the
 * pose's first block, against cfg.drift_max: slow motion), the averaging of a pose (sums of deviations
 * from the pose's first sample, clipped to +-2^15 counts, in int64) and the
 * recognition of the vertical axis. On command (calmode_compute, double):
 * the pose means go to cal_six_compute.
 *
 * States: IDLE -> (ENTER) READY -> (CAPTURE) WAIT_STILL -> AVERAGING ->
 * READY (pose in or refused) ... -> (COMPUTE, six poses in) COMPUTED ->
 * (COMMIT) IDLE. ABORT: any -> IDLE. The calibration in force changes
 * only on COMMIT (the application's: admit, store_write, then the swap).
 *
 * Memory: one calmode_t (about 1.7 KB); no allocation.
 */
#ifndef SINS_CALMODE_H
#define SINS_CALMODE_H

#include "admit.h"
#include "cal.h"
#include "cal_six.h"
#include "canp.h"
#include "sins_types.h"

#define CALMODE_IDLE 0u
#define CALMODE_READY 1u
#define CALMODE_WAIT_STILL 2u
#define CALMODE_AVERAGING 3u
#define CALMODE_COMPUTED 4u
#define CALMODE_FITTING 5u  /* COMPUTE's gyro fit runs, a turn per idle call */

#define CALMODE_WIN_MAX 4096u       /* largest stillness block, samples */
#define CALMODE_DEV_MAX 32767       /* deviation clip of the accumulators, counts */
#define CALMODE_PHASE_WAIT 0u       /* EV_PROGRESS aux */
#define CALMODE_PHASE_AVG 1u
#define CALMODE_NS 8u               /* accel x,y,z,0 then gyro x,y,z,0 */
#define CALMODE_TURNS_MAX 12u       /* turns kept for the gyro fit */
#define CALMODE_TURNS_MIN 9u        /* turns the gyro fit needs (the six poses give five) */
#define CALMODE_TURN_N_MAX 65535u   /* longest turn, samples */
#define CALMODE_TURN_S_MAX 268435456 /* largest |summed counts| of a turn (2^28) */
#define CALMODE_CONE_DIV 256        /* the coning sum takes the running sum / 256 */
#define CALMODE_FIT_ITER_MAX 16u    /* Gauss-Newton iterations of the gyro fit */
#define CALMODE_FIT_CUT_ITER 6u     /* from this iteration on, outlying turns are left out */
#define CALMODE_FIT_RMS_MAX 2e-3    /* rad: a fit above this RMS residual is refused */
#define CALMODE_AUX_AXES 0x80u      /* EV_GYRO INCOMPLETE aux: turns about too few axes */

typedef struct {
    uint32_t win;          /* stillness block, samples (1..CALMODE_WIN_MAX) */
    uint32_t avg_n;        /* samples averaged per pose */
    uint32_t timeout_n;    /* samples to wait for stillness before TIMEOUT */
    int64_t var_max;       /* still: per-block variance <= var_max, counts^2 */
    int32_t up_min;        /* vertical axis: up_min <= |mean| <= up_max, counts */
    int32_t up_max;
    int32_t side_max;      /* the other two axes: |mean| <= side_max, counts */
    int32_t drift_max;     /* a block mean may differ from the pose's first by this, counts */
    uint32_t progress_step; /* EV_PROGRESS every this many percent (1..100) */
    uint32_t rate_hz;      /* sample rate: the gyro fit's time step */
} calmode_cfg_t;

typedef struct {
    int32_t ref[CALMODE_NS];   /* first sample of the pose, counts */
    int64_t sum[CALMODE_NS];   /* sum of (m - ref) */
    int64_t sumsq[CALMODE_NS]; /* sum of (m - ref)^2 */
    uint32_t n;
} calmode_acc_t;

/* A turn being integrated (per sample, integer): the raw gyro counts from
 * the end of one still capture on. |s| <= 2^28 + 2^19 (checked), |c| <= 2^19
 * (clipped), n <= 2^16: w = sum k c_k < 2^51, cone = sum (S_{k-1}/256) x c_k
 * < 2^56. */
typedef struct {
    int32_t s[4];      /* sum of counts, gyro x, y, z, 0 */
    int64_t w[3];      /* sum of k c_k, k = 1..n */
    int64_t cone[3];   /* sum of (S_{k-1} / CALMODE_CONE_DIV) x c_k */
    uint32_t n;
    bool bad;          /* too long or too large: not a turn */
} calmode_run_t;

/* A recorded turn: its integrals and the gravity before and after it (the
 * two still captures' accelerometer means, Q8 counts, x, y, z). */
typedef struct {
    calmode_run_t run;
    int32_t ga_q8[3];
    int32_t gb_q8[3];
} calmode_turn_t;

typedef struct {
    calmode_cfg_t cfg;
    uint32_t state;     /* CALMODE_* */
    uint32_t mask;      /* poses in: bit p for pose p (+x,-x,+y,-y,+z,-z) */
    uint32_t percent;   /* progress of the running capture */
    uint32_t next_pct;  /* next progress report */
    uint32_t wait_n;    /* samples waited for stillness */
    uint8_t present_a;  /* accel sensors present (bit j) */
    uint8_t present_g;
    /* stillness block */
    int32_t blk_ref[4];
    int64_t blk_sum[4];
    int64_t blk_sq[4];
    uint32_t blk_n;
    int64_t blk0_sum[4];   /* sum over the first block of the averaging, counts */
    bool have_blk0;
    calmode_acc_t cur;
    calmode_acc_t pose[CAL_SIX_POSES];
    sins_cal_t result;  /* valid in CALMODE_COMPUTED */
    cal_six_report_t rep;
    bool still;         /* the last completed stillness block was still */
    uint32_t watch_n;   /* samples for which the stillness test runs in IDLE (calmode_watch) */
    /* gyro turns (docs/calmode.md, "The gyros") */
    calmode_run_t run;      /* since the last still capture */
    calmode_run_t run_avg;  /* run at the start of the running capture's averaging */
    bool have_prev;         /* a still capture started the chain */
    int32_t prev_q8[3];     /* its accelerometer means, Q8 counts */
    uint32_t n_turns;
    calmode_turn_t turn[CALMODE_TURNS_MAX];
    /* the gyro fit (state CALMODE_FITTING): its progress; the numbers in
     * the cold scratch (owner calmode_fit_step) */
    uint32_t fit_t;         /* next turn of the running iteration */
    uint32_t fit_iter;
    canp_reply_t fit_rep;   /* COMPUTE's reply, sent when the fit ends */
    canp_reply_t gyro_ev;   /* EV_GYRO, after COMPUTE's reply */
} calmode_t;

/* Defaults from the board: win rate/10, avg_n 2 s, timeout 30 s, var_max
 * 100 counts^2 at 4096 LSB/g, scaled with the square of the scale (sigma
 * 2.4 mg: 400 counts^2 on the 8192 LSB/g board), drift 2 mg (at least 2 counts), up within +-10 % of g,
 * sides within sin(10 deg) g. (The eq. 9 tolerance is CAL_EQ9_TOL_MPS2,
 * cal_six.h, as everywhere.) Not per sample (double). */
void calmode_cfg_default(calmode_cfg_t *cfg, uint32_t rate_hz, double accel_counts_per_g);

/* Initialise in IDLE. cfg is copied (win clipped to 1..CALMODE_WIN_MAX). */
void calmode_init(calmode_t *cm, const calmode_cfg_t *cfg, uint8_t present_a, uint8_t present_g);

/*
 * Handle ENTER, CAPTURE, ABORT and STATUS (the commands that need no double
 * and no storage): fills *rep (code = cmd). Returns 1 when handled, 0 for
 * the others (COMPUTE, COMMIT, READ_CAL: the caller's). O(1).
 */
int32_t calmode_command(calmode_t *cm, const canp_cmd_t *cmd, canp_reply_t *rep);

/*
 * One sample: raw_a, raw_g the raw counts (x, y, z, 0). Returns 1 and fills
 * *ev (EV_PROGRESS or EV_POSE) when there is something to report, else 0.
 * Integer only, O(1).
 */
int32_t calmode_sample(calmode_t *cm, const int32_t raw_a[4], const int32_t raw_g[4],
                       canp_reply_t *ev);

/* True when the last completed stillness block (cfg.win samples, the
 * accelerometers' variance against cfg.var_max) was still: the test of a
 * capture, run in calibration mode, and in IDLE only while calmode_watch
 * armed it (the unlock's condition, sins/upload.h). False until the first
 * block, and in IDLE when not armed. O(1). */
static inline bool calmode_still(const calmode_t *cm)
{
    return cm->still;
}

/* Run the stillness test in IDLE for the next n samples too (at least: an
 * armed test is never shortened; its running block goes on). Issue 24:
 * outside calibration mode the test costs nothing unless a command needs
 * it (UNLOCK arms it for the nonce's life, an upload while it runs). O(1). */
static inline void calmode_watch(calmode_t *cm, uint32_t n)
{
    if (cm->watch_n < n) {
        cm->watch_n = n;
    }
}

/* True while in calibration mode (flag bit 14). O(1). */
static inline bool calmode_active(const calmode_t *cm)
{
    return cm->state != CALMODE_IDLE;
}

/*
 * COMPUTE: the six poses through cal_six_compute (the board's nominal
 * descriptions and g, the eq. 9 tolerance CAL_EQ9_TOL_MPS2; prev: the
 * calibration in force or NULL). Fills *rep (err CANP_OK, _STATE,
 * _INCOMPLETE, _EQ9 or _CALCHECK; aux worst pose; payload max | |a| - g | in
 * 1e-6 m/s^2, saturated). On success the state is COMPUTED and cm->result
 * holds the calibration, which the caller then takes through the admission
 * (cal_admit; the application does, in app_idle, with the board's
 * description) and refuses with calmode_refuse when it fails. Not per
 * sample (double), O(1). Returns 1 when *rep is the reply; 0 when the gyro
 * fit has started (state CALMODE_FITTING): the reply comes from
 * calmode_fit_step. The EV_GYRO event of a reply with err OK is in
 * cm->gyro_ev (a fit that did not run: INCOMPLETE).
 */
int32_t calmode_compute(calmode_t *cm, const cal_nominal_t *nom_a, const cal_nominal_t *nom_g,
                        const sins_cal_t *prev, double g_mps2, canp_reply_t *rep);

/*
 * The gyro fit, a step per idle call while calmode_fitting(): one turn's
 * residual and Jacobian, or at the end of an iteration the 9x9 solve
 * (bounded: about 40,000 instructions on the Cortex-M4, so that no sample
 * waits). Returns 0 while it runs; 1 when it ends: *rep is COMPUTE's reply
 * (the state COMPUTED), *ev the EV_GYRO event (err OK: aux turns used,
 * payload RMS residual in urad; INCOMPLETE: aux more turns needed, bit 7
 * about too few axes; CALCHECK: the fit failed, the gyro axes stay
 * nominal). After 1 the caller admits the result as after COMPUTE. Not per
 * sample (double).
 */
int32_t calmode_fit_step(calmode_t *cm, const cal_nominal_t *nom_g, canp_reply_t *rep,
                         canp_reply_t *ev);

/* calmode_compute's: start the gyro fit (1), or not (0: cm->gyro_ev says
 * why, INCOMPLETE). Not per sample. */
int32_t calmode_gyro_begin(calmode_t *cm, const cal_nominal_t *nom_g);

static inline bool calmode_fitting(const calmode_t *cm)
{
    return cm->state == CALMODE_FITTING;
}

/* The computed result was refused (the admission): back to READY, the
 * reply's err CANP_ERR_CALCHECK. Not per sample. */
void calmode_refuse(calmode_t *cm, canp_reply_t *rep);

/* The READ_CAL page value of cal as float32 bits (page < CANP_CAL_PAGES;
 * docs/can.md). Not per sample. */
uint32_t calmode_cal_page(const sins_cal_t *cal, uint32_t page);

#endif /* SINS_CALMODE_H */
