// calib.hpp - what the files of sins-calib share (docs/calibration.md):
// the recording in memory, the still periods and poses found in it, the
// refusal, small JSON and calibration helpers, and the entry points of the
// methods that live in their own files (lsq: lsq.cpp with lsq_accel.cpp,
// lsq_gyro.cpp, lsq_pos.cpp; local gravity: gravity.cpp).
#pragma once

#include <Eigen/Dense>
#include <jansson.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

extern "C" {
#include "rec.h"
#include "sins/admit.h"
#include "sins/cal.h"
}

namespace sins_calib {

constexpr double kPi = SINS_PI;

// A refusal: the data cannot determine the calibration (exit 2, the reason
// on stderr and "REFUSED:" on stdout).
struct Refusal {
    std::string why;
};

[[noreturn]] void refuse(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

// The whole recording, one vector per present column.
struct Data {
    rec_header_t hdr{};
    std::vector<uint64_t> t_us;
    std::vector<int32_t> v[REC_NSENS];
    size_t n = 0;
    bool has(int s) const { return hdr.present[s]; }
    bool gyro() const { return has(REC_GX) && has(REC_GY) && has(REC_GZ); }
};

// A still pose: one or more still runs with the same gravity direction.
struct Pose {
    size_t i0 = 0, i1 = 0;  // first sample of the first run, one past the last of the last
    std::vector<std::pair<size_t, size_t>> runs;  // [first, one past last) of each still run
    double t0_s = 0, t1_s = 0;
    uint32_t n = 0;
    double mean[REC_NSENS] = {0};
    double var[REC_NSENS] = {0};
    int face = -1;          // 0..5: +x -x +y -y +z -z (nominal direction)
    double face_cos = 0.0;  // cosine to that face
    double err_before = 0, err_after = 0;
};

struct Segmentation {
    size_t win = 0;
    double th_a = 0, th_n = 0, th_g = 0;
    std::vector<Pose> poses;
    std::vector<uint8_t> still_win;  // per window
};

extern const char *const kFace[6];
constexpr double kMinStillS = 1.0;  // shortest still period kept (after trimming)

// Reads a recording v1 whole; -1 with err = "FILE:LINE: reason".
int read_all(const char *path, Data &d, std::string &err);

// Still windows, still periods and poses (docs/calibration.md "Finding the poses").
Segmentation segment(const Data &d);

double quantile(std::vector<double> v, double q);

json_t *jarr(const double *v, int n);

// K0 = Kp K^-1.
void set_k0(cal_quad_t &q);

// |K^-1 D^-1 (m - b)| - g of a pose mean under a quad calibration.
double norm_err(const cal_quad_t &q, const Pose &p, double g);

// The corrected triad of raw counts m (x, y, z) under quad q.
Eigen::Vector3d correct(const cal_quad_t &q, const Eigen::Vector3d &m);

// ---- local gravity (gravity.cpp)
// WGS 84 normal gravity at geodetic latitude lat_deg and height h_m above
// the ellipsoid (NIMA TR8350.2, eqs. 4-1 and 4-3), m/s^2.
double normal_gravity(double lat_deg, double h_m);

// ---- lsq (lsq.cpp and the files it calls)
struct LsqOptions {
    const char *positions = nullptr;  // --positions FILE: absolute positions from a board description
    const char *eval_stills = nullptr;  // --eval-stills FILE: the gyro fit on given still intervals
    bool no_gsens = false;              // --no-gsens: no gyro g-sensitivity fitted (held at zero)
};

// The least-squares calibration of both quads from a hand-turned recording:
// accel triad and A_0 from the pose means, the gyro triad from the turns
// between still poses, G_0 against the calibrated triad, the positions of
// the accelerometers from the turns, leave-one-pose-out checks, noise.
// Fills cal (both triads, in the accelerometers' frame), params and
// warnings; refuses (Refusal) what the data cannot determine.
void lsq_run(const Data &d, Segmentation &sg, double g, const cal_board_t &board,
             const LsqOptions &opt, sins_cal_t &cal, json_t *params, json_t *warnings);

}  // namespace sins_calib
