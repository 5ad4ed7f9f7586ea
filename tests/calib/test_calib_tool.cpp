// sins-calib accuracy on simulated truth from sins-sim (scenarios written
// here, the truth from --cal-out), identity with the board's
// cal_six_compute, refusals, the real Xsens and T265 recordings through
// sins-import, bad input.
#include <gtest/gtest.h>
#include <jansson.h>
#include <sys/wait.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "cal_json.h"
#include "sins/cal_six.h"
}

namespace {

constexpr double kG = SINS_G_DEFAULT;
constexpr double kPi = SINS_PI;
const double kMg = 4096.0 / 1000.0;  // counts per mg (4096 LSB/g)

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

ToolRun run(const std::string &bin, const std::string &args, const std::string &tag)
{
    const std::string o = tag + ".stdout", e = tag + ".stderr";
    const std::string cmd = bin + " " + args + " >" + o + " 2>" + e;
    const int st = std::system(cmd.c_str());
    ToolRun r;
    r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.out = slurp(o);
    r.err = slurp(e);
    return r;
}

ToolRun calib(const std::string &args, const std::string &tag) { return run(SINS_CALIB_BIN, args, tag); }

sins_cal_t load(const std::string &path)
{
    sins_cal_t c{};
    char err[512];
    EXPECT_EQ(cal_json_load(path.c_str(), &c, err, sizeof err), 0) << err;
    return c;
}

Eigen::Vector3d row(const double (*K)[3], int i) { return Eigen::Vector3d(K[i][0], K[i][1], K[i][2]); }
Eigen::Vector3d vec(const double *v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
Eigen::Matrix3d mat(const double (*K)[3])
{
    Eigen::Matrix3d m;
    for (int i = 0; i < 3; i++) m.row(i) = row(K, i).transpose();
    return m;
}

double angle(const Eigen::Vector3d &a, const Eigen::Vector3d &b)
{
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The lsq frame of a quad: x along u_x, y in the plane of u_x, u_y. Rows:
// the frame's axes in body coordinates (a direction u there is R u).
Eigen::Matrix3d lsq_frame(const cal_quad_t &q)
{
    const Eigen::Vector3d x = row(q.K, 0).normalized();
    Eigen::Vector3d y = row(q.K, 1);
    y = (y - y.dot(x) * x).normalized();
    Eigen::Matrix3d R;
    R.row(0) = x.transpose();
    R.row(1) = y.transpose();
    R.row(2) = x.cross(y).transpose();
    return R;
}

// Frame-free K0 = u_0 K^-1 of a quad.
Eigen::RowVector3d k0(const cal_quad_t &q) { return vec(q.Kp).transpose() * mat(q.K).inverse(); }

// A sins-sim scenario of static poses: ICM-42688-class noise (accel
// 70 ug/sqrt(Hz), gyro 2.8 mdps/sqrt(Hz)) at 1 kHz, so one-sample sigma =
// D sqrt(rate/2) = 1.565 mg = 6.41 counts and 0.0626 dps = 1.03 counts;
// each sensor's axis rotated by a random vector of up to ~10 mrad, scale
// within +-3 %, accel bias within +-40 mg, gyro bias within +-50 counts
// (drawn from the seed). Each pose: a 2 s minimum-jerk turn, then
// pose_s still. pose: a JSON fragment, "\"face_up\": \"+x\"" or
// "\"rpy_deg\": [r, p, y]".
struct Scenario {
    std::string tag;
    unsigned seed = 1;
    double pose_s = 10.0;
    std::vector<std::string> poses;
    double g = 0.0; // local gravity of the scenario (0: sins-sim's default)
    // Issue 12's gyro scenarios (defaults: the accel scenarios above).
    int rate_hz = 1000;
    double move_s = 2.0;
    double gyro_mis_min_deg = -1;  // >= 0: each gyro axis rotated by |v| in [min, max] deg, random direction
    double gyro_mis_max_deg = -1;
    std::string faults = "";       // JSON array body for "faults", or empty
    int gyro_fs = 0;               // gyro_fs_counts (0: sins-sim's default)
    double radius = 0;             // board_radius_m (0: all sensors at the origin)
    double gsens_min_dpg = 0;      // > 0: each gyro's g-sensitivity, per component, |.| uniform in
    double gsens_max_dpg = 0;      // [min, max] deg/s per g, random sign (drawn from the seed)
};

std::string rpy(double r, double p, double y)
{
    char b[128];
    std::snprintf(b, sizeof b, "\"rpy_deg\": [%.9f, %.9f, %.9f]", r, p, y);
    return b;
}

std::string face(const char *f) { return std::string("\"face_up\": \"") + f + "\""; }

// Writes TAG.scn.json, runs sins-sim: TAG.csv (recording) and TAG.true.json
// (the true calibration). Returns the true calibration.
sins_cal_t simulate(const Scenario &sc)
{
    std::mt19937 rng(sc.seed);
    std::mt19937 rng_gs(sc.seed + 7000u);  // its own stream: the other draws stay as they were
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double mis_deg = 0.01 / std::sqrt(3.0) * 180.0 / kPi;  // per component
    auto sensors = [&](double bias_max, double density, bool gyro) {
        std::string s = "{\"all\": {\"noise_density\": " + std::to_string(density) + "}";
        const char *names[4] = {"x", "y", "z", "0"};
        for (const char *n : names) {
            char b[256];
            if (gyro && sc.gyro_mis_min_deg >= 0) {
                // a random direction, magnitude uniform in [min, max]
                Eigen::Vector3d v = Eigen::Vector3d::Zero();
                while (v.norm() < 1e-3) v = Eigen::Vector3d(u(rng), u(rng), u(rng));
                const double mag = sc.gyro_mis_min_deg + (sc.gyro_mis_max_deg - sc.gyro_mis_min_deg) * 0.5 * (1.0 + u(rng));
                v = v.normalized() * mag;
                const double se = 0.03 * u(rng), bi = bias_max * u(rng);
                std::snprintf(b, sizeof b,
                              ", \"%s\": {\"misalign_deg\": [%.9f, %.9f, %.9f], \"scale_err\": %.9f, "
                              "\"bias\": %.6f",
                              n, v[0], v[1], v[2], se, bi);
                s += b;
                if (sc.gsens_max_dpg > 0) {
                    double gs[3];
                    for (double &x : gs) {
                        const double gm = sc.gsens_min_dpg + (sc.gsens_max_dpg - sc.gsens_min_dpg) * 0.5 * (1.0 + u(rng_gs));
                        x = u(rng_gs) < 0 ? -gm : gm;
                    }
                    std::snprintf(b, sizeof b, ", \"gsens_dps_per_g\": [%.9f, %.9f, %.9f]", gs[0], gs[1], gs[2]);
                    s += b;
                }
                s += "}";
                continue;
            }
            std::snprintf(b, sizeof b,
                          ", \"%s\": {\"misalign_deg\": [%.9f, %.9f, %.9f], \"scale_err\": %.9f, "
                          "\"bias\": %.6f}",
                          n, mis_deg * u(rng), mis_deg * u(rng), mis_deg * u(rng), 0.03 * u(rng),
                          bias_max * u(rng));
            s += b;
        }
        return s + "}";
    };
    std::string j = "{\"format\": \"sins-scenario/1\", \"name\": \"" + sc.tag +
                    "\", \"rate_hz\": " + std::to_string(sc.rate_hz) + ", \"seed\": " + std::to_string(sc.seed) +
                    (sc.gyro_fs > 0 ? ", \"gyro_fs_counts\": " + std::to_string(sc.gyro_fs) : std::string()) +
                    (sc.radius > 0 ? ", \"board_radius_m\": " + std::to_string(sc.radius) : std::string()) +
                    (sc.g > 0.0 ? ", \"g_mps2\": " + std::to_string(sc.g) : std::string()) +
                    ", \"accel_lsb_per_g\": 4096, \"gyro_lsb_per_dps\": 16.4";
    j += ", \"accel\": " + sensors(0.04 * 4096.0, 70.0, false);
    j += ", \"gyro\": " + sensors(50.0, 2.8, true);
    j += ", \"segments\": [";
    for (size_t k = 0; k < sc.poses.size(); k++) {
        char b[64];
        std::snprintf(b, sizeof b, ", \"move_s\": %.3f, \"duration_s\": %.3f}", sc.move_s, sc.pose_s);
        j += std::string(k ? ", " : "") + "{\"type\": \"static\", " + sc.poses[k] + b;
    }
    j += "]";
    if (!sc.faults.empty()) j += ", \"faults\": [" + sc.faults + "]";
    j += "}\n";
    {
        std::ofstream f(sc.tag + ".scn.json");
        f << j;
    }
    const ToolRun r = run(SINS_SIM_BIN,
                          sc.tag + ".scn.json -o " + sc.tag + ".csv --cal-out " + sc.tag + ".true.json",
                          sc.tag + ".sim");
    EXPECT_EQ(r.rc, 0) << r.err;
    return load(sc.tag + ".true.json");
}

// 24 (or n) uniformly random orientations.
std::vector<std::string> random_poses(std::mt19937 &rng, size_t n)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<std::string> v;
    for (size_t k = 0; k < n; k++)
        v.push_back(rpy(180.0 * u(rng), std::asin(u(rng)) * 180.0 / kPi, 180.0 * u(rng)));
    return v;
}

// Prints the worst errors against the truth (for the closing notes):
// axes (urad, in the frame R), scales (ppm), accel biases (mg).
void print_errors(const char *tag, const sins_cal_t &c, const sins_cal_t &t, const Eigen::Matrix3d &R)
{
    double ax = 0, sc = 0, bi = 0;
    for (int i = 0; i < 4; i++) {
        const Eigen::Vector3d ue = i < 3 ? row(c.accel.K, i) : vec(c.accel.Kp);
        const Eigen::Vector3d ut = i < 3 ? row(t.accel.K, i) : vec(t.accel.Kp);
        ax = std::fmax(ax, angle(ue, R * ut));
        sc = std::fmax(sc, std::fabs(c.accel.scale[i] / t.accel.scale[i] - 1.0));
        bi = std::fmax(bi, std::fabs(c.accel.bias[i] - t.accel.bias[i]));
    }
    std::printf("%s: worst axis error %.1f urad, scale %.1f ppm, accel bias %.4f mg\n", tag, ax * 1e6,
                sc * 1e6, bi / kMg);
}

const char *kFaces[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

ToolRun replay(const std::string &args, const std::string &tag) { return run(SINS_REPLAY_BIN, args, tag); }

double read_real(json_t *a, size_t i) { return json_number_value(json_array_get(a, i)); }

}  // namespace

TEST(CalibTool, SixPositionOnALevelSurfaceIsWithinTargetsAndIdenticalToTheBoard)
{
    Scenario sc{"six_level", 11, 10.0, {}};
    for (const char *f : kFaces) sc.poses.push_back(face(f));
    const sins_cal_t t = simulate(sc);
    const ToolRun r = calib("six_level.csv --method six-position -o six_level.json", "six_level");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("WARNING: six-position assumes a level surface"), std::string::npos);
    const sins_cal_t c = load("six_level.json");
    print_errors("six_level", c, t, Eigen::Matrix3d::Identity());
    for (int i = 0; i < 3; i++)
        EXPECT_LT(angle(row(c.accel.K, i), row(t.accel.K, i)), 100e-6) << i;
    EXPECT_LT(angle(vec(c.accel.Kp), vec(t.accel.Kp)), 100e-6);
    for (int i = 0; i < 4; i++) {
        EXPECT_NEAR(c.accel.scale[i] / t.accel.scale[i] - 1.0, 0.0, 100e-6) << i;
        EXPECT_NEAR(c.accel.bias[i], t.accel.bias[i], 0.1 * kMg) << i;
        EXPECT_NEAR(c.gyro.bias[i], t.gyro.bias[i], 0.1) << i;
        // sins-sim's sigma = D sqrt(rate / 2) s_i: 70 ug/sqrt(Hz) * sqrt(500 Hz)
        // = 1.565 mg times the sensor's true scale; stated as sqrt(sigma^2 + 1/12).
        const double sigma = 70e-6 * kG * std::sqrt(500.0) * t.accel.scale[i];
        EXPECT_NEAR(t.accel.noise[i], std::hypot(sigma, std::sqrt(1.0 / 12.0)), 1e-9);
        EXPECT_NEAR(c.accel.noise[i], t.accel.noise[i], 0.1) << i;
    }
    for (int j = 0; j < 3; j++) EXPECT_NEAR(c.accel.K0[j], k0(t.accel)[j], 150e-6);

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
        // The tool averaged still samples of the right pose (+x -x ... -z).
        Eigen::Vector3d f = Eigen::Vector3d::Zero();
        f[static_cast<int>(p / 2)] = (p % 2) ? -kG : kG;
        for (int i = 0; i < 4; i++) {
            const Eigen::Vector3d ui = i < 3 ? row(t.accel.K, i) : vec(t.accel.Kp);
            EXPECT_NEAR(cp[p].mean_a[i], t.accel.scale[i] * ui.dot(f) + t.accel.bias[i], 0.3) << p;
        }
        EXPECT_GT(cp[p].n, 6000u);
    }
    json_decref(root);
    const cal_nominal_t na{cal_scale_nom_accel(4096.0, kG), 32767, 0xF};
    const cal_nominal_t ng{cal_scale_nom_gyro(16.4), 32767, 0xF};
    sins_cal_t b{};
    cal_six_report_t rep{};
    ASSERT_EQ(cal_six_compute(cp, kG, 0.05, &na, &ng, nullptr, &b, &rep), 0);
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
    // resid (the FDI floors) written, read back bit for bit, and the board's
    ASSERT_TRUE(c.accel.has_resid);
    ASSERT_TRUE(c.gyro.has_resid);
    EXPECT_EQ(b.accel.resid.parity, c.accel.resid.parity);
    EXPECT_EQ(b.accel.resid.norm, c.accel.resid.norm);
    EXPECT_EQ(b.gyro.resid.parity, c.gyro.resid.parity);
    EXPECT_EQ(c.gyro.resid.norm, 0.0);
    // noise only (10 s poses): of the order of a pose mean's noise, 1.565 mg
    // over sqrt(10^4) = 0.16 mg = 1.5 mm/s^2 per sensor at most
    EXPECT_GT(c.accel.resid.parity, 0.0);
    EXPECT_LT(c.accel.resid.parity, 1.5e-3);
    EXPECT_LT(c.accel.resid.norm, c.accel.resid.parity);
}

TEST(CalibTool, SixPositionOnATiltedSurfaceWarnsAndDegrades)
{
    // Each face's pose off level by 3 to 4 mrad (rpy_deg, roll about x after
    // pitch about y): eq. 9 cannot see it; the axes come out wrong by that
    // order, and the report warns.
    const double d = 0.2;  // degrees, 3.5 mrad
    Scenario sc{"six_tilt", 12, 10.0,
                {rpy(0, -90 + d, 0), rpy(0, 90 - d, 0), rpy(90 + d, 0, 0), rpy(-90 + d, 0, 0),
                 rpy(d, -d, 0), rpy(180 - d, d, 0)}};
    const sins_cal_t t = simulate(sc);
    const ToolRun r = calib("six_tilt.csv --method six-position -o six_tilt.json", "six_tilt");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("WARNING: six-position assumes a level surface"), std::string::npos);
    EXPECT_NE(slurp("six_tilt.json").find("six-position assumes a level surface"), std::string::npos);
    const sins_cal_t c = load("six_tilt.json");
    double worst = 0;
    for (int i = 0; i < 3; i++) worst = std::fmax(worst, angle(row(c.accel.K, i), row(t.accel.K, i)));
    std::printf("six_tilt: worst axis error %.0f urad\n", worst * 1e6);
    EXPECT_GT(worst, 1e-3);
    EXPECT_LT(worst, 3 * 0.0035 * std::sqrt(2.0));
}

namespace {

// Gyro errors against the truth, in the accelerometers' frame R (truth's
// axes are in the housing frame): axes (rad), scales (relative), biases
// (deg/s), for G_x, G_y, G_z, G_0.
struct GyroErr {
    double axis[4] = {0}, scale[4] = {0}, bias_dps[4] = {0};
    double worst_axis() const { return std::fmax(std::fmax(axis[0], axis[1]), std::fmax(axis[2], axis[3])); }
    void print(const char *tag) const
    {
        std::printf("%s gyro: axis errors %.1f %.1f %.1f %.1f urad, scale %.1f %.1f %.1f %.1f ppm, bias "
                    "%.5f %.5f %.5f %.5f deg/s\n",
                    tag, axis[0] * 1e6, axis[1] * 1e6, axis[2] * 1e6, axis[3] * 1e6, scale[0] * 1e6,
                    scale[1] * 1e6, scale[2] * 1e6, scale[3] * 1e6, bias_dps[0], bias_dps[1], bias_dps[2],
                    bias_dps[3]);
    }
    // Issue 12's targets: axes within 150 urad, scales within 200 ppm,
    // biases within 0.002 deg/s.
    void expect_targets() const
    {
        for (int i = 0; i < 4; i++) {
            EXPECT_LT(axis[i], 150e-6) << "gyro " << i;
            EXPECT_LT(std::fabs(scale[i]), 200e-6) << "gyro " << i;
            EXPECT_LT(std::fabs(bias_dps[i]), 0.002) << "gyro " << i;
        }
    }
};

GyroErr gyro_errors(const sins_cal_t &c, const sins_cal_t &t, const Eigen::Matrix3d &R)
{
    GyroErr e;
    for (int i = 0; i < 4; i++) {
        const Eigen::Vector3d ue = i < 3 ? row(c.gyro.K, i) : vec(c.gyro.Kp);
        const Eigen::Vector3d ut = i < 3 ? row(t.gyro.K, i) : vec(t.gyro.Kp);
        // the format's unit axes (sins-cal/1): K rows and Kp of length 1
        EXPECT_NEAR(ue.norm(), 1.0, 1e-9) << "gyro axis " << i << " is not a unit vector";
        e.axis[i] = angle(ue, R * ut.normalized());
        e.scale[i] = c.gyro.scale[i] / t.gyro.scale[i] - 1.0;
        e.bias_dps[i] = (c.gyro.bias[i] - t.gyro.bias[i]) / t.gyro.scale[i] * 180.0 / kPi;
    }
    return e;
}

// The chi-square quantile with k degrees of freedom at z standard normal
// deviations (Wilson-Hilferty, within 1 % of the exact for k >= 10).
double chi2_quantile(double k, double z)
{
    const double a = 2.0 / (9.0 * k);
    return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

// Issue 12 item 3: the held-out (leave-one-pose-out) figures of the report,
// each against its in-sample fit residual and against the noise of the
// recording, which sins-sim's truth states: noise[i] (counts, one sample,
// rounding included; white: sins-sim adds independent Gaussian noise to
// every sample before rounding), scale[i], K, K0. For a residual whose
// noise alone has RMS sigma over N terms, fitted with p parameters,
// N fit^2 / sigma^2 is chi-square with N - p degrees of freedom, and the
// held-out residuals have the mean square sigma^2 N / (N - p) (with equal
// leverage: 1 / (1 - p / N) each). Asserted, with the 0.05 % tails of
// chi-square (z = 3.3):
//   sigma sqrt(q(N - p, -z) / N) < fit < held out < sigma sqrt(N / (N - p)) sqrt(q(N, z) / N).
// The four checks and their sigma, p, N:
// - |a| - g per pose: sigma_k^2 = sum_j ((g^T K^-1)_j noise_j / s_j)^2 / n_k
//   (the pose mean's noise along gravity), p = 9, N poses;
// - A_0's parity residual per pose: sigma_k^2 = ((noise_0 / s_0)^2 +
//   sum_j (K0_j noise_j / s_j)^2) / n_k, p = 4 (A_0's own; the triad
//   refitted without the pose moves the held-out parity residual far less:
//   measured held out / expected 0.86-1.12 over the four recordings);
// - the gravity direction after each turn (rad): two components, each
//   of variance sigma_w^2 dt T (the gyro noise integrated over the turn's
//   T, sigma_w^2 the mean of (noise_j / s_j)^2) plus sigma_a^2 / (g^2 n)
//   for each of the two stills (n the mean pose length); N = 2 x turns,
//   p = 12;
// - G_0's residual over the turns' samples (counts): sigma^2 = noise_0^2 +
//   s_0^2 sum_j (K0_j noise_j / s_j)^2, p = 4, N samples.
void expect_held_out_within_noise(const std::string &tag, const sins_cal_t &t, double rate_hz)
{
    constexpr double z = 3.3;
    json_error_t je;
    json_t *root = json_load_file((tag + ".json").c_str(), 0, &je);
    ASSERT_NE(root, nullptr) << je.text;
    json_t *rep = json_object_get(root, "report");
    json_t *p = json_object_get(rep, "params");
    auto num = [&](const char *k) {
        json_t *v = json_object_get(p, k);
        EXPECT_TRUE(json_is_number(v)) << k;
        return json_number_value(v);
    };
    auto band = [&](const char *what, double fit, double loo, double sigma, double n, double npar) {
        const double lo = sigma * std::sqrt(chi2_quantile(n - npar, -z) / n);
        const double hi = sigma * std::sqrt(n / (n - npar)) * std::sqrt(chi2_quantile(n, z) / n);
        std::printf("%s %s: fit %.4g, held out %.4g; noise %.4g: expected fit %.4g, held out %.4g; bounds "
                    "%.4g .. %.4g\n",
                    tag.c_str(), what, fit, loo, sigma, sigma * std::sqrt((n - npar) / n),
                    sigma * std::sqrt(n / (n - npar)), lo, hi);
        EXPECT_GT(fit, lo) << what;
        EXPECT_GT(loo, fit) << what;
        EXPECT_LT(loo, hi) << what;
    };
    const Eigen::Matrix3d Ka = mat(t.accel.K).inverse();
    json_t *poses = json_object_get(rep, "poses");
    const double np = double(json_array_size(poses));
    ASSERT_GE(np, 9.0);
    double va = 0, v0 = 0, nsum = 0;
    for (size_t k = 0; k < json_array_size(poses); k++) {
        json_t *e = json_array_get(poses, k);
        json_t *mean = json_object_get(e, "mean");
        const double n = double(json_integer_value(json_object_get(e, "n")));
        Eigen::Vector3d x;
        for (int j = 0; j < 3; j++) x[j] = (read_real(mean, size_t(j)) - t.accel.bias[j]) / t.accel.scale[j];
        const Eigen::RowVector3d gk = (Ka * x).normalized().transpose() * Ka;
        double sa = 0, s0 = std::pow(t.accel.noise[3] / t.accel.scale[3], 2);
        for (int j = 0; j < 3; j++) {
            sa += std::pow(gk[j] * t.accel.noise[j] / t.accel.scale[j], 2);
            s0 += std::pow(t.accel.K0[j] * t.accel.noise[j] / t.accel.scale[j], 2);
        }
        va += sa / n;
        v0 += s0 / n;
        nsum += n;
    }
    band("|a| - g (m/s^2)", json_number_value(json_object_get(rep, "rms_after_mps2")),
         num("loo_accel_rms_mps2"), std::sqrt(va / np), np, 9);
    band("A_0 parity (m/s^2)", num("a0_rms_mps2"), num("loo_a0_rms_mps2"), std::sqrt(v0 / np), np, 4);
    // gyro: the gravity direction after each turn
    double sw = 0, sa = 0;
    for (int j = 0; j < 3; j++) {
        sw += std::pow(t.gyro.noise[j] / t.gyro.scale[j], 2) / 3.0;
        sa += std::pow(t.accel.noise[j] / t.accel.scale[j] / t.g_mps2, 2) / 3.0;
    }
    json_t *turns = json_object_get(p, "gyro_turns");
    const double nt = double(json_array_size(turns));
    ASSERT_GE(nt, 8.0);
    double ve = 0;
    for (size_t k = 0; k < json_array_size(turns); k++) {
        json_t *e = json_array_get(turns, k);
        const double T =
            json_number_value(json_object_get(e, "t1_s")) - json_number_value(json_object_get(e, "t0_s"));
        ve += 2.0 * (sw * T / rate_hz + 2.0 * sa / (nsum / np)) / nt;
    }
    band("gravity direction after the turns (rad)", num("gyro_turn_rms_rad"), num("gyro_loo_rms_rad"),
         std::sqrt(ve), 2.0 * nt, 12);
    // G_0 over the turns
    double vg0 = std::pow(t.gyro.noise[3], 2);
    for (int j = 0; j < 3; j++)
        vg0 += std::pow(t.gyro.scale[3] * t.gyro.K0[j] * t.gyro.noise[j] / t.gyro.scale[j], 2);
    band("G_0 over the turns (counts)", num("g0_turn_rms_counts"), num("g0_loo_rms_counts"), std::sqrt(vg0),
         num("g0_turn_samples"), 4);
    json_decref(root);
}

void check_lsq(unsigned seed, size_t npose)
{
    std::mt19937 rng(seed + 1000u);
    const std::string tag = "lsq_" + std::to_string(seed);
    const sins_cal_t t = simulate({tag, seed, 10.0, random_poses(rng, npose)});
    const ToolRun r = calib(tag + ".csv -o " + tag + ".json", tag);  // default: lsq
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("poses found: " + std::to_string(npose)), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("lsq:"), std::string::npos);
    const sins_cal_t c = load(tag + ".json");
    // Truth in the lsq frame: x along A_x, y in the plane of A_x and A_y.
    const Eigen::Matrix3d R = lsq_frame(t.accel);
    print_errors(tag.c_str(), c, t, R);
    for (int i = 0; i < 3; i++)
        EXPECT_LT(angle(row(c.accel.K, i), R * row(t.accel.K, i)), 60e-6) << i;
    EXPECT_LT(angle(vec(c.accel.Kp), R * vec(t.accel.Kp)), 60e-6);
    // Frame-free: the angles between the sensor axes.
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++) {
            auto ax = [](const cal_quad_t &q, int k) { return k < 3 ? row(q.K, k) : vec(q.Kp); };
            EXPECT_NEAR(angle(ax(c.accel, i), ax(c.accel, j)), angle(ax(t.accel, i), ax(t.accel, j)),
                        60e-6) << i << j;
        }
    for (int i = 0; i < 4; i++) {
        EXPECT_NEAR(c.accel.scale[i] / t.accel.scale[i] - 1.0, 0.0, 100e-6) << i;
        EXPECT_NEAR(c.accel.bias[i], t.accel.bias[i], 0.1 * kMg) << i;
        EXPECT_NEAR(c.gyro.bias[i], t.gyro.bias[i], 0.1) << i;
        EXPECT_NEAR(c.accel.noise[i], t.accel.noise[i], 0.1) << i;
        EXPECT_NEAR(c.gyro.noise[i], t.gyro.noise[i], 0.05) << i;
    }
    // K0 is frame-free.
    for (int j = 0; j < 3; j++) EXPECT_NEAR(c.accel.K0[j], k0(t.accel)[j], 100e-6);
    // resid: the held-out (leave-one-pose-out) figures of the report, read
    // back bit for bit; at or above the fit's in-sample |a| - g
    {
        json_error_t je;
        json_t *root = json_load_file((tag + ".json").c_str(), 0, &je);
        ASSERT_NE(root, nullptr);
        json_t *rep = json_object_get(root, "report");
        json_t *pa = json_object_get(rep, "params");
        ASSERT_TRUE(c.accel.has_resid);
        EXPECT_EQ(c.accel.resid.norm, json_number_value(json_object_get(pa, "loo_accel_rms_mps2")));
        EXPECT_EQ(c.accel.resid.parity, json_number_value(json_object_get(pa, "loo_a0_rms_mps2")));
        EXPECT_GE(c.accel.resid.norm, json_number_value(json_object_get(rep, "rms_after_mps2")));
        EXPECT_GT(c.accel.resid.parity, 0.0);
        EXPECT_LT(c.accel.resid.parity, 1.5e-3);
        ASSERT_TRUE(c.gyro.has_resid);
        EXPECT_GT(c.gyro.resid.parity, 0.0);
        EXPECT_LT(c.gyro.resid.parity, 1e-3);
        json_decref(root);
    }
    // Gyro (issue 12): the four gyro axes, scales and biases against the
    // truth in the accelerometers' frame (one joint frame), at the issue's
    // targets (this scenario has 23 turns of 2 s at 1 kHz).
    const GyroErr ge = gyro_errors(c, t, R);
    ge.print(tag.c_str());
    ge.expect_targets();
    expect_held_out_within_noise(tag, t, 1000.0);
}

// Rewrites a recording v1 without the a0 and g0 columns.
void drop_diagonal(const std::string &in, const std::string &out)
{
    std::ifstream f(in);
    std::ofstream o(out);
    std::string line;
    while (std::getline(f, line)) {
        if (line.empty() || line[0] == '#') {
            o << line << '\n';
            continue;
        }
        std::stringstream ss(line);
        std::string field, res;
        for (int k = 0; std::getline(ss, field, ','); k++)
            if (k != 4 && k != 8) res += (res.empty() ? "" : ",") + field;
        o << res << '\n';
    }
}

}  // namespace

TEST(CalibTool, LsqWith24RandomPosesIsWithinTargetsInItsFrame)
{
    check_lsq(21, 24);
    check_lsq(22, 24);
}

TEST(CalibTool, LsqRefusesTooFewPoses)
{
    std::mt19937 rng(31);
    simulate({"lsq_few", 31, 3.0, random_poses(rng, 8)});
    const ToolRun r = calib("lsq_few.csv --method lsq -o lsq_few.json", "lsq_few");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("at least 9"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("REFUSED"), std::string::npos);
}

TEST(CalibTool, LsqRefusesPosesTooAlike)
{
    // Twelve poses, all with z up within 2 degrees: z bias and scale cannot
    // be told apart.
    std::mt19937 rng(32);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Scenario sc{"lsq_alike", 32, 3.0, {}};
    for (int k = 0; k < 12; k++) sc.poses.push_back(rpy(1.4 * u(rng), 1.4 * u(rng), 170.0 * u(rng)));
    simulate(sc);
    const ToolRun r = calib("lsq_alike.csv -o lsq_alike.json", "lsq_alike");
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.err.find("too alike"), std::string::npos) << r.err;
}

TEST(CalibTool, SixPositionRefusesAMissingFace)
{
    Scenario sc{"six_missing", 33, 3.0, {}};
    for (int f = 0; f < 5; f++) sc.poses.push_back(face(kFaces[f]));
    simulate(sc);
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

namespace {

struct RealRms {
    double before = -1, after = -1;  // from the JSON report, m/s^2
    double printed_before = -1, printed_after = -1;  // from the printed report
    size_t poses = 0;
};

// Runs sins-calib --method lsq on an imported recording; the RMS figures
// from CAL.json and from the report line on stdout.
RealRms calib_real(const std::string &tag)
{
    RealRms m;
    const ToolRun r = calib(tag + ".csv --method lsq -o " + tag + ".json", tag);
    EXPECT_EQ(r.rc, 0) << r.out << r.err;
    const size_t at = r.out.find("uncalibrated (nominal)");
    EXPECT_NE(at, std::string::npos) << r.out;
    if (at != std::string::npos) {
        const size_t cal = r.out.find("calibrated ", at + 22);
        EXPECT_NE(cal, std::string::npos);
        if (cal != std::string::npos) {
            m.printed_before = std::atof(r.out.c_str() + at + 22);
            m.printed_after = std::atof(r.out.c_str() + cal + 11);
        }
    }
    json_error_t je;
    json_t *root = json_load_file((tag + ".json").c_str(), 0, &je);
    EXPECT_NE(root, nullptr) << je.text;
    if (root == nullptr) return m;
    json_t *rep = json_object_get(root, "report");
    m.after = json_number_value(json_object_get(rep, "rms_after_mps2"));
    m.before = json_number_value(json_object_get(rep, "rms_before_mps2"));
    m.poses = json_array_size(json_object_get(rep, "poses"));
    EXPECT_STREQ(json_string_value(json_object_get(rep, "method")), "lsq");
    json_decref(root);
    std::printf("%s: %zu poses, |a| - g RMS uncalibrated %.4f m/s^2 (%.3f mg), calibrated %.6f m/s^2 "
                "(%.4f mg)\n",
                tag.c_str(), m.poses, m.before, m.before / kG * 1e3, m.after, m.after / kG * 1e3);
    // The printed report states the same figures (%.4f and %.6f m/s^2).
    EXPECT_NEAR(m.printed_before, m.before, 0.6e-4);
    EXPECT_NEAR(m.printed_after, m.after, 0.6e-6);
    return m;
}

bool real_file(const std::string &name)
{
    std::ifstream f(std::string(SINS_REAL_DATA) + "/" + name);
    return f.good();
}

// The Xsens pair through sins-import into TAG.csv, with issue 12's nominal
// scales (--lsb 4050 --gyro-lsb 109.2: the gyro's 31 % off the fitted one).
ToolRun import_xsens(const std::string &tag)
{
    const std::string R = SINS_REAL_DATA;
    return run(SINS_IMPORT_BIN,
               R + "/xsens_acc.mat --gyro " + R + "/xsens_gyro.mat --lsb 4050 --gyro-lsb 109.2 -o " + tag + ".csv",
               tag + "_import");
}

}  // namespace

TEST(CalibTool, RealXsensThroughSinsImportLsqLeavesAtMost0p15MgRms)
{
    // The shared data must be there (SINS_REAL_DATA): a missing file fails.
    ASSERT_TRUE(real_file("xsens_acc.mat")) << SINS_REAL_DATA;
    ASSERT_TRUE(real_file("xsens_gyro.mat")) << SINS_REAL_DATA;
    // --gyro-lsb 109.2 (issue 12): lsq now fits the gyro triad, and at the
    // default 16.4 LSB/dps the fitted scale (5 x nominal) is refused by the
    // admission's range (nominal / 2.5 .. 2.5 nominal, CAL_SCALE_RATIO_MAX).
    const ToolRun im = import_xsens("xsens");
    ASSERT_EQ(im.rc, 0) << im.err;
    const RealRms m = calib_real("xsens");
    EXPECT_GE(m.poses, 30u);
    EXPECT_LE(m.after, 0.15e-3 * kG);
    EXPECT_GT(m.before, 100 * m.after);
}

TEST(CalibTool, RealT265ThroughSinsImportLsqReducesTheResidual)
{
    ASSERT_TRUE(real_file("t265_acc.mat")) << SINS_REAL_DATA;
    ASSERT_TRUE(real_file("t265_gyr.mat")) << SINS_REAL_DATA;
    const std::string R = SINS_REAL_DATA;
    // m/s^2 and rad/s; 8192 counts/g, 65.5 counts/dps; times repeat (2
    // decimals at 200 Hz): --retime (docs/import.md).
    const ToolRun im = run(SINS_IMPORT_BIN,
                           R + "/t265_acc.mat --units mps2 --lsb 8192 --gyro " + R +
                               "/t265_gyr.mat --gyro-units rads --gyro-lsb 65.5 --retime -o t265.csv",
                           "t265_import");
    ASSERT_EQ(im.rc, 0) << im.err;
    const RealRms m = calib_real("t265");
    EXPECT_GE(m.poses, 25u);  // 31 found (about 45 per the shared README)
    // Measured: 43.5 mg uncalibrated (nominal), 0.40 mg calibrated.
    EXPECT_LT(m.after, m.before / 50.0);
}

TEST(CalibTool, LsqWithoutDiagonalSensorsKeepsTheNominalDiagonal)
{
    std::mt19937 rng(41);
    const sins_cal_t t = simulate({"lsq_nodiag8", 41, 4.0, random_poses(rng, 12)});
    drop_diagonal("lsq_nodiag8.csv", "lsq_nodiag.csv");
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
    const Eigen::Matrix3d R = lsq_frame(t.accel);
    for (int i = 0; i < 3; i++)
        EXPECT_LT(angle(row(c.accel.K, i), R * row(t.accel.K, i)), 100e-6) << i;
}

// Issue 10, defect 2: the accepted range of g is one range, [9.7, 9.9]
// closed (cal_g_ok). A board calibrated where g is 9.70 or 9.90 gets a
// calibration from sins-calib that sins-replay puts in force (sins-calib
// used [9.7, 9.9] and the replay (9.7, 9.9): the calibration it wrote at
// 9.70 was refused).
TEST(CalibTool, GravityAtTheEdgesOfTheOneRangeIsAcceptedByCalibAndReplayAlike)
{
    for (const double g : {9.70, 9.90}) {
        const std::string tag = g < 9.8 ? "g970" : "g990";
        Scenario sc{tag, 5, 6.0, {}};
        sc.g = g;
        for (const char *f : kFaces) sc.poses.push_back(face(f));
        (void)simulate(sc);
        const ToolRun c = calib(tag + ".csv --method six-position -o " + tag + ".json", tag + ".calib");
        ASSERT_EQ(c.rc, 0) << c.out << c.err;
        EXPECT_EQ(load(tag + ".json").g_mps2, g);
        const ToolRun r = replay("--cal " + tag + ".json " + tag + ".csv -o " + tag + ".out.csv", tag + ".replay");
        EXPECT_EQ(r.rc, 0) << r.err;
        // and in force: flag 15 (no calibration) is clear on the rows
        const std::string out = slurp(tag + ".out.csv");
        ASSERT_GT(out.size(), 100u);
        const std::string last = out.substr(out.rfind('\n', out.size() - 2) + 1);
        const unsigned long flags = std::stoul(last.substr(last.rfind(',') + 1), nullptr, 16);
        EXPECT_EQ(flags & 0x8000u, 0u) << last;
    }
}

// Issue 10, defect 8: one eq. 9 tolerance (CAL_EQ9_TOL_MPS2, 2 mg), the
// board's and sins-calib's. The +z pose tilted by 8.5 degrees (a surface not
// level) leaves |a| - g between the board's old 2 mg and sins-calib's old
// 5 mg: sins-calib now refuses it, as the board's COMPUTE does.
TEST(CalibTool, SixPositionRefusesWhatTheBoardRefusesOneEq9Tolerance)
{
    Scenario sc{"eq9_tilt", 6, 6.0, {}};
    for (const char *f : kFaces) sc.poses.push_back(std::string(f) == "+z" ? rpy(8.5, 0.0, 0.0) : face(f));
    (void)simulate(sc);
    const ToolRun r = calib("eq9_tilt.csv --method six-position -o eq9_tilt.json", "eq9_tilt");
    EXPECT_EQ(r.rc, 2) << r.out;
    const size_t at = r.err.find("eq. 9 fails: |a| - g = ");
    ASSERT_NE(at, std::string::npos) << r.err;
    const double mg = std::fabs(std::stod(r.err.substr(at + 23)));
    EXPECT_GT(mg, CAL_EQ9_TOL_MPS2 / kG * 1e3) << r.err;
    EXPECT_LT(mg, 5.0) << "choose a tilt that the old 5 mg tolerance would have passed: " << r.err;
    EXPECT_NE(r.err.find("(tolerance 2.0 mg)"), std::string::npos) << r.err;
}


// ---- Issue 12: the gyro triad and G_0 from the turns, local gravity.
namespace {

// The issue's board: gyro axes 0.2-1.5 deg off (random directions), scales
// +-3 %, 36 random poses of 4 s joined by 2.5 s minimum-jerk turns at
// 500 Hz, ICM-42688-class noise. The truth (sins-sim's --cal-out) is the
// simulator's sensor model, with lever arms (2 cm), quantisation and
// noise the fit does not model.
Scenario gyro_board(const std::string &tag, unsigned seed)
{
    std::mt19937 rng(seed + 2000u);
    Scenario sc{tag, seed, 4.0, random_poses(rng, 36)};
    sc.rate_hz = 500;
    sc.move_s = 2.5;
    sc.gyro_mis_min_deg = 0.2;
    sc.gyro_mis_max_deg = 1.5;
    return sc;
}

json_t *report_params(const std::string &json_path)
{
    json_error_t je;
    json_t *root = json_load_file(json_path.c_str(), 0, &je);
    EXPECT_NE(root, nullptr) << je.text;
    return root;
}

json_t *params_of(json_t *root) { return json_object_get(json_object_get(root, "report"), "params"); }

// Copies a recording with its nominal gyro scale (header gyro_lsb_per_dps)
// replaced: the first guess the fit starts from.
void set_gyro_lsb(const std::string &in, const std::string &out, double lsb)
{
    std::ifstream f(in);
    std::ofstream o(out);
    std::string line;
    while (std::getline(f, line)) {
        if (line.rfind("# gyro_lsb_per_dps=", 0) == 0) {
            char b[64];
            std::snprintf(b, sizeof b, "# gyro_lsb_per_dps=%.9g", lsb);
            line = b;
        }
        o << line << '\n';
    }
}

void expect_accel_axes(const sins_cal_t &c, const sins_cal_t &t, const Eigen::Matrix3d &R, double tol)
{
    for (int i = 0; i < 3; i++) EXPECT_LT(angle(row(c.accel.K, i), R * row(t.accel.K, i)), tol) << i;
    EXPECT_LT(angle(vec(c.accel.Kp), R * vec(t.accel.Kp)), tol);
}

// A fit of data without g-sensitivity: params.gsens fitted, not
// significant, not written; every |g| within 4 standard errors and those
// below 0.0005 deg/s per g.
void expect_no_gsens(const std::string &tag, const sins_cal_t &c)
{
    EXPECT_FALSE(c.has_gsens) << tag;
    json_t *root = report_params(tag + ".json");
    json_t *gs = json_object_get(params_of(root), "gsens");
    EXPECT_TRUE(json_is_true(json_object_get(gs, "fitted"))) << tag;
    EXPECT_TRUE(json_is_false(json_object_get(gs, "written"))) << tag;
    json_t *g = json_object_get(gs, "g"), *se = json_object_get(gs, "stderr");
    ASSERT_EQ(json_array_size(g), 4u);
    const double dpg = 180.0 / kPi * kG;
    double worst = 0, worst_z = 0;
    for (size_t i = 0; i < 4; i++)
        for (size_t j = 0; j < 3; j++) {
            const double v = read_real(json_array_get(g, i), j) * dpg, s = read_real(json_array_get(se, i), j) * dpg;
            EXPECT_GT(s, 0.0) << i << " " << j;
            EXPECT_LT(s, 0.0005) << i << " " << j;
            EXPECT_LE(std::fabs(v), 4 * s) << tag << " gyro " << i << " component " << j;
            worst = std::fmax(worst, std::fabs(v));
            worst_z = std::fmax(worst_z, std::fabs(v) / s);
        }
    std::printf("%s: no g-sensitivity: largest fitted |g| %.5f deg/s per g (%.2f standard errors), chi-square %.1f "
                "(limit %.1f)\n",
                tag.c_str(), worst, worst_z, json_number_value(json_object_get(gs, "chi2")),
                json_number_value(json_object_get(gs, "chi2_limit")));
    json_decref(root);
}

}  // namespace

TEST(CalibTool, GyroTriadFromTheTurnsIsWithinTheIssueTargetsInTheAccelFrame)
{
    for (const unsigned seed : {61u, 62u}) {
        const std::string tag = "gyro_t" + std::to_string(seed);
        const sins_cal_t t = simulate(gyro_board(tag, seed));
        const ToolRun r = calib(tag + ".csv -o " + tag + ".json", tag);
        ASSERT_EQ(r.rc, 0) << r.out << r.err;
        EXPECT_NE(r.out.find("gyro: 35 turns"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("gyro fit residual"), std::string::npos);
        EXPECT_NE(r.out.find("gyro held out (leave-one-pose-out)"), std::string::npos);
        const sins_cal_t c = load(tag + ".json");
        const Eigen::Matrix3d R = lsq_frame(t.accel);  // the accelerometers' frame
        print_errors(tag.c_str(), c, t, R);
        const GyroErr e = gyro_errors(c, t, R);
        e.print(tag.c_str());
        e.expect_targets();
        expect_accel_axes(c, t, R, 60e-6);
        // Before the fit, the nominal gyro axes are 0.2-1.5 deg off: the test
        // can tell a fitted triad from a nominal one.
        GyroErr nominal;
        for (int i = 0; i < 3; i++) nominal.axis[i] = angle(Eigen::Vector3d::Unit(i), R * row(t.gyro.K, i));
        EXPECT_GT(nominal.worst_axis(), 0.2 * kPi / 180.0 * 0.99);
        // Standard errors stated for every parameter, and the truth within 5 of them.
        json_t *root = report_params(tag + ".json");
        json_t *se = json_object_get(params_of(root), "gyro_stderr");
        ASSERT_EQ(json_array_size(se), 12u);
        for (size_t k = 0; k < 12; k++) EXPECT_GT(read_real(se, k), 0.0) << k;
        for (int i = 0; i < 3; i++)
            EXPECT_LT(std::fabs(c.gyro.scale[i] - t.gyro.scale[i]), 5 * read_real(se, size_t(6 + i)) + 1e-12) << i;
        const double loo = json_number_value(json_object_get(params_of(root), "gyro_loo_rms_rad"));
        const double fit = json_number_value(json_object_get(params_of(root), "gyro_turn_rms_rad"));
        std::printf("%s: gravity direction after the turns RMS %.4f deg fitted, %.4f deg held out\n",
                    tag.c_str(), fit * 180 / kPi, loo * 180 / kPi);
        json_decref(root);
        // held out >= fit and within the noise (item 3), the diagonal sensors included
        expect_held_out_within_noise(tag, t, 500.0);
        // No g-sensitivity in the data: the fitted one is not significant
        // and not written; every component within 4 of its standard errors,
        // and those below 0.0005 deg/s per g (36 poses of 4 s at 500 Hz:
        // about 0.0003), so |g| < 0.002 deg/s per g.
        EXPECT_FALSE(t.has_gsens);
        expect_no_gsens(tag, c);
    }
}

TEST(CalibTool, GyroGSensitivityFromThePosesWithinTheIssueTarget)
{
    // issue 23 item 1: the board above with each gyro's g-sensitivity drawn
    // 0.02-0.2 deg/s per g, random sign per gyro and component
    const std::string tag = "gyro_gs";
    Scenario sc = gyro_board(tag, 64);
    sc.gsens_min_dpg = 0.02;
    sc.gsens_max_dpg = 0.2;
    const sins_cal_t t = simulate(sc);
    ASSERT_TRUE(t.has_gsens);
    const ToolRun r = calib(tag + ".csv -o " + tag + ".json", tag);
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("significant: written (gyro.gsens)"), std::string::npos) << r.out;
    const sins_cal_t c = load(tag + ".json");
    ASSERT_TRUE(c.has_gsens);
    const Eigen::Matrix3d R = lsq_frame(t.accel);  // the fit's frame: g_fit = R g_true
    const double dpg = 180.0 / kPi * kG;            // rad/s per m/s^2 -> deg/s per g
    json_t *root = report_params(tag + ".json");
    json_t *se = json_object_get(json_object_get(params_of(root), "gsens"), "stderr");
    ASSERT_EQ(json_array_size(se), 4u);
    double worst = 0, worst_rel = 0, worst_se = 0;
    for (int i = 0; i < 4; i++) {
        const Eigen::Vector3d gt = R * vec(t.gsens[i]) * dpg, gf = vec(c.gsens[i]) * dpg;
        for (int j = 0; j < 3; j++) {
            const double e = std::fabs(gf[j] - gt[j]);
            const double sej = read_real(json_array_get(se, size_t(i)), size_t(j)) * dpg;
            EXPECT_GT(sej, 0.0) << i << " " << j;
            worst = std::fmax(worst, e);
            worst_rel = std::fmax(worst_rel, e / std::fabs(gt[j]));
            worst_se = std::fmax(worst_se, sej);
            EXPECT_LE(e, std::fmax(0.1 * std::fabs(gt[j]), 0.002))
                << "gyro " << i << " component " << j << ": fitted " << gf[j] << " true " << gt[j] << " deg/s per g";
        }
    }
    json_decref(root);
    std::printf("%s: g-sensitivity worst error %.5f deg/s per g (%.2f %% of its component), largest standard "
                "error %.5f deg/s per g\n",
                tag.c_str(), worst, worst_rel * 100, worst_se);
    // the rest of the calibration keeps issue 12's targets
    const GyroErr e = gyro_errors(c, t, R);
    e.print(tag.c_str());
    e.expect_targets();
}

// Poses that cannot determine the g-sensitivity: 14 attitudes tilted 10-35
// deg from +z (the specific force spreads 0.04 g about z): the triad is
// fitted, the g-sensitivity is not (held at zero, the reason printed and a
// warning), and none is written.
TEST(CalibTool, GyroGSensitivityNotFittedFromAttitudesTooAlike)
{
    const std::string tag = "gyro_gs_alike";
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Scenario sc{tag, 65, 4.0, {}};
    for (int k = 0; k < 14; k++) {
        const double th = 10.0 + 25.0 * u(rng), ph = 2.0 * kPi * u(rng);
        sc.poses.push_back(rpy(th * std::cos(ph), th * std::sin(ph), 360.0 * u(rng) - 180.0));
    }
    sc.rate_hz = 500;
    sc.move_s = 2.5;
    sc.gyro_mis_min_deg = 0.2;
    sc.gyro_mis_max_deg = 1.5;
    sc.gsens_min_dpg = 0.02;  // there is one, but these poses cannot tell it
    sc.gsens_max_dpg = 0.2;
    (void)simulate(sc);
    const ToolRun r = calib(tag + ".csv -o " + tag + ".json", tag);
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("gyro g-sensitivity: not fitted (the still poses' specific force spreads only"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("hold the board in more distinct attitudes); none written"), std::string::npos) << r.out;
    EXPECT_FALSE(load(tag + ".json").has_gsens);
    json_t *root = report_params(tag + ".json");
    json_t *gs = json_object_get(params_of(root), "gsens");
    EXPECT_TRUE(json_is_false(json_object_get(gs, "fitted")));
    EXPECT_LT(json_number_value(json_object_get(gs, "spread_g")), 0.2);
    char *ws = json_dumps(json_object_get(json_object_get(root, "report"), "warnings"), 0);
    const std::string w = ws != nullptr ? ws : "";
    std::free(ws);
    EXPECT_NE(w.find("gyro g-sensitivity not fitted"), std::string::npos) << w;
    json_decref(root);
}

TEST(CalibTool, GyroConvergesFromNominalScales50PercentOff)
{
    const std::string tag = "gyro_far";
    const sins_cal_t t = simulate(gyro_board(tag, 63));
    const Eigen::Matrix3d R = lsq_frame(t.accel);
    // The recording claims a gyro LSB of 16.4 f LSB/dps, so true / nominal =
    // s_i / (s_nom f) for the true scales s_i (within 3 % of s_nom): f =
    // 1 / 1.5 and 1.5 put the triad at 1.5 and 1 / 1.5 x nominal; the
    // issue's "up to 50 % off" both ways, with the truth's own +-3 %
    // spread, puts the extreme sensor at 0.5 x 0.97 and 1.5 x 1.03 x
    // nominal (within the admission's [nominal / 2.5, 2.5 nominal]).
    const double s_nom = 16.4 * 180.0 / kPi;
    double smin = HUGE_VAL, smax = 0;
    for (int i = 0; i < 4; i++) {
        smin = std::fmin(smin, t.gyro.scale[i]);
        smax = std::fmax(smax, t.gyro.scale[i]);
    }
    const struct {
        const char *name;
        double f;
    } cases[] = {{"_lo", 1.0 / 1.5},
                 {"_hi", 1.5},
                 {"_half", smin / (0.5 * 0.97 * s_nom)},
                 {"_max", smax / (1.5 * 1.03 * s_nom)}};
    for (const auto &k : cases) {
        const std::string tg = tag + k.name;
        set_gyro_lsb(tag + ".csv", tg + ".csv", 16.4 * k.f);
        const ToolRun r = calib(tg + ".csv -o " + tg + ".json", tg);
        ASSERT_EQ(r.rc, 0) << r.out << r.err;
        const sins_cal_t c = load(tg + ".json");
        std::printf("%s: true / nominal %.4f .. %.4f\n", tg.c_str(), smin / (s_nom * k.f), smax / (s_nom * k.f));
        const GyroErr e = gyro_errors(c, t, R);
        e.print(tg.c_str());
        e.expect_targets();
    }
    // Five times off: the fit finds the scale, but the admission's range
    // (nominal / 2.5 .. 2.5 nominal) refuses it, with the reason.
    set_gyro_lsb(tag + ".csv", tag + "_x5.csv", 16.4 / 5.0);
    const ToolRun r = calib(tag + "_x5.csv -o " + tag + "_x5.json", tag + "_x5");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("gyro.scale"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("REFUSED"), std::string::npos);
}

TEST(CalibTool, GyroOneBadTurnDoesNotSpoilTheFit)
{
    // Turn 10 (t = 65.0 .. 67.5 s) with a 30-count bias step on G_x: about
    // 4.5 deg of rotation that never happened. The robust loss must
    // down-weight that turn and keep the targets.
    Scenario sc = gyro_board("gyro_bad", 64);
    sc.faults = R"({"sensor": "gyro.x", "kind": "bias_step", "t_s": 65.05, "duration_s": 2.4, "value": 30})";
    const sins_cal_t t = simulate(sc);
    const ToolRun r = calib("gyro_bad.csv -o gyro_bad.json", "gyro_bad");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    const sins_cal_t c = load("gyro_bad.json");
    const Eigen::Matrix3d R = lsq_frame(t.accel);
    const GyroErr e = gyro_errors(c, t, R);
    e.print("gyro_bad");
    e.expect_targets();
    json_t *root = report_params("gyro_bad.json");
    json_t *turns = json_object_get(params_of(root), "gyro_turns");
    bool found = false;
    for (size_t k = 0; k < json_array_size(turns); k++) {
        json_t *tn = json_array_get(turns, k);
        const double t0 = json_number_value(json_object_get(tn, "t0_s"));
        const double w = json_number_value(json_object_get(tn, "weight"));
        if (t0 > 64.0 && t0 < 65.5) {
            found = true;
            EXPECT_LT(w, 0.2) << "the bad turn keeps weight " << w;
            EXPECT_GT(json_number_value(json_object_get(tn, "err_rad")), 2.0 * kPi / 180.0);
        }
    }
    EXPECT_TRUE(found);
    json_decref(root);
}

TEST(CalibTool, GyroRefusesTurnsAboutTooFewAxes)
{
    // Every turn is about body x (roll) or body y (pitch at zero roll):
    // gravity reaches every direction (the accel fit is fine), but nothing
    // turns about z, so G_z's scale is not observable.
    std::mt19937 rng(65);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Scenario sc{"gyro_2ax", 65, 4.0, {}};
    sc.rate_hz = 500;
    sc.move_s = 2.5;
    for (int k = 0; k < 6; k++) {
        const double p = 80.0 * u(rng), rr = 170.0 * u(rng);
        sc.poses.push_back(rpy(0, p, 0));
        sc.poses.push_back(rpy(rr, p, 0));
        sc.poses.push_back(rpy(0, p, 0));
    }
    simulate(sc);
    const ToolRun r = calib("gyro_2ax.csv -o gyro_2ax.json", "gyro_2ax");
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.err.find("gyro: the turns are about too few axes"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("REFUSED"), std::string::npos);
}

TEST(CalibTool, GyroRefusesTooFewTurnsWhenTheTurnsSaturate)
{
    // gyro full scale 400 counts (24 deg/s): nearly every 2.5 s turn between
    // random poses saturates; too few usable turns are left.
    std::mt19937 rng(66);
    Scenario sc{"gyro_sat", 66, 4.0, random_poses(rng, 12)};
    sc.rate_hz = 500;
    sc.move_s = 2.5;
    sc.gyro_fs = 400;
    simulate(sc);
    const ToolRun r = calib("gyro_sat.csv -o gyro_sat.json", "gyro_sat");
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.err.find("gyro: too few turns between still poses"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("saturated"), std::string::npos) << r.err;
}

TEST(CalibTool, GyroRefusesTooFewTurnsWithoutSaturation)
{
    // Nine poses, the fewest the accel fit takes, are joined by eight turns,
    // the fewest the gyro fit takes: a recording with fewer turns is refused
    // by the accel fit first (LsqRefusesTooFewPoses). Here one pose's still
    // period has no quiet middle (G_x 3 counts off, 0.18 deg/s, for 0.4 s
    // about its middle: quiet enough for the still detector, not for the
    // still edges), so it is no still run; the turns into and out of it
    // become one, and seven turns are left, none saturated.
    std::mt19937 rng(68);
    Scenario sc{"gyro_few", 68, 4.0, random_poses(rng, 9)};
    sc.rate_hz = 500;
    sc.move_s = 2.5;
    // pose k is still over [6.5 k + 2.5, 6.5 (k + 1)) s: pose 4's middle at 30.5 s
    sc.faults = R"({"sensor": "gyro.x", "kind": "bias_step", "t_s": 30.3, "duration_s": 0.4, "value": 3})";
    simulate(sc);
    const ToolRun r = calib("gyro_few.csv -o gyro_few.json", "gyro_few");
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.out.find("held out (leave-one-pose-out): not available with 9 poses"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("gyro: too few turns between still poses: 7 usable (saturated: 0; still periods "
                         "with no quiet middle: 1; need >= 8)"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("REFUSED"), std::string::npos);
}

TEST(CalibTool, RealXsensGyroPredictsGravityAcrossTheTurnsBetterThanImuTk)
{
    // The issue's command: nominal scales 31 % off as the first guess.
    ASSERT_TRUE(real_file("xsens_gyro.mat")) << SINS_REAL_DATA;
    const ToolRun im = import_xsens("xsens_g");
    ASSERT_EQ(im.rc, 0) << im.err;
    const ToolRun r = calib("xsens_g.csv -o xsens_g.json", "xsens_g");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    json_t *root = report_params("xsens_g.json");
    json_t *p = params_of(root);
    const double rms = json_number_value(json_object_get(p, "gyro_turn_rms_rad")) * 180 / kPi;
    const double mx = json_number_value(json_object_get(p, "gyro_turn_max_rad")) * 180 / kPi;
    const double loo = json_number_value(json_object_get(p, "gyro_loo_rms_rad")) * 180 / kPi;
    const size_t n = json_array_size(json_object_get(p, "gyro_turns"));
    std::printf("xsens gyro: %zu turns, gravity direction RMS %.4f deg (max %.4f), held out %.4f deg; "
                "imu_tk 0.52 deg\n", n, rms, mx, loo);
    EXPECT_EQ(n, 37u);
    EXPECT_LT(rms, 0.52);
    EXPECT_LT(mx, 1.0);
    json_decref(root);
    // the triad is in the accelerometers' frame and the axes are unit vectors
    const sins_cal_t c = load("xsens_g.json");
    for (int i = 0; i < 3; i++) EXPECT_NEAR(row(c.gyro.K, i).norm(), 1.0, 1e-12);
}

namespace {

// imu_tk's still intervals (Tedaldi, Pretto, Menegatti, ICRA 2014; the
// algorithm in docs/calibration.md "imu_tk's still intervals"), written
// here from that description for the comparison of issue 12's target:
// a 101-sample window centred on each sample, the norm of its three
// per-axis sample variances (n - 1) against a multiple of the same norm
// over the initial rest (samples 0 .. n_init, both included); the
// multiple the one (2 .. 10) whose accel fit |a| = g over the first 100
// samples of every interval of more than 100 samples leaves the least
// cost, among those with at least 12 such intervals.
std::vector<Eigen::Vector3d> read_tmat(const std::string &path)
{
    std::ifstream f(path);
    std::vector<Eigen::Vector3d> v;
    double t = 0, x = 0, y = 0, z = 0;
    while (f >> t >> x >> y >> z) v.emplace_back(x, y, z);
    return v;
}

Eigen::Vector3d sample_variance(const std::vector<Eigen::Vector3d> &x, size_t a, size_t b)
{
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (size_t i = a; i <= b; i++) m += x[i];
    m /= double(b - a + 1);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (size_t i = a; i <= b; i++) v += (x[i] - m).cwiseAbs2();
    return v / double(b - a);
}

using Interval = std::pair<size_t, size_t>;  // [first, last], both in the interval

// The detector over the window statistic sv (sv[i]: window centred on i,
// for h <= i < n - h): an interval starts at the first centre below th and
// ends at the next centre at or above it (that centre included); an
// interval still open at the end closes at n - h - 1.
std::vector<Interval> imutk_detect(const std::vector<double> &sv, size_t h, double th)
{
    std::vector<Interval> out;
    bool open = false;
    size_t s0 = 0;
    for (size_t i = h; i + h < sv.size(); i++) {
        if (!open && sv[i] < th) {
            s0 = i;
            open = true;
        } else if (open && sv[i] >= th) {
            out.push_back({s0, i});
            open = false;
        }
    }
    if (open) out.push_back({s0, sv.size() - h - 1});
    return out;
}

// min over (M upper triangular, b) of 1/2 sum (g - |M (x - b)|)^2 (any
// 9-parameter triad model reaches the same minimum: |Q R y| = |R y|), by
// Levenberg-Marquardt from b = b0, M = g / lsb I.
double accel_fit_cost(const std::vector<Eigen::Vector3d> &x, double g, double lsb, double b0)
{
    using V9 = Eigen::Matrix<double, 9, 1>;
    V9 p;
    p << g / lsb, 0, 0, g / lsb, 0, g / lsb, b0, b0, b0;
    auto mat_of = [](const V9 &q) {
        Eigen::Matrix3d M;
        M << q[0], q[1], q[2], 0, q[3], q[4], 0, 0, q[5];
        return M;
    };
    auto cost_of = [&](const V9 &q) {
        const Eigen::Matrix3d M = mat_of(q);
        double c = 0;
        for (const Eigen::Vector3d &s : x) c += std::pow(g - (M * (s - q.tail<3>())).norm(), 2);
        return 0.5 * c;
    };
    double cost = cost_of(p), lambda = 1e-3;
    for (int it = 0; it < 100; it++) {
        const Eigen::Matrix3d M = mat_of(p);
        Eigen::Matrix<double, 9, 9> H = Eigen::Matrix<double, 9, 9>::Zero();
        V9 gr = V9::Zero();
        for (const Eigen::Vector3d &s : x) {
            const Eigen::Vector3d y = s - p.tail<3>(), a = M * y, u = a.normalized();
            V9 J;
            J << -u[0] * y[0], -u[0] * y[1], -u[0] * y[2], -u[1] * y[1], -u[1] * y[2], -u[2] * y[2],
                (u.transpose() * M).transpose();
            H += J * J.transpose();
            gr += J * (g - a.norm());
        }
        bool better = false;
        for (int k = 0; k < 30 && !better; k++) {
            Eigen::Matrix<double, 9, 9> Hl = H;
            Hl.diagonal() *= 1.0 + lambda;
            const V9 pn = p + Hl.ldlt().solve(-gr);
            const double cn = cost_of(pn);
            if (cn < cost) {
                better = true;
                const bool flat = cost - cn < 1e-12 * cost;
                p = pn;
                cost = cn;
                lambda = std::max(lambda / 10, 1e-12);
                if (flat) it = 100;
            } else {
                lambda *= 10;
            }
        }
        if (!better) break;
    }
    return cost;
}

struct ImuTkStills {
    int mult = -1;                  // the chosen threshold multiplier
    size_t found = 0;               // intervals the detector found at it
    std::vector<Interval> kept;     // those of more than interval_n samples
    std::vector<double> cost;       // per multiplier 2 .. 10 (-1: too few intervals)
};

// imu_tk's parameters (its app test_imu_calib): window 101, interval_n 100,
// at least 12 intervals; per recording the initial rest n_init (samples),
// g and the accel start bias b0 and unit (lsb: counts per m/s^2 ... as the
// start scale g / lsb). Xsens (imu_tk's own data): 5000 samples, g 9.81744,
// b0 32768 raw counts, unit scale; T265 (cggos/imu_tk's fork): 50 s of rest
// by time, g 9.8016, b0 0, data in m/s^2.
ImuTkStills imutk_stills(const std::vector<Eigen::Vector3d> &acc, size_t n_init = 5000, double g = 9.81744,
                         double lsb = 1.0, double b0 = 32768.0)
{
    const size_t h = 50, interval_n = 100, min_intervals = 12;
    std::vector<double> sv(acc.size(), 0.0);
    for (size_t i = h; i + h < acc.size(); i++) sv[i] = sample_variance(acc, i - h, i + h).norm();
    const double base = sample_variance(acc, 0, n_init).norm();
    ImuTkStills best;
    double best_cost = HUGE_VAL;
    for (int m = 2; m <= 10; m++) {
        const std::vector<Interval> all = imutk_detect(sv, h, m * base);
        std::vector<Interval> kept;
        std::vector<Eigen::Vector3d> x;
        for (const Interval &iv : all)
            if (iv.second - iv.first >= interval_n) {
                kept.push_back(iv);
                for (size_t j = iv.first; j < iv.first + interval_n; j++) x.push_back(acc[j]);
            }
        if (kept.size() < min_intervals) {
            best.cost.push_back(-1);
            continue;
        }
        const double c = accel_fit_cost(x, g, lsb, b0);
        best.cost.push_back(c);
        if (c < best_cost) {
            best_cost = c;
            best.mult = m;
            best.found = all.size();
            best.kept = kept;
        }
    }
    return best;
}

}  // namespace

TEST(CalibTool, RealXsensGyroPredictsGravityBetterThanImuTkOnImuTksStillIntervals)
{
    // Issue 12's target on imu_tk's own still intervals: the same import,
    // the same sins-calib fit; the turns between imu_tk's intervals
    // evaluated with --eval-stills (integrated over [end of one interval,
    // start of the next], gravity from the calibrated accel means over
    // the whole intervals, as imu_tk takes them).
    ASSERT_TRUE(real_file("xsens_acc.mat")) << SINS_REAL_DATA;
    ASSERT_TRUE(real_file("xsens_gyro.mat")) << SINS_REAL_DATA;
    const std::string R = SINS_REAL_DATA;
    const std::vector<Eigen::Vector3d> acc = read_tmat(R + "/xsens_acc.mat");
    ASSERT_EQ(acc.size(), 51175u);
    const ImuTkStills st = imutk_stills(acc);
    std::printf("imu_tk stills: multiplier %d, %zu intervals found, %zu kept; costs", st.mult, st.found,
                st.kept.size());
    for (double c : st.cost) std::printf(" %.6f", c);
    std::printf("\n");
    // On this data imu_tk's search settles on 6 x the initial variance norm,
    // where its detector finds 38 intervals, all longer than 100 samples.
    EXPECT_EQ(st.mult, 6);
    EXPECT_EQ(st.found, 38u);
    ASSERT_EQ(st.kept.size(), 38u);
    {
        std::ofstream f("xsens_imutk_stills.txt");
        f << "# imu_tk's still intervals of xsens_acc.mat (multiplier " << st.mult << "): first last\n";
        for (const Interval &iv : st.kept) f << iv.first << ' ' << iv.second << '\n';
    }
    const ToolRun im = import_xsens("xsens_t");
    ASSERT_EQ(im.rc, 0) << im.err;
    const ToolRun r = calib("xsens_t.csv --eval-stills xsens_imutk_stills.txt -o xsens_t.json", "xsens_t");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    json_t *root = report_params("xsens_t.json");
    json_t *ev = json_object_get(params_of(root), "gyro_eval_stills");
    ASSERT_NE(ev, nullptr) << r.out;
    const size_t n = size_t(json_integer_value(json_object_get(ev, "turns")));
    const double rms = json_number_value(json_object_get(ev, "rms_rad")) * 180 / kPi;
    const double mx = json_number_value(json_object_get(ev, "max_rad")) * 180 / kPi;
    std::printf("xsens gyro on imu_tk's still intervals: %zu turns, gravity direction RMS %.4f deg "
                "(max %.4f); imu_tk 0.52 deg\n", n, rms, mx);
    EXPECT_EQ(n, 37u);
    EXPECT_EQ(json_array_size(json_object_get(ev, "err_rad")), n);
    EXPECT_LT(rms, 0.52);
    EXPECT_LT(mx, 1.0);
    json_decref(root);
    // An interval that overlaps the one before it is refused, naming its line.
    {
        std::ofstream f("xsens_bad_stills.txt");
        f << "# overlapping\n100 600\n500 900\n";
    }
    const ToolRun bad = calib("xsens_t.csv --eval-stills xsens_bad_stills.txt -o xsens_bad.json", "xsens_bad");
    EXPECT_EQ(bad.rc, 2) << bad.out;
    EXPECT_NE(bad.err.find("xsens_bad_stills.txt:3:"), std::string::npos) << bad.err;
}

namespace {

// The times (s) of a four-column .mat file.
std::vector<double> read_tmat_times(const std::string &path)
{
    std::ifstream f(path);
    std::vector<double> v;
    double t = 0, x = 0, y = 0, z = 0;
    while (f >> t >> x >> y >> z) v.push_back(t);
    return v;
}

// Another still detector, not imu_tk's and not sins-calib's: from the gyros
// alone. r_i = |w_i - b|, b the mean rate over the initial rest (samples
// 0 .. n_init), L the mean of r over the rest; a sample is still when the
// mean of r over the 0.5 s centred on it is below 5 L; runs of at least 1 s.
std::vector<Interval> gyro_stills(const std::vector<Eigen::Vector3d> &w, size_t n_init, double rate_hz)
{
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (size_t i = 0; i <= n_init; i++) b += w[i];
    b /= double(n_init + 1);
    std::vector<double> r(w.size());
    double L = 0;
    for (size_t i = 0; i < w.size(); i++) r[i] = (w[i] - b).norm();
    for (size_t i = 0; i <= n_init; i++) L += r[i];
    L /= double(n_init + 1);
    const size_t h = size_t(std::lround(0.25 * rate_hz)), min_n = size_t(std::lround(rate_hz));
    std::vector<double> c(w.size() + 1, 0.0);
    for (size_t i = 0; i < w.size(); i++) c[i + 1] = c[i] + r[i];
    std::vector<Interval> out;
    size_t s0 = 0;
    bool open = false;
    for (size_t i = h; i + h < w.size(); i++) {
        const bool still = (c[i + h + 1] - c[i - h]) / double(2 * h + 1) < 5.0 * L;
        if (still && !open) {
            s0 = i;
            open = true;
        } else if (!still && open) {
            if (i - s0 >= min_n) out.push_back({s0, i - 1});
            open = false;
        }
    }
    if (open && w.size() - h - 1 - s0 >= min_n) out.push_back({s0, w.size() - h - 1});
    return out;
}

void write_stills(const std::string &path, const std::vector<Interval> &iv, const std::string &what)
{
    std::ofstream f(path);
    f << "# " << what << ": first last\n";
    for (const Interval &v : iv) f << v.first << ' ' << v.second << '\n';
}

// The raw accel counts of a recording v1 (columns ax, ay, az after t_us).
std::vector<Eigen::Vector3d> read_csv_accel(const std::string &path)
{
    std::ifstream f(path);
    std::string line;
    std::vector<Eigen::Vector3d> v;
    while (std::getline(f, line)) {
        if (line.empty() || line[0] == '#' || line[0] == 't') continue;
        double t = 0, x = 0, y = 0, z = 0;
        char c1 = 0, c2 = 0, c3 = 0;
        std::istringstream is(line);
        is >> t >> c1 >> x >> c2 >> y >> c3 >> z;
        v.emplace_back(x, y, z);
    }
    return v;
}

struct RealFigures {
    double g_imutk_rms = 0, g_imutk_max = 0, g_other_rms = 0, g_other_max = 0;
    double loo_max_mg = 0, loo_rms_mg = 0, insample_mg = 0, insample_imutk_mg = 0;
    size_t turns_imutk = 0, turns_other = 0;
};

// sins-calib on TAG.csv with --eval-stills on both interval files; the
// figures of issue 23's table.
RealFigures real_figures(const std::string &tag, const std::vector<Interval> &imutk)
{
    RealFigures f;
    const ToolRun a = calib(tag + ".csv --method lsq --eval-stills " + tag + "_imutk.txt -o " + tag + "_a.json", tag + "_a");
    EXPECT_EQ(a.rc, 0) << a.out << a.err;
    const ToolRun b = calib(tag + ".csv --method lsq --eval-stills " + tag + "_other.txt -o " + tag + "_b.json", tag + "_b");
    EXPECT_EQ(b.rc, 0) << b.out << b.err;
    json_t *ra = report_params(tag + "_a.json");
    json_t *rb = report_params(tag + "_b.json");
    if (ra == nullptr || rb == nullptr) return f;
    json_t *pa = params_of(ra), *pb = params_of(rb);
    json_t *ea = json_object_get(pa, "gyro_eval_stills"), *eb = json_object_get(pb, "gyro_eval_stills");
    f.g_imutk_rms = json_number_value(json_object_get(ea, "rms_rad")) * 180 / kPi;
    f.g_imutk_max = json_number_value(json_object_get(ea, "max_rad")) * 180 / kPi;
    f.turns_imutk = size_t(json_integer_value(json_object_get(ea, "turns")));
    f.g_other_rms = json_number_value(json_object_get(eb, "rms_rad")) * 180 / kPi;
    f.g_other_max = json_number_value(json_object_get(eb, "max_rad")) * 180 / kPi;
    f.turns_other = size_t(json_integer_value(json_object_get(eb, "turns")));
    const double g = json_number_value(json_object_get(ra, "g_mps2"));
    f.loo_max_mg = json_number_value(json_object_get(pa, "loo_accel_max_mps2")) / g * 1e3;
    f.loo_rms_mg = json_number_value(json_object_get(pa, "loo_accel_rms_mps2")) / g * 1e3;
    f.insample_mg = json_number_value(json_object_get(json_object_get(ra, "report"), "rms_after_mps2")) / g * 1e3;
    json_decref(ra);
    json_decref(rb);
    // in-sample |a| - g over imu_tk's intervals (their accel means)
    const sins_cal_t c = load(tag + "_a.json");
    const std::vector<Eigen::Vector3d> m = read_csv_accel(tag + ".csv");
    Eigen::Matrix3d K;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) K(i, j) = c.accel.K[i][j];
    double ss = 0;
    for (const Interval &iv : imutk) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (size_t i = iv.first; i <= iv.second; i++) mean += m[i];
        mean /= double(iv.second - iv.first + 1);
        Eigen::Vector3d y;
        for (int j = 0; j < 3; j++) y[j] = (mean[j] - c.accel.bias[j]) / c.accel.scale[j];
        ss += std::pow((K.inverse() * y).norm() - c.g_mps2, 2);
    }
    f.insample_imutk_mg = std::sqrt(ss / double(imutk.size())) / c.g_mps2 * 1e3;
    std::printf("%s: gravity direction across the turns on imu_tk's intervals %.4f / %.4f deg (RMS / max, %zu "
                "turns); on the gyro detector's %.4f / %.4f deg (%zu turns); accel held out RMS %.4f max %.4f mg; "
                "in-sample %.4f mg (own poses), %.4f mg (imu_tk's intervals)\n",
                tag.c_str(), f.g_imutk_rms, f.g_imutk_max, f.turns_imutk, f.g_other_rms, f.g_other_max, f.turns_other,
                f.loo_rms_mg, f.loo_max_mg, f.insample_mg, f.insample_imutk_mg);
    return f;
}

// Issue 23's figures on the Xsens data: imu_tk's own intervals (its
// detector and multiplier choice rebuilt: 6, 38 intervals) and the gyro
// detector's, written for --eval-stills as TAG_imutk.txt, TAG_other.txt.
RealFigures xsens_figures(const std::string &tag)
{
    RealFigures f;
    const std::string R = SINS_REAL_DATA;
    EXPECT_TRUE(real_file("xsens_acc.mat")) << SINS_REAL_DATA;
    EXPECT_TRUE(real_file("xsens_gyro.mat")) << SINS_REAL_DATA;
    if (!real_file("xsens_acc.mat") || !real_file("xsens_gyro.mat")) return f;
    const std::vector<Eigen::Vector3d> acc = read_tmat(R + "/xsens_acc.mat");
    const std::vector<Eigen::Vector3d> gyr = read_tmat(R + "/xsens_gyro.mat");
    const ImuTkStills st = imutk_stills(acc);
    EXPECT_EQ(st.mult, 6);
    EXPECT_EQ(st.kept.size(), 38u);
    write_stills(tag + "_imutk.txt", st.kept, "imu_tk's still intervals of xsens_acc.mat");
    const std::vector<Interval> other = gyro_stills(gyr, 5000, 100.0);
    std::printf("xsens: gyro detector %zu intervals\n", other.size());
    EXPECT_GE(other.size(), 30u);
    write_stills(tag + "_other.txt", other, "the gyro detector's still intervals of xsens_gyro.mat");
    EXPECT_EQ(import_xsens(tag).rc, 0);
    f = real_figures(tag, st.kept);
    EXPECT_EQ(f.turns_imutk, 37u);
    return f;
}

// The same on the T265 data (cggos/imu_tk's): imu_tk's detector picks
// multiplier 2, 41 intervals (its log, scripts/data/t265.log of that
// repository: 41, 42, 44, 45, 45, 45, 47, 47, 47 intervals for 2 .. 10 and
// the final cost 0.548731 at 2: an independent check of the rebuilt
// detector and fit).
RealFigures t265_figures(const std::string &tag)
{
    RealFigures f;
    const std::string R = SINS_REAL_DATA;
    EXPECT_TRUE(real_file("t265_acc.mat")) << SINS_REAL_DATA;
    EXPECT_TRUE(real_file("t265_gyr.mat")) << SINS_REAL_DATA;
    if (!real_file("t265_acc.mat") || !real_file("t265_gyr.mat")) return f;
    const std::vector<Eigen::Vector3d> acc = read_tmat(R + "/t265_acc.mat");
    const std::vector<Eigen::Vector3d> gyr = read_tmat(R + "/t265_gyr.mat");
    const std::vector<double> t = read_tmat_times(R + "/t265_acc.mat");
    EXPECT_EQ(acc.size(), 64797u);
    size_t n_init = 0;  // imu_tk: the samples within 50 s of the first
    while (n_init + 1 < t.size() && t[n_init + 1] - t[0] <= 50.0) n_init++;
    const ImuTkStills st = imutk_stills(acc, n_init, 9.8016, 9.8016, 0.0);
    std::printf("imu_tk stills (t265): n_init %zu, multiplier %d, %zu found, %zu kept; costs", n_init, st.mult,
                st.found, st.kept.size());
    for (double c : st.cost) std::printf(" %.6f", c);
    std::printf("\n");
    EXPECT_EQ(st.mult, 2);
    EXPECT_EQ(st.kept.size(), 41u);
    EXPECT_FALSE(st.cost.empty());
    if (!st.cost.empty()) {
        EXPECT_NEAR(st.cost[0], 0.548731, 0.548731 * 1e-3);
    }
    write_stills(tag + "_imutk.txt", st.kept, "imu_tk's still intervals of t265_acc.mat");
    const std::vector<Interval> other = gyro_stills(gyr, n_init, 200.0);
    std::printf("t265: gyro detector %zu intervals\n", other.size());
    EXPECT_GE(other.size(), 30u);
    write_stills(tag + "_other.txt", other, "the gyro detector's still intervals of t265_gyr.mat");
    const ToolRun im = run(SINS_IMPORT_BIN,
                           R + "/t265_acc.mat --units mps2 --lsb 8192 --gyro " + R +
                               "/t265_gyr.mat --gyro-units rads --gyro-lsb 65.5 --retime -o " + tag + ".csv",
                           tag + "_import");
    EXPECT_EQ(im.rc, 0) << im.err;
    if (im.rc != 0) return f;
    f = real_figures(tag, st.kept);
    EXPECT_EQ(f.turns_imutk, 40u);
    return f;
}

// A target missed this round (tests/CMakeLists.txt sins_expected_failure):
// asserted; the XFAIL line only when everything before it held.
void expect_target(bool held_before, const char *what, double fig, double lim, const char *unit)
{
    if (held_before)
        std::printf("%s: %s %.4f %s against %.4f %s\n", fig <= lim ? "XPASS" : "XFAIL", what, fig, unit, lim, unit);
    EXPECT_LE(fig, lim) << what;
}

}  // namespace

// Issue 23's targets on the Xsens data (all held since the gyro
// g-sensitivity fit: the gravity direction on imu_tk's intervals and on the
// gyro detector's were expected failures before, 0.4715 and 0.4812 deg).
TEST(CalibTool, RealXsensAgainstImuTkIssue23Targets)
{
    const RealFigures f = xsens_figures("x23");
    EXPECT_LE(f.loo_max_mg, 0.583);    // imu_tk's held-out maximum
    EXPECT_LE(f.insample_mg, 0.1015);  // today's 0.1012 (0.100 in the issue's scoring)
    // the gravity direction across the turns at 0.9 x imu_tk's 0.519 deg on
    // its intervals, and at 0.9 x its 0.468 deg on another detector's
    EXPECT_LE(f.g_imutk_rms, 0.9 * 0.519);
    EXPECT_LE(f.g_other_rms, 0.9 * 0.468);
}

// Issue 23's targets that hold, on the T265 data.
TEST(CalibTool, RealT265AgainstImuTkIssue23Targets)
{
    const RealFigures f = t265_figures("t23");
    EXPECT_LE(f.g_imutk_rms, 0.9 * 1.578);  // 1.42 deg
    EXPECT_LE(f.g_other_rms, 0.9 * 1.462);  // 1.316 deg
    EXPECT_LE(f.loo_max_mg, 1.785);         // imu_tk's held-out maximum
}

// Missed: the in-sample |a| - g on imu_tk's intervals no worse than
// today's 0.514 mg (the priors on the T265's weakly determined
// misalignments cost it; they bought the held-out maximum, 15.8 -> 1.58 mg).
// ctest calib.t265_insample_on_imutk_intervals.
TEST(CalibTool, DISABLED_RealT265InSampleOnImuTksIntervalsNoWorseThanToday)
{
    const RealFigures f = t265_figures("t23i");
    expect_target(!HasFailure(), "t265 accel in-sample |a| - g on imu_tk's intervals, RMS", f.insample_imutk_mg,
                  0.514, "mg");
}

namespace {

// Copies a recording with its header's g_mps2 replaced (a board that
// assumes standard gravity writes 9.80665 wherever it stands).
void set_header_g(const std::string &in, const std::string &out, double g)
{
    std::ifstream f(in);
    std::ofstream o(out);
    std::string line;
    while (std::getline(f, line)) {
        if (line.rfind("# g_mps2=", 0) == 0) {
            char b[64];
            std::snprintf(b, sizeof b, "# g_mps2=%.9g", g);
            line = b;
        }
        o << line << '\n';
    }
}

// Normal gravity by the 1980 international gravity formula (a series, not
// the closed form sins-calib uses): an independent expectation, within
// 1e-5 m/s^2 of WGS 84.
double gravity_1980(double lat_deg)
{
    const double s = std::sin(lat_deg * kPi / 180.0), s2 = std::sin(2.0 * lat_deg * kPi / 180.0);
    return 9.780327 * (1.0 + 0.0053024 * s * s - 0.0000058 * s2 * s2);
}

double worst_accel_scale(const sins_cal_t &c, const sins_cal_t &t, double *mean)
{
    double w = 0, m = 0;
    for (int i = 0; i < 3; i++) {
        const double e = c.accel.scale[i] / t.accel.scale[i] - 1.0;
        w = std::fmax(w, std::fabs(e));
        m += e / 3.0;
    }
    if (mean != nullptr) *mean = m;
    return w;
}

}  // namespace

TEST(CalibTool, LocalGravityFromLatitudeAndTheCostOfStandardG)
{
    // A board at 50 deg N, sea level, whose recording says standard g.
    const double g50 = gravity_1980(50.0);
    std::mt19937 rng(71);
    Scenario sc{"lat50s", 71, 6.0, random_poses(rng, 24)};
    sc.g = g50;
    const sins_cal_t t = simulate(sc);
    set_header_g("lat50s.csv", "lat50.csv", kG);

    // --lat 50: the local g, stated, and the scales right.
    ToolRun r = calib("lat50.csv --lat 50 -o lat50_lat.json", "lat50_lat");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("normal gravity (WGS 84) at 50.0000 deg, 0.0 m"), std::string::npos) << r.out;
    sins_cal_t c = load("lat50_lat.json");
    EXPECT_NEAR(c.g_mps2, g50, 1e-5);
    {
        json_t *root = report_params("lat50_lat.json");
        json_t *jg = json_object_get(json_object_get(root, "report"), "gravity");
        EXPECT_NEAR(json_number_value(json_object_get(jg, "g_mps2")), g50, 1e-5);
        EXPECT_NE(std::string(json_string_value(json_object_get(jg, "source"))).find("50.0000 deg"), std::string::npos);
        json_decref(root);
    }
    double mean = 0;
    EXPECT_LT(worst_accel_scale(c, t, &mean), 100e-6);
    const double k_lat = c.accel.scale[0];

    // --g with the same value: the same calibration.
    r = calib("lat50.csv --g " + std::to_string(c.g_mps2) + " -o lat50_g.json", "lat50_g");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("(--g)"), std::string::npos) << r.out;
    EXPECT_NEAR(load("lat50_g.json").accel.scale[0] / k_lat - 1.0, 0.0, 1e-6);

    // Standard g: every scale too large by g50 / g - 1 = 420 ppm, and the
    // eq. 9 fit residual cannot see it.
    r = calib("lat50.csv -o lat50_std.json", "lat50_std");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("the recording's g_mps2"), std::string::npos) << r.out;
    c = load("lat50_std.json");
    (void)worst_accel_scale(c, t, &mean);
    std::printf("standard g at 50 deg N: accel scales off by %.0f ppm (expected %.0f)\n", mean * 1e6,
                (g50 / kG - 1.0) * 1e6);
    EXPECT_NEAR(mean, g50 / kG - 1.0, 60e-6);
    EXPECT_GT(mean, 350e-6);
    {
        json_t *root = report_params("lat50_std.json");
        EXPECT_LT(json_number_value(json_object_get(json_object_get(root, "report"), "rms_after_mps2")),
                  0.02e-3 * kG);
        json_decref(root);
    }

    // Height: the free-air gradient, about -3.086e-6 m/s^2 per metre.
    r = calib("lat50.csv --lat 50 --height 1000 -o lat50_h.json", "lat50_h");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("at 50.0000 deg, 1000.0 m"), std::string::npos) << r.out;
    EXPECT_NEAR(load("lat50_h.json").g_mps2, g50 - 3.086e-3, 3e-5);

    // Bad options: exit 2, the reason on its own line.
    struct Bad {
        const char *args, *why;
    } bad[] = {{"--g 9.81 --lat 50", "--g and --lat: give one of them"},
               {"--height 100", "--height needs --lat"},
               {"--lat 91", "latitude within [-90, 90] deg"},
               {"--lat 50 --height 30000", "height within [-1000, 20000] m"},
               {"--g 9.5", "outside the one gravity range"},
               {"--lat north", "'north' is not a number"}};
    for (const Bad &b : bad) {
        r = calib(std::string("lat50.csv ") + b.args + " -o lat50_bad.json", "lat50_bad");
        EXPECT_EQ(r.rc, 2) << b.args;
        EXPECT_NE(r.err.find(b.why), std::string::npos) << b.args << ": " << r.err;
    }
}

TEST(CalibTool, SixPositionTakesTheLocalGravityToo)
{
    const double g50 = gravity_1980(50.0);
    Scenario sc{"six_lat50s", 72, 6.0, {}};
    sc.g = g50;
    for (const char *f : kFaces) sc.poses.push_back(face(f));
    const sins_cal_t t = simulate(sc);
    set_header_g("six_lat50s.csv", "six_lat50.csv", kG);
    ToolRun r = calib("six_lat50.csv --method six-position --lat 50 -o six_lat50.json", "six_lat50");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("normal gravity (WGS 84) at 50.0000 deg"), std::string::npos) << r.out;
    double mean = 0;
    EXPECT_LT(worst_accel_scale(load("six_lat50.json"), t, &mean), 100e-6);
    r = calib("six_lat50.csv --method six-position -o six_lat50_std.json", "six_lat50_std");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    (void)worst_accel_scale(load("six_lat50_std.json"), t, &mean);
    EXPECT_NEAR(mean, g50 / kG - 1.0, 60e-6);
}

TEST(CalibTool, PositionsFromTheTurnsWithin1MmOfTheTruthRelativeToAx)
{
    // The demo's board: A_x, A_y, A_z 2 cm out on their axes, A_0 at
    // (2, 2, 2) cm. Only differences are observable: relative to A_x.
    Scenario sc = gyro_board("pos_t", 67);
    sc.radius = 0.02;
    const sins_cal_t t = simulate(sc);
    const ToolRun r = calib("pos_t.csv -o pos_t.json", "pos_t");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("positions from"), std::string::npos) << r.out;
    const sins_cal_t c = load("pos_t.json");
    ASSERT_TRUE(c.accel.has_pos);
    const Eigen::Matrix3d R = lsq_frame(t.accel);
    double worst = 0;
    for (int i = 1; i < 4; i++) {
        const Eigen::Vector3d dt = R * (vec(t.accel.pos_m[i]) - vec(t.accel.pos_m[0]));
        const Eigen::Vector3d de = vec(c.accel.pos_m[i]) - vec(c.accel.pos_m[0]);
        worst = std::fmax(worst, (de - dt).norm());
        EXPECT_LT((de - dt).norm(), 1e-3) << "sensor " << i << ": " << de.transpose() << " vs " << dt.transpose();
        EXPECT_GT(dt.norm(), 0.019);  // the truth is not the trivial zero
    }
    std::printf("pos_t: worst position error relative to A_x %.3f mm\n", worst * 1e3);
    // --positions: absolute, shifted onto a board description (the
    // nominal 2 cm layout, in the housing frame).
    {
        std::ofstream f("pos_t.board.json");
        f << "{\"pos_m\": [[0.02, 0, 0], [0, 0.02, 0], [0, 0, 0.02], [0.02, 0.02, 0.02]]}\n";
    }
    const ToolRun ra = calib("pos_t.csv --positions pos_t.board.json -o pos_t_abs.json", "pos_t_abs");
    ASSERT_EQ(ra.rc, 0) << ra.out << ra.err;
    EXPECT_NE(ra.out.find("absolute: shifted onto the board description"), std::string::npos) << ra.out;
    const sins_cal_t ca = load("pos_t_abs.json");
    for (int i = 0; i < 4; i++)
        EXPECT_LT((vec(ca.accel.pos_m[i]) - R * vec(t.accel.pos_m[i])).norm(), 1e-3) << i;
    {
        std::ofstream f("pos_t.bad.json");
        f << "{\"pos_m\": [[0.02, 0, 0],\n [0, 0.02]]}\n";
    }
    const ToolRun rb = calib("pos_t.csv --positions pos_t.bad.json -o pos_t_bad.json", "pos_t_bad");
    EXPECT_EQ(rb.rc, 2);
    EXPECT_NE(rb.err.find("pos_t.bad.json"), std::string::npos) << rb.err;
    // the lever arms do not disturb the gyro triad
    const GyroErr e = gyro_errors(c, t, R);
    e.print("pos_t");
    e.expect_targets();
}
