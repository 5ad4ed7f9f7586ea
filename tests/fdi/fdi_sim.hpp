// fdi_sim.hpp - a small synthetic board for the FDI tests and benchmark:
// raw counts from the tests' one sensor model (tests/lib/sensor_model.hpp:
// m = s u.f_i + b + noise, rounded, clipped; the truth is the calibration
// loaded unless Board::truth says otherwise), a static or rotating board
// with lever arms, faults injected on one sensor; each sample goes through
// the firmware's own per-sample pipeline (pipe_step, as app_step), with the
// configuration the admission builds (cal_admit, pipe_build).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "sensor_model.hpp"

extern "C" {
#include "sins/admit.h"
#include "sins/cal.h"
#include "sins/fdi.h"
#include "sins/fdi_cal.h"
#include "sins/flags.h"
#include "sins/pipeline.h"
#include "sins/quad.h"
}

namespace fdisim {

using V3 = std::array<double, 3>;
inline double dot(const V3 &a, const V3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V3 cross(const V3 &a, const V3 &b)
{
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline V3 add(const V3 &a, const V3 &b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline V3 mul(const V3 &a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double norm(const V3 &a) { return std::sqrt(dot(a, a)); }
inline V3 unit(const V3 &a) { return mul(a, 1.0 / norm(a)); }

// Rodrigues: rotate v by angle |t| about t.
inline V3 rotate(const V3 &v, const V3 &t)
{
    const double a = norm(t);
    if (a < 1e-15) return v;
    const V3 k = mul(t, 1.0 / a);
    return add(add(mul(v, std::cos(a)), mul(cross(k, v), std::sin(a))),
               mul(k, dot(k, v) * (1.0 - std::cos(a))));
}

enum FaultType { F_NONE, F_STEP, F_DRIFT, F_STUCK, F_ZERO, F_RAIL, F_NOISY, F_MISSING };

struct Fault {
    FaultType type = F_NONE;
    int quad = 0;      // FDI_ACCEL / FDI_GYRO
    int sensor = 0;    // 0..3
    double size = 0;   // counts (step), counts per second (drift), noise factor (noisy)
    int64_t start = 0; // sample index
    int64_t end = INT64_MAX; // first healthy sample again
    int32_t held = 0;
};

constexpr double kG = SINS_G_DEFAULT;
const double kSa = cal_scale_nom_accel(4096.0, kG); // accel counts per m/s^2
const double kSg = cal_scale_nom_gyro(16.4);        // gyro counts per rad/s
constexpr double kNa = 3.4;                                // accel noise, counts (ICM-42688 class)
constexpr double kNg = 1.0;                                // gyro noise, counts
constexpr double kR = 0.02;                                // lever arm, m
constexpr int32_t kFs = 32767;

struct Board {
    sins_cal_t cal{};              // the calibration loaded
    const sins_cal_t *truth = nullptr; // the board's own, when it differs from cal
    cal_board_t board{};
    pipe_cfg_t pc{};   // the pipeline configuration in force
    pipe_state_t ps{}; // and its state
    std::mt19937_64 rng;
    std::normal_distribution<double> nd{0.0, 1.0};
    uint32_t rate = 1000;
    int64_t n = 0;        // sample index
    uint64_t t_us = 0;
    // motion
    bool rotating = false;
    double wmax = 10.0;
    std::array<double, 3> fr{}, ph{};
    V3 up{0, 0, kG};      // specific force at rest in body axes
    V3 w{}, wdot{};
    V3 earth{};
    Fault fault;
    Fault fault2; // a second fault: F_ZERO or F_RAIL only
    // single-sample outliers (sorted by n): `size` counts added to one count
    struct Spike {
        int64_t n;
        int quad, sensor;
        double size;
    };
    std::vector<Spike> spikes;
    size_t spike_i = 0;
    // Thermal truth (off unless `thermal`): sensor j of each quad reads
    // tb[q][j][0] dT + tb[q][j][1] dT^2 counts more, dT = its die temperature
    // - 25 C; the die follows site j's temperature site_c(j, t) (what the
    // pipeline is given, pipe_in_t temp_cdeg) with a first-order lag of
    // die_lag_s seconds, which no fit is told of.
    bool thermal = false;
    double tb[2][4][2] = {};
    double die_lag_s = 0.0;
    double (*site_c)(int j, double t) = nullptr;
    double die_c[4] = {0, 0, 0, 0};
    bool die_init = false;
    int32_t last_raw[2][4] = {};
    // white noise of each sensor before rounding, counts ([quad][sensor]);
    // equal in counts unless equal_si_noise()
    double nc[2][4] = {{kNa, kNa, kNa, kNa}, {kNg, kNg, kNg, kNg}};
    // last sample
    sins_output_t out{};
    uint32_t flags = 0;
    V3 f_true{}, w_true{};

    explicit Board(uint64_t seed, bool with_pos = true, double mis_rad = 0.005) : rng(seed)
    {
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        cal.g_mps2 = kG;
        cal.has_accel = cal.has_gyro = true;
        make_quad(cal.accel, kSa, kNa, mis_rad, 60.0, u);
        make_quad(cal.gyro, kSg, kNg, mis_rad, 20.0, u);
        if (with_pos) {
            cal.accel.has_pos = true;
            for (int j = 0; j < 4; j++)
                for (int a = 0; a < 3; a++)
                    cal.accel.pos_m[j][a] = (j == 3 || j == a) ? kR : 0.0;
        }
        if (cal_board_init(&board, rate, 4096.0, 16.4, kG, kFs, kFs, 15u, 15u) < 0 || load() < 0)
            std::abort();
        set_attitude(unit({u(rng), u(rng), u(rng)}));
        earth = mul(unit({u(rng), u(rng), u(rng)}), 7.292115e-5);
        for (int a = 0; a < 3; a++) {
            fr[a] = 0.2 + 0.8 * (0.5 + 0.5 * u(rng));
            ph[a] = 3.14159 * u(rng);
        }
    }

    template <class U> void make_quad(cal_quad_t &q, double s, double noise, double mis, double b, U &u)
    {
        V3 ax[4];
        for (int i = 0; i < 4; i++) {
            V3 e = (i < 3) ? V3{double(i == 0), double(i == 1), double(i == 2)} : unit({1, 1, 1});
            ax[i] = unit(add(e, {mis * u(rng), mis * u(rng), mis * u(rng)}));
        }
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) q.K[i][j] = ax[i][j];
        for (int j = 0; j < 3; j++) q.Kp[j] = ax[3][j];
        double inv[3][3];
        cal_inv3(q.K, inv);
        for (int j = 0; j < 3; j++) q.K0[j] = q.Kp[0] * inv[0][j] + q.Kp[1] * inv[1][j] + q.Kp[2] * inv[2][j];
        for (int j = 0; j < 4; j++) {
            q.scale[j] = s * (1.0 + 0.02 * u(rng));
            q.bias[j] = b * u(rng);
            // what a calibration measures from still data: noise and rounding
            q.noise[j] = std::sqrt(noise * noise + 1.0 / 12.0);
        }
        q.has_noise = true;
        q.has_pos = false;
    }

    // Admit cal and put it in force (a new configuration, state reset), as
    // app_load_cal does. 0 or the admission's error.
    int32_t load() { return load(cal); }

    // Put another calibration in force (the truth that makes the counts
    // stays cal): 0 or the admission's error.
    int32_t load(const sins_cal_t &c)
    {
        const int32_t rc = cal_admit(&c, &board, nullptr);
        return rc < 0 ? rc : pipe_build(&c, &board, &pc, &ps);
    }

    // Equal noise in SI units (the premise of the detection targets, docs/fdi.md
    // section 1): each sensor's noise in counts in proportion to its scale (the
    // quad's mean scale keeps kNa / kNg), the calibration's noise to match; loads.
    int32_t equal_si_noise()
    {
        for (int qd = 0; qd < 2; qd++) {
            cal_quad_t &q = qd == 0 ? cal.accel : cal.gyro;
            const double m = (q.scale[0] + q.scale[1] + q.scale[2] + q.scale[3]) / 4.0;
            for (int j = 0; j < 4; j++) {
                nc[qd][j] = (qd == 0 ? kNa : kNg) * q.scale[j] / m;
                q.noise[j] = std::sqrt(nc[qd][j] * nc[qd][j] + 1.0 / 12.0);
            }
        }
        return load();
    }

    // The board's true noise `ratio` times what its calibration states
    // (noise per sample, rounding included: the white noise before rounding
    // set so that sqrt(nc^2 + 1/12) = ratio * noise); the calibration stays.
    void noise_over_cal(double ratio)
    {
        for (int qd = 0; qd < 2; qd++)
            for (int j = 0; j < 4; j++) {
                const double t = ratio * sigma_cal(qd, j);
                nc[qd][j] = std::sqrt(t * t - 1.0 / 12.0);
            }
    }

    void set_attitude(const V3 &dir) { up = mul(unit(dir), kG); }

    static Eigen::Vector3d ev(const V3 &v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

    // The true reading: the board's true calibration is *truth, or cal (the
    // one loaded) when truth is null.
    double sensor_true(int quad, int j) const
    {
        const sins_cal_t &t = truth != nullptr ? *truth : cal;
        return quad == FDI_GYRO ? sensor_model::gyro(t.gyro, j, ev(w))
                                : sensor_model::accel(t.accel, j, ev(up), ev(w), ev(wdot));
    }

    void motion()
    {
        const double t = double(n) / rate;
        const double dt = 1.0 / rate;
        if (rotating) {
            const double W = wmax / std::sqrt(3.0);
            for (int a = 0; a < 3; a++) {
                const double om = 2.0 * SINS_PI * fr[a];
                w[a] = W * std::sin(om * t + ph[a]);
                wdot[a] = W * om * std::cos(om * t + ph[a]);
            }
            w = add(w, earth);
        } else {
            w = earth;
            wdot = {0, 0, 0};
        }
        w_true = w;
        // gravity seen in the body turns the other way: up' = -w x up
        up = rotate(up, mul(w, -dt));
        f_true = up; // the specific force at the origin this sample

    }

    // One sample: returns the flags.
    uint32_t step()
    {
        motion();
        double site[4] = {25, 25, 25, 25};
        if (thermal) {
            const double t = double(n) / rate;
            for (int j = 0; j < 4; j++) {
                site[j] = site_c(j, t);
                if (!die_init) die_c[j] = site[j];
                else if (die_lag_s > 0.0) die_c[j] += (site[j] - die_c[j]) * (1.0 / rate) / die_lag_s;
                else die_c[j] = site[j];
            }
            die_init = true;
        }
        int32_t ra[4], rg[4];
        uint32_t err = 0;
        for (int qd = 0; qd < 2; qd++) {
            int32_t *raw = qd == 0 ? ra : rg;
            for (int j = 0; j < 4; j++) {
                const double sig = nc[qd][j];
                double m = sensor_true(qd, j) + sig * nd(rng);
                if (thermal) {
                    const double d = die_c[j] - 25.0;
                    m += tb[qd][j][0] * d + tb[qd][j][1] * d * d;
                }
                bool miss = false;
                if (fault.type != F_NONE && fault.quad == qd && fault.sensor == j && n >= fault.start && n < fault.end) {
                    const double el = double(n - fault.start) / rate;
                    switch (fault.type) {
                    case F_STEP: m += fault.size; break;
                    case F_DRIFT: m += fault.size * el; break;
                    case F_NOISY: m += sig * std::sqrt(fault.size * fault.size - 1.0) * nd(rng); break; // total noise x size
                    default: break;
                    }
                }
                while (spike_i < spikes.size() && spikes[spike_i].n < n) spike_i++;
                for (size_t s = spike_i; s < spikes.size() && spikes[s].n == n; s++)
                    if (spikes[s].quad == qd && spikes[s].sensor == j) m += spikes[s].size;
                int32_t c = sensor_model::quantise(m, kFs);
                if (fault.type != F_NONE && fault.quad == qd && fault.sensor == j && n >= fault.start && n < fault.end) {
                    if (fault.type == F_STUCK) {
                        if (n == fault.start) fault.held = c;
                        c = fault.held;
                    } else if (fault.type == F_ZERO) {
                        c = 0;
                    } else if (fault.type == F_RAIL) {
                        c = kFs;
                    } else if (fault.type == F_MISSING) {
                        c = 0;
                        miss = true;
                    }
                }
                if (fault2.quad == qd && fault2.sensor == j && n >= fault2.start && n < fault2.end) {
                    if (fault2.type == F_ZERO) c = 0;
                    if (fault2.type == F_RAIL) c = kFs;
                }
                raw[j] = c;
                last_raw[qd][j] = c;
                if (miss) err |= 1u << (4 * qd + j);
            }
        }
        pipe_in_t in{};
        in.t_us = t_us;
        std::memcpy(in.raw_a, ra, sizeof ra);
        std::memcpy(in.raw_g, rg, sizeof rg);
        in.read_err = err;
        in.flags = err != 0u ? SINS_F_READ_ERROR : 0u;
        if (thermal) {
            for (int j = 0; j < 4; j++) in.temp_cdeg[j] = int32_t(std::lround(site[j] * 100.0));
            in.temp_ok = 15u;
        }
        pipe_step(&pc, &ps, &in, &out);
        flags = out.flags;
        n++;
        t_us += 1000000u / rate;
        return flags;
    }

    static double sigma(int quad) { return quad == FDI_ACCEL ? kNa : kNg; }
    double sigma_cal(int quad, int j) const
    {
        return (quad == FDI_ACCEL ? cal.accel : cal.gyro).noise[j];
    }

    // Output error vectors against the truth (m/s^2, rad/s).
    V3 accel_err() const
    {
        V3 e;
        for (int a = 0; a < 3; a++) e[a] = std::ldexp(double(out.accel_q11_20[a]), -20) - f_true[a];
        return e;
    }
    V3 gyro_err() const
    {
        V3 e;
        for (int a = 0; a < 3; a++) e[a] = std::ldexp(double(out.gyro_q10_21[a]), -21) - w_true[a];
        return e;
    }
};

inline bool parity_flag(uint32_t fl, int quad)
{
    return (fl & (quad == FDI_ACCEL ? SINS_F_ACCEL_PARITY : SINS_F_GYRO_PARITY)) != 0u;
}
inline int isolated(uint32_t fl, int quad)
{
    const uint32_t m = (fl >> (quad == FDI_ACCEL ? SINS_F_ACCEL_ISO_SHIFT : SINS_F_GYRO_ISO_SHIFT)) & 15u;
    for (int j = 0; j < 4; j++)
        if (m == (1u << j)) return j;
    return m == 0 ? -1 : -2;
}
inline uint32_t kind(uint32_t fl, int quad)
{
    return (fl >> (quad == FDI_ACCEL ? SINS_F_ACCEL_KIND_SHIFT : SINS_F_GYRO_KIND_SHIFT)) & SINS_F_KIND_MASK;
}
// Detected: parity flag, isolation or "not trusted".
inline bool detected(uint32_t fl, int quad)
{
    const uint32_t un = quad == FDI_ACCEL ? SINS_F_ACCEL_UNTRUSTED : SINS_F_GYRO_UNTRUSTED;
    return parity_flag(fl, quad) || isolated(fl, quad) != -1 || (fl & un) != 0u;
}

// Sum over n samples of |output - truth|^2 of one quad (0 accel, 1 gyro).
inline double sum_sq_err(Board &b, int quad, int n)
{
    double sum = 0;
    for (int i = 0; i < n; i++) {
        b.step();
        const V3 e = quad ? b.gyro_err() : b.accel_err();
        sum += dot(e, e);
    }
    return sum;
}

// Output error ratio without sensor k over the normal set, from the
// coefficients and the calibrated noise: sqrt of the ratio of the traces of
// the output covariances.
inline double theory_ratio(const Board &b, int quad, int k)
{
    const fdi_quad_cfg_t &q = b.pc.fdi.q[quad];
    const quad_coef_t &n = quad == 0 ? b.pc.accel : b.pc.gyro;
    const quad_coef_t &a = q.alt[k].coef;
    double tn = 0, ta = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) {
            const double s = b.sigma_cal(quad, j);
            tn += std::pow(std::ldexp(double(n.c[i][j]), -int(n.shift + (quad ? 21 : 20))) * s, 2);
            ta += std::pow(std::ldexp(double(a.c[i][j]), -int(a.shift + (quad ? 21 : 20))) * s, 2);
        }
    return std::sqrt(ta / tn);
}

// Is a bias step of `counts` on accel sensor k isolable by the gravity test
// (docs/fdi.md): every triad containing k off g by >= 5 sigma of its norm
// (plus its floor, fdi_alt_t gfloor_q20, with floors)?
inline bool accel_isolable(const Board &b, int k, double counts, bool floors = false)
{
    const fdi_quad_cfg_t &q = b.pc.fdi.q[FDI_ACCEL];
    for (int j = 0; j < 4; j++) {
        if (j == k) continue;
        const quad_coef_t &c = q.alt[j].coef;
        V3 f = b.up;
        for (int a = 0; a < 3; a++) f[a] += counts * std::ldexp(double(c.c[a][k]), -int(c.shift + 20));
        const V3 n = unit(f);
        double s2 = 0;
        for (int a = 0; a < 3; a++)
            for (int e = 0; e < 3; e++) s2 += n[a] * n[e] * std::ldexp(double(q.alt[j].cov_q40[a][e]), -40);
        const double fl = floors ? std::ldexp(double(q.alt[j].gfloor_q20), -20) : 0.0;
        if (std::fabs(norm(f) - kG) < 5.0 * std::sqrt(s2) + fl) return false;
    }
    return true;
}

} // namespace fdisim
