// sins-sim's world (docs/scenario.md "Vibration", "Sampling"): the
// vibration's spectrum against its harmonics and broadband band and rms,
// chip B's skew against the closed-form parity residual under vibration,
// the anti-alias delay as the output's lag against the truth, and the
// defaults leaving every reading as it was.
#include "scenario.hpp"
#include "simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

extern "C" {
#include "sins/cal.h"
}

namespace {

constexpr double kPi = SINS_PI;
constexpr double kG = 9.80665;

sim::scenario_t parse(const std::string &json)
{
    sim::scenario_t sc;
    std::string err;
    EXPECT_TRUE(sim::scenario_parse(json.data(), json.size(), "t.json", sc, err)) << err;
    return sc;
}

std::string parse_err(const std::string &json)
{
    sim::scenario_t sc;
    std::string err;
    EXPECT_FALSE(sim::scenario_parse(json.data(), json.size(), "t.json", sc, err));
    return err;
}

std::vector<sim::sample_t> run(const sim::scenario_t &sc, uint64_t seed = 1)
{
    sim::simulator s(sc, seed);
    std::vector<sim::sample_t> v(static_cast<size_t>(s.count()));
    for (auto &x : v) {
        s.next(x);
    }
    return v;
}

// The single-frequency DFT of x (rate r) at f: amplitude and phase of
// A sin(2 pi f t + phi) as the complex amplitude A e^(i phi).
std::complex<double> tone(const std::vector<double> &x, double r, double f)
{
    std::complex<double> s = 0.0;
    for (size_t k = 0; k < x.size(); k++) {
        const double p = 2 * kPi * f * double(k) / r;
        s += x[k] * std::complex<double>(std::sin(p), std::cos(p));
    }
    return s * (2.0 / double(x.size()));
}

std::vector<double> column(const std::vector<sim::sample_t> &v, int a, int b, bool mean_out = true)
{
    std::vector<double> x;
    double m = 0;
    for (const auto &s : v) {
        x.push_back(s.m[a][b]);
        m += s.m[a][b];
    }
    m /= double(x.size());
    for (double &y : x) y -= mean_out ? m : 0.0;
    return x;
}

const std::string kHead = R"({"format": "sins-scenario/1", "rate_hz": 1000, "accel_lsb_per_g": 4096,
  "gyro_lsb_per_dps": 16.4, "accel_fs_counts": 2000000, "gyro_fs_counts": 2000000, )";

} // namespace

// Engine harmonics: each order's line at order * rpm / 60 with its amplitude
// on its axes, nothing at other frequencies, the angular part on the gyros.
TEST(SimWorld, HarmonicsPeakAtTheirFrequenciesWithTheirAmplitudes)
{
    const auto sc = parse(kHead + R"("vibration": {"rpm": 6000, "harmonics": [
        {"order": 1, "accel_g": [0, 0, 0.1]},
        {"order": 2, "accel_g": [0.05, 0, 0], "rate_dps": [0, 0, 2], "phase_deg": 30},
        {"order": 3.5, "accel_g": [0, 0.02, 0]}]},
      "segments": [{"type": "static", "face_up": "+z", "duration_s": 10}]})");
    const auto v = run(sc);
    ASSERT_EQ(v.size(), 10000u);
    const double sa = 4096.0, sg = 16.4; // counts per g, per dps
    struct L {
        int a, b;
        double f, amp;
    } lines[] = {{0, 2, 100, 0.1 * sa}, {0, 0, 200, 0.05 * sa}, {0, 1, 350, 0.02 * sa},
                 {1, 2, 200, 2 * sg},   {0, 2, 200, 0},         {0, 0, 100, 0},
                 {0, 2, 150, 0},        {1, 0, 200, 0},         {0, 3, 100, 0.1 * sa / std::sqrt(3.0)}};
    for (const L &l : lines) {
        const double got = std::abs(tone(column(v, l.a, l.b), 1000, l.f));
        // rounding to counts: noise of 0.29 counts, 0.006 counts in the bin
        EXPECT_NEAR(got, l.amp, 0.002 * l.amp + 0.05) << l.a << "." << l.b << " at " << l.f << " Hz";
    }
    // the phase: 30 degrees at t = 0 on the second order
    EXPECT_NEAR(std::arg(tone(column(v, 1, 2), 1000, 200)), 30 * kPi / 180, 2e-3);
    // the truth carries the vibration (specific force at the origin)
    std::vector<double> fz;
    for (const auto &s : v) fz.push_back(s.f.z());
    EXPECT_NEAR(std::abs(tone(fz, 1000, 100)), 0.1 * kG, 1e-9);
}

// A slowly varying rpm: the line moves; the phase is the integral of the
// frequency (the reading at the end is the closed form's).
TEST(SimWorld, RampedRpmSweepsTheLine)
{
    const auto sc = parse(kHead + R"("vibration": {"rpm": 3000, "rpm_end": 6000, "rpm_ramp_s": 5,
        "harmonics": [{"order": 1, "accel_g": [0, 0, 0.1]}]},
      "segments": [{"type": "static", "face_up": "+z", "duration_s": 10}]})");
    const auto v = run(sc);
    // after the ramp: 100 Hz, phase 2 pi (50 * 5 / 2 + 75 * 5 / 2 ... ) = exact cycles
    std::vector<double> tail;
    for (size_t k = 6000; k < 10000; k++) tail.push_back(v[k].m[0][2] - 4096.0);
    EXPECT_NEAR(std::abs(tone(tail, 1000, 100)), 409.6, 1.0);
    std::vector<double> head; // 50 Hz at the start (50.5 on average over the first 0.1 s)
    for (size_t k = 0; k < 100; k++) head.push_back(v[k].m[0][2] - 4096.0);
    EXPECT_NEAR(std::abs(tone(head, 1000, 50.5)), 409.6, 0.05 * 409.6);
    for (size_t k = 0; k < v.size(); k += 97) {
        const double t = double(k) / 1000.0;
        const double c = t < 5 ? 50 * t + 50 * t * t / (2 * 5) : 0.5 * (50 + 100) * 5 + 100 * (t - 5);
        ASSERT_NEAR(v[k].f.z(), kG + 0.1 * kG * std::sin(2 * kPi * c), 1e-6) << t;
    }
}

// Broadband: its rms per axis, its power inside its band, independent axes.
TEST(SimWorld, BroadbandHasItsRmsInsideItsBand)
{
    const auto sc = parse(kHead + R"("vibration": {"broadband": {"band_hz": [20, 300],
        "accel_g_rms": [0.05, 0.02, 0], "rate_dps_rms": [0, 0, 3], "tones": 64}},
      "segments": [{"type": "static", "face_up": "+z", "duration_s": 20}]})");
    const auto v = run(sc);
    auto rms = [](const std::vector<double> &x) {
        double s = 0;
        for (double y : x) s += y * y;
        return std::sqrt(s / double(x.size()));
    };
    EXPECT_NEAR(rms(column(v, 0, 0)), 0.05 * 4096, 0.03 * 0.05 * 4096);
    EXPECT_NEAR(rms(column(v, 0, 1)), 0.02 * 4096, 0.03 * 0.02 * 4096);
    EXPECT_NEAR(rms(column(v, 1, 2)), 3 * 16.4, 0.03 * 3 * 16.4);
    EXPECT_LT(rms(column(v, 0, 2)), 0.5); // z: only the rounding
    // power by DFT bins over 4 s (0.25 Hz bins): 99 % within [19, 301] Hz
    const std::vector<double> x0 = column(v, 0, 0);
    const std::vector<double> w(x0.begin(), x0.begin() + 4000);
    double in = 0, all = 0;
    for (int b = 1; b < 2000; b++) {
        const double f = b * 0.25;
        const double p = std::norm(tone(w, 1000, f));
        all += p;
        in += (f >= 19 && f <= 301) ? p : 0.0;
    }
    EXPECT_GT(in / all, 0.99);
    // the axes are independent (correlation of x and y near 0)
    const std::vector<double> x1 = column(v, 0, 1);
    double c = 0;
    for (size_t k = 0; k < x0.size(); k++) c += x0[k] * x1[k];
    EXPECT_LT(std::fabs(c / double(x0.size()) / (rms(x0) * rms(x1))), 0.05);
    // another seed, another realisation, the same rms
    const auto v2 = run(sc, 2);
    EXPECT_NE(v2[500].m[0][0], v[500].m[0][0]);
    EXPECT_NEAR(rms(column(v2, 0, 0)), 0.05 * 4096, 0.03 * 0.05 * 4096);
}

// Chip B's skew: under 0.1 g of vibration at 100 Hz along z, the accelerometer
// parity residual a0 - u0 . (ax, ay, az) has the amplitude
// 2 (A / sqrt 3) sin(pi f s) of two sines s apart; a drifting chip B sweeps s
// over a sample period (issue 13: about 0.2 m/s^2 for 0..1 ms).
TEST(SimWorld, ChipBSkewShowsAsTheParityResidualUnderVibration)
{
    const double A = 0.1 * kG, f = 100;
    auto resid = [](const std::vector<sim::sample_t> &v, size_t k0, size_t k1) {
        std::vector<double> r;
        const double s = 4096.0 / kG;
        for (size_t k = k0; k < k1; k++) {
            r.push_back((v[k].m[0][3] - (v[k].m[0][0] + v[k].m[0][1] + v[k].m[0][2]) / std::sqrt(3.0)) / s);
        }
        return r;
    };
    const std::string vib = R"("vibration": {"rpm": 6000, "harmonics": [{"order": 1, "accel_g": [0, 0, 0.1]}]},
      "segments": [{"type": "static", "face_up": "+z", "duration_s": 4}])";
    // synchronised (the default, or said): no residual beyond the rounding
    for (const char *smp : {"", R"("sampling": {"chip_b_sync": true}, )"}) {
        const auto v = run(parse(kHead + smp + vib + "}"));
        EXPECT_LT(std::abs(tone(resid(v, 0, 4000), 1000, f)), 0.002) << smp;
    }
    for (double s : {0.0002, 0.0005, 0.0009}) {
        const auto v = run(parse(kHead + R"("sampling": {"chip_b_sync": false, "chip_b_skew_s": )" +
                                 std::to_string(s) + "}, " + vib + "}"));
        const double want = 2 * A / std::sqrt(3.0) * std::sin(kPi * f * s);
        EXPECT_NEAR(std::abs(tone(resid(v, 0, 4000), 1000, f)), want, 0.005 * want + 0.002) << s;
    }
    // drifting: 250 ppm sweeps the skew over 1 ms in 4 s; each 0.2 s window's
    // amplitude follows the skew at its middle (the sawtooth, from 0.1 ms)
    const auto v = run(parse(kHead + R"("sampling": {"chip_b_sync": false, "chip_b_skew_s": 0.0001,
        "chip_b_drift_ppm": 250}, )" + vib + "}"));
    const double Tb = 0.001 / (1 + 250e-6);
    double mean_amp = 0;
    for (int w = 0; w < 20; w++) {
        const double tm = 0.2 * w + 0.1;
        const double skew = std::fmod(tm + 0.0001, Tb);
        const double want = 2 * A / std::sqrt(3.0) * std::sin(kPi * f * skew);
        const double got = std::abs(tone(resid(v, size_t(200 * w), size_t(200 * w + 200)), 1000, f));
        mean_amp += got / 20;
        if (std::fabs(skew - Tb) > 0.00006 && skew > 0.00006) { // away from the wrap
            EXPECT_NEAR(got, want, 0.06 * want + 0.01) << "window " << w << " skew " << skew;
        }
    }
    // the issue's figure: about 0.2 m/s^2 (the amplitude's mean over 0..1 ms:
    // 2 A / sqrt 3 * (1 - cos(pi f T)) / (pi f T) = 0.176)
    EXPECT_NEAR(mean_amp, 2 * A / std::sqrt(3.0) * (1 - std::cos(kPi * f * 0.001)) / (kPi * f * 0.001), 0.02);
}

// The anti-alias delay: each part type's output lags the truth by its delay,
// on the slow motion (a sine rotation, interpolated between samples) and on the
// vibration (closed form; 6020 rpm: not a divisor of the rate, so that the
// rounding to counts does not repeat with the tone and bias its phase); chip
// B the same.
// Chip B on chip A's clock, sampling chip_b_skew_us after it (issue 21,
// sins-board-emu's --chip-b-skew-us): its columns are the motion at t + s.
// Under the 100 Hz line the parity residual has the two sines' amplitude
// 2 (A / sqrt 3) sin(pi f |s|) and leads (s > 0) or lags the triad by a
// quarter period: its correlation with the triad's rate of change has the
// sign of s. On a turning board without vibration g0 is the rate at t + s
// (the motion held one sample ahead), the triad the rate at t.
TEST(SimWorld, ChipBSkewUsSamplesChipBThatLongAfterChipA)
{
    const double A = 0.1 * kG, f = 100;
    const std::string vib = R"("vibration": {"rpm": 6000, "harmonics": [{"order": 1, "accel_g": [0, 0, 0.1]}]},
      "segments": [{"type": "static", "face_up": "+z", "duration_s": 4}])";
    for (double us : {40.0, -30.0, 500.0}) {
        const auto v = run(parse(kHead + R"("sampling": {"chip_b_skew_us": )" + std::to_string(us) + "}, " + vib + "}"));
        const double sc = 4096.0 / kG;
        std::vector<double> r;
        double corr = 0.0;
        for (size_t k = 1; k < 4000; k++) {
            const double a = (v[k].m[0][0] + v[k].m[0][1] + v[k].m[0][2]) / std::sqrt(3.0);
            const double ap = (v[k - 1].m[0][0] + v[k - 1].m[0][1] + v[k - 1].m[0][2]) / std::sqrt(3.0);
            r.push_back((v[k].m[0][3] - a) / sc);
            corr += r.back() * (a - ap);
        }
        const double want = 2 * A / std::sqrt(3.0) * std::sin(kPi * f * std::fabs(us) * 1e-6);
        EXPECT_NEAR(std::abs(tone(r, 1000, f)), want, 0.005 * want + 0.002) << us;
        EXPECT_GT(corr * us, 0.0) << us;
    }
    const double amp = 100.0, fr = 5.0, us = 45.0;
    const auto v = run(parse(kHead + R"("sampling": {"chip_b_skew_us": 45}, "segments": [{"type": "sine",
        "amp_dps": [0, 0, 100], "freq_hz": 5, "duration_s": 1}]})"));
    const double sg = 16.4 * 180.0 / kPi;
    for (size_t k = 0; k < v.size(); k++) {
        const double t = double(k) / 1000.0;
        const double wz = amp * kPi / 180.0 * std::sin(2 * kPi * fr * t);
        const double wzb = amp * kPi / 180.0 * std::sin(2 * kPi * fr * (t + us * 1e-6));
        ASSERT_NEAR(v[k].m[1][2], sg * wz, 0.5 + 1e-9) << k;
        ASSERT_NEAR(v[k].m[1][3], sg * wzb / std::sqrt(3.0), 0.52) << k;
        ASSERT_NEAR(v[k].w.z(), wz, 1e-9) << k;
    }
}

TEST(SimWorld, AntiAliasDelayIsTheOutputsLagBehindTheTruth)
{
    const auto sc = parse(kHead + R"("sampling": {"accel_delay_s": 0.0008, "gyro_delay_s": 0.0023},
      "vibration": {"rpm": 6020, "harmonics": [{"order": 1, "accel_g": [0.1, 0, 0]}]},
      "segments": [{"type": "sine", "amp_dps": [0, 0, 100], "freq_hz": 5, "duration_s": 4}]})");
    const double kF = 6020.0 / 60.0; // 301 cycles in the 3 s
    // from 1 s on (before the start the delayed reading holds the first sample)
    auto from1 = [](std::vector<sim::sample_t> v) {
        v.erase(v.begin(), v.begin() + 1000);
        return v;
    };
    const auto v = from1(run(sc));
    std::vector<double> wz, fx;
    for (const auto &s : v) {
        wz.push_back(s.w.z());
        fx.push_back(s.f.x());
    }
    auto lag = [](const std::vector<double> &out, const std::vector<double> &truth, double f) {
        return std::arg(tone(truth, 1000, f) / tone(out, 1000, f)) / (2 * kPi * f);
    };
    EXPECT_NEAR(lag(column(v, 1, 2, false), wz, 5), 0.0023, 2e-6);
    EXPECT_NEAR(lag(column(v, 1, 3, false), wz, 5), 0.0023, 2e-6); // chip B, synchronised
    EXPECT_NEAR(lag(column(v, 0, 0, false), fx, kF), 0.0008, 2e-7);
    EXPECT_NEAR(lag(column(v, 0, 3, false), fx, kF), 0.0008, 2e-7);
    // without the delay: no lag
    const auto v0 = from1(run(parse(kHead + R"("vibration": {"rpm": 6020, "harmonics": [{"order": 1, "accel_g": [0.1, 0, 0]}]},
      "segments": [{"type": "sine", "amp_dps": [0, 0, 100], "freq_hz": 5, "duration_s": 4}]})")));
    EXPECT_NEAR(lag(column(v0, 1, 2, false), wz, 5), 0.0, 2e-6);
    EXPECT_NEAR(lag(column(v0, 0, 0, false), fx, kF), 0.0, 2e-7);
}

// Defaults: a sampling object with zero delays and synchronised chips, or a
// vibration with nothing in it, leaves every reading as without them.
TEST(SimWorld, DefaultsChangeNoReading)
{
    const std::string tail = R"("accel": {"all": {"noise_density": 70, "bias": 15, "bias_rw": 0.2}},
      "gyro": {"all": {"noise_density": 2.8, "bias_instability": 5}}, "board_radius_m": 0.02,
      "segments": [{"type": "flight", "duration_s": 2}]})";
    const auto a = run(parse(kHead + tail));
    for (const char *x : {R"("sampling": {"accel_delay_s": 0, "gyro_delay_s": 0, "chip_b_sync": true}, )",
                          R"("vibration": {}, )", R"("vibration": {"rpm": 6000, "harmonics": []}, )"}) {
        const auto b = run(parse(kHead + x + tail));
        ASSERT_EQ(a.size(), b.size());
        for (size_t k = 0; k < a.size(); k++) {
            for (int t = 0; t < 2; t++)
                for (int i = 0; i < 4; i++) ASSERT_EQ(a[k].m[t][i], b[k].m[t][i]) << x << " " << k;
            ASSERT_EQ(a[k].f, b[k].f);
        }
    }
}

TEST(SimWorld, BadWorldKeysAreRefusedWithTheirLine)
{
    const std::string seg = R"("segments": [{"type": "static", "face_up": "+z", "duration_s": 1}]})";
    struct B {
        const char *json, *want;
    } bad[] = {
        {R"("vibration": {"harmonics": [{"order": 1, "accel_g": [0, 0, 1]}]}, )", "missing field 'rpm'"},
        {R"("vibration": {"rpm": 6000, "harmonics": [{"order": 1, "accel": [0, 0, 1]}]}, )",
         "vibration.harmonics[0].accel: unknown key"},
        {R"("vibration": {"rpm": 6000, "rpm_end": 7000}, )", "missing field 'rpm_ramp_s'"},
        {R"("vibration": {"broadband": {"band_hz": [300, 20]}}, )", "not above its lower edge"},
        {R"("vibration": {"broadband": {"band_hz": [0, 20]}}, )", "band_hz[0]: must be a number in (0, 1e5]"},
        {R"("vibration": {"broadband": {"band_hz": [10, 20], "tones": 2.5}}, )", "tones: must be an integer"},
        {R"("sampling": {"chip_b_skew_s": 0.0002}, )", "needs \"chip_b_sync\": false"},
        {R"("sampling": {"chip_b_sync": false, "chip_b_skew_s": 0.001}, )", "below one sample period"},
        {R"("sampling": {"chip_b_sync": 0}, )", "must be true or false"},
        {R"("sampling": {"chip_b_skew_us": 1000}, )", "chip_b_skew_us: "},
        {R"("sampling": {"chip_b_sync": false, "chip_b_skew_us": 10}, )", "needs chip B on chip A's clock"},
        {R"("sampling": {"gyro_delay_s": 0.05}, )", "longer than 32 samples"},
    };
    for (const B &b : bad) {
        const std::string e = parse_err(kHead + b.json + seg);
        EXPECT_NE(e.find(b.want), std::string::npos) << b.json << " -> " << e;
        EXPECT_EQ(e.rfind("t.json:2: ", 0), 0u) << e;
    }
}
