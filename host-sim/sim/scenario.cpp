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
                "bias_rw", "bias_instability", "bias_instability_tau_s", "random_walk"});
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
                "segments", "faults"});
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
            sc.has_pos = sc.has_pos || s.pos.squaredNorm() > 0.0;
        }
    }
    parse_segments(root, sc);
    parse_faults(root, sc);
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
