// test_sim_slow.cpp - sins-sim's slow noise (docs/scenario.md "Slow noise"):
// the bias instability touches only its sensor and its own stream, its Allan
// deviation follows the analytic curve of its Gauss-Markov sum (measured with
// calib/allan.hpp), and random_walk in physical units is bias_rw in counts.
#include "allan.hpp"
#include "scenario.hpp"
#include "simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

sim::scenario_t parse(const std::string &json)
{
    sim::scenario_t sc;
    std::string err;
    EXPECT_TRUE(sim::scenario_parse(json.data(), json.size(), "t.json", sc, err)) << err;
    return sc;
}

std::vector<sim::sample_t> run(const sim::scenario_t &sc)
{
    sim::simulator s(sc, sc.seed);
    std::vector<sim::sample_t> v(s.count());
    for (auto &x : v) s.next(x);
    return v;
}

const char *kHead = R"({"format": "sins-scenario/1", "rate_hz": 100, "seed": 9,
  "accel": {"all": {"noise_counts": 3}, "y": {)";
const char *kTail = R"(}}, "gyro": {"all": {"noise_counts": 1.5, "bias_rw": 0.2}},
  "segments": [{"type": "static", "face_up": "+z", "duration_s": 60}]})";

TEST(SimSlow, BiasInstabilityChangesOnlyItsSensor)
{
    const auto a = run(parse(std::string(kHead) + kTail));
    const auto b = run(parse(std::string(kHead) + R"("bias_instability": 500)" + kTail));
    ASSERT_EQ(a.size(), b.size());
    size_t differ = 0;
    for (size_t i = 0; i < a.size(); i++)
        for (int t = 0; t < 2; t++)
            for (int j = 0; j < 4; j++) {
                if (t == 0 && j == 1) {
                    differ += a[i].m[t][j] != b[i].m[t][j];
                } else {
                    ASSERT_EQ(a[i].m[t][j], b[i].m[t][j]) << "sample " << i << " sensor " << t << "," << j;
                }
            }
    EXPECT_GT(differ, a.size() / 2);
}

TEST(SimSlow, RandomWalkInPhysicalUnitsIsBiasRwInCounts)
{
    // gyro: 30 deg/h/sqrt(h) at 16.4 counts/dps = 30/3600/60 * 16.4 counts/sqrt(s)
    const std::string h = R"({"format": "sins-scenario/1", "rate_hz": 100, "seed": 4, "gyro": {"all": {"noise_counts": 1, )";
    const std::string t = R"(}}, "segments": [{"type": "static", "face_up": "+z", "duration_s": 30}]})";
    const sim::scenario_t p = parse(h + R"("random_walk": 30)" + t);
    const sim::scenario_t c = parse(h + R"("bias_rw": 0.002277777777777778)" + t);
    for (int j = 0; j < 4; j++) EXPECT_NEAR(p.s[1][j].rw / c.s[1][j].rw, 1.0, 1e-12);
    const auto a = run(p), b = run(c);
    size_t same = 0;
    for (size_t i = 0; i < a.size(); i++) same += a[i].m[1][0] == b[i].m[1][0];
    EXPECT_EQ(same, a.size());
}

TEST(SimSlow, FlickerFollowsItsAnalyticAllanCurve)
{
    // flicker only (B = 2000 counts, no white noise), 4 h at 10 Hz, band [1, 1e4] s
    const sim::scenario_t sc = parse(R"({"format": "sins-scenario/1", "rate_hz": 10, "seed": 21,
      "accel": {"all": {"bias_instability": 0, "noise_counts": 0},
                "x": {"bias_instability": 2000, "bias_instability_tau_s": [1, 10000]}},
      "segments": [{"type": "static", "face_up": "+x", "duration_s": 14400}]})");
    const double B = sc.s[0][0].bi;
    ASSERT_GT(B, 1.0);
    // the test's B: 2000 ug in counts
    EXPECT_NEAR(B, 2000e-6 * sc.g * sc.s[0][0].scale, 1e-9);
    const auto v = run(sc);
    std::vector<double> y(v.size());
    for (size_t i = 0; i < v.size(); i++) y[i] = v[i].m[0][0];
    const std::vector<uint64_t> ms = {20, 50, 100, 300, 1000, 3000};
    std::vector<double> ad;
    allan::oadev(y.data(), y.size(), 10.0, ms, ad);
    for (size_t k = 0; k < ms.size(); k++) {
        const double tau = double(ms[k]) / 10.0;
        const double want = B * std::sqrt(sim::flicker_avar_unit(sc.s[0][0], tau));
        // the floor, 0.664 B, and the curve at tau (a decade inside the band: within 3 %)
        EXPECT_NEAR(want / (allan::kFloor * B), 1.0, 0.2) << tau;
        const double tol = tau < 50 ? 0.1 : 0.3;  // few clusters at long tau
        EXPECT_NEAR(ad[k] / want, 1.0, tol) << "tau " << tau << " s";
    }
}

}  // namespace
