/*
 * fx.h - integer helpers of the per-sample path (private to firmware/src):
 * shifts of signed values without implementation-defined behaviour and
 * explicit saturation. All O(1), inline, integer only.
 */
#ifndef SINS_FX_H
#define SINS_FX_H

#include "sins/sins_types.h"

/* Arithmetic shift right (floor) without a right shift of a negative value. */
static inline int64_t fx_asr(int64_t x, uint32_t s)
{
    return (x < 0) ? ~(~x >> s) : (x >> s);
}

/* 64-bit arithmetic shift right by a constant, through an unsigned shift
 * of a biased value (|x| < 2^62). */
static inline int64_t fx_asr_b(int64_t x, uint32_t s)
{
    const uint64_t bias = UINT64_C(1) << 62;
    return (int64_t)(((uint64_t)x + bias) >> s) - (int64_t)(bias >> s);
}

/* Saturate to [-INT32_MAX, INT32_MAX] (symmetric: negation stays defined). */
static inline int32_t fx_sat32(int64_t v)
{
    if (v > INT32_MAX) {
        return INT32_MAX;
    }
    if (v < -INT32_MAX) {
        return -INT32_MAX;
    }
    return (int32_t)v;
}

/* Clip to [-lim, lim], lim >= 0. */
static inline int32_t fx_clip(int32_t v, int32_t lim)
{
    if (v > lim) {
        return lim;
    }
    if (v < -lim) {
        return -lim;
    }
    return v;
}

#endif /* SINS_FX_H */
