// allan.cpp - see allan.hpp.
#include "allan.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace allan {

std::vector<uint64_t> cluster_sizes(size_t n, double rate_hz, int per_decade)
{
    std::vector<uint64_t> ms;
    const uint64_t mmax = n / 10;
    if (mmax < 1) return ms;
    const double lmax = std::log10(double(mmax));
    for (int k = 0;; k++) {
        const double l = double(k) / per_decade;
        if (l > lmax + 1e-12) break;
        const uint64_t m = uint64_t(std::llround(std::pow(10.0, l)));
        if (m >= 1 && m <= mmax) ms.push_back(m);
    }
    ms.push_back(mmax);
    for (double t : {1.0, 10.0, 100.0, 1000.0}) {
        const double m = std::round(t * rate_hz);
        if (m >= 1 && m <= double(mmax)) ms.push_back(uint64_t(m));
    }
    std::sort(ms.begin(), ms.end());
    ms.erase(std::unique(ms.begin(), ms.end()), ms.end());
    return ms;
}

void oadev(const double *y, size_t n, double rate_hz, const std::vector<uint64_t> &ms,
           std::vector<double> &adev)
{
    adev.assign(ms.size(), 0.0);
    if (n < 2) return;
    double mean = 0;
    for (size_t i = 0; i < n; i++) mean += y[i];
    mean /= double(n);
    const double dt = 1.0 / rate_hz;
    std::vector<double> x(n + 1);
    x[0] = 0;
    double acc = 0;
    for (size_t i = 0; i < n; i++) {
        acc += (y[i] - mean) * dt;
        x[i + 1] = acc;
    }
    const double *px = x.data();
    for (size_t j = 0; j < ms.size(); j++) {
        const size_t m = size_t(ms[j]);
        if (m < 1 || 2 * m > n) continue;
        const size_t terms = n + 1 - 2 * m;
        // four independent sums: the loop is not bound by one add's latency
        double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
        size_t k = 0;
        for (; k + 4 <= terms; k += 4) {
            const double d0 = px[k + 2 * m] - 2 * px[k + m] + px[k];
            const double d1 = px[k + 1 + 2 * m] - 2 * px[k + 1 + m] + px[k + 1];
            const double d2 = px[k + 2 + 2 * m] - 2 * px[k + 2 + m] + px[k + 2];
            const double d3 = px[k + 3 + 2 * m] - 2 * px[k + 3 + m] + px[k + 3];
            s0 += d0 * d0;
            s1 += d1 * d1;
            s2 += d2 * d2;
            s3 += d3 * d3;
        }
        for (; k < terms; k++) {
            const double d = px[k + 2 * m] - 2 * px[k + m] + px[k];
            s0 += d * d;
        }
        const double tau = double(m) * dt;
        adev[j] = std::sqrt(((s0 + s1) + (s2 + s3)) / (2.0 * tau * tau * double(terms)));
    }
}

double edf(size_t n, uint64_t m, int alpha)
{
    const double N = double(n) + 1.0, md = double(m);  // phase points
    double e;
    if (alpha == -2)
        e = (N - 2.0) / (md * (N - 3.0) * (N - 3.0)) * ((N - 1.0) * (N - 1.0) - 3.0 * md * (N - 1.0) + 4.0 * md * md);
    else if (alpha == -1)
        e = md == 1 ? 2.0 * (N - 2.0) / (2.3 * N - 4.9) : 5.0 * N * N / (4.0 * md * (N + 3.0 * md));
    else
        e = (3.0 * (N - 1.0) / (2.0 * md) - 2.0 * (N - 2.0) / N) * 4.0 * md * md / (4.0 * md * md + 5.0);
    return std::max(1.0, e);
}

namespace {

// Non-negative least squares of A p ~ b for three columns: every subset of
// columns solved exactly, the best one with p >= 0 kept.
Eigen::Vector3d nnls3(const Eigen::MatrixXd &A, const Eigen::VectorXd &b)
{
    Eigen::Vector3d best = Eigen::Vector3d::Zero();
    double best_cost = b.squaredNorm();
    for (int mask = 1; mask < 8; mask++) {
        std::vector<int> cols;
        for (int j = 0; j < 3; j++)
            if (mask & (1 << j)) cols.push_back(j);
        Eigen::MatrixXd As(A.rows(), Eigen::Index(cols.size()));
        for (size_t c = 0; c < cols.size(); c++) As.col(Eigen::Index(c)) = A.col(cols[c]);
        if (As.rows() < As.cols()) continue;
        const Eigen::VectorXd ps = As.colPivHouseholderQr().solve(b);
        bool ok = ps.allFinite();
        for (Eigen::Index c = 0; c < ps.size(); c++) ok = ok && ps[c] >= 0;
        if (!ok) continue;
        const double cost = (As * ps - b).squaredNorm();
        if (cost < best_cost) {
            best_cost = cost;
            best.setZero();
            for (size_t c = 0; c < cols.size(); c++) best[cols[c]] = ps[Eigen::Index(c)];
        }
    }
    return best;
}

}  // namespace

double model(const Fit &f, double tau)
{
    const double fl = kFloor * f.bias_inst.value;
    return std::sqrt(f.white.value * f.white.value / tau + fl * fl +
                     f.rand_walk.value * f.rand_walk.value * tau / 3.0);
}

Fit fit(const std::vector<double> &tau, const std::vector<double> &adev, const std::vector<uint64_t> &ms,
        size_t n)
{
    Fit f;
    // the curve's minimum (over every point)
    f.adev_min = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < tau.size(); k++)
        if (adev[k] > 0 && adev[k] < f.adev_min) {
            f.adev_min = adev[k];
            f.tau_min = tau[k];
        }
    if (!std::isfinite(f.adev_min)) f.adev_min = 0;
    std::vector<size_t> use;
    for (size_t k = 0; k < tau.size(); k++)
        if (ms[k] >= kFitMinM && adev[k] > 0 && std::isfinite(adev[k])) use.push_back(k);
    if (use.size() < 3) {  // a short record: every point
        use.clear();
        for (size_t k = 0; k < tau.size(); k++)
            if (adev[k] > 0 && std::isfinite(adev[k])) use.push_back(k);
    }
    f.points = use.size();
    if (use.empty()) return f;
    const Eigen::Index R = Eigen::Index(use.size());
    // columns of the avar model, scaled to unit norm for the solver
    Eigen::MatrixXd Phi(R, 3);
    Eigen::VectorXd a(R), w(R);
    for (Eigen::Index r = 0; r < R; r++) {
        const size_t k = use[size_t(r)];
        Phi(r, 0) = 1.0 / tau[k];
        Phi(r, 1) = 1.0;
        Phi(r, 2) = tau[k] / 3.0;
        a[r] = adev[k] * adev[k];
        w[r] = std::sqrt(edf(n, ms[k]));
    }
    // after the first pass: each point weighted by the edf of its dominant term
    Eigen::VectorXd ref = a;  // relative errors: against the data first, then the model
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int it = 0; it < 4; it++) {
        Eigen::MatrixXd A(R, 3);
        Eigen::VectorXd b(R);
        for (Eigen::Index r = 0; r < R; r++) {
            A.row(r) = Phi.row(r) * (w[r] / ref[r]);
            b[r] = a[r] * w[r] / ref[r];
        }
        Eigen::Vector3d cn;
        for (int j = 0; j < 3; j++) {
            cn[j] = A.col(j).norm();
            if (cn[j] > 0) A.col(j) /= cn[j];
        }
        p = nnls3(A, b);
        for (int j = 0; j < 3; j++) p[j] = cn[j] > 0 ? p[j] / cn[j] : 0.0;
        const Eigen::VectorXd m = Phi * p;
        for (Eigen::Index r = 0; r < R; r++) {
            ref[r] = m[r] > 0 ? m[r] : a[r];
            const double c[3] = {p[0] * Phi(r, 0), p[1], p[2] * Phi(r, 2)};
            const int dom = int(std::max_element(c, c + 3) - c);
            w[r] = std::sqrt(edf(n, ms[use[size_t(r)]], -dom));
        }
    }
    f.white.value = std::sqrt(std::max(0.0, p[0]));
    f.bias_inst.value = std::sqrt(std::max(0.0, p[1])) / kFloor;
    f.rand_walk.value = std::sqrt(std::max(0.0, p[2]));
    Term *t[3] = {&f.white, &f.bias_inst, &f.rand_walk};
    double ss = 0;
    for (Eigen::Index r = 0; r < R; r++) {
        const size_t k = use[size_t(r)];
        const double c[3] = {p[0] * Phi(r, 0), p[1], p[2] * Phi(r, 2)};
        const int j = int(std::max_element(c, c + 3) - c);
        if (c[j] > 0) {
            if (t[j]->tau_lo == 0) t[j]->tau_lo = tau[k];
            t[j]->tau_hi = tau[k];
        }
        const double e = model(f, tau[k]) / adev[k] - 1.0;
        ss += e * e;
    }
    f.rms_rel = std::sqrt(ss / double(R));
    return f;
}

}  // namespace allan
