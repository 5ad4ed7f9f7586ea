// Output formatting: exact Q value to 9 decimals, half away from zero.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

extern "C" {
#include "sins/fmt.h"
}

static std::string q(int32_t v, uint32_t frac)
{
    char b[32];
    return std::string(b, sins_fmt_q(b, v, frac));
}

TEST(Fmt, KnownValues)
{
    EXPECT_EQ(q(0, 20), "0.000000000");
    EXPECT_EQ(q(1 << 20, 20), "1.000000000");
    EXPECT_EQ(q(-(1 << 20), 20), "-1.000000000");
    EXPECT_EQ(q(1, 20), "0.000000954");   // 9.5367431640625e-7
    EXPECT_EQ(q(-1, 20), "-0.000000954");
    EXPECT_EQ(q(1, 21), "0.000000477");   // 4.76837158203125e-7
    EXPECT_EQ(q(INT32_MAX, 20), "2047.999999046");
    EXPECT_EQ(q(-INT32_MAX, 21), "-1023.999999523");
}

TEST(Fmt, MatchesLongDoubleRounding)
{
    std::mt19937 rng(7);
    for (int i = 0; i < 100000; i++) {
        const int32_t v = static_cast<int32_t>(rng());
        if (v == INT32_MIN) continue;
        for (uint32_t frac : {20u, 21u}) {
            // exact value has at most 21 decimals: long double printf rounds it right
            char ref[64];
            std::snprintf(ref, sizeof ref, "%.9Lf", std::ldexp(static_cast<long double>(v), -static_cast<int>(frac)));
            std::string r(ref);
            if (r == "-0.000000000") r = "0.000000000";
            // printf rounds ties to even; the format rounds ties away: ties need 10+ decimals
            // that are exactly 5000..., which only happen at frac >= 10 for specific v
            const long double exact = std::ldexp(static_cast<long double>(v), -static_cast<int>(frac)) * 1e9L;
            const long double fracpart = std::fabs(exact - std::trunc(exact));
            if (std::fabs(fracpart - 0.5L) < 1e-12L) continue;
            ASSERT_EQ(q(v, frac), r) << v << " frac " << frac;
        }
    }
}

TEST(Fmt, RowWithMissingFieldsIsEmpty)
{
    sins_output_t o{};
    o.t_us = 1234;
    o.accel_q11_20[0] = 1 << 20;
    o.flags = 0x8000;
    o.avail = SINS_OUT_ACCEL;
    char b[SINS_FMT_ROW_MAX];
    EXPECT_EQ(std::string(b, sins_fmt_row(b, &o)),
              "1234,1.000000000,0.000000000,0.000000000,,,,,,0x00008000\n");
}
