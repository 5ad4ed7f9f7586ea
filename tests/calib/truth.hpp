// truth.hpp - simulated truth for the calibration tests: the sensor model of
// INTERFACES.md section 1 (m = s * dot(u, f) + b), random quads within the
// test ranges, frame-free comparisons, and a minimal recording v1 generator
// of static poses (to be replaced by sins-sim).
//
// Ranges of a random quad: each axis tilted by up to mis_rad (default
// 10 mrad) in a random direction, scale within +-3 % of nominal, bias up to
// bias_counts (default 40 mg equivalent).
//
// Noise: white, one-sample sigma = density * sqrt(rate / 2) (the density
// integrated over the Nyquist band): ICM-42688 class accel 70 ug/sqrt(Hz) at
// 1 kHz gives 1.57 mg per sample; gyro 2.8 mdps/sqrt(Hz) gives 0.063 dps.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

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

// Truth expressed in the lsq frame: x along u_x, y in the plane of u_x, u_y.
// Returns R (rows: frame axes in body coordinates); u in the frame is R u.
inline Eigen::Matrix3d lsq_frame(const Quad &q)
{
    const Eigen::Vector3d x = q.K.row(0).transpose().normalized();
    Eigen::Vector3d y = q.K.row(1).transpose();
    y = (y - y.dot(x) * x).normalized();
    const Eigen::Vector3d z = x.cross(y);
    Eigen::Matrix3d R;
    R.row(0) = x.transpose();
    R.row(1) = y.transpose();
    R.row(2) = z.transpose();
    return R;
}

// Random rotation (uniform), body to world.
inline Eigen::Matrix3d random_rotation(std::mt19937 &rng)
{
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Quaterniond qr(n(rng), n(rng), n(rng), n(rng));
    qr.normalize();
    return qr.toRotationMatrix();
}

struct Pose {
    Eigen::Matrix3d R;  // body to world
    double t0_s, t1_s;  // still interval
};

struct RecSpec {
    unsigned rate_hz = 1000;
    double accel_lsb_per_g = 4096.0;
    double gyro_lsb_per_dps = 16.4;
    double accel_density_g = 70e-6;     // g / sqrt(Hz)
    double gyro_density_dps = 2.8e-3;   // dps / sqrt(Hz)
    double pose_s = 10.0;
    double move_s = 2.0;
    bool diag = true;
    bool gyro = true;
    unsigned seed = 1;
};

inline double accel_s_nom(const RecSpec &sp) { return sp.accel_lsb_per_g / kG; }
inline double gyro_s_nom(const RecSpec &sp) { return sp.gyro_lsb_per_dps * 180.0 / kPi; }

// Writes a recording v1 of static poses (rotations body to world), with a
// smooth turn (slerp, constant rate) of move_s between them. Returns the
// poses with their still intervals, or an empty vector when the file cannot
// be written. Gravity: world z up (an accelerometer pointing up reads +g).
inline std::vector<Pose> write_rec(const std::string &path, const RecSpec &sp, const Quad &qa,
                                   const Quad &qg, const std::vector<Eigen::Matrix3d> &rots)
{
    std::vector<Pose> out;
    FILE *f = std::fopen(path.c_str(), "w");
    if (f == nullptr) return out;
    std::fprintf(f, "# sins-recording v1\n# rate_hz=%u\n# accel_lsb_per_g=%.6f\n"
                    "# gyro_lsb_per_dps=%.6f\nt_us,ax,ay,az%s%s\n",
                 sp.rate_hz, sp.accel_lsb_per_g, sp.gyro_lsb_per_dps, sp.diag ? ",a0" : "",
                 sp.gyro ? (sp.diag ? ",gx,gy,gz,g0" : ",gx,gy,gz") : "");
    std::mt19937 rng(sp.seed);
    std::normal_distribution<double> nz(0.0, 1.0);
    const double half_bw = std::sqrt(sp.rate_hz / 2.0);
    const double sa = sp.accel_density_g * kG * half_bw * accel_s_nom(sp);  // counts
    const double sg = sp.gyro_density_dps * kPi / 180.0 * half_bw * gyro_s_nom(sp);
    const Eigen::Vector3d up(0.0, 0.0, kG);
    const double dt = 1.0 / sp.rate_hz;
    uint64_t k = 0;
    auto clip = [](double v) { return static_cast<long>(std::lround(std::fmax(-32767.0, std::fmin(32767.0, v)))); };
    auto emit = [&](const Eigen::Matrix3d &R, const Eigen::Vector3d &w) {
        const Eigen::Vector4d ma = qa.read(R.transpose() * up);
        const Eigen::Vector4d mg = qg.read(w);
        std::fprintf(f, "%llu,%ld,%ld,%ld", static_cast<unsigned long long>(k * 1000000ull / sp.rate_hz),
                     clip(ma[0] + sa * nz(rng)), clip(ma[1] + sa * nz(rng)), clip(ma[2] + sa * nz(rng)));
        if (sp.diag) std::fprintf(f, ",%ld", clip(ma[3] + sa * nz(rng)));
        if (sp.gyro) {
            std::fprintf(f, ",%ld,%ld,%ld", clip(mg[0] + sg * nz(rng)), clip(mg[1] + sg * nz(rng)),
                         clip(mg[2] + sg * nz(rng)));
            if (sp.diag) std::fprintf(f, ",%ld", clip(mg[3] + sg * nz(rng)));
        }
        std::fputc('\n', f);
        k++;
    };
    const unsigned n_pose = static_cast<unsigned>(std::lround(sp.pose_s * sp.rate_hz));
    const unsigned n_move = static_cast<unsigned>(std::lround(sp.move_s * sp.rate_hz));
    for (size_t p = 0; p < rots.size(); p++) {
        Pose ps{rots[p], k * dt, 0.0};
        for (unsigned i = 0; i < n_pose; i++) emit(rots[p], Eigen::Vector3d::Zero());
        ps.t1_s = (k - 1) * dt;
        out.push_back(ps);
        if (p + 1 == rots.size()) break;
        // Turn to the next pose: R(t) = R_p exp(t w_b), w_b in body axes.
        const Eigen::AngleAxisd d(rots[p].transpose() * rots[p + 1]);
        const Eigen::Vector3d w = d.axis() * (d.angle() / sp.move_s);
        for (unsigned i = 0; i < n_move; i++) {
            const double t = (i + 0.5) * dt;
            if (d.angle() < 1e-12) {
                emit(rots[p], Eigen::Vector3d::Zero());
                continue;
            }
            const Eigen::Matrix3d R =
                rots[p] * Eigen::AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix();
            emit(R, w);
        }
    }
    std::fclose(f);
    return out;
}

}  // namespace truth
