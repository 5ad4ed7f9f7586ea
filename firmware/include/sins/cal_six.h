/*
 * cal_six.h - the six-position calibration of one board (the method of this
 * project): on a level surface each body axis points up, then down. Pose
 * order: +x, -x, +y, -y, +z, -z (the named axis up; its accelerometer reads
 * +g when up). From the six pose means (raw counts):
 *   axis sensor i:   w_ij = (m_i(+j) - m_i(-j)) / 2g for j = x, y, z
 *                    s_i = |w_i|, u_i = w_i / |w_i|  (so u_ij = delta / g
 *                    / s_i = sin alpha for j != i, u_ii = sqrt(1 - sum u_ij^2),
 *                    and s_i = (m_i(+i) - m_i(-i)) / 2g / u_ii: exact under
 *                    the model, not only to first order)
 *                    b_i = (m_i(+i) + m_i(-i)) / 2
 *   diagonal 0:      w_j = (m_0(+j) - m_0(-j)) / 2g;  s_0 = |w|, u_0 = w / |w|,
 *                    b_0 = mean of m_0 over the six poses
 *   K = rows u_x, u_y, u_z; K' = u_0; K0 = K' K^-1
 *   gyros:           bias = mean over the six still periods (axes, scale
 *                    and K0 of the gyros stay as they were: gravity cannot
 *                    see them)
 * and the check of eq. 9 in every pose: |a| = g within tol_mps2, a being the
 * corrected triad of that pose's mean. What the result leaves unexplained on
 * the six poses goes into resid (has_resid set; sins-cal/1 "resid", the FDI
 * floors, docs/fdi.md): accel parity = RMS over the poses of the pose mean's
 * parity residual (m/s^2), norm = RMS of |a| - g (the eq. 9 errors); gyro
 * parity the same in rad/s (the spread of the gyro biases between poses),
 * norm 0. In-sample figures (every pose is in the fit; none can be held
 * out): a floor, not a bound.
 *
 * Refused: an axis more than 60 degrees from nominal (-SINS_ECAL_AXIS), a
 * pose with n = 0 or a missing axis accelerometer (-SINS_EINVAL), g outside
 * the one gravity range (cal_g_ok, -SINS_ECAL_G). *out is written only on success; *rep whenever
 * the eq. 9 check ran. A sensor absent from nom->present keeps its nominal
 * values (noise 1 count). nom_g NULL or no gyro present: has_gyro = false.
 *
 * Not per sample: uses double (only + - * / sqrt, correctly rounded, so
 * bit-identical on host and Cortex-M with -ffp-contract=off). Cost: O(1),
 * about 1300 double operations (32 sqrt), about 155,000 Cortex-M4
 * instructions, about 1.4 ms at 168 MHz (docs/calibration.md); no
 * allocation, no recursion.
 */
#ifndef SINS_CAL_SIX_H
#define SINS_CAL_SIX_H

#include "cal.h"
#include "sins_types.h"

#define CAL_SIX_POSES 6u

/* The |a| = g check (eq. 9): the one tolerance of the project, on the board
 * (COMPUTE) and in sins-calib: 0.02 m/s^2 (about 2 mg) in every pose. */
#define CAL_EQ9_TOL_MPS2 0.02

typedef struct {
    double mean_a[4]; /* accel x, y, z, 0 mean over the still window, counts */
    double mean_g[4]; /* gyro x, y, z, 0 mean, counts */
    double var_a[4];  /* one-sample variance, counts^2 (gives the noise) */
    double var_g[4];
    uint32_t n;       /* samples averaged */
} cal_pose_t;

typedef struct {
    double norm_err_mps2[CAL_SIX_POSES]; /* |a| - g per pose with the new calibration */
    double max_abs_err_mps2;
    int32_t worst_pose;                  /* index of the largest |err| */
} cal_six_report_t;

/*
 * Compute a calibration from the six poses (order above). prev: the
 * calibration in force (its gyro axes and scale are kept; NULL: nominal).
 * Writes *out (has_accel and has_gyro set, noise from the variances, resid
 * from the poses) and *rep. Returns 0, -SINS_ECAL_* when the result fails
 * cal_quad_check, or -SINS_ECAL_EQ9 when |a| - g exceeds tol_mps2 in some
 * pose.
 */
int32_t cal_six_compute(const cal_pose_t poses[CAL_SIX_POSES], double g_mps2, double tol_mps2,
                        const cal_nominal_t *nom_a, const cal_nominal_t *nom_g,
                        const sins_cal_t *prev, sins_cal_t *out, cal_six_report_t *rep);

/*
 * The same computation into *c, which holds a partial result after a
 * refusal (cal_six_compute copies it to *out on success only). c must not
 * be prev (-SINS_EINVAL). The board's COMPUTE computes into its result
 * buffer with it (calmode_compute): no third sins_cal_t (1488 B) in RAM.
 */
int32_t cal_six_compute_into(const cal_pose_t poses[CAL_SIX_POSES], double g_mps2, double tol_mps2,
                             const cal_nominal_t *nom_a, const cal_nominal_t *nom_g,
                             const sins_cal_t *prev, sins_cal_t *c, cal_six_report_t *rep);

#endif /* SINS_CAL_SIX_H */
