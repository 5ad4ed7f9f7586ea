/*
 * quad.c - per-sample fixed-point correction and parity residual.
 * Part of the per-sample path: integer only (checked by the build).
 */
#include "sins/quad.h"

/* Clip a raw count to +-fs, raising QUAD_IN_SAT at or beyond it. */
static inline int32_t quad_clip_in(int32_t v, int32_t fs, uint32_t *st)
{
    if (v >= fs) {
        *st |= QUAD_IN_SAT;
        return fs;
    }
    if (v <= -fs) {
        *st |= QUAD_IN_SAT;
        return -fs;
    }
    return v;
}

/* One output row. The biased offset keeps acc in (0, 2^63), so the shift is
 * done on an unsigned value (no implementation-defined signed shift) and the
 * bias 2^62 / 2^shift is taken off afterwards. */
static inline q31_t quad_row(const q31_t c[QUAD_N], q63_t o, const int32_t m[QUAD_N],
                             uint32_t shift, uint32_t *st)
{
    q63_t acc = o;
    acc += (q63_t)c[0] * m[0];
    acc += (q63_t)c[1] * m[1];
    acc += (q63_t)c[2] * m[2];
    acc += (q63_t)c[3] * m[3];
    const q63_t y = (q63_t)((uint64_t)acc >> shift) - (q63_t)(UINT64_C(1) << (62u - shift));
    if (y > INT32_MAX) {
        *st |= QUAD_OUT_SAT;
        return INT32_MAX;
    }
    if (y < -INT32_MAX) {
        *st |= QUAD_OUT_SAT;
        return -INT32_MAX;
    }
    return (q31_t)y;
}

uint32_t quad_run(const quad_coef_t *qc, const int32_t raw[QUAD_N], quad_out_t *out)
{
    uint32_t st = 0u;
    int32_t m[QUAD_N];
    for (uint32_t j = 0u; j < 3u; j++) {
        m[j] = quad_clip_in(raw[j], qc->fs_counts, &st);
    }
    /* A missing diagonal sensor has zero coefficients; its count is not read. */
    m[QUAD_D] = qc->has_resid ? quad_clip_in(raw[QUAD_D], qc->fs_counts, &st) : 0;
    for (uint32_t i = 0u; i < 3u; i++) {
        out->x[i] = quad_row(qc->c[i], qc->o[i], m, qc->shift, &st);
    }
    out->r = quad_row(qc->c[QUAD_ROW_R], qc->o[QUAD_ROW_R], m, qc->shift, &st);
    return st;
}
