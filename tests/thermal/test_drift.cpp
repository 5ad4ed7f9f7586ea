// A board that drifts (issue 11, targets "a warming, manoeuvring flight"):
// the counts come from the tests' sensor model with a thermal truth of the
// ICM-42688 class (accel bias ~0.15 mg/C and scale ~50 ppm/C, gyro bias
// ~0.005 deg/s/C, each sensor its own sign and curvature), the sites
// warming from -10 C to +55 C with their own time constants, the board
// turning and accelerating all the time. The firmware's pipeline (pipe_step)
// runs it three ways: with the calibration that has no thermal model (the
// issue measured 75 % of samples in alarm), with the exact thermal model
// (no alarm, no isolation), and with the model and a fault (a 25-sigma step
// flagged on its first sample and isolated; a 2-sigma step within 200
// samples). The thermal truth is not the calibration the pipeline is given
// in the first run, and in the last the model is the fitted-like truth
// plus a perturbation of its own (what a fit leaves), with that residual as
// the floor.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "sensor_model.hpp"

extern "C" {
#include "sins/admit.h"
#include "sins/cal.h"
#include "sins/flags.h"
#include "sins/pipeline.h"
}

namespace {

constexpr double kG = SINS_G_DEFAULT;
constexpr double kLsbG = 4096.0;   // counts per g (ICM-42688 at +-8 g)
constexpr double kLsbDps = 16.4;   // counts per deg/s (+-2000 deg/s)
constexpr int32_t kFs = 32767;
constexpr uint32_t kRate = 1000u;
constexpr double kNoiseA = 4.5;    // accel noise, counts (~1.1 mg)
constexpr double kNoiseG = 0.75;   // gyro noise, counts (~0.046 deg/s)

double poly(const double c[CAL_POLY_MAX], int deg, double dt)
{
    double v = 0.0, p = dt;
    for (int k = 0; k < deg; k++) {
        v += c[k] * p;
        p *= dt;
    }
    return v;
}

// The thermal truth of one quad: per sensor a slope of the given size with a
// random sign and +-30 %, a curvature, and (accel) the scale change.
cal_thermal_t truth_model(std::mt19937_64 &rng, double bias_per_c, double scale_per_c)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    cal_thermal_t t{};
    t.t_ref_c = 25.0;
    t.t_min_c = -20.0;
    t.t_max_c = 70.0;
    for (int j = 0; j < 4; j++) {
        const double sgn = u(rng) < 0 ? -1.0 : 1.0;
        t.bias_deg[j] = 2;
        t.bias_poly[j][0] = sgn * bias_per_c * (1.0 + 0.3 * u(rng));
        t.bias_poly[j][1] = bias_per_c * 0.01 * u(rng);
        t.scale_deg[j] = scale_per_c > 0 ? 2 : 0;
        t.scale_poly[j][0] = scale_per_c * (1.0 + 0.3 * u(rng)) * (u(rng) < 0 ? -1.0 : 1.0);
        t.scale_poly[j][1] = scale_per_c * 0.01 * u(rng);
    }
    return t;
}

struct Flight {
    sins_cal_t truth{};  // what makes the counts (with its thermal model)
    sins_cal_t given{};  // what the pipeline is given
    cal_board_t board{};
    pipe_cfg_t pc{};
    pipe_state_t ps{};
    std::mt19937_64 rng;

    explicit Flight(uint64_t seed) : rng(seed)
    {
        EXPECT_EQ(cal_board_init(&board, kRate, kLsbG, kLsbDps, kG, kFs, kFs, 15u, 15u), 0);
        truth.g_mps2 = kG;
        truth.has_accel = truth.has_gyro = true;
        const double sa = board.accel.scale_nom, sg = board.gyro.scale_nom;
        truth.accel = sensor_model::random_quad(rng, sa, 50.0, 0.01, 0.02).to_cal();
        truth.gyro = sensor_model::random_quad(rng, sg, 10.0, 0.01, 0.02).to_cal();
        for (int j = 0; j < 4; j++) {
            truth.accel.noise[j] = std::sqrt(kNoiseA * kNoiseA + 1.0 / 12.0);
            truth.gyro.noise[j] = std::sqrt(kNoiseG * kNoiseG + 1.0 / 12.0);
        }
        truth.accel.has_noise = truth.gyro.has_noise = true;
        truth.accel.has_thermal = truth.gyro.has_thermal = true;
        // 0.15 mg/C in counts, 50 ppm/C; 0.005 deg/s/C in counts, 20 ppm/C
        truth.accel.thermal = truth_model(rng, 0.15e-3 * kLsbG, 50e-6);
        truth.gyro.thermal = truth_model(rng, 0.005 * kLsbDps, 20e-6);
        given = truth;
    }

    int32_t load()
    {
        const int32_t rc = cal_admit(&given, &board, nullptr);
        return rc < 0 ? rc : pipe_build(&given, &board, &pc, &ps);
    }

    // Site j's temperature at t: -10 C warming to +55 C, time constant
    // 150 s + 40 s per site (the sites lag one another).
    static double temp(int j, double t) { return 55.0 - 65.0 * std::exp(-t / (150.0 + 40.0 * j)); }
};

struct Fault {
    int quad = -1;  // FDI_ACCEL or FDI_GYRO; -1: none
    int sensor = 0;
    double sigmas = 0.0;
    long at = 0;    // first faulty sample
};

struct Result {
    long samples = 0;
    long parity[2] = {0, 0};  // samples with the parity flag
    uint32_t episodes[2] = {0, 0};
    long isolated[2] = {0, 0}; // samples with any sensor isolated
    long first_flag = -1;      // first sample at or after the fault with the quad's parity flag
    int iso_sensor = -1;       // the sensor isolated first after the fault
};

// n samples of the flight (the board turning at up to ~0.5 rad/s and
// accelerating at up to ~3 m/s^2), or of the board at rest (level, the
// Earth's rate at 45 deg latitude), fault optional.
Result fly(Flight &f, long n, const Fault &fault, bool still = false)
{
    const double we = 7.292115e-5 * std::cos(SINS_PI / 4.0);
    std::normal_distribution<double> nd(0.0, 1.0);
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity(); // body to navigation
    const double dt = 1.0 / kRate;
    Result r;
    for (long k = 0; k < n; k++) {
        const double t = double(k) * dt;
        const Eigen::Vector3d w = still ? Eigen::Vector3d(0.0, we, we)
                                        : Eigen::Vector3d(0.5 * std::sin(0.7 * t), 0.4 * std::sin(0.43 * t + 1.0),
                                                          0.3 * std::sin(0.29 * t + 2.0));
        const Eigen::Vector3d an = still ? Eigen::Vector3d::Zero()
                                         : Eigen::Vector3d(3.0 * std::sin(0.2 * t), 2.0 * std::sin(0.13 * t + 0.5),
                                                           1.5 * std::sin(0.37 * t));
        const Eigen::Vector3d fb = q.conjugate() * (an + Eigen::Vector3d(0.0, 0.0, kG));
        pipe_in_t in{};
        double T[4];
        for (int j = 0; j < 4; j++) {
            T[j] = Flight::temp(j, t);
            in.temp_cdeg[j] = int32_t(std::lround(T[j] * 100.0));
        }
        in.temp_ok = 15u;
        for (int qi = 0; qi < 2; qi++) {
            const cal_quad_t &c = qi == 0 ? f.truth.accel : f.truth.gyro;
            const double sig = qi == 0 ? kNoiseA : kNoiseG;
            for (int j = 0; j < 4; j++) {
                const double d = T[j] - c.thermal.t_ref_c;
                const double s = c.scale[j] * (1.0 + poly(c.thermal.scale_poly[j], c.thermal.scale_deg[j], d));
                const double b = c.bias[j] + poly(c.thermal.bias_poly[j], c.thermal.bias_deg[j], d);
                double m = s * sensor_model::axis(c, j).dot(qi == 0 ? fb : w) + b + sig * nd(f.rng);
                if (fault.quad == qi && fault.sensor == j && k >= fault.at) {
                    m += fault.sigmas * c.noise[j];
                }
                (qi == 0 ? in.raw_a : in.raw_g)[j] = sensor_model::quantise(m, kFs);
            }
        }
        sins_output_t out{};
        pipe_step(&f.pc, &f.ps, &in, &out);
        r.samples++;
        const uint32_t pf[2] = {SINS_F_ACCEL_PARITY, SINS_F_GYRO_PARITY};
        const uint32_t sh[2] = {SINS_F_ACCEL_ISO_SHIFT, SINS_F_GYRO_ISO_SHIFT};
        for (int qi = 0; qi < 2; qi++) {
            r.parity[qi] += (out.flags & pf[qi]) != 0u;
            const uint32_t iso = (out.flags >> sh[qi]) & 15u;
            r.isolated[qi] += iso != 0u;
            if (fault.quad == qi && k >= fault.at) {
                if (r.first_flag < 0 && (out.flags & pf[qi]) != 0u) r.first_flag = k - fault.at;
                if (r.iso_sensor < 0 && iso != 0u) r.iso_sensor = __builtin_ctz(iso);
            }
        }
        // attitude: q <- q exp(w dt / 2)
        const double a = w.norm() * dt;
        if (!still && a > 0) q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(a, w.normalized()))).normalized();
    }
    for (int qi = 0; qi < 2; qi++) r.episodes[qi] = f.ps.fdi.st.q[qi].alarms;
    return r;
}

} // namespace

// The flight of the issue, 1000 s at 1 kHz warming -10 -> +55 C: without the
// thermal model most samples are in alarm (the issue: 75 %); with the exact
// model none is and nothing is isolated (target: at most one episode).
TEST(Drift, WarmingFlightAlarmsWithoutCompensationAndNotWithIt)
{
    const long n = 1000L * kRate;
    Flight raw(21);
    raw.given.accel.has_thermal = raw.given.gyro.has_thermal = false;
    ASSERT_EQ(raw.load(), 0);
    const Result a = fly(raw, n, Fault{});
    const double fa = double(a.parity[0]) / double(n), fg = double(a.parity[1]) / double(n);
    std::printf("without the model: parity accel %.1f %% (%u episodes), gyro %.1f %% (%u episodes)\n", 100 * fa,
                a.episodes[0], 100 * fg, a.episodes[1]);
    EXPECT_GT(std::fmax(fa, fg), 0.5) << "the drift must matter, or this test proves nothing";

    Flight comp(21);
    ASSERT_EQ(comp.load(), 0);
    ASSERT_TRUE(comp.pc.therm.on);
    const Result b = fly(comp, n, Fault{});
    std::printf("with the model: parity accel %ld samples (%u episodes), gyro %ld (%u), isolated %ld %ld\n",
                b.parity[0], b.episodes[0], b.parity[1], b.episodes[1], b.isolated[0], b.isolated[1]);
    EXPECT_LE(b.episodes[0] + b.episodes[1], 1u);
    EXPECT_EQ(b.isolated[0] + b.isolated[1], 0);
}

// A model that is not exact (each coefficient off by up to 10 % of the
// truth's: what a fit may leave) with that error's size as the fit
// residual (the floor): still no more than one episode, no isolation.
TEST(Drift, ImperfectModelWithItsResidualHolds)
{
    const long n = 400L * kRate;
    Flight f(22);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (cal_quad_t *q : {&f.given.accel, &f.given.gyro}) {
        for (int j = 0; j < 4; j++) {
            double emax = 0.0;
            double e[CAL_POLY_MAX];
            for (int k = 0; k < int(CAL_POLY_MAX); k++) {
                e[k] = 0.1 * u(f.rng) * q->thermal.bias_poly[j][k];
                q->thermal.bias_poly[j][k] += e[k];
            }
            for (double T = -10.0; T <= 55.0; T += 1.0) emax = std::fmax(emax, std::fabs(poly(e, 2, T - 25.0)));
            q->thermal.resid[j] = emax / std::sqrt(3.0); // RMS of a uniform error of that bound
        }
    }
    ASSERT_EQ(f.load(), 0);
    const Result b = fly(f, n, Fault{});
    std::printf("imperfect model: parity accel %ld samples (%u episodes), gyro %ld (%u)\n", b.parity[0],
                b.episodes[0], b.parity[1], b.episodes[1]);
    EXPECT_LE(b.episodes[0] + b.episodes[1], 1u);
    EXPECT_EQ(b.isolated[0] + b.isolated[1], 0);
}

// Faults on the compensated warming flight: a 25-sigma step flagged on its
// first sample, for each quad and each sensor; a 2-sigma step within 200
// samples. (Bias steps are isolated by the gravity and Earth-rate tests on
// quasi-static blocks, docs/fdi.md: in the manoeuvring flight a step is
// detected and the output not trusted; isolation is the next test's.)
TEST(Drift, FaultsOnTheWarmingFlightAreFound)
{
    for (int qi = 0; qi < 2; qi++) {
        for (int j = 0; j < 4; j++) {
            Flight f(30 + uint64_t(4 * qi + j));
            ASSERT_EQ(f.load(), 0);
            Fault fl{qi, j, (j & 1) ? 25.0 : -25.0, 60L * kRate + 137L * j};
            const Result r = fly(f, fl.at + 2000, fl);
            EXPECT_EQ(r.first_flag, 0) << "quad " << qi << " sensor " << j;
        }
    }
    for (int qi = 0; qi < 2; qi++) {
        int found = 0, trials = 0;
        for (int j = 0; j < 3; j++) {
            Flight f(50 + uint64_t(4 * qi + j));
            ASSERT_EQ(f.load(), 0);
            Fault fl{qi, j, (j & 1) ? 2.0 : -2.0, 90L * kRate + 311L * j};
            const Result r = fly(f, fl.at + 400, fl);
            trials++;
            found += r.first_flag >= 0 && r.first_flag <= 200;
            std::printf("2-sigma step quad %d sensor %d: flagged after %ld samples\n", qi, j, r.first_flag);
        }
        EXPECT_EQ(found, trials) << "quad " << qi;
    }
}

// The board at rest while it warms, compensated: no alarm for 300 s; a
// 25-sigma bias step on any sensor is flagged on its first sample and
// isolated to that very sensor by the gravity test (accel, with the floors)
// or the Earth-rate test (gyro).
TEST(Drift, StepOnTheWarmingBoardAtRestIsIsolated)
{
    Flight f0(40);
    ASSERT_EQ(f0.load(), 0);
    const Result q = fly(f0, 300L * kRate, Fault{}, true);
    EXPECT_EQ(q.episodes[0] + q.episodes[1], 0u);
    EXPECT_EQ(q.isolated[0] + q.isolated[1], 0);
    for (int qi = 0; qi < 2; qi++) {
        for (int j = 0; j < 4; j++) {
            Flight f(60 + uint64_t(4 * qi + j));
            ASSERT_EQ(f.load(), 0);
            Fault fl{qi, j, (j & 1) ? 25.0 : -25.0, 40L * kRate + 137L * j};
            const Result r = fly(f, fl.at + 5000, fl, true);
            EXPECT_EQ(r.first_flag, 0) << "quad " << qi << " sensor " << j;
            EXPECT_EQ(r.iso_sensor, j) << "quad " << qi << " sensor " << j;
        }
    }
}
