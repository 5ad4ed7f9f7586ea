// segment.cpp - the recording in memory and the still periods and poses
// found in it (docs/calibration.md "Finding the poses"); small helpers the
// methods share (calib.hpp).
#include "calib.hpp"
#include "plot_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <memory>

namespace sins_calib {

namespace {
constexpr double kWindowS = 0.2;       // variance window
constexpr double kThreshFactor = 4.0;  // still: variance < factor * 20th percentile
// The gyro's: 16 (4 x in standard deviation). A pose held by a hand or on a
// soft surface oscillates at a few tenths of a deg/s: the T265 recording has
// 7 such poses (gyro standard deviation 0.25-0.54 deg/s against 0.11-0.14 at
// rest, the accel's hardly above rest) that a factor of 4 threw away; their
// pose means are as good for the accel fit, and the gravity direction moves
// by a few hundredths of a degree over such a still.
constexpr double kGyroThreshFactor = 16.0;
constexpr double kMergeRad = 2e-3;     // consecutive still periods closer than this: one pose
}  // namespace

const char *const kFace[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

void refuse(const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    throw Refusal{buf};
}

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
        calib_progress_read(r->fd, d.t_us.size());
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
    sg.th_g = kGyroThreshFactor * std::max(quantile(vg, 0.2), 3.0 / 12.0);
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

json_t *jarr(const double *v, int n)
{
    json_t *a = json_array();
    for (int i = 0; i < n; i++) json_array_append_new(a, json_real(std::isfinite(v[i]) ? v[i] : 0.0));
    return a;
}

void set_k0(cal_quad_t &q)
{
    double inv[3][3];
    (void)cal_inv3(q.K, inv);
    for (int j = 0; j < 3; j++) q.K0[j] = q.Kp[0] * inv[0][j] + q.Kp[1] * inv[1][j] + q.Kp[2] * inv[2][j];
}

Eigen::Vector3d correct(const cal_quad_t &q, const Eigen::Vector3d &m)
{
    Eigen::Matrix3d K;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) K(i, j) = q.K[i][j];
    Eigen::Vector3d d;
    for (int j = 0; j < 3; j++) d[j] = (m[j] - q.bias[j]) / q.scale[j];
    return K.inverse() * d;
}

double norm_err(const cal_quad_t &q, const Pose &p, double g)
{
    return correct(q, Eigen::Vector3d(p.mean[REC_AX], p.mean[REC_AY], p.mean[REC_AZ])).norm() - g;
}

}  // namespace sins_calib
