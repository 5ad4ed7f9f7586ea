// ref.hpp - double-precision reference of the quad math (Eigen), the
// yardstick of the fixed-point core:
//   x = K^-1 D^-1 (m_xyz - b_xyz)
//   r = (m_0 - b_0)/s_0 - K0 D^-1 (m_xyz - b_xyz)
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <array>

namespace sins_ref {

struct Quad {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    Eigen::RowVector3d Kp = Eigen::RowVector3d::Constant(1.0 / std::sqrt(3.0));
    Eigen::RowVector3d K0 = Eigen::RowVector3d::Constant(1.0 / std::sqrt(3.0));
    Eigen::Vector4d scale = Eigen::Vector4d::Ones();
    Eigen::Vector4d bias = Eigen::Vector4d::Zero();
    double fs = 32767.0;
};

struct Out {
    Eigen::Vector3d x;
    double r;
    bool sat;
};

// Precomputed form: M = K^-1 D^-1 and the residual row.
class QuadRef {
  public:
    explicit QuadRef(const Quad &q) : q_(q)
    {
        const Eigen::Matrix3d Dinv = q.scale.head<3>().cwiseInverse().asDiagonal();
        M_ = q.K.inverse() * Dinv;
        P_ = q.K0 * Dinv;
    }
    Out run(const std::array<double, 4> &raw) const
    {
        Out o{};
        Eigen::Vector4d m;
        o.sat = false;
        for (int j = 0; j < 4; j++) {
            const double v = std::clamp(raw[static_cast<size_t>(j)], -q_.fs, q_.fs);
            o.sat = o.sat || std::abs(raw[static_cast<size_t>(j)]) >= q_.fs;
            m[j] = v;
        }
        const Eigen::Vector3d d = m.head<3>() - q_.bias.head<3>();
        o.x = M_ * d;
        o.r = (m[3] - q_.bias[3]) / q_.scale[3] - P_ * d;
        return o;
    }

  private:
    Quad q_;
    Eigen::Matrix3d M_;
    Eigen::RowVector3d P_;
};

}  // namespace sins_ref
