// sins-calib REC.csv [--method six-position|lsq] [--g G | --lat DEG [--height M]]
//            [--positions FILE] [--eval-stills FILE] [--no-gsens] -o CAL.json
//
// Calibration from a recording with static poses (docs/calibration.md):
// finds the still periods (segment.cpp), groups them into poses, and
// calibrates either with the board's six-position method (cal_six_compute,
// the same C function as the firmware) or by least squares (lsq.cpp: the
// accel triad from the poses, the gyro triad from the turns between them,
// the diagonal sensors, the positions). This file: the options, the
// dispatch, the common report. Writes sins-cal/1 with a "report" object and
// prints a human report. Exit 0, or 2 on bad input or when the data cannot
// determine the calibration.
#include "calib.hpp"

#include <Eigen/Dense>
#include <jansson.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

extern "C" {
#include "cal_json.h"
#include "out_file.h"
#include "rec.h"
#include "sins_tool.h"
#include "sins/cal.h"
#include "sins/cal_six.h"
}

#include "noise.hpp"
#include "plot_run.hpp"
#include "thermal.hpp"
#include "decim.hpp"

namespace {

using namespace sins_calib;

constexpr double kLevelCos = 0.94;  // six-position: within 20 deg of a face (nominal)

double rms_of(const std::vector<Pose> &ps, bool after)
{
    double s = 0;
    for (const Pose &p : ps) s += std::pow(after ? p.err_after : p.err_before, 2);
    return ps.empty() ? 0.0 : std::sqrt(s / double(ps.size()));
}

#define USAGE                                                                                            \
    "usage: sins-calib REC.csv [--method six-position|lsq] [--g G | --lat DEG [--height M]]\n"             \
    "                  [--positions FILE] [--eval-stills FILE] [--no-gsens] -o CAL.json\n"                 \
    "       sins-calib STILL.csv --method noise [--base CAL.json] -o OUT.json [--plot DIR]\n"             \
    "       sins-calib SWEEP.csv --method thermal --base CAL.json -o OUT.json [--degree N]\n"             \
    "                  [--t-ref C] [--plot DIR]\n"

void usage()
{
    std::fputs(USAGE, stderr);
}

// -o OUT naming an input (REC.csv, --base, --positions, --eval-stills; by
// device and inode) or a directory: refused before anything is read or
// written. The options are scanned as every method parses them.
bool output_refused(int argc, char **argv)
{
    const char *out = nullptr, *in = nullptr, *base = nullptr, *pos = nullptr, *ev = nullptr;
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        const bool has_val = i + 1 < argc;
        if (a == "-o" && has_val) out = argv[++i];
        else if (a == "--base" && has_val) base = argv[++i];
        else if (a == "--positions" && has_val) pos = argv[++i];
        else if (a == "--eval-stills" && has_val) ev = argv[++i];
        else if ((a == "--method" || a == "--plot" || a == "--degree" || a == "--t-ref" || a == "--g" ||
                  a == "--lat" || a == "--height") && has_val) i++;
        else if ((a.empty() || a[0] != '-' || a == "-") && in == nullptr) in = argv[i];
    }
    if (out == nullptr) return false;
    const char *const ins[] = {in, base, pos, ev};
    char err[1024];
    if (out_file_check(out, ins, 4u, err, sizeof err) < 0) {
        std::fprintf(stderr, "%s\n", err);
        return true;
    }
    return false;
}

struct Options {
    const char *in = nullptr;
    const char *out = nullptr;
    std::string method;  // empty: by the number of poses
    double g = 0;        // --g, or from --lat/--height; 0: the recording's g_mps2
    std::string g_how;   // how g was chosen, for the report
    LsqOptions lsq;
};

int run(const Options &o)
{
    Data d;
    std::string err;
    const int rrc = read_all(o.in, d, err);
    calib_progress_end();
    if (rrc != 0) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 2;
    }
    const double g = o.g > 0 ? o.g : d.hdr.g_mps2;
    uint8_t pa = 0, pg = 0;
    for (uint32_t k = 0; k < 4; k++) {
        if (d.has(int(REC_AX + k))) pa = uint8_t(pa | (1u << k));
        if (d.has(int(REC_GX + k))) pg = uint8_t(pg | (1u << k));
    }
    // The board this calibration is for, as the firmware sees it (one
    // nominal-scale formula, one admission).
    cal_board_t board{};
    if (const int32_t rb = cal_board_init(&board, d.hdr.rate_hz, d.hdr.accel_lsb_per_g,
                                          d.hdr.gyro_lsb_per_dps, d.hdr.g_mps2, d.hdr.accel_fs_counts,
                                          d.hdr.gyro_fs_counts, pa, pg);
        rb < 0) {
        std::fprintf(stderr, "%s: %s\n", o.in, sins_strerror(rb));
        return 2;
    }
    const cal_nominal_t &nom_a = board.accel;
    const cal_nominal_t &nom_g = board.gyro;
    const bool gyro = d.gyro();
    json_t *rep = json_object();
    json_t *warnings = json_array();
    json_t *params = nullptr;
    std::string method;
    try {
        std::printf("sins-calib: %s: %zu rows at %u Hz (%.1f s)\n", o.in, d.n, d.hdr.rate_hz,
                    double(d.n) / d.hdr.rate_hz);
        std::printf("gravity: %.6f m/s^2 (%s)\n", g,
                    o.g > 0 ? o.g_how.c_str() : "the recording's g_mps2; --g or --lat give the local one");
        {
            json_t *jg = json_object();
            json_object_set_new(jg, "g_mps2", json_real(g));
            json_object_set_new(jg, "source", json_string(o.g > 0 ? o.g_how.c_str() : "recording g_mps2"));
            json_object_set_new(rep, "gravity", jg);
        }
        Segmentation sg = segment(d);
        std::printf("still detection: window %zu samples; thresholds (x the 20th percentile): "
                    "accel axis variance (4 x) %.3g, accel norm variance (4 x) %.3g%s%.3g counts^2; "
                    "min still %.1f s\n",
                    sg.win, sg.th_a, sg.th_n, gyro ? ", gyro variance (16 x) " : "", gyro ? sg.th_g : 0.0,
                    kMinStillS);
        std::vector<Pose> &ps = sg.poses;
        method = o.method.empty() ? (ps.size() > 6 ? "lsq" : "six-position") : o.method;
        cal_quad_t nominal{};
        cal_quad_nominal(&nominal, &nom_a);
        for (Pose &p : ps) p.err_before = norm_err(nominal, p, g);

        sins_cal_t cal{};
        cal.g_mps2 = g;
        cal.has_accel = true;
        cal_quad_nominal(&cal.accel, &nom_a);
        cal_quad_nominal(&cal.gyro, &nom_g);
        cal.has_gyro = nom_g.present != 0;
        params = json_object();

        if (method == "six-position" && o.lsq.eval_stills != nullptr)
            refuse("--eval-stills evaluates the gyro triad that lsq fits; six-position fits none");
        if (method == "six-position" && o.lsq.no_gsens)
            refuse("--no-gsens: only lsq fits a gyro g-sensitivity; six-position fits none");
        if (method == "six-position") {
            json_array_append_new(warnings, json_string(
                "six-position assumes a level surface: a tilt of the surface shows up as axis "
                "error and cannot be detected by this method (use lsq with >= 9 poses)"));
            std::printf("WARNING: six-position assumes a level surface; a tilted surface appears "
                        "as axis error and this method cannot detect it (lsq with >= 9 poses "
                        "can)\n");
            int pick[6] = {-1, -1, -1, -1, -1, -1};
            for (size_t k = 0; k < ps.size(); k++) {
                const int f = ps[k].face;
                if (ps[k].face_cos < kLevelCos) continue;
                if (pick[f] < 0 || ps[k].face_cos > ps[size_t(pick[f])].face_cos) pick[f] = int(k);
            }
            std::string missing;
            for (int f = 0; f < 6; f++)
                if (pick[f] < 0) missing += std::string(missing.empty() ? "" : ", ") + kFace[f];
            if (!missing.empty())
                refuse("six-position needs a still pose with each face up; missing: %s "
                       "(%zu poses found)", missing.c_str(), ps.size());
            cal_pose_t cp[6];
            for (int f = 0; f < 6; f++) {
                const Pose &p = ps[size_t(pick[f])];
                for (int j = 0; j < 4; j++) {
                    cp[f].mean_a[j] = d.has(REC_AX + j) ? p.mean[REC_AX + j] : 0.0;
                    cp[f].var_a[j] = d.has(REC_AX + j) ? p.var[REC_AX + j] : 0.0;
                    cp[f].mean_g[j] = d.has(REC_GX + j) ? p.mean[REC_GX + j] : 0.0;
                    cp[f].var_g[j] = d.has(REC_GX + j) ? p.var[REC_GX + j] : 0.0;
                }
                cp[f].n = p.n;
            }
            cal_six_report_t sr{};
            const int32_t rc = cal_six_compute(cp, g, CAL_EQ9_TOL_MPS2, &nom_a,
                                               nom_g.present ? &nom_g : nullptr, nullptr, &cal, &sr);
            if (rc == -SINS_ECAL_EQ9)
                refuse("eq. 9 fails: |a| - g = %.3f mg in pose %s (tolerance %.1f mg)",
                       sr.norm_err_mps2[sr.worst_pose] / g * 1e3, kFace[sr.worst_pose],
                       CAL_EQ9_TOL_MPS2 / g * 1e3);
            if (rc < 0) refuse("six-position result refused: %s", sins_strerror(rc));
            json_t *six = json_array();
            for (int f = 0; f < 6; f++) {
                json_t *e = json_object();
                json_object_set_new(e, "face", json_string(kFace[f]));
                json_object_set_new(e, "pose", json_integer(pick[f]));
                json_object_set_new(e, "mean_a", jarr(cp[f].mean_a, 4));
                json_object_set_new(e, "mean_g", jarr(cp[f].mean_g, 4));
                json_object_set_new(e, "var_a", jarr(cp[f].var_a, 4));
                json_object_set_new(e, "var_g", jarr(cp[f].var_g, 4));
                json_object_set_new(e, "n", json_integer(cp[f].n));
                json_array_append_new(six, e);
            }
            json_object_set_new(rep, "six_position_poses", six);
            std::printf("six-position: poses used:");
            for (int f = 0; f < 6; f++) std::printf(" %s=#%d", kFace[f], pick[f]);
            std::printf("; eq. 9 max |a| - g = %.4f mg (pose %s)\n",
                        sr.max_abs_err_mps2 / g * 1e3, kFace[sr.worst_pose]);
        } else if (method == "lsq") {
            lsq_run(d, sg, g, board, o.lsq, cal, params, warnings);
            calib_progress_end();
        } else {
            usage();
            json_decref(rep);
            json_decref(warnings);
            json_decref(params);
            params = nullptr;
            return 2;
        }

        if (gyro)
            std::printf("gyro biases (counts): %.3f %.3f %.3f %.3f (still periods; Earth rate "
                        "included)\n",
                        cal.gyro.bias[0], cal.gyro.bias[1], cal.gyro.bias[2], cal.gyro.bias[3]);
        // The one admission (sins/admit.h): what sins-replay and the board will
        // accept, nothing written that they would refuse.
        cal_where_t where{};
        if (const int32_t rc = cal_admit(&cal, &board, &where); rc < 0)
            refuse("the fitted calibration is not admitted: %s%s%s: %s", where.triad ? where.triad : "",
                   where.triad ? "." : "", where.field ? where.field : "", sins_strerror(rc));

        for (Pose &p : ps) p.err_after = norm_err(cal.accel, p, g);
        std::printf("poses found: %zu\n", ps.size());
        std::printf("  #   t0 (s)   t1 (s)       n  face  off-face (deg)  |a|-g before (mg)  after (mg)\n");
        json_t *jp = json_array();
        for (size_t k = 0; k < ps.size(); k++) {
            const Pose &p = ps[k];
            std::printf("%3zu %8.2f %8.2f %7u  %-4s  %14.2f  %17.3f  %10.4f\n", k, p.t0_s, p.t1_s, p.n,
                        kFace[p.face], std::acos(std::min(1.0, p.face_cos)) * 180 / kPi,
                        p.err_before / g * 1e3, p.err_after / g * 1e3);
            json_t *e = json_object();
            json_object_set_new(e, "t0_s", json_real(p.t0_s));
            json_object_set_new(e, "t1_s", json_real(p.t1_s));
            json_object_set_new(e, "n", json_integer(p.n));
            json_object_set_new(e, "face", json_string(kFace[p.face]));
            json_object_set_new(e, "mean", jarr(p.mean, REC_NSENS));
            json_object_set_new(e, "err_before_mps2", json_real(p.err_before));
            json_object_set_new(e, "err_after_mps2", json_real(p.err_after));
            json_array_append_new(jp, e);
        }
        const double rb = rms_of(ps, false), ra = rms_of(ps, true);
        std::printf("fit residual (in-sample) RMS of |a| - g over the poses: uncalibrated (nominal) %.4f m/s^2 = "
                    "%.3f mg; calibrated %.6f m/s^2 = %.4f mg\n",
                    rb, rb / g * 1e3, ra, ra / g * 1e3);
        std::printf("noise, one sample, counts: accel %.3f %.3f %.3f %.3f", cal.accel.noise[0],
                    cal.accel.noise[1], cal.accel.noise[2], cal.accel.noise[3]);
        if (gyro)
            std::printf("; gyro %.3f %.3f %.3f %.3f", cal.gyro.noise[0], cal.gyro.noise[1],
                        cal.gyro.noise[2], cal.gyro.noise[3]);
        std::printf("\n");
        json_object_set_new(rep, "tool", json_string("sins-calib"));
        json_object_set_new(rep, "method", json_string(method.c_str()));
        json_object_set_new(rep, "poses", jp);
        json_object_set_new(rep, "rms_before_mps2", json_real(rb));
        json_object_set_new(rep, "rms_after_mps2", json_real(ra));
        json_object_set_new(rep, "params", params);
        params = nullptr;
        json_object_set_new(rep, "warnings", warnings);
        warnings = nullptr;
        json_t *top = json_object();
        json_object_set_new(top, "report", rep);
        rep = nullptr;
        char *text = json_dumps(top, JSON_REAL_PRECISION(17) | JSON_COMPACT);
        json_decref(top);
        char e2[512];
        cal_decim_scale(cal, 1.0 / cal_decim_of(d.hdr));  // a raw capture's fit, in the board's units (decim.hpp)
        const int src = cal_json_save(o.out, &cal, text, e2, sizeof e2);
        std::free(text);
        if (src != 0) {
            std::fprintf(stderr, "%s\n", e2);
            return 2;
        }
        std::printf("wrote %s (%s)\n", o.out, method.c_str());
        return 0;
    } catch (const Refusal &r) {
        if (rep) json_decref(rep);
        if (warnings) json_decref(warnings);
        if (params) json_decref(params);
        std::fflush(stdout);
        std::printf("REFUSED: %s\n", r.why.c_str());
        std::fprintf(stderr, "%s: cannot calibrate (%s): %s\n", o.in,
                     method.empty() ? "-" : method.c_str(), r.why.c_str());
        return 2;
    }
}

}  // namespace

int main(int argc, char **argv)
{
    if (sins_tool_std_opts(argc, argv, "sins-calib", USAGE)) return 0;
    if (output_refused(argc, argv)) return 2;
    // --method noise has its own options (calib/noise.cpp)
    for (int i = 1; i < argc; i++)
        if (std::strcmp(argv[i], "--method=noise") == 0 ||
            (std::strcmp(argv[i], "--method") == 0 && i + 1 < argc && std::strcmp(argv[i + 1], "noise") == 0))
            return noise_main(argc, argv);
    Options o;
    thermal_opts th;
    double g_opt = 0, lat = 0, height = 0;
    bool have_g = false, have_lat = false, have_h = false;
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        if (a == "--method" && i + 1 < argc && std::strcmp(argv[i + 1], "thermal") == 0) {
            o.method = argv[++i];  // --method thermal: calib/thermal.cpp
        } else if (a == "--base" && i + 1 < argc) {
            th.base = argv[++i];
        } else if (a == "--plot" && i + 1 < argc) {
            th.plot_dir = argv[++i];
        } else if ((a == "--degree" || a == "--t-ref") && i + 1 < argc) {
            char *end = nullptr;
            const double v = std::strtod(argv[++i], &end);
            if (end == argv[i] || *end != '\0' || !std::isfinite(v) ||
                (a == "--degree" && (v != std::floor(v) || v < 1 || v > CAL_POLY_MAX))) {
                std::fprintf(stderr, "%s '%s': %s\n", a.c_str(), argv[i],
                             a == "--degree" ? "must be 1, 2 or 3" : "must be a number (degrees C)");
                usage();
                return 2;
            }
            if (a == "--degree") {
                th.degree = int(v);
            } else {
                th.has_t_ref = true;
                th.t_ref_c = v;
            }
        } else if (a == "-o" && i + 1 < argc) {
            o.out = argv[++i];
        } else if (a == "--method" && i + 1 < argc) {
            o.method = argv[++i];
            if (o.method != "lsq" && o.method != "six-position") {
                std::fprintf(stderr, "sins-calib: unknown method '%s'\n", o.method.c_str());
                usage();
                return 2;
            }
        } else if (a.rfind("--method=", 0) == 0) {
            o.method = a.substr(9);
            if (o.method != "lsq" && o.method != "six-position") {
                std::fprintf(stderr, "sins-calib: unknown method '%s'\n", o.method.c_str());
                usage();
                return 2;
            }
        } else if ((a == "--g" || a == "--lat" || a == "--height") && i + 1 < argc) {
            const char *v = argv[++i];
            char *end = nullptr;
            const double x = std::strtod(v, &end);
            if (end == v || *end != '\0' || !std::isfinite(x)) {
                std::fprintf(stderr, "%s: '%s' is not a number\n", a.c_str(), v);
                usage();
                return 2;
            }
            (a == "--g" ? g_opt : a == "--lat" ? lat : height) = x;
            (a == "--g" ? have_g : a == "--lat" ? have_lat : have_h) = true;
        } else if (a == "--positions" && i + 1 < argc) {
            o.lsq.positions = argv[++i];
        } else if (a == "--eval-stills" && i + 1 < argc) {
            o.lsq.eval_stills = argv[++i];
        } else if (a == "--no-gsens") {
            o.lsq.no_gsens = true;
        } else if ((a.empty() || a[0] != '-' || a == "-") && o.in == nullptr) {
            o.in = argv[i];
        } else {
            usage();
            return 2;
        }
    }
    if (o.in == nullptr || o.out == nullptr || (have_g && have_lat) || (have_h && !have_lat)) {
        if (have_g && have_lat) std::fprintf(stderr, "--g and --lat: give one of them\n");
        if (have_h && !have_lat) std::fprintf(stderr, "--height needs --lat\n");
        usage();
        return 2;
    }
    if (o.method == "thermal") {
        th.in = o.in;
        th.out = o.out;
        return calib_thermal(th);
    }
    if (th.base != nullptr || th.plot_dir != nullptr || th.has_t_ref || th.degree != 3) {
        std::fprintf(stderr, "--base, --degree, --t-ref and --plot are options of --method thermal\n");
        usage();
        return 2;
    }
    // Local gravity: given, or normal gravity from latitude and height; it
    // must pass the one gravity range (cal_g_ok), as every reader's g.
    char how[160] = "";
    if (have_lat) {
        if (!(lat >= -90.0 && lat <= 90.0) || !(height >= -1000.0 && height <= 20000.0)) {
            std::fprintf(stderr, "--lat %g --height %g: latitude within [-90, 90] deg, height within "
                                 "[-1000, 20000] m\n", lat, height);
            usage();
            return 2;
        }
        g_opt = normal_gravity(lat, height);
        std::snprintf(how, sizeof how, "normal gravity (WGS 84) at %.4f deg, %.1f m", lat, height);
    } else if (have_g) {
        std::snprintf(how, sizeof how, "--g");
    }
    if ((have_g || have_lat) && !cal_g_ok(g_opt)) {
        std::fprintf(stderr, "--g %.6f: outside the one gravity range [%.1f, %.1f] m/s^2\n", g_opt,
                     CAL_G_MIN_MPS2, CAL_G_MAX_MPS2);
        usage();
        return 2;
    }
    o.g = (have_g || have_lat) ? g_opt : 0.0;
    o.g_how = how;
    try {
        return run(o);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s: %s\n", o.in, e.what());
        return 2;
    }
}
