/*
 * simulator.hpp - the sins-sim engine: per sample, the true motion (specific
 * force at the origin, rate), each sensor's reading in counts with its errors,
 * noise and faults (docs/scenario.md, the model of INTERFACES.md section 1).
 * Deterministic: our own xoshiro256** generator (seeded by splitmix64) and
 * our own polar normal generator, so no library's distribution is involved.
 * Host side only (double).
 */
#ifndef SINS_SIM_SIMULATOR_HPP
#define SINS_SIM_SIMULATOR_HPP

#include "scenario.hpp"
#include "vibration.hpp"

#include <vector>


namespace sim {

/* xoshiro256** (Blackman and Vigna), state from splitmix64 of the seed. */
class xoshiro256 {
  public:
    explicit xoshiro256(uint64_t seed);
    uint64_t next()
    {
        const uint64_t r = rotl(s_[1] * 5u, 7) * 9u;
        const uint64_t t = s_[1] << 17;
        s_[2] ^= s_[0];
        s_[3] ^= s_[1];
        s_[1] ^= s_[2];
        s_[0] ^= s_[3];
        s_[2] ^= t;
        s_[3] = rotl(s_[3], 45);
        return r;
    }

  private:
    static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    uint64_t s_[4];
};

/* Normal deviates (Marsaglia's polar method) on xoshiro256**: the same
 * sequence on every platform with IEEE double and the same libm log/sqrt. */
class normal_gen {
  public:
    explicit normal_gen(uint64_t seed = 1u) : eng_(seed) {}
    double next();

  private:
    xoshiro256 eng_;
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
    double temp_c[4] = {0, 0, 0, 0};                /* site temperatures (scenario temperature.on) */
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
    Eigen::Vector3d flight_w_{0, 0, 0}; /* flight rate at flight_tau_ */
    normal_gen white_[2][4];
    normal_gen walk_[2][4];
    normal_gen burst_[2][4];
    /* bias instability: a sum of first-order Gauss-Markov processes with
     * log-spaced correlation times (flicker_init, flicker_next) */
    struct flicker_t {
        std::vector<double> x, a, c; /* state, e^(-dt/T), sqrt(1 - a^2) sigma */
    };
    void flicker_init(int a, int b, uint64_t seed);
    double flicker_next(int a, int b);
    normal_gen flick_[2][4];
    flicker_t fl_[2][4];
    double rw_[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
    int32_t prev_[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
    bool have_prev_ = false;
    double temp_[4] = {0, 0, 0, 0}; /* the sites' temperatures, C (lagged) */
    /* vibration and sampling (docs/scenario.md "Vibration", "Sampling"):
     * the motion of the last samples (for a delayed or skewed reading,
     * linear between samples), the vibration engine, chip B's period */
    struct motion_t {
        Eigen::Vector3d f{0, 0, 0}, w{0, 0, 0}, wd{0, 0, 0};
    };
    static constexpr int kHist = kMaxDelaySamples + 4;
    motion_t hist_[kHist];
    bool world_ = false; /* vibration or sampling in the scenario */
    vib_engine vib_;
    double period_b_ = 0.0;
    motion_t motion_at(double back) const; /* back: samples before the current one, >= -1 with lead_ */
    /* chip B sampling after chip A (b_after_s > 0): the motion is computed
     * one sample ahead, so that chip B's instant lies between samples held */
    bool lead_ = false;
    Eigen::Quaterniond q_next_{1, 0, 0, 0};
};

/* The Allan variance of the bias instability process of a sensor with B = 1
 * count at cluster time tau (s), the sum over its Gauss-Markov terms of
 * q T^2 / tau^2 (2 tau / T - 3 + 4 e^(-tau/T) - e^(-2 tau/T)): what the
 * simulator normalises to 0.664^2 over the band (docs/scenario.md). */
double flicker_avar_unit(const sensor_t &s, double tau);

/* The true calibration of the scenario's board, as sins-cal/1 (cal_json.h):
 * axes, scales, biases, positions, and the per-sample noise in counts
 * (sqrt(sigma^2 + 1/12): white noise and the rounding), written to path
 * (a temporary, renamed on success). false with "FILE: reason" in err:
 * the scenario's (scen_path) when its axes are singular, path's on a write
 * error. */
bool scenario_true_cal(const scenario_t &sc, const std::string &scen_path, const std::string &path,
                       std::string &err);

} // namespace sim

#endif
