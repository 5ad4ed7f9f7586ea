/*
 * dmath.h (private to firmware/src) - exact stand-ins for the libm functions
 * of the load-time code (ldexp, llround, lround, round, floor, ceil, fmin,
 * fmax, frexp's exponent): for every argument the same value as the C
 * library's, from +, -, *, conversions and compares only, which are
 * correctly rounded on the host (SSE2) and in the Cortex-M's soft double
 * alike; one copy each in the image instead of newlib's (issue 24: about
 * 1.6 KB of flash). Where newlib and glibc differ (an out-of-range llround,
 * the sign of fmax(-0, +0)), these give one answer on both: stated below.
 * Not per sample (double); no state, O(1).
 */
#ifndef SINS_DMATH_H
#define SINS_DMATH_H

#include <stdint.h>

/* x 2^n (ldexp): one multiplication by an exact power of two (two or more
 * for |n| beyond the normal range), rounded once where the result is
 * subnormal, as ldexp. */
double dmath_ldexp(double x, int n);

/* llround: to nearest, halves away from zero, for |x| < 2^63; beyond,
 * INT64_MAX or INT64_MIN by sign, and INT64_MIN for a NaN (the callers
 * check their ranges first: glibc and newlib differ there). */
int64_t dmath_llround(double x);

/* round, floor and ceil (zeros, infinities, NaNs and integers beyond 2^52
 * returned as they are; a negative fraction rounds to -0 as in libm). */
double dmath_round(double x);
double dmath_floor(double x);
double dmath_ceil(double x);

/* fmin and fmax as newlib's (a NaN argument gives the other; a tie of -0
 * and +0 gives the second; a signalling NaN counts as any NaN, where glibc
 * returns a NaN: the callers' values come from arithmetic). */
double dmath_fmin(double a, double b);
double dmath_fmax(double a, double b);

/* The exponent e of frexp(x, &e) (x = m 2^e, 1/2 <= |m| < 1); 0 for a
 * zero, an infinity or a NaN. */
int dmath_frexp_exp(double x);

#endif /* SINS_DMATH_H */
