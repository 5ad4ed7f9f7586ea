// sins-sim engine and scenario reader: determinism, the sensor model, noise,
// lever arm and each fault kind (docs/scenario.md).
#include "scenario.hpp"
#include "simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "sensor_model.hpp"

extern "C" {
#include "cal_json.h"
}

namespace {

constexpr double kPi = SINS_PI;

sim::scenario_t parse(const std::string &json)
{
    sim::scenario_t sc;
    std::string err;
    EXPECT_TRUE(sim::scenario_parse(json.data(), json.size(), "t.json", sc, err)) << err;
    return sc;
}

std::vector<sim::sample_t> run(const sim::scenario_t &sc, uint64_t seed)
{
    sim::simulator s(sc, seed);
    std::vector<sim::sample_t> v(static_cast<size_t>(s.count()));
    for (auto &x : v) {
        s.next(x);
    }
    return v;
}

const std::string kNoisy = R"({"format": "sins-scenario/1", "rate_hz": 500, "board_radius_m": 0.02,
  "accel": {"all": {"noise_density": 70, "bias": 15, "bias_rw": 0.2}},
  "gyro": {"all": {"noise_density": 2.8, "bias": -4}},
  "segments": [{"type": "static", "face_up": "+z", "duration_s": 1},
               {"type": "static", "face_up": "+y", "move_s": 0.5, "duration_s": 0.5},
               {"type": "flight", "duration_s": 1}]})";

TEST(Sim, SameSeedSameSamplesOtherSeedDiffers)
{
    const sim::scenario_t sc = parse(kNoisy);
    const auto a = run(sc, 3), b = run(sc, 3), c = run(sc, 4);
    ASSERT_EQ(a.size(), 1500u);
    size_t differ = 0;
    for (size_t k = 0; k < a.size(); k++) {
        for (int t = 0; t < 2; t++) {
            for (int i = 0; i < 4; i++) {
                ASSERT_EQ(a[k].m[t][i], b[k].m[t][i]);
                differ += a[k].m[t][i] != c[k].m[t][i] ? 1u : 0u;
            }
        }
        ASSERT_EQ(a[k].t_us, k * 2000u);
    }
    EXPECT_GT(differ, a.size() * 8 / 2); // noise of 6 counts: most readings differ
}

// Zero noise, static poses: m = round(s * dot(u, f) + b) exactly, f = +g along the up axis.
TEST(Sim, StaticPoseReproducesTheModelExactly)
{
    const sim::scenario_t sc = parse(R"({"format": "sins-scenario/1", "rate_hz": 100,
      "accel": {"x": {"axis": [1, 0.01, -0.02], "scale_err": 0.013, "bias": 37.3},
                "y": {"axis": [-0.015, 1, 0.004], "scale_err": -0.021, "bias": -81.6},
                "z": {"axis": [0.002, 0.03, 1], "scale_err": 0.007, "bias": 5.5},
                "0": {"axis": [1, 1.02, 0.97], "scale_err": 0.03, "bias": -12.25}},
      "gyro": {"all": {"bias": 3.2}},
      "segments": [{"type": "static", "face_up": "+x", "duration_s": 0.1},
                   {"type": "static", "face_up": "-x", "duration_s": 0.1},
                   {"type": "static", "face_up": "+y", "duration_s": 0.1},
                   {"type": "static", "face_up": "-y", "duration_s": 0.1},
                   {"type": "static", "face_up": "+z", "duration_s": 0.1},
                   {"type": "static", "face_up": "-z", "duration_s": 0.1}]})");
    const double g = 9.80665, s_nom = 4096.0 / g;
    const double ax[4][3] = {{1, 0.01, -0.02}, {-0.015, 1, 0.004}, {0.002, 0.03, 1}, {1, 1.02, 0.97}};
    const double se[4] = {0.013, -0.021, 0.007, 0.03}, bias[4] = {37.3, -81.6, 5.5, -12.25};
    const auto v = run(sc, 1);
    ASSERT_EQ(v.size(), 60u);
    for (size_t k = 0; k < v.size(); k++) {
        const int pose = static_cast<int>(k / 10);
        double f[3] = {0, 0, 0};
        f[pose / 2] = pose % 2 == 0 ? g : -g;
        for (int i = 0; i < 4; i++) {
            // the tests' one sensor model, independent of the simulator's
            const Eigen::Vector3d u = Eigen::Vector3d(ax[i][0], ax[i][1], ax[i][2]).normalized();
            const double m = sensor_model::reading(u, s_nom * (1 + se[i]), bias[i], Eigen::Vector3d(f[0], f[1], f[2]));
            EXPECT_EQ(v[k].m[0][i], static_cast<int32_t>(std::llround(m))) << "row " << k << " sensor " << i;
            EXPECT_EQ(v[k].m[1][i], 3) << "gyro bias 3.2 rounds to 3";
        }
    }
}

// Issue 23: a gyro's g-sensitivity, in rad/s per m/s^2 or in deg/s per g,
// reads s (u . w + g . f) + b on every pose (the tests' sensor model), and
// --cal-out's truth carries it as gyro.gsens (read back through the
// sins-cal/1 reader).
TEST(Sim, GyroGSensitivityOnEveryPoseAndInTheTrueCalibration)
{
    const sim::scenario_t sc = parse(R"({"format": "sins-scenario/1", "rate_hz": 100,
      "gyro_lsb_per_dps": 131, "gyro_fs_counts": 262143,
      "gyro": {"all": {"bias": 2.25, "gsens": [2e-4, -1e-4, 3e-4]},
               "y": {"gsens_dps_per_g": [0.1, 0.2, -0.05]},
               "0": {"gsens": [0, 0, 0]}},
      "segments": [{"type": "static", "face_up": "+x", "duration_s": 0.1},
                   {"type": "static", "face_up": "-y", "duration_s": 0.1},
                   {"type": "static", "face_up": "+z", "duration_s": 0.1}]})");
    ASSERT_TRUE(sc.has_gsens());
    const double g = 9.80665, deg = kPi / 180.0;
    const Eigen::Vector3d gs[4] = {{2e-4, -1e-4, 3e-4}, Eigen::Vector3d(0.1, 0.2, -0.05) * (deg / g),
                                   {2e-4, -1e-4, 3e-4}, {0, 0, 0}};
    cal_quad_t q{};
    for (int i = 0; i < 3; i++) {
        q.K[i][i] = 1.0;
        q.Kp[i] = 1.0 / std::sqrt(3.0);
    }
    for (int j = 0; j < 4; j++) {
        q.scale[j] = 131.0 / deg;
        q.bias[j] = 2.25;
    }
    const auto v = run(sc, 1);
    ASSERT_EQ(v.size(), 30u);
    const Eigen::Vector3d f_pose[3] = {{g, 0, 0}, {0, -g, 0}, {0, 0, g}};
    for (size_t k = 0; k < v.size(); k++) {
        const Eigen::Vector3d &f = f_pose[k / 10];
        for (int j = 0; j < 4; j++) {
            const double m = sensor_model::gyro(q, j, Eigen::Vector3d::Zero(), gs[j], f);
            EXPECT_EQ(v[k].m[1][j], static_cast<int32_t>(std::llround(m))) << "row " << k << " gyro " << j;
        }
    }
    EXPECT_EQ(v[0].m[1][0], 17) << "2e-4 rad/s per m/s^2 at 1 g: 14.72 counts + 2.25";
    // the truth as sins-cal/1, read back
    const std::string path = ::testing::TempDir() + "gsens_truth.cal.json";
    std::string err;
    ASSERT_TRUE(sim::scenario_true_cal(sc, "t.json", path, err)) << err;
    sins_cal_t cal{};
    char ebuf[256];
    ASSERT_EQ(cal_json_load(path.c_str(), &cal, ebuf, sizeof ebuf), 0) << ebuf;
    ASSERT_TRUE(cal.has_gsens);
    for (int j = 0; j < 4; j++)
        for (int c = 0; c < 3; c++) EXPECT_DOUBLE_EQ(cal.gsens[j][c], gs[j][c]) << j << " " << c;
    // without the key: none
    const sim::scenario_t plain = parse(R"({"format": "sins-scenario/1", "rate_hz": 100,
      "segments": [{"type": "static", "face_up": "+x", "duration_s": 0.1}]})");
    EXPECT_FALSE(plain.has_gsens());
    ASSERT_TRUE(sim::scenario_true_cal(plain, "t.json", path, err)) << err;
    ASSERT_EQ(cal_json_load(path.c_str(), &cal, ebuf, sizeof ebuf), 0) << ebuf;
    EXPECT_FALSE(cal.has_gsens);
    std::remove(path.c_str());
}

double stddev(const std::vector<double> &x)
{
    double s = 0, ss = 0;
    for (double v : x) {
        s += v;
    }
    const double m = s / static_cast<double>(x.size());
    for (double v : x) {
        ss += (v - m) * (v - m);
    }
    return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

TEST(Sim, NoiseMatchesTheConfiguredDensity)
{
    const sim::scenario_t sc = parse(R"({"format": "sins-scenario/1", "rate_hz": 1000,
      "accel": {"all": {"noise_density": 70}}, "gyro": {"all": {"noise_density": 12}, "0": {"noise_counts": 2.5}},
      "segments": [{"type": "static", "face_up": "+z", "duration_s": 100}]})");
    const auto v = run(sc, 11);
    const double g = 9.80665;
    // sigma = density * sqrt(rate / 2) in counts, plus the rounding's 1/12 count^2
    const double sa = 70e-6 * g * std::sqrt(500.0) * 4096.0 / g;
    const double sg = 12e-3 * std::sqrt(500.0) * 16.4;
    for (int t = 0; t < 2; t++) {
        for (int i = 0; i < 4; i++) {
            std::vector<double> x;
            for (const auto &s : v) {
                x.push_back(s.m[t][i]);
            }
            const double want = std::sqrt(std::pow(t == 0 ? sa : (i == 3 ? 2.5 : sg), 2) + 1.0 / 12.0);
            EXPECT_NEAR(stddev(x), want, 0.03 * want) << "triad " << t << " sensor " << i;
        }
    }
}

// Constant rotation: centripetal -w^2 R on the radial sensors; sinusoidal rate:
// the tangential term cross(omegadot, r) on a sensor placed off its axis.
TEST(Sim, LeverArmMatchesClosedForm)
{
    const double R = 0.05, w = 2 * kPi, g = 9.80665, s = 4096.0 / g;
    const sim::scenario_t sc = parse(R"({"format": "sins-scenario/1", "rate_hz": 1000,
      "accel_fs_counts": 100000, "board_radius_m": 0.05,
      "segments": [{"type": "rotate", "rate_dps": [0, 0, 360], "duration_s": 1}]})");
    const auto v = run(sc, 1);
    for (const auto &x : v) {
        EXPECT_NEAR(x.m[0][0], s * (-w * w * R), 0.5 + 1e-9);
        EXPECT_NEAR(x.m[0][1], s * (-w * w * R), 0.5 + 1e-9);
        EXPECT_NEAR(x.m[0][2], s * g, 0.5 + 1e-9);
        EXPECT_NEAR(x.m[0][3], s * (g - 2 * w * w * R) / std::sqrt(3.0), 0.5 + 1e-9);
    }
    const double A = 200 * kPi / 180, f = 1.5;
    const sim::scenario_t sc2 = parse(R"({"format": "sins-scenario/1", "rate_hz": 1000,
      "accel": {"x": {"pos_m": [0, 0.05, 0]}},
      "segments": [{"type": "sine", "amp_dps": [0, 0, 200], "freq_hz": 1.5, "duration_s": 1}]})");
    const auto v2 = run(sc2, 1);
    for (const auto &x : v2) {
        const double t = static_cast<double>(x.t_us) * 1e-6;
        const double wd = A * 2 * kPi * f * std::cos(2 * kPi * f * t);
        EXPECT_NEAR(x.m[0][0], s * (-wd * R), 0.5 + 1e-9) << "t " << t;
        EXPECT_NEAR(x.w.z(), A * std::sin(2 * kPi * f * t), 1e-12);
    }
}

TEST(Sim, BiasRandomWalkIncrementsHaveTheirSigma)
{
    const sim::scenario_t sc = parse(R"({"format": "sins-scenario/1", "rate_hz": 100,
      "gyro": {"y": {"bias_rw": 100}},
      "segments": [{"type": "static", "face_up": "+z", "duration_s": 500}]})");
    const auto v = run(sc, 21);
    std::vector<double> d;
    for (size_t k = 1; k < v.size(); k++) {
        d.push_back(v[k].m[1][1] - v[k - 1].m[1][1]);
        ASSERT_EQ(v[k].m[1][0], 0); // the others have no walk
    }
    // 100 counts/sqrt(s) over 10 ms: 10 counts per step, plus two roundings
    EXPECT_NEAR(stddev(d), std::sqrt(100.0 + 2.0 / 12.0), 0.3);
}

TEST(Sim, ReadingsClipAtFullScale)
{
    const sim::scenario_t sc = parse(R"({"format": "sins-scenario/1", "rate_hz": 100,
      "accel_fs_counts": 3000, "gyro_fs_counts": 500,
      "accel": {"all": {"noise_counts": 5}},
      "segments": [{"type": "static", "face_up": "-z", "duration_s": 0.5},
                   {"type": "rotate", "rate_dps": [100, 0, 0], "duration_s": 0.5}]})");
    const auto v = run(sc, 2);
    for (size_t k = 0; k < v.size(); k++) {
        if (k < 50) {
            EXPECT_EQ(v[k].m[0][2], -3000) << "az clipped at -fs, -z up reads -4096 nominally";
        } else {
            EXPECT_EQ(v[k].m[1][0], 500) << "gyro x 100 dps = 1640 counts clips at 500";
        }
    }
}

struct fault_case {
    const char *json;  // the fault object
    int triad, idx;
    double t0, t1;
    const char *name;
};

void PrintTo(const fault_case &c, std::ostream *os)
{
    *os << c.name;
}

class SimFault : public ::testing::TestWithParam<fault_case> {};

std::string with_fault(const char *fault)
{
    std::string s = kNoisy;
    s.insert(s.rfind('}'), std::string(", \"faults\": [") + fault + "]");
    return s;
}

TEST_P(SimFault, ChangesExactlyItsSensorAndTime)
{
    const fault_case fc = GetParam();
    const sim::scenario_t base = parse(kNoisy);
    const sim::scenario_t faulty = parse(with_fault(fc.json));
    const auto a = run(base, 5), b = run(faulty, 5);
    ASSERT_EQ(a.size(), b.size());
    const sim::fault_t &fl = faulty.faults.at(0);
    size_t changed = 0, window = 0;
    int32_t before = 0;
    for (size_t k = 0; k < a.size(); k++) {
        const double t = static_cast<double>(a[k].t_us) * 1e-6;
        const bool in = t >= fc.t0 - 1e-9 && t < fc.t1 - 1e-9;
        window += in ? 1u : 0u;
        EXPECT_EQ(b[k].active != 0u, in) << "truth fault state at t " << t;
        EXPECT_EQ(b[k].missing, in && fl.kind == sim::fault_kind::missing);
        for (int tr = 0; tr < 2; tr++) {
            for (int i = 0; i < 4; i++) {
                const bool mine = tr == fc.triad && i == fc.idx;
                const int32_t ma = a[k].m[tr][i], mb = b[k].m[tr][i];
                if (!(in && mine)) {
                    ASSERT_EQ(ma, mb) << "sensor " << tr << "." << i << " changed at t " << t;
                    continue;
                }
                changed += ma != mb ? 1u : 0u;
                const double dt = t - fc.t0;
                switch (fl.kind) {
                case sim::fault_kind::bias_step: EXPECT_EQ(mb - ma, 100); break;
                case sim::fault_kind::drift: EXPECT_NEAR(mb - ma, 400.0 * dt, 1.0); break;
                case sim::fault_kind::zero: EXPECT_EQ(mb, 0); break;
                case sim::fault_kind::saturation: EXPECT_EQ(mb, -32767); break;
                case sim::fault_kind::stuck: EXPECT_EQ(mb, before); break;
                case sim::fault_kind::scale_change:
                    // accel.z reads s g in the first pose (+z up): the extra 20 % of it
                    EXPECT_NEAR(mb - ma, 0.2 * 4096.0, 1.0);
                    break;
                default: break;
                }
            }
        }
        if (!in && fc.triad >= 0) {
            before = b[k].m[fc.triad][fc.idx];
        }
    }
    ASSERT_GT(window, 50u);
    if (fl.kind == sim::fault_kind::missing) {
        EXPECT_EQ(changed, 0u); // the values are there; the row is what goes
    } else if (fl.kind == sim::fault_kind::drift) {
        EXPECT_GT(changed, window * 9 / 10);
    } else {
        EXPECT_GT(changed, window * 8 / 10);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, SimFault,
    ::testing::Values(
        fault_case{R"({"sensor": "accel.y", "kind": "bias_step", "t_s": 0.3, "duration_s": 0.4, "value": 100})", 0, 1, 0.3, 0.7, "bias_step"},
        fault_case{R"({"sensor": "gyro.0", "kind": "drift", "t_s": 1.2, "value": 400})", 1, 3, 1.2, 9.0, "drift"},
        fault_case{R"({"sensor": "accel.z", "kind": "stuck", "t_s": 0.5, "duration_s": 0.3})", 0, 2, 0.5, 0.8, "stuck"},
        fault_case{R"({"sensor": "gyro.x", "kind": "zero", "t_s": 1.1, "duration_s": 0.2})", 1, 0, 1.1, 1.3, "zero"},
        fault_case{R"({"sensor": "accel.0", "kind": "noise_burst", "t_s": 0.2, "duration_s": 0.2, "value": 50})", 0, 3, 0.2, 0.4, "noise_burst"},
        fault_case{R"({"sensor": "accel.z", "kind": "scale_change", "t_s": 0.1, "duration_s": 0.5, "value": 1.2})", 0, 2, 0.1, 0.6, "scale_change"},
        fault_case{R"({"sensor": "gyro.y", "kind": "saturation", "t_s": 0.6, "duration_s": 0.2, "value": -1})", 1, 1, 0.6, 0.8, "saturation"},
        fault_case{R"({"kind": "missing", "t_s": 0.9, "duration_s": 0.2})", -1, -1, 0.9, 1.1, "missing"}),
    [](const ::testing::TestParamInfo<fault_case> &i) { return std::string(i.param.name); });

TEST(Sim, NoiseBurstHasItsSigma)
{
    const sim::scenario_t base = parse(kNoisy);
    const sim::scenario_t f = parse(with_fault(
        R"({"sensor": "gyro.z", "kind": "noise_burst", "t_s": 0.0, "duration_s": 1.0, "value": 40})"));
    const auto a = run(base, 9), b = run(f, 9);
    std::vector<double> d;
    for (size_t k = 0; k < 500; k++) {
        d.push_back(b[k].m[1][2] - a[k].m[1][2]);
    }
    EXPECT_NEAR(stddev(d), 40.0, 4.0);
}

TEST(Sim, TruthIsGravityAndRateOfTheMotion)
{
    const sim::scenario_t sc = parse(R"({"format": "sins-scenario/1", "rate_hz": 200,
      "initial": {"rpy_deg": [0, 0, 0]},
      "segments": [{"type": "static", "face_up": "-y", "move_s": 1, "duration_s": 0.5}]})");
    const auto v = run(sc, 1);
    ASSERT_EQ(v.size(), 300u);
    EXPECT_NEAR(v[0].f.z(), 9.80665, 1e-12);
    // minimum-jerk move of 90 degrees about x in 1 s: peak rate 1.875 * pi/2 at 0.5 s
    EXPECT_NEAR(v[100].w.norm(), 1.875 * kPi / 2, 1e-9);
    EXPECT_NEAR(v[250].f.y(), -9.80665, 1e-9);
    EXPECT_NEAR(v[250].w.norm(), 0.0, 1e-15);
    // |f| stays g during the move (no linear acceleration at the origin)
    for (const auto &x : v) {
        EXPECT_NEAR(x.f.norm(), 9.80665, 1e-9);
    }
}

} // namespace

// Temperatures (docs/scenario.md "temperature"): each profile's shape, the
// first-order lag of each site, and the thermal truth: the readings of a
// noise-free board follow bias + sum c_k dT^k and scale (1 + sum k_k dT^k)
// at the site's own temperature exactly; without a temperature object the
// samples carry none and nothing drifts.
TEST(Sim, TemperatureProfilesLagsAndThermalTruth)
{
    const std::string head = R"({"format": "sins-scenario/1", "rate_hz": 100, "temperature": )";
    const std::string tail = R"(, "accel": {"x": {"bias": 10, "bias_tc": [0.5, 0.01], "scale_tc": [1e-4, 1e-6]},
                                           "z": {"bias_tc": [-0.3, 0, 1e-5]}},
        "gyro": {"0": {"bias_tc": [0.08]}},
        "segments": [{"type": "static", "face_up": "+z", "duration_s": 100}]})";
    struct P {
        const char *json;
        double (*f)(double t);
    } prof[] = {
        {R"({"profile": "warmup", "start_c": -10, "end_c": 55, "tau_s": 20, "t_ref_c": 20})",
         [](double t) { return 55.0 - 65.0 * std::exp(-t / 20.0); }},
        {R"({"profile": "ramp", "start_c": -20, "end_c": 70, "ramp_s": 60, "t_ref_c": 20})",
         [](double t) { return t < 60.0 ? -20.0 + 1.5 * t : 70.0; }},
        {R"({"profile": "cycle", "start_c": 0, "end_c": 40, "period_s": 40, "t_ref_c": 20})",
         [](double t) {
             const double ph = std::fmod(t, 40.0) / 40.0;
             return 40.0 * (ph < 0.5 ? 2.0 * ph : 2.0 - 2.0 * ph);
         }},
        {R"({"profile": "constant", "start_c": 33, "t_ref_c": 20})", [](double) { return 33.0; }},
    };
    for (const P &p : prof) {
        const sim::scenario_t sc = parse(head + p.json + tail);
        ASSERT_TRUE(sc.temp.on);
        ASSERT_TRUE(sc.has_thermal());
        const auto v = run(sc, 1);
        ASSERT_EQ(v.size(), 10000u);
        for (size_t k = 0; k < v.size(); k += 37) {
            const double t = double(k) / 100.0;
            ASSERT_NEAR(v[k].temp_c[0], p.f(t), 1e-9) << p.json << " t " << t;
            for (int j = 0; j < 4; j++) ASSERT_EQ(v[k].temp_c[j], v[k].temp_c[0]) << "no lag: every site";
            const double d = v[k].temp_c[0] - 20.0;
            const double sx = sc.s[0][0].scale * (1.0 + 1e-4 * d + 1e-6 * d * d);
            const double mx = sx * sc.s[0][0].u.dot(v[k].f) + 10.0 + 0.5 * d + 0.01 * d * d;
            ASSERT_EQ(v[k].m[0][0], sensor_model::quantise(mx, 32767)) << "accel.x at " << t;
            const double mz = sc.s[0][2].scale * sc.s[0][2].u.dot(v[k].f) - 0.3 * d + 1e-5 * d * d * d;
            ASSERT_EQ(v[k].m[0][2], sensor_model::quantise(mz, 32767)) << "accel.z at " << t;
            ASSERT_EQ(v[k].m[1][3], sensor_model::quantise(0.08 * d, 32767)) << "gyro.0 at " << t;
        }
    }
    // the lag: a step (constant 40 C after a start at 0 is a ramp of 1 sample)
    const sim::scenario_t sl = parse(head +
                                     R"({"profile": "ramp", "start_c": 0, "end_c": 40, "ramp_s": 0.01, "lag_s": [0, 1, 2, 5]})" +
                                     tail);
    const auto w = run(sl, 1);
    const double lag[4] = {0, 1, 2, 5};
    for (size_t k = 100; k < w.size(); k += 100) {
        const double t = double(k) / 100.0;
        EXPECT_NEAR(w[k].temp_c[0], 40.0, 1e-9);
        for (int j = 1; j < 4; j++) {
            // the exact discrete first-order lag of the step (sample 1 on):
            // 40 (1 - exp(-t / lag)) at the sample times
            EXPECT_NEAR(w[k].temp_c[j], 40.0 * (1.0 - std::exp(-t / lag[j])), 1e-9) << j << " " << t;
        }
    }
    // no temperature: none in the samples, no drift
    const sim::scenario_t s0 = parse(R"({"format": "sins-scenario/1", "rate_hz": 100,
        "segments": [{"type": "static", "face_up": "+z", "duration_s": 1}]})");
    EXPECT_FALSE(s0.temp.on);
    EXPECT_FALSE(s0.has_thermal());
    for (const auto &x : run(s0, 1)) ASSERT_EQ(x.temp_c[0], 0.0);
}
