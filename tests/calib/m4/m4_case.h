/*
 * m4_case.h - one six-position case shared by the Cortex-M4 image
 * (m4_bench.c, under qemu) and the host (m4_case_host.c): the pose means and
 * an FNV-1a hash of every double of the result, so the two can be compared
 * bit for bit.
 */
#ifndef M4_CASE_H
#define M4_CASE_H

#include <stdint.h>
#include <string.h>

#include "sins/cal_six.h"

#define M4_CASE_SA (4096.0 / 9.80665)

static void m4_case_poses(cal_pose_t poses[6])
{
    for (uint32_t p = 0; p < 6u; p++) {
        for (uint32_t i = 0; i < 4u; i++) {
            double f = (i == p / 2u) ? 9.80665 : 0.0;
            if (i == 3u) {
                f = 9.80665 * 0.5773502691896258;
            }
            if ((p % 2u) != 0u) {
                f = -f;
            }
            poses[p].mean_a[i] = M4_CASE_SA * (1.0 + 0.01 * (double)i) *
                                     (f + 0.01 * (double)(p + i)) +
                                 20.0 * (double)i;
            poses[p].mean_g[i] = 3.0 + (double)i + 0.1 * (double)p;
            poses[p].var_a[i] = 9.0 + 0.5 * (double)p;
            poses[p].var_g[i] = 1.0 + 0.25 * (double)i;
        }
        poses[p].n = 10000u + p;
    }
}

static uint32_t m4_case_fnv(uint32_t h, const double *v, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        unsigned char b[sizeof(double)];
        memcpy(b, &v[k], sizeof b);
        for (size_t j = 0; j < sizeof b; j++) {
            h = (h ^ b[j]) * 16777619u;
        }
    }
    return h;
}

static uint32_t m4_case_hash(const sins_cal_t *c, const cal_six_report_t *r)
{
    uint32_t h = 2166136261u;
    const cal_quad_t *q[2] = {&c->accel, &c->gyro};
    for (int k = 0; k < 2; k++) {
        h = m4_case_fnv(h, &q[k]->K[0][0], 9u);
        h = m4_case_fnv(h, q[k]->Kp, 3u);
        h = m4_case_fnv(h, q[k]->K0, 3u);
        h = m4_case_fnv(h, q[k]->scale, 4u);
        h = m4_case_fnv(h, q[k]->bias, 4u);
        h = m4_case_fnv(h, q[k]->noise, 4u);
        h = m4_case_fnv(h, &q[k]->resid.parity, 1u);
        h = m4_case_fnv(h, &q[k]->resid.norm, 1u);
    }
    return m4_case_fnv(h, r->norm_err_mps2, 6u);
}

#endif
