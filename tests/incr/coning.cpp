// sins-coning - the increments (sins/incr.h, docs/increments.md) on a
// classic coning motion with sculling vibration, against the exact solution:
//
//   sins-coning [--seconds S] [--decim N] [--rate HZ] [--rec OUT.csv] [--quiet]
//
// The motion (analytic): attitude q(t) = [cos(a/2), sin(a/2) cos(Wt),
// sin(a/2) sin(Wt), 0] (body to navigation), W = 2 pi 17 Hz, a = 0.05 rad;
// navigation acceleration 2 g sin(Wt + 0.3) along (0.3, 0.5, 0.81)/|.|,
// gravity along -z. A noise-free board (ideal axes, nominal scales 8192
// LSB/g and 131 LSB/dps, 20-bit range, sensors at the origin) read through
// the tests' one sensor model (sensor_model.hpp): counts rounded, nothing
// else. The unchanged application runs over the simulation HAL and its
// increments (hal_output_interval) are compared per interval with
//   exact:     the rotation vector of q(t0)^-1 q(t1) and
//              q(t0)^-1 (integral of the navigation specific force) q(t0);
//   reference: the per-sample rotations from midpoint rates composed
//              (double), on the board's own per-sample outputs:
//              q_k = q_{k-1} exp((w_{k-1} + w_k) h / 2), dv = sum of
//              R(q_{k-1} exp(dth_k / 2)) (f_{k-1} + f_k) h / 2;
//   summing:   the plain sums of (w_{k-1} + w_k) h / 2 and (f_{k-1} + f_k) h / 2.
// Prints the table; exit 0 when the targets hold, 1 when one is
// missed, 2 on bad usage or a failed run.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>
#include <vector>

#include "sensor_model.hpp"

extern "C" {
#include "hal_sim.h"
#include "out_file.h"
#include "sins_tool.h"
#include "sins/app.h"
#include "sins_hal.h"
}

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kCone = 0.05;
const double kW = 2.0 * sensor_model::kPi * 17.0;
const double kG = sensor_model::kG;
const double kPhase = 0.3;
const Vector3d kVibDir = Vector3d(0.3, 0.5, 0.81).normalized();

Quaterniond att(double t)
{
    return Quaterniond(std::cos(kCone / 2), std::sin(kCone / 2) * std::cos(kW * t),
                       std::sin(kCone / 2) * std::sin(kW * t), 0.0);
}

// Body rate: w = 2 q^-1 dq/dt (vector part).
Vector3d rate(double t)
{
    const Quaterniond q = att(t);
    const Quaterniond qd(0.0, -kW * std::sin(kCone / 2) * std::sin(kW * t),
                         kW * std::sin(kCone / 2) * std::cos(kW * t), 0.0);
    const Quaterniond w = q.conjugate() * qd;
    return 2.0 * w.vec();
}

Vector3d fnav(double t)
{
    return 2.0 * kG * std::sin(kW * t + kPhase) * kVibDir + Vector3d(0, 0, kG);
}

// The integral of fnav over [t0, t1].
Vector3d fnav_int(double t0, double t1)
{
    return -2.0 * kG / kW * (std::cos(kW * t1 + kPhase) - std::cos(kW * t0 + kPhase)) * kVibDir +
           Vector3d(0, 0, kG * (t1 - t0));
}

Vector3d rotvec(const Quaterniond &qin)
{
    Quaterniond q = qin;
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const double s = q.vec().norm();
    if (s < 1e-300) return Vector3d::Zero();
    return q.vec() * (2.0 * std::atan2(s, q.w()) / s);
}

Quaterniond qexp(const Vector3d &v)
{
    const double a = v.norm();
    if (a < 1e-300) return Quaterniond::Identity();
    return Quaterniond(Eigen::AngleAxisd(a, v / a));
}

struct Run {
    std::vector<sins_output_t> rows;
    std::vector<sins_interval_t> ivs;
};

void on_row(const sins_output_t *o, void *ctx) { static_cast<Run *>(ctx)->rows.push_back(*o); }
void on_iv(const sins_interval_t *iv, void *ctx) { static_cast<Run *>(ctx)->ivs.push_back(*iv); }

struct Stat {
    double rms = 0, max = 0;
    size_t n = 0;
    void add(double e) { rms += e * e; max = std::max(max, e); n++; }
    double r() const { return n ? std::sqrt(rms / double(n)) : 0.0; }
};

} // namespace

int main(int argc, char **argv)
{
    double seconds = 20.0;
    unsigned decim = 10, rate_hz = 1000;
    const char *rec_path = nullptr;
    bool quiet = false;
    if (sins_tool_std_opts(argc, argv, "sins-coning",
                           "usage: sins-coning [--seconds S] [--decim N] [--rate HZ] [--rec REC.csv] [--quiet]\n"
                           "  the increments (coning, sculling) against the exact solution; exit 1 when a\n"
                           "  target is missed (docs/increments.md)\n"))
        return 0;
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        if (a == "--quiet") { quiet = true; continue; }
        if (i + 1 >= argc) { std::fprintf(stderr, "sins-coning: %s needs a value\n", argv[i]); return 2; }
        const char *v = argv[++i];
        if (a == "--seconds") seconds = std::atof(v);
        else if (a == "--decim") decim = unsigned(std::atoi(v));
        else if (a == "--rate") rate_hz = unsigned(std::atoi(v));
        else if (a == "--rec") rec_path = v;
        else { std::fprintf(stderr, "sins-coning: unknown option %s\n", a.c_str()); return 2; }
    }
    if (!(seconds > 0.1 && seconds <= 3600) || decim < 1 || rate_hz < 10 || rate_hz > 100000) {
        std::fprintf(stderr, "sins-coning: bad --seconds, --decim or --rate\n");
        return 2;
    }

    // The recording: a noise-free board, counts from the one sensor model.
    const double alsb = 8192.0, glsb = 131.0;
    const int32_t fs = (1 << 19) - 1;
    const double sa = alsb / kG, sg = glsb * 180.0 / sensor_model::kPi; // counts per SI unit
    sensor_model::Quad ideal_a, ideal_g;
    ideal_a.s = Eigen::Vector4d::Constant(sa);
    ideal_g.s = Eigen::Vector4d::Constant(sg);
    const cal_quad_t qa = ideal_a.to_cal(), qg = ideal_g.to_cal();
    // The recording through a temporary (out_file.h): --rec renamed only
    // after a good run, the scratch one removed; both removed on a signal.
    const std::string scratch = "/tmp/sins-coning." + std::to_string(getpid()) + ".csv";
    out_file_t of;
    char oerr[1024];
    if (out_file_open(&of, rec_path ? rec_path : scratch.c_str(), oerr, sizeof oerr) < 0) {
        std::fprintf(stderr, "%s\n", oerr);
        return 2;
    }
    const std::string path = of.tmp;
    const int dfd = dup(out_file_fd(&of));
    FILE *f = dfd >= 0 ? fdopen(dfd, "w") : nullptr;
    if (!f) {
        std::fprintf(stderr, "%s: cannot create: %s\n", rec_path ? rec_path : scratch.c_str(), std::strerror(errno));
        out_file_abort(&of);
        return 2;
    }
    std::fprintf(f, "# sins-recording v1\n# rate_hz=%u\n# accel_lsb_per_g=8192\n# gyro_lsb_per_dps=131\n"
                    "# accel_fs_counts=%d\n# gyro_fs_counts=%d\n# generator=sins-coning\n"
                    "t_us,ax,ay,az,a0,gx,gy,gz,g0\n", rate_hz, fs, fs);
    const size_t n = size_t(seconds * rate_hz) + 1;
    std::vector<uint64_t> t_us(n);
    for (size_t k = 0; k < n; k++) {
        t_us[k] = uint64_t(k) * 1000000u / rate_hz;
        const double t = double(t_us[k]) * 1e-6;
        const Vector3d w = rate(t);
        const Vector3d fb = att(t).conjugate() * fnav(t);
        std::fprintf(f, "%llu", (unsigned long long)t_us[k]);
        for (int j = 0; j < 4; j++)
            std::fprintf(f, ",%d", sensor_model::quantise(sensor_model::accel(qa, j, fb, w, Vector3d::Zero()), fs));
        for (int j = 0; j < 4; j++)
            std::fprintf(f, ",%d", sensor_model::quantise(sensor_model::gyro(qg, j, w), fs));
        std::fprintf(f, "\n");
    }
    const bool werr = std::ferror(f) != 0;
    if (std::fclose(f) != 0 || werr) {
        std::fprintf(stderr, "%s: write error: %s\n", rec_path ? rec_path : scratch.c_str(), std::strerror(errno));
        out_file_abort(&of);
        return 2;
    }
    // The unchanged application over the simulation HAL.
    static sins_app_t app;
    Run run;
    if (hal_sim_open(path.c_str(), nullptr) < 0 || hal_init() < 0) {
        std::fprintf(stderr, "%s\n", hal_sim_error());
        out_file_abort(&of);
        return 2;
    }
    hal_sim_set_sink(on_row, &run);
    hal_sim_set_interval_sink(on_iv, &run);
    app_config_t cfg;
    app_config_default(&cfg);
    cfg.can_decim = decim;
    if (app_init(&app, &cfg) < 0 || app_run(&app) < 0) {
        std::fprintf(stderr, "sins-coning: the run failed\n");
        out_file_abort(&of);
        return 2;
    }
    hal_sim_close();
    hal_sim_set_sink(nullptr, nullptr);
    hal_sim_set_interval_sink(nullptr, nullptr);
    if (!rec_path) {
        out_file_abort(&of);
    } else if (out_file_commit(&of, 0, oerr, sizeof oerr) < 0) {
        std::fprintf(stderr, "%s\n", oerr);
        return 2;
    }
    if (run.rows.size() != n || run.ivs.empty()) {
        std::fprintf(stderr, "sins-coning: %zu rows, %zu intervals\n", run.rows.size(), run.ivs.size());
        return 2;
    }

    // Per interval: exact, reference, plain sums, the board's increments.
    Stat ea[3], ev[3]; // [board, reference, summing]
    Quaterniond qc[3] = {Quaterniond::Identity(), Quaterniond::Identity(), Quaterniond::Identity()};
    size_t k0 = 0; // the interval's first sample (its start)
    double t_end = 0;
    for (const sins_interval_t &iv : run.ivs) {
        const size_t k1 = k0 + iv.n - (k0 == 0 ? 1 : 0);
        if (k1 >= n || t_us[k1] != iv.t_us) { std::fprintf(stderr, "sins-coning: interval times\n"); return 2; }
        const double t0 = double(t_us[k0]) * 1e-6, t1 = double(t_us[k1]) * 1e-6;
        const Quaterniond q0 = att(t0), q1 = att(t1);
        const Vector3d dth_ex = rotvec(q0.conjugate() * q1);
        const Vector3d dv_ex = q0.conjugate() * fnav_int(t0, t1);
        Quaterniond q = Quaterniond::Identity();
        Vector3d dv_ref = Vector3d::Zero(), sth = Vector3d::Zero(), sv = Vector3d::Zero();
        for (size_t k = k0 + 1; k <= k1; k++) {
            const sins_output_t &a = run.rows[k - 1], &b = run.rows[k];
            const double h = double(t_us[k] - t_us[k - 1]) * 1e-6;
            Vector3d wa, wb, fa, fb;
            for (int i = 0; i < 3; i++) {
                wa[i] = a.gyro_q10_21[i] / 2097152.0; wb[i] = b.gyro_q10_21[i] / 2097152.0;
                fa[i] = a.accel_q11_20[i] / 1048576.0; fb[i] = b.accel_q11_20[i] / 1048576.0;
            }
            const Vector3d d = (wa + wb) * h / 2, dvk = (fa + fb) * h / 2;
            dv_ref += (q * qexp(d / 2)) * dvk;
            q = q * qexp(d);
            sth += d;
            sv += dvk;
        }
        Vector3d dth_b, dv_b;
        for (int i = 0; i < 3; i++) {
            dth_b[i] = double(iv.dtheta_q22[i]) / (1e6 * 4194304.0);
            dv_b[i] = double(iv.dv_q21[i]) / (1e6 * 2097152.0);
        }
        const Vector3d th[3] = {dth_b, rotvec(q), sth}, dv[3] = {dv_b, dv_ref, sv};
        for (int m = 0; m < 3; m++) {
            ea[m].add((th[m] - dth_ex).norm());
            ev[m].add((dv[m] - dv_ex).norm());
            qc[m] = qc[m] * qexp(th[m]);
        }
        k0 = k1;
        t_end = t1;
    }
    const Quaterniond qT = att(0).conjugate() * att(t_end);
    double drift[3];
    for (int m = 0; m < 3; m++) drift[m] = rotvec(qT.conjugate() * qc[m]).norm();

    const char *names[3] = {"board increments (coning + sculling)", "reference: per-sample composition",
                            "plain summing"};
    if (!quiet) {
        std::printf("coning at 17 Hz (%.2f rad), 2 g sculling vibration at 17 Hz; %u Hz, intervals of %u samples, %zu intervals, %.1f s\n",
                    kCone, rate_hz, decim, run.ivs.size(), t_end);
        std::printf("%-38s %12s %12s %12s %12s %14s\n", "algorithm", "angle rms", "angle max", "vel rms", "vel max",
                    "attitude drift");
        std::printf("%-38s %12s %12s %12s %12s %14s\n", "", "rad", "rad", "m/s", "m/s", "rad");
        for (int m = 0; m < 3; m++)
            std::printf("%-38s %12.3e %12.3e %12.3e %12.3e %14.3e\n", names[m], ea[m].r(), ea[m].max, ev[m].r(),
                        ev[m].max, drift[m]);
    }
    // The targets.
    struct T { const char *what; double got, bound; };
    const T targets[] = {
        {"angle rms <= 2 x reference + 1e-7", ea[0].r(), 2 * ea[1].r() + 1e-7},
        {"angle max <= 2 x reference + 1e-7", ea[0].max, 2 * ea[1].max + 1e-7},
        {"velocity rms <= 2 x reference + 1e-6", ev[0].r(), 2 * ev[1].r() + 1e-6},
        {"velocity max <= 2 x reference + 1e-6", ev[0].max, 2 * ev[1].max + 1e-6},
        {"velocity rms < summing / 10", ev[0].r(), ev[2].r() / 10},
        {"attitude drift <= 2 x reference", drift[0], 2 * drift[1]},
        {"attitude drift < summing / 10", drift[0], drift[2] / 10},
    };
    int st = 0;
    for (const T &t : targets) {
        const bool ok = t.got <= t.bound;
        if (!quiet || !ok) std::printf("  %-40s %.3e vs %.3e: %s\n", t.what, t.got, t.bound, ok ? "ok" : "MISSED");
        st |= ok ? 0 : 1;
    }
    return st;
}
