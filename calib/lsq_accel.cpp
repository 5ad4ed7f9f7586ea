// lsq_accel.cpp - the accel triad by nonlinear least squares of |a| = g
// over the pose means (9 parameters, Levenberg-Marquardt), A_0 by linear
// least squares against it, and the leave-one-pose-out check of both
// (docs/calibration.md "Least squares").
#include "lsq.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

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

// The prior of a MAP fit: row j adds sig_r (p_j - p0_j) / sig_j (sig_j 0:
// no prior on p_j), sig_r the pose residual's scale (m/s^2).
struct Prior9 {
    Eigen::Matrix<double, 9, 1> p0 = Eigen::Matrix<double, 9, 1>::Zero();
    Eigen::Matrix<double, 9, 1> sig = Eigen::Matrix<double, 9, 1>::Zero();
    double sig_r = 0;
};

Eigen::VectorXd residuals(const Eigen::Matrix<double, 9, 1> &p, const Eigen::Matrix3Xd &m, double g,
                          const Prior9 *pr)
{
    const Triad t = triad_of(p);
    const Eigen::Matrix3d Ki = t.K.inverse();
    Eigen::VectorXd r(m.cols() + (pr != nullptr ? 9 : 0));
    for (Eigen::Index k = 0; k < m.cols(); k++)
        r[k] = (Ki * (m.col(k) - t.b).cwiseQuotient(t.s)).norm() - g;
    if (pr != nullptr)
        for (int j = 0; j < 9; j++)
            r[m.cols() + j] = pr->sig[j] > 0 ? pr->sig_r * (p[j] - pr->p0[j]) / pr->sig[j] : 0.0;
    return r;
}

Eigen::MatrixXd jacobian(const Eigen::Matrix<double, 9, 1> &p, const Eigen::Matrix3Xd &m, double g,
                         double s_nom, const Prior9 *pr)
{
    Eigen::MatrixXd J(m.cols() + (pr != nullptr ? 9 : 0), 9);
    for (int j = 0; j < 9; j++) {
        const double typ = j < 3 ? 1.0 : (j < 6 ? s_nom : s_nom * g);
        const double h = 1e-6 * std::max(std::fabs(p[j]), typ);
        Eigen::Matrix<double, 9, 1> a = p, b = p;
        a[j] += h;
        b[j] -= h;
        J.col(j) = (residuals(a, m, g, pr) - residuals(b, m, g, pr)) / (2 * h);
    }
    return J;
}

struct LsqResult {
    Eigen::Matrix<double, 9, 1> p;
    Eigen::Matrix<double, 9, 1> se;
    Eigen::Matrix<double, 9, 1> var_unit;  // diag of (J^T J)^-1: the variances per unit residual variance
    double rms = 0, cond = 0;
    int iters = 0;
};

LsqResult fit_lsq(const Eigen::Matrix3Xd &m, double g, double s_nom, const Eigen::Matrix<double, 9, 1> *start,
                  const Prior9 *pr = nullptr)
{
    LsqResult res;
    Eigen::Matrix<double, 9, 1> p;
    p << 0, 0, 0, s_nom, s_nom, s_nom, 0, 0, 0;
    if (start != nullptr) p = *start;
    double lambda = 1e-3;
    Eigen::VectorXd r = residuals(p, m, g, pr);
    double cost = r.squaredNorm();
    for (int it = 0; it < 200; it++) {
        res.iters = it + 1;
        const Eigen::MatrixXd J = jacobian(p, m, g, s_nom, pr);
        const Eigen::Matrix<double, 9, 9> A = J.transpose() * J;
        const Eigen::Matrix<double, 9, 1> grad = J.transpose() * r;
        bool improved = false;
        for (int tries = 0; tries < 30 && !improved; tries++) {
            Eigen::Matrix<double, 9, 9> Al = A;
            for (int j = 0; j < 9; j++) Al(j, j) += lambda * std::max(A(j, j), 1e-300);
            const Eigen::Matrix<double, 9, 1> step = Al.ldlt().solve(-grad);
            const Eigen::Matrix<double, 9, 1> pn = p + step;
            const Eigen::VectorXd rn = residuals(pn, m, g, pr);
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
    const Eigen::MatrixXd J = jacobian(p, m, g, s_nom, pr);
    const Eigen::Matrix<double, 9, 9> A = J.transpose() * J;
    const Eigen::Matrix<double, 9, 1> cn = A.diagonal().cwiseSqrt().cwiseMax(1e-300);
    const Eigen::Matrix<double, 9, 9> An = cn.cwiseInverse().asDiagonal() * A * cn.cwiseInverse().asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(An);
    const double lmin = es.eigenvalues().minCoeff(), lmax = es.eigenvalues().maxCoeff();
    res.cond = lmin > 0 ? lmax / lmin : HUGE_VAL;
    const double dof = double(m.cols()) - 9.0;
    // MAP: the rows are in units of sig_r, the residual's assumed scale
    const double sigma2 = pr != nullptr ? pr->sig_r * pr->sig_r : (dof > 0 ? cost / dof : 0.0);
    res.var_unit = A.inverse().diagonal().cwiseMax(0.0);
    res.se = (res.var_unit * sigma2).cwiseSqrt();
    res.rms = std::sqrt(r.head(m.cols()).squaredNorm() / double(m.cols()));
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

// The priors that act on a fit (docs/calibration.md "Priors"): of those
// offered (sig 0: none), the ones on the parameters the data alone leave
// weak, whose data share with the prior, v_p / (v_d + v_p) (v_d the
// data-only variance at the residual scale sig_r, v_p the prior's), would be
// below kDataShareWeak. A parameter the poses pin down keeps no prior: with
// full excitation the MAP fit is the data-only fit, bit for bit. Returns
// whether any acts.
bool acting_priors(const Prior9 &offered, const LsqResult &l0, Prior9 &pr)
{
    pr = offered;
    bool any = false;
    for (int j = 0; j < 9; j++) {
        if (!(pr.sig[j] > 0)) continue;
        const double vd = l0.var_unit[j] * pr.sig_r * pr.sig_r, vp = pr.sig[j] * pr.sig[j];
        if (vp / (vd + vp) >= kDataShareWeak) pr.sig[j] = 0.0;
        else any = true;
    }
    return any;
}

// The data-only fit from start, then (when a prior acts) the MAP fit from
// the data-only estimate.
LsqResult fit_map(const Eigen::Matrix3Xd &m, double g, double s_nom, const Eigen::Matrix<double, 9, 1> *start,
                  const Prior9 &offered, const LsqResult *l0_in = nullptr, Prior9 *acting = nullptr)
{
    const LsqResult l0 = l0_in != nullptr ? *l0_in : fit_lsq(m, g, s_nom, start);
    Prior9 pr;
    const bool any = acting_priors(offered, l0, pr);
    if (acting != nullptr) *acting = pr;
    return any ? fit_lsq(m, g, s_nom, &l0.p, &pr) : l0;
}

}  // namespace

AccelLsq lsq_accel(const Data &d, const std::vector<Pose> &ps, double g, const cal_nominal_t &nom,
                   sins_cal_t &cal, json_t *params)
{
    if (ps.size() < kLsqMinPoses)
        refuse("lsq needs at least %zu well-spread poses; %zu found", kLsqMinPoses, ps.size());
    const Eigen::Matrix3Xd m = pose_means(ps);
    const LsqResult l0 = fit_lsq(m, g, nom.scale_nom, nullptr);
    if (!(l0.cond < kCondMax))
        refuse("poses too alike: condition of J^T J %.3g (max %.0e); turn the board "
               "to more different orientations", l0.cond, kCondMax);
    // MAP (docs/calibration.md "Priors"): the data-only fit above, then the
    // same with the priors that act (acting_priors), the pose residual's
    // scale from the data-only fit's residual (held-out scale:
    // sqrt(N / (N - 9)) of it).
    Prior9 offered;
    Prior9 &pr = offered;
    const double N = double(m.cols());
    pr.sig_r = std::max(l0.rms * std::sqrt(N / std::max(N - 9.0, 1.0)), 1e-7);
    json_t *dropped = json_array();
    for (int j = 0; j < 9; j++) {
        pr.p0[j] = j < 3 ? 0.0 : (j < 6 ? nom.scale_nom : 0.0);
        pr.sig[j] = j < 3 ? std::tan(kPriorAxisRad)
                          : (j < 6 ? kPriorScaleRel * nom.scale_nom : kPriorAccelBiasG * g * nom.scale_nom);
        if (std::fabs(l0.p[j] - pr.p0[j]) > kPriorDropSigmas * pr.sig[j]) {
            pr.sig[j] = 0.0;  // the data contradict it: not used
            json_array_append_new(dropped, json_integer(j));
        }
    }
    Prior9 act;
    const LsqResult lr = fit_map(m, g, nom.scale_nom, nullptr, offered, &l0, &act);
    const Triad t = triad_of(lr.p);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) cal.accel.K[i][j] = t.K(i, j);
        cal.accel.scale[i] = t.s[i];
        cal.accel.bias[i] = t.b[i];
    }
    std::printf("lsq: %d iterations, condition of scaled J^T J %.3g (the data alone)\n", l0.iters, l0.cond);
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
    // How much of each parameter came from the data: 1 - posterior variance
    // / prior variance (1 without a prior); the shift the prior made, in
    // standard errors; for a weakly determined one, the pose that would pin
    // it down.
    Eigen::Matrix<double, 9, 1> share;
    json_t *jsh = json_array(), *jhint = json_array(), *jacting = json_array();
    const char *pn[9] = {"k_yx", "k_zx", "k_zy", "s_x", "s_y", "s_z", "b_x", "b_y", "b_z"};
    int up[3][2] = {{0, 0}, {0, 0}, {0, 0}};  // poses with +j / -j up (|f_j| > g / 2)
    {
        const Triad t0 = triad_of(lr.p);
        for (Eigen::Index k = 0; k < m.cols(); k++) {
            const Eigen::Vector3d x = t0.K.inverse() * (m.col(k) - t0.b).cwiseQuotient(t0.s);
            for (int j = 0; j < 3; j++)
                if (std::fabs(x[j]) > 0.5 * g) up[j][x[j] > 0 ? 0 : 1]++;
        }
    }
    std::printf("priors (MAP): axes %.1f deg, scales %.0f %%, biases %.0f mg; the pose residual's scale "
                "%.4f mg; data share per parameter (1 - posterior / prior variance):\n",
                kPriorAxisRad * 180 / kPi, kPriorScaleRel * 100, kPriorAccelBiasG * 1e3, pr.sig_r / g * 1e3);
    for (int j = 0; j < 9; j++) {
        const char *why = "";
        if (act.sig[j] > 0) {
            share[j] = std::max(0.0, 1.0 - lr.se[j] * lr.se[j] / (act.sig[j] * act.sig[j]));
            json_array_append_new(jacting, json_integer(j));
        } else if (pr.sig[j] > 0) {  // what it would be with the prior
            const double vd = l0.var_unit[j] * pr.sig_r * pr.sig_r, vp = pr.sig[j] * pr.sig[j];
            share[j] = vp / (vd + vp);
            why = " (prior not needed: the data pin it down)";
        } else {
            share[j] = 1.0;
            why = " (prior not used: the data contradict it)";
        }
        json_array_append_new(jsh, json_real(share[j]));
        std::string hint;
        if (share[j] < kDataShareWeak) {
            if (j < 3) {
                const char *pl[3] = {"between +x and +y (45 deg about z)", "between +x and +z (45 deg about y)",
                                     "between +y and +z (45 deg about x)"};
                hint = std::string("add a pose with gravity ") + pl[j];
            } else {
                const int ax = (j - 3) % 3;
                const int sign = up[ax][0] <= up[ax][1] ? 0 : 1;
                hint = std::string("add a ") + (sign == 0 ? "+" : "-") + "xyz"[ax] + "-up pose";
            }
        }
        const double shift = lr.se[j] > 0 ? (lr.p[j] - l0.p[j]) / lr.se[j] : 0.0;
        std::printf("  %-4s data %5.1f %%%s, prior shifted it by %+.2f standard errors%s%s\n", pn[j], share[j] * 100,
                    why, shift, hint.empty() ? "" : "; weak: ", hint.c_str());
        json_array_append_new(jhint, json_string(hint.c_str()));
    }
    json_object_set_new(params, "data_share", jsh);
    json_object_set_new(params, "weak_hint", jhint);
    json_object_set_new(params, "prior_dropped", dropped);
    json_object_set_new(params, "prior_acting", jacting);
    json_object_set_new(params, "p_data_only", jarr(l0.p.data(), 9));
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
    out.p0 = pr.p0;
    out.sig_p = pr.sig;
    out.sig_r = pr.sig_r;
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
        // each refit its own data-only fit, then the priors that act on it
        // (a held-out pose may leave a parameter weak that the full set pins)
        Prior9 offered;
        offered.p0 = fit.p0;
        offered.sig = fit.sig_p;
        offered.sig_r = fit.sig_r;
        const LsqResult lr = fit_map(pose_means(rest), g, nom.scale_nom, &fit.p, offered);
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
    double emax = 0;
    for (size_t k = 0; k < json_array_size(ja); k++)
        emax = std::max(emax, std::fabs(json_number_value(json_array_get(ja, k))));
    json_object_set_new(params, "loo_accel_norm_err_mps2", ja);
    json_object_set_new(params, "loo_accel_rms_mps2", json_real(rms));
    json_object_set_new(params, "loo_accel_max_mps2", json_real(emax));
    std::printf("held out (leave-one-pose-out, %zu refits): |a| - g RMS %.4f mg, max %.4f mg", ps.size(),
                rms / g * 1e3, emax / g * 1e3);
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
