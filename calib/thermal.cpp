// sins-calib SWEEP.csv --method thermal --base CAL.json -o OUT.json
//     [--degree N] [--t-ref C] [--plot DIR]
//
// Thermal calibration (docs/calibration.md, "Thermal calibration"): a
// recording over a temperature range, the board still in one pose or
// turned through several poses again and again while the temperature
// changes. Per sensor it fits, by linear least squares on still blocks,
//   m_j = c_{j,p} + B_j(dT) + s_j (a_j . f_p) S_j(dT),   dT = T_site - t_ref,
// with one free constant per pose p (what the sensor reads in that pose at
// t_ref: the pose's projection and the base's bias, whatever their error),
// B_j and S_j polynomials without a constant term (the base calibration
// holds at t_ref), a_j and s_j the base's axis and scale, f_p the pose's
// mean specific force through the base. The scale polynomial is fitted
// where the poses make it observable (the sensor sees gravity with both
// signs, |a_j . f| >= 0.3 g, each over a temperature span); otherwise bias
// only, said in the report. The gyros' scale is never observable on still
// poses (bias only). The fit's residual per sensor (RMS, counts) goes into
// "thermal.resid" (the FDI's floors, docs/fdi.md), the sweep's range into
// t_min_c/t_max_c (the compensation clamps to it).
#include "thermal.hpp"
#include "decim.hpp"
#include "plot_run.hpp"

#include <Eigen/Dense>
#include <jansson.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

extern "C" {
#include "cal_json.h"
#include "out_file.h"
#include "rec.h"
#include "sins/admit.h"
#include "sins/cal.h"
}

namespace {

constexpr double kBlockS = 0.5;        // block length
constexpr double kStillRate = 0.02;    // rad/s: a still block's rate through the base
constexpr double kVarFactor = 4.0;     // still: accel variance < 4 x the 20th percentile
constexpr double kPoseRad = 0.1745;    // a new pose beyond 10 deg from every other
constexpr double kSpanPerDeg = 10.0;   // C of range needed per polynomial degree
constexpr double kScaleProj = 0.3;     // |a . f| >= 0.3 g both ways: scale observable
constexpr double kDtUnit = 50.0;       // dT scaled by this in the design matrix
constexpr size_t kMinBlocks = 20;

const char *const kSens[8] = {"accel.x", "accel.y", "accel.z", "accel.0", "gyro.x", "gyro.y", "gyro.z", "gyro.0"};
const char *const kSite[4] = {"temp_x", "temp_y", "temp_z", "temp_0"};

struct Block {
    double m[REC_NSENS] = {0};    // mean counts
    double var[REC_NSENS] = {0};  // variance of the counts
    double t[4] = {0};            // mean site temperature, C
    double t_s = 0;               // start time
    bool still = false;
    int pose = -1;
    Eigen::Vector3d f{0, 0, 0};   // specific force through the base
};

struct Fit {
    bool on = false;              // the sensor is present
    bool scale = false;           // scale fitted
    std::string why_bias_only;
    double bpoly[CAL_POLY_MAX] = {0};
    double spoly[CAL_POLY_MAX] = {0};
    double resid = 0;             // RMS counts
    double tmin = 0, tmax = 0;
    std::vector<double> bt, bd, bfit;  // plot: block temperature, bias-change data, fit
    std::vector<double> sd, sfit;      // plot: relative scale change shown, fit (NaN: not a scale block)
};

double polyv(const double *c, int deg, double dt)
{
    double v = 0, p = dt;
    for (int k = 0; k < deg; k++) {
        v += c[k] * p;
        p *= dt;
    }
    return v;
}

std::string fmt(const char *f, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char *f, ...)
{
    char b[512];
    va_list ap;
    va_start(ap, f);
    std::vsnprintf(b, sizeof b, f, ap);
    va_end(ap);
    return b;
}

struct Refuse {
    std::string why;
};

// One sensor's fit over the still blocks (sensor s of REC_*, site j).
Fit fit_sensor(const std::vector<Block> &bl, int s, int npose, const cal_quad_t &q, bool gyro, int deg,
               double tref, double g, bool allow_scale = true)
{
    Fit F;
    F.on = true;
    const int j = s & 3;
    const Eigen::Vector3d a = j < 3 ? Eigen::Vector3d(q.K[j][0], q.K[j][1], q.K[j][2])
                                    : Eigen::Vector3d(q.Kp[0], q.Kp[1], q.Kp[2]);
    // per pose: projection and temperature span
    std::vector<double> proj(size_t(npose), 0.0), pmin(size_t(npose), 1e9), pmax(size_t(npose), -1e9);
    std::vector<int> pn(size_t(npose), 0);
    std::vector<Eigen::Vector3d> fp(size_t(npose), Eigen::Vector3d::Zero());
    F.tmin = 1e9;
    F.tmax = -1e9;
    for (const Block &b : bl) {
        if (!b.still) continue;
        const size_t p = size_t(b.pose);
        fp[p] += b.f;
        pn[p]++;
        pmin[p] = std::min(pmin[p], b.t[j]);
        pmax[p] = std::max(pmax[p], b.t[j]);
        F.tmin = std::min(F.tmin, b.t[j]);
        F.tmax = std::max(F.tmax, b.t[j]);
    }
    bool pos = false, neg = false;
    for (size_t p = 0; p < size_t(npose); p++) {
        if (pn[p] == 0) continue;
        proj[p] = a.dot(fp[p] / pn[p]);
        const bool spans = pmax[p] - pmin[p] >= kSpanPerDeg * 0.5 * deg;
        pos = pos || (proj[p] >= kScaleProj * g && spans);
        neg = neg || (proj[p] <= -kScaleProj * g && spans);
    }
    if (gyro) {
        F.why_bias_only = "a gyro's scale is not observable on still poses";
    } else if (!(pos && neg)) {
        F.why_bias_only = "the poses do not show this sensor gravity both ways (|a.f| >= 0.3 g with each sign, "
                          "over a temperature span)";
    }
    if (!allow_scale) F.why_bias_only = "scale and bias cannot be separated with these poses and temperatures";
    F.scale = F.why_bias_only.empty();
    // design: pose constants, bias terms, scale terms (dT / kDtUnit)
    const int ns = F.scale ? deg : 0;
    const int nc = npose + deg + ns;
    size_t nr = 0;
    for (const Block &b : bl) nr += b.still ? 1u : 0u;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(Eigen::Index(nr), nc);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nr));
    size_t r = 0;
    for (const Block &b : bl) {
        if (!b.still) continue;
        const Eigen::Index ri = Eigen::Index(r);
        const double x = (b.t[j] - tref) / kDtUnit;
        A(ri, b.pose) = 1.0;
        double xp = x;
        for (int k = 0; k < deg; k++) {
            A(ri, npose + k) = xp;
            if (F.scale) A(ri, npose + deg + k) = xp * q.scale[j] * proj[size_t(b.pose)];
            xp *= x;
        }
        y(ri) = b.m[s];
        r++;
    }
    // column scaling, rank-revealing QR; a deficient rank with the scale
    // terms: bias only
    Eigen::VectorXd cs = A.colwise().norm().transpose();
    for (Eigen::Index c = 0; c < cs.size(); c++) cs(c) = cs(c) > 0 ? cs(c) : 1.0;
    Eigen::MatrixXd As = A * cs.cwiseInverse().asDiagonal();
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(As);
    qr.setThreshold(1e-9);
    int used_poses = 0;
    for (int p = 0; p < npose; p++) used_poses += pn[size_t(p)] > 0;
    const int need = used_poses + deg + ns;
    if (qr.rank() < need) {
        if (F.scale) return fit_sensor(bl, s, npose, q, gyro, deg, tref, g, false);
        throw Refuse{fmt("%s: the temperatures cannot determine a degree-%d bias polynomial (the temperature "
                         "does not vary enough within the poses)",
                         kSens[s], deg)};
    }
    const Eigen::VectorXd sol = cs.cwiseInverse().asDiagonal() * qr.solve(y);
    double sc = 1.0 / kDtUnit;
    for (int k = 0; k < deg; k++) {
        F.bpoly[k] = sol(npose + k) * sc;
        if (F.scale) F.spoly[k] = sol(npose + deg + k) * sc;
        sc /= kDtUnit;
    }
    const Eigen::VectorXd res = A * sol - y;
    F.resid = std::sqrt(res.squaredNorm() / double(nr));
    r = 0;
    for (const Block &b : bl) {
        if (!b.still) continue;
        const double dt = b.t[j] - tref;
        const double st = q.scale[j] * proj[size_t(b.pose)] * polyv(F.spoly, deg, dt);
        const double c = sol(b.pose);
        F.bt.push_back(b.t[j]);
        F.bd.push_back(b.m[s] - c - st);
        F.bfit.push_back(polyv(F.bpoly, deg, dt));
        // the scale change this block shows: what is left after the pose's
        // constant and the fitted bias, over the projection (where gravity
        // is seen, the scale observability's 0.3 g)
        const double pr = q.scale[j] * proj[size_t(b.pose)];
        const bool sb = F.scale && std::fabs(proj[size_t(b.pose)]) >= kScaleProj * g;
        F.sd.push_back(sb ? (b.m[s] - c - polyv(F.bpoly, deg, dt)) / pr : std::numeric_limits<double>::quiet_NaN());
        F.sfit.push_back(sb ? polyv(F.spoly, deg, dt) : std::numeric_limits<double>::quiet_NaN());
        r++;
    }
    return F;
}

// The recording: every row, the block means; refusals for what the sweep
// lacks.
std::vector<Block> read_blocks(const char *path, rec_header_t &hdr, size_t &nrows)
{
    std::unique_ptr<rec_reader_t> rd(new rec_reader_t);
    if (rec_open(rd.get(), path) != 0) throw Refuse{rd->err};
    hdr = rd->hdr;
    for (int j = 0; j < 4; j++) {
        const bool used = hdr.present[REC_AX + j] || hdr.present[REC_GX + j];
        if (used && !hdr.present[REC_TX + j]) {
            rec_close(rd.get());
            throw Refuse{fmt("%s: no temperature column %s (a thermal calibration needs the temperature of "
                             "every sensor site)",
                             path, kSite[j])};
        }
    }
    const size_t L = std::max<size_t>(1u, size_t(std::llround(kBlockS * hdr.rate_hz)));
    std::vector<Block> out;
    rec_row_t row;
    int rc;
    Block b;
    double s1[REC_NKNOWN] = {0}, s2[REC_NSENS] = {0};
    size_t n = 0;
    nrows = 0;
    while ((rc = rec_next(rd.get(), &row)) == 1) {
        if (n == 0) b.t_s = double(row.t_us) * 1e-6;
        for (int k = 0; k < REC_NKNOWN; k++) s1[k] += row.v[k];
        for (int k = 0; k < REC_NSENS; k++) s2[k] += double(row.v[k]) * row.v[k];
        n++;
        nrows++;
        calib_progress_read(rd->fd, nrows);
        if (n == L) {
            for (int k = 0; k < REC_NSENS; k++) {
                b.m[k] = s1[k] / double(n);
                b.var[k] = std::max(0.0, s2[k] / double(n) - b.m[k] * b.m[k]);
            }
            for (int j = 0; j < 4; j++) b.t[j] = s1[REC_TX + j] / double(n) / 100.0;
            out.push_back(b);
            std::fill(s1, s1 + REC_NKNOWN, 0.0);
            std::fill(s2, s2 + REC_NSENS, 0.0);
            n = 0;
        }
    }
    const std::string err = rd->err;
    rec_close(rd.get());
    if (rc < 0) throw Refuse{err};
    if (nrows == 0) throw Refuse{fmt("%s: no data rows", path)};
    return out;
}

json_t *jarr(const double *v, int n)
{
    json_t *a = json_array();
    for (int i = 0; i < n; i++) json_array_append_new(a, json_real(v[i]));
    return a;
}

// DIR/thermal_fit.csv (every still block: sensor, temperature, the bias
// change it shows and the fit, the relative scale change it shows and the
// fit where the scale was fitted) and one PNG per triad,
// DIR/thermal_accel.png and DIR/thermal_gyro.png, through sins-thermal-plot
// (calib/sins_thermal_plot.py, python3 + matplotlib) beside this binary.
bool write_plot(const std::string &dir, const Fit fits[8], std::string &err)
{
    struct stat st {};
    if (mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST) {
        err = dir + ": --plot: cannot create the directory: " + std::strerror(errno);
        return false;
    }
    if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
        err = dir + ": --plot: not a directory";
        return false;
    }
    const std::string pdst = dir + "/thermal_fit.csv";
    const std::string p = fmt("%s.tmp.%ld", pdst.c_str(), long(getpid()));  // renamed after the plot
    std::FILE *f = std::fopen(p.c_str(), "w");
    if (f == nullptr) {
        err = pdst + ": " + std::strerror(errno);
        return false;
    }
    std::fprintf(f, "sensor,temp_c,bias_change_counts,fit_counts,scale_change,scale_fit\n");
    bool werr = false;
    for (int s = 0; s < 8; s++) {
        for (size_t k = 0; k < fits[s].bt.size(); k++) {
            werr = werr || std::fprintf(f, "%s,%.3f,%.6g,%.6g,", kSens[s], fits[s].bt[k], fits[s].bd[k],
                                        fits[s].bfit[k]) < 0;
            if (std::isfinite(fits[s].sd[k]))
                werr = werr || std::fprintf(f, "%.6g,%.6g\n", fits[s].sd[k], fits[s].sfit[k]) < 0;
            else
                werr = werr || std::fputs(",\n", f) < 0;
        }
    }
    if ((std::fclose(f) != 0) || werr) {
        err = pdst + ": write error: " + std::strerror(errno);
        std::remove(p.c_str());
        return false;
    }
    out_file_track(p.c_str());
    const bool ok = calib_run_plot("sins-thermal-plot", p.c_str(), dir.c_str()) == 0;
    if (!ok) err = dir + ": --plot failed (python3 with matplotlib, sins-thermal-plot in libexec/ beside sins-calib's bin/)";
    if (ok && std::rename(p.c_str(), pdst.c_str()) != 0) {
        err = pdst + ": cannot rename: " + std::strerror(errno);
        std::remove(p.c_str());
        out_file_untrack(p.c_str());
        return false;
    }
    if (!ok) std::remove(p.c_str());
    out_file_untrack(p.c_str());
    return ok;
}

}  // namespace

int calib_thermal(const thermal_opts &o)
{
    try {
        if (o.base == nullptr) throw Refuse{"--method thermal needs --base CAL.json (the calibration at t_ref)"};
        if (o.degree < 1 || o.degree > int(CAL_POLY_MAX))
            throw Refuse{fmt("--degree %d: must be 1 to %u", o.degree, CAL_POLY_MAX)};
        rec_header_t hdr{};
        size_t nrows = 0;
        std::vector<Block> bl = read_blocks(o.in, hdr, nrows);
        calib_progress_end();
        sins_cal_t cal{};
        char e[512];
        if (cal_json_load(o.base, &cal, e, sizeof e) != 0) throw Refuse{e};
        sins_calib::cal_decim_scale(cal, sins_calib::cal_decim_of(hdr));  // a raw capture's units (decim.hpp)
        uint8_t pa = 0, pg = 0;
        for (uint32_t k = 0; k < 4; k++) {
            if (hdr.present[REC_AX + k]) pa = uint8_t(pa | (1u << k));
            if (hdr.present[REC_GX + k]) pg = uint8_t(pg | (1u << k));
        }
        cal_board_t board{};
        if (const int32_t rb = cal_board_init(&board, hdr.rate_hz, hdr.accel_lsb_per_g, hdr.gyro_lsb_per_dps,
                                              hdr.g_mps2, hdr.accel_fs_counts, hdr.gyro_fs_counts, pa, pg);
            rb < 0)
            throw Refuse{fmt("%s: %s", o.in, sins_strerror(rb))};
        if (cal_json_check(o.base, &cal, &board, e, sizeof e) != 0) throw Refuse{e};
        if (!cal.has_accel) throw Refuse{fmt("%s: the base has no accel calibration", o.base)};
        const double g = cal.g_mps2;
        const bool gyro = cal.has_gyro && pg == 15u;
        // still blocks: the rate through the base below 0.02 rad/s, the
        // accel variance below 4 x its 20th percentile, and both neighbours
        // too (settling)
        double cn[QUAD_N][QUAD_N], on[QUAD_N], gn[QUAD_N][QUAD_N], go[QUAD_N];
        cal_quad_rows(&cal.accel, pa == 15u, cn, on);
        if (gyro) cal_quad_rows(&cal.gyro, true, gn, go);
        std::vector<double> va;
        for (Block &b : bl) {
            double v = 0;
            for (int j = 0; j < 4; j++) v += (pa >> j & 1u) ? b.var[REC_AX + j] : 0.0;
            va.push_back(v);
            for (int i = 0; i < 3; i++) {
                b.f[i] = on[i];
                for (int j = 0; j < 4; j++) b.f[i] += cn[i][j] * b.m[REC_AX + j];
            }
        }
        std::vector<double> vs = va;
        const size_t q20 = vs.size() / 5;
        std::nth_element(vs.begin(), vs.begin() + long(q20), vs.end());
        const double th = kVarFactor * std::max(vs[q20], 1.0 / 12.0);
        std::vector<uint8_t> ok(bl.size());
        for (size_t k = 0; k < bl.size(); k++) {
            bool st = va[k] <= th;
            if (gyro) {
                Eigen::Vector3d w;
                for (int i = 0; i < 3; i++) {
                    w[i] = go[i];
                    for (int j = 0; j < 4; j++) w[i] += gn[i][j] * bl[k].m[REC_GX + j];
                }
                st = st && w.norm() < kStillRate;
            }
            ok[k] = st;
        }
        size_t nstill = 0;
        std::vector<Eigen::Vector3d> pdir;
        for (size_t k = 0; k < bl.size(); k++) {
            Block &b = bl[k];
            b.still = ok[k] && (k == 0 || ok[k - 1]) && (k + 1 == bl.size() || ok[k + 1]);
            if (!b.still) continue;
            const Eigen::Vector3d d = b.f.normalized();
            int p = -1;
            for (size_t i = 0; i < pdir.size() && p < 0; i++)
                if (std::acos(std::min(1.0, d.dot(pdir[i]))) < kPoseRad) p = int(i);
            if (p < 0) {
                pdir.push_back(d);
                p = int(pdir.size() - 1);
            }
            b.pose = p;
            nstill++;
        }
        if (nstill < kMinBlocks)
            throw Refuse{fmt("%s: only %zu still blocks of %.1f s (at least %zu needed)", o.in, nstill, kBlockS,
                             kMinBlocks)};
        // t_ref: given, else the base's model's, else 25 C
        const double tref = o.has_t_ref ? o.t_ref_c : (cal.accel.has_thermal ? cal.accel.thermal.t_ref_c : 25.0);
        if (!(tref >= CAL_T_MIN_C && tref <= CAL_T_MAX_C))
            throw Refuse{fmt("--t-ref %g: outside [%g, %g] C", tref, CAL_T_MIN_C, CAL_T_MAX_C)};
        // the range per site, and its check against the degree
        for (int j = 0; j < 4; j++) {
            if (!hdr.present[REC_TX + j]) continue;
            double lo = 1e9, hi = -1e9;
            for (const Block &b : bl)
                if (b.still) {
                    lo = std::min(lo, b.t[j]);
                    hi = std::max(hi, b.t[j]);
                }
            if (hi - lo < kSpanPerDeg * o.degree)
                throw Refuse{fmt("%s: the still poses cover %.1f C at %s (%.1f to %.1f C): too narrow for degree "
                                 "%d (at least %.0f C; lower --degree)",
                                 o.in, hi - lo, kSite[j], lo, hi, o.degree, kSpanPerDeg * o.degree)};
        }
        std::printf("sins-calib: %s: %zu rows at %u Hz (%.1f s); %zu still blocks of %.1f s in %zu poses\n", o.in,
                    nrows, hdr.rate_hz, double(nrows) / hdr.rate_hz, nstill, kBlockS, pdir.size());
        Fit fits[8];
        // held until the report takes them (a refusal on the way frees them)
        std::unique_ptr<json_t, void (*)(json_t *)> jsens_hold(json_array(), json_decref);
        std::unique_ptr<json_t, void (*)(json_t *)> warn_hold(json_array(), json_decref);
        json_t *jsens = jsens_hold.get();
        json_t *warn = warn_hold.get();
        double tmin = 1e9, tmax = -1e9;
        for (int s = 0; s < 8; s++) {
            const bool isg = s >= 4;
            if (!hdr.present[s] || (isg && !gyro)) continue;
            fits[s] = fit_sensor(bl, s, int(pdir.size()), isg ? cal.gyro : cal.accel, isg, o.degree, tref, g);
            const Fit &F = fits[s];
            tmin = std::min(tmin, F.tmin);
            tmax = std::max(tmax, F.tmax);
            const double unit = isg ? hdr.gyro_lsb_per_dps : hdr.accel_lsb_per_g / 1000.0;
            std::printf("%-7s bias %+.4g %+.4g %+.4g counts/C^k", kSens[s], F.bpoly[0], F.bpoly[1], F.bpoly[2]);
            if (F.scale)
                std::printf("; scale %+.4g %+.4g %+.4g /C^k", F.spoly[0], F.spoly[1], F.spoly[2]);
            else
                std::printf("; bias only (%s)", F.why_bias_only.c_str());
            std::printf("; residual %.3f counts = %.4g %s\n", F.resid, F.resid / unit, isg ? "deg/s" : "mg");
            json_t *js = json_object();
            json_object_set_new(js, "sensor", json_string(kSens[s]));
            json_object_set_new(js, "scale_fitted", json_boolean(F.scale));
            if (!F.scale) {
                json_object_set_new(js, "bias_only", json_string(F.why_bias_only.c_str()));
                if (!isg)
                    json_array_append_new(warn, json_string((std::string(kSens[s]) + ": bias only: " +
                                                             F.why_bias_only).c_str()));
            }
            json_object_set_new(js, "resid_counts", json_real(F.resid));
            // the residual over temperature, per 5 C bin
            json_t *jb = json_array();
            for (double t0 = std::floor(F.tmin / 5.0) * 5.0; t0 < F.tmax; t0 += 5.0) {
                double ss = 0;
                size_t n = 0;
                for (size_t k = 0; k < F.bt.size(); k++)
                    if (F.bt[k] >= t0 && F.bt[k] < t0 + 5.0) {
                        ss += (F.bd[k] - F.bfit[k]) * (F.bd[k] - F.bfit[k]);
                        n++;
                    }
                if (n == 0) continue;
                json_t *e2 = json_array();
                json_array_append_new(e2, json_real(t0 + 2.5));
                json_array_append_new(e2, json_integer(json_int_t(n)));
                json_array_append_new(e2, json_real(std::sqrt(ss / double(n))));
                json_array_append_new(jb, e2);
            }
            /* [bin centre C, blocks, residual RMS counts] per 5 C */
            json_object_set_new(js, "resid_by_temp", jb);
            json_array_append_new(jsens, js);
            cal_quad_t &q = isg ? cal.gyro : cal.accel;
            const int j = s & 3;
            q.has_thermal = true;
            q.thermal.t_ref_c = tref;
            q.thermal.bias_deg[j] = uint8_t(o.degree);
            q.thermal.scale_deg[j] = F.scale ? uint8_t(o.degree) : 0u;
            for (int k = 0; k < int(CAL_POLY_MAX); k++) {
                q.thermal.bias_poly[j][k] = k < o.degree ? F.bpoly[k] : 0.0;
                q.thermal.scale_poly[j][k] = F.scale && k < o.degree ? F.spoly[k] : 0.0;
            }
            q.thermal.resid[j] = F.resid;
        }
        for (cal_quad_t *q : {&cal.accel, &cal.gyro}) {
            if (!q->has_thermal) continue;
            q->thermal.t_min_c = std::floor(tmin * 10.0) / 10.0;
            q->thermal.t_max_c = std::ceil(tmax * 10.0) / 10.0;
        }
        if (!(tref >= tmin - 10.0 && tref <= tmax + 10.0))
            json_array_append_new(warn, json_string(fmt("t_ref %.1f C is more than 10 C outside the sweep (%.1f to "
                                                        "%.1f C)", tref, tmin, tmax).c_str()));
        cal_where_t where{};
        if (const int32_t rc = cal_admit(&cal, &board, &where); rc < 0)
            throw Refuse{fmt("%s: the fitted model is not admitted: %s.%s[%d]: %s", o.in,
                             where.triad ? where.triad : "", where.field ? where.field : "", int(where.index),
                             sins_strerror(rc))};
        for (size_t k = 0; k < json_array_size(warn); k++)
            std::printf("warning: %s\n", json_string_value(json_array_get(warn, k)));
        json_t *rep = json_object();
        json_object_set_new(rep, "tool", json_string("sins-calib"));
        json_object_set_new(rep, "method", json_string("thermal"));
        json_object_set_new(rep, "degree", json_integer(o.degree));
        json_object_set_new(rep, "t_ref_c", json_real(tref));
        const double range[2] = {tmin, tmax};
        json_object_set_new(rep, "t_range_c", jarr(range, 2));
        json_object_set_new(rep, "poses", json_integer(json_int_t(pdir.size())));
        json_object_set_new(rep, "still_blocks", json_integer(json_int_t(nstill)));
        json_object_set_new(rep, "sensors", jsens_hold.release());
        json_object_set_new(rep, "warnings", warn_hold.release());
        json_t *top = json_object();
        json_object_set_new(top, "report", rep);
        char *text = json_dumps(top, JSON_REAL_PRECISION(17) | JSON_COMPACT);
        json_decref(top);
        sins_calib::cal_decim_scale(cal, 1.0 / sins_calib::cal_decim_of(hdr));  // back to the board's units
        // With --plot: OUT written as OUT.tmp.PID, the plots drawn, and only
        // then OUT renamed (a failed plot or write keeps an older OUT).
        const bool plot = o.plot_dir != nullptr && std::strcmp(o.out, "-") != 0;
        const std::string dst = plot ? fmt("%s.tmp.%ld", o.out, long(getpid())) : std::string(o.out);
        if (plot) out_file_track(dst.c_str());
        const int src = cal_json_save(dst.c_str(), &cal, text, e, sizeof e);
        std::free(text);
        if (src != 0) {
            if (plot) out_file_untrack(dst.c_str());
            std::string m = e;  // named by OUT, not by its temporary
            if (m.compare(0, dst.size(), dst) == 0) m.replace(0, dst.size(), o.out);
            std::fprintf(stderr, "%s\n", m.c_str());
            return 2;
        }
        if (o.plot_dir != nullptr) {
            std::string pe;
            const bool plotted = write_plot(o.plot_dir, fits, pe);
            const bool renamed = plotted && (!plot || std::rename(dst.c_str(), o.out) == 0);
            if (!renamed && plotted) pe = fmt("%s: cannot rename: %s", o.out, std::strerror(errno));
            if (plot && !renamed) std::remove(dst.c_str());
            if (plot) out_file_untrack(dst.c_str());
            if (!renamed) throw Refuse{pe};
        }
        std::printf("wrote %s (thermal, degree %d, %.1f to %.1f C)\n", o.out, o.degree, tmin, tmax);
        return 0;
    } catch (const Refuse &r) {
        std::fflush(stdout);
        std::fprintf(stderr, "%s\n", r.why.c_str());
        return 2;
    }
}
