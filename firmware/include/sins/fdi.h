/*
 * fdi.h - fault detection, isolation and reconfiguration (FDI) of the two
 * sensor quads.
 * Design, thresholds, isolability and measured figures: docs/fdi.md.
 *
 * Per sample (fdi_step, integer only, bounded time, no allocation), after
 * the quads and the lever-arm step (lever.h):
 *   1. detection per quad: |r| > k sigma_r (k = FDI_K_THR_X100 / 100) and a
 *      two-sided CUSUM on z = r / sigma_r (Q16), with a clear-hold;
 *   2. per-sensor checks on the raw counts, accel on odd and gyro on even
 *      samples: stuck (no change over whole mini-blocks of 8 checks), zero,
 *      rail, read errors, noise far above the calibrated level
 *      (second-difference outliers, one sensor per check, counted per block);
 *   3. block sums for the decimated tests, which run once every
 *      2^FDI_BLOCK_LOG2 samples: gravity test on the leave-one-out accel
 *      triads, Earth-rate test per gyro, noise decision;
 *   4. the state machine: isolation, reconfiguration, readmission.
 * Configuration (fdi_cfg_t, built by fdi_build at load time, read-only per
 * sample) and state (fdi_state_t, per sample) are separate types.
 * Cost: about 393 Cortex-M4 instructions per sample for both quads
 * (docs/performance.md, per function); the block-end work (~2000
 * instructions) runs once per block.
 *
 * Overflow: every intermediate is bounded and documented at its use;
 * outputs and accumulators saturate (never wrap).
 */
#ifndef SINS_FDI_H
#define SINS_FDI_H

#include "quad.h"
#include "sins_types.h"

#define FDI_ACCEL 0u
#define FDI_GYRO 1u
#define FDI_NONE 0xFFu /* no sensor isolated */

/* Fault kinds (3-bit code, flag bits 22-24 accel, 25-27 gyro). */
#define FDI_KIND_NONE 0u
#define FDI_KIND_STUCK 1u   /* output constant (run of equal counts) */
#define FDI_KIND_ZERO 2u    /* output stuck at 0 */
#define FDI_KIND_RAIL 3u    /* output stuck at +-full scale */
#define FDI_KIND_MISSING 4u /* reads fail (no sample from the sensor) */
#define FDI_KIND_NOISY 5u   /* noise far above its calibrated level */
#define FDI_KIND_BIAS 6u    /* bias step or drift: isolated by gravity / Earth rate */

/* Quad state (fdi_quad_status_t.state). */
#define FDI_ST_OK 0u        /* no fault */
#define FDI_ST_DETECTED 1u  /* fault detected, not isolated: output not trusted */
#define FDI_ST_ISOLATED 2u  /* one sensor isolated, output reconfigured */

/* Tuning (documented in docs/fdi.md). */
#define FDI_K_THR_X100 536     /* single-sample threshold k = 5.36: 8.3e-8 two-sided */
#define FDI_CUSUM_K_Q16 26214  /* CUSUM reference 0.4 sigma */
#define FDI_CUSUM_H_Q16 1638400 /* CUSUM threshold 25 (sigma units) */
#define FDI_Z_CLIP_Q16 1048576 /* |z| clipped to 16 sigma */
#define FDI_CLEAR_N 64u        /* parity flag clears after 64 quiet samples */
#define FDI_BLOCK_LOG2 8u      /* decimated tests every 256 samples */
#define FDI_MISSING_N 3u       /* consecutive read errors -> MISSING */
#define FDI_NOISY_COUNT 7u     /* outliers (|d2| > 3 sigma_d2) of 32 per block -> NOISY */
#define FDI_MINI_LOG2 3u       /* stuck test: "no change" over 8 checks (16 samples) */
#define FDI_ISO_CONFIRM 2u     /* gravity / Earth-rate decision: same winner twice */
#define FDI_READMIT_S 10u      /* healthy seconds before a sensor is readmitted */
/* Noise refinement (docs/fdi.md section 1, "The noise in force"): the
 * residual's variance over the calibration's, from the within-block
 * variance of z in blocks without any alarm; a running mean of the first
 * FDI_EST_N clean blocks, then an exponential mean over FDI_EST_N blocks.
 * The thresholds follow it only from FDI_EST_MIN clean blocks on (before,
 * the calibration's noise alone: outputs unchanged bit for bit), its
 * square root bounded to [FDI_EST_F_MIN, FDI_EST_F_MAX] (Q16). */
#define FDI_EST_N 256u         /* 2^16 samples: se of the noise figure 0.2 % */
#define FDI_EST_MIN 64u        /* 16384 samples before the first move */
#define FDI_EST_F_MIN_Q16 57344u /* the noise in force >= 7/8 of the calibration's */
#define FDI_EST_F_MAX_Q16 81920u /* and <= 5/4 of it */

/* What the status reports read (per quad). */
typedef struct {
    uint8_t state;    /* FDI_ST_* */
    uint8_t sensor;   /* isolated sensor 0..3 (x, y, z, 0) or FDI_NONE */
    uint8_t kind;     /* FDI_KIND_* of the isolated (or suspected) sensor */
    uint8_t parity;   /* 1: parity alarm (threshold or CUSUM) this sample */
    q31_t r;          /* parity residual with all four sensors, lever compensated,
                         Q11.20 m/s^2 (accel) or Q10.21 rad/s (gyro) */
    int32_t z_q16;    /* r / sigma_r in force (the calibration's times the refinement), Q16,
                         clipped to +-16 */
    uint32_t alarms;  /* parity alarms (rising edges) since the calibration load */
} fdi_quad_status_t;

typedef struct {
    fdi_quad_status_t q[2]; /* [FDI_ACCEL], [FDI_GYRO] */
    uint32_t flags;         /* the flag bits fdi_step returned last */
    uint32_t late;          /* late or missing samples (t_us jumps) since load */
} fdi_status_t;

/* The reconfiguration around sensor k of a quad (load time). */
typedef struct {
    quad_coef_t coef;       /* rows x,y,z without sensor k; row r = the full residual */
    int64_t cov_q40[3][3];  /* covariance of the block mean of that triad, Q40 */
    int32_t gk_q16[3];      /* leave-k-out triad = x + g_k r, Q16 */
    int32_t gfloor_q20;     /* the gravity test's floor for that triad, Q20 m/s^2 (fdi_floors) */
    bool ok;                /* k can be reconfigured around */
} fdi_alt_t;

/* One quad's thresholds and bounds (load time). */
typedef struct {
    int64_t bsum_q4[4];       /* 16 * 2^B * bias, counts */
    int64_t tol_lo_q4[4];     /* Earth-rate test quiet bound, same units */
    int64_t tol_still_q4[4];  /* still-board bound (0.02 rad/s), same units */
    int32_t d2_thr[4];        /* 3 sigma of the second difference, counts */
    uint16_t stuck_n[4];      /* mini-blocks without any change that mean "stuck" */
    int32_t thr_q;            /* k' sigma_r, Q(F) (k' >= k with a floor, docs/fdi.md) */
    int32_t cus_k_q16;        /* CUSUM reference, sigma_r units Q16 (0.4 + the floor) */
    int32_t runc_q16;         /* gyro with nominal axes: residual allowance per rad/s of
                                 |w|_1, Q16 (0: none); fdi_quad_step soft-thresholds r by it */
    int32_t rclip;            /* r clipped to 17 sigma_r before scaling, Q(F) */
    uint32_t isig_sh;         /* z_q16 = (rc << isig_sh) * isig_m >> 32 */
    int32_t isig_m;
    int32_t fs;               /* full scale, counts */
    /* Bias wander allowance from the calibration's noise model ("allan";
     * docs/fdi.md section 1): n = min(blocks since the load, wan_n_max),
     * W = min(sqrt(wan_a_q32 + wan_c_q32 n), wan_max_q16), Q16 sigma_r (3
     * standard deviations of the residual's bias wander); the CUSUM
     * reference and the threshold grow by W and W sig_q. a + c n < 2^42. */
    uint64_t wan_a_q32;
    uint64_t wan_c_q32;
    uint32_t wan_n_max;
    int32_t wan_max_q16;
    int32_t sig_q;            /* sigma_r, Q(F) */
    bool wander;              /* the allowance is on (the quad has "allan") */
    bool refine;              /* the noise refinement is on (a diagonal, no rate allowance) */
    uint8_t present;          /* sensors j present */
    bool has_resid;           /* diagonal present: parity and reconfiguration */
    bool enabled;
    bool raw_sums;            /* keep sum_raw (gyro: Earth-rate test) */
} fdi_quad_par_t;

/* One quad's configuration: built when a calibration is admitted
 * (fdi_build_quad, sins/fdi_cal.h), read-only per sample. */
typedef struct {
    fdi_quad_par_t p;
    fdi_alt_t alt[4];
} fdi_quad_cfg_t;

/* One quad's per-sample state (zero, with iso = cand = hit = FDI_NONE, after a load). */
typedef struct {
    int32_t prev1[4];
    int32_t prev2[4];         /* count two samples back, kept for the sensor tested next */
    uint32_t chg[4];          /* OR of (count ^ previous count) over the mini-block */
    uint16_t eq_n[4];         /* mini-blocks in a row without change */
    uint16_t err_n[4];
    uint16_t out_n[4];
    bool noisy[4];
    bool err_any;             /* a read failed last sample */
    uint8_t hit;              /* cached per-sensor verdict: first failing sensor or FDI_NONE */
    uint8_t hit_kind;
    bool hit_iso;             /* the isolated sensor fails its own checks */
    bool hit_many;            /* more than one (non-isolated) sensor fails */
    int32_t cus_p;
    int32_t cus_n;
    int32_t cus_k_q16;        /* CUSUM reference in force: FDI_CUSUM_K_Q16 + W (Q16) */
    int32_t thr_q;            /* threshold in force: (thr_q + W sigma_r) f, Q(F) */
    int32_t isig_m;           /* z scaling in force: p.isig_m / f */
    uint32_t f_q16;           /* the refinement's noise factor f in force, Q16 (1: the calibration's) */
    uint32_t est_v_q16;       /* the residual's variance over the calibration's, Q16 (the estimate) */
    uint16_t est_n;           /* clean blocks in the estimate (up to FDI_EST_N) */
    int32_t zs;               /* sum of z over the block, Q16 (|.| < 2^29) */
    uint64_t zz;              /* sum of z^2 over the block, Q32 (< 2^49) */
    bool dirty;               /* the block had an alarm or a detected state: not learnt from */
    uint32_t quiet_n;
    bool parity;
    int64_t sum_x[3];
    int64_t sum_r;
    int64_t sum_raw[4];
    int64_t tb_q4[4];         /* thermal bias change since the calibration, 16 * 2^B counts
                                 (the pipeline's thermal update; 0 without a thermal model):
                                 the raw-count tests compare sum_raw with bsum_q4 + tb_q4 */
    int32_t last_x[3];        /* previous block mean, Q(F) */
    bool last_ok;
    bool still;               /* the last block was quasi-static */
    uint8_t cand;
    uint8_t cand_n;
    uint8_t iso;
    uint8_t kind;
    uint32_t readmit_n;
} fdi_quad_state_t;

/* Both quads' configuration (load time). enabled false: FDI off (no
 * calibration in force), fdi_step passes data through. */
typedef struct {
    fdi_quad_cfg_t q[2];
    int32_t g_q20;            /* local gravity, Q20 m/s^2 */
    uint32_t period_us;
    uint32_t readmit_samples;
    bool enabled;
} fdi_cfg_t;

/* Both quads' state (per sample). */
typedef struct {
    fdi_quad_state_t q[2];
    uint32_t blk_n;
    uint32_t blocks;          /* blocks since the load (saturating) */
    uint64_t t_prev;
    bool t_ok;
    fdi_status_t st;
} fdi_state_t;

/* FDI off: cfg disabled (fdi_step passes data through), state reset. */
void fdi_off(fdi_cfg_t *cfg, fdi_state_t *st);

/* Reset the per-sample state for cfg (after a load): no sensor isolated,
 * counters and sums zero. O(1). */
void fdi_state_reset(fdi_state_t *st);

/*
 * The coefficient set to run quad q (FDI_ACCEL / FDI_GYRO) with: normal
 * when no sensor is isolated, else the set without the isolated sensor.
 * O(1). (iso is FDI_NONE whenever FDI or the quad is disabled.)
 */
static inline const quad_coef_t *fdi_coef(const fdi_cfg_t *c, const fdi_state_t *s, uint32_t q,
                                          const quad_coef_t *normal)
{
    const uint8_t iso = s->q[q & 1u].iso;
    return (iso == FDI_NONE) ? normal : &c->q[q & 1u].alt[iso & 3u].coef;
}

/*
 * One sample, after both quads ran with fdi_coef's sets and the lever arm
 * was removed from qa (lever.h). raw_a, raw_g: the raw counts; read_err:
 * bit j accel sensor j, bit 4+j gyro sensor j failed to read; qa, qg: the
 * quads' outputs. Returns the flag bits (0, 1, 4-13, 19-27) to OR into the
 * output flags. Integer only, bounded time.
 */
uint32_t fdi_step(const fdi_cfg_t *c, fdi_state_t *s, uint64_t t_us, const int32_t raw_a[QUAD_N],
                  const int32_t raw_g[QUAD_N], uint32_t read_err, const quad_out_t *qa,
                  const quad_out_t *qg);

#endif /* SINS_FDI_H */
