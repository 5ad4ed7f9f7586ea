// lsq_pos.cpp - the accelerometer positions from the turns (the size
// effect of kalibr's IMU model; docs/calibration.md "Positions"). During a
// turn accelerometer i reads u_i . (f + W r_i), W = [wdot]x + [w]x[w]x.
// The specific force f at the origin is unknown, but the accel parity
// residual r = (m_0 - b_0)/s_0 - K0 D^-1 (m - b) cancels it:
//   r = sum_i c_i u_i^T W r_i,  c = (-K0_x, -K0_y, -K0_z, 1),
// linear in the positions. A common shift of all four cancels too
// (sum c_i u_i = 0), so the nine coordinates of A_y, A_z, A_0 relative to
// A_x are fitted by linear least squares over the turns' samples.
#include "lsq.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace sins_calib {

namespace {

constexpr double kPosSeMax = 1e-3;  // m: a position less certain than this is not written

Eigen::Matrix3d skew(const Eigen::Vector3d &v)
{
    Eigen::Matrix3d S;
    S << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
    return S;
}

// --positions FILE: {"pos_m": [[x, y, z] x 4]} or a sins-cal/1 file with
// accel.pos_m. Refuses what it cannot read.
Eigen::Matrix<double, 3, 4> board_positions(const char *path)
{
    json_error_t je;
    json_t *root = json_load_file(path, JSON_REJECT_DUPLICATES, &je);
    if (root == nullptr) refuse("%s:%d: %s", path, je.line, je.text);
    json_t *pos = json_object_get(root, "pos_m");
    if (pos == nullptr) pos = json_object_get(json_object_get(root, "accel"), "pos_m");
    Eigen::Matrix<double, 3, 4> P;
    bool ok = json_is_array(pos) && json_array_size(pos) == 4;
    for (size_t i = 0; ok && i < 4; i++) {
        json_t *r = json_array_get(pos, i);
        ok = json_is_array(r) && json_array_size(r) == 3;
        for (size_t j = 0; ok && j < 3; j++) {
            ok = json_is_number(json_array_get(r, j));
            if (ok) P(Eigen::Index(j), Eigen::Index(i)) = json_number_value(json_array_get(r, j));
            ok = ok && std::isfinite(P(Eigen::Index(j), Eigen::Index(i))) &&
                 std::fabs(P(Eigen::Index(j), Eigen::Index(i))) <= CAL_POS_MAX_M;
        }
    }
    json_decref(root);
    if (!ok) refuse("%s: pos_m must be 4 rows of 3 numbers within +-%.0f m", path, CAL_POS_MAX_M);
    return P;
}

}  // namespace

void lsq_positions(const Data &d, const GyroLsq &gy, const LsqOptions &opt, sins_cal_t &cal,
                   json_t *params, json_t *warnings)
{
    if (!d.has(REC_A0) || !gy.fitted) {
        std::printf("positions: not fitted (they need the diagonal accelerometer and the gyro triad)\n");
        return;
    }
    const cal_quad_t &qa = cal.accel;
    Eigen::Matrix3d Ka;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) Ka(i, j) = qa.K[i][j];
    const Eigen::Vector3d u[4] = {Ka.row(0).transpose(), Ka.row(1).transpose(), Ka.row(2).transpose(),
                                  Eigen::Vector3d(qa.Kp[0], qa.Kp[1], qa.Kp[2])};
    const double c[4] = {-qa.K0[0], -qa.K0[1], -qa.K0[2], 1.0};
    const Eigen::Matrix3d A = gy.K.inverse() * gy.s.cwiseInverse().asDiagonal();
    const double rate = d.hdr.rate_hz;
    const long N = std::max(2L, std::lround(0.01 * rate));  // derivative: slope over +-N samples
    double sk2 = 0;
    for (long k = -N; k <= N; k++) sk2 += double(k * k);
    const double fa = d.hdr.accel_fs_counts;
    auto omega = [&](size_t i) {  // with the fitted g-sensitivity (gy.H, zero when none)
        const Eigen::Vector3d f = correct(qa, Eigen::Vector3d(d.v[REC_AX][i], d.v[REC_AY][i], d.v[REC_AZ][i]));
        return Eigen::Vector3d(A * (Eigen::Vector3d(d.v[REC_GX][i], d.v[REC_GY][i], d.v[REC_GZ][i]) - gy.b - gy.H * f));
    };
    Eigen::Matrix<double, 9, 9> NN = Eigen::Matrix<double, 9, 9>::Zero();
    Eigen::Matrix<double, 9, 1> rhs = Eigen::Matrix<double, 9, 1>::Zero();
    double yy = 0;
    size_t cnt = 0;
    for (const Turn &tn : gy.turns) {
        if (tn.weight < 1.0) continue;
        for (size_t i = tn.a + 1; i < tn.b; i++) {
            if (i < size_t(N) || i + size_t(N) >= d.n) continue;
            bool sat = false;
            for (int j = 0; j < 4; j++) sat = sat || std::fabs(double(d.v[REC_AX + j][i])) >= fa;
            if (sat) continue;
            const double h = double(d.t_us[i + size_t(N)] - d.t_us[i - size_t(N)]) * 1e-6 / double(2 * N);
            Eigen::Vector3d wd = Eigen::Vector3d::Zero();
            for (long k = -N; k <= N; k++) wd += double(k) * omega(size_t(long(i) + k));
            wd /= sk2 * h;
            const Eigen::Vector3d w = omega(i);
            const Eigen::Matrix3d W = skew(wd) + skew(w) * skew(w);
            Eigen::Matrix<double, 9, 1> x;
            for (int s = 1; s < 4; s++) x.segment<3>(3 * (s - 1)) = c[s] * (W.transpose() * u[s]);
            // the parity residual of this sample, m/s^2
            Eigen::Vector3d dm;
            for (int j = 0; j < 3; j++) dm[j] = (d.v[REC_AX + j][i] - qa.bias[j]) / qa.scale[j];
            const double r = (d.v[REC_A0][i] - qa.bias[3]) / qa.scale[3] -
                             (qa.K0[0] * dm[0] + qa.K0[1] * dm[1] + qa.K0[2] * dm[2]);
            NN += x * x.transpose();
            rhs += x * r;
            yy += r * r;
            cnt++;
        }
    }
    if (cnt < 100) {
        std::printf("positions: not fitted (%zu turn samples)\n", cnt);
        json_array_append_new(warnings, json_string("positions not fitted: too few turn samples"));
        return;
    }
    const Eigen::Matrix<double, 9, 1> p = NN.ldlt().solve(rhs);
    const double ssr = std::max(0.0, yy - 2 * p.dot(rhs) + p.dot(NN * p));
    const double s2 = ssr / double(cnt - 9);
    const Eigen::Matrix<double, 9, 1> se = (NN.inverse().diagonal() * s2).cwiseMax(0.0).cwiseSqrt();
    if (!(se.maxCoeff() < kPosSeMax)) {
        std::printf("positions: not fitted (the turns leave them uncertain: standard error %.2f mm, "
                    "max %.1f mm)\n", se.maxCoeff() * 1e3, kPosSeMax * 1e3);
        json_array_append_new(warnings, json_string("positions not fitted: the turns leave them uncertain"));
        return;
    }
    Eigen::Matrix<double, 3, 4> rel = Eigen::Matrix<double, 3, 4>::Zero();
    for (int s = 1; s < 4; s++) rel.col(s) = p.segment<3>(3 * (s - 1));
    Eigen::Matrix<double, 3, 4> out = rel;
    const char *how = "relative to A_x";
    if (opt.positions != nullptr) {
        const Eigen::Matrix<double, 3, 4> nomp = board_positions(opt.positions);
        const Eigen::Vector3d shift = (nomp - rel).rowwise().mean();
        out = rel.colwise() + shift;
        how = "absolute: shifted onto the board description (least squares)";
        std::printf("positions: board description %s; fitted minus described (mm):", opt.positions);
        for (int s = 0; s < 4; s++)
            std::printf(" A_%c (%.2f, %.2f, %.2f)", "xyz0"[s], (out(0, s) - nomp(0, s)) * 1e3,
                        (out(1, s) - nomp(1, s)) * 1e3, (out(2, s) - nomp(2, s)) * 1e3);
        std::printf("\n");
    }
    for (int s = 0; s < 4; s++)
        for (int j = 0; j < 3; j++) cal.accel.pos_m[s][j] = out(j, s);
    cal.accel.has_pos = true;
    std::printf("positions from %zu turn samples (%s), mm, +- 1 standard error:\n", cnt, how);
    for (int s = 0; s < 4; s++)
        std::printf("  A_%c (%8.3f, %8.3f, %8.3f)  +- %.3f\n", "xyz0"[s], out(0, s) * 1e3, out(1, s) * 1e3,
                    out(2, s) * 1e3, s == 0 ? 0.0 : se.segment<3>(3 * (s - 1)).maxCoeff() * 1e3);
    std::printf("  parity residual during the turns: %.3f mg RMS before, %.3f mg after\n",
                std::sqrt(yy / double(cnt)) / cal.g_mps2 * 1e3, std::sqrt(ssr / double(cnt)) / cal.g_mps2 * 1e3);
    json_object_set_new(params, "pos_rel_m", jarr(p.data(), 9));
    json_object_set_new(params, "pos_stderr_m", jarr(se.data(), 9));
    json_object_set_new(params, "pos_samples", json_integer(json_int_t(cnt)));
}

}  // namespace sins_calib
