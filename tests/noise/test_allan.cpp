// test_allan.cpp - the Allan deviation and its fit (calib/allan.hpp): the
// O(n) estimator equals the definition evaluated directly, the cluster
// times, and the fit on series drawn here (std::mt19937_64, not the
// simulator) and on exact model curves.
#include "allan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace {

// avar from the definition: cluster means, their successive differences.
double adev_direct(const std::vector<double> &y, size_t m)
{
    const size_t n = y.size();
    std::vector<double> c(n - m + 1);
    for (size_t k = 0; k + m <= n; k++) {
        double s = 0;
        for (size_t i = k; i < k + m; i++) s += y[i];
        c[k] = s / double(m);
    }
    double ss = 0;
    size_t cnt = 0;
    for (size_t k = 0; k + 2 * m <= n; k++) {
        const double d = c[k + m] - c[k];
        ss += d * d;
        cnt++;
    }
    return std::sqrt(ss / (2.0 * double(cnt)));
}

TEST(Allan, OadevEqualsTheDefinition)
{
    std::mt19937_64 rng(11);
    std::normal_distribution<double> nd;
    std::vector<double> y(3000);
    double walk = 0;
    for (double &v : y) {
        walk += 0.01 * nd(rng);
        v = 9.81 + 0.3 * nd(rng) + walk;  // an offset, white noise, a walk
    }
    const std::vector<uint64_t> ms = {1, 2, 3, 7, 10, 33, 100, 299, 300};
    std::vector<double> ad;
    allan::oadev(y.data(), y.size(), 100.0, ms, ad);
    ASSERT_EQ(ad.size(), ms.size());
    for (size_t k = 0; k < ms.size(); k++)
        EXPECT_NEAR(ad[k] / adev_direct(y, ms[k]), 1.0, 1e-10) << "m = " << ms[k];
}

TEST(Allan, ClusterTimesSpanOneSampleToATenthWithTheDecades)
{
    auto has = [](const std::vector<uint64_t> &v, uint64_t m) {
        return std::find(v.begin(), v.end(), m) != v.end();
    };
    const std::vector<uint64_t> a = allan::cluster_sizes(1200000, 100.0);  // 3.3 h at 100 Hz
    EXPECT_EQ(a.front(), 1u);
    EXPECT_EQ(a.back(), 120000u);
    for (uint64_t m : {100u, 1000u, 10000u, 100000u}) EXPECT_TRUE(has(a, m)) << m;
    EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
    EXPECT_TRUE(std::adjacent_find(a.begin(), a.end()) == a.end());
    const std::vector<uint64_t> b = allan::cluster_sizes(720000, 100.0);  // 2 h: 1000 s is over a tenth
    EXPECT_EQ(b.back(), 72000u);
    EXPECT_TRUE(has(b, 10000u));
    EXPECT_FALSE(has(b, 100000u));
    const std::vector<uint64_t> c = allan::cluster_sizes(50000, 333.0);  // 1 s = 333 samples
    EXPECT_TRUE(has(c, 333u));
    EXPECT_TRUE(allan::cluster_sizes(9, 100.0).empty());
}

TEST(Allan, FitRecoversAnExactModelCurve)
{
    const double N = 2e-4, B = 1e-4, K = 4e-6, rate = 100.0;
    const size_t n = 2000000;
    const std::vector<uint64_t> ms = allan::cluster_sizes(n, rate);
    std::vector<double> tau, ad;
    for (uint64_t m : ms) {
        const double t = double(m) / rate;
        tau.push_back(t);
        ad.push_back(std::sqrt(N * N / t + std::pow(allan::kFloor * B, 2) + K * K * t / 3.0));
    }
    const allan::Fit f = allan::fit(tau, ad, ms, n);
    EXPECT_NEAR(f.white.value / N, 1.0, 1e-6);
    EXPECT_NEAR(f.bias_inst.value / B, 1.0, 1e-6);
    EXPECT_NEAR(f.rand_walk.value / K, 1.0, 1e-6);
    EXPECT_LT(f.rms_rel, 1e-9);
    // where each term is read from: white first, then the floor, then the walk
    EXPECT_GT(f.white.tau_hi, 0);
    EXPECT_LT(f.white.tau_hi, f.bias_inst.tau_lo);
    EXPECT_LT(f.bias_inst.tau_hi, f.rand_walk.tau_lo);
    EXPECT_NEAR(f.rand_walk.tau_hi, tau.back(), 1e-12);
}

TEST(Allan, WhiteNoiseAndRandomWalkDrawnHere)
{
    // one hour at 200 Hz: sigma 0.02 per sample, a walk of K = 2e-4 / sqrt(s)
    const double rate = 200.0, sigma = 0.02, K = 2e-4;
    const size_t n = size_t(3600 * rate);
    std::mt19937_64 rng(2024);
    std::normal_distribution<double> nd;
    std::vector<double> y(n);
    double b = 0;
    for (double &v : y) {
        v = b + sigma * nd(rng);
        b += K * std::sqrt(1.0 / rate) * nd(rng);
    }
    const std::vector<uint64_t> ms = allan::cluster_sizes(n, rate);
    std::vector<double> tau, ad;
    for (uint64_t m : ms) tau.push_back(double(m) / rate);
    allan::oadev(y.data(), n, rate, ms, ad);
    EXPECT_NEAR(ad[0] / sigma, 1.0, 0.01);  // one sample: sigma
    const allan::Fit f = allan::fit(tau, ad, ms, n);
    EXPECT_NEAR(f.white.value / (sigma / std::sqrt(rate)), 1.0, 0.05);
    EXPECT_NEAR(f.rand_walk.value / K, 1.0, 0.5);
    EXPECT_LT(f.bias_inst.value * allan::kFloor, 0.5 * f.adev_min);  // no floor in this series
}

TEST(Allan, ConstantSeriesHasZeroDeviation)
{
    std::vector<double> y(1000, 3.5);
    std::vector<double> ad;
    allan::oadev(y.data(), y.size(), 10.0, {1, 10, 100}, ad);
    for (double v : ad) EXPECT_EQ(v, 0.0);
    const allan::Fit f = allan::fit({0.1, 1, 10}, ad, {1, 10, 100}, 1000);
    EXPECT_EQ(f.white.value, 0.0);
    EXPECT_EQ(f.points, 0u);
}

}  // namespace
