/*
 * fmt.c - integer-only formatting of output rows (see fmt.h).
 */
#include "sins/fmt.h"

size_t sins_fmt_u64(char *buf, uint64_t v)
{
    char tmp[20];
    size_t n = 0u;
    do {
        tmp[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u);
    for (size_t i = 0u; i < n; i++) {
        buf[i] = tmp[n - 1u - i];
    }
    return n;
}

/* A value given as its magnitude in units of 10^-9 and its sign. */
static size_t fmt_e9(char *buf, bool neg, uint64_t e9)
{
    size_t n = 0u;
    if (neg && e9 != 0u) {
        buf[n++] = '-';
    }
    n += sins_fmt_u64(buf + n, e9 / UINT64_C(1000000000));
    buf[n++] = '.';
    uint64_t f = e9 % UINT64_C(1000000000);
    for (int i = 8; i >= 0; i--) {
        buf[n + (size_t)i] = (char)('0' + (int)(f % 10u));
        f /= 10u;
    }
    return n + 9u;
}

size_t sins_fmt_q(char *buf, q31_t v, uint32_t frac)
{
    /* 10^9 / 2^frac = 1953125 / 2^(frac - 9): exact in 64 bits. */
    const uint32_t sh = frac - 9u;
    const bool neg = v < 0;
    const uint64_t mag = neg ? (uint64_t)(-(int64_t)v) : (uint64_t)v;
    return fmt_e9(buf, neg, (mag * UINT64_C(1953125) + (UINT64_C(1) << (sh - 1u))) >> sh);
}

/* v in units of 10^-6 * 2^-frac (the increments' urad Q22, um/s Q21):
 * 10^9 * 10^-6 / 2^frac = 125 / 2^(frac - 3), half away from zero; the
 * high and low bits apart, so any int64 is exact. */
static size_t fmt_micro_q(char *buf, int64_t v, uint32_t frac)
{
    const uint32_t sh = frac - 3u;
    const bool neg = v < 0;
    const uint64_t mag = neg ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    const uint64_t lo = mag & ((UINT64_C(1) << sh) - 1u);
    return fmt_e9(buf, neg, (mag >> sh) * 125u + ((lo * 125u + (UINT64_C(1) << (sh - 1u))) >> sh));
}

static size_t fmt_hex32(char *buf, uint32_t v)
{
    static const char hex[] = "0123456789abcdef";
    buf[0] = '0';
    buf[1] = 'x';
    for (uint32_t i = 0u; i < 8u; i++) {
        buf[2u + i] = hex[(v >> (28u - 4u * i)) & 0xFu];
    }
    return 10u;
}

size_t sins_fmt_interval_row(char *buf, const sins_interval_t *iv)
{
    size_t n = sins_fmt_u64(buf, iv->t_us);
    buf[n++] = ',';
    n += sins_fmt_u64(buf + n, iv->dt_us);
    for (uint32_t i = 0u; i < 3u; i++) {
        buf[n++] = ',';
        if ((iv->avail & SINS_OUT_GYRO) != 0u) {
            n += fmt_micro_q(buf + n, iv->dtheta_q22[i], 22u);
        }
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        buf[n++] = ',';
        if ((iv->avail & SINS_OUT_ACCEL) != 0u) {
            n += fmt_micro_q(buf + n, iv->dv_q21[i], 21u);
        }
    }
    buf[n++] = ',';
    n += fmt_hex32(buf + n, iv->flags);
    buf[n++] = '\n';
    return n;
}

size_t sins_fmt_row(char *buf, const sins_output_t *o)
{
    size_t n = sins_fmt_u64(buf, o->t_us);
    for (uint32_t i = 0u; i < 3u; i++) {
        buf[n++] = ',';
        if ((o->avail & SINS_OUT_ACCEL) != 0u) {
            n += sins_fmt_q(buf + n, o->accel_q11_20[i], SINS_ACCEL_FRAC);
        }
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        buf[n++] = ',';
        if ((o->avail & SINS_OUT_GYRO) != 0u) {
            n += sins_fmt_q(buf + n, o->gyro_q10_21[i], SINS_GYRO_FRAC);
        }
    }
    buf[n++] = ',';
    if ((o->avail & SINS_OUT_RA) != 0u) {
        n += sins_fmt_q(buf + n, o->ra_q11_20, SINS_ACCEL_FRAC);
    }
    buf[n++] = ',';
    if ((o->avail & SINS_OUT_RG) != 0u) {
        n += sins_fmt_q(buf + n, o->rg_q10_21, SINS_GYRO_FRAC);
    }
    buf[n++] = ',';
    n += fmt_hex32(buf + n, o->flags);
    buf[n++] = '\n';
    return n;
}
