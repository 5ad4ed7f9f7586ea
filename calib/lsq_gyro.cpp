// lsq_gyro.cpp - the gyro triad without a rate table: the rotation
// integrated from the calibrated gyros between two still poses must carry
// the gravity direction measured before the turn onto the one measured
// after it (docs/calibration.md "Gyro triad from the turns"). Then G_0
// against the calibrated triad. Everything in the accelerometers' frame.
#include "lsq.hpp"
#include "plot_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sins_calib {

namespace {

constexpr size_t kMinTurns = 8;        // 12 parameters, 2 constraints per turn, margin
constexpr double kAxisRmsMin = 0.1;    // rad: RMS rotation about the weakest direction
constexpr double kCondMax = 1e8;       // column-scaled J^T J
constexpr double kHuber = 2.5;         // robust loss: quadratic within 2.5 sigma
constexpr double kEdgeAlpha = 1e-3;    // still edges: false-cut probability per run
constexpr double kEdgeWinS = 0.02;     // still edges: moving mean over 20 ms (at least 4 samples)
constexpr int kNt = 12;                // the triad: a[6] (axes), s[3], b[3]
constexpr int kNp = kNt + 9;           // and h[9]: h[3 i + j] = s_i g_ij, counts per m/s^2
// g-sensitivity (docs/calibration.md "Gyro g-sensitivity"): fitted when the
// still runs' specific forces spread at least kGsensSpreadMin g RMS about
// their weakest direction, written when the fit is significant (joint
// chi-square at kGsensAlpha).
constexpr double kGsensSpreadMin = 0.2;
constexpr double kGsensZ = 3.090;      // the normal quantile of 1 - kGsensAlpha
constexpr double kGsensAlpha = 1e-3;
const Eigen::Matrix3d kH0 = Eigen::Matrix3d::Zero();

using VecP = Eigen::Matrix<double, kNp, 1>;
using MatP = Eigen::Matrix<double, kNp, kNp>;

Eigen::Matrix3d axes_of(const VecP &th)
{
    Eigen::Matrix3d K;
    K.row(0) = Eigen::RowVector3d(1, th[0], th[1]).normalized();
    K.row(1) = Eigen::RowVector3d(th[2], 1, th[3]).normalized();
    K.row(2) = Eigen::RowVector3d(th[4], th[5], 1).normalized();
    return K;
}

// omega = A (m - b), A = K^-1 D^-1.
Eigen::Matrix3d a_of(const Eigen::Matrix3d &K, const Eigen::Vector3d &s)
{
    return K.inverse() * s.cwiseInverse().asDiagonal();
}

Eigen::Matrix3d a_of(const VecP &th) { return a_of(axes_of(th), th.segment<3>(6)); }

// H = D G (row i: s_i g_i, counts per m/s^2): the counts gyro i adds per
// m/s^2 of specific force, so that omega = A (m - b - H f).
Eigen::Matrix3d h_of(const VecP &th)
{
    Eigen::Matrix3d H;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) H(i, j) = th[kNt + 3 * i + j];
    return H;
}

// The samples the fit reads: times (s), gyro counts, and the counts
// interpolated at the middle of each sample interval (cubic Lagrange
// through samples i-1 .. i+2: fourth-order midpoint values for the
// Runge-Kutta step; linear in the counts, so A (mid - b) is the rate).
// With the specific force f (the calibrated accel triad, m/s^2) of each
// sample and at each midpoint likewise, for the g-sensitivity.
struct Series {
    std::vector<double> t;
    std::vector<Eigen::Vector3d> m;
    std::vector<Eigen::Vector3d> mid;  // mid[i]: at (t[i] + t[i+1]) / 2
    std::vector<Eigen::Vector3d> f, fmid;
};

inline Eigen::Vector4d qmul_vec(const Eigen::Vector4d &q, const Eigen::Vector3d &w)
{
    // 0.5 q (x) (0, w), q = (w, x, y, z)
    return 0.5 * Eigen::Vector4d(-q[1] * w[0] - q[2] * w[1] - q[3] * w[2],
                                 q[0] * w[0] + q[2] * w[2] - q[3] * w[1],
                                 q[0] * w[1] - q[1] * w[2] + q[3] * w[0],
                                 q[0] * w[2] + q[1] * w[1] - q[2] * w[0]);
}

Eigen::Matrix3d rot_of(const Eigen::Vector4d &q)
{
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
}

// The values v (counts, or forces) at time x by Lagrange interpolation
// through the samples i-1 .. i+2 (those inside the recording).
Eigen::Vector3d counts_at(const Series &s, const std::vector<Eigen::Vector3d> &v, size_t i, double x)
{
    const size_t lo = i > 0 ? i - 1 : i;
    const size_t hi = std::min(s.t.size() - 1, i + 2);
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (size_t j = lo; j <= hi; j++) {
        double l = 1.0;
        for (size_t k = lo; k <= hi; k++)
            if (k != j) l *= (x - s.t[k]) / (s.t[j] - s.t[k]);
        y += l * v[j];
    }
    return y;
}

// The series of a recording: times from its first sample, gyro counts,
// midpoint counts, and the specific force under the accel calibration qa.
Series series_of(const Data &d, const cal_quad_t &qa)
{
    Series s;
    s.t.resize(d.n);
    s.m.resize(d.n);
    for (size_t i = 0; i < d.n; i++) {
        s.t[i] = double(d.t_us[i] - d.t_us[0]) * 1e-6;
        s.m[i] = Eigen::Vector3d(d.v[REC_GX][i], d.v[REC_GY][i], d.v[REC_GZ][i]);
    }
    // The time base: a sensor samples on its own steady clock, and a
    // logger's stamps add jitter (the T265's are printed to 10 ms at 200 Hz,
    // and sins-import --retime puts every repeated one 5 ms after the last:
    // 61 steps of 10 ms remain where the stamps catch up, each a 0.5 %
    // error of the rotation through a turn at 2 rad/s). When every stamp
    // lies within 2 periods of the least-squares line through them (no
    // missing rows), the line is the time base; otherwise the stamps.
    if (d.n > 2) {
        const double n = double(d.n), im = 0.5 * (n - 1);
        double tm = 0, sxy = 0, sxx = 0;
        for (size_t i = 0; i < d.n; i++) tm += s.t[i];
        tm /= n;
        for (size_t i = 0; i < d.n; i++) {
            sxy += (double(i) - im) * (s.t[i] - tm);
            sxx += (double(i) - im) * (double(i) - im);
        }
        const double dt = sxy / sxx, t0 = tm - dt * im;
        double worst = 0;
        for (size_t i = 0; i < d.n; i++) worst = std::max(worst, std::fabs(s.t[i] - (t0 + dt * double(i))));
        if (dt > 0 && worst <= 2.0 * dt && worst > 1e-9)
            for (size_t i = 0; i < d.n; i++) s.t[i] = t0 + dt * double(i);
    }
    s.mid.resize(d.n);
    s.f.resize(d.n);
    s.fmid.resize(d.n);
    for (size_t i = 0; i < d.n; i++)
        s.f[i] = correct(qa, Eigen::Vector3d(d.v[REC_AX][i], d.v[REC_AY][i], d.v[REC_AZ][i]));
    for (size_t i = 0; i + 1 < d.n; i++) {
        const double x = 0.5 * (s.t[i] + s.t[i + 1]);
        s.mid[i] = counts_at(s, s.m, i, x);
        s.fmid[i] = counts_at(s, s.f, i, x);
    }
    return s;
}

// The rotation over samples [a, b]: C (body at a -> body at b, a vector in
// frame b is C^T times it in frame a), by fourth-order Runge-Kutta on the
// quaternion with midpoint rates from cubic interpolation; the rate is
// A (m - b - H f) (H: the g-sensitivity, counts per m/s^2). With M, P and
// Q: the integrals (trapezoidal) of C_f(t) (x) (m - b - H f)^T, of C_f(t)
// and of C_f(t) f_j(t) (Q's columns 3 j .. 3 j + 2), C_f the rotation from
// a to t, for the Jacobian.
Eigen::Matrix3d integrate(const Series &s, size_t a, size_t b, const Eigen::Matrix3d &A,
                          const Eigen::Vector3d &bias, const Eigen::Matrix3d &H, Eigen::Matrix<double, 3, 9> *M,
                          Eigen::Matrix3d *P, Eigen::Matrix<double, 3, 9> *Q)
{
    Eigen::Vector4d q(1, 0, 0, 0);
    Eigen::Matrix3d Cprev = Eigen::Matrix3d::Identity();
    Eigen::Vector3d yprev = s.m[a] - bias - H * s.f[a];
    Eigen::Vector3d fprev = s.f[a];
    if (M != nullptr) {
        M->setZero();
        P->setZero();
        Q->setZero();
    }
    Eigen::Vector3d w0 = A * yprev;
    for (size_t i = a; i < b; i++) {
        const double h = s.t[i + 1] - s.t[i];
        const Eigen::Vector3d f1 = s.f[i + 1];
        const Eigen::Vector3d y1 = s.m[i + 1] - bias - H * f1;
        const Eigen::Vector3d w1 = A * y1;
        const Eigen::Vector3d wm = A * (s.mid[i] - bias - H * s.fmid[i]);
        const Eigen::Vector4d k1 = qmul_vec(q, w0);
        const Eigen::Vector4d k2 = qmul_vec(q + 0.5 * h * k1, wm);
        const Eigen::Vector4d k3 = qmul_vec(q + 0.5 * h * k2, wm);
        const Eigen::Vector4d k4 = qmul_vec(q + h * k3, w1);
        q += (h * (1.0 / 6.0)) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        // RK4 keeps |q| = 1 to O((h w)^5) per step: renormalised every 32
        // steps (and at the end), not every step (a divide and a root per
        // step were a third of sins-calib's time on an hour at 1 kHz).
        if (((i - a) & 31u) == 31u) q.normalize();
        if (M != nullptr) {
            const Eigen::Matrix3d C = rot_of(q);
            for (int ax = 0; ax < 3; ax++)
                for (int c = 0; c < 3; c++)
                    M->col(3 * ax + c) += 0.5 * h * (Cprev.col(ax) * yprev[c] + C.col(ax) * y1[c]);
            *P += 0.5 * h * (Cprev + C);
            for (int j = 0; j < 3; j++)
                Q->block<3, 3>(0, 3 * j) += 0.5 * h * (Cprev * fprev[j] + C * f1[j]);
            Cprev = C;
        }
        fprev = f1;
        yprev = y1;
        w0 = w1;
    }
    q.normalize();
    return rot_of(q);
}

Eigen::Matrix3d skew(const Eigen::Vector3d &v)
{
    Eigen::Matrix3d S;
    S << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
    return S;
}

double angle_between(const Eigen::Vector3d &u, const Eigen::Vector3d &v)
{
    return std::atan2(u.cross(v).norm(), u.dot(v));
}

struct Problem {
    const Series *s = nullptr;
    std::vector<StillRun> *runs = nullptr;
    std::vector<Turn> *turns = nullptr;
    std::vector<uint8_t> use_turn;  // 0: left out (held out, or saturated)
    double sig_w = 1e-3;            // still residual, one sample, rad/s
    double sig_t = 1e-3;            // turn residual, rad
    std::vector<double> w_run;      // robust weights of the stills
    bool gsens = false;             // h fitted (else held at 0, its columns zero)
};

// Residuals (normalised: turn (3 each), then stills (3 each)) and, with J,
// their Jacobian (analytic for the turns through the integrals M and P,
// dA by differences of the 3x3).
double evaluate(const Problem &pb, const VecP &th, Eigen::VectorXd *r, Eigen::MatrixXd *J, bool robust)
{
    const Eigen::Matrix3d A = a_of(th);
    const Eigen::Vector3d bias = th.segment<3>(9);
    const Eigen::Matrix3d Hg = h_of(th);
    const auto &turns = *pb.turns;
    const auto &runs = *pb.runs;
    const Eigen::Index nr = Eigen::Index(3 * (turns.size() + runs.size()));
    if (r != nullptr) r->setZero(nr);
    if (J != nullptr) J->setZero(nr, kNp);
    Eigen::Matrix3d dA[9];
    if (J != nullptr) {
        for (int j = 0; j < 9; j++) {
            const double hstep = j < 6 ? 1e-7 : 1e-7 * th[j];
            VecP p1 = th, p2 = th;
            p1[j] += hstep;
            p2[j] -= hstep;
            dA[j] = (a_of(p1) - a_of(p2)) / (2 * hstep);
        }
    }
    double cost = 0;
    for (size_t k = 0; k < turns.size(); k++) {
        if (!pb.use_turn[k]) continue;
        const Turn &tn = turns[k];
        Eigen::Matrix<double, 3, 9> M, Q;
        Eigen::Matrix3d P;
        const Eigen::Matrix3d C =
            integrate(*pb.s, tn.a, tn.b, A, bias, Hg, J ? &M : nullptr, J ? &P : nullptr, J ? &Q : nullptr);
        const Eigen::Vector3d p = C.transpose() * runs[size_t(tn.from)].g_unit;
        const Eigen::Vector3d e = runs[size_t(tn.to)].g_unit - p;
        const double w = robust ? std::sqrt(tn.weight) : 1.0;
        const double sc = w / pb.sig_t;
        cost += (sc * e).squaredNorm();
        if (r != nullptr) r->segment<3>(Eigen::Index(3 * k)) = sc * e;
        if (J != nullptr) {
            const Eigen::Matrix3d Ct = C.transpose();
            const Eigen::Matrix3d dr = -skew(p) * Ct;  // d e / d phi(in frame a)
            for (int j = 0; j < 9; j++) {
                Eigen::Matrix<double, 9, 1> v;
                for (int ax = 0; ax < 3; ax++)
                    for (int c = 0; c < 3; c++) v[3 * ax + c] = dA[j](ax, c);
                J->block<3, 1>(Eigen::Index(3 * k), j) = sc * dr * (M * v);
            }
            J->block<3, 3>(Eigen::Index(3 * k), 9) = sc * dr * (-P * A);
            if (pb.gsens)  // d omega / d h_ij = -A e_i f_j
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        J->block<3, 1>(Eigen::Index(3 * k), kNt + 3 * i + j) =
                            -sc * dr * (Q.block<3, 3>(0, 3 * j) * A.col(i));
        }
    }
    const Eigen::Index off = Eigen::Index(3 * turns.size());
    for (size_t j = 0; j < runs.size(); j++) {
        const StillRun &sr = runs[j];
        const double w = robust ? std::sqrt(pb.w_run[j]) : 1.0;
        const double sc = w * std::sqrt(sr.n) / pb.sig_w;
        const Eigen::Vector3d y = sr.gyro_mean - bias - Hg * sr.f_mean;
        const Eigen::Vector3d e = A * y;
        cost += (sc * e).squaredNorm();
        if (r != nullptr) r->segment<3>(off + Eigen::Index(3 * j)) = sc * e;
        if (J != nullptr) {
            for (int q = 0; q < 9; q++) J->block<3, 1>(off + Eigen::Index(3 * j), q) = sc * dA[q] * y;
            J->block<3, 3>(off + Eigen::Index(3 * j), 9) = -sc * A;
            if (pb.gsens)
                for (int i = 0; i < 3; i++)
                    for (int c = 0; c < 3; c++)
                        J->block<3, 1>(off + Eigen::Index(3 * j), kNt + 3 * i + c) = -sc * A.col(i) * sr.f_mean[c];
        }
    }
    return cost;
}

// Levenberg-Marquardt with Marquardt's diagonal scaling.
VecP solve(const Problem &pb, VecP th, int max_it, int *iters)
{
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    double cost = evaluate(pb, th, &r, &J, true);
    double lambda = 1e-3;
    int it = 0;
    for (; it < max_it; it++) {
        const MatP H = J.transpose() * J;
        const VecP gr = J.transpose() * r;
        bool improved = false;
        VecP step = VecP::Zero();
        for (int tries = 0; tries < 20 && !improved; tries++) {
            MatP Hl = H;
            for (int j = 0; j < kNp; j++) Hl(j, j) += H(j, j) > 0 ? lambda * H(j, j) : 1.0;  // 0: held
            step = Hl.ldlt().solve(-gr);
            VecP tn = th + step;
            if (!(tn.segment<3>(6).minCoeff() > 0)) {
                lambda *= 10;
                continue;
            }
            const double cn = evaluate(pb, tn, nullptr, nullptr, true);
            if (std::isfinite(cn) && cn <= cost) {
                th = tn;
                const bool flat = cost - cn <= 1e-10 * cost;
                cost = evaluate(pb, th, &r, &J, true);
                lambda = std::max(lambda / 10, 1e-12);
                improved = true;
                if (flat) max_it = it + 1;
            } else {
                lambda *= 10;
            }
        }
        if (!improved) break;
        bool small = true;  // far below any standard error
        for (int j = 0; j < kNp; j++) {
            const double typ = j < 6 ? 1e-8 : (j < 9 ? 1e-8 * th[j] : (j < kNt ? 1e-5 : 1e-7));
            small = small && std::fabs(step[j]) < typ;
        }
        if (small) break;
    }
    if (iters != nullptr) *iters = it;
    return th;
}

// Robust weights (Huber on the norm of each turn's and each still's
// normalised residual) and the two noise scales from the residuals (1.4826
// MAD, never below the floors).
void reweight(Problem &pb, const VecP &th, double sig_t_floor, double sig_w_floor)
{
    const Eigen::Matrix3d A = a_of(th);
    const Eigen::Vector3d bias = th.segment<3>(9);
    const Eigen::Matrix3d Hg = h_of(th);
    auto &turns = *pb.turns;
    const auto &runs = *pb.runs;
    std::vector<double> et, ew;
    std::vector<double> en(turns.size(), 0.0);
    for (size_t k = 0; k < turns.size(); k++) {
        if (!pb.use_turn[k]) continue;
        const Eigen::Matrix3d C = integrate(*pb.s, turns[k].a, turns[k].b, A, bias, Hg, nullptr, nullptr, nullptr);
        const Eigen::Vector3d e = runs[size_t(turns[k].to)].g_unit - C.transpose() * runs[size_t(turns[k].from)].g_unit;
        en[k] = e.norm();
        et.push_back(e.norm());
    }
    std::vector<double> eg(runs.size(), 0.0);
    for (size_t j = 0; j < runs.size(); j++) {
        eg[j] = (A * (runs[j].gyro_mean - bias - Hg * runs[j].f_mean)).norm() * std::sqrt(runs[j].n);
        ew.push_back(eg[j]);
    }
    // a 2-d (turn) or 3-d (still) residual norm: its median is about 1.18 / 1.54 sigma
    pb.sig_t = std::max(sig_t_floor, quantile(et, 0.5) / 1.18);
    pb.sig_w = std::max(sig_w_floor, quantile(ew, 0.5) / 1.54);
    for (size_t k = 0; k < turns.size(); k++) {
        const double z = en[k] / pb.sig_t;
        turns[k].weight = z <= kHuber ? 1.0 : kHuber / z;
    }
    pb.w_run.assign(runs.size(), 1.0);
    for (size_t j = 0; j < runs.size(); j++) {
        const double z = eg[j] / pb.sig_w;
        pb.w_run[j] = z <= kHuber ? 1.0 : kHuber / z;
    }
}

// The full robust fit from th: Huber IRLS around Levenberg-Marquardt.
VecP robust_fit(Problem &pb, VecP th, double sig_t_floor, double sig_w_floor, int max_outer, int *iters)
{
    int total = 0;
    std::vector<double> wprev;
    for (int o = 0; o < max_outer; o++) {
        reweight(pb, th, sig_t_floor, sig_w_floor);
        std::vector<double> w;
        for (const Turn &t : *pb.turns) w.push_back(t.weight);
        w.insert(w.end(), pb.w_run.begin(), pb.w_run.end());
        bool same = o > 0 && w.size() == wprev.size();
        for (size_t k = 0; same && k < w.size(); k++) same = std::fabs(w[k] - wprev[k]) < 1e-3;
        if (same) break;  // the weights settled: the last solve stands
        wprev = w;
        int it = 0;
        th = solve(pb, th, 30, &it);
        total += it;
    }
    reweight(pb, th, sig_t_floor, sig_w_floor);
    if (iters != nullptr) *iters = total;
    return th;
}

Eigen::Vector3d rotvec(const Eigen::Matrix3d &C)
{
    const Eigen::AngleAxisd aa(C);
    return aa.axis() * aa.angle();
}

// Sample-exact still edges: within each still run, the moving mean of L
// samples of every gyro and accel axis must stay within z sigma / sqrt(L)
// of the run's mean, z chosen for a false cut with probability kEdgeAlpha
// per run (Bonferroni over its samples and the six axes). The first
// failure on each side of the run's middle is an edge.
std::vector<StillRun> still_runs(const Data &d, const Segmentation &sg, const Series &s, double *z_out,
                                 size_t *L_out, size_t *trimmed, size_t *dropped)
{
    std::vector<std::pair<std::pair<size_t, size_t>, int>> all;
    for (size_t p = 0; p < sg.poses.size(); p++)
        for (const auto &r : sg.poses[p].runs) all.push_back({r, int(p)});
    std::sort(all.begin(), all.end());
    const size_t L = std::max<size_t>(4, size_t(std::lround(kEdgeWinS * d.hdr.rate_hz)));
    *L_out = L;
    *trimmed = 0;
    *dropped = 0;
    std::vector<StillRun> out;
    double zmax = 0;
    for (const auto &e : all) {
        const Pose &p = sg.poses[size_t(e.second)];
        size_t i0 = e.first.first, i1 = e.first.second;
        if (i1 - i0 < 2 * L) continue;
        const double N = double(i1 - i0);
        const double z = std::sqrt(2.0 * std::log(6.0 * N / kEdgeAlpha));
        zmax = std::max(zmax, z);
        double mu[6], th[6];
        const int col[6] = {REC_GX, REC_GY, REC_GZ, REC_AX, REC_AY, REC_AZ};
        for (int c = 0; c < 6; c++) {
            double sum = 0;
            for (size_t i = i0; i < i1; i++) sum += d.v[col[c]][i];
            mu[c] = sum / N;
            th[c] = z * std::sqrt(std::max(p.var[col[c]], 1.0 / 12.0) / double(L)) * double(L);
        }
        // moving sums over [i, i + L)
        const size_t nw = i1 - i0 - L + 1;
        std::vector<uint8_t> bad(nw, 0);
        double ms[6] = {0};
        for (size_t i = i0; i < i0 + L; i++)
            for (int c = 0; c < 6; c++) ms[c] += d.v[col[c]][i] - mu[c];
        for (size_t w = 0; w < nw; w++) {
            for (int c = 0; c < 6; c++)
                if (std::fabs(ms[c]) > th[c]) bad[w] = 1;
            if (w + 1 < nw)
                for (int c = 0; c < 6; c++) ms[c] += double(d.v[col[c]][i0 + w + L]) - double(d.v[col[c]][i0 + w]);
        }
        const size_t mid = nw / 2;
        size_t a = 0, b = nw;  // windows [a, b) pass on both sides of mid
        for (size_t w = mid + 1; w-- > 0;)
            if (bad[w]) {
                a = w + 1;
                break;
            }
        for (size_t w = mid; w < nw; w++)
            if (bad[w]) {
                b = w;
                break;
            }
        const size_t n0 = i0 + a, n1 = b > a ? i0 + b - 1 + L : n0;
        if (n0 != i0 || n1 != i1) (*trimmed)++;
        if (n1 <= n0 || double(n1 - n0) < 0.25 * d.hdr.rate_hz) {
            (*dropped)++;  // no quiet 0.25 s about its middle: no still run
            continue;
        }
        StillRun sr;
        sr.i0 = n0;
        sr.i1 = n1;
        sr.pose = e.second;
        sr.n = double(n1 - n0);
        Eigen::Vector3d fm = Eigen::Vector3d::Zero(), gm = Eigen::Vector3d::Zero();
        for (size_t i = n0; i < n1; i++) {
            fm += s.f[i];
            gm += s.m[i];
        }
        sr.f_mean = fm / sr.n;
        sr.g_unit = sr.f_mean.normalized();
        sr.gyro_mean = gm / sr.n;
        out.push_back(sr);
    }
    *z_out = zmax;
    return out;
}

// The upper quantile of chi-square with k degrees of freedom at the normal
// quantile z (Wilson-Hilferty; within 1 % for k >= 3 at z = 3.09).
double chi2_upper(double k, double z)
{
    const double a = 2.0 / (9.0 * k);
    return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

json_t *jrows(const double (*m)[3], int n)
{
    json_t *a = json_array();
    for (int i = 0; i < n; i++) json_array_append_new(a, jarr(m[i], 3));
    return a;
}

// The g-sensitivity of the fit (docs/calibration.md "Gyro g-sensitivity"):
// g_i = h_i / s_i, rad/s per m/s^2, with the standard error se(h_i) / s_i
// (the scale's own relative error, ~1e-4, left out); written into cal when
// the joint chi-square of the twelve (nine without G_0) against their
// covariance is beyond its 1 - kGsensAlpha quantile and every component is
// within the board's admission limit (CAL_GSENS_MAX). Prints the table;
// writes params.gsens. True when written.
bool gsens_report(const GyroLsq &out, bool fitted, const char *why, double spread_g,
                  const Eigen::Matrix<double, 9, 9> &cov_h, const Eigen::Matrix<double, 9, 1> &se_h, double s0,
                  const Eigen::Vector3d &k0, const Eigen::Matrix3d &cov_k0, const LsqOptions &opt, sins_cal_t &cal,
                  json_t *params, json_t *warnings)
{
    json_t *jg = json_object();
    json_object_set_new(params, "gsens", jg);
    json_object_set_new(jg, "units", json_string("rad/s per m/s^2"));
    json_object_set_new(jg, "spread_g", json_real(spread_g));
    json_object_set_new(jg, "fitted", json_boolean(fitted));
    cal.has_gsens = false;
    if (!fitted) {
        json_object_set_new(jg, "written", json_false());
        json_object_set_new(jg, "why", json_string(why));
        std::printf("gyro g-sensitivity: not fitted (%s); none written\n", why);
        if (!opt.no_gsens) {
            char w[320];
            std::snprintf(w, sizeof w, "gyro g-sensitivity not fitted: %s", why);
            json_array_append_new(warnings, json_string(w));
        }
        return false;
    }
    double g[4][3] = {}, se[4][3] = {};
    Eigen::Matrix<double, 9, 1> h;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            h[3 * i + j] = out.H(i, j);
            g[i][j] = out.H(i, j) / out.s[i];
            se[i][j] = se_h[3 * i + j] / out.s[i];
        }
    double chi2 = h.dot(cov_h.ldlt().solve(h));
    int k = 9;
    if (s0 > 0) {
        for (int j = 0; j < 3; j++) {
            g[3][j] = k0[j] / s0;
            se[3][j] = std::sqrt(std::max(0.0, cov_k0(j, j))) / s0;
        }
        chi2 += k0.dot(cov_k0.ldlt().solve(k0));
        k += 3;
    }
    const double lim = chi2_upper(double(k), kGsensZ);
    double gmax = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 3; j++) gmax = std::max(gmax, std::fabs(g[i][j]));
    const bool significant = chi2 > lim;
    const bool admitted = gmax <= CAL_GSENS_MAX;
    const double dpg = 180.0 / kPi * cal.g_mps2;  // rad/s per m/s^2 -> deg/s per g
    std::printf("gyro g-sensitivity (deg/s per g along the accelerometers' x, y, z, +- 1 standard error):\n");
    for (int i = 0; i < (s0 > 0 ? 4 : 3); i++)
        std::printf("  G_%c %+9.5f +- %.5f  %+9.5f +- %.5f  %+9.5f +- %.5f\n", "xyz0"[i], g[i][0] * dpg,
                    se[i][0] * dpg, g[i][1] * dpg, se[i][1] * dpg, g[i][2] * dpg, se[i][2] * dpg);
    const char *verdict = !significant ? "not significant: none written"
                          : !admitted  ? "beyond the board's admission limit: none written"
                                       : "significant: written (gyro.gsens)";
    std::printf("  joint chi-square %.1f over %d components (limit %.1f at p = %.0e): %s\n", chi2, k, lim,
                kGsensAlpha, verdict);
    json_object_set_new(jg, "g", jrows(g, 4));
    json_object_set_new(jg, "stderr", jrows(se, 4));
    json_object_set_new(jg, "chi2", json_real(chi2));
    json_object_set_new(jg, "dof", json_integer(k));
    json_object_set_new(jg, "chi2_limit", json_real(lim));
    json_object_set_new(jg, "significant", json_boolean(significant));
    json_object_set_new(jg, "written", json_boolean(significant && admitted));
    if (significant && !admitted) {
        char w[200];
        std::snprintf(w, sizeof w, "gyro g-sensitivity %.3g rad/s per m/s^2 beyond the board's limit %.3g: not written",
                      gmax, CAL_GSENS_MAX);
        json_array_append_new(warnings, json_string(w));
        json_object_set_new(jg, "why", json_string("beyond the admission limit"));
    } else if (!significant) {
        json_object_set_new(jg, "why", json_string("not significant"));
    }
    if (significant && admitted) {
        cal.has_gsens = true;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 3; j++) cal.gsens[i][j] = g[i][j];
    }
    return cal.has_gsens;
}

}  // namespace

GyroLsq lsq_gyro(const Data &d, const Segmentation &sg, const LsqOptions &opt, sins_cal_t &cal,
                 const cal_nominal_t &nom, json_t *params, json_t *warnings)
{
    GyroLsq out;
    const Series s = series_of(d, cal.accel);
    double z = 0;
    size_t L = 0, trimmed = 0, dropped = 0;
    out.runs = still_runs(d, sg, s, &z, &L, &trimmed, &dropped);
    std::printf("gyro triad from the turns: %zu still runs, edges to the sample (moving mean of %zu "
                "samples within %.2f sigma of the run's mean; %zu runs trimmed, %zu left out)\n",
                out.runs.size(), L, z, trimmed, dropped);
    // Turns between consecutive still runs; a saturated one is left out.
    const double fs = d.hdr.gyro_fs_counts;
    size_t nsat = 0;
    // (consecutive runs of one pose are a bump, not a turn: left out)
    for (size_t k = 0; k + 1 < out.runs.size(); k++) {
        if (out.runs[k].pose == out.runs[k + 1].pose) continue;
        Turn t;
        t.a = out.runs[k].i1 - 1;
        t.b = out.runs[k + 1].i0;
        t.from = int(k);
        t.to = int(k + 1);
        bool sat = false;
        for (size_t i = t.a; i <= t.b && !sat; i++)
            for (int j = 0; j < 3; j++) sat = sat || std::fabs(s.m[i][j]) >= fs;
        if (sat) {
            nsat++;
            continue;
        }
        out.turns.push_back(t);
    }
    if (out.turns.size() < kMinTurns)
        refuse("gyro: too few turns between still poses: %zu usable (saturated: %zu; still periods with "
               "no quiet middle: %zu; need >= %zu); turn the board between more poses",
               out.turns.size(), nsat, dropped, kMinTurns);

    Problem pb;
    pb.s = &s;
    pb.runs = &out.runs;
    pb.turns = &out.turns;
    pb.use_turn.assign(out.turns.size(), 1);
    pb.w_run.assign(out.runs.size(), 1.0);
    // The g-sensitivity: the still runs' gyro means move with the specific
    // force (b + H f), so their forces must spread about every direction
    // (RMS about the weakest, in g); else it is held at zero and not written.
    double gs_spread = 0;
    Eigen::Vector3d gs_weak = Eigen::Vector3d::Zero();
    {
        Eigen::Vector3d fb = Eigen::Vector3d::Zero();
        for (const StillRun &r : out.runs) fb += r.f_mean;
        fb /= double(out.runs.size());
        Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
        for (const StillRun &r : out.runs) S += (r.f_mean - fb) * (r.f_mean - fb).transpose();
        S /= double(out.runs.size());
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
        gs_spread = std::sqrt(std::max(0.0, es.eigenvalues()[0])) / cal.g_mps2;
        gs_weak = es.eigenvectors().col(0);
    }
    char gs_why[256] = "";
    if (opt.no_gsens)
        std::snprintf(gs_why, sizeof gs_why, "--no-gsens");
    else if (!(gs_spread >= kGsensSpreadMin))
        std::snprintf(gs_why, sizeof gs_why,
                      "the still poses' specific force spreads only %.3f g RMS about (%.2f, %.2f, %.2f) (need "
                      ">= %.1f g): hold the board in more distinct attitudes",
                      gs_spread, gs_weak[0], gs_weak[1], gs_weak[2], kGsensSpreadMin);
    pb.gsens = gs_why[0] == '\0';
    // Noise floors: one gyro sample (rad/s, nominal scale), and the gravity
    // direction of a still run (accel noise over its samples, twice).
    double vg = 0, va = 0, wn = 0;
    for (const Pose &p : sg.poses) {
        for (int j = 0; j < 3; j++) {
            vg += p.var[REC_GX + j] * p.n;
            va += p.var[REC_AX + j] * p.n;
        }
        wn += 3.0 * p.n;
    }
    const double sig_w_floor = std::sqrt(std::max(vg / wn, 1.0 / 12.0)) / nom.scale_nom;
    double nmin = 1e300;
    for (const StillRun &r : out.runs) nmin = std::min(nmin, r.n);
    const double sig_t_floor =
        0.5 * std::sqrt(std::max(va / wn, 1.0 / 12.0) / nmin) / (cal.accel.scale[0] * cal.g_mps2);

    // Start: nominal axes, biases from the stills, and the common scale
    // factor that best turns gravity: the median gravity-direction error
    // over (at most 40, evenly spread) turns, searched over 0.1 .. 10 x
    // nominal in 13 steps of x 1.47, then over +- one step around the best
    // in 16 steps of 5 %: convergence from scales far off; LM takes it
    // from within 3 %.
    VecP th = VecP::Zero();
    Eigen::Vector3d b0 = Eigen::Vector3d::Zero();
    double nsum = 0;
    for (const StillRun &r : out.runs) {
        b0 += r.gyro_mean * r.n;
        nsum += r.n;
    }
    b0 /= nsum;
    th.segment<3>(9) = b0;
    const size_t stride = (out.turns.size() + 39) / 40;
    auto median_err = [&](double c) {
        VecP t2 = th;
        t2.segment<3>(6).setConstant(nom.scale_nom * c);
        const Eigen::Matrix3d A = a_of(t2);
        std::vector<double> e;
        for (size_t k = 0; k < out.turns.size(); k += stride) {
            const Turn &tn = out.turns[k];
            const Eigen::Matrix3d C = integrate(s, tn.a, tn.b, A, b0, kH0, nullptr, nullptr, nullptr);
            e.push_back(angle_between(out.runs[size_t(tn.to)].g_unit, C.transpose() * out.runs[size_t(tn.from)].g_unit));
        }
        return quantile(e, 0.5);
    };
    double best = HUGE_VAL, best_c = 1.0;
    const double lstep = (std::log(10.0) - std::log(0.1)) / 12.0;
    for (int k = 0; k <= 12; k++) {
        const double c = std::exp(std::log(0.1) + lstep * k);
        const double med = median_err(c);
        if (med < best) {
            best = med;
            best_c = c;
        }
    }
    const double c0 = best_c;
    for (int k = -8; k <= 8; k++) {
        const double c = c0 * std::exp(lstep * k / 8.0);
        const double med = k == 0 ? best : median_err(c);
        if (med < best) {
            best = med;
            best_c = c;
        }
    }
    th.segment<3>(6).setConstant(nom.scale_nom * best_c);
    // Observability: the turns' rotations must reach every direction.
    {
        const Eigen::Matrix3d A = a_of(th);
        Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
        for (const Turn &tn : out.turns) {
            const Eigen::Vector3d f = rotvec(integrate(s, tn.a, tn.b, A, b0, kH0, nullptr, nullptr, nullptr));
            S += f * f.transpose();
        }
        S /= double(out.turns.size());
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
        const double lmin = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
        const Eigen::Vector3d v = es.eigenvectors().col(0);
        json_object_set_new(params, "gyro_weakest_rotation_rad", json_real(lmin));
        if (lmin < kAxisRmsMin)
            refuse("gyro: the turns are about too few axes: about (%.2f, %.2f, %.2f) only %.3f rad RMS "
                   "over %zu turns (need >= %.1f); turn the board about all three axes",
                   v[0], v[1], v[2], lmin, out.turns.size(), kAxisRmsMin);
    }
    int iters = 0;
    th = robust_fit(pb, th, sig_t_floor, sig_w_floor, 8, &iters);
    // Standard errors and the condition of the column-scaled J^T J.
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    const double cost = evaluate(pb, th, &r, &J, true);
    MatP H = J.transpose() * J;
    for (int j = 0; j < kNp; j++)
        if (!(H(j, j) > 0)) H(j, j) = 1.0;  // a parameter held (the g-sensitivity not fitted)
    const VecP cn = H.diagonal().cwiseSqrt().cwiseMax(1e-300);
    const MatP Hn = cn.cwiseInverse().asDiagonal() * H * cn.cwiseInverse().asDiagonal();
    Eigen::SelfAdjointEigenSolver<MatP> es(Hn);
    const double lmn = es.eigenvalues().minCoeff(), lmx = es.eigenvalues().maxCoeff();
    const double cond = lmn > 0 ? lmx / lmn : HUGE_VAL;
    if (!(cond < kCondMax))
        refuse("gyro: the turns cannot separate the parameters: condition of J^T J %.3g (max %.0e); "
               "turn the board about all three axes, both ways", cond, kCondMax);
    const double dof = 2.0 * double(out.turns.size()) + 3.0 * double(out.runs.size()) - (pb.gsens ? kNp : kNt);
    const double chi = dof > 0 ? cost / dof : 1.0;
    MatP cov = H.inverse() * std::max(1.0, chi);
    if (!pb.gsens) {
        cov.bottomRows<kNp - kNt>().setZero();
        cov.rightCols<kNp - kNt>().setZero();
    }
    const VecP se = cov.diagonal().cwiseMax(0.0).cwiseSqrt();

    out.K = axes_of(th);
    out.s = th.segment<3>(6);
    out.b = th.segment<3>(9);
    out.H = h_of(th);
    out.fitted = true;
    const Eigen::Matrix3d A = a_of(th);
    json_t *jt = json_array();
    double ss = 0, mx = 0, nw = 0;
    size_t down = 0;
    for (Turn &tn : out.turns) {
        const Eigen::Matrix3d C = integrate(s, tn.a, tn.b, A, out.b, out.H, nullptr, nullptr, nullptr);
        tn.err_rad = angle_between(out.runs[size_t(tn.to)].g_unit, C.transpose() * out.runs[size_t(tn.from)].g_unit);
        ss += tn.err_rad * tn.err_rad;
        mx = std::max(mx, tn.err_rad);
        nw += 1;
        if (tn.weight < 1.0) down++;
    }
    const double rms = std::sqrt(ss / nw);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) cal.gyro.K[i][j] = out.K(i, j);
        cal.gyro.scale[i] = out.s[i];
        cal.gyro.bias[i] = out.b[i];
    }
    std::printf("gyro: %zu turns, %d iterations, condition of scaled J^T J %.3g, start %.3f x nominal "
                "scale; robust loss (Huber, %.1f sigma): %zu turns down-weighted\n",
                out.turns.size(), iters, cond, best_c, kHuber, down);
    std::printf("gyro parameters (the accelerometers' frame), +- 1 standard error:\n");
    const char *an[6] = {"G_x toward y", "G_x toward z", "G_y toward x", "G_y toward z", "G_z toward x",
                         "G_z toward y"};
    for (int j = 0; j < 6; j++) std::printf("  axis %-13s %10.1f +- %.1f urad\n", an[j], th[j] * 1e6, se[j] * 1e6);
    for (int j = 0; j < 3; j++)
        std::printf("  scale G_%c %12.5f +- %.5f counts/(rad/s)  (%+.0f ppm of nominal)\n", "xyz"[j],
                    out.s[j], se[6 + j], (out.s[j] / nom.scale_nom - 1) * 1e6);
    for (int j = 0; j < 3; j++)
        std::printf("  bias  G_%c %12.4f +- %.4f counts  (%.5f deg/s)\n", "xyz"[j], out.b[j], se[9 + j],
                    out.b[j] / out.s[j] * 180.0 / kPi);
    std::printf("gyro fit residual: gravity direction after each turn, RMS %.4f deg, max %.4f deg over "
                "%zu turns\n",
                rms * 180 / kPi, mx * 180 / kPi, out.turns.size());
    json_object_set_new(params, "gyro_p", jarr(th.data(), kNt));
    json_object_set_new(params, "gyro_stderr", jarr(se.data(), kNt));
    json_object_set_new(params, "gyro_names",
                        json_pack("[ssssssssssss]", "a_xy", "a_xz", "a_yx", "a_yz", "a_zx", "a_zy", "s_x",
                                  "s_y", "s_z", "b_x", "b_y", "b_z"));
    json_object_set_new(params, "gyro_cond", json_real(cond));
    json_object_set_new(params, "gyro_turn_rms_rad", json_real(rms));
    json_object_set_new(params, "gyro_turn_max_rad", json_real(mx));
    json_object_set_new(params, "gyro_start_scale_factor", json_real(best_c));
    json_object_set_new(params, "gyro_edge_window", json_integer(json_int_t(L)));
    json_object_set_new(params, "gyro_edge_z", json_real(z));

    // Leave-one-pose-out: without the turns into and out of each pose, the
    // parameters by one Gauss-Newton step from the full solution (exact to
    // first order: at the optimum J^T r = 0, so the step is
    // (H - J_p^T J_p)^-1 J_p^T r_p), then those turns' gravity direction
    // error. th_loo[p]: the triad without pose p (G_0's held-out check
    // below uses it too).
    std::vector<VecP> th_loo(sg.poses.size(), th);
    {
        double s2 = 0;
        size_t n2 = 0;
        for (size_t p = 0; p < sg.poses.size(); p++) {
            calib_progress("gyro held out", p, sg.poses.size());
            MatP Hp = H;
            VecP gp = VecP::Zero();
            std::vector<size_t> held;
            for (size_t k = 0; k < out.turns.size(); k++) {
                const bool touch = out.runs[size_t(out.turns[k].from)].pose == int(p) ||
                                   out.runs[size_t(out.turns[k].to)].pose == int(p);
                if (!touch) continue;
                held.push_back(k);
                const auto Jk = J.block<3, kNp>(Eigen::Index(3 * k), 0);
                Hp -= Jk.transpose() * Jk;
                gp += Jk.transpose() * r.segment<3>(Eigen::Index(3 * k));
            }
            for (size_t j = 0; j < out.runs.size(); j++) {
                if (out.runs[j].pose != int(p)) continue;
                const Eigen::Index o = Eigen::Index(3 * (out.turns.size() + j));
                const auto Jk = J.block<3, kNp>(o, 0);
                Hp -= Jk.transpose() * Jk;
                gp += Jk.transpose() * r.segment<3>(o);
            }
            if (held.empty()) continue;
            const VecP tl = th + Hp.ldlt().solve(gp);
            th_loo[p] = tl;
            const Eigen::Matrix3d Al = a_of(tl);
            for (size_t k : held) {
                const Turn &tn = out.turns[k];
                const Eigen::Matrix3d C =
                    integrate(s, tn.a, tn.b, Al, tl.segment<3>(9), h_of(tl), nullptr, nullptr, nullptr);
                const double e = angle_between(out.runs[size_t(tn.to)].g_unit,
                                               C.transpose() * out.runs[size_t(tn.from)].g_unit);
                out.turns[k].loo_rad = std::max(out.turns[k].loo_rad, e);
            }
        }
        for (const Turn &tn : out.turns)
            if (tn.loo_rad >= 0) {
                s2 += tn.loo_rad * tn.loo_rad;
                n2++;
            }
        const double lr = n2 ? std::sqrt(s2 / double(n2)) : 0.0;
        json_object_set_new(params, "gyro_loo_rms_rad", json_real(lr));
        std::printf("gyro held out (leave-one-pose-out): gravity direction after each turn, RMS %.4f deg "
                    "over %zu turns\n",
                    lr * 180 / kPi, n2);
    }
    for (const Turn &tn : out.turns) {
        json_t *e = json_object();
        json_object_set_new(e, "t0_s", json_real(s.t[tn.a]));
        json_object_set_new(e, "t1_s", json_real(s.t[tn.b]));
        json_object_set_new(e, "err_rad", json_real(tn.err_rad));
        json_object_set_new(e, "loo_rad", json_real(tn.loo_rad));
        json_object_set_new(e, "weight", json_real(tn.weight));
        json_array_append_new(jt, e);
    }
    json_object_set_new(params, "gyro_turns", jt);

    // G_0 against the calibrated triad, over the stills and the turns the
    // triad fit trusted (weight 1): m_0 = c . omega + b_0 + k_0 . f, Huber
    // IRLS (k_0 = s_0 g_0: G_0's g-sensitivity, fitted when the triad's is).
    using Vec7 = Eigen::Matrix<double, 7, 1>;  // c[3], b_0, k_0[3]
    using Mat7 = Eigen::Matrix<double, 7, 7>;
    Eigen::Vector3d k0 = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov_k0 = Eigen::Matrix3d::Zero();
    double s0 = 0;  // G_0's scale, counts/(rad/s)
    // the regressors of sample i: omega from a triad (A, bias, H), 1, f
    auto x0 = [&](size_t i, const Eigen::Matrix3d &Am, const Eigen::Vector3d &bm, const Eigen::Matrix3d &Hm) {
        const Eigen::Vector3d w = Am * (s.m[i] - bm - Hm * s.f[i]);
        Vec7 x;
        x << w, 1.0, (pb.gsens ? s.f[i] : Eigen::Vector3d::Zero());
        return x;
    };
    if (d.has(REC_G0)) {
        struct Span {
            size_t i0, i1;
            int run, turn;  // the still run or the turn it is (-1: not that)
        };
        std::vector<Span> spans;
        for (size_t j = 0; j < out.runs.size(); j++)
            spans.push_back({out.runs[j].i0, out.runs[j].i1, int(j), -1});
        for (size_t k = 0; k < out.turns.size(); k++)
            if (out.turns[k].weight >= 1.0) spans.push_back({out.turns[k].a + 1, out.turns[k].b, -1, int(k)});
        double sd0 = 0, nn = 0;
        for (const Pose &p : sg.poses) {
            sd0 += p.var[REC_G0] * p.n;
            nn += p.n;
        }
        sd0 = std::sqrt(std::max(sd0 / nn, 1.0 / 12.0));
        Vec7 c = Vec7::Zero();
        Mat7 N = Mat7::Zero();
        double ssr = 0, wsum = 0;
        size_t cnt = 0;
        std::vector<double> wts;  // the last pass's weights, sample by sample over the spans
        for (int pass = 0; pass < 4; pass++) {
            N.setZero();
            Vec7 rhs = Vec7::Zero();
            ssr = 0;
            wsum = 0;
            cnt = 0;
            wts.clear();
            for (const Span &sp : spans)
                for (size_t i = sp.i0; i < sp.i1; i++) {
                    const Vec7 x = x0(i, A, out.b, out.H);
                    const double y = d.v[REC_G0][i];
                    double wt = 1.0;
                    if (pass > 0) {
                        const double e = std::fabs(y - c.dot(x)) / sd0;
                        wt = e <= kHuber ? 1.0 : kHuber / e;
                        ssr += wt * (y - c.dot(x)) * (y - c.dot(x));
                        wsum += wt;
                    }
                    N += wt * x * x.transpose();
                    rhs += wt * x * y;
                    wts.push_back(wt);
                    cnt++;
                }
            if (!pb.gsens) N.bottomRightCorner<3, 3>() += Eigen::Matrix3d::Identity();  // k_0 held at 0
            c = N.ldlt().solve(rhs);
        }
        const double np0 = pb.gsens ? 7.0 : 4.0;
        const double s2 = wsum > np0 ? ssr / (wsum - np0) : 0.0;
        const Mat7 cov0 = N.inverse() * s2;
        const Vec7 se0 = cov0.diagonal().cwiseMax(0.0).cwiseSqrt();
        const Eigen::Vector3d w = c.head<3>();
        s0 = w.norm();
        if (pb.gsens) {
            k0 = c.tail<3>();
            cov_k0 = cov0.bottomRightCorner<3, 3>();
        }
        for (int j = 0; j < 3; j++) cal.gyro.Kp[j] = w[j] / w.norm();
        cal.gyro.scale[3] = w.norm();
        cal.gyro.bias[3] = c[3];
        std::printf("  G_0 against the calibrated triad (%zu samples): u_0 = (%.6f, %.6f, %.6f), scale "
                    "%.4f counts/(rad/s) +- %.4f, bias %.4f +- %.4f counts, fit residual %.3f counts RMS\n",
                    cnt, cal.gyro.Kp[0], cal.gyro.Kp[1], cal.gyro.Kp[2], w.norm(), se0.head<3>().maxCoeff(),
                    c[3], se0[3], std::sqrt(s2));
        json_object_set_new(params, "g0_c_b0", jarr(c.data(), 4));
        json_object_set_new(params, "g0_stderr", jarr(se0.data(), 4));
        json_object_set_new(params, "g0_resid_rms_counts", json_real(std::sqrt(s2)));

        // G_0's residual m_0 - c . omega - b_0 over the turns' samples (where
        // the rate is not zero): in-sample, and held out (leave-one-pose-out:
        // for each pose, G_0 refitted without the pose's stills and the
        // turns into and out of it, with omega from the triad refitted
        // without them (th_loo), the full fit's robust weights kept; then
        // those turns' samples; of the two refits that hold a turn out, the
        // larger residual).
        auto touches = [&](const Span &sp, int p) {
            if (sp.run >= 0) return out.runs[size_t(sp.run)].pose == p;
            const Turn &tn = out.turns[size_t(sp.turn)];
            return out.runs[size_t(tn.from)].pose == p || out.runs[size_t(tn.to)].pose == p;
        };
        // The refits by sums over each span: x = T z, z = (m, 1, f) (T from
        // the triad's A, b, H), so a refit's normal equations are
        // T (sum over its spans of w z z^T) T^T and a turn's sum of squares
        // y.y - 2 v . (z y) + v^T (z z^T) v with v = T^T c: each refit is a
        // pass over the spans, not over their samples.
        struct ZSum {
            Mat7 zw = Mat7::Zero(), zz = Mat7::Zero();  // sums of w z z^T (the fit's weights) and z z^T
            Vec7 zwy = Vec7::Zero(), zy = Vec7::Zero();
            double yy = 0;
        };
        std::vector<ZSum> zs(spans.size());
        for (size_t k = 0, wi = 0; k < spans.size(); k++)
            for (size_t i = spans[k].i0; i < spans[k].i1; i++, wi++) {
                Vec7 zv;
                zv << s.m[i], 1.0, s.f[i];
                const double y = d.v[REC_G0][i];
                const Mat7 zz = zv * zv.transpose();
                zs[k].zw += wts[wi] * zz;
                zs[k].zwy += (wts[wi] * y) * zv;
                zs[k].zz += zz;
                zs[k].zy += y * zv;
                zs[k].yy += y * y;
            }
        auto t_of = [&](const Eigen::Matrix3d &Am, const Eigen::Vector3d &bm, const Eigen::Matrix3d &Hm) {
            Mat7 T = Mat7::Zero();
            T.topLeftCorner<3, 3>() = Am;
            T.block<3, 1>(0, 3) = -Am * bm;
            T(3, 3) = 1.0;
            if (pb.gsens) {
                T.topRightCorner<3, 3>() = -Am * Hm;
                T.bottomRightCorner<3, 3>().setIdentity();
            }
            return T;
        };
        auto turn_ss = [&](size_t k, const Mat7 &T, const Vec7 &cm) {
            const Vec7 v = T.transpose() * cm;
            return std::max(0.0, zs[k].yy - 2.0 * v.dot(zs[k].zy) + v.dot(zs[k].zz * v));
        };
        std::vector<double> ss_loo(spans.size(), -1.0);
        double ss_in = 0, n_in = 0;
        const Mat7 T_fit = t_of(A, out.b, out.H);
        for (size_t k = 0; k < spans.size(); k++)
            if (spans[k].turn >= 0) {
                ss_in += turn_ss(k, T_fit, c);
                n_in += double(spans[k].i1 - spans[k].i0);
            }
        // On a long recording the poses held out are at most kG0LooPoses,
        // spread evenly (a one-hour 300-pose file: every 7th; the held-out
        // figure is then over their turns).
        constexpr size_t kG0LooPoses = 48;
        const size_t every = (sg.poses.size() + kG0LooPoses - 1) / kG0LooPoses;
        for (size_t p = 0; p < sg.poses.size(); p += every) {
            calib_progress("G_0 held out", p, sg.poses.size());
            bool any = false;
            for (const Span &sp : spans) any = any || (sp.turn >= 0 && touches(sp, int(p)));
            if (!any) continue;
            const Mat7 T = t_of(a_of(th_loo[p]), th_loo[p].segment<3>(9), h_of(th_loo[p]));
            Mat7 Zp = Mat7::Zero();
            Vec7 zp = Vec7::Zero();
            for (size_t k = 0; k < spans.size(); k++)
                if (!touches(spans[k], int(p))) {
                    Zp += zs[k].zw;
                    zp += zs[k].zwy;
                }
            Mat7 Np = T * Zp * T.transpose();
            if (!pb.gsens) Np.bottomRightCorner<3, 3>() += Eigen::Matrix3d::Identity();
            const Vec7 cp = Np.ldlt().solve(T * zp);
            for (size_t k = 0; k < spans.size(); k++)
                if (spans[k].turn >= 0 && touches(spans[k], int(p)))
                    ss_loo[k] = std::max(ss_loo[k], turn_ss(k, T, cp));
        }
        double ss_out = 0, n_out = 0;
        size_t n_turns = 0;
        for (size_t k = 0; k < spans.size(); k++)
            if (ss_loo[k] >= 0) {
                ss_out += ss_loo[k];
                n_out += double(spans[k].i1 - spans[k].i0);
                n_turns++;
            }
        const double r_in = n_in > 0 ? std::sqrt(ss_in / n_in) : 0.0;
        const double r_out = n_out > 0 ? std::sqrt(ss_out / n_out) : 0.0;
        const double dps = 180.0 / kPi / w.norm();  // counts of G_0 -> deg/s
        std::printf("  G_0 over the %zu turns (%.0f samples): fit residual %.4f counts RMS (%.5f deg/s); held "
                    "out (leave-one-pose-out) %.4f counts RMS (%.5f deg/s)\n",
                    n_turns, n_out, r_in, r_in * dps, r_out, r_out * dps);
        json_object_set_new(params, "g0_turn_rms_counts", json_real(r_in));
        json_object_set_new(params, "g0_loo_rms_counts", json_real(r_out));
        json_object_set_new(params, "g0_turn_samples", json_integer(json_int_t(n_out)));
    }
    // what follows (the positions, --eval-stills) uses the calibration as written
    if (!gsens_report(out, pb.gsens, gs_why, gs_spread, cov.block<9, 9>(kNt, kNt), se.tail<9>(),
                      d.has(REC_G0) ? s0 : 0.0, k0, cov_k0, opt, cal, params, warnings))
        out.H.setZero();
    set_k0(cal.gyro);
    return out;
}

void lsq_gyro_eval_stills(const Data &d, const GyroLsq &gy, const sins_cal_t &cal, const char *path,
                          json_t *params)
{
    // The intervals: one "i0 i1" a line (sample indices, both inside the
    // interval), '#' lines and blank lines ignored, each after the last.
    std::vector<std::pair<size_t, size_t>> iv;
    FILE *f = std::fopen(path, "r");
    if (f == nullptr) refuse("--eval-stills %s: cannot open", path);
    char line[256];
    int ln = 0;
    while (std::fgets(line, sizeof line, f) != nullptr) {
        ln++;
        const char *p = line;
        while (*p == ' ' || *p == '\t') p++;
        if (*p == '#' || *p == '\n' || *p == '\r' || *p == '\0') continue;
        unsigned long long a = 0, b = 0;
        char rest = 0;
        const int got = std::sscanf(p, "%llu %llu %c", &a, &b, &rest);
        const bool ok = got == 2 && p[0] != '-' && a < b && b < d.n && (iv.empty() || a > iv.back().second);
        if (!ok) {
            std::fclose(f);
            refuse("--eval-stills %s:%d: want \"i0 i1\", sample indices with i0 < i1 < %zu, after the "
                   "previous interval", path, ln, d.n);
        }
        iv.push_back({size_t(a), size_t(b)});
    }
    std::fclose(f);
    if (iv.size() < 2) refuse("--eval-stills %s: %zu intervals (need >= 2 for a turn)", path, iv.size());
    // The fitted triad, the gravity of each interval (the calibrated accel
    // mean over it), the rotation over [end of one, start of the next].
    const Series s = series_of(d, cal.accel);
    const Eigen::Matrix3d A = a_of(gy.K, gy.s);
    std::vector<Eigen::Vector3d> g(iv.size());
    for (size_t k = 0; k < iv.size(); k++) {
        Eigen::Vector3d am = Eigen::Vector3d::Zero();
        for (size_t i = iv[k].first; i <= iv[k].second; i++)
            am += Eigen::Vector3d(d.v[REC_AX][i], d.v[REC_AY][i], d.v[REC_AZ][i]);
        g[k] = correct(cal.accel, am / double(iv[k].second - iv[k].first + 1)).normalized();
    }
    json_t *errs = json_array();
    double ss = 0, mx = 0;
    for (size_t k = 0; k + 1 < iv.size(); k++) {
        const Eigen::Matrix3d C =
            integrate(s, iv[k].second, iv[k + 1].first, A, gy.b, gy.H, nullptr, nullptr, nullptr);
        const double e = angle_between(g[k + 1], C.transpose() * g[k]);
        ss += e * e;
        mx = std::max(mx, e);
        json_array_append_new(errs, json_real(e));
    }
    const size_t nt = iv.size() - 1;
    const double rms = std::sqrt(ss / double(nt));
    std::printf("gyro on the still intervals of %s (evaluated, not fitted): gravity direction after each "
                "turn, RMS %.4f deg, max %.4f deg over %zu turns\n",
                path, rms * 180 / kPi, mx * 180 / kPi, nt);
    json_t *o = json_object();
    json_object_set_new(o, "file", json_string(path));
    json_object_set_new(o, "turns", json_integer(json_int_t(nt)));
    json_object_set_new(o, "rms_rad", json_real(rms));
    json_object_set_new(o, "max_rad", json_real(mx));
    json_object_set_new(o, "err_rad", errs);
    json_object_set_new(params, "gyro_eval_stills", o);
}

}  // namespace sins_calib
