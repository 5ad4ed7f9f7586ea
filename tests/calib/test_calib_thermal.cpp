// sins-calib --method thermal on sins-sim boards whose thermal truth is not
// the base's (the base has none, or a wrong one): a 20-minute sweep, six
// poses cycled while the board goes from -20 to +70 C, fitted; the fitted
// model on ANOTHER warm-up (-10 to +55 C, at rest, other seed, other lags)
// through sins-replay, every 10 s mean of the output against the truth
// (targets 0.5 mg and 0.005 deg/s; the base alone misses them by far); the
// polynomials against the truth; one pose: bias only, said; refusals.
#include <gtest/gtest.h>
#include <jansson.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "cal_json.h"
}

namespace {

constexpr double kG = SINS_G_DEFAULT;
constexpr double kPi = SINS_PI;

struct ToolRun {
    int rc = -1;
    std::string out, err;
};

std::string slurp(const std::string &p)
{
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

ToolRun run(const std::string &bin, const std::string &args, const std::string &tag)
{
    const std::string o = tag + ".stdout", e = tag + ".stderr";
    const int st = std::system((bin + " " + args + " >" + o + " 2>" + e).c_str());
    ToolRun r;
    r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.out = slurp(o);
    r.err = slurp(e);
    return r;
}

void write(const std::string &p, const std::string &text)
{
    std::ofstream f(p);
    f << text;
}

// The board of these tests: misaligned axes, scale errors, biases, and an
// ICM-42688-class thermal truth per sensor (bias ~0.6 counts/C = 0.15 mg/C
// with curvature, scale 30-60 ppm/C; gyro ~0.08 counts/C = 0.005 deg/s/C).
// The gyro axes are misaligned too: the base is a calibration with gyro
// axes, so the gyro parity check runs at full sensitivity in turns (with
// nominal axes it allows for their uncertainty, docs/fdi.md "Floors", and
// a 2-sigma gyro step in a turn takes longer than 200 samples).
const char *kBoard = R"(
 "accel": {"all": {"noise_counts": 4.5},
  "x": {"bias": 20, "misalign_deg": [0.3, 0, 0.2], "scale_err": 0.01, "bias_tc": [0.6, 0.004, -2e-5], "scale_tc": [5e-5, 2e-7]},
  "y": {"bias": -30, "misalign_deg": [0, 0.2, 0.1], "scale_err": -0.005, "bias_tc": [-0.5, 0.003], "scale_tc": [-4e-5]},
  "z": {"bias": 10, "scale_err": 0.008, "bias_tc": [0.7, -0.002], "scale_tc": [6e-5, 1e-7]},
  "0": {"bias": 5, "misalign_deg": [0.2, 0.2, 0], "bias_tc": [-0.65, 0.001], "scale_tc": [3e-5]}},
 "gyro": {"all": {"noise_counts": 0.75},
  "x": {"bias": 3, "misalign_deg": [0, 0.3, 0.1], "bias_tc": [0.08]},
  "y": {"bias": -2, "misalign_deg": [0.2, 0, 0.2], "bias_tc": [-0.07, 0.0004]},
  "z": {"misalign_deg": [0.1, 0.1, 0], "bias_tc": [0.09, -0.0002]}, "0": {"bias": 1, "bias_tc": [-0.085]}},
)";

std::string scenario(const std::string &name, int seed, const std::string &temp, const std::string &segs)
{
    return "{\"format\": \"sins-scenario/1\", \"name\": \"" + name + "\", \"rate_hz\": 1000, \"seed\": " +
           std::to_string(seed) + ",\n" + (temp.empty() ? "" : " \"temperature\": " + temp + ",\n") + kBoard +
           " \"segments\": [" + segs + "]}\n";
}

// Six faces cycled, 15 s each with 2 s moves, for about t seconds.
std::string six_cycled(double t)
{
    const char *f[6] = {"+z", "-z", "+x", "-x", "+y", "-y"};
    std::string s;
    int k = 0;
    for (double c = 0; c < t; c += 17.0, k++) {
        s += std::string(k ? ", " : "") + "{\"type\": \"static\", \"duration_s\": 15, \"move_s\": 2, \"face_up\": \"" +
             f[k % 6] + "\"}";
    }
    return s;
}

const std::string kSweepTemp = R"({"profile": "ramp", "start_c": -20, "end_c": 70, "ramp_s": 1200, "lag_s": [0, 3, 6, 9]})";
const std::string kWarmTemp = R"({"profile": "warmup", "start_c": -10, "end_c": 55, "tau_s": 120, "lag_s": [0, 5, 10, 20]})";

// The calibration at path without its thermal blocks (what the board had
// before the thermal calibration), or with a wrong model (every
// coefficient negated), written to out.
void base_of(const std::string &path, const std::string &out, bool wrong)
{
    sins_cal_t c{};
    char e[512];
    ASSERT_EQ(cal_json_load(path.c_str(), &c, e, sizeof e), 0) << e;
    for (cal_quad_t *q : {&c.accel, &c.gyro}) {
        if (!wrong) {
            q->has_thermal = false;
            continue;
        }
        for (int j = 0; j < 4; j++)
            for (int k = 0; k < 3; k++) {
                q->thermal.bias_poly[j][k] = -q->thermal.bias_poly[j][k];
                q->thermal.scale_poly[j][k] = -q->thermal.scale_poly[j][k];
            }
    }
    ASSERT_EQ(cal_json_save(out.c_str(), &c, nullptr, e, sizeof e), 0) << e;
}

// The largest error of a 10 s mean of sins-replay's output against a level
// board at rest (f = (0, 0, g), w = 0): mg and deg/s.
void mean_errors(const std::string &out_csv, double &mg, double &dps)
{
    std::ifstream f(out_csv);
    std::string line;
    std::getline(f, line);  // t_us,ax,ay,az,gx,gy,gz,ra,rg,flags
    double s[6] = {0};
    long n = 0;
    mg = dps = 0;
    while (std::getline(f, line)) {
        double v[6];
        ASSERT_EQ(std::sscanf(line.c_str(), "%*[^,],%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]), 6);
        for (int i = 0; i < 6; i++) s[i] += v[i];
        if (++n == 10000) {
            s[2] -= kG * double(n);
            for (int i = 0; i < 3; i++) mg = std::fmax(mg, std::fabs(s[i] / double(n)) / kG * 1e3);
            for (int i = 3; i < 6; i++) dps = std::fmax(dps, std::fabs(s[i] / double(n)) * 180.0 / kPi);
            for (double &x : s) x = 0;
            n = 0;
        }
    }
}

// sins-replay of RECORDING with calibration CAL, then its 10 s mean errors.
void replay_means(const std::string &cal, const std::string &rec, const std::string &out, double &mg, double &dps)
{
    const ToolRun r = run(SINS_REPLAY_BIN, "--cal " + cal + " " + rec + " -o " + out, out + ".run");
    ASSERT_EQ(r.rc, 0) << r.err;
    mean_errors(out, mg, dps);
}

struct Thermal : ::testing::Test {
    static std::string dir;
    static void SetUpTestSuite()
    {
        // one directory per process: ctest runs these tests at once
        dir = ::testing::TempDir() + "calib_thermal." + std::to_string(getpid());
        std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
        write(dir + "/sweep.json", scenario("sweep", 5, kSweepTemp, six_cycled(1200.0)));
        write(dir + "/warm.json", scenario("warm", 9, kWarmTemp, "{\"type\": \"static\", \"duration_s\": 400, \"face_up\": \"+z\"}"));
        ToolRun r = run(SINS_SIM_BIN, dir + "/sweep.json -o " + dir + "/sweep.csv --cal-out " + dir + "/truth.json",
                        dir + "/sim1");
        ASSERT_EQ(r.rc, 0) << r.err;
        r = run(SINS_SIM_BIN, dir + "/warm.json -o " + dir + "/warm.csv", dir + "/sim2");
        ASSERT_EQ(r.rc, 0) << r.err;
        base_of(dir + "/truth.json", dir + "/base.json", false);
        base_of(dir + "/truth.json", dir + "/wrong.json", true);
    }
    static void TearDownTestSuite() { std::system(("rm -rf " + dir).c_str()); }
};
std::string Thermal::dir;

}  // namespace

TEST_F(Thermal, SweepFitMeetsTheTargetsOnAnotherWarmup)
{
    for (const char *b : {"base", "wrong"}) {
        const std::string fit = dir + "/fit_" + b + ".json";
        // without --plot: the accuracy never depends on a plotting library
        ToolRun r = run(SINS_CALIB_BIN, dir + "/sweep.csv --method thermal --base " + dir + "/" + b + ".json -o " + fit,
                        dir + "/cal_" + b);
        ASSERT_EQ(r.rc, 0) << r.err << r.out;
        std::printf("%s", r.out.c_str());
        r = run(SINS_REPLAY_BIN, "--cal " + fit + " " + dir + "/warm.csv -o " + dir + "/out_fit.csv", dir + "/rep");
        ASSERT_EQ(r.rc, 0) << r.err;
        double mg, dps;
        mean_errors(dir + "/out_fit.csv", mg, dps);
        std::printf("base %s: fitted model on another warm-up: 10 s means within %.4f mg, %.5f deg/s\n", b, mg, dps);
        EXPECT_LE(mg, 0.5);
        EXPECT_LE(dps, 0.005);
        // the model against the truth over the sweep's range
        sins_cal_t t{}, f{};
        char e[512];
        ASSERT_EQ(cal_json_load((dir + "/truth.json").c_str(), &t, e, sizeof e), 0);
        ASSERT_EQ(cal_json_load(fit.c_str(), &f, e, sizeof e), 0);
        for (int q = 0; q < 2; q++) {
            const cal_thermal_t &tt = q ? t.gyro.thermal : t.accel.thermal;
            const cal_thermal_t &ft = q ? f.gyro.thermal : f.accel.thermal;
            EXPECT_NEAR(ft.t_min_c, -20.0, 0.5);
            EXPECT_NEAR(ft.t_max_c, 70.0, 0.5);
            for (int j = 0; j < 4; j++) {
                double eb = 0, es = 0;
                for (double T = -20; T <= 70; T += 1) {
                    double bt = 0, bf = 0, st = 0, sf = 0, p = T - 25.0, pk = p;
                    for (int k = 0; k < 3; k++, pk *= p) {
                        bt += tt.bias_poly[j][k] * pk;
                        bf += ft.bias_poly[j][k] * pk;
                        st += tt.scale_poly[j][k] * pk;
                        sf += ft.scale_poly[j][k] * pk;
                    }
                    eb = std::fmax(eb, std::fabs(bt - bf));
                    es = std::fmax(es, std::fabs(st - sf));
                }
                // 0.1 mg (0.41 counts) of accel bias, 20 ppm of scale; 0.001 deg/s of gyro bias
                EXPECT_LT(eb, q ? 0.0164 : 0.41) << "quad " << q << " sensor " << j;
                if (!q) {
                    EXPECT_LT(es, 20e-6) << "sensor " << j;
                }
                EXPECT_GT(ft.resid[j], 0.0);
                EXPECT_LT(ft.resid[j], q ? 0.1 : 0.5) << "block means: noise / sqrt(500)";
            }
        }
    }
    // the base alone on that warm-up: far off (what the test would miss)
    double mg, dps;
    replay_means(dir + "/base.json", dir + "/warm.csv", dir + "/out_base.csv", mg, dps);
    std::printf("the base without a model: %.3f mg, %.4f deg/s\n", mg, dps);
    EXPECT_GT(mg, 3.0);
    EXPECT_GT(dps, 0.1);
    // the plot, in a run of its own: its exit status checked here alone
    const ToolRun pr = run(SINS_CALIB_BIN, dir + "/sweep.csv --method thermal --base " + dir + "/base.json -o " + dir +
                                               "/fit_plot.json --plot " + dir + "/plot",
                           dir + "/cal_plot");
    EXPECT_EQ(pr.rc, 0) << "--plot: " << pr.err;
    // the plot's data
    const std::string csv = slurp(dir + "/plot/thermal_fit.csv");
    EXPECT_EQ(csv.rfind("sensor,temp_c,bias_change_counts,fit_counts,scale_change,scale_fit\n", 0), 0u);
    EXPECT_NE(csv.find("\ngyro.0,"), std::string::npos);
    // the scale's data where it was fitted (accel, six poses), none for the gyros;
    // the scale change shown by the blocks follows the fit (the truth's ~50 ppm/C)
    std::istringstream rows(csv);
    std::string line;
    std::getline(rows, line);
    long scale_rows = 0, gyro_scale = 0;
    double se = 0, sf = 0;
    while (std::getline(rows, line)) {
        char name[16];
        double t, bd, bf, sd, sfit;
        const int n = std::sscanf(line.c_str(), "%15[^,],%lf,%lf,%lf,%lf,%lf", name, &t, &bd, &bf, &sd, &sfit);
        ASSERT_GE(n, 4) << line;
        if (n == 6) {
            scale_rows++;
            gyro_scale += name[0] == 'g';
            se += (sd - sfit) * (sd - sfit);
            sf += sfit * sfit;
        }
    }
    EXPECT_GT(scale_rows, 1000);
    EXPECT_EQ(gyro_scale, 0);
    EXPECT_LT(std::sqrt(se / double(scale_rows)), 0.5 * std::sqrt(sf / double(scale_rows))) << "data follow the fit";
    // one PNG per triad: bias and scale against temperature, data and fit
    for (const char *t : {"accel", "gyro"}) {
        const std::string png = slurp(dir + "/plot/thermal_" + t + ".png");
        EXPECT_GT(png.size(), 20000u) << t;
        EXPECT_EQ(png.rfind("\x89PNG\r\n\x1a\n", 0), 0u) << t;
    }
}

// --plot DIR that cannot be a directory: a clear error, exit 2, nothing written.
TEST_F(Thermal, PlotIntoABadDirectoryIsRefused)
{
    write(dir + "/not_a_dir", "x\n");
    struct B {
        std::string d, why;
    } bad[] = {{dir + "/not_a_dir", dir + "/not_a_dir: --plot: not a directory"},
               {dir + "/no/such/parent", dir + "/no/such/parent: --plot: cannot create the directory: No such file"}};
    for (const B &b : bad) {
        const std::string fit = dir + "/fit_badplot.json";
        ToolRun r = run(SINS_CALIB_BIN, dir + "/sweep.csv --method thermal --base " + dir + "/base.json -o " + fit +
                                            " --plot " + b.d,
                        dir + "/badplot");
        EXPECT_EQ(r.rc, 2) << r.err;
        EXPECT_NE(r.err.find(b.why), std::string::npos) << r.err;
        EXPECT_NE(access(fit.c_str(), F_OK), 0) << "no output on a refusal";
    }
}

// One pose during a warm-up: the scale cannot be told from the bias: bias
// only, said in the report and on stdout; the fit still meets the target
// on the same pose.
TEST_F(Thermal, OnePoseFitsBiasOnlyAndSaysSo)
{
    const std::string fit = dir + "/fit_one.json";
    ToolRun r = run(SINS_CALIB_BIN, dir + "/warm.csv --method thermal --base " + dir + "/base.json -o " + fit,
                    dir + "/one");
    ASSERT_EQ(r.rc, 0) << r.err << r.out;
    EXPECT_NE(r.out.find("accel.x bias"), std::string::npos);
    EXPECT_NE(r.out.find("warning: accel.x: bias only: the poses do not show this sensor gravity both ways"),
              std::string::npos)
        << r.out;
    json_error_t je;
    json_t *root = json_load_file(fit.c_str(), 0, &je);
    ASSERT_NE(root, nullptr);
    json_t *sens = json_object_get(json_object_get(root, "report"), "sensors");
    ASSERT_EQ(json_array_size(sens), 8u);
    for (size_t k = 0; k < 8; k++) EXPECT_FALSE(json_is_true(json_object_get(json_array_get(sens, k), "scale_fitted")));
    json_decref(root);
    sins_cal_t f{};
    char e[512];
    ASSERT_EQ(cal_json_load(fit.c_str(), &f, e, sizeof e), 0);
    for (int j = 0; j < 4; j++) EXPECT_EQ(f.accel.thermal.scale_deg[j], 0);
    r = run(SINS_REPLAY_BIN, "--cal " + fit + " " + dir + "/warm.csv -o " + dir + "/out_one.csv", dir + "/rep1");
    ASSERT_EQ(r.rc, 0) << r.err;
    double mg, dps;
    mean_errors(dir + "/out_one.csv", mg, dps);
    EXPECT_LE(mg, 0.5);
    EXPECT_LE(dps, 0.005);
}

// Bad input: exit 2, the file and the reason, no output written.
TEST_F(Thermal, RefusesWhatCannotBeFittedWithTheReason)
{
    const std::string out = dir + "/refused.json";
    // no temperature column: a recording from a scenario without a
    // temperature (and so without thermal coefficients)
    write(dir + "/notemp.json", "{\"format\": \"sins-scenario/1\", \"rate_hz\": 1000, \"segments\": "
                                "[{\"type\": \"static\", \"duration_s\": 30, \"face_up\": \"+z\"}]}");
    ToolRun r = run(SINS_SIM_BIN, dir + "/notemp.json -o " + dir + "/notemp.csv", dir + "/simn");
    ASSERT_EQ(r.rc, 0) << r.err;
    r = run(SINS_CALIB_BIN, dir + "/notemp.csv --method thermal --base " + dir + "/base.json -o " + out, dir + "/r1");
    EXPECT_EQ(r.rc, 2);
    EXPECT_EQ(r.err, dir + "/notemp.csv: no temperature column temp_x (a thermal calibration needs the temperature "
                           "of every sensor site)\n");
    // a range too narrow for the degree: 20 -> 32 C, degree 3 refused, 1 fitted
    write(dir + "/narrow.json",
          scenario("narrow", 2, R"({"profile": "ramp", "start_c": 20, "end_c": 32, "ramp_s": 100})",
                   "{\"type\": \"static\", \"duration_s\": 100, \"face_up\": \"+z\"}"));
    r = run(SINS_SIM_BIN, dir + "/narrow.json -o " + dir + "/narrow.csv", dir + "/sim3");
    ASSERT_EQ(r.rc, 0) << r.err;
    r = run(SINS_CALIB_BIN, dir + "/narrow.csv --method thermal --base " + dir + "/base.json -o " + out, dir + "/r2");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find(dir + "/narrow.csv: the still poses cover 11.9 C at temp_x"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("too narrow for degree 3 (at least 30 C; lower --degree)"), std::string::npos) << r.err;
    r = run(SINS_CALIB_BIN, dir + "/narrow.csv --method thermal --degree 1 --base " + dir + "/base.json -o " + out,
            dir + "/r3");
    EXPECT_EQ(r.rc, 0) << r.err;
    std::remove(out.c_str());
    // usage: no --base, a bad degree, --base without the method
    r = run(SINS_CALIB_BIN, dir + "/narrow.csv --method thermal -o " + out, dir + "/r4");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("--method thermal needs --base CAL.json"), std::string::npos) << r.err;
    r = run(SINS_CALIB_BIN, dir + "/narrow.csv --method thermal --degree 4 --base " + dir + "/base.json -o " + out,
            dir + "/r5");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("--degree '4': must be 1, 2 or 3"), std::string::npos) << r.err;
    r = run(SINS_CALIB_BIN, dir + "/narrow.csv --base " + dir + "/base.json -o " + out, dir + "/r6");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("options of --method thermal"), std::string::npos) << r.err;
    // a base that cannot be read: its own error line
    write(dir + "/bad_base.json", "{\"format\": \"sins-cal/1\",\n \"g_mps2\": \"x\"}\n");
    r = run(SINS_CALIB_BIN, dir + "/narrow.csv --method thermal --degree 1 --base " + dir + "/bad_base.json -o " + out,
            dir + "/r7");
    EXPECT_EQ(r.rc, 2);
    EXPECT_EQ(r.err.rfind(dir + "/bad_base.json:", 0), 0u) << r.err;
    // a sweep that does not exist
    r = run(SINS_CALIB_BIN, dir + "/none.csv --method thermal --base " + dir + "/base.json -o " + out, dir + "/r8");
    EXPECT_EQ(r.rc, 2);
    EXPECT_EQ(r.err.rfind(dir + "/none.csv: ", 0), 0u) << r.err;
    std::ifstream f(out);
    EXPECT_FALSE(f.good()) << "nothing written on a refusal";
}

// A recording with temperature columns and a calibration without a thermal
// model: the same bytes out as the same recording without the columns.
TEST_F(Thermal, TemperatureColumnsWithoutAModelChangeNoByte)
{
    std::ifstream in(dir + "/warm.csv");
    std::ofstream out(dir + "/warm_nocol.csv");
    std::string line;
    long rows = 0;
    while (std::getline(in, line)) {
        if (!line.empty() && line[0] != '#') {  // drop the last four columns
            for (int k = 0; k < 4; k++) line.erase(line.rfind(','));
            rows++;
        }
        out << line << "\n";
    }
    out.close();
    ASSERT_GT(rows, 1000);
    ASSERT_EQ(slurp(dir + "/warm_nocol.csv").find("temp_"), std::string::npos);
    ToolRun a = run(SINS_REPLAY_BIN, "--cal " + dir + "/base.json " + dir + "/warm.csv -o " + dir + "/o_col.csv", dir + "/ra");
    ToolRun b = run(SINS_REPLAY_BIN, "--cal " + dir + "/base.json " + dir + "/warm_nocol.csv -o " + dir + "/o_nocol.csv",
                    dir + "/rb");
    ASSERT_EQ(a.rc, 0) << a.err;
    ASSERT_EQ(b.rc, 0) << b.err;
    const std::string x = slurp(dir + "/o_col.csv"), y = slurp(dir + "/o_nocol.csv");
    EXPECT_GT(x.size(), 100000u);
    EXPECT_TRUE(x == y) << "outputs differ";
    // and with the model the columns do change them (the check can fail)
    ToolRun c = run(SINS_REPLAY_BIN, "--cal " + dir + "/truth.json " + dir + "/warm.csv -o " + dir + "/o_th.csv", dir + "/rc");
    ASSERT_EQ(c.rc, 0) << c.err;
    EXPECT_FALSE(slurp(dir + "/o_th.csv") == x);
}

// Issue 11's first target: the exact thermal model (the truth's) in the
// calibration, the board at rest warming from -10 C to +55 C: every 10 s
// mean of the output within 0.3 mg and 0.003 deg/s of the truth; the same
// calibration without its model is far off (about 4.5 mg and 0.15 deg/s by
// the issue's estimate), so the check can fail.
TEST_F(Thermal, ExactModelOnTheWarmingBoardAtRestMeetsTheTarget)
{
    double mg, dps, mg0, dps0;
    replay_means(dir + "/truth.json", dir + "/warm.csv", dir + "/o_exact.csv", mg, dps);
    std::printf("exact model, -10 C to +55 C at rest: 10 s means within %.4f mg, %.5f deg/s\n", mg, dps);
    EXPECT_LE(mg, 0.3);
    EXPECT_LE(dps, 0.003);
    replay_means(dir + "/base.json", dir + "/warm.csv", dir + "/o_nomodel.csv", mg0, dps0);
    std::printf("without the model: %.3f mg, %.4f deg/s\n", mg0, dps0);
    EXPECT_GT(mg0, 10.0 * mg);
    EXPECT_GT(dps0, 10.0 * dps);
}

// Parity-alarm episodes (rising edges of flag 0 or 1) and isolated samples
// in sins-replay's OUT.csv; the first row at or after t0 with the parity
// flag of quad q (-1: none), as a sample offset.
struct Alarms {
    int episodes = 0;
    long isolated = 0, rows = 0, first = -1;
};
Alarms alarms(const std::string &out_csv, uint64_t t0_us = UINT64_MAX, int quad = 0)
{
    std::ifstream f(out_csv);
    std::string line;
    std::getline(f, line);
    Alarms a;
    bool prev = false;
    long after = 0;
    while (std::getline(f, line)) {
        const size_t c = line.rfind(',');
        const unsigned long fl = std::stoul(line.substr(c + 1), nullptr, 16);
        const uint64_t t = std::stoull(line.substr(0, line.find(',')));
        const bool p = (fl & 3u) != 0;
        a.episodes += p && !prev;
        prev = p;
        a.isolated += (fl & 0xFF0u) != 0;
        a.rows++;
        if (t >= t0_us) {
            if (a.first < 0 && (fl & (1u << quad)) != 0) a.first = after;
            after++;
        }
    }
    return a;
}

// Bias steps on the warming flight (temp: the scenario's temperature and
// what follows it), each in its own recording through sins-replay with the
// model fit: flagged (its quad's parity bit) within its samples.
struct StepFault {
    const char *sensor;
    double counts;
    double t;
    int quad;
    long within;
};
template <size_t N>
void steps_found(const std::string &fit, int seed, const std::string &temp, const StepFault (&fs)[N],
                 const char *tag)
{
    const std::string &dir = Thermal::dir;
    for (const StepFault &x : fs) {
        const std::string fj = "{\"type\": \"flight\", \"duration_s\": " + std::to_string(x.t + 5) +
                               "}], \"faults\": [{\"sensor\": \"" + x.sensor +
                               "\", \"kind\": \"bias_step\", \"t_s\": " + std::to_string(x.t) +
                               ", \"value\": " + std::to_string(x.counts) + "}";
        write(dir + "/ff.json", scenario("fault", seed, temp, fj));
        ToolRun r = run(SINS_SIM_BIN, dir + "/ff.json -o " + dir + "/ff.csv", dir + "/sff");
        ASSERT_EQ(r.rc, 0) << r.err;
        r = run(SINS_REPLAY_BIN, "--cal " + fit + " " + dir + "/ff.csv -o " + dir + "/off.csv", dir + "/rff");
        ASSERT_EQ(r.rc, 0) << r.err;
        const Alarms c = alarms(dir + "/off.csv", uint64_t(x.t * 1e6), x.quad);
        std::printf("%s%s step of %.1f counts at %.0f s: flagged after %ld samples\n", tag, x.sensor, x.counts, x.t,
                    c.first);
        EXPECT_GE(c.first, 0) << x.sensor;
        EXPECT_LE(c.first, x.within) << x.sensor;
    }
}

// The target flight: 1000 s at 1 kHz, warming -10 -> +55 C while flying,
// with the model FITTED by sins-calib from the sweep: at most one alarm
// episode, no isolation; without the model: alarms all along. Faults on
// that board: a 25-sigma step flagged on its first sample, a 2-sigma step
// within 200 samples.
TEST_F(Thermal, WarmingFlightWithTheFittedModelHolds)
{
    const std::string fit = dir + "/fit_flight.json";
    ToolRun r = run(SINS_CALIB_BIN, dir + "/sweep.csv --method thermal --base " + dir + "/base.json -o " + fit, dir + "/cf");
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string temp = R"({"profile": "warmup", "start_c": -10, "end_c": 55, "tau_s": 250, "lag_s": [0, 10, 20, 40]})";
    write(dir + "/flight.json", scenario("flight", 11, temp, "{\"type\": \"flight\", \"duration_s\": 1000}"));
    r = run(SINS_SIM_BIN, dir + "/flight.json -o " + dir + "/flight.csv", dir + "/sf");
    ASSERT_EQ(r.rc, 0) << r.err;
    r = run(SINS_REPLAY_BIN, "--cal " + fit + " " + dir + "/flight.csv -o " + dir + "/of.csv", dir + "/rf");
    ASSERT_EQ(r.rc, 0) << r.err;
    const Alarms a = alarms(dir + "/of.csv");
    r = run(SINS_REPLAY_BIN, "--cal " + dir + "/base.json " + dir + "/flight.csv -o " + dir + "/ob.csv", dir + "/rb");
    ASSERT_EQ(r.rc, 0) << r.err;
    const Alarms b = alarms(dir + "/ob.csv");
    std::printf("1000 s warming flight: fitted model %d episodes, %ld isolated samples; base alone %d episodes\n",
                a.episodes, a.isolated, b.episodes);
    EXPECT_EQ(a.rows, 1000000);
    EXPECT_LE(a.episodes, 1);
    EXPECT_EQ(a.isolated, 0);
    EXPECT_GT(b.episodes, 5) << "the drift must matter without the model";
    // faults: accel.y 25 sigma (4.5 counts noise: 113 counts) at 400 s, gyro.x 2 sigma at 700 s
    const StepFault fs[] = {{"accel.y", 25 * 4.5, 400.0, 0, 0}, {"gyro.z", 25 * 0.75, 500.0, 1, 0},
                            {"accel.x", -2 * 4.5, 600.0, 0, 200}, {"gyro.x", 2 * 0.75, 700.0, 1, 200}};
    steps_found(fit, 11, temp, fs, "");
}

// Issue 11's flight target again, on a vibrating board (sins-sim's world,
// docs/scenario.md "Vibration"): the same 1000 s warming flight with an
// engine of 6000 -> 6600 rpm (0.1 g and 0.5 deg/s at the fundamental, half
// that at the second order) and broadband 20-400 Hz (0.03 g, 0.2 deg/s rms
// per axis), the chips synchronised, equal anti-alias delays (0.5 ms accel,
// 0.3 ms gyro), with the model fitted from the sweep: at most one alarm
// episode, no isolation; a 25-sigma step flagged on its first sample, a
// 2-sigma step within 200 samples. With chip B on its own clock (20 ppm, 0.2
// ms at the start) the same flight shows what an unsynchronised design
// costs: many episodes in 300 s (asserted: the skew must matter, or the
// synchronised case proves nothing about it). The faults at 300-450 s (the
// sites at 30-45 C), not 400-700 s as on the calm flight: the test's time.
TEST_F(Thermal, VibratingWarmingFlightWithTheFittedModelHolds)
{
    const std::string fit = dir + "/fit_vib.json";
    ToolRun r = run(SINS_CALIB_BIN, dir + "/sweep.csv --method thermal --base " + dir + "/base.json -o " + fit, dir + "/cv");
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string temp = R"({"profile": "warmup", "start_c": -10, "end_c": 55, "tau_s": 250, "lag_s": [0, 10, 20, 40]},
 "vibration": {"rpm": 6000, "rpm_end": 6600, "rpm_ramp_s": 1000, "harmonics": [
   {"order": 1, "accel_g": [0.05, 0.05, 0.1], "rate_dps": [0.5, 0.5, 0.3]},
   {"order": 2, "accel_g": [0.02, 0.02, 0.05], "rate_dps": [0.2, 0.2, 0.2], "phase_deg": 40}],
  "broadband": {"band_hz": [20, 400], "accel_g_rms": [0.03, 0.03, 0.03], "rate_dps_rms": [0.2, 0.2, 0.2]}})";
    const std::string sync = R"(, "sampling": {"accel_delay_s": 0.0005, "gyro_delay_s": 0.0003})";
    const std::string unsync = R"(, "sampling": {"accel_delay_s": 0.0005, "gyro_delay_s": 0.0003, "chip_b_sync": false,
     "chip_b_skew_s": 0.0002, "chip_b_drift_ppm": 20})";
    long episodes[2] = {0, 0};
    for (int u = 0; u < 2; u++) {
        // the unsynchronised case: 300 s show it (and keep the test's time down)
        write(dir + "/vflight.json", scenario("vflight", 12, temp + (u ? unsync : sync),
                                             u ? "{\"type\": \"flight\", \"duration_s\": 300}"
                                               : "{\"type\": \"flight\", \"duration_s\": 1000}"));
        r = run(SINS_SIM_BIN, dir + "/vflight.json -o " + dir + "/vflight.csv", dir + "/sv");
        ASSERT_EQ(r.rc, 0) << r.err;
        r = run(SINS_REPLAY_BIN, "--cal " + fit + " " + dir + "/vflight.csv -o " + dir + "/ov.csv", dir + "/rv");
        ASSERT_EQ(r.rc, 0) << r.err;
        const Alarms a = alarms(dir + "/ov.csv");
        std::printf("1000 s vibrating warming flight, chips %s: fitted model %d episodes, %ld isolated samples\n",
                    u ? "unsynchronised" : "synchronised", a.episodes, a.isolated);
        EXPECT_EQ(a.rows, u ? 300000 : 1000000);
        episodes[u] = a.episodes;
        if (u == 0) {
            EXPECT_LE(a.episodes, 1);
            EXPECT_EQ(a.isolated, 0);
        }
    }
    EXPECT_GT(episodes[1], 5) << "the skew under vibration must matter";
    const StepFault fs[] = {{"accel.y", 25 * 4.5, 300.0, 0, 0}, {"gyro.z", 25 * 0.75, 350.0, 1, 0},
                            {"accel.x", -2 * 4.5, 400.0, 0, 200}, {"gyro.x", 2 * 0.75, 450.0, 1, 200}};
    steps_found(fit, 12, temp + sync, fs, "vibrating: ");
}
