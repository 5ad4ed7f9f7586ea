// dmath (firmware/src/dmath.h): the load-time code's stand-ins for libm give
// libm's value bit for bit (here glibc's; on the Cortex-M newlib's, below
// 2^52 for llround, where newlib's own is wrong beyond), on random doubles
// of every exponent, on integers and halves, and on the special values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

extern "C" {
#include "dmath.h"
}

namespace {

uint64_t bits(double x)
{
    uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

// the same double (any NaN matches any NaN)
bool same(double a, double b)
{
    return bits(a) == bits(b) || (std::isnan(a) && std::isnan(b));
}

struct Rng {
    uint64_t s = 88172645463325252ull;
    uint64_t next()
    {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        return s;
    }
};

// a double from every class the callers could pass: any bit pattern (NaNs
// made quiet), integers and halves, small fractions, values near 2^52
double draw(Rng &r, int kind)
{
    uint64_t b = r.next();
    switch (kind % 4) {
    case 0:
        if ((b & 0x7ff0000000000000ull) == 0x7ff0000000000000ull) {
            b |= 0x0008000000000000ull;
        }
        double x;
        std::memcpy(&x, &b, sizeof x);
        return x;
    case 1:
        return static_cast<double>(static_cast<int64_t>(b >> 20)) / static_cast<double>(1 << (b & 15u)) *
               ((b & 16u) != 0u ? -1.0 : 1.0);
    case 2:
        return (static_cast<double>(b >> 11) / 9007199254740992.0 - 0.5) *
               std::ldexp(1.0, static_cast<int>(b % 140u) - 70);
    default:
        return (static_cast<double>(b % 2001u) - 1000.0) * 0.5;
    }
}

void check_one(double x, double y, int n)
{
    ASSERT_TRUE(same(dmath_ldexp(x, n), std::ldexp(x, n))) << x << " " << n;
    if (std::fabs(x) < 0x1p63) {
        ASSERT_EQ(dmath_llround(x), std::llround(x)) << x;
    }
    ASSERT_TRUE(same(dmath_round(x), std::round(x))) << x;
    ASSERT_TRUE(same(dmath_floor(x), std::floor(x))) << x;
    ASSERT_TRUE(same(dmath_ceil(x), std::ceil(x))) << x;
    if (!(x == 0.0 && y == 0.0)) { // a tie of zeros: newlib's answer (dmath.h)
        ASSERT_TRUE(same(dmath_fmin(x, y), std::fmin(x, y))) << x << " " << y;
        ASSERT_TRUE(same(dmath_fmax(x, y), std::fmax(x, y))) << x << " " << y;
    }
    int e = 0;
    (void)std::frexp(x, &e);
    if (std::isfinite(x)) {
        ASSERT_EQ(dmath_frexp_exp(x), e) << x;
    }
}

TEST(Dmath, EqualsLibmOnRandomDoubles)
{
    Rng r;
    for (int i = 0; i < 2000000; i++) {
        const double x = draw(r, i);
        const double y = (i % 3 == 0) ? x : (i % 3 == 1) ? draw(r, 0) : -x;
        check_one(x, y, static_cast<int>(r.next() % 200u) - 100);
    }
}

TEST(Dmath, EqualsLibmOnSpecialValues)
{
    const double sp[] = {0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0x1p52, -0x1p52, 0x1p53 + 2.0,
                         0x1.fffffffffffffp51, 0.49999999999999994, -0.49999999999999994, 4.9e-324,
                         -4.9e-324, 0x1p-1022, 0x1.fffffffffffffp62, -0x1p63, HUGE_VAL, -HUGE_VAL, NAN};
    for (double x : sp) {
        for (int n = -1100; n <= 1100; n += 7) {
            check_one(x, 1.0, n);
        }
    }
    EXPECT_EQ(dmath_llround(0x1p63), INT64_MAX);
    EXPECT_EQ(dmath_llround(-0x1p64), INT64_MIN);
    EXPECT_EQ(dmath_llround(NAN), INT64_MIN);
    EXPECT_EQ(dmath_frexp_exp(HUGE_VAL), 0);
    EXPECT_EQ(dmath_frexp_exp(NAN), 0);
}

} // namespace
