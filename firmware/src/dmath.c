/* Exact stand-ins for libm functions (see dmath.h). Cold path: double. */
#include "dmath.h"

#include <string.h>

/* 2^63 and 2^52 in decimal (cppcheck 2.10 misreads a hex float after a
 * unary minus and calls the range tests always false) */
#define DMATH_2P63 9223372036854775808.0
#define DMATH_2P52 4503599627370496.0

/* 2^n for -1022 <= n <= 1023, from its bits */
static double dmath_pow2(int n)
{
    const uint64_t b = (uint64_t)(n + 1023) << 52;
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
}

double dmath_ldexp(double x, int n)
{
    /* at most two steps for any int n an ldexp caller passes (|n| < 2100) */
    while (n > 1023) {
        x *= 0x1p1023;
        n -= 1023;
    }
    while (n < -1022) {
        x *= 0x1p-1022;
        n += 1022;
    }
    return x * dmath_pow2(n);
}

int64_t dmath_llround(double x)
{
    if (!(x > -DMATH_2P63 && x < DMATH_2P63)) {
        return x > 0.0 ? INT64_MAX : INT64_MIN;
    }
    int64_t r = (int64_t)x; /* toward zero */
    /* exact: below 2^53 x and its truncation differ by less than one unit
     * of x's binade (Sterbenz); above, x is an integer and f is 0 */
    const double f = x - (double)r;
    if (f >= 0.5) {
        r++;
    } else if (f <= -0.5) {
        r--;
    }
    return r;
}

double dmath_round(double x)
{
    if (!(x > -DMATH_2P52 && x < DMATH_2P52) || x == 0.0) {
        return x;
    }
    const double r = (double)dmath_llround(x);
    return (r == 0.0 && x < 0.0) ? -0.0 : r;
}

double dmath_floor(double x)
{
    if (!(x > -DMATH_2P52 && x < DMATH_2P52) || x == 0.0) {
        return x;
    }
    int64_t r = (int64_t)x; /* toward zero */
    if ((double)r > x) {
        r--;
    }
    return (double)r;
}

double dmath_ceil(double x)
{
    return -dmath_floor(-x);
}

double dmath_fmin(double a, double b)
{
    return (a < b || b != b) ? a : b;
}

double dmath_fmax(double a, double b)
{
    return (a > b || b != b) ? a : b;
}

int dmath_frexp_exp(double x)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    int e = (int)((b >> 52) & 0x7FFu);
    if (e == 0x7FF || (b << 1) == 0u) {
        return 0;
    }
    int adj = -1022;
    if (e == 0) { /* subnormal: into the normal range first */
        x *= 0x1p54;
        memcpy(&b, &x, sizeof b);
        e = (int)((b >> 52) & 0x7FFu);
        adj -= 54;
    }
    return e + adj;
}
