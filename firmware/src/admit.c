/*
 * admit.c - the admission of a calibration and the build of the pipeline
 * configuration (see sins/admit.h). Cold path: uses double.
 */
#include "sins/admit.h"

#include <math.h>
#include <string.h>

#include "sins/fdi_cal.h"
#include "sins/gsens.h"
#include "sins/skew_cal.h"
#include "sins/therm_cal.h"

#include "scratch.h"
#include "dmath.h"

int32_t cal_board_init(cal_board_t *b, uint32_t rate_hz, double accel_lsb_per_g,
                       double gyro_lsb_per_dps, double g_mps2, int32_t accel_fs_counts,
                       int32_t gyro_fs_counts, uint8_t present_a, uint8_t present_g)
{
    memset(b, 0, sizeof *b);
    if ((present_a & 7u) != 7u) {
        return -SINS_ENOENT;
    }
    b->accel.scale_nom = cal_scale_nom_accel(accel_lsb_per_g, g_mps2);
    b->accel.fs_counts = accel_fs_counts;
    b->accel.present = (uint8_t)(present_a & 15u);
    b->gyro.scale_nom = cal_scale_nom_gyro(gyro_lsb_per_dps);
    b->gyro.fs_counts = gyro_fs_counts;
    b->gyro.present = ((present_g & 7u) == 7u) ? (uint8_t)(present_g & 15u) : 0u;
    b->rate_hz = rate_hz;
    return SINS_OK; /* the values are checked where they are used (cal_quad_to_coef, cal_admit) */
}

uint8_t cal_board_avail(const cal_board_t *b)
{
    uint8_t avail = SINS_OUT_ACCEL;
    if ((b->accel.present & (1u << QUAD_D)) != 0u) {
        avail |= SINS_OUT_RA;
    }
    if ((b->gyro.present & 7u) == 7u) {
        avail |= SINS_OUT_GYRO;
        if ((b->gyro.present & (1u << QUAD_D)) != 0u) {
            avail |= SINS_OUT_RG;
        }
    }
    return avail;
}

static int32_t admit_fail(cal_where_t *w, int32_t err, const char *triad, const char *field)
{
    if (w != NULL) {
        w->triad = triad;
        w->field = field;
        w->index = -1;
    }
    return err;
}

/* One quad: the field checks and coefficients (into *coef, or checked only
 * when coef is NULL), then the FDI and lever set-up (a dry run when fq is
 * NULL). q NULL: the nominal quad (the calibration lacks the triad). */
static int32_t admit_quad(uint32_t qi, const cal_quad_t *q, const cal_board_t *b,
                          quad_coef_t *coef, fdi_quad_cfg_t *fq, lever_cfg_t *lev,
                          therm_quad_cfg_t *th, cal_where_t *where)
{
    const bool gyro = qi == FDI_GYRO;
    const cal_nominal_t *nom = gyro ? &b->gyro : &b->accel;
    if (where != NULL) {
        where->triad = gyro ? "gyro" : "accel";
    }
    if (q == NULL) {
        /* cold-path scratch (scratch.h: owner admit_quad) */
        cal_quad_t *const ideal = &sins_scratch.u.load.ideal;
        memset(ideal, 0, sizeof *ideal);
        cal_quad_nominal(ideal, nom);
        q = ideal;
    }
    int32_t rc = cal_quad_to_coef(q, nom, gyro ? SINS_GYRO_FRAC : SINS_ACCEL_FRAC, coef, where);
    if (rc >= 0) {
        rc = therm_build_quad(q, nom, th, where); /* off without a model or a gyro triad */
    }
    if (rc < 0 || (gyro && nom->present == 0u)) {
        return rc; /* no gyro triad: no gyro FDI */
    }
    const bool lever = !gyro && q->has_pos && b->gyro.present != 0u;
    return fdi_build_quad(qi, q, nom, b->rate_hz, lever, fq, lever ? lev : NULL, where);
}

/* The gyro g-sensitivity (sins-cal/1 gyro.gsens), when given: with a gyro
 * triad, every component finite and at most CAL_GSENS_MAX in magnitude;
 * folded with the gyro scales into the per-sample coefficients (gsens.h:
 * k_ij = s_i g_ij in Q11.20 counts per m/s^2, sum_j |k_ij| < 2^31 in Q20,
 * else -SINS_ECAL_FIXED) into *g (NULL: checked only). On a board without
 * gyros, or a diagonal sensor the board lacks, the coefficients are 0. */
#if defined(__GNUC__)
__attribute__((noinline)) /* its frame beside, not under, the quads' deep set-up (stack budget) */
#endif
static int32_t admit_gsens(const sins_cal_t *cal, const cal_board_t *b, gsens_cfg_t *g,
                           cal_where_t *where)
{
    if (!cal->has_gsens) {
        return SINS_OK;
    }
    if (!cal->has_gyro) {
        return admit_fail(where, -SINS_ECAL_GSENS, "gyro", "gsens");
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        const bool used = (b->gyro.present & (1u << i)) != 0u;
        int64_t k[3];
        int64_t sum = 0;
        int32_t rc = SINS_OK;
        for (uint32_t j = 0u; j < 3u; j++) {
            const double v = cal->gsens[i][j];
            if (rc == SINS_OK) {
                rc = !isfinite(v) ? -SINS_ECAL_NAN : fabs(v) > CAL_GSENS_MAX ? -SINS_ECAL_GSENS : SINS_OK;
            }
            /* admitted scales and |v| <= 0.01: |k| far below 2^62 */
            k[j] = used && rc == SINS_OK ? dmath_llround(dmath_ldexp(cal->gyro.scale[i] * v, (int)GSENS_K_FRAC)) : 0;
            sum += k[j] < 0 ? -k[j] : k[j];
        }
        if (rc == SINS_OK && sum > INT32_MAX) {
            rc = -SINS_ECAL_FIXED;
        }
        if (rc < 0) {
            (void)admit_fail(where, rc, "gyro", "gsens");
            if (where != NULL) {
                where->index = (int32_t)i;
            }
            return rc;
        }
        for (uint32_t j = 0u; g != NULL && j < 3u; j++) {
            g->k_q20[i][j] = (q31_t)k[j]; /* |k| < 2^31 */
        }
    }
    return SINS_OK;
}

/* The admission and the build in one walk: cfg NULL is the admission. */
static int32_t admit_run(const sins_cal_t *cal, const cal_board_t *b, pipe_cfg_t *cfg,
                         cal_where_t *where)
{
    if (!cal_g_ok(cal->g_mps2)) {
        return admit_fail(where, -SINS_ECAL_G, NULL, "g_mps2");
    }
    if (b->rate_hz < 1u || b->rate_hz > FDI_RATE_MAX_HZ) {
        return admit_fail(where, -SINS_EINVAL, NULL, NULL);
    }
    int32_t rc = admit_quad(FDI_ACCEL, cal->has_accel ? &cal->accel : NULL, b,
                            cfg != NULL ? &cfg->accel : NULL, cfg != NULL ? &cfg->fdi.q[FDI_ACCEL] : NULL,
                            cfg != NULL ? &cfg->lever : NULL, cfg != NULL ? &cfg->therm.q[0] : NULL,
                            where);
    if (rc >= 0) {
        rc = admit_quad(FDI_GYRO, cal->has_gyro ? &cal->gyro : NULL, b,
                        cfg != NULL ? &cfg->gyro : NULL, cfg != NULL ? &cfg->fdi.q[FDI_GYRO] : NULL,
                        NULL, cfg != NULL ? &cfg->therm.q[1] : NULL, where);
    }
    if (rc >= 0) {
        rc = admit_gsens(cal, b, cfg != NULL ? &cfg->gsens : NULL, where);
    }
    if (rc < 0 || cfg == NULL) {
        return rc;
    }
    cfg->therm.on = cfg->therm.q[0].on || cfg->therm.q[1].on;
    cfg->gsens.on = cal->has_gsens && b->gyro.present != 0u;
    cfg->gsens.fs_counts = b->gyro.fs_counts;
    cfg->opt = cfg->therm.on || cfg->gsens.on;
    cfg->lever.on = cal->has_accel && cal->accel.has_pos && b->gyro.present != 0u;
    cfg->fdi.g_q20 = (int32_t)dmath_llround(dmath_ldexp(cal->g_mps2, 20));
    cfg->fdi.period_us = 1000000u / b->rate_hz;
    cfg->fdi.readmit_samples = FDI_READMIT_S * b->rate_hz;
    cfg->fdi.enabled = true;
    skew_build(&cfg->accel, &cfg->gyro, cal->has_accel ? &cal->accel : NULL,
               (cal->has_gyro && b->gyro.present != 0u) ? &cal->gyro : NULL, b->rate_hz, &cfg->skew);
    return SINS_OK;
}

int32_t cal_admit(const sins_cal_t *cal, const cal_board_t *b, cal_where_t *where)
{
    if (where != NULL) {
        where->triad = NULL;
        where->field = NULL;
        where->index = -1;
    }
    return admit_run(cal, b, NULL, where);
}

int32_t pipe_build(const sins_cal_t *cal, const cal_board_t *b, pipe_cfg_t *cfg, pipe_state_t *st)
{
    memset(cfg, 0, sizeof *cfg);
    memset(st, 0, sizeof *st);
    fdi_off(&cfg->fdi, &st->fdi);
    cfg->avail = cal_board_avail(b);
    int32_t rc;
    if (cal == NULL) {
        /* nominal: ideal coefficients for both quads, FDI and lever off
         * (cold-path scratch, scratch.h: owner pipe_build) */
        cal_quad_t *const ideal = &sins_scratch.u.load.ideal;
        memset(ideal, 0, sizeof *ideal);
        cal_quad_nominal(ideal, &b->accel);
        rc = cal_quad_to_coef(ideal, &b->accel, SINS_ACCEL_FRAC, &cfg->accel, NULL);
        if (rc >= 0) {
            memset(ideal, 0, sizeof *ideal);
            cal_quad_nominal(ideal, &b->gyro);
            rc = cal_quad_to_coef(ideal, &b->gyro, SINS_GYRO_FRAC, &cfg->gyro, NULL);
        }
    } else {
        rc = admit_run(cal, b, cfg, NULL);
    }
    fdi_state_reset(&st->fdi);
    return rc;
}
