/*
 * skew.c - the inter-chip skew's per-sample step (see sins/skew.h for the
 * formats and bounds). Per-sample path: integer only, checked by the build.
 */
#include "sins/skew.h"

#include "sins/fdi.h"

#include "fx.h"

_Static_assert(SKEW_TAPS == 8u, "the ring index wraps with & 7");
_Static_assert(SKEW_LAT == 3u, "the residual history holds four samples");
_Static_assert(SKEW_DEC == 32u && SKEW_DEC >= SKEW_TAPS + 2u, "the phases skipped without the compensation");

/* The centred derivative at n - 3 on the differences dy_n .. dy_{n-5}, Q14:
 * dc = sum_m a_m (y_{n-3+m} - y_{n-3-m}), a = (0.92678, -0.36357, 0.15157)
 * (least squares on jw over 0..0.8 pi), regrouped as weights on the
 * differences: a3, a2 + a3, a1 + a2 + a3, and the mirror. */
static const int32_t skew_dc_q14[6] = {2483, -3473, 11711, 11711, -3473, 2483};

void skew_quad_step(const skew_quad_cfg_t *c, skew_quad_state_t *s, quad_out_t *o, uint32_t ph,
                    const fdi_state_t *f, uint32_t qi)
{
    const bool take = ph == 0u;
    const bool iso_none = f->q[qi].iso == FDI_NONE;
    const bool quiet = f->st.q[qi].parity == 0u;
    int64_t acc = (int64_t)c->k0_q30[0] * o->x[0];
    acc += (int64_t)c->k0_q30[1] * o->x[1];
    acc += (int64_t)c->k0_q30[2] * o->x[2];
    const int32_t y = fx_sat32(fx_asr_b(acc + (INT64_C(1) << 29), 30u)); /* Q(F) */
    int32_t d = 0;
    if (s->y_ok) {
        d = fx_clip(fx_sat32((int64_t)y - s->y_prev), SKEW_DY_MAX);
    }
    s->y_prev = y;
    s->y_ok = true;
    const uint32_t p = (uint32_t)(s->pos - 1u) & 7u;
    s->pos = (uint8_t)p;
    s->dy[p] = d;
    s->dy[p + SKEW_TAPS] = d;
    const int32_t *w = &s->dy[p]; /* w[k] = dy_{n-k} */
    const int32_t r = o->r;       /* the residual as the quad made it */
    const int32_t rc = fx_clip(r, SKEW_DY_MAX);
    if (take && iso_none && quiet && !s->ready) {
        const int32_t rl = s->r_hist[(p + 3u) & 3u]; /* r_{n-3}: the ring runs with pos */
        int64_t dc = 0;
        for (uint32_t k = 0u; k < 6u; k++) {
            dc += (int64_t)skew_dc_q14[k] * w[k];
        }
        const int32_t dcq = fx_clip(fx_sat32(fx_asr_b(dc, 14u)), SKEW_DY_MAX);
        int64_t *sm = s->s;
        for (uint32_t k = 0u; k < SKEW_TAPS; k++) {
            sm[SKEW_S_C + k] += (int64_t)rc * w[k];
            sm[SKEW_S_R + k] += (int64_t)w[0] * w[k];
        }
        sm[SKEW_S_RD] += (int64_t)rl * dcq;
        sm[SKEW_S_DD] += (int64_t)dcq * dcq;
        sm[SKEW_S_RR] += (int64_t)rc * rc;
        sm[SKEW_S_N] += 1;
        if (++s->blk >= SKEW_BLOCK) {
            s->blk = 0u;
            s->ready = true; /* skew_idle takes the block */
        }
    }
    s->r_hist[p & 3u] = rc;
    if (s->comp && iso_none) {
        int64_t e = 0;
        for (uint32_t k = 0u; k < SKEW_TAPS; k++) {
            e += (int64_t)s->h_q24[k] * w[k]; /* each < 2^51 */
        }
        o->r = fx_sat32((int64_t)r - fx_asr_b(e + (INT64_C(1) << 23), 24u));
    }
}
