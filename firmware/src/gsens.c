/*
 * gsens.c - the gyro g-sensitivity compensation of the per-sample path
 * (see sins/gsens.h). Integer only (checked by the build).
 */
#include "sins/gsens.h"

uint32_t gsens_apply(const gsens_cfg_t *c, const q31_t f_q20[3], const int32_t raw[QUAD_N], int32_t m[QUAD_N])
{
    const q31_t f0 = f_q20[0];
    const q31_t f1 = f_q20[1];
    const q31_t f2 = f_q20[2];
    const uint32_t fsm1 = (uint32_t)c->fs_counts - 1u;
    const uint32_t span = 2u * fsm1;
    /* unrolled (the per-sample cost, docs/performance.md) */
    const int32_t r0 = raw[0];
    const int32_t r1 = raw[1];
    const int32_t r2 = raw[2];
    const int32_t r3 = raw[3];
    m[0] = gsens_sub(r0, gsens_asr32(gsens_d_q8(c->k_q20[0], f0, f1, f2), GSENS_D_FRAC));
    m[1] = gsens_sub(r1, gsens_asr32(gsens_d_q8(c->k_q20[1], f0, f1, f2), GSENS_D_FRAC));
    m[2] = gsens_sub(r2, gsens_asr32(gsens_d_q8(c->k_q20[2], f0, f1, f2), GSENS_D_FRAC));
    m[3] = gsens_sub(r3, gsens_asr32(gsens_d_q8(c->k_q20[3], f0, f1, f2), GSENS_D_FRAC));
    return gsens_sat(r0, fsm1, span) | gsens_sat(r1, fsm1, span) | gsens_sat(r2, fsm1, span) |
           gsens_sat(r3, fsm1, span);
}
