/*
 * scenario.cpp - sins-sim scenario reader (docs/scenario.md).
 *
 * jansson parses the text (syntax errors carry its line); a small scanner
 * over the same text maps each key path ("segments[2].duration_s") to the
 * line of its key, so that semantic errors name the line of the key.
 */
#include "scenario.hpp"

#include <jansson.h>

extern "C" {
#include "sins/cal.h"
}

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>

namespace sim {

namespace {

constexpr double kPi = SINS_PI; // sins/cal.h: the one pi
constexpr double kDeg = kPi / 180.0;

/* Path -> line of its key (object member) or of its first character (array
 * element). The text is valid JSON here (jansson accepted it). */
class line_map {
  public:
    line_map(const char *s, size_t n)
    {
        struct frame {
            bool is_array;
            size_t index;
            std::string path;
        };
        std::vector<frame> st;
        std::string pending; /* path of the value that comes next */
        unsigned line = 1u;
        bool expect_key = false;
        for (size_t i = 0u; i < n; i++) {
            const char c = s[i];
            if (c == '\n') {
                line++;
                continue;
            }
            if (c == ' ' || c == '\t' || c == '\r' || c == ':') {
                continue;
            }
            if (!st.empty() && st.back().is_array && !expect_key && c != ']' && c != ',') {
                /* start of an array element */
                frame &f = st.back();
                pending = f.path + "[" + std::to_string(f.index) + "]";
                if (lines_.find(pending) == lines_.end()) {
                    lines_[pending] = line;
                }
            }
            if (c == '{' || c == '[') {
                st.push_back({c == '[', 0u, pending});
                expect_key = (c == '{');
                continue;
            }
            if (c == '}' || c == ']') {
                if (!st.empty()) {
                    st.pop_back();
                }
                expect_key = false;
                continue;
            }
            if (c == ',') {
                if (!st.empty()) {
                    st.back().index++;
                    expect_key = !st.back().is_array;
                }
                continue;
            }
            if (c == '"') {
                std::string str;
                size_t j = i + 1u;
                while (j < n && s[j] != '"') {
                    if (s[j] == '\\' && j + 1u < n) {
                        str += s[j + 1u];
                        j += 2u;
                    } else {
                        if (s[j] == '\n') {
                            line++;
                        }
                        str += s[j++];
                    }
                }
                i = j;
                if (expect_key && !st.empty()) {
                    const std::string &base = st.back().path;
                    pending = base.empty() ? str : base + "." + str;
                    if (lines_.find(pending) == lines_.end()) {
                        lines_[pending] = line;
                    }
                    expect_key = false;
                }
                continue;
            }
            /* numbers, true, false, null: skip the token */
            while (i + 1u < n && s[i + 1u] != ',' && s[i + 1u] != '}' && s[i + 1u] != ']' &&
                   s[i + 1u] != '\n' && s[i + 1u] != ' ' && s[i + 1u] != '\t' && s[i + 1u] != '\r') {
                i++;
            }
        }
    }
    /* Line of path, else of its nearest ancestor, else 1. */
    unsigned line_of(std::string path) const
    {
        for (;;) {
            auto it = lines_.find(path);
            if (it != lines_.end()) {
                return it->second;
            }
            const size_t cut = path.find_last_of(".[");
            if (cut == std::string::npos || cut == 0u) {
                return 1u;
            }
            path.resize(cut);
        }
    }

  private:
    std::map<std::string, unsigned> lines_;
};

struct bad_input {
    std::string path;
    std::string what;
};

struct ctx_t {
    const line_map *lines;
};

std::string join(const std::string &base, const char *key)
{
    return base.empty() ? std::string(key) : base + "." + key;
}

[[noreturn]] void fail(const std::string &path, const std::string &what)
{
    throw bad_input{path, what};
}

/* Reject keys not in allowed (keys starting with '_' and "note" are comments). */
void check_keys(json_t *obj, const std::string &path, std::initializer_list<const char *> allowed)
{
    const char *key;
    json_t *v;
    json_object_foreach(obj, key, v)
    {
        (void)v;
        if (key[0] == '_' || std::strcmp(key, "note") == 0) {
            continue;
        }
        bool ok = false;
        for (const char *a : allowed) {
            ok = ok || std::strcmp(a, key) == 0;
        }
        if (!ok) {
            fail(join(path, key), "unknown key");
        }
    }
}

json_t *want_object(json_t *v, const std::string &path)
{
    if (!json_is_object(v)) {
        fail(path, "must be an object");
    }
    return v;
}

double get_num(json_t *obj, const std::string &base, const char *key, double def, bool required,
               double lo, double hi, bool lo_open = false)
{
    const std::string path = join(base, key);
    json_t *v = json_object_get(obj, key);
    if (v == nullptr) {
        if (required) {
            fail(base.empty() ? std::string(key) : base, std::string("missing field '") + key + "'");
        }
        return def;
    }
    if (!json_is_number(v)) {
        fail(path, "must be a number");
    }
    const double d = json_number_value(v);
    if (!std::isfinite(d) || d < lo || d > hi || (lo_open && d == lo)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%.15g is out of range %s%.15g, %.15g]", d, lo_open ? "(" : "[",
                      lo, hi);
        fail(path, buf);
    }
    return d;
}

bool get_vec3(json_t *obj, const std::string &base, const char *key, Eigen::Vector3d &out,
              double lim)
{
    json_t *v = json_object_get(obj, key);
    if (v == nullptr) {
        return false;
    }
    const std::string path = join(base, key);
    if (!json_is_array(v) || json_array_size(v) != 3u) {
        fail(path, "must be an array of 3 numbers");
    }
    for (size_t i = 0u; i < 3u; i++) {
        json_t *e = json_array_get(v, i);
        if (!json_is_number(e)) {
            fail(path + "[" + std::to_string(i) + "]", "must be a number");
        }
        const double d = json_number_value(e);
        if (!std::isfinite(d) || std::fabs(d) > lim) {
            fail(path + "[" + std::to_string(i) + "]", "out of range (|value| <= " +
                                                           std::to_string(lim) + ")");
        }
        out[static_cast<Eigen::Index>(i)] = d;
    }
    return true;
}

std::string get_str(json_t *obj, const std::string &base, const char *key, bool required)
{
    json_t *v = json_object_get(obj, key);
    if (v == nullptr) {
        if (required) {
            fail(base.empty() ? std::string(key) : base, std::string("missing field '") + key + "'");
        }
        return std::string();
    }
    if (!json_is_string(v)) {
        fail(join(base, key), "must be a string");
    }
    return json_string_value(v);
}

Eigen::Quaterniond rpy_quat(const Eigen::Vector3d &rpy_deg)
{
    /* body to navigation: yaw about z, then pitch about y, then roll about x */
    return Eigen::AngleAxisd(rpy_deg[2] * kDeg, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(rpy_deg[1] * kDeg, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(rpy_deg[0] * kDeg, Eigen::Vector3d::UnitX());
}

/* A pose: "face_up" or "rpy_deg" in obj; false if neither is present. */
bool get_pose(json_t *obj, const std::string &base, Eigen::Quaterniond &q)
{
    const std::string face = get_str(obj, base, "face_up", false);
    Eigen::Vector3d rpy;
    const bool has_rpy = get_vec3(obj, base, "rpy_deg", rpy, 360.0);
    if (!face.empty() && has_rpy) {
        fail(join(base, "rpy_deg"), "give either face_up or rpy_deg, not both");
    }
    if (!face.empty()) {
        if (!face_up_quat(face, q)) {
            fail(join(base, "face_up"), "must be one of +x -x +y -y +z -z");
        }
        return true;
    }
    if (has_rpy) {
        q = rpy_quat(rpy);
        return true;
    }
    return false;
}

/* A thermal polynomial: an array of 1 to 3 numbers (the terms dT, dT^2,
 * dT^3), |term k| <= lim / 10^(2k); absent: left as it is. */
void get_poly(json_t *obj, const std::string &base, const char *key, double out[3], double lim)
{
    json_t *v = json_object_get(obj, key);
    if (v == nullptr) {
        return;
    }
    const std::string path = join(base, key);
    if (!json_is_array(v) || json_array_size(v) < 1u || json_array_size(v) > 3u) {
        fail(path, "must be an array of 1 to 3 numbers (the terms in dT, dT^2, dT^3)");
    }
    for (size_t i = 0u; i < 3u; i++) {
        out[i] = 0.0;
    }
    for (size_t i = 0u; i < json_array_size(v); i++) {
        json_t *e = json_array_get(v, i);
        const std::string ep = path + "[" + std::to_string(i) + "]";
        if (!json_is_number(e)) {
            fail(ep, "must be a number");
        }
        const double d = json_number_value(e);
        const double l = lim * std::pow(10.0, -2.0 * static_cast<double>(i));
        if (!std::isfinite(d) || std::fabs(d) > l) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "out of range (|value| <= %g)", l);
            fail(ep, buf);
        }
        out[i] = d;
    }
}

/* "temperature" (docs/scenario.md): the profile, its parameters, the lag
 * per site. */
void parse_temperature(json_t *root, scenario_t &sc)
{
    json_t *t = json_object_get(root, "temperature");
    if (t == nullptr) {
        return;
    }
    const std::string p = "temperature";
    want_object(t, p);
    check_keys(t, p, {"profile", "start_c", "end_c", "tau_s", "ramp_s", "period_s", "t_ref_c", "lag_s"});
    temperature_t &m = sc.temp;
    m.on = true;
    const std::string prof = get_str(t, p, "profile", true);
    if (prof == "constant") {
        m.profile = temp_profile::constant;
        check_keys(t, p, {"profile", "start_c", "t_ref_c", "lag_s"});
    } else if (prof == "warmup") {
        m.profile = temp_profile::warmup;
        check_keys(t, p, {"profile", "start_c", "end_c", "tau_s", "t_ref_c", "lag_s"});
    } else if (prof == "ramp") {
        m.profile = temp_profile::ramp;
        check_keys(t, p, {"profile", "start_c", "end_c", "ramp_s", "t_ref_c", "lag_s"});
    } else if (prof == "cycle") {
        m.profile = temp_profile::cycle;
        check_keys(t, p, {"profile", "start_c", "end_c", "period_s", "t_ref_c", "lag_s"});
    } else {
        fail(join(p, "profile"), "unknown profile '" + prof + "' (constant, warmup, ramp, cycle)");
    }
    /* the range a thermal model may hold over (sins/cal.h CAL_T_MIN_C..) */
    m.start_c = get_num(t, p, "start_c", 25.0, true, CAL_T_MIN_C, CAL_T_MAX_C);
    m.end_c = m.profile == temp_profile::constant
                  ? m.start_c
                  : get_num(t, p, "end_c", 25.0, true, CAL_T_MIN_C, CAL_T_MAX_C);
    if (m.profile == temp_profile::warmup) {
        m.tau_s = get_num(t, p, "tau_s", 0.0, true, 0.0, 1e6, true);
    } else if (m.profile == temp_profile::ramp) {
        m.ramp_s = get_num(t, p, "ramp_s", 0.0, true, 0.0, 1e6, true);
    } else if (m.profile == temp_profile::cycle) {
        m.period_s = get_num(t, p, "period_s", 0.0, true, 0.0, 1e6, true);
    }
    m.t_ref_c = get_num(t, p, "t_ref_c", 25.0, false, CAL_T_MIN_C, CAL_T_MAX_C);
    json_t *lag = json_object_get(t, "lag_s");
    if (lag != nullptr && json_is_array(lag)) {
        if (json_array_size(lag) != 4u) {
            fail(join(p, "lag_s"), "must be a number or an array of 4 (sites x, y, z, 0)");
        }
        for (size_t i = 0u; i < 4u; i++) {
            json_t *e = json_array_get(lag, i);
            const std::string ep = join(p, "lag_s") + "[" + std::to_string(i) + "]";
            if (!json_is_number(e) || !std::isfinite(json_number_value(e)) || json_number_value(e) < 0.0 ||
                json_number_value(e) > 1e6) {
                fail(ep, "must be a number in [0, 1e6]");
            }
            m.lag_s[i] = json_number_value(e);
        }
    } else {
        const double l = get_num(t, p, "lag_s", 0.0, false, 0.0, 1e6);
        for (double &x : m.lag_s) {
            x = l;
        }
    }
}

/* "vibration" (docs/scenario.md "Vibration"): the engine's rpm (optionally
 * ramped), its harmonics, the broadband. */
void parse_vibration(json_t *root, scenario_t &sc)
{
    json_t *v = json_object_get(root, "vibration");
    if (v == nullptr) {
        return;
    }
    const std::string p = "vibration";
    want_object(v, p);
    check_keys(v, p, {"rpm", "rpm_end", "rpm_ramp_s", "harmonics", "broadband"});
    vibration_t &m = sc.vib;
    m.on = true;
    m.rpm = get_num(v, p, "rpm", 0.0, false, 0.0, 1e7, true);
    m.rpm_end = m.rpm;
    if (json_object_get(v, "rpm_end") != nullptr || json_object_get(v, "rpm_ramp_s") != nullptr) {
        m.rpm_end = get_num(v, p, "rpm_end", 0.0, true, 0.0, 1e7, true);
        m.ramp_s = get_num(v, p, "rpm_ramp_s", 0.0, true, 0.0, 1e6, true);
        if (json_object_get(v, "rpm") == nullptr) {
            fail(join(p, "rpm_end"), "a ramp needs the starting rpm");
        }
    }
    json_t *h = json_object_get(v, "harmonics");
    if (h != nullptr) {
        if (!json_is_array(h)) {
            fail(join(p, "harmonics"), "must be an array of objects");
        }
        if (json_array_size(h) > 0u && json_object_get(v, "rpm") == nullptr) {
            fail(p, "missing field 'rpm' (the harmonics' fundamental)");
        }
        if (json_array_size(h) > 64u) {
            fail(join(p, "harmonics"), "at most 64 harmonics");
        }
        for (size_t k = 0u; k < json_array_size(h); k++) {
            const std::string hp = join(p, "harmonics") + "[" + std::to_string(k) + "]";
            json_t *o = want_object(json_array_get(h, k), hp);
            check_keys(o, hp, {"order", "accel_g", "rate_dps", "phase_deg"});
            vib_harmonic_t x;
            x.order = get_num(o, hp, "order", 1.0, false, 0.0, 1000.0, true);
            if (x.order * std::fmax(m.rpm, m.rpm_end) / 60.0 > 1e5) {
                fail(join(hp, "order"), "the harmonic is above 100 kHz");
            }
            get_vec3(o, hp, "accel_g", x.acc, 1e3);
            x.acc *= sc.g;
            get_vec3(o, hp, "rate_dps", x.rate, 1e5);
            x.rate *= kDeg;
            x.phase = get_num(o, hp, "phase_deg", 0.0, false, -360.0, 360.0) * kDeg;
            m.harm.push_back(x);
        }
    }
    json_t *b = json_object_get(v, "broadband");
    if (b != nullptr) {
        const std::string bp = join(p, "broadband");
        want_object(b, bp);
        check_keys(b, bp, {"band_hz", "accel_g_rms", "rate_dps_rms", "tones"});
        json_t *band = json_object_get(b, "band_hz");
        if (band == nullptr) {
            fail(bp, "missing field 'band_hz'");
        }
        if (!json_is_array(band) || json_array_size(band) != 2u) {
            fail(join(bp, "band_hz"), "must be an array of 2 numbers [lo, hi], Hz");
        }
        for (size_t i = 0u; i < 2u; i++) {
            json_t *e = json_array_get(band, i);
            const double d = json_is_number(e) ? json_number_value(e) : -1.0;
            if (!std::isfinite(d) || d <= 0.0 || d > 1e5) {
                fail(join(bp, "band_hz") + "[" + std::to_string(i) + "]", "must be a number in (0, 1e5] Hz");
            }
            m.band_hz[i] = d;
        }
        if (!(m.band_hz[1] > m.band_hz[0])) {
            fail(join(bp, "band_hz"), "the band's upper edge is not above its lower edge");
        }
        get_vec3(b, bp, "accel_g_rms", m.acc_rms, 1e3);
        m.acc_rms *= sc.g;
        get_vec3(b, bp, "rate_dps_rms", m.rate_rms, 1e5);
        m.rate_rms *= kDeg;
        const double n = get_num(b, bp, "tones", 32.0, false, 1.0, 1024.0);
        if (n != std::floor(n)) {
            fail(join(bp, "tones"), "must be an integer");
        }
        m.tones = static_cast<int>(n);
        for (int i = 0; i < 3; i++) {
            if (m.acc_rms[i] < 0.0 || m.rate_rms[i] < 0.0) {
                fail(bp, "an rms is negative");
            }
        }
    }
}

/* "sampling" (docs/scenario.md "Sampling"): the anti-alias filters' delays,
 * chip B's clock. */
void parse_sampling(json_t *root, scenario_t &sc)
{
    json_t *v = json_object_get(root, "sampling");
    if (v == nullptr) {
        return;
    }
    const std::string p = "sampling";
    want_object(v, p);
    check_keys(v, p, {"accel_delay_s", "gyro_delay_s", "chip_b_sync", "chip_b_skew_s", "chip_b_drift_ppm",
                      "chip_b_skew_us"});
    sampling_t &m = sc.samp;
    const double T = 1.0 / static_cast<double>(sc.rate_hz);
    m.delay_s[0] = get_num(v, p, "accel_delay_s", 0.0, false, 0.0, 0.1);
    m.delay_s[1] = get_num(v, p, "gyro_delay_s", 0.0, false, 0.0, 0.1);
    for (int i = 0; i < 2; i++) {
        if (m.delay_s[i] > kMaxDelaySamples * T) {
            fail(join(p, i == 0 ? "accel_delay_s" : "gyro_delay_s"),
                 "longer than " + std::to_string(kMaxDelaySamples) + " samples");
        }
    }
    json_t *sy = json_object_get(v, "chip_b_sync");
    if (sy != nullptr) {
        if (!json_is_boolean(sy)) {
            fail(join(p, "chip_b_sync"), "must be true or false");
        }
        m.chip_b_sync = json_is_true(sy);
    }
    for (const char *k : {"chip_b_skew_s", "chip_b_drift_ppm"}) {
        if (m.chip_b_sync && json_object_get(v, k) != nullptr) {
            fail(join(p, k), "needs \"chip_b_sync\": false (a synchronised chip B has no skew)");
        }
    }
    m.skew_s = get_num(v, p, "chip_b_skew_s", 0.0, false, 0.0, T);
    if (m.skew_s >= T) {
        fail(join(p, "chip_b_skew_s"), "must be below one sample period (chip B's latest sample)");
    }
    m.drift_ppm = get_num(v, p, "chip_b_drift_ppm", 0.0, false, -1e4, 1e4);
    /* chip B on chip A's clock, sampling this long after it (issue 21;
     * sins-board-emu's --chip-b-skew-us): within one period either way */
    if (!m.chip_b_sync && json_object_get(v, "chip_b_skew_us") != nullptr) {
        fail(join(p, "chip_b_skew_us"), "needs chip B on chip A's clock (\"chip_b_sync\": true; its own clock: chip_b_skew_s)");
    }
    const double Tus = T * 1e6;
    m.b_after_s = get_num(v, p, "chip_b_skew_us", 0.0, false, -Tus, Tus) * 1e-6;
    if (!(std::fabs(m.b_after_s) < T)) {
        fail(join(p, "chip_b_skew_us"), "must be within one sample period either way");
    }
}

const char *const kTriad[2] = {"accel", "gyro"};
const char *const kIdx[4] = {"x", "y", "z", "0"};

/* The slow noise processes of one sensor (docs/scenario.md "Slow noise"):
 * bias_instability and its band, random_walk (the bias random walk of
 * bias_rw, in physical units); resolved into counts by resolve_slow_noise. */
void parse_slow_noise(json_t *obj, const std::string &path, sensor_t &s)
{
    const bool has_rw = json_object_get(obj, "bias_rw") != nullptr;
    if (json_object_get(obj, "random_walk") != nullptr) {
        if (has_rw) {
            fail(join(path, "random_walk"), "give either random_walk or bias_rw, not both");
        }
        s.rw_phys = get_num(obj, path, "random_walk", 0.0, false, 0.0, 1e7);
    } else if (has_rw) {
        s.rw_phys = -1.0; /* bias_rw (counts) given here: it wins over an "all" random_walk */
    }
    s.bi_phys = get_num(obj, path, "bias_instability", s.bi_phys, false, 0.0, 1e7);
    json_t *band = json_object_get(obj, "bias_instability_tau_s");
    if (band != nullptr) {
        const std::string p = join(path, "bias_instability_tau_s");
        if (!json_is_array(band) || json_array_size(band) != 2u) {
            fail(p, "must be an array of 2 numbers [shortest, longest] correlation time, s");
        }
        for (size_t i = 0u; i < 2u; i++) {
            json_t *e = json_array_get(band, i);
            const double d = json_is_number(e) ? json_number_value(e) : -1.0;
            if (!std::isfinite(d) || d <= 0.0 || d > 1e7) {
                fail(p + "[" + std::to_string(i) + "]", "must be a number in (0, 1e7] s");
            }
            s.bi_tau_s[i] = d;
        }
        if (!(s.bi_tau_s[1] >= s.bi_tau_s[0])) {
            fail(p, "the longest correlation time is below the shortest");
        }
    }
}

/* Physical slow-noise keys into counts (after the scales are known). */
void resolve_slow_noise(sensor_t &s, int triad, double g, double rate)
{
    const double b_unit = triad == 0 ? 1e-6 * g : kDeg / 3600.0;         /* ug, deg/h */
    const double k_unit = triad == 0 ? 1e-6 * g : kDeg / 3600.0 / 60.0;  /* ug/sqrt(s), deg/h/sqrt(h) */
    s.bi = s.bi_phys * b_unit * s.scale;
    if (s.rw_phys >= 0.0) {
        s.rw = s.rw_phys * k_unit * s.scale;
    }
    s.bi_tau_s[0] = std::fmax(s.bi_tau_s[0], 2.0 / rate);
    s.bi_tau_s[1] = std::fmax(s.bi_tau_s[1], s.bi_tau_s[0]);
}

/* One sensor's keys over what s holds already (defaults or "all"). */
void parse_sensor(json_t *obj, const std::string &path, int triad, int idx, sensor_t &s,
                  double scale_nom)
{
    want_object(obj, path);
    check_keys(obj, path,
               {"axis", "misalign_deg", "scale_err", "bias", "pos_m", "noise_density", "noise_counts",
                "bias_rw", "bias_instability", "bias_instability_tau_s", "random_walk", "bias_tc", "scale_tc",
                "gsens", "gsens_dps_per_g"});
    Eigen::Vector3d v;
    const bool has_axis = get_vec3(obj, path, "axis", v, 1e3);
    Eigen::Vector3d mis;
    const bool has_mis = get_vec3(obj, path, "misalign_deg", mis, 45.0);
    if (has_axis && has_mis) {
        fail(join(path, "misalign_deg"), "give either axis or misalign_deg, not both");
    }
    if (has_axis) {
        if (v.norm() < 1e-6) {
            fail(join(path, "axis"), "axis vector is zero");
        }
        s.u = v.normalized();
    }
    if (has_mis) {
        const double a = mis.norm();
        Eigen::Vector3d ideal = idx < 3 ? Eigen::Vector3d::Unit(idx) : Eigen::Vector3d::Ones().normalized();
        s.u = a > 0.0 ? Eigen::AngleAxisd(a * kDeg, mis / a) * ideal : ideal;
    }
    if (json_object_get(obj, "scale_err") != nullptr) {
        s.scale = scale_nom * (1.0 + get_num(obj, path, "scale_err", 0.0, false, -0.5, 0.5));
    }
    s.bias = get_num(obj, path, "bias", s.bias, false, -1e6, 1e6);
    if (triad == 0) {
        get_vec3(obj, path, "pos_m", s.pos, 1.0);
    } else if (json_object_get(obj, "pos_m") != nullptr) {
        fail(join(path, "pos_m"), "gyros have no position");
    }
    const bool has_nd = json_object_get(obj, "noise_density") != nullptr;
    const bool has_nc = json_object_get(obj, "noise_counts") != nullptr;
    if (has_nd && has_nc) {
        fail(join(path, "noise_counts"), "give either noise_density or noise_counts, not both");
    }
    if (has_nc) {
        s.sigma = get_num(obj, path, "noise_counts", 0.0, false, 0.0, 1e5);
    }
    if (has_nd) {
        /* stored negated until the rate is known: resolved by the caller */
        s.sigma = -get_num(obj, path, "noise_density", 0.0, false, 0.0, 1e7);
    }
    s.rw = get_num(obj, path, "bias_rw", s.rw, false, 0.0, 1e5);
    parse_slow_noise(obj, path, s);
    get_poly(obj, path, "bias_tc", s.bias_tc, 1e4);
    get_poly(obj, path, "scale_tc", s.scale_tc, 1e-2);
    const bool has_gs = json_object_get(obj, "gsens") != nullptr;
    const bool has_gd = json_object_get(obj, "gsens_dps_per_g") != nullptr;
    if ((has_gs || has_gd) && triad == 0) {
        fail(join(path, has_gs ? "gsens" : "gsens_dps_per_g"), "accelerometers have no g-sensitivity");
    }
    if (has_gs && has_gd) {
        fail(join(path, "gsens_dps_per_g"), "give either gsens or gsens_dps_per_g, not both");
    }
    if (has_gs || has_gd) { /* rad/s per m/s^2, or deg/s per g (resolved by the caller) */
        get_vec3(obj, path, has_gs ? "gsens" : "gsens_dps_per_g", s.gsens, has_gs ? 0.1 : 50.0);
        s.gsens_per_g = has_gd;
    }
}

void parse_triad(json_t *root, scenario_t &sc, int triad, double scale_nom, double radius)
{
    const std::string path = kTriad[triad];
    for (int i = 0; i < 4; i++) {
        sensor_t &s = sc.s[triad][i];
        s.u = i < 3 ? Eigen::Vector3d::Unit(i) : Eigen::Vector3d::Ones().normalized();
        s.scale = scale_nom;
        if (triad == 0 && radius > 0.0) {
            s.pos = i < 3 ? Eigen::Vector3d(radius * Eigen::Vector3d::Unit(i))
                          : Eigen::Vector3d(radius, radius, radius);
        }
    }
    json_t *t = json_object_get(root, kTriad[triad]);
    if (t == nullptr) {
        return;
    }
    want_object(t, path);
    check_keys(t, path, {"all", "x", "y", "z", "0"});
    for (int i = 0; i < 4; i++) {
        json_t *all = json_object_get(t, "all");
        if (all != nullptr) {
            parse_sensor(all, path + ".all", triad, i, sc.s[triad][i], scale_nom);
        }
        json_t *o = json_object_get(t, kIdx[i]);
        if (o != nullptr) {
            parse_sensor(o, path + "." + kIdx[i], triad, i, sc.s[triad][i], scale_nom);
        }
    }
}

void parse_segments(json_t *root, scenario_t &sc)
{
    json_t *a = json_object_get(root, "segments");
    if (a == nullptr) {
        fail("", "missing field 'segments'");
    }
    if (!json_is_array(a) || json_array_size(a) == 0u) {
        fail("segments", "must be a non-empty array of objects");
    }
    for (size_t k = 0u; k < json_array_size(a); k++) {
        const std::string p = "segments[" + std::to_string(k) + "]";
        json_t *o = want_object(json_array_get(a, k), p);
        segment_t s;
        const std::string type = get_str(o, p, "type", true);
        if (type == "static") {
            check_keys(o, p, {"type", "duration_s", "move_s", "face_up", "rpy_deg"});
        } else if (type == "rotate") {
            check_keys(o, p, {"type", "duration_s", "rate_dps"});
        } else if (type == "sine") {
            check_keys(o, p, {"type", "duration_s", "amp_dps", "freq_hz"});
        } else if (type == "flight") {
            check_keys(o, p, {"type", "duration_s", "intensity"});
        }
        if (type == "static" || type == "rotate" || type == "sine" || type == "flight") {
            s.duration_s = get_num(o, p, "duration_s", 0.0, true, 0.0, 1e6, type != "static");
        }
        if (type == "static") {
            s.kind = seg_kind::static_pose;
            s.move_s = get_num(o, p, "move_s", 0.0, false, 0.0, 1e5);
            if (!get_pose(o, p, s.q)) {
                fail(p, "a static segment needs face_up or rpy_deg");
            }
            if (s.duration_s + s.move_s <= 0.0) {
                fail(join(p, "duration_s"), "static segment of zero length");
            }
        } else if (type == "rotate") {
            s.kind = seg_kind::rotate;
            if (!get_vec3(o, p, "rate_dps", s.rate, 1e5)) {
                fail(p, "missing field 'rate_dps'");
            }
            s.rate *= kDeg;
        } else if (type == "sine") {
            s.kind = seg_kind::sine;
            if (!get_vec3(o, p, "amp_dps", s.rate, 1e5)) {
                fail(p, "missing field 'amp_dps'");
            }
            s.rate *= kDeg;
            s.freq_hz = get_num(o, p, "freq_hz", 0.0, true, 0.0, 1e4, true);
        } else if (type == "flight") {
            s.kind = seg_kind::flight;
            s.amp = get_num(o, p, "intensity", 1.0, false, 0.0, 10.0);
        } else {
            fail(join(p, "type"), "unknown segment type '" + type +
                                      "' (static, rotate, sine, flight)");
        }
        sc.seg.push_back(s);
    }
}

void parse_faults(json_t *root, scenario_t &sc)
{
    json_t *a = json_object_get(root, "faults");
    if (a == nullptr) {
        return;
    }
    if (!json_is_array(a)) {
        fail("faults", "must be an array of objects");
    }
    for (size_t k = 0u; k < json_array_size(a); k++) {
        const std::string p = "faults[" + std::to_string(k) + "]";
        json_t *o = want_object(json_array_get(a, k), p);
        check_keys(o, p, {"sensor", "kind", "t_s", "duration_s", "value"});
        fault_t f;
        const std::string kind = get_str(o, p, "kind", true);
        static const fault_kind kinds[] = {fault_kind::bias_step,   fault_kind::drift,
                                           fault_kind::stuck,       fault_kind::zero,
                                           fault_kind::noise_burst, fault_kind::scale_change,
                                           fault_kind::saturation,  fault_kind::missing};
        bool found = false;
        for (fault_kind fk : kinds) {
            if (kind == fault_kind_name(fk)) {
                f.kind = fk;
                found = true;
            }
        }
        if (!found) {
            fail(join(p, "kind"), "unknown fault kind '" + kind +
                                      "' (bias_step drift stuck zero noise_burst scale_change "
                                      "saturation missing)");
        }
        const std::string sensor = get_str(o, p, "sensor", f.kind != fault_kind::missing);
        if (!sensor.empty()) {
            bool ok = false;
            for (int t = 0; t < 2; t++) {
                for (int i = 0; i < 4; i++) {
                    if (sensor == std::string(kTriad[t]) + "." + kIdx[i]) {
                        f.triad = t;
                        f.idx = i;
                        f.has_sensor = true;
                        ok = true;
                    }
                }
            }
            if (!ok) {
                fail(join(p, "sensor"), "unknown sensor '" + sensor + "' (accel.x .. gyro.0)");
            }
        }
        f.t0 = get_num(o, p, "t_s", 0.0, true, 0.0, 1e6);
        /* absent: to the end; given: at most 1e6 s, like every other time here */
        const double d = get_num(o, p, "duration_s", HUGE_VAL, false, 0.0, 1e6, true);
        f.t1 = std::isinf(d) ? HUGE_VAL : f.t0 + d;
        const bool needs_value = f.kind == fault_kind::bias_step || f.kind == fault_kind::drift ||
                                 f.kind == fault_kind::noise_burst ||
                                 f.kind == fault_kind::scale_change;
        if (f.kind == fault_kind::scale_change) {
            f.value = get_num(o, p, "value", 1.0, true, 0.0, 100.0);
        } else if (f.kind == fault_kind::saturation) {
            f.value = get_num(o, p, "value", 1.0, false, -1.0, 1.0);
            if (f.value != 1.0 && f.value != -1.0) {
                fail(join(p, "value"), "saturation value is the sign: 1 or -1");
            }
        } else if (f.kind == fault_kind::noise_burst) {
            f.value = get_num(o, p, "value", 0.0, true, 0.0, 1e6);
        } else if (needs_value) {
            f.value = get_num(o, p, "value", 0.0, true, -1e7, 1e7);
        } else if (json_object_get(o, "value") != nullptr) {
            fail(join(p, "value"), std::string("a ") + kind + " fault takes no value");
        }
        sc.faults.push_back(f);
    }
}

void parse_root(json_t *root, scenario_t &sc)
{
    if (!json_is_object(root)) {
        fail("", "the scenario must be a JSON object");
    }
    check_keys(root, "",
               {"format", "name", "rate_hz", "seed", "g_mps2", "accel_lsb_per_g", "gyro_lsb_per_dps",
                "accel_fs_counts", "gyro_fs_counts", "board_radius_m", "initial", "accel", "gyro",
                "segments", "faults", "temperature", "vibration", "sampling"});
    const std::string fmt = get_str(root, "", "format", true);
    if (fmt != "sins-scenario/1") {
        fail("format", "expected \"sins-scenario/1\", got \"" + fmt + "\"");
    }
    sc.name = get_str(root, "", "name", false);
    sc.rate_hz = static_cast<uint32_t>(get_num(root, "", "rate_hz", 0.0, true, 1.0, 100000.0));
    if (static_cast<double>(sc.rate_hz) != json_number_value(json_object_get(root, "rate_hz"))) {
        fail("rate_hz", "must be an integer");
    }
    const double seed = get_num(root, "", "seed", 1.0, false, 0.0, 9007199254740992.0);
    if (seed != std::floor(seed)) {
        fail("seed", "must be a non-negative integer");
    }
    sc.seed = static_cast<uint64_t>(seed);
    /* the one gravity range of the firmware (sins/cal.h, cal_g_ok), as its
     * limits: the reader is fuzzed without the core (tests/sim/run_fuzz.sh) */
    sc.g = get_num(root, "", "g_mps2", SINS_G_DEFAULT, false, CAL_G_MIN_MPS2, CAL_G_MAX_MPS2);
    sc.accel_lsb_per_g = get_num(root, "", "accel_lsb_per_g", 4096.0, false, 1.0, 1e7);
    sc.gyro_lsb_per_dps = get_num(root, "", "gyro_lsb_per_dps", 16.4, false, 0.001, 1e7);
    sc.fs[0] = static_cast<int32_t>(get_num(root, "", "accel_fs_counts", 32767.0, false, 1.0, 2147483647.0));
    sc.fs[1] = static_cast<int32_t>(get_num(root, "", "gyro_fs_counts", 32767.0, false, 1.0, 2147483647.0));
    const double radius = get_num(root, "", "board_radius_m", 0.0, false, 0.0, 0.5);
    json_t *init = json_object_get(root, "initial");
    if (init != nullptr) {
        want_object(init, "initial");
        check_keys(init, "initial", {"face_up", "rpy_deg"});
        get_pose(init, "initial", sc.q_init);
    }
    const double sa = sc.accel_lsb_per_g / sc.g;
    const double sg = sc.gyro_lsb_per_dps / kDeg;
    parse_triad(root, sc, 0, sa, radius);
    parse_triad(root, sc, 1, sg, radius);
    const double rate = static_cast<double>(sc.rate_hz);
    for (int t = 0; t < 2; t++) {
        for (int i = 0; i < 4; i++) {
            sensor_t &s = sc.s[t][i];
            if (s.sigma < 0.0) { /* density: ug/sqrt(Hz) or mdps/sqrt(Hz), bandwidth rate/2 */
                const double unit = t == 0 ? 1e-6 * sc.g : 1e-3 * kDeg;
                s.sigma = -s.sigma * unit * std::sqrt(rate / 2.0) * s.scale;
            }
            resolve_slow_noise(s, t, sc.g, rate);
            if (s.gsens_per_g) { /* deg/s per g into rad/s per m/s^2 */
                s.gsens *= kDeg / sc.g;
                s.gsens_per_g = false;
            }
            sc.has_pos = sc.has_pos || s.pos.squaredNorm() > 0.0;
        }
    }
    parse_segments(root, sc);
    parse_faults(root, sc);
    parse_temperature(root, sc);
    parse_vibration(root, sc);
    parse_sampling(root, sc);
    if (sc.has_thermal() && !sc.temp.on) {
        fail("", "thermal coefficients (bias_tc, scale_tc) need a \"temperature\" object");
    }
    const double dur = sc.duration_s();
    if (dur * rate > 1e9) {
        fail("segments", "the scenario is longer than 10^9 samples");
    }
    for (size_t k = 0u; k < sc.faults.size(); k++) {
        if (sc.faults[k].t0 >= dur) {
            fail("faults[" + std::to_string(k) + "].t_s", "the fault starts after the scenario ends");
        }
    }
}

} // namespace

const char *fault_kind_name(fault_kind k)
{
    switch (k) {
    case fault_kind::bias_step: return "bias_step";
    case fault_kind::drift: return "drift";
    case fault_kind::stuck: return "stuck";
    case fault_kind::zero: return "zero";
    case fault_kind::noise_burst: return "noise_burst";
    case fault_kind::scale_change: return "scale_change";
    case fault_kind::saturation: return "saturation";
    case fault_kind::missing: return "missing";
    }
    return "?";
}

bool face_up_quat(const std::string &face, Eigen::Quaterniond &q)
{
    static const char *const names[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
    for (int k = 0; k < 6; k++) {
        if (face == names[k]) {
            Eigen::Vector3d b = Eigen::Vector3d::Unit(k / 2) * (k % 2 == 0 ? 1.0 : -1.0);
            /* rotation taking body axis b onto navigation up */
            q = Eigen::Quaterniond::FromTwoVectors(b, Eigen::Vector3d::UnitZ());
            if (k == 5) { /* antiparallel: FromTwoVectors picks some axis; fix it: about x */
                q = Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
            }
            return true;
        }
    }
    return false;
}

bool scenario_t::has_thermal() const
{
    for (const auto &t : s) {
        for (const sensor_t &x : t) {
            for (int k = 0; k < 3; k++) {
                if (x.bias_tc[k] != 0.0 || x.scale_tc[k] != 0.0) {
                    return true;
                }
            }
        }
    }
    return false;
}

bool scenario_t::has_gsens() const
{
    for (const sensor_t &x : s[1]) {
        if (x.gsens.squaredNorm() > 0.0) {
            return true;
        }
    }
    return false;
}

double temperature_t::profile_at(double t) const
{
    switch (profile) {
    case temp_profile::constant: break;
    case temp_profile::warmup: return end_c + (start_c - end_c) * std::exp(-t / tau_s);
    case temp_profile::ramp: return start_c + (end_c - start_c) * (t < ramp_s ? t / ramp_s : 1.0);
    case temp_profile::cycle: {
        const double ph = std::fmod(t, period_s) / period_s; /* [0, 1) */
        const double x = ph < 0.5 ? 2.0 * ph : 2.0 - 2.0 * ph;
        return start_c + (end_c - start_c) * x;
    }
    }
    return start_c;
}

double vibration_t::freq_at(double t) const
{
    const double r = ramp_s > 0.0 && t < ramp_s ? rpm + (rpm_end - rpm) * t / ramp_s : rpm_end;
    return r / 60.0;
}

double vibration_t::cycles_at(double t) const
{
    const double f0 = rpm / 60.0, f1 = rpm_end / 60.0;
    double c; /* cycles */
    if (ramp_s > 0.0 && t < ramp_s) {
        c = f0 * t + (f1 - f0) * t * t / (2.0 * ramp_s);
    } else if (ramp_s > 0.0) {
        c = 0.5 * (f0 + f1) * ramp_s + f1 * (t - ramp_s);
    } else {
        c = f0 * t;
    }
    return c;
}

double scenario_t::duration_s() const
{
    double d = 0.0;
    for (const segment_t &sg : seg) {
        d += sg.duration_s + sg.move_s;
    }
    return d;
}

bool scenario_parse(const char *text, size_t len, const std::string &name, scenario_t &out,
                    std::string &err)
{
    if (len >= 3u && std::memcmp(text, "\xEF\xBB\xBF", 3u) == 0) { /* UTF-8 byte-order mark */
        text += 3;
        len -= 3u;
    }
    json_error_t jerr;
    std::unique_ptr<json_t, void (*)(json_t *)> root(
        json_loadb(text, len, JSON_REJECT_DUPLICATES, &jerr), json_decref);
    if (!root) {
        err = name + ":" + std::to_string(jerr.line > 0 ? jerr.line : 1) + ": " + jerr.text;
        return false;
    }
    const line_map lines(text, len);
    scenario_t sc;
    try {
        parse_root(root.get(), sc);
    } catch (const bad_input &e) {
        err = name + ":" + std::to_string(lines.line_of(e.path)) + ": " +
              (e.path.empty() ? "" : e.path + ": ") + e.what;
        return false;
    }
    out = sc;
    return true;
}

bool scenario_load(const std::string &path, scenario_t &out, std::string &err)
{
    /* whole-file errors are "FILE: reason", the others "FILE:LINE: reason" */
    std::FILE *fp = std::fopen(path.c_str(), "rb");
    if (fp == nullptr) {
        err = path + ": cannot open: " + std::strerror(errno);
        return false;
    }
    std::string text;
    char buf[65536];
    size_t got;
    while ((got = std::fread(buf, 1u, sizeof buf, fp)) > 0u) {
        text.append(buf, got);
        if (text.size() > SCENARIO_MAX_BYTES) {
            std::fclose(fp);
            err = path + ": file is larger than " + std::to_string(SCENARIO_MAX_BYTES >> 20) +
                  " MiB: not a scenario";
            return false;
        }
    }
    const int rd_errno = errno;
    const bool rd_err = std::ferror(fp) != 0;
    std::fclose(fp);
    if (rd_err) {
        err = path + ": read error: " + std::strerror(rd_errno);
        return false;
    }
    if (text.empty() || text == "\xEF\xBB\xBF") {
        err = path + ": empty file: expected a sins-scenario/1 JSON object";
        return false;
    }
    if (text.find('\0') != std::string::npos) {
        size_t nl = 1u;
        for (size_t i = 0u; i < text.find('\0'); i++) {
            nl += text[i] == '\n' ? 1u : 0u;
        }
        err = path + ":" + std::to_string(nl) + ": NUL byte in file";
        return false;
    }
    return scenario_parse(text.data(), text.size(), path, out, err);
}

} // namespace sim
