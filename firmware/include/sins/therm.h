/*
 * therm.h - thermal compensation of the two sensor quads, on the per-sample
 * path before the quads (pipeline.h). Design, formats and error bounds:
 * docs/fixed-point.md ("Thermal compensation"), the model: docs/formats.md.
 *
 * The model (sins-cal/1 "thermal", cal_thermal_t): sensor j of a quad at
 * its site's temperature T, dT = T - t_ref_c,
 *   bias_j(T)  = bias_j + P_bj(dT),   scale_j(T) = scale_j (1 + P_sj(dT)).
 * Compensated count m'_j = (m_j - bias_j(T)) scale_j / scale_j(T) + bias_j
 *                        = g_j m_j + h_j,
 *   g_j = 1 / (1 + P_sj),   h_j = bias_j (1 - g_j) - g_j P_bj,
 * so the quad's rows out_i = o_i + sum_j c_ij m'_j become
 *   out_i = (o_i + sum_j c_ij h_j) + sum_j (c_ij g_j) m_j:
 * the compensation is a coefficient set of the same shape (quad_coef_t),
 * folded from the set in force. Temperatures change slowly, so g and h are
 * recomputed from the site temperatures once every THERM_PERIOD samples
 * (therm_update) and the set is refolded then, or when the FDI switches to
 * another set (a reconfiguration): per sample the compensation costs a
 * counter and two pointer compares; the quads run as before.
 *
 * Formats (all integer): the site temperature T in centi-degrees C, clamped
 * to the model's range [t_min_c, t_max_c]; u = dT / 256 C in Q30
 * (|u| < 185/256: every range and t_ref_c lie in [-60, 125] C); the
 * polynomials in u, P(u) = a1 u + a2 u^2 + a3 u^3, with each polynomial's
 * coefficients in its own Q(m) (int32, the largest in [2^29, 2^30)), by
 * Horner in int64 (|acc| < 3 * 2^30, products < 2^62); P_b in Q16 counts
 * (|P_b| < 2^21 counts), h in Q16 (|h| < 2^22 counts; both int64, the
 * products split in two below 2^55); P_s in Q30 with |P_s| <= 1/16, g in
 * Q30 by one rounded 64/32 division, g in [16/17, 16/15]; folded
 * coefficients c g (|c| <= 2^30: < 2^31, int32), offsets o + sum c h
 * rounded once (|sum c h| < 2^54, |o| < 2^57: within the quad's offset
 * bound). Error of the compensation itself: 2^-17 counts of h per sensor,
 * 2^-31 relative of g (docs/fixed-point.md). The
 * admission (therm_build, therm_cal.h) proves these bounds over the range
 * from the coefficients before a model is used; nothing saturates at run
 * time.
 *
 * A site without a temperature (the HAL has none, hal_temp_read < 0) is
 * compensated at t_ref_c, and a temperature outside the model's range is
 * clamped to it; either raises SINS_F_THERM_DEGRADED (bit 30) until the
 * next update (docs/flags.md).
 */
#ifndef SINS_THERM_H
#define SINS_THERM_H

#include "fdi.h"
#include "flags.h"
#include "quad.h"
#include "sins_types.h"

#define THERM_PERIOD 256u   /* samples between updates (1 kHz: 0.256 s) */
#define THERM_SITES 4u      /* site j of sensor j of each quad (x, y, z, 0) */
#define THERM_DEG_MAX 3u    /* terms u, u^2, u^3 */
/* u_q30 = (T_cdeg * THERM_U_MUL - tref_q38) >> 16, THERM_U_MUL = 2^46 / 25600
 * rounded (relative error 1.6e-10), tref_q38 = t_ref_c * 2^38 */
#define THERM_U_MUL INT64_C(2748779069)
#define THERM_U_SHIFT 16u

/* One polynomial P(u) = sum_k a[k] u^(k+1), a[k] in Q(m). */
typedef struct {
    int32_t a[THERM_DEG_MAX];
    uint8_t m; /* fraction bits, 0..62 */
} therm_poly_t;

/* One quad's compensation (load time). */
typedef struct {
    therm_poly_t pb[QUAD_N]; /* bias change, counts */
    therm_poly_t ps[QUAD_N]; /* relative scale change */
    int64_t bias_q16[QUAD_N]; /* bias_j, counts Q16 (|.| < 2^40) */
    int64_t tref_q38;        /* t_ref_c * 2^38 */
    int32_t tmin_cdeg;       /* the model's range, centi-degrees C */
    int32_t tmax_cdeg;
    uint8_t present;         /* sensors j (and their sites) compensated */
    bool on;                 /* the quad has a thermal model */
} therm_quad_cfg_t;

typedef struct {
    therm_quad_cfg_t q[2]; /* [FDI_ACCEL], [FDI_GYRO] order: accel, gyro */
    bool on;               /* either quad compensated: the pipeline runs the step */
} therm_cfg_t;

/* Per-sample state (zero after a load: the first sample updates). */
typedef struct {
    quad_coef_t cur[2];         /* the folded sets the quads run with */
    const quad_coef_t *src[2];  /* the sets they were folded from (NULL: refold) */
    int32_t g_q30[2][QUAD_N];   /* 1 / (1 + P_s), Q30 */
    int64_t h_q16[2][QUAD_N];   /* bias_j (1 - g) - g P_b, counts Q16 (|.| < 2^38) */
    int64_t pb_q16[2][QUAD_N];  /* P_b: the bias change at T, counts Q16 (|.| < 2^37) */
    int32_t t_cdeg[THERM_SITES]; /* the temperatures used (after clamping), 0.01 C */
    uint32_t left;              /* samples until the next update */
    uint32_t flags;             /* SINS_F_THERM_DEGRADED or 0, until the next update */
} therm_state_t;

/*
 * The update (every THERM_PERIOD samples, when therm_due): g, h and P_b
 * of every compensated sensor from the site temperatures temp_cdeg[s] (bit
 * s of temp_ok: site s has a reading), the flags, both sets marked for a
 * refold, the period restarted; tb_a_q4, tb_g_q4 (the FDI states' tb_q4)
 * get each sensor's bias change P_b in the FDI's raw-sum units,
 * 16 * 2^FDI_BLOCK_LOG2 counts per count (0 where not compensated). Integer only, O(1) (8 sensors: two Horner evaluations and one
 * 64/32 division each).
 */
void therm_update(const therm_cfg_t *c, therm_state_t *s, const int32_t temp_cdeg[THERM_SITES],
                  uint32_t temp_ok, int64_t tb_a_q4[QUAD_N], int64_t tb_g_q4[QUAD_N]);

/* P(u) of p in Q(m) at u (Q30, |u| < 1) by Horner, rounded to Q(f)
 * (f 16 or 30): what the update evaluates (the admission bounds |P| with it).
 * Integer only, O(1). */
int64_t therm_eval(const therm_poly_t *p, int32_t u_q30, uint32_t f);

/* Fold quad q's set src with the current g and h into s->cur[q]; src is
 * remembered. Integer only, O(1) (32 multiplications). */
void therm_fold(const therm_cfg_t *c, therm_state_t *s, uint32_t q, const quad_coef_t *src);

/* Whether this sample updates: the caller reads the site temperatures and
 * calls therm_update before therm_step. */
static inline bool therm_due(const therm_cfg_t *c, const therm_state_t *s)
{
    return c->on && s->left == 0u;
}

/*
 * One sample, after the update when it was due (therm_due, therm_update):
 * *ca and *cg (the sets the FDI chose, fdi_coef) replaced by their folded
 * copies for the compensated quads, refolded when the FDI chose another
 * set or the update marked them. Returns the flag bits to OR into the
 * output. Call only when c->on. Integer only; per sample a counter and two
 * pointer compares (the folds: once per period and per reconfiguration).
 */
SINS_ALWAYS_INLINE uint32_t therm_step(const therm_cfg_t *c, therm_state_t *s,
                                       const quad_coef_t **ca, const quad_coef_t **cg)
{
    s->left--;
    if (c->q[0].on) {
        if (*ca != s->src[0]) {
            therm_fold(c, s, 0u, *ca);
        }
        *ca = &s->cur[0];
    }
    if (c->q[1].on) {
        if (*cg != s->src[1]) {
            therm_fold(c, s, 1u, *cg);
        }
        *cg = &s->cur[1];
    }
    return s->flags;
}

#endif /* SINS_THERM_H */
