/*
 * scenario.hpp - the sins-sim scenario (docs/scenario.md): a board of four
 * accelerometers and four gyros with their errors, a motion made of
 * segments, and faults. Host side only; parsed from JSON with jansson.
 */
#ifndef SINS_SIM_SCENARIO_HPP
#define SINS_SIM_SCENARIO_HPP

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sim {

enum class fault_kind { bias_step, drift, stuck, zero, noise_burst, scale_change, saturation, missing };
const char *fault_kind_name(fault_kind k);

enum class seg_kind { static_pose, rotate, sine, flight };

/* One sensor, in the units the simulator works in. */
struct sensor_t {
    Eigen::Vector3d u{0, 0, 0};   /* unit sensitive axis */
    double scale = 0.0;           /* counts per m/s^2 (accel) or per rad/s (gyro) */
    double bias = 0.0;            /* counts */
    Eigen::Vector3d pos{0, 0, 0}; /* m (accel only) */
    double sigma = 0.0;           /* white noise, counts per sample (1 sigma) */
    double rw = 0.0;              /* bias random walk, counts / sqrt(s) */
    /* Bias instability (flicker, docs/scenario.md "Slow noise"): B in counts
     * (the Allan floor is 0.664 B) over the band of correlation times
     * [bi_tau_s[0], bi_tau_s[1]]; the keys in physical units until resolved. */
    double bi = 0.0;
    double bi_tau_s[2] = {0.0, 10000.0}; /* 0: two samples */
    double bi_phys = 0.0;         /* bias_instability: ug (accel), deg/h (gyro) */
    double rw_phys = -1.0;        /* random_walk: ug/sqrt(s), deg/h/sqrt(h); < 0: not given */
    /* thermal truth (docs/scenario.md "temperature"): bias += sum_k
     * bias_tc[k] dT^(k+1) counts, scale *= 1 + sum_k scale_tc[k] dT^(k+1),
     * dT = the site's temperature - temperature.t_ref_c; zeros: none */
    double bias_tc[3] = {0.0, 0.0, 0.0};
    double scale_tc[3] = {0.0, 0.0, 0.0};
    /* gyro g-sensitivity (docs/scenario.md "gsens"): the gyro reads
     * scale (u . omega + gsens . f) + bias, f the specific force at the
     * origin, body frame; rad/s per m/s^2 (gsens_per_g: the key was in deg/s
     * per g, resolved once g is known) */
    Eigen::Vector3d gsens{0, 0, 0};
    bool gsens_per_g = false;
};

enum class temp_profile { constant, warmup, ramp, cycle };

/* The board's temperature (docs/scenario.md): a profile P(t) and a
 * first-order lag per sensor site (x, y, z, 0; the accelerometer and the gyro
 * of a site share it). Absent (on false): no temperature columns, no drift. */
struct temperature_t {
    bool on = false;
    temp_profile profile = temp_profile::constant;
    double start_c = 25.0;  /* P(0) */
    double end_c = 25.0;    /* warmup: the asymptote; ramp: the end; cycle: the other extreme */
    double tau_s = 0.0;     /* warmup: time constant */
    double ramp_s = 0.0;    /* ramp: its length (then end_c) */
    double period_s = 0.0;  /* cycle: triangle start -> end -> start */
    double t_ref_c = 25.0;  /* the thermal truth's reference */
    double lag_s[4] = {0.0, 0.0, 0.0, 0.0};
    double profile_at(double t) const;
};

/* Vibration of the board (docs/scenario.md "Vibration"): engine harmonics
 * (a fundamental rpm / 60 Hz, optionally ramped, and its orders) and
 * broadband (band-limited random, a random-phase multisine), translational
 * (a specific force added in the body frame) and angular (a body rate added,
 * small-angle). Absent (on false): nothing vibrates. */
struct vib_harmonic_t {
    double order = 1.0;              /* frequency = order * rpm / 60 */
    Eigen::Vector3d acc{0, 0, 0};    /* amplitude, m/s^2, body axes */
    Eigen::Vector3d rate{0, 0, 0};   /* amplitude, rad/s, body axes */
    double phase = 0.0;              /* rad */
};

struct vibration_t {
    bool on = false;
    double rpm = 0.0;       /* at t = 0 */
    double rpm_end = 0.0;   /* after the ramp (= rpm without one) */
    double ramp_s = 0.0;    /* linear ramp rpm -> rpm_end over [0, ramp_s]; 0: none */
    std::vector<vib_harmonic_t> harm;
    double band_hz[2] = {0.0, 0.0};     /* broadband: [lo, hi], lo > 0 */
    Eigen::Vector3d acc_rms{0, 0, 0};   /* broadband rms per body axis, m/s^2 */
    Eigen::Vector3d rate_rms{0, 0, 0};  /* rad/s */
    int tones = 0;                      /* tones per axis (0: no broadband) */
    double freq_at(double t) const;     /* the fundamental, Hz */
    double cycles_at(double t) const;   /* the integral of the fundamental over [0, t] (cycles) */
};

/* The sampling of the two chips (docs/scenario.md "Sampling"): each part
 * type's anti-alias filter as its group delay (the sensor reads the motion
 * delay_s earlier), and chip B (the diagonal sensors a0, g0) either sampled on
 * chip A's clock (default) or on its own: its latest sample at chip A's
 * sample time t is taken at j T_B - skew_s, T_B = (1 / rate_hz) / (1 + drift_ppm
 * 10^-6), j the largest with j T_B - skew_s <= t. */
constexpr int kMaxDelaySamples = 32; /* an anti-alias delay, in samples, at most */

struct sampling_t {
    double delay_s[2] = {0.0, 0.0}; /* accel, gyro */
    bool chip_b_sync = true;
    double skew_s = 0.0;   /* chip B's lag at t = 0, [0, 1 / rate_hz) */
    double drift_ppm = 0.0;
    double b_after_s = 0.0; /* chip_b_sync: chip B samples this long after chip A (chip_b_skew_us) */
    bool any() const { return delay_s[0] > 0.0 || delay_s[1] > 0.0 || !chip_b_sync || b_after_s != 0.0; }
};

struct segment_t {
    seg_kind kind = seg_kind::static_pose;
    double duration_s = 0.0;
    double move_s = 0.0;                 /* static: time to move into the pose */
    Eigen::Quaterniond q{1, 0, 0, 0};    /* static: target pose, body to navigation */
    Eigen::Vector3d rate{0, 0, 0};       /* rotate: rate, sine: amplitude (rad/s, body) */
    double freq_hz = 0.0;                /* sine */
    double amp = 1.0;                    /* flight: intensity factor */
};

struct fault_t {
    int triad = 0;       /* 0 accel, 1 gyro */
    int idx = 0;         /* 0..3: x, y, z, 0 */
    bool has_sensor = false; /* false: a missing-row fault given without a sensor */
    fault_kind kind = fault_kind::bias_step;
    double t0 = 0.0;     /* s, start */
    double t1 = 0.0;     /* s, end (exclusive); +inf: to the end */
    double value = 0.0;  /* bias_step counts, drift counts/s, noise_burst sigma counts,
                            scale_change factor, saturation sign (+1 / -1) */
};

struct scenario_t {
    std::string name;
    uint32_t rate_hz = 0;
    uint64_t seed = 1;
    double g = 9.80665;           /* m/s^2, within [CAL_G_MIN_MPS2, CAL_G_MAX_MPS2] (sins/cal.h) */
    double accel_lsb_per_g = 4096.0;
    double gyro_lsb_per_dps = 16.4;
    int32_t fs[2] = {32767, 32767};
    bool has_pos = false;
    sensor_t s[2][4];
    Eigen::Quaterniond q_init{1, 0, 0, 0};
    std::vector<segment_t> seg;
    std::vector<fault_t> faults;
    temperature_t temp;
    vibration_t vib;
    sampling_t samp;
    bool has_thermal() const; /* a sensor with a thermal coefficient */
    bool has_gsens() const;   /* a gyro with a g-sensitivity */
    double duration_s() const;
};

/* Parse a scenario from JSON text; name is used in messages. Returns true,
 * or false with "NAME:LINE: reason" in err (LINE: the offending key's line,
 * or the syntax error's line). Never throws on bad input. */
bool scenario_parse(const char *text, size_t len, const std::string &name, scenario_t &out,
                    std::string &err);

/* The same from a file (larger than SCENARIO_MAX_BYTES: refused). A
 * whole-file error (cannot open, empty, too large, read error) is
 * "FILE: reason" in err. */
constexpr size_t SCENARIO_MAX_BYTES = 16u << 20;
bool scenario_load(const std::string &path, scenario_t &out, std::string &err);

/* Orientation with the named body axis up ("+x" .. "-z"), body to navigation
 * (navigation z up). false if the name is not one of the six. */
bool face_up_quat(const std::string &face, Eigen::Quaterniond &q);

} // namespace sim

#endif
