// Issue 23: the board's gyro g-sensitivity compensation (sins/gsens.h).
//  - the fixed-point input stage against a double reference, and its
//    saturation flag;
//  - the issue's target: on a tilting sins-sim flight whose gyros have a
//    g-sensitivity, the gyro parity residual's RMS with the gsens that
//    sins-calib --method lsq fitted from a pose-and-turn recording of the
//    same board is within 1.1x that of the same flight without
//    g-sensitivity (and with the true gsens likewise), and clearly above it
//    without the compensation.
#include "scenario.hpp"
#include "simulator.hpp"

#include <gtest/gtest.h>
#include <jansson.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

extern "C" {
#include "cal_json.h"
#include "sins/admit.h"
#include "sins/gsens.h"
#include "sins/pipeline.h"
}

namespace {

// The input stage against the exact real-valued correction: for random
// scales and g-sensitivities up to the admission's limit, specific forces
// up to 16 g and counts up to full scale, the corrected count is within
// half a count (the rounding) plus 1/100 of raw - s g . f, and the flag is
// raised exactly when a raw count is at or beyond full scale.
TEST(GsensFixed, InputStageMatchesTheDoubleReference)
{
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int32_t fs = 262143;
    const double s_nom = 131.0 * 180.0 / SINS_PI; // counts per rad/s
    double worst = 0.0;
    for (int trial = 0; trial < 200; trial++) {
        gsens_cfg_t c{};
        c.fs_counts = fs;
        c.on = true;
        double k[4][3];
        for (int i = 0; i < 4; i++) {
            const double s = s_nom * (1.0 + 0.5 * u(rng));
            for (int j = 0; j < 3; j++) {
                const double g = (trial % 4 == 0 ? CAL_GSENS_MAX : 3e-4) * u(rng);
                const double kq = std::nearbyint(std::ldexp(s * g, GSENS_K_FRAC));
                c.k_q20[i][j] = static_cast<q31_t>(kq);
                k[i][j] = s * g; // the unquantised coefficient
            }
        }
        for (int n = 0; n < 200; n++) {
            q31_t f[3];
            double fd[3];
            for (int j = 0; j < 3; j++) {
                f[j] = static_cast<q31_t>(std::llround(std::ldexp(157.0 * u(rng), 20)));
                fd[j] = std::ldexp(static_cast<double>(f[j]), -20);
            }
            int32_t raw[4];
            for (int i = 0; i < 4; i++) {
                raw[i] = static_cast<int32_t>(std::llround((fs - 1) * u(rng)));
            }
            const int sat_at = n % 5 == 0 ? n % 4 : -1;
            if (sat_at >= 0) {
                raw[sat_at] = n % 2 == 0 ? fs : -fs - 3;
            }
            int32_t m[4];
            const uint32_t st = gsens_apply(&c, f, raw, m);
            EXPECT_EQ(st, sat_at >= 0 ? QUAD_IN_SAT : 0u) << trial << " " << n;
            for (int i = 0; i < 4; i++) {
                const double exact = raw[i] - (k[i][0] * fd[0] + k[i][1] * fd[1] + k[i][2] * fd[2]);
                const double e = std::fabs(m[i] - exact);
                worst = std::fmax(worst, e);
                ASSERT_LE(e, 0.51) << "trial " << trial << " sample " << n << " gyro " << i;
            }
        }
    }
    std::printf("gsens input stage: worst |m' - (m - s g . f)| = %.4f count\n", worst);
}

// One flight through the pipeline: the RMS of the published gyro parity
// residual (rad/s) over the samples after the first second.
struct Flight {
    double rms = 0.0;
    uint32_t flags_or = 0u;
};

// The board: realistic noise, calibration errors (axes, scales, biases)
// off nominal for every sensor and, with gsens, the issue's range of
// g-sensitivities (0.02-0.2 deg/s per g, per gyro and component, either
// sign). The same board flies (flight_json) and is calibrated
// (poses_json).
std::string board_json(bool gsens)
{
    std::string accel = R"("accel": {"all": {"noise_density": 70},
      "x": {"misalign_deg": [0.0, 0.21, -0.13], "scale_err": 0.011, "bias": 120},
      "y": {"misalign_deg": [-0.17, 0.0, 0.3], "scale_err": -0.018, "bias": -240},
      "z": {"misalign_deg": [0.09, -0.26, 0.0], "scale_err": 0.007, "bias": 60},
      "0": {"misalign_deg": [0.3, 0.12, -0.2], "scale_err": -0.012, "bias": -90}})";
    std::string gyro = R"("gyro": {"all": {"noise_density": 2.8},
      "x": {"misalign_deg": [0.0, 0.35, -0.6], "scale_err": 0.014, "bias": 40)";
    if (gsens) gyro += R"(, "gsens_dps_per_g": [0.12, -0.05, 0.2])";
    gyro += R"(}, "y": {"misalign_deg": [0.5, 0.0, 0.25], "scale_err": -0.021, "bias": -65)";
    if (gsens) gyro += R"(, "gsens_dps_per_g": [-0.03, 0.18, 0.07])";
    gyro += R"(}, "z": {"misalign_deg": [-0.4, 0.7, 0.0], "scale_err": 0.009, "bias": 25)";
    if (gsens) gyro += R"(, "gsens_dps_per_g": [0.02, -0.15, 0.1])";
    gyro += R"(}, "0": {"misalign_deg": [0.45, -0.3, 0.55], "scale_err": -0.017, "bias": -50)";
    if (gsens) gyro += R"(, "gsens_dps_per_g": [-0.2, 0.04, -0.09])";
    gyro += "}}";
    return R"("rate_hz": 1000,
      "accel_lsb_per_g": 8192, "accel_fs_counts": 131071, "gyro_lsb_per_dps": 131, "gyro_fs_counts": 262143,
      )" + accel + ",\n      " + gyro;
}

std::string flight_json(bool gsens)
{
    // a tilting, turning flight
    return R"({"format": "sins-scenario/1", "seed": 77, )" + board_json(gsens) + R"(,
      "segments": [{"type": "static", "face_up": "+z", "duration_s": 1},
                   {"type": "flight", "duration_s": 12, "intensity": 1.5},
                   {"type": "static", "face_up": "-y", "move_s": 2, "duration_s": 2},
                   {"type": "flight", "duration_s": 12, "intensity": 1.5}]})";
}

// The same board hand-turned through 30 random poses (4 s still, 2.5 s
// minimum-jerk turns): sins-calib lsq's input.
std::string poses_json(bool gsens)
{
    std::mt19937 rng(2323);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::string seg;
    for (int k = 0; k < 30; k++) {
        char b[200];
        std::snprintf(b, sizeof b,
                      "%s{\"type\": \"static\", \"rpy_deg\": [%.6f, %.6f, %.6f], \"move_s\": 2.5, "
                      "\"duration_s\": 4}",
                      k ? ", " : "", 180.0 * u(rng), std::asin(u(rng)) * 180.0 / SINS_PI, 180.0 * u(rng));
        seg += b;
    }
    return R"({"format": "sins-scenario/1", "seed": 78, )" + board_json(gsens) + R"(, "segments": [)" + seg +
           "]}\n";
}

sins_cal_t load_cal(const std::string &path)
{
    sins_cal_t cal{};
    char ebuf[256];
    EXPECT_EQ(cal_json_load(path.c_str(), &cal, ebuf, sizeof ebuf), 0) << ebuf;
    return cal;
}

// The truth of a scenario (with or without its gsens as asked).
sins_cal_t true_cal(const std::string &json, bool keep_gsens)
{
    sim::scenario_t sc;
    std::string err;
    EXPECT_TRUE(sim::scenario_parse(json.data(), json.size(), "cal.json", sc, err)) << err;
    const std::string path = ::testing::TempDir() + "gsens_flight.cal.json";
    EXPECT_TRUE(sim::scenario_true_cal(sc, "cal.json", path, err)) << err;
    sins_cal_t cal = load_cal(path);
    std::remove(path.c_str());
    cal.has_gsens = cal.has_gsens && keep_gsens;
    return cal;
}

int run(const std::string &cmd)
{
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// sins-calib --method lsq on the pose recording of the board (sins-sim):
// the fitted calibration; its stdout in TAG.calib.txt.
sins_cal_t fitted_cal(bool gsens, const std::string &tag)
{
    const std::string dir = ::testing::TempDir() + tag;
    {
        std::ofstream f(dir + ".scn.json");
        f << poses_json(gsens);
    }
    EXPECT_EQ(run(std::string(SINS_SIM_BIN) + " " + dir + ".scn.json -o " + dir + ".csv >" + dir + ".sim.txt 2>&1"),
              0);
    EXPECT_EQ(run(std::string(SINS_CALIB_BIN) + " " + dir + ".csv --method lsq -o " + dir + ".cal.json >" + dir +
                  ".calib.txt 2>&1"),
              0)
        << dir << ".calib.txt";
    return load_cal(dir + ".cal.json");
}

// The flight of scenario fly_json through the pipeline under cal.
Flight fly(const std::string &fly_json, sins_cal_t cal)
{
    Flight r;
    sim::scenario_t sc;
    std::string err;
    EXPECT_TRUE(sim::scenario_parse(fly_json.data(), fly_json.size(), "fly.json", sc, err)) << err;
    cal_board_t b;
    EXPECT_EQ(cal_board_init(&b, sc.rate_hz, sc.accel_lsb_per_g, sc.gyro_lsb_per_dps, sc.g, sc.fs[0], sc.fs[1],
                             15u, 15u),
              0);
    cal_where_t w{};
    EXPECT_EQ(cal_admit(&cal, &b, &w), 0) << (w.field ? w.field : "");
    static pipe_cfg_t pc;
    static pipe_state_t ps;
    EXPECT_EQ(pipe_build(&cal, &b, &pc, &ps), 0);
    EXPECT_EQ(pc.gsens.on, cal.has_gsens);
    sim::simulator s(sc, sc.seed);
    double ss = 0.0;
    uint64_t n = 0;
    for (uint64_t i = 0; i < s.count(); i++) {
        sim::sample_t x;
        s.next(x);
        pipe_in_t in{};
        in.t_us = x.t_us;
        for (int j = 0; j < 4; j++) {
            in.raw_a[j] = x.m[0][j];
            in.raw_g[j] = x.m[1][j];
        }
        sins_output_t out{};
        pipe_step(&pc, &ps, &in, &out);
        r.flags_or |= out.flags;
        if (i >= sc.rate_hz) {
            const double rg = std::ldexp(static_cast<double>(out.rg_q10_21), -21);
            ss += rg * rg;
            n++;
        }
    }
    r.rms = std::sqrt(ss / static_cast<double>(n));
    return r;
}

TEST(GsensFlight, ParityResidualWithTheTrueGsensWithinTenPercentOfNoGSensitivity)
{
    const std::string with = flight_json(true), without = flight_json(false);
    const Flight base = fly(without, true_cal(without, true));  // no g-sensitivity at all
    const Flight comp = fly(with, true_cal(with, true));        // g-sensitive gyros, true gsens in the cal
    const Flight raw = fly(with, true_cal(with, false));        // g-sensitive gyros, the cal without gsens
    std::printf("gyro parity residual RMS: no g-sensitivity %.3e rad/s, compensated %.3e (%.3fx), "
                "uncompensated %.3e (%.3fx)\n",
                base.rms, comp.rms, comp.rms / base.rms, raw.rms, raw.rms / base.rms);
    EXPECT_EQ(base.flags_or & (SINS_F_GYRO_RECONF | SINS_F_GYRO_SAT), 0u);
    EXPECT_EQ(comp.flags_or & (SINS_F_GYRO_RECONF | SINS_F_GYRO_SAT), 0u);
    EXPECT_LE(comp.rms, 1.1 * base.rms) << "the issue's target";
    EXPECT_GT(raw.rms, 1.5 * base.rms) << "the flight must show the g-sensitivity without compensation";
}

// The issue's target as a user meets it: the board calibrated by
// sins-calib lsq from its own pose recording (gsens fitted, axes, scales
// and biases too), then flown. The reference: the same flight of the same
// board without g-sensitivity, under its true calibration (and, printed,
// under the one sins-calib fits for it, which writes no gsens).
TEST(GsensFlight, ParityResidualWithTheFittedGsensWithinTenPercentOfNoGSensitivity)
{
    const std::string with = flight_json(true), without = flight_json(false);
    const sins_cal_t fit = fitted_cal(true, "gsens_fit_on");
    const sins_cal_t fit0 = fitted_cal(false, "gsens_fit_off");
    ASSERT_TRUE(fit.has_gsens) << "sins-calib wrote no gsens for a g-sensitive board";
    EXPECT_FALSE(fit0.has_gsens) << "sins-calib wrote a gsens for a board without g-sensitivity";
    const Flight base = fly(without, true_cal(without, true));
    const Flight base_fit = fly(without, fit0);
    const Flight comp = fly(with, fit);
    sins_cal_t nog = fit;
    nog.has_gsens = false;
    const Flight raw = fly(with, nog);
    std::printf("gyro parity residual RMS: no g-sensitivity %.3e rad/s (true cal), %.3e (its fitted cal); "
                "fitted gsens %.3e (%.3fx the true-cal reference); fitted cal without its gsens %.3e (%.3fx)\n",
                base.rms, base_fit.rms, comp.rms, comp.rms / base.rms, raw.rms, raw.rms / base.rms);
    EXPECT_EQ(comp.flags_or & (SINS_F_GYRO_RECONF | SINS_F_GYRO_SAT), 0u);
    EXPECT_LE(comp.rms, 1.1 * base.rms) << "the issue's target";
    EXPECT_GT(raw.rms, 1.5 * base.rms) << "the flight must show the g-sensitivity without compensation";
}

} // namespace
