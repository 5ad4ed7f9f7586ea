// lsq.hpp (private to calib/) - the parts of the lsq method, each in its
// own file: the accel triad and A_0 from the pose means (lsq_accel.cpp),
// the gyro triad from the turns and G_0 against it (lsq_gyro.cpp), the
// accelerometer positions from the turns (lsq_pos.cpp). lsq.cpp runs them
// in that order (docs/calibration.md).
#pragma once

#include "calib.hpp"

namespace sins_calib {

// ---- priors (MAP, docs/calibration.md "Priors")
// Each parameter of the accel triad gets a Gaussian prior around the board's
// nominal geometry (unit axes along the body axes, nominal scales, zero
// biases) with a standard deviation from the datasheet tolerances. The
// board's parts (ICM-42688-P datasheet DS-000347, tables 1 and 2): gyro
// sensitivity tolerance +-0.5 %, cross-axis +-1.25 %, ZRO +-0.5 dps; accel
// sensitivity +-0.5 %, cross-axis +-1 %, zero-g +-20 mg (the PX4 and
// ArduPilot drivers use the same nominal sensitivities). The priors are
// wider than those (a recording of another part, and soldering stress,
// move them): axes 1 deg, scales 3 %, biases 40 mg. A prior the data
// contradict (the data-only estimate more than 4 of its standard deviations
// from it, e.g. a recording imported with a nominal scale 31 % off) is not
// used, and the report says so. A prior acts only on a parameter the data
// leave weak (its data share with the prior below kDataShareWeak): one the
// poses pin down is the data's alone (lsq_accel.cpp acting_priors).
constexpr double kPriorAxisRad = 1.0 * SINS_PI / 180.0;
constexpr double kPriorScaleRel = 0.03;
constexpr double kPriorAccelBiasG = 0.040;
constexpr double kPriorDropSigmas = 4.0;
constexpr double kDataShareWeak = 0.9;  // below: the prior acts, the report names what would pin it down

// ---- accel (lsq_accel.cpp)
struct AccelLsq {
    Eigen::Matrix<double, 9, 1> p;   // k_yx k_zx k_zy s_x s_y s_z b_x b_y b_z
    Eigen::Matrix<double, 9, 1> se;  // standard errors
    Eigen::Matrix<double, 9, 1> p0, sig_p;  // the priors offered (sig_p 0: none, the data contradict it)
    double sig_r = 0;                       // the pose residual's scale in the MAP fit, m/s^2
    double cond = 0, rms = 0;
    int iters = 0;
};

// Fits the accel triad (9 parameters) over the pose means and A_0 against
// it; writes cal.accel (K, Kp, K0, scale, bias) and params; prints the
// parameters. Refuses too few or too alike poses.
AccelLsq lsq_accel(const Data &d, const std::vector<Pose> &ps, double g, const cal_nominal_t &nom,
                   sins_cal_t &cal, json_t *params);

// Leave-one-pose-out of the accel fit: for each pose, the 9 parameters and
// A_0 refitted without it, then |a| - g and the A_0 parity residual of the
// held-out pose (m/s^2). Writes params.loo_accel, prints the RMS, and
// gives them as the calibration's resid (norm; parity 0 without A_0).
// False, and nothing written, with 9 poses (each refit would have 8 for 9
// parameters).
bool lsq_accel_loo(const Data &d, const std::vector<Pose> &ps, double g, const cal_nominal_t &nom,
                   const AccelLsq &fit, json_t *params, cal_resid_t *resid);

// ---- gyro (lsq_gyro.cpp)
// A still run as the gyro fit sees it: sample-exact edges, the gravity
// direction (unit, calibrated accel frame) and the gyro mean.
struct StillRun {
    size_t i0 = 0, i1 = 0;  // [i0, i1)
    int pose = -1;
    Eigen::Vector3d g_unit = Eigen::Vector3d::Zero();
    Eigen::Vector3d f_mean = Eigen::Vector3d::Zero();     // specific force, m/s^2 (calibrated accel frame)
    Eigen::Vector3d gyro_mean = Eigen::Vector3d::Zero();  // counts
    double n = 0;
};

// A transition between two consecutive still runs: the rotation is
// integrated over samples [a, b] (a the last still sample before, b the
// first after).
struct Turn {
    size_t a = 0, b = 0;
    int from = -1, to = -1;  // still runs
    double weight = 1.0;     // robust weight of the last fit
    double err_rad = 0;      // gravity direction error, in-sample
    double loo_rad = -1;     // held out (leave-one-pose-out), -1: not evaluated
};

struct GyroLsq {
    std::vector<StillRun> runs;
    std::vector<Turn> turns;
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // rows: unit axes, accel frame
    Eigen::Vector3d s = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
    // the g-sensitivity as written (H = D G, counts per m/s^2: the rate is
    // A (m - b - H f)); zero when none is written (not fitted, or not
    // significant)
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    bool fitted = false;
};

// The gyro triad from the turns (axes, scales, biases in the accelerometers'
// frame) and, jointly, the triad's g-sensitivity from the still poses and
// the turns; then G_0 (and its g-sensitivity) against the calibrated
// triad; writes cal.gyro (and cal.gsens when significant, docs/calibration.md
// "Gyro g-sensitivity") and params. Refuses turns about too few axes or too
// few turns. cal.accel must hold the calibrated accel quad.
GyroLsq lsq_gyro(const Data &d, const Segmentation &sg, const LsqOptions &opt, sins_cal_t &cal,
                 const cal_nominal_t &nom, json_t *params, json_t *warnings);

// --eval-stills FILE: the fitted triad on still intervals given from
// outside (another tool's, e.g. imu_tk's), evaluated, not fitted: across
// each pair of consecutive intervals the rotation integrated over [end of
// the first, start of the second] must carry the gravity direction of the
// first (calibrated accel mean over the interval) onto the second's.
// Writes params.gyro_eval_stills and prints the RMS and max; refuses a
// malformed FILE naming its line.
void lsq_gyro_eval_stills(const Data &d, const GyroLsq &gy, const sins_cal_t &cal, const char *path,
                          json_t *params);

// ---- positions (lsq_pos.cpp)
// The accelerometer positions from the accel parity residual during the
// turns (relative to A_x's, or absolute with a board description); writes
// cal.accel.pos_m and params. Needs A_0 and the calibrated gyro triad;
// without them, no positions (and says why).
void lsq_positions(const Data &d, const GyroLsq &gy, const LsqOptions &opt, sins_cal_t &cal,
                   json_t *params, json_t *warnings);

}  // namespace sins_calib
