// The thermal compensation (sins/therm.h) against the model in double
// precision: random quads and thermal models (the tests' one sensor model),
// random site temperatures over the model's range, every coefficient set
// the FDI can choose (normal and each reconfiguration); the missing and
// out-of-range temperatures and their flag; the admission's refusals (the
// compensated scale, the Q formats, the range) with the field; the cost
// structure (one update per THERM_PERIOD).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "sensor_model.hpp"

extern "C" {
#include "sins/admit.h"
#include "sins/cal.h"
#include "sins/flags.h"
#include "sins/pipeline.h"
#include "sins/therm.h"
#include "sins/therm_cal.h"
}

namespace {

constexpr double kG = SINS_G_DEFAULT;

// A thermal model of the ICM-42688 class and a few times beyond it: bias up
// to ~1 count/C with curvature, scale up to ~100 ppm/C with curvature.
cal_thermal_t random_model(std::mt19937_64 &rng, double bias_scale)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    cal_thermal_t t{};
    t.t_ref_c = 25.0 + 15.0 * u(rng);
    t.t_min_c = -40.0;
    t.t_max_c = 85.0;
    for (int j = 0; j < 4; j++) {
        t.bias_deg[j] = 3;
        t.scale_deg[j] = 3;
        t.bias_poly[j][0] = bias_scale * u(rng);
        t.bias_poly[j][1] = bias_scale * 0.01 * u(rng);
        t.bias_poly[j][2] = bias_scale * 1e-4 * u(rng);
        t.scale_poly[j][0] = 1e-4 * u(rng);
        t.scale_poly[j][1] = 1e-6 * u(rng);
        t.scale_poly[j][2] = 1e-8 * u(rng);
        t.resid[j] = 0.0;
    }
    return t;
}

double poly(const double c[3], int deg, double dt)
{
    double v = 0.0, p = dt;
    for (int k = 0; k < deg; k++) {
        v += c[k] * p;
        p *= dt;
    }
    return v;
}

struct Rig {
    sins_cal_t cal{};
    cal_board_t board{};
    pipe_cfg_t pc{};
    pipe_state_t ps{};
    std::mt19937_64 rng;

    Rig(uint64_t seed, double lsb_g, double lsb_dps, int32_t fs) : rng(seed)
    {
        EXPECT_EQ(cal_board_init(&board, 1000, lsb_g, lsb_dps, kG, fs, fs, 15u, 15u), 0);
        cal.g_mps2 = kG;
        cal.has_accel = cal.has_gyro = true;
        for (int q = 0; q < 2; q++) {
            const double s = q == 0 ? board.accel.scale_nom : board.gyro.scale_nom;
            cal_quad_t &c = q == 0 ? cal.accel : cal.gyro;
            c = sensor_model::random_quad(rng, s, 0.05 * fs, 0.02, 0.05).to_cal();
            c.has_noise = true;
            for (double &n : c.noise) n = 3.0;
            c.has_thermal = true;
            c.thermal = random_model(rng, fs > 40000 ? 2.0 : 1.0);
        }
    }
    int32_t load()
    {
        const int32_t rc = cal_admit(&cal, &board, nullptr);
        return rc < 0 ? rc : pipe_build(&cal, &board, &pc, &ps);
    }
};

// The double-precision model of a coefficient set fed with the compensated
// counts m'_j = (m_j - b_j(T)) / (1 + P_sj) + b_j: out_i = o_i + sum c_ij m'_j
// with the set's own (quantised) c and o.
double expect_row(const quad_coef_t &set, int i, const cal_quad_t &q, const double T[4], bool temp,
                  const int32_t m[4], uint32_t frac)
{
    const int n = int(set.shift + frac);
    double acc = std::ldexp(double(set.o[i] - (int64_t(1) << 62) - (int64_t(1) << (set.shift - 1))), -n);
    for (int j = 0; j < 4; j++) {
        const double dt = temp ? T[j] - q.thermal.t_ref_c : 0.0;
        const double pb = poly(q.thermal.bias_poly[j], q.thermal.bias_deg[j], dt);
        const double pss = poly(q.thermal.scale_poly[j], q.thermal.scale_deg[j], dt);
        const double mc = (m[j] - (q.bias[j] + pb)) / (1.0 + pss) + q.bias[j];
        acc += std::ldexp(double(set.c[i][j]), -n) * mc;
    }
    return acc;
}

// One sample at site temperatures T (cdeg = round(100 T)) with the update
// forced on it; returns the outputs and checks them against expect_row for
// the set the FDI chose.
void check_sample(Rig &r, const double T[4], bool temp, const int32_t ma[4], const int32_t mg[4],
                  double &emax_a, double &emax_g)
{
    pipe_in_t in{};
    for (int j = 0; j < 4; j++) {
        in.raw_a[j] = ma[j];
        in.raw_g[j] = mg[j];
        in.temp_cdeg[j] = int32_t(std::lround(T[j] * 100.0));
    }
    in.temp_ok = temp ? 15u : 0u;
    r.ps.therm.left = 0; // the update on this very sample
    sins_output_t out{};
    const quad_coef_t *sa = fdi_coef(&r.pc.fdi, &r.ps.fdi, FDI_ACCEL, &r.pc.accel);
    const quad_coef_t *sg = fdi_coef(&r.pc.fdi, &r.ps.fdi, FDI_GYRO, &r.pc.gyro);
    pipe_step(&r.pc, &r.ps, &in, &out);
    double Tq[4];
    for (int j = 0; j < 4; j++) Tq[j] = in.temp_cdeg[j] / 100.0;
    for (int i = 0; i < 4; i++) {
        const double ea = expect_row(*sa, i, r.cal.accel, Tq, temp, ma, SINS_ACCEL_FRAC);
        const double eg = expect_row(*sg, i, r.cal.gyro, Tq, temp, mg, SINS_GYRO_FRAC);
        const double ga = std::ldexp(double(i < 3 ? out.accel_q11_20[i] : out.ra_q11_20), -20);
        const double gg = std::ldexp(double(i < 3 ? out.gyro_q10_21[i] : out.rg_q10_21), -21);
        emax_a = std::fmax(emax_a, std::fabs(ga - ea));
        emax_g = std::fmax(emax_g, std::fabs(gg - eg));
    }
}

void counts_at(Rig &r, const double T[4], const Eigen::Vector3d &f, const Eigen::Vector3d &w, int32_t ma[4],
               int32_t mg[4])
{
    for (int q = 0; q < 2; q++) {
        const cal_quad_t &c = q == 0 ? r.cal.accel : r.cal.gyro;
        for (int j = 0; j < 4; j++) {
            const double dt = T[j] - c.thermal.t_ref_c;
            const double s = c.scale[j] * (1.0 + poly(c.thermal.scale_poly[j], c.thermal.scale_deg[j], dt));
            const double b = c.bias[j] + poly(c.thermal.bias_poly[j], c.thermal.bias_deg[j], dt);
            const double v = s * sensor_model::axis(c, j).dot(q == 0 ? f : w) + b;
            (q == 0 ? ma : mg)[j] = sensor_model::quantise(v, q == 0 ? r.board.accel.fs_counts : r.board.gyro.fs_counts);
        }
    }
}

} // namespace

// The compensated outputs equal the model's (double) within the fixed-point
// bound: every set (normal, each reconfiguration), both sensor modes, random
// temperatures in the range, random forces and rates. Bounds: 1e-5 m/s^2
// and 1e-6 rad/s (the quads' own, docs/fixed-point.md), measured well below.
TEST(Therm, CompensationMatchesTheModelForEverySet)
{
    struct M {
        double lg, ld;
        int32_t fs;
    } modes[] = {{4096.0, 16.4, 32767}, {8192.0, 131.0, 524287}};
    double ea = 0, eg = 0;
    long n = 0;
    for (const M &md : modes) {
        for (uint64_t seed = 1; seed <= 20; seed++) {
            Rig r(seed, md.lg, md.ld, md.fs);
            ASSERT_EQ(r.load(), 0) << "seed " << seed;
            ASSERT_TRUE(r.pc.therm.on);
            std::uniform_real_distribution<double> u(-1.0, 1.0), ut(-40.0, 85.0);
            for (int set = -1; set < 4; set++) {
                // choose the set as the FDI would: isolate sensor `set`
                r.ps.fdi.q[FDI_ACCEL].iso = set < 0 ? FDI_NONE : uint8_t(set);
                r.ps.fdi.q[FDI_GYRO].iso = set < 0 ? FDI_NONE : uint8_t(set);
                for (int k = 0; k < 500; k++) {
                    double T[4];
                    for (double &t : T) t = ut(r.rng);
                    const Eigen::Vector3d f = Eigen::Vector3d(u(r.rng), u(r.rng), u(r.rng)) * 3.0 * kG;
                    const Eigen::Vector3d w = Eigen::Vector3d(u(r.rng), u(r.rng), u(r.rng)) * 5.0;
                    int32_t ma[4], mg[4];
                    counts_at(r, T, f, w, ma, mg);
                    check_sample(r, T, true, ma, mg, ea, eg);
                    n++;
                }
            }
        }
    }
    std::printf("%ld samples: max error accel %.3g m/s^2, gyro %.3g rad/s\n", n, ea, eg);
    EXPECT_LT(ea, 1e-5);
    EXPECT_LT(eg, 1e-6);
}

// A recording without a site's temperature: that site at t_ref_c, flagged
// (bit 30) on every sample until a temperature comes; out of the model's
// range: clamped to it, flagged.
TEST(Therm, MissingOrOutOfRangeTemperatureIsCompensatedAtTrefOrClampedAndFlagged)
{
    Rig r(7, 4096.0, 16.4, 32767);
    r.cal.accel.thermal.t_min_c = -20.0;
    r.cal.accel.thermal.t_max_c = 70.0;
    r.cal.gyro.thermal.t_min_c = -20.0;
    r.cal.gyro.thermal.t_max_c = 70.0;
    ASSERT_EQ(r.load(), 0);
    const double Tref[4] = {r.cal.accel.thermal.t_ref_c, r.cal.accel.thermal.t_ref_c, r.cal.accel.thermal.t_ref_c,
                            r.cal.accel.thermal.t_ref_c};
    int32_t ma[4] = {100, -200, 4200, 2500}, mg[4] = {10, -20, 30, 5};
    double ea = 0, eg = 0;
    // no temperature at all: the accel quad exactly at its t_ref
    pipe_in_t in{};
    std::memcpy(in.raw_a, ma, sizeof ma);
    std::memcpy(in.raw_g, mg, sizeof mg);
    sins_output_t out{};
    pipe_step(&r.pc, &r.ps, &in, &out);
    EXPECT_NE(out.flags & SINS_F_THERM_DEGRADED, 0u);
    for (int k = 1; k < int(THERM_PERIOD); k++) {
        pipe_step(&r.pc, &r.ps, &in, &out);
        ASSERT_NE(out.flags & SINS_F_THERM_DEGRADED, 0u) << "held until the next update";
    }
    // compare with the expectation at t_ref (temp false: dT = 0)
    check_sample(r, Tref, false, ma, mg, ea, eg);
    EXPECT_LT(ea, 1e-5);
    EXPECT_LT(eg, 1e-6);
    // temperatures inside the range: no flag
    in.temp_ok = 15u;
    for (int j = 0; j < 4; j++) in.temp_cdeg[j] = 3000;
    r.ps.therm.left = 0;
    pipe_step(&r.pc, &r.ps, &in, &out);
    EXPECT_EQ(out.flags & SINS_F_THERM_DEGRADED, 0u);
    // one site at 80 C (beyond 70): clamped to 70, flagged
    in.temp_cdeg[2] = 8000;
    r.ps.therm.left = 0;
    pipe_step(&r.pc, &r.ps, &in, &out);
    EXPECT_NE(out.flags & SINS_F_THERM_DEGRADED, 0u);
    EXPECT_EQ(r.ps.therm.t_cdeg[2], 7000);
    const sins_output_t clamped = out;
    in.temp_cdeg[2] = 7000;
    r.ps.therm.left = 0;
    pipe_step(&r.pc, &r.ps, &in, &out);
    EXPECT_EQ(out.accel_q11_20[2], clamped.accel_q11_20[2]) << "80 C is compensated as 70 C";
}

// One update per THERM_PERIOD samples: between updates the temperatures are
// not read (pipe_temp_due false), the compensation holds.
TEST(Therm, UpdatesOncePerPeriod)
{
    Rig r(3, 4096.0, 16.4, 32767);
    ASSERT_EQ(r.load(), 0);
    pipe_in_t in{};
    in.temp_ok = 15u;
    int due = 0;
    sins_output_t out{};
    for (int k = 0; k < 10 * int(THERM_PERIOD); k++) {
        const bool d = pipe_temp_due(&r.pc, &r.ps);
        due += d;
        for (int j = 0; j < 4; j++) in.temp_cdeg[j] = 2000 + k; // warming 0.01 C per sample
        pipe_step(&r.pc, &r.ps, &in, &out);
        if (d) {
            EXPECT_EQ(r.ps.therm.t_cdeg[0], 2000 + k);
        } else {
            EXPECT_LT(r.ps.therm.t_cdeg[0], 2000 + k);
        }
    }
    EXPECT_EQ(due, 10);
    // without a thermal model: never due, nothing compensated
    r.cal.accel.has_thermal = r.cal.gyro.has_thermal = false;
    ASSERT_EQ(r.load(), 0);
    EXPECT_FALSE(r.pc.therm.on);
    EXPECT_FALSE(pipe_temp_due(&r.pc, &r.ps));
}

// The admission judges the model over its range: a scale that could reach
// zero (|P_s| > 1/16), a bias change beyond 2^21 counts, a coefficient
// outside its Q format, an empty or out-of-bounds range, a negative fit
// residual: refused with "thermal" and the sensor; a model fine over a
// narrow range but not over a wide one: refused only with the wide one.
TEST(Therm, AdmissionJudgesTheModelOverItsRange)
{
    Rig base(11, 4096.0, 16.4, 32767);
    ASSERT_EQ(base.load(), 0);
    struct Case {
        const char *what;
        void (*edit)(cal_thermal_t &);
        int32_t err;
        int32_t index;
    } cases[] = {
        {"scale -7 % at the cold end", [](cal_thermal_t &t) { t.scale_poly[1][0] = 0.07 / 65.0; t.scale_deg[1] = 1; t.scale_poly[1][1] = t.scale_poly[1][2] = 0; }, -SINS_ECAL_THERMAL, 1},
        {"bias change beyond 2^21 counts", [](cal_thermal_t &t) { t.bias_poly[2][2] = 20.0; }, -SINS_ECAL_THERMAL, 2},
        {"coefficient beyond its Q format", [](cal_thermal_t &t) { t.bias_poly[0][2] = 1e6; }, -SINS_ECAL_FIXED, 0},
        {"empty range", [](cal_thermal_t &t) { t.t_min_c = 30.0; t.t_max_c = 30.0; }, -SINS_ECAL_THERMAL, -1},
        {"range beyond 125 C", [](cal_thermal_t &t) { t.t_max_c = 130.0; }, -SINS_ECAL_THERMAL, -1},
        {"NaN range", [](cal_thermal_t &t) { t.t_min_c = NAN; }, -SINS_ECAL_THERMAL, -1},
        {"negative fit residual", [](cal_thermal_t &t) { t.resid[3] = -0.1; }, -SINS_ECAL_THERMAL, 3},
        {"t_ref beyond 125 C", [](cal_thermal_t &t) { t.t_ref_c = 200.0; }, -SINS_ECAL_THERMAL, -1},
    };
    for (const Case &c : cases) {
        Rig r(11, 4096.0, 16.4, 32767);
        c.edit(r.cal.gyro.thermal);
        cal_where_t w{};
        EXPECT_EQ(cal_admit(&r.cal, &r.board, &w), c.err) << c.what;
        EXPECT_STREQ(w.triad, "gyro") << c.what;
        EXPECT_STREQ(w.field, "thermal") << c.what;
        EXPECT_EQ(w.index, c.index) << c.what;
    }
    // 0.3 %/C of scale: fine within +-10 C of t_ref, refused over -40..85
    Rig r(11, 4096.0, 16.4, 32767);
    cal_thermal_t &t = r.cal.accel.thermal;
    t.t_ref_c = 25.0;
    t.scale_deg[0] = 1;
    t.scale_poly[0][0] = 3e-3;
    t.t_min_c = 15.0;
    t.t_max_c = 35.0;
    EXPECT_EQ(cal_admit(&r.cal, &r.board, nullptr), 0);
    t.t_min_c = -40.0;
    t.t_max_c = 85.0;
    EXPECT_EQ(cal_admit(&r.cal, &r.board, nullptr), -SINS_ECAL_THERMAL);
}

// The pipeline without a thermal model and with the same quads gives the
// same outputs at t_ref as the thermal one (a model that is all zeros is
// the identity), so compensation never moves an output at t_ref.
TEST(Therm, ZeroModelIsTheIdentity)
{
    Rig r(5, 4096.0, 16.4, 32767);
    for (cal_quad_t *q : {&r.cal.accel, &r.cal.gyro}) {
        for (int j = 0; j < 4; j++) {
            for (int k = 0; k < 3; k++) q->thermal.bias_poly[j][k] = q->thermal.scale_poly[j][k] = 0.0;
        }
    }
    ASSERT_EQ(r.load(), 0);
    Rig n(5, 4096.0, 16.4, 32767);
    n.cal.accel.has_thermal = n.cal.gyro.has_thermal = false;
    ASSERT_EQ(n.load(), 0);
    std::uniform_int_distribution<int32_t> u(-30000, 30000);
    pipe_in_t in{};
    in.temp_ok = 15u;
    for (int k = 0; k < 3000; k++) {
        for (int j = 0; j < 4; j++) {
            in.raw_a[j] = u(r.rng);
            in.raw_g[j] = u(r.rng);
            in.temp_cdeg[j] = -4000 + k * 4;
        }
        sins_output_t a{}, b{};
        pipe_step(&r.pc, &r.ps, &in, &a);
        pipe_step(&n.pc, &n.ps, &in, &b);
        ASSERT_EQ(std::memcmp(a.accel_q11_20, b.accel_q11_20, sizeof a.accel_q11_20), 0);
        ASSERT_EQ(std::memcmp(a.gyro_q10_21, b.gyro_q10_21, sizeof a.gyro_q10_21), 0);
        ASSERT_EQ(a.ra_q11_20, b.ra_q11_20);
        ASSERT_EQ(a.rg_q10_21, b.rg_q10_21);
    }
}
