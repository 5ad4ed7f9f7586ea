// lsq_accel.cpp - the accel triad by nonlinear least squares of |a| = g
// over the pose means (9 parameters, Levenberg-Marquardt), A_0 by linear
// least squares against it, and the leave-one-pose-out check of both
// (docs/calibration.md "Least squares").
#include "lsq.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sins_calib {

namespace {

constexpr double kCondMax = 1e8;  // condition of the column-scaled J^T J
constexpr size_t kLsqMinPoses = 9;

// The model: x = K^-1 D^-1 (m - b), K lower triangular with unit rows.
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

LsqResult fit_lsq(const Eigen::Matrix3Xd &m, double g, double s_nom, const Eigen::Matrix<double, 9, 1> *start)
{
    LsqResult res;
    Eigen::Matrix<double, 9, 1> p;
    p << 0, 0, 0, s_nom, s_nom, s_nom, 0, 0, 0;
    if (start != nullptr) p = *start;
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


Eigen::Matrix3Xd pose_means(const std::vector<Pose> &ps)
{
    Eigen::Matrix3Xd m(3, Eigen::Index(ps.size()));
    for (size_t k = 0; k < ps.size(); k++)
        for (int j = 0; j < 3; j++) m(j, Eigen::Index(k)) = ps[k].mean[REC_AX + j];
    return m;
}

// A_0: m0 = w . x + b0 over the poses (skip: a pose left out, or -1).
bool fit_a0(const std::vector<Pose> &ps, const Triad &t, long skip, Eigen::Vector4d &c, Eigen::Vector4d *se)
{
    const Eigen::Matrix3d Ki = t.K.inverse();
    const Eigen::Index n = Eigen::Index(ps.size()) - (skip >= 0 ? 1 : 0);
    if (n < 5) return false;
    Eigen::MatrixXd A(n, 4);
    Eigen::VectorXd y(n);
    Eigen::Index r = 0;
    for (size_t k = 0; k < ps.size(); k++) {
        if (long(k) == skip) continue;
        const Eigen::Vector3d m(ps[k].mean[REC_AX], ps[k].mean[REC_AY], ps[k].mean[REC_AZ]);
        const Eigen::Vector3d x = Ki * (m - t.b).cwiseQuotient(t.s);
        A.row(r) << x.transpose(), 1.0;
        y[r] = ps[k].mean[REC_A0];
        r++;
    }
    c = A.colPivHouseholderQr().solve(y);
    if (se != nullptr) {
        const double dof = double(n) - 4.0;
        const double s2 = (A * c - y).squaredNorm() / dof;
        *se = ((A.transpose() * A).inverse().diagonal() * s2).cwiseSqrt();
    }
    return true;
}

}  // namespace

AccelLsq lsq_accel(const Data &d, const std::vector<Pose> &ps, double g, const cal_nominal_t &nom,
                   sins_cal_t &cal, json_t *params)
{
    if (ps.size() < kLsqMinPoses)
        refuse("lsq needs at least %zu well-spread poses; %zu found", kLsqMinPoses, ps.size());
    const Eigen::Matrix3Xd m = pose_means(ps);
    const LsqResult lr = fit_lsq(m, g, nom.scale_nom, nullptr);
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
    std::printf("accel parameters (frame: x along A_x, y in the plane of A_x and A_y), +- 1 "
                "standard error:\n");
    const double lsb_mg = nom.scale_nom * g * 1e-3;  // counts per mg
    const char *mn[3] = {"A_y toward x", "A_z toward x", "A_z toward y"};
    for (int j = 0; j < 3; j++)
        std::printf("  misalignment %-13s %10.1f +- %.1f urad\n", mn[j],
                    std::asin(std::min(1.0, std::max(-1.0, lr.p[j] / std::sqrt(1 + lr.p[j] * lr.p[j])))) * 1e6,
                    lr.se[j] * 1e6);
    for (int j = 0; j < 3; j++)
        std::printf("  scale A_%c %12.5f +- %.5f counts/(m/s^2)  (%+.0f ppm of nominal)\n",
                    "xyz"[j], lr.p[3 + j], lr.se[3 + j], (lr.p[3 + j] / nom.scale_nom - 1) * 1e6);
    for (int j = 0; j < 3; j++)
        std::printf("  bias  A_%c %12.3f +- %.3f counts  (%.3f mg)\n", "xyz"[j], lr.p[6 + j],
                    lr.se[6 + j], lr.p[6 + j] / lsb_mg);
    json_object_set_new(params, "p", jarr(lr.p.data(), 9));
    json_object_set_new(params, "stderr", jarr(lr.se.data(), 9));
    json_object_set_new(params, "names", json_pack("[sssssssss]", "k_yx", "k_zx", "k_zy", "s_x",
                                                   "s_y", "s_z", "b_x", "b_y", "b_z"));
    json_object_set_new(params, "cond", json_real(lr.cond));
    Eigen::Vector4d c, se;
    if (d.has(REC_A0) && fit_a0(ps, t, -1, c, &se)) {
        const Eigen::Vector3d w = c.head<3>();
        for (int j = 0; j < 3; j++) cal.accel.Kp[j] = w[j] / w.norm();
        cal.accel.scale[3] = w.norm();
        cal.accel.bias[3] = c[3];
        // the parity residual of each pose, m/s^2 (in-sample: the fit residual)
        double s2 = 0;
        const Eigen::Matrix3d Ki = t.K.inverse();
        for (const Pose &p : ps) {
            const Eigen::Vector3d mk(p.mean[REC_AX], p.mean[REC_AY], p.mean[REC_AZ]);
            const Eigen::Vector3d x = Ki * (mk - t.b).cwiseQuotient(t.s);
            const double r = (p.mean[REC_A0] - c[3] - w.dot(x)) / w.norm();
            s2 += r * r;
        }
        const double r0 = std::sqrt(s2 / double(ps.size()));
        std::printf("  A_0: u_0 = (%.6f, %.6f, %.6f), scale %.5f counts/(m/s^2) +- %.5f "
                    "(per component), bias %.3f +- %.3f counts, fit residual (parity) %.4f mg RMS\n",
                    cal.accel.Kp[0], cal.accel.Kp[1], cal.accel.Kp[2], w.norm(), se.head<3>().maxCoeff(),
                    c[3], se[3], r0 / g * 1e3);
        json_object_set_new(params, "a0_w_b0", jarr(c.data(), 4));
        json_object_set_new(params, "a0_stderr", jarr(se.data(), 4));
        json_object_set_new(params, "a0_rms_mps2", json_real(r0));
    }
    set_k0(cal.accel);
    AccelLsq out;
    out.p = lr.p;
    out.se = lr.se;
    out.cond = lr.cond;
    out.rms = lr.rms;
    out.iters = lr.iters;
    return out;
}

bool lsq_accel_loo(const Data &d, const std::vector<Pose> &ps, double g, const cal_nominal_t &nom,
                   const AccelLsq &fit, json_t *params, cal_resid_t *resid)
{
    // Each refit needs as many poses as parameters (9): with the fewest
    // poses lsq takes, the 8 others leave the refit undetermined, and
    // starting from the full fit it fits the held-out pose too (0 mg):
    // no held-out figure then.
    if (ps.size() < 9 + 1) {
        std::printf("held out (leave-one-pose-out): not available with %zu poses (each refit needs 9 "
                    "others)\n",
                    ps.size());
        return false;
    }
    cal_resid_t res{};
    const bool a0 = d.has(REC_A0);
    json_t *ja = json_array();
    json_t *j0 = json_array();
    double s2 = 0, s2_0 = 0;
    size_t n0 = 0;
    for (size_t k = 0; k < ps.size(); k++) {
        std::vector<Pose> rest;
        rest.reserve(ps.size() - 1);
        for (size_t j = 0; j < ps.size(); j++)
            if (j != k) rest.push_back(ps[j]);
        const LsqResult lr = fit_lsq(pose_means(rest), g, nom.scale_nom, &fit.p);
        const Triad t = triad_of(lr.p);
        const Eigen::Vector3d m(ps[k].mean[REC_AX], ps[k].mean[REC_AY], ps[k].mean[REC_AZ]);
        const Eigen::Vector3d x = t.K.inverse() * (m - t.b).cwiseQuotient(t.s);
        const double e = x.norm() - g;
        s2 += e * e;
        json_array_append_new(ja, json_real(e));
        if (a0) {
            Eigen::Vector4d c;
            if (fit_a0(ps, t, long(k), c, nullptr)) {
                // the parity residual of the held-out pose, m/s^2
                const double r = (ps[k].mean[REC_A0] - c[3] - c.head<3>().dot(x)) / c.head<3>().norm();
                s2_0 += r * r;
                n0++;
                json_array_append_new(j0, json_real(r));
            }
        }
    }
    const double rms = std::sqrt(s2 / double(ps.size()));
    json_object_set_new(params, "loo_accel_norm_err_mps2", ja);
    json_object_set_new(params, "loo_accel_rms_mps2", json_real(rms));
    std::printf("held out (leave-one-pose-out, %zu refits): |a| - g RMS %.4f mg", ps.size(), rms / g * 1e3);
    res.norm = rms;
    if (n0 > 0) {
        const double r0 = std::sqrt(s2_0 / double(n0));
        res.parity = r0;
        json_object_set_new(params, "loo_a0_resid_mps2", j0);
        json_object_set_new(params, "loo_a0_rms_mps2", json_real(r0));
        std::printf("; A_0 parity residual RMS %.4f mg", r0 / g * 1e3);
    } else {
        json_decref(j0);
    }
    std::printf("\n");
    *resid = res;
    return true;
}

}  // namespace sins_calib
