// sensor_model.hpp - THE sensor model of the tests: the raw reading of
// shared INTERFACES.md section 1 (docs/formats.md),
//   m_i = s_i * dot(u_i, f_i) + b_i (+ noise), rounded and clipped,
//   f_i = f + wdot x r_i + w x (w x r_i) for an accelerometer at r_i,
//   f_i = w for a gyro (with a g-sensitivity g_i: s_i (u_i . w + g_i . f) + b_i),
// in one place, for every test that makes counts from a truth (the FDI
// simulator, the calibration unit tests, the quad reference tests, the
// simulator's own check). A sensor quad is described by its rows of K and
// Kp (the unit axes), scales, biases and positions: a cal_quad_t, the
// format's own carrier, or the Eigen Quad below. Random quads for the
// tests: tilt() and random_quad().
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <random>

extern "C" {
#include "sins/cal.h"
}

namespace sensor_model {

constexpr double kG = SINS_G_DEFAULT;
constexpr double kPi = SINS_PI;

// The specific force at position r of a body with specific force f at the
// origin, rate w and angular acceleration wdot.
inline Eigen::Vector3d force_at(const Eigen::Vector3d &f, const Eigen::Vector3d &w,
                                const Eigen::Vector3d &wdot, const Eigen::Vector3d &r)
{
    return f + wdot.cross(r) + w.cross(w.cross(r));
}

// One sensor's noise-free reading (counts, not rounded).
inline double reading(const Eigen::Vector3d &u, double s, double b, const Eigen::Vector3d &fi)
{
    return s * u.dot(fi) + b;
}

// Round to the nearest count and clip to +-fs (what the sensor outputs).
inline int32_t quantise(double m, int32_t fs)
{
    const double v = std::fmax(-double(fs), std::fmin(double(fs), std::nearbyint(m)));
    return int32_t(v);
}

// Axis j (x, y, z, 0) of a quad given as a calibration.
inline Eigen::Vector3d axis(const cal_quad_t &q, int j)
{
    return j < 3 ? Eigen::Vector3d(q.K[j][0], q.K[j][1], q.K[j][2]) : Eigen::Vector3d(q.Kp[0], q.Kp[1], q.Kp[2]);
}

// Accelerometer j of a quad given as a calibration (its positions when
// has_pos, else at the origin).
inline double accel(const cal_quad_t &q, int j, const Eigen::Vector3d &f, const Eigen::Vector3d &w,
                    const Eigen::Vector3d &wdot)
{
    const Eigen::Vector3d r = q.has_pos ? Eigen::Vector3d(q.pos_m[j][0], q.pos_m[j][1], q.pos_m[j][2])
                                        : Eigen::Vector3d::Zero();
    return reading(axis(q, j), q.scale[j], q.bias[j], force_at(f, w, wdot, r));
}

// Gyro j of a quad given as a calibration.
inline double gyro(const cal_quad_t &q, int j, const Eigen::Vector3d &w)
{
    return reading(axis(q, j), q.scale[j], q.bias[j], w);
}

// Gyro j with a g-sensitivity gj (rad/s per m/s^2, issue 23: sins-cal/1
// gyro.gsens): s (u . w + gj . f) + b, f the specific force at the origin.
inline double gyro(const cal_quad_t &q, int j, const Eigen::Vector3d &w, const Eigen::Vector3d &gj,
                   const Eigen::Vector3d &f)
{
    return q.scale[j] * (axis(q, j).dot(w) + gj.dot(f)) + q.bias[j];
}

// A quad in Eigen form: rows u_x, u_y, u_z of K, u0, scales, biases.
struct Quad {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    Eigen::RowVector3d u0 = Eigen::RowVector3d::Constant(1.0 / std::sqrt(3.0));
    Eigen::Vector4d s = Eigen::Vector4d::Ones();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();

    Eigen::RowVector3d k0() const { return u0 * K.inverse(); }
    Eigen::Vector3d u(int j) const { return j < 3 ? Eigen::Vector3d(K.row(j).transpose()) : Eigen::Vector3d(u0.transpose()); }
    // Noise-free reading of the four sensors for f (at the origin).
    Eigen::Vector4d read(const Eigen::Vector3d &f) const
    {
        Eigen::Vector4d m;
        for (int j = 0; j < 4; j++) m[j] = reading(u(j), s[j], b[j], f);
        return m;
    }
    // As a calibration: K, Kp, K0 (= Kp K^-1), scale, bias; no positions,
    // no noise.
    cal_quad_t to_cal() const
    {
        cal_quad_t q{};
        const Eigen::RowVector3d k0v = k0();
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) q.K[i][j] = K(i, j);
            q.Kp[i] = u0[i];
            q.K0[i] = k0v[i];
        }
        for (int j = 0; j < 4; j++) {
            q.scale[j] = s[j];
            q.bias[j] = b[j];
        }
        return q;
    }
};

// e tilted by an angle uniform in [0, max_rad] towards a random direction.
template <class Rng> Eigen::Vector3d tilt(Rng &rng, const Eigen::Vector3d &e, double max_rad)
{
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::Vector3d v(n(rng), n(rng), n(rng));
    v -= v.dot(e) * e;
    v.normalize();
    const double a = max_rad * u(rng);
    return std::cos(a) * e + std::sin(a) * v;
}

// A random quad: each axis tilted by up to mis_rad, scales within
// +-scale_frac of s_nom, biases within +-bias_counts.
template <class Rng>
Quad random_quad(Rng &rng, double s_nom, double bias_counts, double mis_rad = 0.01, double scale_frac = 0.03)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Quad q;
    for (int i = 0; i < 3; i++) q.K.row(i) = tilt(rng, Eigen::Vector3d::Unit(i), mis_rad).transpose();
    q.u0 = tilt(rng, Eigen::Vector3d::Constant(1.0 / std::sqrt(3.0)), mis_rad).transpose();
    for (int i = 0; i < 4; i++) {
        q.s[i] = s_nom * (1.0 + scale_frac * u(rng));
        q.b[i] = bias_counts * u(rng);
    }
    return q;
}

// Angle (rad) between two directions.
inline double angle(const Eigen::Vector3d &a, const Eigen::Vector3d &b)
{
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

} // namespace sensor_model
