/*
 * scratch.h (private to firmware/src): the cold-path scratch of the whole
 * firmware in ONE static object (board RAM budget, docs/mcu.md), instead of
 * one static block per function. The admission of a calibration, the
 * calibration-mode computation and the calibration store run at start-up
 * or on a CAN command, never all at once, and never from an interrupt; so
 * their temporaries can share memory.
 *
 * Ownership rule (who may use which member, and when):
 *  - A member belongs to the function named beside it, and only while that
 *    function runs (nothing is kept between calls: each owner initialises
 *    what it reads).
 *  - Members of one struct are live together (an owner and the functions it
 *    calls while it holds its data); members of a union are alternatives:
 *    the owners never run nested into each other.
 *  - Under the admission (`load`), `ideal` lives across a quad's three
 *    steps, which admit_quad runs one after the other (cal_quad_to_coef,
 *    therm_build_quad, fdi_build_quad) and none of which keeps its scratch
 *    past its return: theirs share `load.step`. cal_quad_to_coef is also
 *    called by pipe_build's nominal branch (under the same owner) and, on
 *    the host, by tests and tools outside any other owner.
 *  - Nothing on the per-sample path or in an ISR touches it; the functions
 *    using it are not reentrant (one application thread).
 * A new user adds a member where its lifetime fits this rule.
 * Cost: none per sample. Size: sizeof(sins_scratch_t) (about 1.9 KB: the
 * admission's; the store buffer 1.5 KB).
 */
#ifndef SINS_SCRATCH_H
#define SINS_SCRATCH_H

#include "sins/cal.h"
#include "sins/cal_six.h"
#include "sins/calmode.h"
#include "sins/fdi.h"
#include "sins/lever.h"
#include "sins/quad.h"
#include "sins/store.h"
#include "sins/therm.h"

/* cal_quad_to_coef (cal.c): real rows, offsets, the fixed-point result. */
typedef struct {
    double c[QUAD_N][QUAD_N];
    double o[QUAD_N];
    quad_coef_t t;
} sins_scratch_coef_t;

/* fdi_build_quad and fdi_lever_set (fdi_cal.c). */
typedef struct {
    double tres[QUAD_N]; /* fdi_floors: the floors of the thresholds */
    double parity;
    double ex2;
} sins_scratch_floor_t;

typedef struct {
    sins_scratch_floor_t floor;
    double cn[QUAD_N][QUAD_N]; /* normal rows */
    double on[QUAD_N];
    double sig[QUAD_N];        /* sensor noise, counts */
    double ca[QUAD_N][QUAD_N]; /* rows without sensor k */
    double oa[QUAD_N];
    double mv[QUAD_N][LEVER_TERMS]; /* fdi_lever_set: per-sensor lever terms */
    /* the dry run's sinks (a configuration computed and checked, not kept) */
    fdi_quad_par_t par;
    fdi_alt_t alt;
    int32_t lev[QUAD_N][LEVER_TERMS];
} sins_scratch_fdi_t;

typedef struct {
    union {
        uint8_t store[STORE_PAYLOAD_LEN]; /* store_load, store_write (store.c) */
        struct {
            cal_quad_t ideal; /* admit_quad, pipe_build (admit.c): the nominal quad of an absent triad */
            union {
                sins_scratch_coef_t coef; /* cal_quad_to_coef (cal.c) */
                therm_quad_cfg_t therm;   /* therm_build_quad (therm_cal.c): a check's result */
                sins_scratch_fdi_t fdi;   /* fdi_build_quad, fdi_lever_set (fdi_cal.c) */
            } step;
        } load;
        struct {
            cal_pose_t poses[CAL_SIX_POSES]; /* calmode_compute (calmode_cal.c) */
        } calmode;
        /* calmode_fit_step (calmode_gyro.c), from COMPUTE through the state
         * CALMODE_FITTING (between idle calls: nothing else that uses the
         * scratch runs then; app_idle refuses CONFIG, calmode CAPTURE,
         * COMPUTE and COMMIT, upload needs an idle calibration mode) */
        struct {
            double a[3][3];     /* the triad: counts = a omega + bias */
            double ainvd[3][3]; /* its inverse */
            double kinv[3][3];  /* the accelerometers' K^-1 */
            double m3[2][3][3]; /* the diagonal's normal equations, their inverse */
            double keep[19];    /* the six-position's gyro K, Kp, K0, scale */
            double step;        /* largest relative change of the last solve */
            /* the turns and the solve: single precision (calmode_gyro.c) */
            float af[3][3];     /* a */
            float ainv[3][3];   /* a^-1 */
            float det;          /* det a */
            float nrm[9][9];    /* normal equations of the iteration (lower triangle) */
            float jac[3][9];    /* a turn's Jacobian */
            float res[3];       /* its residual */
            float x[9];         /* the step */
            float t3[3][3][3];  /* a turn's J_r, [u_b]x [v]x and their product */
            float grad[9];
            float r[CALMODE_TURNS_MAX]; /* |residual| of each turn, rad */
            float w[CALMODE_TURNS_MAX]; /* each turn's weight in the iteration */
            float ss;           /* sum of squared residuals of the iteration */
        } gyrofit;
    } u;
} sins_scratch_t;

extern sins_scratch_t sins_scratch;

#endif /* SINS_SCRATCH_H */
