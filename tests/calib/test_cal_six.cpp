// cal_six_compute: exact recovery from noise-free pose means of the sensor
// model, the eq. 9 refusal, the other refusals, and how a tilted or noisy
// set degrades.
#include <gtest/gtest.h>

#include <cmath>

#include "truth.hpp"

extern "C" {
#include "sins/cal_six.h"
}

namespace {

const double kSa = cal_scale_nom_accel(4096.0, truth::kG); // counts per m/s^2
const double kSg = cal_scale_nom_gyro(16.4);               // counts per rad/s
const cal_nominal_t kNomA{kSa, 32767, 0xF};
const cal_nominal_t kNomG{kSg, 32767, 0xF};

// Specific force of the six level poses, order +x, -x, +y, -y, +z, -z.
Eigen::Vector3d pose_f(unsigned p)
{
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    f[p / 2u] = (p % 2u == 0u) ? truth::kG : -truth::kG;
    return f;
}

void make_poses(const truth::Quad &qa, const truth::Quad &qg, cal_pose_t poses[6],
                const Eigen::Matrix3d *tilt = nullptr)
{
    for (unsigned p = 0; p < 6; p++) {
        Eigen::Vector3d f = pose_f(p);
        if (tilt != nullptr) f = tilt[p] * f;
        const Eigen::Vector4d ma = qa.read(f);
        const Eigen::Vector4d mg = qg.read(Eigen::Vector3d::Zero());
        for (int i = 0; i < 4; i++) {
            poses[p].mean_a[i] = ma[i];
            poses[p].mean_g[i] = mg[i];
            poses[p].var_a[i] = 9.0 + i;
            poses[p].var_g[i] = 1.0;
        }
        poses[p].n = 10000;
    }
}

double max_axis_err(const cal_quad_t &c, const truth::Quad &q)
{
    double e = 0.0;
    for (int i = 0; i < 3; i++) {
        const Eigen::Vector3d u(c.K[i][0], c.K[i][1], c.K[i][2]);
        e = std::fmax(e, truth::angle(u, q.K.row(i).transpose()));
    }
    return std::fmax(e, truth::angle(Eigen::Vector3d(c.Kp[0], c.Kp[1], c.Kp[2]),
                                     q.u0.transpose()));
}

struct CalSix : ::testing::Test {
    std::mt19937 rng{42};
    truth::Quad qa = truth::random_quad(rng, kSa, 0.04 * 4096.0);
    truth::Quad qg = truth::random_quad(rng, kSg, 30.0);
    cal_pose_t poses[6]{};
    sins_cal_t out{};
    cal_six_report_t rep{};
};

}  // namespace

TEST_F(CalSix, NoiseFreePoseMeansAreRecoveredExactly)
{
    for (int trial = 0; trial < 50; trial++) {
        qa = truth::random_quad(rng, kSa, 0.04 * 4096.0);
        make_poses(qa, qg, poses);
        ASSERT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep), 0);
        ASSERT_TRUE(out.has_accel);
        ASSERT_TRUE(out.has_gyro);
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) EXPECT_NEAR(out.accel.K[i][j], qa.K(i, j), 1e-12);
            EXPECT_NEAR(out.accel.Kp[i], qa.u0[i], 1e-12);
            EXPECT_NEAR(out.accel.K0[i], qa.k0()[i], 1e-12);
        }
        for (int i = 0; i < 4; i++) {
            EXPECT_NEAR(out.accel.scale[i] / qa.s[i] - 1.0, 0.0, 1e-12);
            EXPECT_NEAR(out.accel.bias[i], qa.b[i], 1e-9);  // counts: ~1e-12 relative to g
        }
        for (int p = 0; p < 6; p++) EXPECT_NEAR(rep.norm_err_mps2[p], 0.0, 1e-12);
        EXPECT_LE(rep.max_abs_err_mps2, 1e-12);
    }
}

TEST_F(CalSix, GyroBiasesAreTheMeanAndTheirAxesAreKeptFromPrev)
{
    make_poses(qa, qg, poses);
    for (int p = 0; p < 6; p++) poses[p].mean_g[2] += (p - 2.5);  // mean unchanged
    sins_cal_t prev{};
    prev.g_mps2 = truth::kG;
    prev.has_gyro = true;
    cal_quad_nominal(&prev.gyro, &kNomG);
    prev.gyro.K[0][1] = 0.01;
    prev.gyro.K[0][0] = std::sqrt(1.0 - 1e-4);
    double inv[3][3];
    ASSERT_NE(cal_inv3(prev.gyro.K, inv), 0.0);
    for (int j = 0; j < 3; j++)
        prev.gyro.K0[j] = prev.gyro.Kp[0] * inv[0][j] + prev.gyro.Kp[1] * inv[1][j] +
                          prev.gyro.Kp[2] * inv[2][j];
    prev.gyro.scale[1] = 1.01 * kSg;
    ASSERT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &kNomA, &kNomG, &prev, &out, &rep), 0);
    for (int i = 0; i < 4; i++) EXPECT_NEAR(out.gyro.bias[i], qg.b[i], 1e-12);
    EXPECT_EQ(out.gyro.K[0][1], 0.01);
    EXPECT_EQ(out.gyro.scale[1], 1.01 * kSg);
    // Noise: pooled one-sample standard deviation of the poses.
    EXPECT_TRUE(out.accel.has_noise);
    for (int i = 0; i < 4; i++) EXPECT_NEAR(out.accel.noise[i], std::sqrt(9.0 + i), 1e-12);
    EXPECT_NEAR(out.gyro.noise[0], 1.0, 1e-12);
}

TEST_F(CalSix, Eq9FailureIsRefused)
{
    make_poses(qa, qg, poses);
    // A bias step of A_x (0.1 g) during the two y poses: the six-position
    // fit cannot absorb it and |a| = g fails there by about 5 mg.
    poses[2].mean_a[0] += 0.1 * 4096.0;
    poses[3].mean_a[0] += 0.1 * 4096.0;
    sins_cal_t keep{};
    keep.g_mps2 = 1.25;  // sentinel: must stay untouched on refusal
    out = keep;
    EXPECT_EQ(cal_six_compute(poses, truth::kG, 0.01, &kNomA, &kNomG, nullptr, &out, &rep),
              -SINS_ECAL_EQ9);
    EXPECT_EQ(out.g_mps2, 1.25);
    EXPECT_GT(rep.max_abs_err_mps2, 0.04);
    EXPECT_TRUE(rep.worst_pose == 2 || rep.worst_pose == 3);
    // The same set passes with a tolerance above its error.
    EXPECT_EQ(cal_six_compute(poses, truth::kG, 0.1, &kNomA, &kNomG, nullptr, &out, &rep), 0);
}

TEST_F(CalSix, BadPoseSetsAreRefusedWithTheirReason)
{
    make_poses(qa, qg, poses);
    cal_pose_t bad[6];
    std::copy(poses, poses + 6, bad);
    std::swap(bad[0], bad[1]);  // +x and -x swapped: A_x points backwards
    EXPECT_EQ(cal_six_compute(bad, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep),
              -SINS_ECAL_AXIS);
    std::copy(poses, poses + 6, bad);
    bad[4].n = 0;
    EXPECT_EQ(cal_six_compute(bad, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep),
              -SINS_EINVAL);
    std::copy(poses, poses + 6, bad);
    bad[3].mean_a[2] = std::nan("");
    EXPECT_EQ(cal_six_compute(bad, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep),
              -SINS_ECAL_NAN);
    std::copy(poses, poses + 6, bad);
    for (auto &p : bad) p.mean_a[1] = 7.0;  // A_y dead: no scale
    EXPECT_EQ(cal_six_compute(bad, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep),
              -SINS_ECAL_SCALE);
    EXPECT_EQ(cal_six_compute(poses, 1.0, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep),
              -SINS_ECAL_G);
    const cal_nominal_t no_x{kSa, 32767, 0xE};
    EXPECT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &no_x, &kNomG, nullptr, &out, &rep),
              -SINS_EINVAL);
    // Biases beyond full scale fail the calibration check.
    std::copy(poses, poses + 6, bad);
    for (auto &p : bad) p.mean_a[0] += 1500.0;
    const cal_nominal_t small_fs{kSa, 1000, 0xF};
    EXPECT_EQ(cal_six_compute(bad, truth::kG, 1e-3, &small_fs, &kNomG, nullptr, &out, &rep),
              -SINS_ECAL_BIAS);
}

TEST_F(CalSix, MissingDiagonalKeepsNominalAndNoGyroMeansNoGyroTriad)
{
    make_poses(qa, qg, poses);
    const cal_nominal_t no_d{kSa, 32767, 0x7};
    ASSERT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &no_d, nullptr, nullptr, &out, &rep), 0);
    EXPECT_FALSE(out.has_gyro);
    EXPECT_EQ(out.accel.Kp[0], 1.0 / std::sqrt(3.0));
    EXPECT_EQ(out.accel.scale[3], kSa);
    EXPECT_EQ(out.accel.bias[3], 0.0);
    EXPECT_NEAR(out.accel.K[1][0], qa.K(1, 0), 1e-12);
}

TEST_F(CalSix, TiltedSurfaceDegradesAxesButPassesEq9)
{
    // Each pose's gravity off the nominal axis by 2 mrad in its own
    // direction (a tilted surface, the board turned on it): the axes are off
    // by that order, while |a| = g still holds to second order, so eq. 9
    // cannot see the tilt.
    Eigen::Matrix3d tilt[6];
    for (auto &t : tilt) {
        Eigen::Vector3d ax(std::normal_distribution<double>(0, 1)(rng),
                           std::normal_distribution<double>(0, 1)(rng),
                           std::normal_distribution<double>(0, 1)(rng));
        t = Eigen::AngleAxisd(0.002, ax.normalized()).toRotationMatrix();
    }
    make_poses(qa, qg, poses, tilt);
    ASSERT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep), 0);
    const double e = max_axis_err(out.accel, qa);
    EXPECT_GT(e, 1e-4);
    EXPECT_LT(e, 3 * 0.002);
    EXPECT_LT(rep.max_abs_err_mps2, 1e-4);
}

TEST_F(CalSix, NoisyMeansDegradeAsTheNoise)
{
    // Means of 10^4 samples of 1.57 mg noise: sigma of a mean 15.7 ug; the
    // axis error is of order sigma / g (about 11 urad per component).
    std::normal_distribution<double> nz(0.0, 1.57e-3 * 4096.0 / 100.0);
    double worst = 0.0;
    for (int trial = 0; trial < 20; trial++) {
        make_poses(qa, qg, poses);
        for (auto &p : poses)
            for (double &m : p.mean_a) m += nz(rng);
        ASSERT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep), 0);
        worst = std::fmax(worst, max_axis_err(out.accel, qa));
        for (int i = 0; i < 4; i++) EXPECT_NEAR(out.accel.scale[i] / qa.s[i] - 1.0, 0.0, 1e-4);
    }
    EXPECT_GT(worst, 1e-6);   // the noise shows
    EXPECT_LT(worst, 1e-4);   // but stays within the target
}

TEST_F(CalSix, ResidIsZeroOnExactPosesAndTheDiagonalsSpreadWhenItsBiasMoves)
{
    make_poses(qa, qg, poses);
    ASSERT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep), 0);
    ASSERT_TRUE(out.accel.has_resid);
    ASSERT_TRUE(out.gyro.has_resid);
    EXPECT_LT(out.accel.resid.parity, 1e-12);
    EXPECT_LT(out.accel.resid.norm, 1e-12);
    EXPECT_LT(out.gyro.resid.parity, 1e-12);
    EXPECT_EQ(out.gyro.resid.norm, 0.0);
    // A_0 and G_0 read d counts more in both z poses (their bias moved while
    // the board lay on z): the difference m(+z) - m(-z) keeps the axis, the
    // mean over six poses takes d/3 into the bias, and the parity residual is
    // 2d/3 in the two z poses and -d/3 in the four others: RMS d sqrt(2/9)
    // (in SI through the scale). The triad is untouched: norm 0.
    const double d = 3.0;
    poses[4].mean_a[3] += d;
    poses[5].mean_a[3] += d;
    poses[4].mean_g[3] += d;
    poses[5].mean_g[3] += d;
    ASSERT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep), 0);
    EXPECT_NEAR(out.accel.resid.parity, d / qa.s[3] * std::sqrt(2.0 / 9.0), 1e-12);
    EXPECT_LT(out.accel.resid.norm, 1e-12);
    // the gyro keeps its nominal scale (the six poses cannot see it)
    EXPECT_NEAR(out.gyro.resid.parity, d / kSg * std::sqrt(2.0 / 9.0), 1e-12);
    // A_x reading d more in both y poses: the parity residual there is
    // -K0_x d / s_x, 0 elsewhere (A_x's axis and bias come from the x poses
    // and from differences): RMS |K0_x| d / s_x sqrt(1/3). |a| - g hardly
    // sees it: the error is across gravity in the y poses (second order, and
    // first order only through the misalignments, 0.01 here): the
    // six-position's in-sample norm is nearly blind to a bias that moves.
    make_poses(qa, qg, poses);
    poses[2].mean_a[0] += d;
    poses[3].mean_a[0] += d;
    ASSERT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &kNomA, &kNomG, nullptr, &out, &rep), 0);
    EXPECT_NEAR(out.accel.resid.parity, std::fabs(qa.k0()[0]) * d / qa.s[0] * std::sqrt(1.0 / 3.0),
                1e-9);
    EXPECT_LT(out.accel.resid.norm, 0.02 * out.accel.resid.parity);
    double sn = 0.0;
    for (double e : rep.norm_err_mps2) sn += e * e;
    EXPECT_DOUBLE_EQ(out.accel.resid.norm, std::sqrt(sn / 6.0));
}

TEST_F(CalSix, ResidWithoutTheDiagonalIsTheNormOnly)
{
    make_poses(qa, qg, poses);
    std::normal_distribution<double> nz(0.0, 0.5);
    for (auto &p : poses)
        for (double &m : p.mean_a) m += nz(rng);
    const cal_nominal_t no_d{kSa, 32767, 0x7};
    ASSERT_EQ(cal_six_compute(poses, truth::kG, 1e-3, &no_d, nullptr, nullptr, &out, &rep), 0);
    EXPECT_TRUE(out.accel.has_resid);
    EXPECT_EQ(out.accel.resid.parity, 0.0);
    EXPECT_GT(out.accel.resid.norm, 0.0);
}
