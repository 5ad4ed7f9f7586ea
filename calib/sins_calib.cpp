// sins-calib REC.csv [--method six-position|lsq] -o CAL.json
//
// Calibration from a recording with static poses (docs/calibration.md):
// finds the still periods, groups them into poses, and fits the accel quad
// either with the board's six-position method (cal_six_compute, the same C
// function as the firmware) or by nonlinear least squares of |a| = g over
// any number of poses; gyro biases from the still periods and the gyro K0
// from the turns between them. Writes sins-cal/1 with a "report" object and
// prints a human report. Exit 0, or 2 on bad input or when the data cannot
// determine the calibration.
#include <Eigen/Dense>
#include <jansson.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

extern "C" {
#include "cal_json.h"
#include "rec.h"
#include "sins/cal.h"
#include "sins/cal_six.h"
}

#include "noise.hpp"

namespace {

constexpr double kPi = SINS_PI;
constexpr double kWindowS = 0.2;       // variance window
constexpr double kMinStillS = 1.0;     // shortest still period kept (after trimming)
constexpr double kThreshFactor = 4.0;  // still: variance < factor * 20th percentile
constexpr double kMergeRad = 2e-3;     // consecutive still periods closer than this: one pose
constexpr double kLevelCos = 0.94;     // six-position: within 20 deg of a face (nominal)
constexpr double kCondMax = 1e8;       // lsq: condition of the column-scaled J^T J
constexpr size_t kLsqMinPoses = 9;

struct Refusal {
    std::string why;
};

[[noreturn]] void refuse(const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    throw Refusal{buf};
}

struct Data {
    rec_header_t hdr{};
    std::vector<uint64_t> t_us;
    std::vector<int32_t> v[REC_NSENS];
    size_t n = 0;
    bool has(int s) const { return hdr.present[s]; }
    bool gyro() const { return has(REC_GX) && has(REC_GY) && has(REC_GZ); }
};

struct Pose {
    size_t i0, i1;  // first and one-past-last sample of each still run
    std::vector<std::pair<size_t, size_t>> runs;
    double t0_s = 0, t1_s = 0;
    uint32_t n = 0;
    double mean[REC_NSENS] = {0};
    double var[REC_NSENS] = {0};
    int face = -1;          // 0..5: +x -x +y -y +z -z (nominal direction)
    double face_cos = 0.0;  // cosine to that face
    double err_before = 0, err_after = 0;
};

const char *kFace[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

int read_all(const char *path, Data &d, std::string &err)
{
    std::unique_ptr<rec_reader_t> r(new rec_reader_t);
    if (rec_open(r.get(), path) != 0) {
        err = r->err;
        return -1;
    }
    d.hdr = r->hdr;
    rec_row_t row;
    int rc;
    while ((rc = rec_next(r.get(), &row)) == 1) {
        d.t_us.push_back(row.t_us);
        for (int s = 0; s < REC_NSENS; s++)
            if (d.hdr.present[s]) d.v[s].push_back(row.v[s]);
    }
    if (rc < 0) {
        err = r->err;
        rec_close(r.get());
        return -1;
    }
    rec_close(r.get());
    d.n = d.t_us.size();
    return 0;
}

double quantile(std::vector<double> v, double q)
{
    if (v.empty()) return 0.0;
    const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
}

struct Segmentation {
    size_t win = 0;
    double th_a = 0, th_n = 0, th_g = 0;
    std::vector<Pose> poses;
    std::vector<uint8_t> still_win;  // per window
};

// Window variances, thresholds from the data, still runs, poses.
Segmentation segment(const Data &d)
{
    Segmentation sg;
    const double rate = d.hdr.rate_hz;
    sg.win = std::max<size_t>(8, static_cast<size_t>(std::lround(kWindowS * rate)));
    const size_t nw = d.n / sg.win;
    if (nw < 3) refuse("recording too short: %zu samples (need a few still seconds)", d.n);
    std::vector<double> va(nw), vn(nw), vg(nw, 0.0);
    std::vector<Eigen::Vector3d> wm(nw);  // window means, counts
    const bool gy = d.gyro();
    for (size_t w = 0; w < nw; w++) {
        const size_t a = w * sg.win;
        double sa[3] = {0}, sa2[3] = {0}, sg_[3] = {0}, sg2[3] = {0}, snn = 0, snn2 = 0;
        const double ref[3] = {double(d.v[REC_AX][a]), double(d.v[REC_AY][a]), double(d.v[REC_AZ][a])};
        const double nref = std::sqrt(ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]);
        double gref[3] = {0};
        if (gy)
            for (int j = 0; j < 3; j++) gref[j] = d.v[REC_GX + j][a];
        for (size_t i = a; i < a + sg.win; i++) {
            double nn = 0;
            for (int j = 0; j < 3; j++) {
                const double x = d.v[REC_AX + j][i];
                nn += x * x;
                sa[j] += x - ref[j];
                sa2[j] += (x - ref[j]) * (x - ref[j]);
                if (gy) {
                    const double y = d.v[REC_GX + j][i] - gref[j];
                    sg_[j] += y;
                    sg2[j] += y * y;
                }
            }
            const double e = std::sqrt(nn) - nref;
            snn += e;
            snn2 += e * e;
        }
        const double n = double(sg.win);
        va[w] = vn[w] = 0;
        for (int j = 0; j < 3; j++) {
            va[w] += (sa2[j] - sa[j] * sa[j] / n) / (n - 1);
            vg[w] += (sg2[j] - sg_[j] * sg_[j] / n) / (n - 1);
        }
        vn[w] = (snn2 - snn * snn / n) / (n - 1);
        for (int j = 0; j < 3; j++) wm[w][j] = ref[j] + sa[j] / n;
    }
    // Thresholds: a multiple of the quiet windows' level, never below the
    // quantisation floor (1/12 count^2 per axis).
    sg.th_a = kThreshFactor * std::max(quantile(va, 0.2), 3.0 / 12.0);
    sg.th_n = kThreshFactor * std::max(quantile(vn, 0.2), 1.0 / 12.0);
    sg.th_g = kThreshFactor * std::max(quantile(vg, 0.2), 3.0 / 12.0);
    sg.still_win.resize(nw);
    for (size_t w = 0; w < nw; w++)
        sg.still_win[w] = va[w] < sg.th_a && vn[w] < sg.th_n && (!gy || vg[w] < sg.th_g);
    // A jump of the mean between two quiet windows (a pose change faster than
    // a window) ends the still period on both sides.
    const double jump = 4.0 * std::sqrt(sg.th_a / double(sg.win)) + 1.0;
    for (size_t w = 1; w < nw; w++) {
        if ((wm[w] - wm[w - 1]).norm() > jump) {
            sg.still_win[w] = 0;
            sg.still_win[w - 1] = 0;
        }
    }

    // Runs of still windows, trimmed by one window each side.
    std::vector<std::pair<size_t, size_t>> runs;
    const size_t min_win = static_cast<size_t>(std::ceil(kMinStillS * rate / double(sg.win)));
    for (size_t w = 0; w < nw;) {
        if (!sg.still_win[w]) {
            w++;
            continue;
        }
        size_t e = w;
        while (e < nw && sg.still_win[e]) e++;
        if (e - w >= min_win + 2) runs.emplace_back((w + 1) * sg.win, (e - 1) * sg.win);
        w = e;
    }
    auto mean_of = [&](size_t a, size_t b, int s) {
        double sum = 0;
        for (size_t i = a; i < b; i++) sum += d.v[s][i];
        return sum / double(b - a);
    };
    for (const auto &r : runs) {
        const Eigen::Vector3d m(mean_of(r.first, r.second, REC_AX), mean_of(r.first, r.second, REC_AY),
                                mean_of(r.first, r.second, REC_AZ));
        if (!sg.poses.empty()) {
            Pose &p = sg.poses.back();
            const Eigen::Vector3d pm(p.mean[REC_AX], p.mean[REC_AY], p.mean[REC_AZ]);
            if ((m - pm).norm() < kMergeRad * pm.norm()) {
                p.runs.push_back(r);
                continue;
            }
        }
        Pose p;
        p.runs.push_back(r);
        p.mean[REC_AX] = m[0];
        p.mean[REC_AY] = m[1];
        p.mean[REC_AZ] = m[2];
        sg.poses.push_back(p);
    }
    // Means and one-sample variances over each pose's samples.
    for (Pose &p : sg.poses) {
        p.i0 = p.runs.front().first;
        p.i1 = p.runs.back().second;
        p.t0_s = double(d.t_us[p.i0]) * 1e-6;
        p.t1_s = double(d.t_us[p.i1 - 1]) * 1e-6;
        size_t n = 0;
        for (const auto &r : p.runs) n += r.second - r.first;
        p.n = static_cast<uint32_t>(n);
        for (int s = 0; s < REC_NSENS; s++) {
            if (!d.has(s)) continue;
            double sum = 0;
            for (const auto &r : p.runs)
                for (size_t i = r.first; i < r.second; i++) sum += d.v[s][i];
            const double mean = sum / double(n);
            double ss = 0;
            for (const auto &r : p.runs)
                for (size_t i = r.first; i < r.second; i++) {
                    const double e = d.v[s][i] - mean;
                    ss += e * e;
                }
            p.mean[s] = mean;
            p.var[s] = n > 1 ? ss / double(n - 1) : 0.0;
        }
        const Eigen::Vector3d m(p.mean[REC_AX], p.mean[REC_AY], p.mean[REC_AZ]);
        Eigen::Index j;
        m.cwiseAbs().maxCoeff(&j);
        p.face = int(2 * j + (m[j] < 0 ? 1 : 0));
        p.face_cos = std::fabs(m[j]) / m.norm();
    }
    return sg;
}

// ---- the lsq model: x = K^-1 D^-1 (m - b), K lower triangular with unit rows
struct Triad {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    Eigen::Vector3d s, b;
};

Triad triad_of(const Eigen::Matrix<double, 9, 1> &p)
{
    Triad t;
    t.K.row(0) << 1, 0, 0;
    t.K.row(1) = Eigen::RowVector3d(p[0], 1, 0).normalized();
    t.K.row(2) = Eigen::RowVector3d(p[1], p[2], 1).normalized();
    t.s = p.segment<3>(3);
    t.b = p.segment<3>(6);
    return t;
}

Eigen::VectorXd residuals(const Eigen::Matrix<double, 9, 1> &p, const Eigen::Matrix3Xd &m, double g)
{
    const Triad t = triad_of(p);
    const Eigen::Matrix3d Ki = t.K.inverse();
    Eigen::VectorXd r(m.cols());
    for (Eigen::Index k = 0; k < m.cols(); k++)
        r[k] = (Ki * (m.col(k) - t.b).cwiseQuotient(t.s)).norm() - g;
    return r;
}

Eigen::MatrixXd jacobian(const Eigen::Matrix<double, 9, 1> &p, const Eigen::Matrix3Xd &m, double g,
                         double s_nom)
{
    Eigen::MatrixXd J(m.cols(), 9);
    for (int j = 0; j < 9; j++) {
        const double typ = j < 3 ? 1.0 : (j < 6 ? s_nom : s_nom * g);
        const double h = 1e-6 * std::max(std::fabs(p[j]), typ);
        Eigen::Matrix<double, 9, 1> a = p, b = p;
        a[j] += h;
        b[j] -= h;
        J.col(j) = (residuals(a, m, g) - residuals(b, m, g)) / (2 * h);
    }
    return J;
}

struct LsqResult {
    Eigen::Matrix<double, 9, 1> p;
    Eigen::Matrix<double, 9, 1> se;
    double rms = 0, cond = 0;
    int iters = 0;
};

LsqResult fit_lsq(const Eigen::Matrix3Xd &m, double g, double s_nom)
{
    LsqResult res;
    Eigen::Matrix<double, 9, 1> p;
    p << 0, 0, 0, s_nom, s_nom, s_nom, 0, 0, 0;
    double lambda = 1e-3;
    Eigen::VectorXd r = residuals(p, m, g);
    double cost = r.squaredNorm();
    for (int it = 0; it < 200; it++) {
        res.iters = it + 1;
        const Eigen::MatrixXd J = jacobian(p, m, g, s_nom);
        const Eigen::Matrix<double, 9, 9> A = J.transpose() * J;
        const Eigen::Matrix<double, 9, 1> grad = J.transpose() * r;
        bool improved = false;
        for (int tries = 0; tries < 30 && !improved; tries++) {
            Eigen::Matrix<double, 9, 9> Al = A;
            for (int j = 0; j < 9; j++) Al(j, j) += lambda * std::max(A(j, j), 1e-300);
            const Eigen::Matrix<double, 9, 1> step = Al.ldlt().solve(-grad);
            const Eigen::Matrix<double, 9, 1> pn = p + step;
            const Eigen::VectorXd rn = residuals(pn, m, g);
            const double cn = rn.squaredNorm();
            if (std::isfinite(cn) && cn <= cost) {
                const bool small = (step.cwiseQuotient(pn.cwiseAbs().cwiseMax(1e-3))).cwiseAbs().maxCoeff() < 1e-13;
                const bool flat = cost - cn <= 1e-15 * cost;
                p = pn;
                r = rn;
                cost = cn;
                lambda = std::max(lambda / 10, 1e-12);
                improved = true;
                if (small || flat) it = 1 << 20;
            } else {
                lambda *= 10;
            }
        }
        if (!improved) break;
    }
    res.p = p;
    const Eigen::MatrixXd J = jacobian(p, m, g, s_nom);
    const Eigen::Matrix<double, 9, 9> A = J.transpose() * J;
    const Eigen::Matrix<double, 9, 1> cn = A.diagonal().cwiseSqrt().cwiseMax(1e-300);
    const Eigen::Matrix<double, 9, 9> An = cn.cwiseInverse().asDiagonal() * A * cn.cwiseInverse().asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(An);
    const double lmin = es.eigenvalues().minCoeff(), lmax = es.eigenvalues().maxCoeff();
    res.cond = lmin > 0 ? lmax / lmin : HUGE_VAL;
    const double dof = double(m.cols()) - 9.0;
    const double sigma2 = dof > 0 ? cost / dof : 0.0;
    const Eigen::Matrix<double, 9, 9> cov = A.inverse() * sigma2;
    res.se = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
    res.rms = std::sqrt(cost / double(m.cols()));
    return res;
}

double rms_of(const std::vector<Pose> &ps, bool after)
{
    double s = 0;
    for (const Pose &p : ps) s += std::pow(after ? p.err_after : p.err_before, 2);
    return ps.empty() ? 0.0 : std::sqrt(s / double(ps.size()));
}

// |K^-1 D^-1 (m - b)| - g of a pose mean under a quad calibration.
double norm_err(const cal_quad_t &q, const Pose &p, double g)
{
    Eigen::Matrix3d K;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) K(i, j) = q.K[i][j];
    Eigen::Vector3d d;
    for (int j = 0; j < 3; j++) d[j] = (p.mean[REC_AX + j] - q.bias[j]) / q.scale[j];
    return (K.inverse() * d).norm() - g;
}

void set_k0(cal_quad_t &q)
{
    double inv[3][3];
    (void)cal_inv3(q.K, inv);
    for (int j = 0; j < 3; j++) q.K0[j] = q.Kp[0] * inv[0][j] + q.Kp[1] * inv[1][j] + q.Kp[2] * inv[2][j];
}

json_t *jarr(const double *v, int n)
{
    json_t *a = json_array();
    for (int i = 0; i < n; i++) json_array_append_new(a, json_real(std::isfinite(v[i]) ? v[i] : 0.0));
    return a;
}

void usage()
{
    std::fprintf(stderr, "usage: sins-calib REC.csv [--method six-position|lsq] -o CAL.json\n");
    std::fprintf(stderr, "       sins-calib STILL.csv --method noise [--base CAL.json] -o OUT.json [--plot DIR]\n");
}

struct Options {
    const char *in = nullptr;
    const char *out = nullptr;
    std::string method;  // empty: by the number of poses
};

int run(const Options &o)
{
    Data d;
    std::string err;
    if (read_all(o.in, d, err) != 0) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 2;
    }
    const double g = d.hdr.g_mps2;
    uint8_t pa = 0, pg = 0;
    for (uint32_t k = 0; k < 4; k++) {
        if (d.has(int(REC_AX + k))) pa = uint8_t(pa | (1u << k));
        if (d.has(int(REC_GX + k))) pg = uint8_t(pg | (1u << k));
    }
    // The board this calibration is for, as the firmware sees it (one
    // nominal-scale formula, one admission).
    cal_board_t board{};
    if (const int32_t rb = cal_board_init(&board, d.hdr.rate_hz, d.hdr.accel_lsb_per_g,
                                          d.hdr.gyro_lsb_per_dps, g, d.hdr.accel_fs_counts,
                                          d.hdr.gyro_fs_counts, pa, pg);
        rb < 0) {
        std::fprintf(stderr, "%s: %s\n", o.in, sins_strerror(rb));
        return 2;
    }
    const cal_nominal_t &nom_a = board.accel;
    const cal_nominal_t &nom_g = board.gyro;
    const bool gyro = d.gyro();
    json_t *rep = json_object();
    json_t *warnings = json_array();
    json_t *params = nullptr;
    std::string method;
    try {
        std::printf("sins-calib: %s: %zu rows at %u Hz (%.1f s)\n", o.in, d.n, d.hdr.rate_hz,
                    double(d.n) / d.hdr.rate_hz);
        Segmentation sg = segment(d);
        std::printf("still detection: window %zu samples; thresholds (4 x the 20th percentile): "
                    "accel axis variance %.3g, accel norm variance %.3g%s%.3g counts^2; "
                    "min still %.1f s\n",
                    sg.win, sg.th_a, sg.th_n, gyro ? ", gyro variance " : "", gyro ? sg.th_g : 0.0,
                    kMinStillS);
        std::vector<Pose> &ps = sg.poses;
        method = o.method.empty() ? (ps.size() > 6 ? "lsq" : "six-position") : o.method;
        cal_quad_t nominal{};
        cal_quad_nominal(&nominal, &nom_a);
        for (Pose &p : ps) p.err_before = norm_err(nominal, p, g);

        sins_cal_t cal{};
        cal.g_mps2 = g;
        cal.has_accel = true;
        cal_quad_nominal(&cal.accel, &nom_a);
        cal_quad_nominal(&cal.gyro, &nom_g);
        cal.has_gyro = nom_g.present != 0;
        params = json_object();

        if (method == "six-position") {
            json_array_append_new(warnings, json_string(
                "six-position assumes a level surface: a tilt of the surface shows up as axis "
                "error and cannot be detected by this method (use lsq with >= 9 poses)"));
            std::printf("WARNING: six-position assumes a level surface; a tilted surface appears "
                        "as axis error and this method cannot detect it (lsq with >= 9 poses "
                        "can)\n");
            int pick[6] = {-1, -1, -1, -1, -1, -1};
            for (size_t k = 0; k < ps.size(); k++) {
                const int f = ps[k].face;
                if (ps[k].face_cos < kLevelCos) continue;
                if (pick[f] < 0 || ps[k].face_cos > ps[size_t(pick[f])].face_cos) pick[f] = int(k);
            }
            std::string missing;
            for (int f = 0; f < 6; f++)
                if (pick[f] < 0) missing += std::string(missing.empty() ? "" : ", ") + kFace[f];
            if (!missing.empty())
                refuse("six-position needs a still pose with each face up; missing: %s "
                       "(%zu poses found)", missing.c_str(), ps.size());
            cal_pose_t cp[6];
            for (int f = 0; f < 6; f++) {
                const Pose &p = ps[size_t(pick[f])];
                for (int j = 0; j < 4; j++) {
                    cp[f].mean_a[j] = d.has(REC_AX + j) ? p.mean[REC_AX + j] : 0.0;
                    cp[f].var_a[j] = d.has(REC_AX + j) ? p.var[REC_AX + j] : 0.0;
                    cp[f].mean_g[j] = d.has(REC_GX + j) ? p.mean[REC_GX + j] : 0.0;
                    cp[f].var_g[j] = d.has(REC_GX + j) ? p.var[REC_GX + j] : 0.0;
                }
                cp[f].n = p.n;
            }
            cal_six_report_t sr{};
            const int32_t rc = cal_six_compute(cp, g, CAL_EQ9_TOL_MPS2, &nom_a,
                                               nom_g.present ? &nom_g : nullptr, nullptr, &cal, &sr);
            if (rc == -SINS_ECAL_EQ9)
                refuse("eq. 9 fails: |a| - g = %.3f mg in pose %s (tolerance %.1f mg)",
                       sr.norm_err_mps2[sr.worst_pose] / g * 1e3, kFace[sr.worst_pose],
                       CAL_EQ9_TOL_MPS2 / g * 1e3);
            if (rc < 0) refuse("six-position result refused: %s", sins_strerror(rc));
            json_t *six = json_array();
            for (int f = 0; f < 6; f++) {
                json_t *e = json_object();
                json_object_set_new(e, "face", json_string(kFace[f]));
                json_object_set_new(e, "pose", json_integer(pick[f]));
                json_object_set_new(e, "mean_a", jarr(cp[f].mean_a, 4));
                json_object_set_new(e, "mean_g", jarr(cp[f].mean_g, 4));
                json_object_set_new(e, "var_a", jarr(cp[f].var_a, 4));
                json_object_set_new(e, "var_g", jarr(cp[f].var_g, 4));
                json_object_set_new(e, "n", json_integer(cp[f].n));
                json_array_append_new(six, e);
            }
            json_object_set_new(rep, "six_position_poses", six);
            std::printf("six-position: poses used:");
            for (int f = 0; f < 6; f++) std::printf(" %s=#%d", kFace[f], pick[f]);
            std::printf("; eq. 9 max |a| - g = %.4f mg (pose %s)\n",
                        sr.max_abs_err_mps2 / g * 1e3, kFace[sr.worst_pose]);
        } else if (method == "lsq") {
            if (ps.size() < kLsqMinPoses)
                refuse("lsq needs at least %zu well-spread poses; %zu found", kLsqMinPoses, ps.size());
            Eigen::Matrix3Xd m(3, Eigen::Index(ps.size()));
            for (size_t k = 0; k < ps.size(); k++)
                for (int j = 0; j < 3; j++) m(j, Eigen::Index(k)) = ps[k].mean[REC_AX + j];
            const LsqResult lr = fit_lsq(m, g, nom_a.scale_nom);
            if (!(lr.cond < kCondMax))
                refuse("poses too alike: condition of J^T J %.3g (max %.0e); turn the board "
                       "to more different orientations", lr.cond, kCondMax);
            const Triad t = triad_of(lr.p);
            for (int i = 0; i < 3; i++) {
                for (int j = 0; j < 3; j++) cal.accel.K[i][j] = t.K(i, j);
                cal.accel.scale[i] = t.s[i];
                cal.accel.bias[i] = t.b[i];
            }
            std::printf("lsq: %d iterations, condition of scaled J^T J %.3g\n", lr.iters, lr.cond);
            std::printf("parameters (frame: x along A_x, y in the plane of A_x and A_y), +- 1 "
                        "standard error:\n");
            const double lsb_mg = nom_a.scale_nom * g * 1e-3;  // counts per mg
            const char *mn[3] = {"A_y toward x", "A_z toward x", "A_z toward y"};
            for (int j = 0; j < 3; j++)
                std::printf("  misalignment %-13s %10.1f +- %.1f urad\n", mn[j],
                            std::asin(std::min(1.0, std::max(-1.0, lr.p[j] / std::sqrt(1 + lr.p[j] * lr.p[j])))) * 1e6,
                            lr.se[j] * 1e6);
            for (int j = 0; j < 3; j++)
                std::printf("  scale A_%c %12.5f +- %.5f counts/(m/s^2)  (%+.0f ppm of nominal)\n",
                            "xyz"[j], lr.p[3 + j], lr.se[3 + j], (lr.p[3 + j] / nom_a.scale_nom - 1) * 1e6);
            for (int j = 0; j < 3; j++)
                std::printf("  bias  A_%c %12.3f +- %.3f counts  (%.3f mg)\n", "xyz"[j], lr.p[6 + j],
                            lr.se[6 + j], lr.p[6 + j] / lsb_mg);
            json_object_set_new(params, "p", jarr(lr.p.data(), 9));
            json_object_set_new(params, "stderr", jarr(lr.se.data(), 9));
            json_object_set_new(params, "names", json_pack("[sssssssss]", "k_yx", "k_zx", "k_zy", "s_x",
                                                           "s_y", "s_z", "b_x", "b_y", "b_z"));
            json_object_set_new(params, "cond", json_real(lr.cond));
            // Diagonal accelerometer: m0 = w . x + b0 over the poses.
            if (d.has(REC_A0)) {
                const Eigen::Matrix3d Ki = t.K.inverse();
                Eigen::MatrixXd A(Eigen::Index(ps.size()), 4);
                Eigen::VectorXd y(Eigen::Index(ps.size()));
                for (size_t k = 0; k < ps.size(); k++) {
                    const Eigen::Vector3d x = Ki * (m.col(Eigen::Index(k)) - t.b).cwiseQuotient(t.s);
                    A.row(Eigen::Index(k)) << x.transpose(), 1.0;
                    y[Eigen::Index(k)] = ps[k].mean[REC_A0];
                }
                const Eigen::Vector4d c = A.colPivHouseholderQr().solve(y);
                const double dof = double(ps.size()) - 4.0;
                const double s2 = (A * c - y).squaredNorm() / dof;
                const Eigen::Vector4d se = ((A.transpose() * A).inverse().diagonal() * s2).cwiseSqrt();
                const Eigen::Vector3d w = c.head<3>();
                for (int j = 0; j < 3; j++) cal.accel.Kp[j] = w[j] / w.norm();
                cal.accel.scale[3] = w.norm();
                cal.accel.bias[3] = c[3];
                std::printf("  A_0: u_0 = (%.6f, %.6f, %.6f), scale %.5f counts/(m/s^2) +- %.5f "
                            "(per component), bias %.3f +- %.3f counts\n",
                            cal.accel.Kp[0], cal.accel.Kp[1], cal.accel.Kp[2], w.norm(), se.head<3>().maxCoeff(),
                            c[3], se[3]);
                json_object_set_new(params, "a0_w_b0", jarr(c.data(), 4));
                json_object_set_new(params, "a0_stderr", jarr(se.data(), 4));
            }
            set_k0(cal.accel);
        } else {
            usage();
            json_decref(rep);
            json_decref(warnings);
            json_decref(params);
            params = nullptr;
            return 2;
        }

        // Gyro biases over all still periods; K0 from the turns.
        double wsum = 0;
        for (const Pose &p : ps) wsum += p.n;
        if (nom_g.present != 0 && method == "lsq") {
            for (int k = 0; k < 4; k++) {
                if (!d.has(REC_GX + k)) continue;
                double s = 0;
                for (const Pose &p : ps) s += p.mean[REC_GX + k] * p.n;
                cal.gyro.bias[k] = s / wsum;
            }
        }
        if (method == "lsq" && gyro && d.has(REC_G0) && !ps.empty()) {
            // Moving samples: between the first and last still period, not still.
            std::vector<uint8_t> still(d.n, 0);
            for (size_t w = 0; w < sg.still_win.size(); w++)
                if (sg.still_win[w]) std::fill(still.begin() + long(w * sg.win), still.begin() + long((w + 1) * sg.win), 1);
            Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
            Eigen::Vector3d sy = Eigen::Vector3d::Zero();
            size_t nm = 0;
            const double fs = d.hdr.gyro_fs_counts;
            for (size_t i = ps.front().i1; i < ps.back().i0; i++) {
                if (still[i]) continue;
                Eigen::Vector3d y;
                bool sat = std::abs(d.v[REC_G0][i]) >= fs;
                for (int j = 0; j < 3; j++) {
                    sat = sat || std::abs(d.v[REC_GX + j][i]) >= fs;
                    y[j] = (d.v[REC_GX + j][i] - cal.gyro.bias[j]) / cal.gyro.scale[j];
                }
                if (sat) continue;
                S += y * y.transpose();
                sy += y * (d.v[REC_G0][i] - cal.gyro.bias[3]);
                nm++;
            }
            const double lmin = nm ? Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S / double(nm)).eigenvalues().minCoeff() : 0.0;
            if (nm < 3 * d.hdr.rate_hz || lmin < 0.01) {
                std::printf("gyro K0: kept nominal (the turns do not excite all three axes: %zu "
                            "moving samples, weakest axis %.3f rad/s RMS; need >= 0.1)\n",
                            nm, std::sqrt(std::max(0.0, lmin)));
                json_array_append_new(warnings, json_string("gyro K0 not fitted: not enough rotation"));
            } else {
                const Eigen::Vector3d c = S.ldlt().solve(sy);
                double ss = 0;  // residual of the fit, counts
                for (size_t i = ps.front().i1; i < ps.back().i0; i++) {
                    if (still[i]) continue;
                    Eigen::Vector3d y;
                    for (int j = 0; j < 3; j++) y[j] = (d.v[REC_GX + j][i] - cal.gyro.bias[j]) / cal.gyro.scale[j];
                    const double e = d.v[REC_G0][i] - cal.gyro.bias[3] - c.dot(y);
                    ss += e * e;
                }
                const Eigen::Vector3d se = (S.inverse().diagonal() * ss / double(nm - 3)).cwiseSqrt();
                for (int j = 0; j < 3; j++) cal.gyro.Kp[j] = c[j] / c.norm();
                cal.gyro.scale[3] = c.norm();
                std::printf("gyro K0 from %zu moving samples (%.1f s): u_0 = (%.6f, %.6f, %.6f), "
                            "scale %.4f counts/(rad/s), fit residual %.2f counts RMS, stderr of "
                            "s_0 u_0 %.4f\n",
                            nm, double(nm) / d.hdr.rate_hz, cal.gyro.Kp[0], cal.gyro.Kp[1],
                            cal.gyro.Kp[2], c.norm(), std::sqrt(ss / double(nm)), se.maxCoeff());
                json_object_set_new(params, "g0_c", jarr(c.data(), 3));
                json_object_set_new(params, "g0_c_stderr", jarr(se.data(), 3));
            }
            set_k0(cal.gyro);
        }
        if (method == "lsq") {
            // Noise: pooled one-sample sigma over the still periods.
            for (int k = 0; k < 4; k++) {
                for (int t2 = 0; t2 < 2; t2++) {
                    const int s = (t2 == 0 ? REC_AX : REC_GX) + k;
                    double v = 0;
                    for (const Pose &p : ps) v += p.var[s] * p.n;
                    double sd = d.has(s) ? std::sqrt(v / wsum) : 1.0;
                    if (!(sd > 0)) sd = 1.0 / std::sqrt(12.0);
                    (t2 == 0 ? cal.accel : cal.gyro).noise[k] = sd;
                }
            }
            cal.accel.has_noise = cal.gyro.has_noise = true;
        }
        if (gyro)
            std::printf("gyro biases (counts): %.3f %.3f %.3f %.3f (still periods; Earth rate "
                        "included)\n",
                        cal.gyro.bias[0], cal.gyro.bias[1], cal.gyro.bias[2], cal.gyro.bias[3]);
        // The one admission (sins/admit.h): what sins-replay and the board will
        // accept, nothing written that they would refuse.
        cal_where_t where{};
        if (const int32_t rc = cal_admit(&cal, &board, &where); rc < 0)
            refuse("the fitted calibration is not admitted: %s%s%s: %s", where.triad ? where.triad : "",
                   where.triad ? "." : "", where.field ? where.field : "", sins_strerror(rc));

        for (Pose &p : ps) p.err_after = norm_err(cal.accel, p, g);
        std::printf("poses found: %zu\n", ps.size());
        std::printf("  #   t0 (s)   t1 (s)       n  face  off-face (deg)  |a|-g before (mg)  after (mg)\n");
        json_t *jp = json_array();
        for (size_t k = 0; k < ps.size(); k++) {
            const Pose &p = ps[k];
            std::printf("%3zu %8.2f %8.2f %7u  %-4s  %14.2f  %17.3f  %10.4f\n", k, p.t0_s, p.t1_s, p.n,
                        kFace[p.face], std::acos(std::min(1.0, p.face_cos)) * 180 / kPi,
                        p.err_before / g * 1e3, p.err_after / g * 1e3);
            json_t *e = json_object();
            json_object_set_new(e, "t0_s", json_real(p.t0_s));
            json_object_set_new(e, "t1_s", json_real(p.t1_s));
            json_object_set_new(e, "n", json_integer(p.n));
            json_object_set_new(e, "face", json_string(kFace[p.face]));
            json_object_set_new(e, "mean", jarr(p.mean, REC_NSENS));
            json_object_set_new(e, "err_before_mps2", json_real(p.err_before));
            json_object_set_new(e, "err_after_mps2", json_real(p.err_after));
            json_array_append_new(jp, e);
        }
        const double rb = rms_of(ps, false), ra = rms_of(ps, true);
        std::printf("residual RMS of |a| - g over the poses: uncalibrated (nominal) %.4f m/s^2 = "
                    "%.3f mg; calibrated %.6f m/s^2 = %.4f mg\n",
                    rb, rb / g * 1e3, ra, ra / g * 1e3);
        std::printf("noise, one sample, counts: accel %.3f %.3f %.3f %.3f", cal.accel.noise[0],
                    cal.accel.noise[1], cal.accel.noise[2], cal.accel.noise[3]);
        if (gyro)
            std::printf("; gyro %.3f %.3f %.3f %.3f", cal.gyro.noise[0], cal.gyro.noise[1],
                        cal.gyro.noise[2], cal.gyro.noise[3]);
        std::printf("\n");
        json_object_set_new(rep, "tool", json_string("sins-calib"));
        json_object_set_new(rep, "method", json_string(method.c_str()));
        json_object_set_new(rep, "poses", jp);
        json_object_set_new(rep, "rms_before_mps2", json_real(rb));
        json_object_set_new(rep, "rms_after_mps2", json_real(ra));
        json_object_set_new(rep, "params", params);
        params = nullptr;
        json_object_set_new(rep, "warnings", warnings);
        warnings = nullptr;
        json_t *top = json_object();
        json_object_set_new(top, "report", rep);
        rep = nullptr;
        char *text = json_dumps(top, JSON_REAL_PRECISION(17) | JSON_COMPACT);
        json_decref(top);
        char e2[512];
        const int src = cal_json_save(o.out, &cal, text, e2, sizeof e2);
        std::free(text);
        if (src != 0) {
            std::fprintf(stderr, "%s\n", e2);
            return 2;
        }
        std::printf("wrote %s (%s)\n", o.out, method.c_str());
        return 0;
    } catch (const Refusal &r) {
        if (rep) json_decref(rep);
        if (warnings) json_decref(warnings);
        if (params) json_decref(params);
        std::fflush(stdout);
        std::printf("REFUSED: %s\n", r.why.c_str());
        std::fprintf(stderr, "%s: cannot calibrate (%s): %s\n", o.in,
                     method.empty() ? "-" : method.c_str(), r.why.c_str());
        return 2;
    }
}

}  // namespace

int main(int argc, char **argv)
{
    // --method noise has its own options (calib/noise.cpp)
    for (int i = 1; i < argc; i++)
        if (std::strcmp(argv[i], "--method=noise") == 0 ||
            (std::strcmp(argv[i], "--method") == 0 && i + 1 < argc && std::strcmp(argv[i + 1], "noise") == 0))
            return noise_main(argc, argv);
    Options o;
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        if (a == "-o" && i + 1 < argc) {
            o.out = argv[++i];
        } else if (a == "--method" && i + 1 < argc) {
            o.method = argv[++i];
            if (o.method != "lsq" && o.method != "six-position") {
                std::fprintf(stderr, "sins-calib: unknown method '%s'\n", o.method.c_str());
                usage();
                return 2;
            }
        } else if (a.rfind("--method=", 0) == 0) {
            o.method = a.substr(9);
            if (o.method != "lsq" && o.method != "six-position") {
                std::fprintf(stderr, "sins-calib: unknown method '%s'\n", o.method.c_str());
                usage();
                return 2;
            }
        } else if ((a.empty() || a[0] != '-' || a == "-") && o.in == nullptr) {
            o.in = argv[i];
        } else {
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
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s: %s\n", o.in, e.what());
        return 2;
    }
}
