// sins-calib accuracy on simulated truth (truth.hpp), identity with the
// board's cal_six_compute, refusals, the real Xsens recording, bad input.
#include <gtest/gtest.h>
#include <jansson.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "truth.hpp"

extern "C" {
#include "cal_json.h"
#include "sins/cal_six.h"
}

namespace {

struct ToolRun {
    int rc = -1;
    std::string out, err;
};

std::string slurp(const std::string &p)
{
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

ToolRun calib(const std::string &args, const std::string &tag)
{
    const std::string o = tag + ".stdout", e = tag + ".stderr";
    const std::string cmd = std::string(SINS_CALIB_BIN) + " " + args + " >" + o + " 2>" + e;
    const int st = std::system(cmd.c_str());
    ToolRun r;
    r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.out = slurp(o);
    r.err = slurp(e);
    return r;
}

sins_cal_t load(const std::string &path)
{
    sins_cal_t c{};
    char err[512];
    EXPECT_EQ(cal_json_load(path.c_str(), &c, err, sizeof err), 0) << err;
    return c;
}

Eigen::Vector3d row(const double (*K)[3], int i) { return Eigen::Vector3d(K[i][0], K[i][1], K[i][2]); }
Eigen::Vector3d vec(const double *v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// Body-to-world rotation putting body axis f (0..5: +x -x +y -y +z -z) up.
Eigen::Matrix3d face_up(int f)
{
    Eigen::Vector3d e = Eigen::Vector3d::Unit(f / 2) * (f % 2 ? -1.0 : 1.0);
    return Eigen::Quaterniond::FromTwoVectors(e, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

struct Sim {
    truth::RecSpec sp;
    std::mt19937 rng;
    truth::Quad qa, qg;
    explicit Sim(unsigned seed) : rng(seed)
    {
        sp.seed = seed;
        qa = truth::random_quad(rng, truth::accel_s_nom(sp), 0.04 * sp.accel_lsb_per_g);
        qg = truth::random_quad(rng, truth::gyro_s_nom(sp), 50.0);
    }
};

const double kMg = 4096.0 / 1000.0;  // counts per mg

double read_real(json_t *a, size_t i) { return json_number_value(json_array_get(a, i)); }

}  // namespace

TEST(CalibTool, SixPositionOnALevelSurfaceIsWithinTargetsAndIdenticalToTheBoard)
{
    Sim s(11);
    std::vector<Eigen::Matrix3d> rots;
    for (int f = 0; f < 6; f++) rots.push_back(face_up(f));
    const auto poses = truth::write_rec("six_level.csv", s.sp, s.qa, s.qg, rots);
    ASSERT_EQ(poses.size(), 6u);
    const ToolRun r = calib("six_level.csv --method six-position -o six_level.json", "six_level");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("WARNING: six-position assumes a level surface"), std::string::npos);
    const sins_cal_t c = load("six_level.json");
    for (int i = 0; i < 3; i++)
        EXPECT_LT(truth::angle(row(c.accel.K, i), s.qa.K.row(i).transpose()), 100e-6) << i;
    EXPECT_LT(truth::angle(vec(c.accel.Kp), s.qa.u0.transpose()), 100e-6);
    for (int i = 0; i < 4; i++) {
        EXPECT_NEAR(c.accel.scale[i] / s.qa.s[i] - 1.0, 0.0, 100e-6) << i;
        EXPECT_NEAR(c.accel.bias[i], s.qa.b[i], 0.1 * kMg) << i;
        EXPECT_NEAR(c.gyro.bias[i], s.qg.b[i], 0.1) << i;
        // sigma = 70 ug/sqrt(Hz) * sqrt(500 Hz) = 1.565 mg
        EXPECT_NEAR(c.accel.noise[i], 1.565 * kMg, 0.1);  // noise is added in counts
    }
    for (int j = 0; j < 3; j++) EXPECT_NEAR(c.accel.K0[j], s.qa.k0()[j], 150e-6);

    // The board's function on the pose means the tool used gives the same
    // numbers, bit for bit.
    json_error_t je;
    json_t *root = json_load_file("six_level.json", 0, &je);
    ASSERT_NE(root, nullptr);
    json_t *six = json_object_get(json_object_get(root, "report"), "six_position_poses");
    ASSERT_EQ(json_array_size(six), 6u);
    cal_pose_t cp[6];
    for (size_t p = 0; p < 6; p++) {
        json_t *e = json_array_get(six, p);
        for (size_t j = 0; j < 4; j++) {
            cp[p].mean_a[j] = read_real(json_object_get(e, "mean_a"), j);
            cp[p].mean_g[j] = read_real(json_object_get(e, "mean_g"), j);
            cp[p].var_a[j] = read_real(json_object_get(e, "var_a"), j);
            cp[p].var_g[j] = read_real(json_object_get(e, "var_g"), j);
        }
        cp[p].n = static_cast<uint32_t>(json_integer_value(json_object_get(e, "n")));
        // The tool averaged still samples of the right pose.
        const Eigen::Vector4d m = s.qa.read(poses[p].R.transpose() * Eigen::Vector3d(0, 0, truth::kG));
        for (int j = 0; j < 4; j++) EXPECT_NEAR(cp[p].mean_a[j], m[j], 0.3);
        EXPECT_GT(cp[p].n, 6000u);
    }
    json_decref(root);
    const cal_nominal_t na{4096.0 / truth::kG, 32767, 0xF};
    const cal_nominal_t ng{16.4 * 180.0 / truth::kPi, 32767, 0xF};
    sins_cal_t b{};
    cal_six_report_t rep{};
    ASSERT_EQ(cal_six_compute(cp, truth::kG, 0.05, &na, &ng, nullptr, &b, &rep), 0);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            EXPECT_EQ(b.accel.K[i][j], c.accel.K[i][j]);
            EXPECT_EQ(b.gyro.K[i][j], c.gyro.K[i][j]);
        }
    for (int j = 0; j < 3; j++) {
        EXPECT_EQ(b.accel.Kp[j], c.accel.Kp[j]);
        EXPECT_EQ(b.accel.K0[j], c.accel.K0[j]);
    }
    for (int i = 0; i < 4; i++) {
        EXPECT_EQ(b.accel.scale[i], c.accel.scale[i]);
        EXPECT_EQ(b.accel.bias[i], c.accel.bias[i]);
        EXPECT_EQ(b.accel.noise[i], c.accel.noise[i]);
        EXPECT_EQ(b.gyro.bias[i], c.gyro.bias[i]);
        EXPECT_EQ(b.gyro.noise[i], c.gyro.noise[i]);
    }
}

TEST(CalibTool, SixPositionOnATiltedSurfaceWarnsAndDegrades)
{
    // Surface tilted by 3 mrad; the board turned on it: gravity off each
    // face by 3 mrad in a different direction. Eq. 9 cannot see it; the
    // axes come out wrong by that order.
    Sim s(12);
    std::vector<Eigen::Matrix3d> rots;
    std::normal_distribution<double> n(0.0, 1.0);
    for (int f = 0; f < 6; f++) {
        const Eigen::Vector3d ax(n(s.rng), n(s.rng), 0.0);
        rots.push_back(Eigen::AngleAxisd(0.003, ax.normalized()).toRotationMatrix() * face_up(f));
    }
    truth::write_rec("six_tilt.csv", s.sp, s.qa, s.qg, rots);
    const ToolRun r = calib("six_tilt.csv --method six-position -o six_tilt.json", "six_tilt");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("WARNING: six-position assumes a level surface"), std::string::npos);
    EXPECT_NE(slurp("six_tilt.json").find("six-position assumes a level surface"), std::string::npos);
    const sins_cal_t c = load("six_tilt.json");
    double worst = 0;
    for (int i = 0; i < 3; i++)
        worst = std::fmax(worst, truth::angle(row(c.accel.K, i), s.qa.K.row(i).transpose()));
    EXPECT_GT(worst, 300e-6);
    EXPECT_LT(worst, 3 * 0.003);
}

namespace {

void check_lsq(unsigned seed, size_t npose)
{
    Sim s(seed);
    std::vector<Eigen::Matrix3d> rots;
    for (size_t k = 0; k < npose; k++) rots.push_back(truth::random_rotation(s.rng));
    const std::string tag = "lsq_" + std::to_string(seed);
    truth::write_rec(tag + ".csv", s.sp, s.qa, s.qg, rots);
    const ToolRun r = calib(tag + ".csv -o " + tag + ".json", tag);  // default: lsq
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("poses found: " + std::to_string(npose)), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("lsq:"), std::string::npos);
    const sins_cal_t c = load(tag + ".json");
    // Truth in the lsq frame: x along A_x, y in the plane of A_x and A_y.
    const Eigen::Matrix3d R = truth::lsq_frame(s.qa);
    for (int i = 0; i < 3; i++)
        EXPECT_LT(truth::angle(row(c.accel.K, i), R * s.qa.K.row(i).transpose()), 60e-6) << i;
    EXPECT_LT(truth::angle(vec(c.accel.Kp), R * s.qa.u0.transpose()), 60e-6);
    for (int i = 0; i < 4; i++) {
        EXPECT_NEAR(c.accel.scale[i] / s.qa.s[i] - 1.0, 0.0, 100e-6) << i;
        EXPECT_NEAR(c.accel.bias[i], s.qa.b[i], 0.1 * kMg) << i;
        EXPECT_NEAR(c.gyro.bias[i], s.qg.b[i], 0.1) << i;
    }
    for (int i = 0; i < 4; i++) {
        EXPECT_NEAR(c.accel.noise[i], 1.565 * kMg, 0.1) << i;
        EXPECT_NEAR(c.gyro.noise[i], 2.8e-3 * std::sqrt(500.0) * 16.4, 0.05) << i;
    }
    // K0 is frame-free.
    for (int j = 0; j < 3; j++) EXPECT_NEAR(c.accel.K0[j], s.qa.k0()[j], 100e-6);
    // Gyro: the fitted s_0 u_0 against the corrected (nominal) triad equals
    // the truth's s_0 u_0 K^-1 D^-1 D_nom.
    Eigen::Vector3d dn = truth::gyro_s_nom(s.sp) * s.qg.s.head<3>().cwiseInverse();
    const Eigen::RowVector3d ct = s.qg.s[3] * s.qg.u0 * s.qg.K.inverse() * dn.asDiagonal();
    const Eigen::RowVector3d ce = c.gyro.scale[3] * vec(c.gyro.Kp).transpose();
    EXPECT_LT((ce - ct).norm() / ct.norm(), 2e-3) << ce << " vs " << ct;
}

}  // namespace

TEST(CalibTool, LsqWith24RandomPosesIsWithinTargetsInItsFrame)
{
    check_lsq(21, 24);
    check_lsq(22, 24);
}

TEST(CalibTool, LsqRefusesTooFewPoses)
{
    Sim s(31);
    std::vector<Eigen::Matrix3d> rots;
    for (int k = 0; k < 8; k++) rots.push_back(truth::random_rotation(s.rng));
    s.sp.pose_s = 3.0;
    truth::write_rec("lsq_few.csv", s.sp, s.qa, s.qg, rots);
    const ToolRun r = calib("lsq_few.csv --method lsq -o lsq_few.json", "lsq_few");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("at least 9"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("REFUSED"), std::string::npos);
}

TEST(CalibTool, LsqRefusesPosesTooAlike)
{
    // Twelve poses, all with z up within 2 degrees: z bias and scale cannot
    // be told apart.
    Sim s(32);
    std::vector<Eigen::Matrix3d> rots;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 12; k++)
        rots.push_back(Eigen::AngleAxisd(0.035, Eigen::Vector3d(u(s.rng), u(s.rng), 0).normalized())
                           .toRotationMatrix() *
                       Eigen::AngleAxisd(3.0 * u(s.rng), Eigen::Vector3d::UnitZ()).toRotationMatrix());
    s.sp.pose_s = 3.0;
    truth::write_rec("lsq_alike.csv", s.sp, s.qa, s.qg, rots);
    const ToolRun r = calib("lsq_alike.csv -o lsq_alike.json", "lsq_alike");
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.err.find("too alike"), std::string::npos) << r.err;
}

TEST(CalibTool, SixPositionRefusesAMissingFace)
{
    Sim s(33);
    std::vector<Eigen::Matrix3d> rots;
    for (int f = 0; f < 5; f++) rots.push_back(face_up(f));
    s.sp.pose_s = 3.0;
    truth::write_rec("six_missing.csv", s.sp, s.qa, s.qg, rots);
    const ToolRun r = calib("six_missing.csv -o six_missing.json", "six_missing");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("missing: -z"), std::string::npos) << r.err;
}

TEST(CalibTool, BadInputAndUsageExitWithStatus2)
{
    {
        std::ofstream f("bad.csv");
        f << "# sins-recording v1\n# rate_hz=100\nt_us,ax,ay,az\n0,1,2,3\n10000,1,x,3\n";
    }
    ToolRun r = calib("bad.csv -o bad.json", "bad");
    EXPECT_EQ(r.rc, 2);
    EXPECT_EQ(r.err.rfind("bad.csv:5:", 0), 0u) << r.err;
    r = calib("missing.csv -o bad.json", "bad2");
    EXPECT_EQ(r.rc, 2);
    r = calib("bad.csv", "bad3");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("usage"), std::string::npos);
    r = calib("bad.csv --method ellipse -o x.json", "bad4");
    EXPECT_EQ(r.rc, 2);
    {
        std::ofstream f("short.csv");
        f << "# sins-recording v1\n# rate_hz=100\nt_us,ax,ay,az\n0,1,2,3\n10000,1,2,3\n";
    }
    r = calib("short.csv -o short.json", "short");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("too short"), std::string::npos) << r.err;
}

TEST(CalibTool, RealXsensLsqLeavesAtMost0p15MgRms)
{
    std::ifstream in(SINS_XSENS_ACC);
    if (!in) GTEST_SKIP() << "no " << SINS_XSENS_ACC;
    // Recording v1 from the 4-column text: counts minus 32768, 100 Hz.
    {
        std::ofstream f("xsens.csv");
        f << "# sins-recording v1\n# rate_hz=100\n# accel_lsb_per_g=4050\n"
             "# offset=-32768 counts on every axis\nt_us,ax,ay,az\n";
        double t, x, y, z;
        long long prev = -1;
        while (in >> t >> x >> y >> z) {
            const long long us = std::llround(t * 1e6);
            if (us <= prev) continue;
            prev = us;
            f << us << ',' << std::lround(x) - 32768 << ',' << std::lround(y) - 32768 << ','
              << std::lround(z) - 32768 << '\n';
        }
    }
    const ToolRun r = calib("xsens.csv -o xsens.json", "xsens");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("uncalibrated (nominal)"), std::string::npos);
    json_error_t je;
    json_t *root = json_load_file("xsens.json", 0, &je);
    ASSERT_NE(root, nullptr);
    json_t *rep = json_object_get(root, "report");
    const double after = json_number_value(json_object_get(rep, "rms_after_mps2"));
    const double before = json_number_value(json_object_get(rep, "rms_before_mps2"));
    EXPECT_GE(json_array_size(json_object_get(rep, "poses")), 30u);
    EXPECT_STREQ(json_string_value(json_object_get(rep, "method")), "lsq");
    json_decref(root);
    EXPECT_LE(after, 0.15e-3 * truth::kG);
    EXPECT_GT(before, 100 * after);
}

TEST(CalibTool, LsqWithoutDiagonalSensorsKeepsTheNominalDiagonal)
{
    Sim s(41);
    s.sp.diag = false;
    s.sp.pose_s = 4.0;
    std::vector<Eigen::Matrix3d> rots;
    for (int k = 0; k < 12; k++) rots.push_back(truth::random_rotation(s.rng));
    truth::write_rec("lsq_nodiag.csv", s.sp, s.qa, s.qg, rots);
    const ToolRun r = calib("lsq_nodiag.csv -o lsq_nodiag.json", "lsq_nodiag");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_EQ(r.out.find("gyro K0 from"), std::string::npos);
    EXPECT_EQ(r.out.find("A_0:"), std::string::npos);
    const sins_cal_t c = load("lsq_nodiag.json");
    for (int j = 0; j < 3; j++) {
        EXPECT_EQ(c.accel.Kp[j], 1.0 / std::sqrt(3.0));
        EXPECT_EQ(c.gyro.Kp[j], 1.0 / std::sqrt(3.0));
    }
    EXPECT_EQ(c.accel.bias[3], 0.0);
    const Eigen::Matrix3d R = truth::lsq_frame(s.qa);
    for (int i = 0; i < 3; i++)
        EXPECT_LT(truth::angle(row(c.accel.K, i), R * s.qa.K.row(i).transpose()), 100e-6) << i;
}
