/*
 * simulator.hpp - the sins-sim engine: per sample, the true motion (specific
 * force at the origin, rate), each sensor's reading in counts with its errors,
 * noise and faults (docs/scenario.md, the model of INTERFACES.md section 1).
 * Deterministic: mt19937_64 raw output and our own polar normal generator.
 * Host side only (double).
 */
#ifndef SINS_SIM_SIMULATOR_HPP
#define SINS_SIM_SIMULATOR_HPP

#include "scenario.hpp"

#include <random>

namespace sim {

/* Normal deviates from mt19937_64 raw output (Marsaglia's polar method):
 * the same sequence on every platform. */
class normal_gen {
  public:
    explicit normal_gen(uint64_t seed = 1u) : eng_(seed) {}
    double next();

  private:
    std::mt19937_64 eng_;
    bool have_ = false;
    double spare_ = 0.0;
};

/* One sample: the recording row and its truth. */
struct sample_t {
    uint64_t t_us = 0u;
    int32_t m[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}}; /* counts: accel, gyro; x, y, z, 0 */
    bool missing = false;                           /* row left out of the recording */
    Eigen::Vector3d f{0, 0, 0};                     /* true specific force at the origin, m/s^2 */
    Eigen::Vector3d w{0, 0, 0};                     /* true rate, rad/s */
    uint32_t active = 0u;                           /* bit k: faults[k] active (k < 32) */
};

class simulator {
  public:
    simulator(const scenario_t &sc, uint64_t seed);
    uint64_t count() const { return n_; }
    /* The next sample; call count() times. */
    void next(sample_t &out);

  private:
    void motion(uint64_t i, Eigen::Quaterniond &q, Eigen::Vector3d &w, Eigen::Vector3d &wd,
                Eigen::Vector3d &a_nav);
    const scenario_t &sc_;
    uint64_t n_ = 0u;
    uint64_t i_ = 0u;
    size_t seg_ = 0u;
    std::vector<uint64_t> seg_end_; /* first sample after each segment */
    std::vector<uint64_t> f0_, f1_;  /* fault windows in samples [f0, f1) */
    Eigen::Quaterniond q_start_;
    Eigen::Quaterniond q_flight_;
    double flight_tau_ = 0.0;
    normal_gen white_[2][4];
    normal_gen walk_[2][4];
    normal_gen burst_[2][4];
    double rw_[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
    int32_t prev_[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
    bool have_prev_ = false;
};

/* The true calibration of the scenario's board, as sins-cal/1 (host-sim/include/cal_json.h):
 * axes, scales, biases, positions, and the per-sample noise in counts
 * (sqrt(sigma^2 + 1/12): white noise and the rounding). */
bool scenario_true_cal(const scenario_t &sc, const std::string &path, std::string &err);

} // namespace sim

#endif
