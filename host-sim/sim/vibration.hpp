/*
 * vibration.hpp - the board's vibration in sins-sim (docs/scenario.md
 * "Vibration"): engine harmonics evaluated in closed form, broadband as a
 * random-phase multisine (tones at jittered frequencies over the band, equal
 * amplitudes, advanced by phasor rotation on each chip's sample grid and
 * re-synchronised exactly every 1024 samples). Everything is a sum of
 * sinusoids, so any evaluation time (an anti-alias delay, chip B's skew) is
 * exact. Host side only (double).
 */
#ifndef SINS_SIM_VIBRATION_HPP
#define SINS_SIM_VIBRATION_HPP

#include "scenario.hpp"

#include <cstdint>
#include <vector>

namespace sim {

/* The vibration at one instant, body frame: a specific force added (m/s^2),
 * a rate added (rad/s), its derivative (rad/s^2), and the attitude
 * perturbation (rad, small angle: the zero-mean integral of the rate). */
struct vib_at_t {
    Eigen::Vector3d a{0, 0, 0}, w{0, 0, 0}, wd{0, 0, 0}, th{0, 0, 0};
};

class vib_engine {
  public:
    /* grid 0 is chip A (period 1 / rate_hz), grid 1 chip B (period_b);
     * delays[k]: the evaluation lags applied by eval's di. */
    void init(const scenario_t &sc, uint64_t seed, double period_b, const double delays[3]);
    /* Move grid g to its sample j (time t = j * period - offset, given). */
    void set_grid(int g, int64_t j, double t);
    /* The vibration at grid g's current time minus delays[di]. */
    void eval(int g, int di, vib_at_t &out) const;

  private:
    struct tone_t {
        double w = 0.0;   /* rad/s */
        double amp = 0.0; /* per tone */
        double ph = 0.0;  /* rad */
        double hz = 0.0;
    };
    const vibration_t *v_ = nullptr;
    std::vector<tone_t> tone_[6]; /* accel x, y, z; rate x, y, z */
    double period_[2] = {0.0, 0.0};
    double delay_[3] = {0.0, 0.0, 0.0};
    /* per grid and axis: the phasors e^(i (w t + ph)), their step e^(i w period) */
    std::vector<double> zr_[2][6], zi_[2][6], sr_[2][6], si_[2][6];
    /* per delay and axis: e^(-i w d) */
    std::vector<double> dr_[3][6], di_[3][6];
    int64_t j_[2] = {INT64_MIN / 2, INT64_MIN / 2}; /* none yet: the first set_grid syncs */
    int64_t jsync_[2] = {0, 0};
    double t_[2] = {0.0, 0.0};
    void sync(int g, double t);
};

} // namespace sim

#endif
