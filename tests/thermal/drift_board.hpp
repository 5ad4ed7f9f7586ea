// The drifting board of issue 11 (tests/thermal/test_drift.cpp and
// bench_drift.cpp): the tests' sensor model with an ICM-42688-class thermal
// truth, the sites warming from -10 C to +55 C with their own time
// constants, the board turning and accelerating (or at rest), through the
// firmware's pipeline (pipe_step), faults optional.
#ifndef SINS_TESTS_DRIFT_BOARD_HPP
#define SINS_TESTS_DRIFT_BOARD_HPP

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "sensor_model.hpp"
#include "scenario.hpp"
#include "vibration.hpp"

extern "C" {
#include "sins/admit.h"
#include "sins/cal.h"
#include "sins/flags.h"
#include "sins/pipeline.h"
#include "sins/skew_cal.h"
}

namespace drift {


constexpr double kG = SINS_G_DEFAULT;
constexpr double kLsbG = 4096.0;   // counts per g (ICM-42688 at +-8 g)
constexpr double kLsbDps = 16.4;   // counts per deg/s (+-2000 deg/s)
constexpr int32_t kFs = 32767;
constexpr uint32_t kRate = 1000u;
constexpr double kNoiseA = 4.5;    // accel noise, counts (~1.1 mg)
constexpr double kNoiseG = 0.75;   // gyro noise, counts (~0.046 deg/s)

inline double poly(const double c[CAL_POLY_MAX], int deg, double dt)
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
inline cal_thermal_t truth_model(std::mt19937_64 &rng, double bias_per_c, double scale_per_c)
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

// The world of a realistic board (issue 11 item 6): vibration (sins-sim's
// engine, docs/scenario.md "Vibration"), bias instability, and chip B (the
// diagonal sensors) on its own clock. Off by default: the flight as before.
struct World {
    std::string vibration; // a sins-scenario/1 "vibration" object; empty: none
    bool unsync = false;   // chip B's own clock (docs/scenario.md "Sampling")
    double skew0_s = 0.0002, drift_ppm = 20.0;
    double skew_s = 0.0;   // chip B on chip A's clock, sampling this long after chip A (issue 21)
    double bi[2] = {0.0, 0.0}; // bias instability: a Gauss-Markov of this sigma (counts), 300 s
};

// An engine of 6000 rpm drifting to 6600 over 1000 s (0.1 g at the
// fundamental on the vertical, 0.05 g across, 0.5 deg/s; the second order
// half that), and broadband 20-400 Hz (0.03 g, 0.2 deg/s rms per axis);
// bias instability of an ICM-42688-class part: 40 ug, 10 deg/h.
inline World realistic_world(bool unsync = false)
{
    World w;
    w.vibration = R"({"rpm": 6000, "rpm_end": 6600, "rpm_ramp_s": 1000, "harmonics": [
        {"order": 1, "accel_g": [0.05, 0.05, 0.1], "rate_dps": [0.5, 0.5, 0.3]},
        {"order": 2, "accel_g": [0.02, 0.02, 0.05], "rate_dps": [0.2, 0.2, 0.2], "phase_deg": 40}],
      "broadband": {"band_hz": [20, 400], "accel_g_rms": [0.03, 0.03, 0.03], "rate_dps_rms": [0.2, 0.2, 0.2],
                    "tones": 16}})";
    w.unsync = unsync;
    if (!unsync) w.drift_ppm = 0.0; // grid 1 is chip B on chip A's clock (a skew)
    w.bi[0] = 40e-6 * kLsbG;
    w.bi[1] = 10.0 / 3600.0 * kLsbDps;
    return w;
}

struct Flight {
    sins_cal_t truth{};  // what makes the counts (with its thermal model)
    sins_cal_t given{};  // what the pipeline is given
    cal_board_t board{};
    bool board_ok = false;
    pipe_cfg_t pc{};
    pipe_state_t ps{};
    std::mt19937_64 rng;

    explicit Flight(uint64_t seed) : rng(seed)
    {
        board_ok = cal_board_init(&board, kRate, kLsbG, kLsbDps, kG, kFs, kFs, 15u, 15u) == 0;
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

    World world;
    sim::scenario_t wsc; // the vibration, read by sins-sim's reader
    sim::vib_engine vib;
    double gm[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
    std::mt19937_64 wrng{12345};
    std::function<void(const sins_output_t &)> hook; // each sample's output (tests' diagnostics)

    // Give the board its world (before fly); false if the vibration is refused.
    bool set_world(const World &w)
    {
        world = w;
        wrng.seed(rng());
        std::normal_distribution<double> nd(0.0, 1.0);
        for (int qi = 0; qi < 2; qi++)
            for (int j = 0; j < 4; j++) gm[qi][j] = w.bi[qi] * nd(wrng);
        if (w.vibration.empty()) return true;
        const std::string js = R"({"format": "sins-scenario/1", "rate_hz": 1000, "vibration": )" + w.vibration +
                               R"(, "segments": [{"type": "static", "face_up": "+z", "duration_s": 1}]})";
        std::string err;
        if (!sim::scenario_parse(js.data(), js.size(), "world", wsc, err)) return false;
        const double zero[3] = {0.0, 0.0, 0.0};
        vib.init(wsc, rng(), 1e-3 / (1.0 + w.drift_ppm * 1e-6), zero);
        return true;
    }

    int32_t load()
    {
        if (!board_ok) return -SINS_EINVAL;
        const int32_t rc = cal_admit(&given, &board, nullptr);
        return rc < 0 ? rc : pipe_build(&given, &board, &pc, &ps);
    }

    // Site j's temperature at t: -10 C warming to +55 C, time constant
    // 150 s + 40 s per site (the sites lag one another).
    static double temp(int j, double t) { return 55.0 - 65.0 * std::exp(-t / (150.0 + 40.0 * j)); }
};

// The noise model a calibrated board carries (sins-calib --method noise:
// sins-cal/1 "allan"): white noise N and the world's bias instability B per
// sensor, SI units, so that the FDI allows for the bias wander (docs/fdi.md
// "Bias wander"); without it a bias instability is a fault to the CUSUM.
inline void with_noise_model(Flight &f)
{
    for (int qi = 0; qi < 2; qi++) {
        cal_quad_t &q = qi ? f.given.gyro : f.given.accel;
        q.has_allan = true;
        for (int j = 0; j < 4; j++) {
            q.allan.white[j] = (qi ? kNoiseG : kNoiseA) / q.scale[j] * std::sqrt(1.0 / kRate);
            q.allan.bias_instability[j] = f.world.bi[qi] / q.scale[j];
            q.allan.random_walk[j] = 0.0;
        }
    }
}

// A model that is not exact: each bias coefficient off by up to 10 % of the
// truth's (what a fit may leave), that error's RMS over -10..55 C as the fit
// residual (the floor).
inline void perturb_model(Flight &f)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (cal_quad_t *q : {&f.given.accel, &f.given.gyro}) {
        for (int j = 0; j < 4; j++) {
            double e[CAL_POLY_MAX] = {0, 0, 0}, emax = 0.0;
            for (int k = 0; k < int(CAL_POLY_MAX); k++) {
                e[k] = 0.1 * u(f.rng) * q->thermal.bias_poly[j][k];
                q->thermal.bias_poly[j][k] += e[k];
            }
            for (double T = -10.0; T <= 55.0; T += 1.0) emax = std::fmax(emax, std::fabs(poly(e, 2, T - 25.0)));
            q->thermal.resid[j] = emax / std::sqrt(3.0); // RMS of a uniform error of that bound
        }
    }
}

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
inline Result fly(Flight &f, long n, const Fault &fault, bool still = false)
{
    const double we = 7.292115e-5 * std::cos(SINS_PI / 4.0);
    std::normal_distribution<double> nd(0.0, 1.0);
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity(); // body to navigation
    const double dt = 1.0 / kRate;
    Result r;
    auto rate_at = [still, we](double t) {
        return still ? Eigen::Vector3d(0.0, we, we)
                     : Eigen::Vector3d(0.5 * std::sin(0.7 * t), 0.4 * std::sin(0.43 * t + 1.0),
                                       0.3 * std::sin(0.29 * t + 2.0));
    };
    auto acc_at = [still](double t) {
        return still ? Eigen::Vector3d(Eigen::Vector3d::Zero())
                     : Eigen::Vector3d(3.0 * std::sin(0.2 * t), 2.0 * std::sin(0.13 * t + 0.5), 1.5 * std::sin(0.37 * t));
    };
    const bool vib = !f.world.vibration.empty();
    const double tb_period = 1e-3 / (1.0 + f.world.drift_ppm * 1e-6);
    const double gm_a = std::exp(-dt / 300.0), gm_c = std::sqrt(1.0 - gm_a * gm_a);
    for (long k = 0; k < n; k++) {
        const double t = double(k) * dt;
        const Eigen::Vector3d w = rate_at(t);
        const Eigen::Vector3d an = acc_at(t);
        const Eigen::Vector3d fb = q.conjugate() * (an + Eigen::Vector3d(0.0, 0.0, kG));
        // the motion each chip sees (chip B: the diagonal sensors), with the vibration
        Eigen::Vector3d fc[2] = {fb, fb}, wc[2] = {w, w};
        if (f.world.unsync) { // chip B's latest sample at or before t
            const double j = std::floor((t + f.world.skew0_s) / tb_period + 1e-9);
            const double tb = j * tb_period - f.world.skew0_s;
            wc[1] = rate_at(tb);
            const Eigen::Quaterniond qb = q * Eigen::Quaterniond(Eigen::AngleAxisd(-w.norm() * (t - tb),
                                                                                     w.norm() > 0 ? w.normalized() : Eigen::Vector3d::UnitX()));
            fc[1] = qb.conjugate() * (acc_at(tb) + Eigen::Vector3d(0.0, 0.0, kG));
            if (vib) f.vib.set_grid(1, int64_t(j), tb);
        } else if (f.world.skew_s != 0.0) { // chip B samples skew_s after chip A, same clock
            const double tb = t + f.world.skew_s;
            wc[1] = rate_at(tb);
            const Eigen::Quaterniond qb = q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * f.world.skew_s,
                                                                                     w.norm() > 0 ? w.normalized() : Eigen::Vector3d::UnitX()));
            fc[1] = qb.conjugate() * (acc_at(tb) + Eigen::Vector3d(0.0, 0.0, kG));
            if (vib) f.vib.set_grid(1, k, tb);
        }
        if (vib) {
            f.vib.set_grid(0, k, t);
            for (int c = 0; c < 2; c++) {
                sim::vib_at_t v;
                f.vib.eval((f.world.unsync || f.world.skew_s != 0.0) ? c : 0, 0, v);
                const double a = v.th.norm();
                const Eigen::Quaterniond qt = a > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(a, v.th / a))
                                                    : Eigen::Quaterniond::Identity();
                fc[c] = qt.conjugate() * fc[c] + v.a;
                wc[c] += v.w;
            }
        }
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
                const int chip = j == 3 ? 1 : 0;
                double m = s * sensor_model::axis(c, j).dot(qi == 0 ? fc[chip] : wc[chip]) + b + sig * nd(f.rng);
                if (f.world.bi[qi] > 0.0) {
                    m += f.gm[qi][j];
                    f.gm[qi][j] = gm_a * f.gm[qi][j] + gm_c * f.world.bi[qi] * nd(f.wrng);
                }
                if (fault.quad == qi && fault.sensor == j && k >= fault.at) {
                    m += fault.sigmas * c.noise[j];
                }
                (qi == 0 ? in.raw_a : in.raw_g)[j] = sensor_model::quantise(m, kFs);
            }
        }
        sins_output_t out{};
        pipe_step(&f.pc, &f.ps, &in, &out);
        skew_idle(&f.pc.skew, &f.ps.skew); // between samples, as app_idle
        if (f.hook) f.hook(out);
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

} // namespace drift

#endif
