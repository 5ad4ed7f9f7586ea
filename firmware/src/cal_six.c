/*
 * cal_six.c - the six-position calibration (see cal_six.h for the formulas).
 * Runs once per calibration on the board and in sins-calib; uses double, no
 * heap, no recursion, fixed loop bounds. Deterministic: only +, -, *, / and
 * sqrt (all correctly rounded in IEEE double) with -ffp-contract=off, so the
 * host and the Cortex-M4 give bit-identical results.
 */
#include "sins/cal_six.h"

#include <math.h>
#include <string.h>

/* Pose index of +axis j and -axis j. */
#define CAL_SIX_UP(j) ((size_t)(j) * 2u)
#define CAL_SIX_DOWN(j) ((size_t)(j) * 2u + 1u)

/* Smallest acceptable cosine between a fitted axis and its nominal one
 * (60 degrees): a sensor wired backwards or the poses out of order. */
#define CAL_SIX_AXIS_COS_MIN 0.5

static bool cal_six_finite(const double *v, size_t n)
{
    for (size_t i = 0u; i < n; i++) {
        if (!isfinite(v[i])) {
            return false;
        }
    }
    return true;
}

/* w_j = (m(+j) - m(-j)) / 2g for sensor k of the accel means; returns |w|. */
static double cal_six_axis(const cal_pose_t poses[CAL_SIX_POSES], uint32_t k, double two_g,
                           double w[3])
{
    double n2 = 0.0;
    for (uint32_t j = 0u; j < 3u; j++) {
        w[j] = (poses[CAL_SIX_UP(j)].mean_a[k] - poses[CAL_SIX_DOWN(j)].mean_a[k]) / two_g;
        n2 += w[j] * w[j];
    }
    return sqrt(n2);
}

/* Pooled one-sample noise of sensor k (accel or gyro) over the six poses. */
static double cal_six_noise(const cal_pose_t poses[CAL_SIX_POSES], uint32_t k, bool gyro)
{
    double sum = 0.0;
    double n = 0.0;
    for (uint32_t p = 0u; p < CAL_SIX_POSES; p++) {
        const double v = gyro ? poses[p].var_g[k] : poses[p].var_a[k];
        sum += v * (double)poses[p].n;
        n += (double)poses[p].n;
    }
    return sqrt(sum / n);
}

/* K0 = Kp K^-1; returns false when K is singular. */
static bool cal_six_k0(cal_quad_t *q)
{
    const cal_quad_t *cq = q;
    double inv[3][3] = {{0.0}};
    if (cal_inv3(cq->K, inv) == 0.0) {
        return false;
    }
    for (uint32_t j = 0u; j < 3u; j++) {
        q->K0[j] = q->Kp[0] * inv[0][j] + q->Kp[1] * inv[1][j] + q->Kp[2] * inv[2][j];
    }
    return true;
}

/* Noise of every sensor from the poses; a missing sensor gets 1 count so the
 * figure stays valid (it is never used for a missing sensor). */
static void cal_six_fill_noise(cal_quad_t *q, const cal_pose_t poses[CAL_SIX_POSES],
                               const cal_nominal_t *nom, bool gyro)
{
    for (uint32_t k = 0u; k < 4u; k++) {
        double s = 1.0;
        if ((nom->present & (1u << k)) != 0u) {
            s = cal_six_noise(poses, k, gyro);
            if (!(s > 0.0)) {
                s = 1.0 / sqrt(12.0); /* noise-free input: the quantisation floor */
            }
        }
        q->noise[k] = s;
    }
    q->has_noise = true;
}

static int32_t cal_six_accel(const cal_pose_t poses[CAL_SIX_POSES], double g_mps2,
                             const cal_nominal_t *nom, cal_quad_t *q)
{
    const double two_g = 2.0 * g_mps2;
    double w[3] = {0.0};
    for (uint32_t i = 0u; i < 3u; i++) {
        const double s = cal_six_axis(poses, i, two_g, w);
        if (!(s > 0.0)) {
            return -SINS_ECAL_SCALE;
        }
        for (uint32_t j = 0u; j < 3u; j++) {
            q->K[i][j] = w[j] / s;
        }
        if (!(q->K[i][i] >= CAL_SIX_AXIS_COS_MIN)) {
            return -SINS_ECAL_AXIS;
        }
        q->scale[i] = s;
        q->bias[i] = 0.5 * (poses[CAL_SIX_UP(i)].mean_a[i] + poses[CAL_SIX_DOWN(i)].mean_a[i]);
    }
    if ((nom->present & (1u << 3u)) != 0u) {
        const double s0 = cal_six_axis(poses, 3u, two_g, w);
        if (!(s0 > 0.0)) {
            return -SINS_ECAL_SCALE;
        }
        double dot = 0.0;
        for (uint32_t j = 0u; j < 3u; j++) {
            q->Kp[j] = w[j] / s0;
            dot += q->Kp[j];
        }
        if (!(dot / sqrt(3.0) >= CAL_SIX_AXIS_COS_MIN)) {
            return -SINS_ECAL_AXIS;
        }
        double b0 = 0.0;
        for (uint32_t p = 0u; p < CAL_SIX_POSES; p++) {
            b0 += poses[p].mean_a[3];
        }
        q->scale[3] = s0;
        q->bias[3] = b0 / (double)CAL_SIX_POSES;
    }
    if (!cal_six_k0(q)) {
        return -SINS_ECAL_SINGULAR;
    }
    cal_six_fill_noise(q, poses, nom, false);
    return cal_quad_check(q, nom, NULL);
}

static int32_t cal_six_gyro(const cal_pose_t poses[CAL_SIX_POSES], const cal_nominal_t *nom,
                            const sins_cal_t *prev, cal_quad_t *q)
{
    if (prev != NULL && prev->has_gyro) {
        *q = prev->gyro;
    }
    for (uint32_t k = 0u; k < 4u; k++) {
        double b = 0.0;
        if ((nom->present & (1u << k)) != 0u) {
            for (uint32_t p = 0u; p < CAL_SIX_POSES; p++) {
                b += poses[p].mean_g[k];
            }
            b /= (double)CAL_SIX_POSES;
        }
        q->bias[k] = b;
    }
    cal_six_fill_noise(q, poses, nom, true);
    return cal_quad_check(q, nom, NULL);
}

/* |K^-1 D^-1 (m - b)| - g for one pose's accel mean. */
static double cal_six_norm_err(const cal_quad_t *q, double (*inv)[3], const double m[4],
                               double g_mps2)
{
    double d[3];
    for (uint32_t j = 0u; j < 3u; j++) {
        d[j] = (m[j] - q->bias[j]) / q->scale[j];
    }
    double n2 = 0.0;
    for (uint32_t i = 0u; i < 3u; i++) {
        const double a = inv[i][0] * d[0] + inv[i][1] * d[1] + inv[i][2] * d[2];
        n2 += a * a;
    }
    return sqrt(n2) - g_mps2;
}

/* The parity residual (m/s^2 or rad/s) of one pose's mean m with the
 * calibration q: (m_0 - b_0)/s_0 - K0 D^-1 (m_xyz - b_xyz). */
static double cal_six_parity(const cal_quad_t *q, const double m[4])
{
    double r = (m[3] - q->bias[3]) / q->scale[3];
    for (uint32_t j = 0u; j < 3u; j++) {
        r -= q->K0[j] * ((m[j] - q->bias[j]) / q->scale[j]);
    }
    return r;
}

/* What the calibration leaves unexplained on its own poses (sins-cal/1
 * "resid", the FDI floors): the RMS over the six poses of the mean parity
 * residual (0 without the diagonal) and, for the accel, of |a| - g (the
 * eq. 9 errors of rep); norm 0 for the gyro. In-sample: every pose took
 * part in the fit. */
static void cal_six_resid(cal_quad_t *q, const cal_pose_t poses[CAL_SIX_POSES],
                          const cal_nominal_t *nom, bool gyro, const double *norm_err)
{
    double sp = 0.0;
    double sn = 0.0;
    const bool diag = (nom->present & (1u << 3u)) != 0u;
    for (uint32_t p = 0u; p < CAL_SIX_POSES; p++) {
        if (diag) {
            const double r = cal_six_parity(q, gyro ? poses[p].mean_g : poses[p].mean_a);
            sp += r * r;
        }
        if (norm_err != NULL) {
            sn += norm_err[p] * norm_err[p];
        }
    }
    q->resid.parity = sqrt(sp / (double)CAL_SIX_POSES);
    q->resid.norm = sqrt(sn / (double)CAL_SIX_POSES);
    q->has_resid = true;
}

int32_t cal_six_compute_into(const cal_pose_t poses[CAL_SIX_POSES], double g_mps2, double tol_mps2,
                             const cal_nominal_t *nom_a, const cal_nominal_t *nom_g,
                             const sins_cal_t *prev, sins_cal_t *c, cal_six_report_t *rep)
{
    if (poses == NULL || nom_a == NULL || c == NULL || c == prev || rep == NULL || !(tol_mps2 > 0.0) ||
        (nom_a->present & 7u) != 7u || !(nom_a->scale_nom > 0.0) ||
        (nom_g != NULL && !(nom_g->scale_nom > 0.0))) {
        return -SINS_EINVAL;
    }
    if (!cal_g_ok(g_mps2)) {
        return -SINS_ECAL_G;
    }
    for (uint32_t p = 0u; p < CAL_SIX_POSES; p++) {
        if (poses[p].n == 0u) {
            return -SINS_EINVAL;
        }
        if (!cal_six_finite(poses[p].mean_a, 4u) || !cal_six_finite(poses[p].mean_g, 4u) ||
            !cal_six_finite(poses[p].var_a, 4u) || !cal_six_finite(poses[p].var_g, 4u)) {
            return -SINS_ECAL_NAN;
        }
    }

    if (prev != NULL) {
        (void)memcpy(c, prev, sizeof *c); /* c is not prev (checked) */
    } else {
        (void)memset(c, 0, sizeof *c);
    }
    c->g_mps2 = g_mps2;
    cal_quad_nominal(&c->accel, nom_a);
    if (prev != NULL && prev->has_accel && prev->accel.has_pos) {
        /* memcpy: c is not prev (GCC made the loop a memmove) */
        (void)memcpy(c->accel.pos_m, prev->accel.pos_m, sizeof c->accel.pos_m);
        c->accel.has_pos = true;
    }
    int32_t rc = cal_six_accel(poses, g_mps2, nom_a, &c->accel);
    if (rc < 0) {
        return rc;
    }
    c->has_accel = true;
    if (nom_g != NULL && nom_g->present != 0u) {
        cal_quad_nominal(&c->gyro, nom_g);
        rc = cal_six_gyro(poses, nom_g, prev, &c->gyro);
        if (rc < 0) {
            return rc;
        }
        c->has_gyro = true;
    } else {
        c->has_gyro = false;
    }

    /* Eq. 9 in every pose. */
    const cal_quad_t *ca = &c->accel;
    double inv[3][3] = {{0.0}};
    (void)cal_inv3(ca->K, inv); /* not singular: checked above */
    rep->max_abs_err_mps2 = 0.0;
    rep->worst_pose = 0;
    for (uint32_t p = 0u; p < CAL_SIX_POSES; p++) {
        const double e = cal_six_norm_err(ca, inv, poses[p].mean_a, g_mps2);
        rep->norm_err_mps2[p] = e;
        if (fabs(e) > rep->max_abs_err_mps2) {
            rep->max_abs_err_mps2 = fabs(e);
            rep->worst_pose = (int32_t)p;
        }
    }
    if (!(rep->max_abs_err_mps2 <= tol_mps2)) {
        return -SINS_ECAL_EQ9;
    }
    cal_six_resid(&c->accel, poses, nom_a, false, rep->norm_err_mps2);
    if (c->has_gyro) {
        cal_six_resid(&c->gyro, poses, nom_g, true, NULL);
    }
    return SINS_OK;
}

int32_t cal_six_compute(const cal_pose_t poses[CAL_SIX_POSES], double g_mps2, double tol_mps2,
                        const cal_nominal_t *nom_a, const cal_nominal_t *nom_g,
                        const sins_cal_t *prev, sins_cal_t *out, cal_six_report_t *rep)
{
    if (out == NULL) {
        return -SINS_EINVAL;
    }
    /* On the caller's stack: the hosts' and test images' entry (the board
     * computes in place, cal_six_compute_into). */
    sins_cal_t c;
    const int32_t rc = cal_six_compute_into(poses, g_mps2, tol_mps2, nom_a, nom_g, prev, &c, rep);
    if (rc == SINS_OK) {
        *out = c;
    }
    return rc;
}
