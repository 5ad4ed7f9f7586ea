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
