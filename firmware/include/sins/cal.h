/*
 * cal.h - calibration in double precision (the sins-cal/1 content) and its
 * conversion into the fixed-point coefficient set of a quad.
 *
 * Not on the per-sample path: may use double. Deterministic: IEEE double
 * with no fused multiply-add (-ffp-contract=off), so the host and the
 * Cortex-M build derive bit-identical coefficients.
 */
#ifndef SINS_CAL_H
#define SINS_CAL_H

#include "quad.h"
#include "sins_types.h"

/* Nominal description of one quad, from the board or the recording. */
typedef struct {
    double scale_nom;  /* counts per m/s^2 (accel) or per rad/s (gyro), > 0 */
    int32_t fs_counts; /* largest magnitude the sensors output, counts */
    uint8_t present;   /* bit j set: sensor j (x, y, z, 0) exists */
} cal_nominal_t;

#define CAL_POLY_MAX 3u /* thermal polynomials: terms dT, dT^2, dT^3 at most */

/*
 * A quad's thermal model (sins-cal/1 "thermal", docs/formats.md): for sensor
 * i at its site's temperature T, dT = T - t_ref_c (degrees C),
 *   bias_i(T)  = bias_i + sum_k bias_poly[i][k] dT^(k+1)         (counts)
 *   scale_i(T) = scale_i (1 + sum_k scale_poly[i][k] dT^(k+1))
 * with bias_deg[i] / scale_deg[i] terms given (0..CAL_POLY_MAX; the rest 0).
 * K, Kp, K0 and the rest of the quad hold at t_ref_c.
 */
typedef struct {
    double t_ref_c;
    double bias_poly[4][CAL_POLY_MAX];  /* counts / degC^(k+1) */
    double scale_poly[4][CAL_POLY_MAX]; /* 1 / degC^(k+1) */
    double resid[4];  /* RMS of the fit's residual per sensor, counts (0: not known) */
    double t_min_c;   /* the range the model holds over: the compensation clamps */
    double t_max_c;   /* the site temperature to it (default CAL_THERM_T_MIN/MAX_C) */
    uint8_t bias_deg[4];
    uint8_t scale_deg[4];
} cal_thermal_t;

/* The range of a thermal model that does not state one: the ICM-42688's
 * operating range. */
#define CAL_THERM_T_MIN_C (-40.0)
#define CAL_THERM_T_MAX_C 85.0

/*
 * What a calibration could not explain, from its own still poses (sins-cal/1
 * "resid"; docs/fdi.md, the floors of the fault thresholds), SI units (m/s^2
 * or rad/s): the RMS over the poses of the mean parity residual, and (accel
 * only, 0 for the gyro) the RMS of |x| - g.
 */
typedef struct {
    double parity;
    double norm;
} cal_resid_t;

/*
 * A quad's noise characterisation from an Allan deviation (sins-cal/1
 * "allan": the fitted coefficients; its curves stay in the file only), SI
 * units, m/s^2 or rad/s based: white noise N (sigma(tau) = N / sqrt(tau)),
 * bias instability B (the flat floor / 0.664), random walk K
 * (sigma(tau) = K sqrt(tau / 3)).
 */
typedef struct {
    double white[4];
    double bias_instability[4];
    double random_walk[4];
} cal_allan_t;

/* One quad's calibration, as in sins-cal/1 (index order x, y, z, 0). */
typedef struct {
    double K[3][3];     /* rows: unit axis vectors u_x, u_y, u_z */
    double Kp[3];       /* u_0 */
    double K0[3];       /* Kp K^-1 */
    double scale[4];    /* counts per unit, > 0 */
    double bias[4];     /* counts */
    double pos_m[4][3]; /* sensor positions, m (accel only) */
    double noise[4];    /* one-sample noise, counts (1 sigma) */
    cal_thermal_t thermal; /* valid if has_thermal */
    cal_allan_t allan;     /* valid if has_allan */
    cal_resid_t resid;     /* valid if has_resid */
    bool has_pos;
    bool has_noise;
    bool has_thermal;
    bool has_allan;
    bool has_resid;
} cal_quad_t;

typedef struct {
    double g_mps2;
    bool has_accel;
    bool has_gyro;
    bool has_gsens; /* gsens given (sins-cal/1 gyro.gsens); false: none, as before */
    cal_quad_t accel;
    cal_quad_t gyro;
    /* The gyro triad's g-sensitivity (sins-cal/1 gyro.gsens, docs/formats.md;
     * kept here, not in cal_quad_t: the accel triad has none, and RAM is
     * short): gyro i (rows x, y, z, 0) reads
     *   m_i = s_i (u_i . omega + gsens[i] . f) + b_i,
     * f the specific force in the body frame (m/s^2, the corrected accel
     * triad); rad/s per m/s^2, columns body x, y, z. Valid if has_gsens. */
    double gsens[4][3];
} sins_cal_t;

#define SINS_G_DEFAULT 9.80665
#define SINS_PI 3.14159265358979323846

/* The one accepted range of local gravity (g_mps2 of a calibration, of a
 * recording's metadata, of sins-calib's --g): closed, [9.7, 9.9] m/s^2
 * (normal gravity is 9.780 at the equator, 9.832 at the poles, and falls by
 * about 3e-6 m/s^2 per metre of height). Test it with cal_g_ok(). */
#define CAL_G_MIN_MPS2 9.7
#define CAL_G_MAX_MPS2 9.9
#define CAL_SCALE_RATIO_MAX 2.5   /* scale within [nominal/2.5, 2.5 nominal] */
#define CAL_COND_MAX 20.0         /* Frobenius condition number of K, max */
#define CAL_K0_TOL 1e-9           /* |K0 - Kp K^-1| per element, max */
#define CAL_UNIT_TOL 1e-6         /* | |u_i| - 1 |, max */
#define CAL_POS_MAX_M 1.0
#define CAL_T_MIN_C (-60.0)       /* a thermal model's t_ref_c within [-60, 125] C */
#define CAL_T_MAX_C 125.0
#define CAL_GSENS_MAX 0.01        /* |gsens component|, max, rad/s per m/s^2 */

/* Where a calibration was found wanting: the sins-cal/1 field (JSON path
 * triad.field, e.g. "accel" "scale") and the row or sensor index. */
typedef struct {
    const char *triad; /* "accel", "gyro", or NULL for a top-level field */
    const char *field; /* "g_mps2", "K", "Kp", "K0", "scale", "bias", "pos_m", "noise",
                          "thermal", "allan", "resid", "gsens" */
    int32_t index;     /* row of K, sensor x, y, z, 0 as 0..3, or -1 (the whole field) */
} cal_where_t;

/* g within [CAL_G_MIN_MPS2, CAL_G_MAX_MPS2] (and not NaN). */
bool cal_g_ok(double g_mps2);

/* The nominal scale of a quad: accel counts per m/s^2 from LSB per g and g,
 * gyro counts per rad/s from LSB per deg/s. */
double cal_scale_nom_accel(double lsb_per_g, double g_mps2);
double cal_scale_nom_gyro(double lsb_per_dps);

/* The ideal quad: K = I, Kp = K0 = (1,1,1)/sqrt(3), nominal scale, zero bias. */
void cal_quad_nominal(cal_quad_t *q, const cal_nominal_t *nom);

/*
 * Check one quad's calibration against its nominal description (the field
 * checks of the admission, sins/admit.h). Returns 0 or -SINS_ECAL_*; on
 * failure *where (may be NULL) names the field (triad left NULL: the
 * caller's). O(1), no allocation.
 */
int32_t cal_quad_check(const cal_quad_t *q, const cal_nominal_t *nom, cal_where_t *where);

/*
 * Convert a checked calibration into the coefficient set for output fraction
 * bits frac (SINS_ACCEL_FRAC or SINS_GYRO_FRAC). On error (-SINS_ECAL_*,
 * *where as cal_quad_check's; may be NULL), *out is left untouched; out
 * NULL: convert and check only.
 * Callers outside the admission (sins/admit.h) are tests and tools.
 */
int32_t cal_quad_to_coef(const cal_quad_t *q, const cal_nominal_t *nom, uint32_t frac,
                         quad_coef_t *out, cal_where_t *where);

/* The real-valued rows of the correction and the residual (rows x, y, z, r;
 * columns x, y, z, 0): out = o + sum_j c[j] m[j] (docs/fixed-point.md).
 * diag: the diagonal sensor is there (else row r is zero). */
void cal_quad_rows(const cal_quad_t *q, bool diag, double c[QUAD_N][QUAD_N], double o[QUAD_N]);

/* Quantise real rows into a coefficient set for output fraction bits frac:
 * one binary point per set, biased offsets. 0 or -SINS_ECAL_FIXED (then
 * *out is partly written: pass scratch and copy on success). c is not
 * written (not const: ISO C before C2X cannot pass double[][] as const). */
int32_t cal_rows_to_coef(double c[QUAD_N][QUAD_N], const double o[QUAD_N], uint32_t frac,
                         int32_t fs_counts, bool has_resid, quad_coef_t *out);

/* 3x3 inverse by cofactors; returns the determinant (0: singular, inv untouched). */
double cal_inv3(const double (*a)[3], double (*inv)[3]);

#endif /* SINS_CAL_H */
