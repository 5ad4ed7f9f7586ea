/*
 * fdi.c - per-sample fault detection, isolation and reconfiguration
 * (per-sample path: integer only, checked by the build). Design and Q formats: sins/fdi.h and docs/fdi.md.
 */
#include "sins/fdi.h"

#include "sins/flags.h"

#include "fx.h"

/* A fault kind fits its 3-bit flag field; the gyro isolation bits follow the
 * accel ones (fdi_flags). */
_Static_assert(FDI_KIND_BIAS <= SINS_F_KIND_MASK, "fault kinds fit 3 bits");
_Static_assert(SINS_F_GYRO_ISO_SHIFT == SINS_F_ACCEL_ISO_SHIFT + QUAD_N &&
                   SINS_F_GYRO_KIND_SHIFT == SINS_F_ACCEL_KIND_SHIFT + 3u,
               "flag fields: accel then gyro");

#define FDI_STILL_DA_Q20 52429 /* block-to-block change of the accel mean, 0.05 m/s^2 */
#define FDI_F_MAX_Q20 268435456 /* |f| of a leave-one-out triad clipped to 256 m/s^2 */

/* |v| for v > INT32_MIN (all callers pass clipped values). */
static inline int32_t fdi_abs32(int32_t v)
{
    return (v < 0) ? -v : v;
}

static inline int64_t fdi_abs64(int64_t v)
{
    return (v < 0) ? -v : v;
}

static inline uint16_t fdi_inc16(uint16_t n)
{
    return (n < UINT16_MAX) ? (uint16_t)(n + 1u) : n;
}

/* floor(sqrt(v)), bit by bit: at most 32 iterations. */
static uint32_t fdi_isqrt(uint64_t v)
{
    uint64_t res = 0u;
    uint64_t bit = UINT64_C(1) << 62;
    while (bit > v) {
        bit >>= 2;
    }
    while (bit != 0u) {
        if (v >= res + bit) {
            v -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)res;
}

void fdi_state_reset(fdi_state_t *s)
{
    const fdi_state_t zero = {0};
    *s = zero;
    for (uint32_t i = 0u; i < 2u; i++) {
        s->q[i].iso = FDI_NONE;
        s->q[i].cand = FDI_NONE;
        s->q[i].hit = FDI_NONE;
        s->st.q[i].state = FDI_ST_OK;
        s->st.q[i].sensor = FDI_NONE;
        s->st.q[i].kind = FDI_KIND_NONE;
    }
}

void fdi_off(fdi_cfg_t *c, fdi_state_t *s)
{
    c->enabled = false;
    c->q[FDI_ACCEL].p.enabled = false;
    c->q[FDI_GYRO].p.enabled = false;
    fdi_state_reset(s);
}

/* Per-sensor verdicts from the counters (on a change of them only): the
 * first failing sensor and its kind, whether the isolated one fails, and
 * whether several do. */
static void fdi_eval(const fdi_quad_cfg_t *c, fdi_quad_state_t *q)
{
    q->hit = FDI_NONE;
    q->hit_kind = FDI_KIND_NONE;
    q->hit_iso = false;
    q->hit_many = false;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        if ((c->p.present & (1u << j)) == 0u) {
            continue;
        }
        uint8_t k = FDI_KIND_NONE;
        const int32_t v = q->prev1[j];
        if (q->err_n[j] >= FDI_MISSING_N) {
            k = FDI_KIND_MISSING;
        } else if (q->eq_n[j] >= c->p.stuck_n[j]) {
            k = (v == 0) ? FDI_KIND_ZERO
                         : ((v >= c->p.fs || v <= -c->p.fs) ? FDI_KIND_RAIL : FDI_KIND_STUCK);
        } else if (q->noisy[j]) {
            k = FDI_KIND_NOISY;
        }
        if (k == FDI_KIND_NONE) {
            continue;
        }
        if (j == q->iso) {
            q->hit_iso = true;
        } else if (q->hit == FDI_NONE) {
            q->hit = (uint8_t)j;
            q->hit_kind = k;
        } else {
            q->hit_many = true;
        }
    }
}

/* fx_clip(v, lim) for 0 <= lim <= INT32_MAX, span = 2 lim (< 2^32): one
 * unsigned compare when |v| <= lim (v + lim mod 2^32 in [0, 2 lim]; a v
 * beyond lim on either side lands above 2 lim), the usual case. Here, not
 * in fx.h: fx_clip written so made GCC lay out fdi_quad_step worse (+17
 * instructions per sample, docs/performance.md). */
static inline int32_t fdi_clip(int32_t v, int32_t lim, uint32_t span)
{
    if ((uint32_t)v + (uint32_t)lim <= span) {
        return v;
    }
    return v > 0 ? lim : -lim;
}

/* One check of the per-sensor tests (every other sample; n counts the
 * checks): the change-OR of every sensor (any int32 count), one second
 * difference of the checked sequence (the sensor n mod 4, clipped to +-fs
 * < 2^24 so d2 < 2^26), the read-error counters when a read failed, the
 * mini-block stuck update every 8 checks. */
static void fdi_sensors(const fdi_quad_cfg_t *c, fdi_quad_state_t *q, const int32_t raw[QUAD_N],
                        uint32_t err4, uint32_t n)
{
    const uint32_t jn = n & 3u;
    const int32_t fs = c->p.fs;
    const uint32_t span = 2u * (uint32_t)fs;
    const int32_t d2 = fdi_clip(raw[jn], fs, span) - 2 * fdi_clip(q->prev1[jn], fs, span) + q->prev2[jn];
    if (fdi_abs32(d2) > c->p.d2_thr[jn]) {
        q->out_n[jn] = fdi_inc16(q->out_n[jn]);
    }
    const uint32_t jk = (n + 2u) & 3u; /* tested two samples from now */
    q->prev2[jk] = fdi_clip(raw[jk], fs, span);
    /* unrolled (the per-sample cost, docs/performance.md) */
    const int32_t v0 = raw[0];
    const int32_t v1 = raw[1];
    const int32_t v2 = raw[2];
    const int32_t v3 = raw[3];
    q->chg[0] |= (uint32_t)(v0 ^ q->prev1[0]);
    q->chg[1] |= (uint32_t)(v1 ^ q->prev1[1]);
    q->chg[2] |= (uint32_t)(v2 ^ q->prev1[2]);
    q->chg[3] |= (uint32_t)(v3 ^ q->prev1[3]);
    q->prev1[0] = v0;
    q->prev1[1] = v1;
    q->prev1[2] = v2;
    q->prev1[3] = v3;
    bool changed = false;
    if ((err4 | (uint32_t)q->err_any) != 0u) {
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            q->err_n[j] = ((err4 & (1u << j)) != 0u) ? fdi_inc16(q->err_n[j]) : 0u;
        }
        q->err_any = err4 != 0u;
        changed = true;
    }
    if ((n & ((1u << FDI_MINI_LOG2) - 1u)) == 0u) {
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            q->eq_n[j] = (q->chg[j] == 0u) ? fdi_inc16(q->eq_n[j]) : 0u;
            q->chg[j] = 0u;
        }
        changed = true;
    }
    if (changed) {
        fdi_eval(c, q);
    }
}

/* A CUSUM sum kept in [0, 2h]: one unsigned compare when it is inside. */
static inline int32_t fdi_cusum_clamp(int32_t v)
{
    if ((uint32_t)v <= 2u * FDI_CUSUM_H_Q16) {
        return v;
    }
    return (v < 0) ? 0 : 2 * FDI_CUSUM_H_Q16;
}

/* Threshold and CUSUM on the residual. r is clipped to 17 sigma_r, shifted
 * left by isig_sh (stays < 2^31) and scaled by the factor in force: z =
 * hi32(rc' * isig_m), Q16 sigma, |z| <= 17 * 2^16 / f_min < 2^21, then
 * clipped to 16 sigma. The CUSUM sums stay in [0, 2h] (< 2^22): int32
 * throughout. The block's sums of z and z^2 for the noise refinement:
 * |sum z| <= 2^8 2^20, sum z^2 <= 2^8 2^40. */
static bool fdi_detect(const fdi_quad_cfg_t *c, fdi_quad_state_t *q, q31_t r, fdi_quad_status_t *st)
{
    const bool over = fdi_abs32(r) > q->thr_q; /* saturated at INT32_MAX: fdi_thresholds */
    const int32_t rclip = c->p.rclip;
    const int32_t rc = fdi_clip(r, rclip, 2u * (uint32_t)rclip);
    int32_t z = (int32_t)fx_asr_b((int64_t)(rc * (int32_t)(1u << c->p.isig_sh)) * q->isig_m, 32u);
    z = fdi_clip(z, FDI_Z_CLIP_Q16, 2u * FDI_Z_CLIP_Q16);
    q->zs += z;
    q->zz += (uint64_t)((int64_t)z * z);
    int32_t p = q->cus_p + z - q->cus_k_q16; /* reference < 2^21 */
    int32_t n = q->cus_n - z - q->cus_k_q16;
    p = fdi_cusum_clamp(p);
    n = fdi_cusum_clamp(n);
    q->cus_p = p;
    q->cus_n = n;
    st->z_q16 = z;
    return over || p > FDI_CUSUM_H_Q16 || n > FDI_CUSUM_H_Q16;
}

/* The residual of a gyro quad with nominal axes, soft-thresholded by the
 * allowance for their uncertainty: |r| reduced by e |w|_1 (not below 0),
 * e = runc_q16 / 2^16, w the quad's own rate (Q21, |w|_1 < 2^33, the
 * product < 2^49). */
static q31_t fdi_allow(q31_t r, const q31_t w[3], int32_t runc_q16)
{
    const int64_t l1 = (int64_t)fdi_abs32(w[0]) + fdi_abs32(w[1]) + fdi_abs32(w[2]);
    const int64_t m = (int64_t)fdi_abs32(r) - ((l1 * runc_q16) >> 16);
    if (m <= 0) {
        return 0;
    }
    return r < 0 ? -(q31_t)m : (q31_t)m;
}

/* Flag bits of quad qi from its state. */
static uint32_t fdi_flags(const fdi_quad_state_t *q, uint32_t qi, bool untrusted, uint8_t kind)
{
    uint32_t fl = 0u;
    if (q->parity && q->iso == FDI_NONE) {
        fl |= (qi == FDI_ACCEL) ? SINS_F_ACCEL_PARITY : SINS_F_GYRO_PARITY;
    }
    if (q->iso != FDI_NONE) {
        fl |= 1u << (((qi == FDI_ACCEL) ? SINS_F_ACCEL_ISO_SHIFT : SINS_F_GYRO_ISO_SHIFT) + (q->iso & 3u));
        fl |= (qi == FDI_ACCEL) ? SINS_F_ACCEL_RECONF : SINS_F_GYRO_RECONF;
    }
    if (untrusted) {
        fl |= (qi == FDI_ACCEL) ? SINS_F_ACCEL_UNTRUSTED : SINS_F_GYRO_UNTRUSTED;
    }
    fl |= ((uint32_t)kind & SINS_F_KIND_MASK)
          << ((qi == FDI_ACCEL) ? SINS_F_ACCEL_KIND_SHIFT : SINS_F_GYRO_KIND_SHIFT);
    return fl;
}

static void fdi_clear_detect(fdi_quad_state_t *q)
{
    q->cus_p = 0;
    q->cus_n = 0;
    q->parity = false;
    q->quiet_n = 0u;
}

/* One quad, one sample: checks, sums, detection, the parity hold; the state
 * machine (fdi_quad_slow) only off the healthy path (a sensor isolated or
 * failing its checks, a parity flag). Measured alternatives (per sample /
 * flash, docs/performance.md): the slow part out of line -4 / +32 B, the
 * quad, errors and index packed into one argument -3 / +48 B, this function
 * inlined at both call sites -7.5 / +370 B; none taken (flash is the limit). */
static inline uint32_t fdi_quad_slow(const fdi_quad_cfg_t *c, fdi_quad_state_t *q, uint32_t qi,
                                     uint32_t readmit, bool trig, fdi_quad_status_t *st);

static uint32_t fdi_quad_step(const fdi_quad_cfg_t *c, fdi_quad_state_t *q, uint32_t qi,
                              uint32_t readmit, const int32_t raw[QUAD_N], uint32_t err4, uint32_t n,
                              const quad_out_t *o, fdi_quad_status_t *st)
{
    /* per-sensor checks every other sample (accel odd, gyro even): m counts
     * this quad's checks */
    if ((n & 1u) != qi) {
        fdi_sensors(c, q, raw, err4, n >> 1);
    }
    q31_t r = o->r;
    uint32_t fl0 = 0u;
    if (c->p.raw_sums) { /* gyro: block sums for the Earth-rate test (< 2^39) */
        q->sum_raw[0] += raw[0];
        q->sum_raw[1] += raw[1];
        q->sum_raw[2] += raw[2];
        q->sum_raw[3] += raw[3];
        if (c->p.runc_q16 != 0) { /* nominal gyro axes: the allowance, and its flag */
            r = fdi_allow(r, o->x, c->p.runc_q16);
            fl0 = SINS_F_GYRO_NOMINAL_AXES;
        }
    } else { /* accel: block means of the triad and residual */
        q->sum_x[0] += o->x[0];
        q->sum_x[1] += o->x[1];
        q->sum_x[2] += o->x[2];
        q->sum_r += o->r;
    }
    const bool trig = c->p.has_resid && fdi_detect(c, q, r, st);
    st->r = o->r; /* the status reports the residual itself (0 without a diagonal) */
    if (trig) {
        if (!q->parity) {
            st->alarms++;
        }
        q->parity = true;
        q->quiet_n = 0u;
    } else if (q->parity) {
        q->quiet_n++;
        if (q->quiet_n >= FDI_CLEAR_N) {
            q->parity = false;
        }
    }
    st->parity = trig ? 1u : 0u;
    if (q->iso == FDI_NONE && q->hit == FDI_NONE && !q->parity) {
        st->state = FDI_ST_OK; /* the healthy fast path */
        return fl0;
    }
    return fl0 | fdi_quad_slow(c, q, qi, readmit, trig, st);
}

/* The state machine of one quad off the healthy path: isolation by a
 * per-sensor verdict, readmission, the status and flag bits. */
static inline uint32_t fdi_quad_slow(const fdi_quad_cfg_t *c, fdi_quad_state_t *q, uint32_t qi,
                                     uint32_t readmit, bool trig, fdi_quad_status_t *st)
{
    q->dirty = true; /* this block teaches the noise refinement nothing */
    const uint8_t hit = q->hit;
    const uint8_t hit_kind = q->hit_kind;
    const bool hit_iso = q->hit_iso;
    const bool hit_many = q->hit_many;
    bool untrusted;
    uint8_t kind;
    if (q->iso == FDI_NONE) {
        if (hit != FDI_NONE && !hit_many && c->alt[hit].ok) {
            q->iso = hit;
            q->kind = hit_kind;
            q->readmit_n = 0u;
            q->cand = FDI_NONE;
            q->cand_n = 0u;
            fdi_eval(c, q); /* the verdicts relative to the new isolated sensor */
        }
    } else {
        /* Readmission: the isolated sensor passes its own checks and the
         * four-sensor residual (which still contains it) stays quiet. */
        q->readmit_n = (!hit_iso && !trig) ? q->readmit_n + 1u : 0u;
        if (q->readmit_n >= readmit) {
            q->iso = FDI_NONE;
            q->kind = FDI_KIND_NONE;
            q->readmit_n = 0u;
            fdi_clear_detect(q);
            fdi_eval(c, q);
        }
    }
    if (q->iso == FDI_NONE) {
        untrusted = q->parity || q->hit != FDI_NONE;
        kind = q->hit_kind;
    } else {
        untrusted = q->hit != FDI_NONE; /* a second sensor fails: no parity left to tell */
        kind = q->kind;
    }
    st->state = (q->iso != FDI_NONE) ? FDI_ST_ISOLATED : (untrusted ? FDI_ST_DETECTED : FDI_ST_OK);
    st->sensor = q->iso;
    st->kind = kind;
    return fdi_flags(q, qi, untrusted, kind);
}

/* Gravity test on the block means (xm Q20, rm Q20): the unique k whose
 * leave-k-out triad keeps |f| = g (|d| <= 3 sigma) while every other triad
 * is off by more than 4 sigma; FDI_NONE otherwise. Bounds: f clipped to
 * 2^28, |f|^2 < 2^58; cov < 2^40 (load time), n Q15. */
static uint8_t fdi_gravity(const fdi_quad_cfg_t *q, const int32_t xm[3], int32_t rm, int32_t g_q20)
{
    bool in[4];
    bool out[4];
    for (uint32_t k = 0u; k < QUAD_N; k++) {
        if (!q->alt[k].ok) {
            return FDI_NONE;
        }
        int64_t fv[3];
        uint64_t n2 = 0u;
        for (uint32_t a = 0u; a < 3u; a++) {
            int64_t v = (int64_t)xm[a] + fx_asr((int64_t)q->alt[k].gk_q16[a] * rm, 16u);
            v = (v > FDI_F_MAX_Q20) ? FDI_F_MAX_Q20 : ((v < -FDI_F_MAX_Q20) ? -FDI_F_MAX_Q20 : v);
            fv[a] = v;
            n2 += (uint64_t)(v * v);
        }
        const int64_t norm = (int64_t)fdi_isqrt(n2);
        if (norm == 0) {
            return FDI_NONE;
        }
        int64_t nq[3];
        for (uint32_t a = 0u; a < 3u; a++) {
            nq[a] = (fv[a] * 32768) / norm;
        }
        int64_t s2 = 0;
        for (uint32_t a = 0u; a < 3u; a++) {
            int64_t t = 0;
            for (uint32_t b = 0u; b < 3u; b++) {
                t += q->alt[k].cov_q40[a][b] * nq[b];
            }
            s2 += nq[a] * fx_asr(t, 15u);
        }
        s2 = fx_asr(s2, 15u); /* Q40 variance of the block-mean norm */
        /* |d| beyond the floor (what the calibration cannot know, fdi_floors):
         * in when |d| <= 3 sigma + floor, out when |d| > 4 sigma + floor */
        int64_t d = fdi_abs64(norm - g_q20) - q->alt[k].gfloor_q20;
        d = d < 0 ? 0 : d;
        const int64_t d2 = d * d;
        in[k] = d2 <= 9 * s2;
        out[k] = d2 > 16 * s2;
    }
    uint8_t win = FDI_NONE;
    for (uint32_t k = 0u; k < QUAD_N; k++) {
        bool others = true;
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            if (j != k && !out[j]) {
                others = false;
            }
        }
        if (in[k] && others) {
            win = (uint8_t)k;
        }
    }
    return win;
}

/* Earth-rate test: the unique gyro reading more than twice the quiet bound
 * while the other three are within it. Sums in Q4 counts (|.| < 2^37). */
static uint8_t fdi_earth(const fdi_quad_cfg_t *c, const fdi_quad_state_t *q)
{
    uint8_t win = FDI_NONE;
    uint32_t nhi = 0u;
    uint32_t nlo = 0u;
    for (uint32_t j = 0u; j < QUAD_N; j++) {
        const int64_t e = fdi_abs64(q->sum_raw[j] * 16 - c->p.bsum_q4[j] - q->tb_q4[j]);
        if (e <= c->p.tol_lo_q4[j]) {
            nlo++;
        } else if (e > 2 * c->p.tol_lo_q4[j]) {
            nhi++;
            win = (uint8_t)j;
        }
    }
    return (nhi == 1u && nlo == 3u) ? win : FDI_NONE;
}

/* Confirm a winner over FDI_ISO_CONFIRM consecutive blocks, then isolate. */
static void fdi_decide(const fdi_quad_cfg_t *cf, fdi_quad_state_t *q, uint8_t c)
{
    if (c != FDI_NONE && c == q->cand) {
        q->cand_n++;
    } else {
        q->cand = c;
        q->cand_n = (c != FDI_NONE) ? 1u : 0u;
    }
    if (q->cand != FDI_NONE && q->cand_n >= FDI_ISO_CONFIRM && cf->alt[q->cand].ok) {
        q->iso = q->cand;
        q->kind = FDI_KIND_BIAS;
        q->readmit_n = 0u;
        q->cand = FDI_NONE;
        q->cand_n = 0u;
    }
}

/* The threshold, CUSUM reference and z scaling in force for a quad at
 * `blocks` blocks since the load: the calibration's, plus the bias wander
 * allowance W when the quad has a noise model (sins/fdi.h, docs/fdi.md
 * section 1), times the refinement's noise factor f (1 until FDI_EST_MIN
 * clean blocks: then bit for bit the calibration's). a + c n < 2^42 and
 * W <= wan_max_q16 <= 2^20 (load time): W sig_q < 2^51, thr_q + W sig_q
 * 2^-16 < 2^31; times f <= 5/4 it may not fit: saturated (|r| is int32).
 * The z scaling in force (isig_m / f) is set by fdi_refine. */
static void fdi_thresholds(const fdi_quad_par_t *p, fdi_quad_state_t *q, uint32_t blocks)
{
    uint32_t w = 0u;
    if (p->wander) {
        const uint32_t n = (blocks < p->wan_n_max) ? blocks : p->wan_n_max;
        w = fdi_isqrt(p->wan_a_q32 + p->wan_c_q32 * n);
        if (w > (uint32_t)p->wan_max_q16) {
            w = (uint32_t)p->wan_max_q16;
        }
    }
    q->cus_k_q16 = p->cus_k_q16 + (int32_t)w; /* 0.4 sigma + the floor (fdi_build_detect) + W */
    const int32_t thr = p->thr_q + (int32_t)fx_asr((int64_t)w * p->sig_q, 16u);
    q->thr_q = fx_sat32(fx_asr((int64_t)thr * (int32_t)q->f_q16, 16u));
}

/* The noise refinement at a block end (sins/fdi.h FDI_EST_*, docs/fdi.md
 * section 1): the block's within-block variance of z, (zz - zs^2 / 2^B) /
 * (2^B - 1), in Q16 and 32 bits (zz >> 16 and (zs >> 12)^2, both < 2^32
 * unless every z of the block sits at the clip: such a block has alarms and
 * is dirty), clipped to 2^24 and brought to calibration units (times f^2,
 * Q16 < 2^17: < 2^41, shifted back to Q16, < 2^25), enters the running or
 * exponential mean when the block was clean; the factor in force follows
 * from FDI_EST_MIN clean blocks on. The sums restart. */
static void fdi_refine(const fdi_quad_par_t *p, fdi_quad_state_t *q)
{
    if (p->refine && !q->dirty && (q->zz >> 48) == 0u) {
        const int32_t m = q->zs / (1 << 12); /* |zs| < 2^28 */
        const uint32_t zz = (uint32_t)(q->zz >> 16);
        const uint32_t m2 = (uint32_t)(m * m);
        uint32_t v = ((zz > m2) ? zz - m2 : 0u) / ((1u << FDI_BLOCK_LOG2) - 1u); /* Q16, z units */
        v = (v > (1u << 24)) ? (1u << 24) : v;
        const uint32_t f2 = (uint32_t)(((uint64_t)q->f_q16 * q->f_q16) >> 16);
        v = (uint32_t)(((uint64_t)v * f2) >> 16); /* Q16, calibration units */
        const uint32_t n = (q->est_n < FDI_EST_N) ? q->est_n + 1u : FDI_EST_N;
        q->est_v_q16 = (uint32_t)((int32_t)q->est_v_q16 + ((int32_t)v - (int32_t)q->est_v_q16) / (int32_t)n);
        q->est_n = (uint16_t)n;
        if (n >= FDI_EST_MIN) {
            const uint32_t lo = (uint32_t)(((uint64_t)FDI_EST_F_MIN_Q16 * FDI_EST_F_MIN_Q16) >> 16);
            const uint32_t hi = (uint32_t)(((uint64_t)FDI_EST_F_MAX_Q16 * FDI_EST_F_MAX_Q16) >> 16);
            const uint32_t e = (q->est_v_q16 < lo) ? lo : ((q->est_v_q16 > hi) ? hi : q->est_v_q16);
            q->f_q16 = fdi_isqrt((uint64_t)e << 16);
            /* 1/f, Q16: (2^32 - 1) / f (a 32-bit division, < 2^17), times
             * isig_m < 2^23 (load time) */
            q->isig_m = (int32_t)(((uint64_t)(uint32_t)p->isig_m * (UINT32_MAX / q->f_q16)) >> 16);
        }
    }
    q->zs = 0;
    q->zz = 0u;
    q->dirty = false;
}

/* Both quads' thresholds (all: at the first sample after a load, which also
 * starts the refinement at f = 1; else those whose thresholds can move: a
 * noise model's allowance grows, the refinement's factor follows). */
static void fdi_thresholds_both(const fdi_cfg_t *cf, fdi_state_t *f, bool all)
{
    for (uint32_t qi = 0u; qi < 2u; qi++) {
        const fdi_quad_par_t *p = &cf->q[qi].p;
        fdi_quad_state_t *q = &f->q[qi];
        if (all) {
            q->f_q16 = 65536u;
            q->isig_m = p->isig_m;
            q->est_v_q16 = 65536u;
            q->est_n = 0u;
        } else {
            fdi_refine(p, q);
        }
        if (all || p->wander || q->est_n >= FDI_EST_MIN) {
            fdi_thresholds(p, q, f->blocks);
        }
    }
}

/* Block end: noise decisions, stillness, gravity and Earth-rate tests, the
 * noise refinement and the thresholds in force. */
static void fdi_block(const fdi_cfg_t *cf, fdi_state_t *f)
{
    const fdi_quad_cfg_t *ac = &cf->q[FDI_ACCEL];
    const fdi_quad_cfg_t *gc = &cf->q[FDI_GYRO];
    fdi_quad_state_t *a = &f->q[FDI_ACCEL];
    fdi_quad_state_t *g = &f->q[FDI_GYRO];
    int32_t xm[3];
    bool moved = !a->last_ok;
    for (uint32_t i = 0u; i < 3u; i++) {
        xm[i] = fx_sat32(fx_asr(a->sum_x[i], FDI_BLOCK_LOG2));
        if (fdi_abs64((int64_t)xm[i] - a->last_x[i]) > FDI_STILL_DA_Q20) {
            moved = true;
        }
        a->last_x[i] = xm[i];
    }
    a->last_ok = true;
    const int32_t rm = fx_sat32(fx_asr(a->sum_r, FDI_BLOCK_LOG2));
    bool gyro_quiet = true;
    if (gc->p.enabled) {
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            if ((gc->p.present & (1u << j)) != 0u && j != g->iso &&
                fdi_abs64(g->sum_raw[j] * 16 - gc->p.bsum_q4[j] - g->tb_q4[j]) > gc->p.tol_still_q4[j]) {
                gyro_quiet = false;
            }
        }
    }
    a->still = !moved && gyro_quiet;
    g->still = !moved;
    if (ac->p.has_resid && a->parity && a->iso == FDI_NONE && a->still) {
        fdi_decide(ac, a, fdi_gravity(ac, xm, rm, cf->g_q20));
    } else {
        a->cand = FDI_NONE;
        a->cand_n = 0u;
    }
    if (gc->p.enabled && gc->p.has_resid && g->parity && g->iso == FDI_NONE && g->still) {
        fdi_decide(gc, g, fdi_earth(gc, g));
    } else {
        g->cand = FDI_NONE;
        g->cand_n = 0u;
    }
    if (f->blocks < UINT32_MAX) {
        f->blocks++;
    }
    fdi_thresholds_both(cf, f, false);
    for (uint32_t qi = 0u; qi < 2u; qi++) {
        fdi_quad_state_t *q = &f->q[qi];
        for (uint32_t j = 0u; j < QUAD_N; j++) {
            /* Second differences see motion too (a turn's angular
             * acceleration, a lever arm's): the noise test speaks only for
             * a quasi-static block. Moving, a noisy sensor shows in the
             * parity residual alone (detected, not isolated). */
            q->noisy[j] = q->still && q->out_n[j] >= FDI_NOISY_COUNT;
            q->out_n[j] = 0u;
            q->sum_raw[j] = 0;
        }
        fdi_eval(&cf->q[qi], q);
        for (uint32_t i = 0u; i < 3u; i++) {
            q->sum_x[i] = 0;
        }
        q->sum_r = 0;
    }
}

uint32_t fdi_step(const fdi_cfg_t *c, fdi_state_t *f, uint64_t t_us, const int32_t raw_a[QUAD_N],
                  const int32_t raw_g[QUAD_N], uint32_t read_err, const quad_out_t *qa,
                  const quad_out_t *qg)
{
    if (!c->enabled) {
        return 0u;
    }
    uint32_t flags = 0u;
    if (f->t_ok && t_us - f->t_prev > (uint64_t)c->period_us + c->period_us / 2u) {
        flags |= SINS_F_LATE;
        f->st.late++;
    }
    if (!f->t_ok) {
        fdi_thresholds_both(c, f, true); /* first sample after the load: thresholds in force */
    }
    f->t_prev = t_us;
    f->t_ok = true;
    const uint32_t n = ++f->blk_n;
    flags |= fdi_quad_step(&c->q[FDI_ACCEL], &f->q[FDI_ACCEL], FDI_ACCEL, c->readmit_samples, raw_a,
                           read_err & 15u, n, qa, &f->st.q[FDI_ACCEL]);
    if (c->q[FDI_GYRO].p.enabled) {
        flags |= fdi_quad_step(&c->q[FDI_GYRO], &f->q[FDI_GYRO], FDI_GYRO, c->readmit_samples, raw_g,
                               (read_err >> 4) & 15u, n, qg, &f->st.q[FDI_GYRO]);
    }
    if (f->blk_n >= (1u << FDI_BLOCK_LOG2)) {
        f->blk_n = 0u;
        fdi_block(c, f);
    }
    f->st.flags = flags;
    return flags;
}
