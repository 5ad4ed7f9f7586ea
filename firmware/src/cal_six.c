/*
 * cal_six.c - TEMPORARY minimal implementation of cal_six.h, carried on
 * branch `can` only so that calibration mode can be tested. The integrator
 * replaces this file with the real one (issue 4, sins-calib developer).
 * Follows the formulas of cal_six.h; not per sample (double).
 */
#include "sins/cal_six.h"

#include <math.h>
#include <string.h>

int32_t cal_six_compute(const cal_pose_t poses[CAL_SIX_POSES], double g_mps2, double tol_mps2,
                        const cal_nominal_t *nom_a, const cal_nominal_t *nom_g,
                        const sins_cal_t *prev, sins_cal_t *out, cal_six_report_t *rep)
{
    memset(out, 0, sizeof *out);
    out->g_mps2 = g_mps2;
    cal_quad_t *a = &out->accel;
    cal_quad_nominal(a, nom_a);
    for (size_t i = 0u; i < 3u; i++) {
        const double s = (poses[2u * i].mean_a[i] - poses[2u * i + 1u].mean_a[i]) / (2.0 * g_mps2);
        a->scale[i] = s;
        a->bias[i] = (poses[2u * i].mean_a[i] + poses[2u * i + 1u].mean_a[i]) / 2.0;
        double ss = 0.0;
        for (size_t j = 0u; j < 3u; j++) {
            if (j != i) {
                const double u =
                    (poses[2u * j].mean_a[i] - poses[2u * j + 1u].mean_a[i]) / (2.0 * g_mps2 * s);
                a->K[i][j] = u;
                ss += u * u;
            }
        }
        a->K[i][i] = sqrt(1.0 - ss);
    }
    if ((nom_a->present & 8u) != 0u) {
        double w[3];
        double b0 = 0.0;
        for (size_t j = 0u; j < 3u; j++) {
            w[j] = (poses[2u * j].mean_a[3] - poses[2u * j + 1u].mean_a[3]) / (2.0 * g_mps2);
        }
        for (size_t p = 0u; p < CAL_SIX_POSES; p++) {
            b0 += poses[p].mean_a[3] / (double)CAL_SIX_POSES;
        }
        const double s0 = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        a->scale[3] = s0;
        a->bias[3] = b0;
        for (size_t j = 0u; j < 3u; j++) {
            a->Kp[j] = w[j] / s0;
        }
    }
    double inv[3][3];
    if (cal_inv3((const double(*)[3])a->K, inv) == 0.0) {
        return -SINS_ECAL_SINGULAR;
    }
    for (size_t j = 0u; j < 3u; j++) {
        a->K0[j] = a->Kp[0] * inv[0][j] + a->Kp[1] * inv[1][j] + a->Kp[2] * inv[2][j];
    }
    for (size_t j = 0u; j < 4u; j++) {
        double v = 0.0;
        for (size_t p = 0u; p < CAL_SIX_POSES; p++) {
            v += poses[p].var_a[j] / (double)CAL_SIX_POSES;
        }
        a->noise[j] = v > 0.0 ? sqrt(v) : 1.0;
    }
    a->has_noise = true;
    out->has_accel = true;

    out->has_gyro = (nom_g->present & 7u) == 7u;
    if (out->has_gyro) {
        cal_quad_t *q = &out->gyro;
        if (prev != NULL && prev->has_gyro) {
            *q = prev->gyro;
        } else {
            cal_quad_nominal(q, nom_g);
        }
        for (size_t j = 0u; j < 4u; j++) {
            double b = 0.0;
            double v = 0.0;
            for (size_t p = 0u; p < CAL_SIX_POSES; p++) {
                b += poses[p].mean_g[j] / (double)CAL_SIX_POSES;
                v += poses[p].var_g[j] / (double)CAL_SIX_POSES;
            }
            q->bias[j] = ((nom_g->present >> j) & 1u) != 0u ? b : 0.0;
            q->noise[j] = v > 0.0 ? sqrt(v) : 1.0;
        }
        q->has_noise = true;
        int32_t rc = cal_quad_check(q, nom_g);
        if (rc < 0) {
            return rc;
        }
    }
    int32_t rc = cal_quad_check(a, nom_a);
    if (rc < 0) {
        return rc;
    }
    /* eq. 9 per pose: x = K^-1 D^-1 (m - b) */
    rep->max_abs_err_mps2 = 0.0;
    rep->worst_pose = 0;
    for (size_t p = 0u; p < CAL_SIX_POSES; p++) {
        double d[3];
        for (size_t j = 0u; j < 3u; j++) {
            d[j] = (poses[p].mean_a[j] - a->bias[j]) / a->scale[j];
        }
        double n2 = 0.0;
        for (size_t i = 0u; i < 3u; i++) {
            const double x = inv[i][0] * d[0] + inv[i][1] * d[1] + inv[i][2] * d[2];
            n2 += x * x;
        }
        const double e = sqrt(n2) - g_mps2;
        rep->norm_err_mps2[p] = e;
        if (fabs(e) > rep->max_abs_err_mps2) {
            rep->max_abs_err_mps2 = fabs(e);
            rep->worst_pose = (int32_t)p;
        }
    }
    return rep->max_abs_err_mps2 > tol_mps2 ? -SINS_ECAL_EQ9 : SINS_OK;
}
