// truth.hpp - the sensor model of INTERFACES.md section 1
// (m = s * dot(u, f) + b) and random quads within the test ranges, for the
// exact-recovery unit tests of cal_six_compute (test_cal_six.cpp: pose
// means straight from the model, no recording). Recordings with noise come
// from sins-sim (test_calib_tool.cpp).
//
// Ranges of a random quad: each axis tilted by up to mis_rad (default
// 10 mrad) in a random direction, scale within +-3 % of nominal, bias up to
// bias_counts (default 40 mg equivalent).

#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <random>

namespace truth {

constexpr double kG = 9.80665;
constexpr double kPi = 3.14159265358979323846;

struct Quad {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // rows u_x, u_y, u_z
    Eigen::RowVector3d u0 = Eigen::RowVector3d::Constant(1.0 / std::sqrt(3.0));
    Eigen::Vector4d s = Eigen::Vector4d::Ones();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();

    Eigen::RowVector3d k0() const { return u0 * K.inverse(); }
    // Noise-free reading (counts, not rounded) of the four sensors for f.
    Eigen::Vector4d read(const Eigen::Vector3d &f) const
    {
        Eigen::Vector4d m;
        for (int i = 0; i < 3; i++) m[i] = s[i] * K.row(i).dot(f) + b[i];
        m[3] = s[3] * u0.dot(f) + b[3];
        return m;
    }
};

inline Eigen::Vector3d tilt(std::mt19937 &rng, const Eigen::Vector3d &e, double max_rad)
{
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::Vector3d v(n(rng), n(rng), n(rng));
    v -= v.dot(e) * e;
    v.normalize();
    const double a = max_rad * u(rng);
    return std::cos(a) * e + std::sin(a) * v;
}

inline Quad random_quad(std::mt19937 &rng, double s_nom, double bias_counts,
                        double mis_rad = 0.01, double scale_frac = 0.03)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Quad q;
    for (int i = 0; i < 3; i++)
        q.K.row(i) = tilt(rng, Eigen::Vector3d::Unit(i), mis_rad).transpose();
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

}  // namespace truth
