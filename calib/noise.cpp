// noise.cpp - sins-calib STILL.csv --method noise [--base CAL.json] -o OUT.json [--plot DIR]
// (noise.hpp; docs/calibration.md "Noise characterisation").
//
// 1. Reads the recording (counts, and the site temperatures when given),
//    checks that its rows are evenly spaced at rate_hz, that it is long
//    enough for the cluster times, and that the board was at rest (motion
//    is found per window and named by time and line).
// 2. Each sensor along its own axis in SI units, y_i = (m_i - bias_i) /
//    scale_i of the base calibration (nominal scale and zero bias without
//    one); with a thermal model in the base, bias_i(T) and scale_i(T) at
//    the sample's site temperature (docs/formats.md, applied here in
//    double: the firmware's compensation is another issue's).
// 3. The overlapping Allan deviation at log-spaced cluster times (allan.hpp)
//    and the fit of N, B, K; noise per sample = N sqrt(rate) scale (counts).
// 4. Writes the base calibration with each triad's "allan" block (curves and
//    coefficients) and "noise", admitted by cal_admit first; a human report
//    on stdout; with --plot, one PNG per triad (sins-allan-plot beside this
//    binary, python3 + matplotlib).
#include "noise.hpp"
#include "decim.hpp"
#include "plot_run.hpp"

#include "allan.hpp"

#include <jansson.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

extern "C" {
#include "cal_json.h"
#include "out_file.h"
#include "rec.h"
#include "sins/admit.h"
#include "sins/cal.h"
#include "sins/fdi_cal.h"
}

namespace {

constexpr double kPi = SINS_PI;
constexpr double kMinSeconds = 10.0;  // cluster times up to a tenth: tau reaches 1 s
constexpr size_t kMinRows = 1000;
constexpr double kWindowS = 0.5;        // motion check window
constexpr double kVarFactor = 10.0;     // moving: window variance > 10 x the still level
constexpr double kJumpSigmas = 8.0;     // or a window mean jumps by > 8 sigma of the difference
constexpr double kRateTol = 0.02;       // the rows' mean spacing within 2 % of 1/rate_hz
constexpr double kGridPeriods = 2.0;    // and every row within 2 periods of the even grid
const char *const kSensor[8] = {"accel.x", "accel.y", "accel.z", "accel.0",
                                "gyro.x",  "gyro.y",  "gyro.z",  "gyro.0"};

struct Opts {
    const char *in = nullptr, *out = nullptr, *base = nullptr, *plot = nullptr;
};

void usage()
{
    std::fprintf(stderr,
                 "usage: sins-calib STILL.csv --method noise [--base CAL.json] -o OUT.json [--plot DIR]\n");
}

std::string fmt(const char *f, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, f);
    std::vsnprintf(buf, sizeof buf, f, ap);
    va_end(ap);
    return buf;
}

struct Bad {
    std::string msg;  // the whole stderr line
};

struct Rec {
    rec_header_t hdr{};
    uint64_t t0_us = 0, t1_us = 0;
    uint64_t line0 = 1;  // physical line of the first row (rows follow line by line)
    size_t n = 0;
    std::vector<int32_t> v[REC_NKNOWN];
    std::vector<uint64_t> t_us;  // while reading (the spacing check)
    size_t ngaps = 0;            // rows more than 1.5 periods after the previous one
    uint64_t gap_line = 0;       // the first of them
    double t_of(size_t k) const { return (double(t0_us) + double(k) * 1e6 / hdr.rate_hz) * 1e-6; }
};

// Reads every row; checks the spacing against rate_hz (a gap of more than
// 1.5 periods is named by its line; the mean spacing must match).
void read_rec(const char *path, Rec &r)
{
    std::unique_ptr<rec_reader_t> rd(new rec_reader_t);
    if (rec_open(rd.get(), path) != 0) throw Bad{rd->err};
    r.hdr = rd->hdr;
    const double period_us = 1e6 / double(r.hdr.rate_hz);
    rec_row_t row;
    int rc;
    uint64_t prev = 0;
    std::string gap;  // the first gap, reported after the rate itself is checked
    while ((rc = rec_next(rd.get(), &row)) == 1) {
        if (r.n == 0) {
            r.t0_us = row.t_us;
            r.line0 = row.line;
        } else if (double(row.t_us - prev) > 1.5 * period_us && r.ngaps++ == 0) {
            r.gap_line = row.line;
            gap = fmt("%s:%llu: rows missing: t_us jumps by %llu us after %.6f s (rate_hz=%u: %.0f us); "
                      "the Allan deviation needs evenly spaced samples",
                      path, (unsigned long long)row.line, (unsigned long long)(row.t_us - prev),
                      double(prev) * 1e-6, r.hdr.rate_hz, period_us);
        }
        prev = row.t_us;
        calib_progress_read(rd->fd, r.t_us.size());
        r.t_us.push_back(row.t_us);
        for (int s = 0; s < REC_NKNOWN; s++)
            if (r.hdr.present[s]) r.v[s].push_back(row.v[s]);
        r.n++;
    }
    if (rc < 0) {
        const std::string m = rd->err;
        rec_close(rd.get());
        throw Bad{m};
    }
    rec_close(rd.get());
    r.t1_us = prev;
    if (r.n >= 2) {
        const double mean_us = double(r.t1_us - r.t0_us) / double(r.n - 1);
        if (std::fabs(mean_us / period_us - 1.0) > kRateTol)
            throw Bad{fmt("%s: the rows are %.1f us apart on average, but rate_hz=%u means %.1f us: "
                          "the recording's rate is wrong",
                          path, mean_us, r.hdr.rate_hz, period_us)};
        // Samples are taken as evenly spaced at their mean spacing: refused
        // when a row's time departs from that grid by more than kGridPeriods
        // periods (missing rows, a varying rate). Jitter and coarse time
        // stamps (a logger's rounding) stay within it.
        size_t worst = 0;
        double dmax = 0;
        for (size_t k = 0; k < r.n; k++) {
            const double d = std::fabs(double(r.t_us[k] - r.t0_us) - double(k) * mean_us);
            if (d > dmax) {
                dmax = d;
                worst = k;
            }
        }
        if (dmax > kGridPeriods * mean_us) {
            if (!gap.empty()) throw Bad{gap};
            throw Bad{fmt("%s:%llu: the rows' times depart from an even spacing (%.1f us, their mean) by %.0f us "
                          "(%.1f periods) here: the rate varies; the Allan deviation needs evenly spaced samples",
                          path, (unsigned long long)(r.line0 + worst), mean_us, dmax, dmax / mean_us)};
        }
    }
    std::vector<uint64_t>().swap(r.t_us);
}

bool constant(const std::vector<int32_t> &v)
{
    return std::all_of(v.begin(), v.end(), [&](int32_t x) { return x == v.front(); });
}

// Motion: windows of kWindowS whose variance is far above the sensor's
// still level (the median window), whose mean jumps from the previous
// window's by more than kJumpSigmas, or whose mean is off the recording's
// median by more than that plus kOffRate (gyro: a turn at a steady rate)
// or kOffAccel (a tilt). Throws with the first moving stretch named by time
// and line, and the longest still stretch. scale: counts per SI unit.
constexpr double kOffRate = 0.01;  // rad/s (0.57 deg/s; a warm-up moves a bias far less)
constexpr double kOffAccel = 0.2;  // m/s^2 (1.2 deg of tilt)
void check_still(const char *path, const Rec &r, const bool use[8], const double scale[8])
{
    const size_t W = std::max<size_t>(16, size_t(std::lround(kWindowS * r.hdr.rate_hz)));
    const size_t nw = r.n / W;
    if (nw < 3) return;
    std::vector<uint8_t> moving(nw, 0);
    std::vector<std::string> why(nw);
    std::vector<uint8_t> event(nw, 0);  // a variance or jump (not only off the median)
    for (int s = 0; s < 8; s++) {
        if (!use[s]) continue;
        std::vector<double> mean(nw), var(nw);
        for (size_t w = 0; w < nw; w++) {
            const int32_t *p = r.v[s].data() + w * W;
            double sm = 0, s2 = 0;
            const double ref = p[0];
            for (size_t i = 0; i < W; i++) {
                const double d = p[i] - ref;
                sm += d;
                s2 += d * d;
            }
            mean[w] = ref + sm / double(W);
            var[w] = (s2 - sm * sm / double(W)) / double(W - 1);
        }
        std::vector<double> tmp = var;
        std::nth_element(tmp.begin(), tmp.begin() + long(nw / 2), tmp.end());
        const double still = std::max(tmp[nw / 2], 1.0 / 12.0);
        const double jump = kJumpSigmas * std::sqrt(2.0 * still / double(W)) + 1.0;
        tmp = mean;
        std::nth_element(tmp.begin(), tmp.begin() + long(nw / 2), tmp.end());
        const double med = tmp[nw / 2];
        const double off = jump + (s < 4 ? kOffAccel : kOffRate) * scale[s];
        for (size_t w = 0; w < nw; w++) {
            if (moving[w]) continue;
            const double rv = var[w] / still;
            if (rv > kVarFactor)
                why[w] = fmt("%s: window variance %.1f x its still level", kSensor[s], rv);
            else if (w > 0 && std::fabs(mean[w] - mean[w - 1]) > jump)
                why[w] = fmt("%s: window mean jumps by %.1f counts", kSensor[s], mean[w] - mean[w - 1]);
            event[w] = !why[w].empty();
            if (!event[w] && std::fabs(mean[w] - med) > off)
                why[w] = fmt("%s: window mean %.1f counts off the recording's median", kSensor[s], mean[w] - med);
            moving[w] = !why[w].empty();
        }
    }
    size_t best0 = 0, best1 = 0;  // the longest still run of windows
    std::string first, first_any;  // the first stretch with an event in it, else the first one
    size_t nmove = 0;
    for (size_t w = 0; w < nw;) {
        size_t e = w;
        while (e < nw && moving[e] == moving[w]) e++;

        if (moving[w]) {
            size_t ev = w;
            while (ev < e && !event[ev]) ev++;
            const size_t at = ev < e ? ev : w;
            const std::string m = fmt("%s:%llu: motion at t = %.2f-%.2f s (%s)", path,
                                      (unsigned long long)(r.line0 + at * W), r.t_of(at * W), r.t_of(e * W),
                                      why[at].c_str());
            if (first_any.empty()) first_any = m;
            if (first.empty() && ev < e) first = m;
            nmove++;
        }
        w = e;
    }
    if (nmove == 0) return;
    if (first.empty()) first = first_any;
    // the longest stretch without a variance rise or a jump
    for (size_t w = 0; w < nw;) {
        size_t e = w;
        while (e < nw && event[e] == event[w]) e++;
        if (!event[w] && e - w > best1 - best0) {
            best0 = w;
            best1 = e;
        }
        w = e;
    }
    throw Bad{first + fmt("%s; the noise method needs the board at rest: the longest still stretch is "
                          "t = %.2f-%.2f s (lines %llu-%llu)",
                          nmove > 1 ? fmt(" and %zu more moving stretches", nmove - 1).c_str() : "",
                          r.t_of(best0 * W), r.t_of(best1 * W), (unsigned long long)(r.line0 + best0 * W),
                          (unsigned long long)(r.line0 + best1 * W - 1))};
}

// bias_i(T) and scale_i(T) of sensor j of a quad with a thermal model
// (docs/formats.md): dT = T - t_ref_c.
void thermal_at(const cal_quad_t &q, int j, double t_c, double &bias, double &scale)
{
    const double dT = t_c - q.thermal.t_ref_c;
    double b = q.bias[j], k = 1.0, p = 1.0;
    for (unsigned d = 0; d < CAL_POLY_MAX; d++) {
        p *= dT;
        if (d < q.thermal.bias_deg[j]) b += q.thermal.bias_poly[j][d] * p;
        if (d < q.thermal.scale_deg[j]) k += q.thermal.scale_poly[j][d] * p;
    }
    bias = b;
    scale = q.scale[j] * k;
}

json_t *jvec(const std::vector<double> &v)
{
    json_t *a = json_array();
    for (double x : v) json_array_append_new(a, json_real(std::isfinite(x) ? x : 0.0));
    return a;
}

json_t *jrange(const allan::Term &t)
{
    if (t.tau_hi <= 0) return json_null();
    return json_pack("[ff]", t.tau_lo, t.tau_hi);
}

// Datasheet units of one sensor's coefficients, for the report.
struct Units {
    const char *n, *b, *k;
    double fn, fb, fk;  // SI value times f = the value in the unit
};
Units units(bool gyro)
{
    if (gyro)  // N deg/sqrt(h) (angle random walk), B deg/h, K deg/h/sqrt(h)
        return {"deg/sqrt(h)", "deg/h", "deg/h/sqrt(h)", 180.0 / kPi * 60.0, 180.0 / kPi * 3600.0,
                180.0 / kPi * 3600.0 * 60.0};
    // N ug/sqrt(Hz) (= ug sqrt(s): sigma at 1 s), B ug, K ug/sqrt(s)
    return {"ug/sqrt(Hz)", "ug", "ug/sqrt(s)", 1e6 / SINS_G_DEFAULT, 1e6 / SINS_G_DEFAULT,
            1e6 / SINS_G_DEFAULT};
}

int run_plot(const char *out_json, const char *dir)
{
    return calib_run_plot("sins-allan-plot", out_json, dir);
}

int run(const Opts &o)
{
    if (o.plot != nullptr) {
        if (std::strcmp(o.out, "-") == 0) throw Bad{"--plot: needs -o to name a file, not standard output"};
        struct stat st {};
        if (stat(o.plot, &st) == 0 && !S_ISDIR(st.st_mode)) throw Bad{fmt("%s: --plot: not a directory", o.plot)};
    }
    Rec r;
    read_rec(o.in, r);
    const double rate = r.hdr.rate_hz;
    const double dur = double(r.n) / rate;
    if (r.n < kMinRows || dur < kMinSeconds)
        throw Bad{fmt("%s: too short for the cluster times: %zu rows, %.2f s; the noise method needs at "
                      "least %zu rows and %.0f s (cluster times from one sample up to a tenth of the "
                      "recording, which must reach 1 s; an hour or more shows the random walk)",
                      o.in, r.n, dur, kMinRows, kMinSeconds)};

    uint8_t pa = 0, pg = 0;
    for (uint32_t k = 0; k < 4; k++) {
        if (r.hdr.present[REC_AX + k]) pa = uint8_t(pa | (1u << k));
        if (r.hdr.present[REC_GX + k]) pg = uint8_t(pg | (1u << k));
    }
    cal_board_t board{};
    if (const int32_t rb = cal_board_init(&board, r.hdr.rate_hz, r.hdr.accel_lsb_per_g, r.hdr.gyro_lsb_per_dps,
                                          r.hdr.g_mps2, r.hdr.accel_fs_counts, r.hdr.gyro_fs_counts, pa, pg);
        rb < 0)
        throw Bad{fmt("%s: %s", o.in, sins_strerror(rb))};

    sins_cal_t cal{};
    cal.g_mps2 = r.hdr.g_mps2;
    cal.has_accel = true;
    cal_quad_nominal(&cal.accel, &board.accel);
    cal_quad_nominal(&cal.gyro, &board.gyro);
    cal.has_gyro = board.gyro.present != 0;
    if (o.base != nullptr) {
        char err[1024];
        sins_cal_t b{};
        if (cal_json_load(o.base, &b, err, sizeof err) < 0)
            throw Bad{err};
        sins_calib::cal_decim_scale(b, sins_calib::cal_decim_of(r.hdr));  // a raw capture's units (decim.hpp)
        if (cal_json_check(o.base, &b, &board, err, sizeof err) < 0)
            throw Bad{err};
        if (!b.has_gyro && cal.has_gyro) b.gyro = cal.gyro;  // the recording's gyros: nominal
        b.has_gyro = b.has_gyro || cal.has_gyro;
        cal = b;
    }

    bool use[8] = {false};
    std::vector<std::string> warnings;
    for (int s = 0; s < 8; s++) {
        const bool triad = s < 4 ? cal.has_accel : cal.has_gyro;
        use[s] = triad && r.hdr.present[s];
        if (use[s] && constant(r.v[s])) {
            use[s] = false;
            warnings.push_back(fmt("%s is constant (%d counts) over the recording: not characterised",
                                   kSensor[s], r.v[s].front()));
        }
    }
    double scale[8];
    for (int j = 0; j < 4; j++) {
        scale[j] = cal.accel.scale[j];
        scale[4 + j] = cal.gyro.scale[j];
    }
    check_still(o.in, r, use, scale);

    const std::vector<uint64_t> ms = allan::cluster_sizes(r.n, rate);
    std::vector<double> tau(ms.size());
    for (size_t k = 0; k < ms.size(); k++) tau[k] = double(ms[k]) / rate;

    std::printf("sins-calib noise: %s: %zu rows at %u Hz (%.1f s) at rest; %zu cluster times, %.3g .. %.4g s\n",
                o.in, r.n, r.hdr.rate_hz, dur, ms.size(), tau.front(), tau.back());
    if (o.base) std::printf("base calibration: %s\n", o.base);
    else std::printf("no base calibration: nominal scales and zero biases\n");
    if (r.ngaps > 0)
        warnings.push_back(fmt("%zu rows come more than 1.5 periods after the previous one (the first at line "
                               "%llu), but every row stays within %.0f periods of an even spacing: taken as "
                               "evenly spaced (coarse or jittery time stamps)",
                               r.ngaps, (unsigned long long)r.gap_line, kGridPeriods));
    if (dur < 3600.0)
        warnings.push_back(fmt("%.0f s recorded: the random walk shows at long cluster times; an hour or "
                               "more is recommended",
                               dur));

    json_t *extra = json_object();
    json_t *rep = json_object();
    json_t *rep_s = json_array();
    std::vector<double> y(r.n);
    for (int qi = 0; qi < 2; qi++) {
        cal_quad_t &q = qi == 0 ? cal.accel : cal.gyro;
        const bool have = qi == 0 ? cal.has_accel : cal.has_gyro;
        bool any = false;
        for (int j = 0; j < 4; j++) any = any || use[qi * 4 + j];
        if (!have || !any) continue;
        const Units u = units(qi == 1);
        json_t *adev_all = json_array();
        const double old_noise[4] = {q.noise[0], q.noise[1], q.noise[2], q.noise[3]};
        const bool had_noise = q.has_noise;
        for (int j = 0; j < 4; j++) {
            const int s = qi * 4 + j;
            calib_progress("Allan deviation", unsigned(s), 8u);
            q.allan.white[j] = q.allan.bias_instability[j] = q.allan.random_walk[j] = 0;
            q.noise[j] = had_noise ? old_noise[j] : fdi_noise_counts(&q, uint32_t(j), qi == 1);
            if (!use[s]) {
                json_array_append_new(adev_all, json_array());
                continue;
            }
            const int site = REC_TX + j;
            const bool therm = q.has_thermal && r.hdr.present[site];
            if (q.has_thermal && !r.hdr.present[site])
                warnings.push_back(fmt("%s: the base has a thermal model but the recording no temp_%c: "
                                       "compensated at t_ref_c",
                                       kSensor[s], "xyz0"[j]));
            double b0 = q.bias[j], k0 = q.scale[j];
            if (q.has_thermal) thermal_at(q, j, q.thermal.t_ref_c, b0, k0);
            for (size_t i = 0; i < r.n; i++) {
                double b = b0, k = k0;
                if (therm) thermal_at(q, j, double(r.v[site][i]) * 0.01, b, k);
                y[i] = (double(r.v[s][i]) - b) / k;
            }
            std::vector<double> ad;
            allan::oadev(y.data(), r.n, rate, ms, ad);
            const allan::Fit f = allan::fit(tau, ad, ms, r.n);
            q.allan.white[j] = f.white.value;
            q.allan.bias_instability[j] = f.bias_inst.value;
            q.allan.random_walk[j] = f.rand_walk.value;
            // one sample's white noise: sigma(dt) = N / sqrt(dt), in counts
            const double nc = f.white.value * std::sqrt(rate) * q.scale[j];
            if (nc > 0) q.noise[j] = nc;
            json_array_append_new(adev_all, jvec(ad));
            json_t *e = json_object();
            json_object_set_new(e, "sensor", json_string(kSensor[s]));
            json_object_set_new(e, "white", json_real(f.white.value));
            json_object_set_new(e, "white_tau_s", jrange(f.white));
            json_object_set_new(e, "bias_instability", json_real(f.bias_inst.value));
            json_object_set_new(e, "bias_instability_tau_s", jrange(f.bias_inst));
            json_object_set_new(e, "random_walk", json_real(f.rand_walk.value));
            json_object_set_new(e, "random_walk_tau_s", jrange(f.rand_walk));
            json_object_set_new(e, "adev_min", json_real(f.adev_min));
            json_object_set_new(e, "tau_min_s", json_real(f.tau_min));
            json_object_set_new(e, "fit_rms_rel", json_real(f.rms_rel));
            json_object_set_new(e, "noise_counts", json_real(q.noise[j]));
            json_object_set_new(e, "thermal", json_boolean(therm));
            json_array_append_new(rep_s, e);
            auto range = [](const allan::Term &t) {
                return t.tau_hi > 0 ? fmt("%.3g-%.4g s", t.tau_lo, t.tau_hi) : std::string("not seen");
            };
            std::printf("%-8s N %9.4g %-12s [%s]  B %9.4g %-6s [%s]  K %9.4g %-14s [%s]\n", kSensor[s],
                        f.white.value * u.fn, u.n, range(f.white).c_str(), f.bias_inst.value * u.fb, u.b,
                        range(f.bias_inst).c_str(), f.rand_walk.value * u.fk, u.k, range(f.rand_walk).c_str());
            std::string at;
            for (double t : {1.0, 10.0, 100.0, 1000.0})
                for (size_t k = 0; k < ms.size(); k++)
                    if (std::fabs(tau[k] - t) < 0.5 / rate) at += fmt(" %g s: %.4g", t, ad[k]);
            std::printf("         noise %.4g counts/sample; curve minimum %.4g at %.4g s (/0.664: %.4g %s); "
                        "fit RMS %.1f %%; adev%s %s\n",
                        q.noise[j], f.adev_min, f.tau_min, f.adev_min / allan::kFloor * u.fb, u.b,
                        100 * f.rms_rel, at.c_str(), qi == 0 ? "m/s^2" : "rad/s");
        }
        q.has_allan = true;
        q.has_noise = true;
        json_t *blk = json_object();
        json_object_set_new(blk, "tau_s", jvec(tau));
        json_object_set_new(blk, "adev", adev_all);
        json_t *tri = json_object();
        json_object_set_new(tri, "allan", blk);
        json_object_set_new(extra, qi == 0 ? "accel" : "gyro", tri);
    }
    std::vector<double>().swap(y);
    calib_progress_end();
    for (const std::string &w : warnings) std::printf("WARNING: %s\n", w.c_str());

    cal_where_t where{};
    if (const int32_t rc = cal_admit(&cal, &board, &where); rc < 0) {
        json_decref(extra);
        json_decref(rep);
        json_decref(rep_s);
        throw Bad{fmt("%s: cannot calibrate (noise): the result is not admitted: %s%s%s: %s", o.in,
                      where.triad ? where.triad : "", where.triad ? "." : "", where.field ? where.field : "",
                      sins_strerror(rc))};
    }
    json_object_set_new(rep, "tool", json_string("sins-calib"));
    json_object_set_new(rep, "method", json_string("noise"));
    json_object_set_new(rep, "input", json_string(o.in));
    json_object_set_new(rep, "base", o.base ? json_string(o.base) : json_null());
    json_object_set_new(rep, "rows", json_integer(json_int_t(r.n)));
    json_object_set_new(rep, "rate_hz", json_integer(r.hdr.rate_hz));
    json_object_set_new(rep, "model", json_string("avar(tau) = N^2/tau + (0.664 B)^2 + K^2 tau/3, fitted "
                                                  "over cluster times of >= 10 samples"));
    json_object_set_new(rep, "sensors", rep_s);
    json_t *jw = json_array();
    for (const std::string &w : warnings) json_array_append_new(jw, json_string(w.c_str()));
    json_object_set_new(rep, "warnings", jw);
    json_object_set_new(extra, "report", rep);
    char *text = json_dumps(extra, JSON_REAL_PRECISION(17) | JSON_COMPACT);
    json_decref(extra);
    char err[1024];
    sins_calib::cal_decim_scale(cal, 1.0 / sins_calib::cal_decim_of(r.hdr));  // back to the board's units
    // With --plot, OUT is written as OUT.tmp.PID, the plots drawn from it,
    // and only then renamed: a failed plot keeps an older OUT as it was.
    const std::string dst = o.plot != nullptr ? fmt("%s.tmp.%ld", o.out, long(getpid())) : std::string(o.out);
    if (o.plot != nullptr) out_file_track(dst.c_str());
    const int src = cal_json_save(dst.c_str(), &cal, text, err, sizeof err);
    std::free(text);
    if (src != 0) {
        if (o.plot != nullptr) out_file_untrack(dst.c_str());
        std::string m = err;  // named by OUT, not by its temporary
        if (m.compare(0, dst.size(), dst) == 0) m.replace(0, dst.size(), o.out);
        throw Bad{m};
    }
    if (o.plot != nullptr) {
        const bool plotted = run_plot(dst.c_str(), o.plot) == 0;
        const bool renamed = plotted && std::rename(dst.c_str(), o.out) == 0;
        const int e = errno;
        if (!renamed) std::remove(dst.c_str());
        out_file_untrack(dst.c_str());
        if (!plotted) throw Bad{fmt("%s: --plot failed (python3 with matplotlib, sins-allan-plot in libexec/ "
                                    "beside sins-calib's bin/); %s not written", o.plot, o.out)};
        if (!renamed) throw Bad{fmt("%s: cannot rename: %s", o.out, std::strerror(e))};
    }
    std::printf("wrote %s (noise)\n", o.out);
    return 0;
}

}  // namespace

int noise_main(int argc, char **argv)
{
    Opts o;
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        auto val = [&](const char *&dst) {
            if (i + 1 >= argc) return false;
            dst = argv[++i];
            return true;
        };
        const char *m = nullptr;
        if (a == "-o") {
            if (!val(o.out)) return usage(), 2;
        } else if (a == "--base") {
            if (!val(o.base)) return usage(), 2;
        } else if (a == "--plot") {
            if (!val(o.plot)) return usage(), 2;
        } else if (a == "--method") {
            if (!val(m) || std::strcmp(m, "noise") != 0) return usage(), 2;
        } else if (a == "--method=noise") {
        } else if ((a.empty() || a[0] != '-' || a == "-") && o.in == nullptr) {
            o.in = argv[i];
        } else {
            std::fprintf(stderr, "sins-calib: unknown option '%s' for --method noise\n", a.c_str());
            usage();
            return 2;
        }
    }
    if (o.in == nullptr || o.out == nullptr) {
        usage();
        return 2;
    }
    try {
        return run(o);
    } catch (const Bad &b) {
        std::fflush(stdout);
        std::fprintf(stderr, "%s\n", b.msg.c_str());
        return 2;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s: %s\n", o.in, e.what());
        return 2;
    }
}
