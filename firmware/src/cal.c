/*
 * cal.c - calibration checks and conversion into fixed-point coefficients.
 * Runs when a calibration is loaded, never per sample; uses double.
 */
#include "sins/cal.h"
#include "scratch.h"

#include <math.h>
#include <string.h>

#include "dmath.h"

static double cal_norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

double cal_inv3(const double (*a)[3], double (*inv)[3])
{
    const double c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
    const double c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
    const double c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
    const double det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
    if (!(fabs(det) > 1e-12)) {
        return 0.0;
    }
    const double r = 1.0 / det;
    inv[0][0] = c00 * r;
    inv[1][0] = c01 * r;
    inv[2][0] = c02 * r;
    inv[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) * r;
    inv[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * r;
    inv[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * r;
    inv[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) * r;
    inv[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * r;
    inv[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * r;
    return det;
}

void cal_quad_nominal(cal_quad_t *q, const cal_nominal_t *nom)
{
    const double d = 1.0 / sqrt(3.0);
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            q->K[i][j] = (i == j) ? 1.0 : 0.0;
        }
        q->Kp[i] = d;
        q->K0[i] = d;
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        q->scale[i] = nom->scale_nom;
        q->bias[i] = 0.0;
        q->noise[i] = 0.0;
        for (uint32_t j = 0u; j < 3u; j++) {
            q->pos_m[i][j] = 0.0;
        }
    }
    q->has_pos = false;
    q->has_noise = false;
}

bool cal_g_ok(double g_mps2)
{
    return g_mps2 >= CAL_G_MIN_MPS2 && g_mps2 <= CAL_G_MAX_MPS2;
}

double cal_scale_nom_accel(double lsb_per_g, double g_mps2)
{
    return lsb_per_g / g_mps2;
}

double cal_scale_nom_gyro(double lsb_per_dps)
{
    return lsb_per_dps * 180.0 / SINS_PI;
}

static int32_t cal_fail(cal_where_t *w, int32_t err, const char *field, int32_t index)
{
    if (w != NULL) {
        w->field = field;
        w->index = index;
    }
    return err;
}

/* The double-valued fields of a quad, in order: name, offset, entries,
 * entries per reported index (3 for the rows of K and pos_m). */
static const struct {
    const char *name;
    uint16_t off;
    uint8_t n;
    uint8_t per;
} cal_fields[] = {
    {"K", (uint16_t)offsetof(cal_quad_t, K), 9u, 3u},
    {"Kp", (uint16_t)offsetof(cal_quad_t, Kp), 3u, 1u},
    {"K0", (uint16_t)offsetof(cal_quad_t, K0), 3u, 1u},
    {"scale", (uint16_t)offsetof(cal_quad_t, scale), 4u, 1u},
    {"bias", (uint16_t)offsetof(cal_quad_t, bias), 4u, 1u},
    {"pos_m", (uint16_t)offsetof(cal_quad_t, pos_m), 12u, 3u}, /* index 5: when has_pos */
    {"noise", (uint16_t)offsetof(cal_quad_t, noise), 4u, 1u},  /* index 6: when has_noise */
};

/* The thermal and noise models and the residuals, when present: finite,
 * the degrees within CAL_POLY_MAX, t_ref_c within CAL_T_MIN_C..CAL_T_MAX_C,
 * the noise coefficients and the calibration's residuals >= 0. (The
 * model's range and fit residuals, and whether the compensation fits its
 * fixed-point formats over the range, are the admission's thermal build's
 * to say: therm_build_quad, sins/therm_cal.h.) */
static int32_t cal_models_check(const cal_quad_t *q, cal_where_t *where)
{
    if (q->has_thermal) {
        const cal_thermal_t *t = &q->thermal;
        if (!isfinite(t->t_ref_c) || t->t_ref_c < CAL_T_MIN_C || t->t_ref_c > CAL_T_MAX_C) {
            return cal_fail(where, -SINS_ECAL_THERMAL, "thermal", -1);
        }
        for (uint32_t i = 0u; i < 4u; i++) {
            if (t->bias_deg[i] > CAL_POLY_MAX || t->scale_deg[i] > CAL_POLY_MAX) {
                return cal_fail(where, -SINS_ECAL_THERMAL, "thermal", (int32_t)i);
            }
            for (uint32_t k = 0u; k < CAL_POLY_MAX; k++) {
                if (!isfinite(t->bias_poly[i][k]) || !isfinite(t->scale_poly[i][k])) {
                    return cal_fail(where, -SINS_ECAL_NAN, "thermal", (int32_t)i);
                }
            }
        }
    }
    /* NaN fails the comparisons; 1e9 bounds any residual of a valid quad */
    if (q->has_resid &&
        !(q->resid.parity >= 0.0 && q->resid.norm >= 0.0 && q->resid.parity + q->resid.norm < 1e9)) {
        return cal_fail(where, -SINS_ECAL_NOISE, "resid", -1);
    }
    if (q->has_allan) {
        for (uint32_t i = 0u; i < 4u; i++) {
            const double v[3] = {q->allan.white[i], q->allan.bias_instability[i], q->allan.random_walk[i]};
            for (uint32_t k = 0u; k < 3u; k++) {
                if (!isfinite(v[k]) || v[k] < 0.0) {
                    return cal_fail(where, -SINS_ECAL_NOISE, "allan", (int32_t)i);
                }
            }
        }
    }
    return SINS_OK;
}

int32_t cal_quad_check(const cal_quad_t *q, const cal_nominal_t *nom, cal_where_t *where)
{
    for (uint32_t f = 0u; f < sizeof cal_fields / sizeof cal_fields[0]; f++) {
        if ((f == 5u && !q->has_pos) || (f == 6u && !q->has_noise)) {
            continue;
        }
        const double *v = (const double *)(const void *)((const uint8_t *)q + cal_fields[f].off);
        for (uint32_t i = 0u; i < cal_fields[f].n; i++) {
            if (!isfinite(v[i])) {
                return cal_fail(where, -SINS_ECAL_NAN, cal_fields[f].name,
                                (int32_t)(i / cal_fields[f].per));
            }
        }
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        if (fabs(cal_norm3(q->K[i]) - 1.0) > CAL_UNIT_TOL) {
            return cal_fail(where, -SINS_ECAL_AXIS, "K", (int32_t)i);
        }
    }
    if (fabs(cal_norm3(q->Kp) - 1.0) > CAL_UNIT_TOL) {
        return cal_fail(where, -SINS_ECAL_AXIS, "Kp", -1);
    }
    double inv[3][3] = {{0.0}};
    if (cal_inv3(q->K, inv) == 0.0) {
        return cal_fail(where, -SINS_ECAL_SINGULAR, "K", -1);
    }
    double fk = 0.0;
    double fi = 0.0;
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            fk += q->K[i][j] * q->K[i][j];
            fi += inv[i][j] * inv[i][j];
        }
    }
    if (!(sqrt(fk * fi) <= CAL_COND_MAX)) {
        return cal_fail(where, -SINS_ECAL_ILLCOND, "K", -1);
    }
    for (uint32_t j = 0u; j < 3u; j++) {
        const double k0 = q->Kp[0] * inv[0][j] + q->Kp[1] * inv[1][j] + q->Kp[2] * inv[2][j];
        if (!(fabs(k0 - q->K0[j]) <= CAL_K0_TOL)) {
            return cal_fail(where, -SINS_ECAL_K0, "K0", (int32_t)j);
        }
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        const double s = q->scale[i];
        if (!(s > 0.0) || s < nom->scale_nom / CAL_SCALE_RATIO_MAX ||
            s > nom->scale_nom * CAL_SCALE_RATIO_MAX) {
            return cal_fail(where, -SINS_ECAL_SCALE, "scale", (int32_t)i);
        }
        if (!(fabs(q->bias[i]) < (double)nom->fs_counts)) {
            return cal_fail(where, -SINS_ECAL_BIAS, "bias", (int32_t)i);
        }
        if (q->has_pos && !(cal_norm3(q->pos_m[i]) <= CAL_POS_MAX_M)) {
            return cal_fail(where, -SINS_ECAL_POS, "pos_m", (int32_t)i);
        }
        if (q->has_noise && (!(q->noise[i] > 0.0) || !(q->noise[i] < (double)nom->fs_counts))) {
            return cal_fail(where, -SINS_ECAL_NOISE, "noise", (int32_t)i);
        }
    }
    return cal_models_check(q, where);
}

void cal_quad_rows(const cal_quad_t *q, bool diag, double c[QUAD_N][QUAD_N], double o[QUAD_N])
{
    double inv[3][3] = {{0.0}};
    (void)cal_inv3(q->K, inv);
    memset(c, 0, sizeof(double) * QUAD_N * QUAD_N);
    memset(o, 0, sizeof(double) * QUAD_N);
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            c[i][j] = inv[i][j] / q->scale[j];
            o[i] -= c[i][j] * q->bias[j];
        }
    }
    if (diag) {
        for (uint32_t j = 0u; j < 3u; j++) {
            c[QUAD_ROW_R][j] = -q->K0[j] / q->scale[j];
            o[QUAD_ROW_R] -= c[QUAD_ROW_R][j] * q->bias[j];
        }
        c[QUAD_ROW_R][QUAD_D] = 1.0 / q->scale[QUAD_D];
        o[QUAD_ROW_R] -= q->bias[QUAD_D] / q->scale[QUAD_D];
    }
}

int32_t cal_rows_to_coef(double c[QUAD_N][QUAD_N], const double o[QUAD_N], uint32_t frac,
                         int32_t fs_counts, bool has_resid, quad_coef_t *out)
{
    /* One binary point n per quad: the largest |c| lands in [2^29, 2^30). */
    double maxabs = 0.0;
    for (uint32_t i = 0u; i < QUAD_N; i++) {
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            maxabs = dmath_fmax(maxabs, fabs(c[i][j]));
        }
    }
    const int e = dmath_frexp_exp(maxabs);
    const int n = 30 - e;
    const int shift = n - (int)frac;
    if (shift < 1 || shift > 61) {
        return -SINS_ECAL_FIXED;
    }
    for (uint32_t i = 0u; i < QUAD_N; i++) {
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            out->c[i][j] = (q31_t)dmath_llround(dmath_ldexp(c[i][j], n));
        }
        const double ov = dmath_ldexp(o[i], n);
        if (!(fabs(ov) < 2305843009213693952.0)) { /* 2^61 */
            return -SINS_ECAL_FIXED;
        }
        out->o[i] = (q63_t)dmath_llround(ov) + (q63_t)(UINT64_C(1) << 62) +
                    (q63_t)(UINT64_C(1) << (unsigned)(shift - 1));
    }
    out->shift = (uint32_t)shift;
    out->fs_counts = fs_counts;
    out->has_resid = has_resid;
    return SINS_OK;
}

int32_t cal_quad_to_coef(const cal_quad_t *q, const cal_nominal_t *nom, uint32_t frac,
                         quad_coef_t *out, cal_where_t *where)
{
    if (nom->fs_counts < 1 || nom->fs_counts > QUAD_FS_MAX || !(nom->scale_nom > 0.0)) {
        return -SINS_EINVAL;
    }
    int32_t rc = cal_quad_check(q, nom, where);
    if (rc < 0) {
        return rc;
    }

    /* Real-valued rows, then quantised. Cold-path scratch (sins/scratch.h:
     * owner cal_quad_to_coef); not reentrant. */
    sins_scratch_coef_t *const s = &sins_scratch.u.load.step.coef;
    const bool diag = (nom->present & (1u << QUAD_D)) != 0u;
    cal_quad_rows(q, diag, s->c, s->o);
    rc = cal_rows_to_coef(s->c, s->o, frac, nom->fs_counts, diag, &s->t);
    if (rc < 0) {
        return cal_fail(where, rc, "scale", -1); /* coefficients are 1/scale wide */
    }
    if (out != NULL) {
        *out = s->t;
    }
    return SINS_OK;
}
