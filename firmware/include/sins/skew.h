/*
 * skew.h - the inter-chip skew: estimated from the samples alone and
 * compensated to first order in both parity residuals (docs/fdi.md
 * "Inter-chip skew", issue 21 item 2).
 *
 * Chip B (the diagonal sensors A_0, G_0) samples tau after chip A (x, y, z).
 * Then r = m_0(t + tau)/s_0 - K0 x(t) ~ tau K0 dx/dt + noise: under
 * vibration the residual carries the triad's rate of change. Per quad:
 *   y = K0 x (K0 from the quad's coefficient rows at load: Q30), dy = y_n -
 *   y_{n-1} (Q(F), clipped to +-2^23), the last SKEW_TAPS differences kept;
 *   the compensation r -= sum_k h_k dy_{n-k}, h Q24 (a first-order term
 *   tau K0 dx/dt whose derivative at the current instant is predicted from
 *   the last eight differences: the filter that best explains the residual);
 *   every SKEW_DEC-th sample (accel at phase 0, gyro at SKEW_DEC/2) the
 *   correlations r dy_k, dy_0 dy_l (the Toeplitz Gram matrix), r^2, and the
 *   skew's own estimate from a centred derivative (latency SKEW_LAT):
 *   r_{n-3} dc, dc^2, int64 (each product < 2^47, a block of SKEW_BLOCK
 *   < 2^55, decayed by 1/8 per block: < 2^58).
 * At the end of a block the per-sample step pauses the quad's sums and
 * skew_idle (skew_cal.c, between samples, double) solves for h, decides
 * whether the fit is significant (compensation on; otherwise h = 0 and r
 * is untouched bit for bit), estimates tau, decays the sums and resumes.
 * Per sample: integer only, O(1).
 */
#ifndef SINS_SKEW_H
#define SINS_SKEW_H

#include "fdi.h"
#include "quad.h"
#include "sins_types.h"

#define SKEW_TAPS 8u     /* differences in the predictor */
#define SKEW_DEC 32u     /* the sums take one sample in 32 per quad */
#define SKEW_BLOCK 256u  /* sums per block (8192 samples) */
#define SKEW_LAT 3u      /* the centred derivative's latency, samples */
#define SKEW_DY_MAX 8388607 /* |dy|, |r| in the sums: 2^23 - 1, Q(F) */
#define SKEW_H_MAX_Q24 268435456 /* |h_k| <= 16 */

/* the sums of one quad */
#define SKEW_S_C 0u                   /* [0, 8): sum r_n dy_{n-k} */
#define SKEW_S_R SKEW_TAPS            /* [8, 16): sum dy_n dy_{n-l} */
#define SKEW_S_RD 16u    /* 2 SKEW_TAPS: sum r_{n-3} dc_{n-3} */
#define SKEW_S_DD 17u    /* sum dc^2 */
#define SKEW_S_RR 18u    /* sum r_n^2 */
#define SKEW_S_N 19u     /* count */
#define SKEW_S_COUNT 20u /* 2 SKEW_TAPS + 4 */

typedef struct {
    int32_t k0_q30[3]; /* y = K0 x */
    int64_t ny2;       /* the variance of K0 x's noise, Q(F)^2 (the calibration's noise) */
    bool on;           /* the quad has a residual */
} skew_quad_cfg_t;

typedef struct {
    skew_quad_cfg_t q[2]; /* [FDI_ACCEL], [FDI_GYRO] */
    uint32_t rate_hz;
    bool on;
} skew_cfg_t;

typedef struct {
    int32_t dy[2u * SKEW_TAPS]; /* dy ring, each value at pos and pos + SKEW_TAPS */
    int32_t r_hist[4];          /* the last residuals (uncompensated, clipped) */
    int32_t y_prev;
    int32_t h_q24[SKEW_TAPS];   /* the predictor (all 0: compensation off) */
    int64_t s[SKEW_S_COUNT];
    int32_t tau_ns;             /* the skew estimate, ns (0 until significant) */
    int32_t tau_sd_ns;          /* its standard deviation, ns (0: none yet) */
    uint16_t blk;               /* sums in this block */
    uint8_t pos;
    bool y_ok;
    bool comp;                  /* the predictor is in force */
    bool ready;                 /* a block is complete: the sums wait for skew_idle */
} skew_quad_state_t;

typedef struct {
    skew_quad_state_t q[2];
    uint32_t n;                 /* samples since the load (mod 2^32) */
} skew_state_t;

/* One quad's step (skew.c) at phase ph of SKEW_DEC; f: the detector's
 * state before this sample's step, qi the quad (FDI_ACCEL, FDI_GYRO): its
 * isolated sensor and its parity alarm on the last sample (no sums while a
 * fault may be present), read here, only on the samples that need them. */
void skew_quad_step(const skew_quad_cfg_t *c, skew_quad_state_t *s, quad_out_t *o, uint32_t ph,
                    const fdi_state_t *f, uint32_t qi);

/* Whether quad state s needs phase ph: always with the compensation in
 * force, else only the SKEW_TAPS + 2 phases up to its sums' (phase 0);
 * the others only forget y (taken afresh). */
static inline bool skew_due(skew_quad_state_t *s, uint32_t ph)
{
    if (s->comp || ph - 1u >= SKEW_DEC - SKEW_TAPS - 2u) {
        return true;
    }
    s->y_ok = false;
    return false;
}

/* Per sample, after the lever-arm step and before the detector: the
 * quad's sums, then its residual compensated (qa->r, qg->r). f: the
 * detector's state (skew_quad_step). Inline: most samples only test the
 * phase. */
SINS_ALWAYS_INLINE void skew_step(const skew_cfg_t *c, skew_state_t *s, quad_out_t *qa, quad_out_t *qg,
                                  const fdi_state_t *f)
{
    const uint32_t ph = s->n & (SKEW_DEC - 1u);
    const uint32_t phg = (ph + SKEW_DEC / 2u) & (SKEW_DEC - 1u); /* the gyro's sums half a cycle later */
    s->n++;
    if (c->q[0].on && skew_due(&s->q[0], ph)) {
        skew_quad_step(&c->q[0], &s->q[0], qa, ph, f, FDI_ACCEL);
    }
    if (c->q[1].on && skew_due(&s->q[1], phg)) {
        skew_quad_step(&c->q[1], &s->q[1], qg, phg, f, FDI_GYRO);
    }
}

/* The cold side (load, between samples, the estimate): sins/skew_cal.h. */

#endif /* SINS_SKEW_H */
