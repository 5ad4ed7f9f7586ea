// Loading calibrations: the checks that refuse an unusable one, the
// previous coefficients kept in force after a refusal, the one admission
// (cal_admit) and the one error space.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "sins/admit.h"
#include "sins/cal.h"
#include "sins/quad.h"
}

namespace {

const cal_nominal_t kNom{417.68, 32767, 0xF};

cal_quad_t good()
{
    cal_quad_t c{};
    cal_quad_nominal(&c, &kNom);
    return c;
}

void set_k0(cal_quad_t &c)
{
    double inv[3][3];
    ASSERT_NE(cal_inv3(c.K, inv), 0.0);
    for (int j = 0; j < 3; j++) {
        c.K0[j] = c.Kp[0] * inv[0][j] + c.Kp[1] * inv[1][j] + c.Kp[2] * inv[2][j];
    }
}

int32_t load(const cal_quad_t &c)
{
    quad_coef_t qc;
    return cal_quad_to_coef(&c, &kNom, SINS_ACCEL_FRAC, &qc, nullptr);
}

}  // namespace

TEST(CalCheck, NominalIsAccepted)
{
    EXPECT_EQ(load(good()), 0);
}

TEST(CalCheck, NaNAndInfinityAreRefused)
{
    cal_quad_t c = good();
    c.K[1][2] = std::nan("");
    EXPECT_EQ(load(c), -SINS_ECAL_NAN);
    c = good();
    c.bias[3] = INFINITY;
    EXPECT_EQ(load(c), -SINS_ECAL_NAN);
    c = good();
    c.has_noise = true;
    c.noise[0] = 1.0;
    c.noise[1] = std::nan("");
    c.noise[2] = c.noise[3] = 1.0;
    EXPECT_EQ(load(c), -SINS_ECAL_NAN);
}

TEST(CalCheck, SingularKIsRefused)
{
    cal_quad_t c = good();
    std::memcpy(c.K[1], c.K[0], sizeof c.K[0]);  // two equal rows, unit norm
    EXPECT_EQ(load(c), -SINS_ECAL_SINGULAR);
}

TEST(CalCheck, IllConditionedKIsRefused)
{
    cal_quad_t c = good();
    // y axis 2 degrees from x: unit rows, det != 0, but cond(K) ~ 30
    const double a = 2.0 * M_PI / 180.0;
    c.K[1][0] = std::cos(a);
    c.K[1][1] = std::sin(a);
    c.K[1][2] = 0.0;
    set_k0(c);
    EXPECT_EQ(load(c), -SINS_ECAL_ILLCOND);
}

TEST(CalCheck, NonUnitAxisIsRefused)
{
    cal_quad_t c = good();
    c.K[2][2] = 1.01;
    set_k0(c);
    EXPECT_EQ(load(c), -SINS_ECAL_AXIS);
}

TEST(CalCheck, ScaleOutOfRangeIsRefused)
{
    // [nominal / 2.5, 2.5 nominal], closed: a sensor 50 % below nominal
    // with a 3 % spread (nominal / 2.06) is in, the ends are in, a hair
    // beyond them is out.
    ASSERT_EQ(CAL_SCALE_RATIO_MAX, 2.5);
    for (double s : {417.68 / 2.06, 417.68 * 1.545, 417.68 / CAL_SCALE_RATIO_MAX, 417.68 * CAL_SCALE_RATIO_MAX}) {
        cal_quad_t c = good();
        c.scale[2] = s;
        EXPECT_EQ(load(c), 0) << s;
    }
    for (double s : {0.0, -417.68, 417.68 / CAL_SCALE_RATIO_MAX * (1.0 - 1e-12),
                     417.68 * CAL_SCALE_RATIO_MAX * (1.0 + 1e-12), 417.68 / 5.0, 417.68 * 5.0}) {
        cal_quad_t c = good();
        c.scale[2] = s;
        EXPECT_EQ(load(c), -SINS_ECAL_SCALE) << s;
    }
}

TEST(CalCheck, K0NotEqualToKpKinvIsRefused)
{
    cal_quad_t c = good();
    c.K0[1] += 2e-9;
    EXPECT_EQ(load(c), -SINS_ECAL_K0);
    c = good();
    c.K0[1] += 0.5e-9;  // within the 1e-9 tolerance
    EXPECT_EQ(load(c), 0);
}

TEST(CalCheck, BiasAtFullScaleIsRefused)
{
    cal_quad_t c = good();
    c.bias[0] = 32767.0;
    EXPECT_EQ(load(c), -SINS_ECAL_BIAS);
}

TEST(CalCheck, RefusalKeepsThePreviousCoefficients)
{
    cal_quad_t c = good();
    c.bias[0] = 100.0;
    quad_coef_t qc;
    ASSERT_EQ(cal_quad_to_coef(&c, &kNom, SINS_ACCEL_FRAC, &qc, nullptr), 0);
    quad_coef_t before;
    std::memcpy(&before, &qc, sizeof qc);
    cal_quad_t bad = good();
    bad.K0[0] = 0.0;
    EXPECT_EQ(cal_quad_to_coef(&bad, &kNom, SINS_ACCEL_FRAC, &qc, nullptr), -SINS_ECAL_K0);
    EXPECT_EQ(std::memcmp(&before, &qc, sizeof qc), 0);
}

TEST(CalCheck, MissingDiagonalGivesNoResidual)
{
    const cal_nominal_t nom{417.68, 32767, 0x7};
    cal_quad_t c{};
    cal_quad_nominal(&c, &nom);
    quad_coef_t qc;
    ASSERT_EQ(cal_quad_to_coef(&c, &nom, SINS_ACCEL_FRAC, &qc, nullptr), 0);
    EXPECT_FALSE(qc.has_resid);
    quad_out_t o;
    const int32_t raw[4] = {4177, 0, 0, 99999};  // diagonal count ignored
    EXPECT_EQ(quad_run(&qc, raw, &o), 0u);
    EXPECT_EQ(o.r, 0);
    EXPECT_NEAR(o.x[0] * std::ldexp(1.0, -20), 4177 / 417.68, 2e-6);
}

// ---- the one admission (sins/admit.h) -------------------------------------------

namespace {

cal_board_t board_1khz()
{
    cal_board_t b{};
    EXPECT_EQ(cal_board_init(&b, 1000u, 4096.0, 16.4, SINS_G_DEFAULT, 32767, 32767, 0xF, 0xF), 0);
    return b;
}

sins_cal_t nominal_cal(const cal_board_t &b)
{
    sins_cal_t c{};
    c.g_mps2 = SINS_G_DEFAULT;
    c.has_accel = c.has_gyro = true;
    cal_quad_nominal(&c.accel, &b.accel);
    cal_quad_nominal(&c.gyro, &b.gyro);
    c.accel.has_pos = true;
    for (int j = 0; j < 4; j++)
        for (int a = 0; a < 3; a++) c.accel.pos_m[j][a] = (j == 3 || j == a) ? 0.02 : 0.0;
    return c;
}

} // namespace

TEST(Admit, OneRangeOfGravityClosedAtBothEnds)
{
    const cal_board_t b = board_1khz();
    sins_cal_t c = nominal_cal(b);
    for (const double g : {CAL_G_MIN_MPS2, 9.80665, CAL_G_MAX_MPS2}) {
        c.g_mps2 = g;
        EXPECT_EQ(cal_admit(&c, &b, nullptr), 0) << g;
    }
    for (const double g : {9.6999999, 9.9000001, std::nan("")}) {
        c.g_mps2 = g;
        cal_where_t w{};
        EXPECT_EQ(cal_admit(&c, &b, &w), -SINS_ECAL_G) << g;
        EXPECT_STREQ(w.field, "g_mps2");
        EXPECT_EQ(w.triad, nullptr);
    }
}

TEST(Admit, NamesTheFieldAndTheSensor)
{
    const cal_board_t b = board_1khz();
    sins_cal_t c = nominal_cal(b);
    c.gyro.scale[2] = -1.0;
    cal_where_t w{};
    EXPECT_EQ(cal_admit(&c, &b, &w), -SINS_ECAL_SCALE);
    EXPECT_STREQ(w.triad, "gyro");
    EXPECT_STREQ(w.field, "scale");
    EXPECT_EQ(w.index, 2);
    c = nominal_cal(b);
    c.accel.K[1][1] = 1.5;
    EXPECT_EQ(cal_admit(&c, &b, &w), -SINS_ECAL_AXIS);
    EXPECT_STREQ(w.triad, "accel");
    EXPECT_STREQ(w.field, "K");
    EXPECT_EQ(w.index, 1);
}

// A calibration whose every field is in range but whose FDI set-up cannot
// be built (an accelerometer 0.9 m off its axis line: the lever-arm
// coefficient of the angular acceleration, 0.9 m x 1 kHz, does not fit its
// Q20 format) is refused by the admission's dry run, at pos_m, and the
// build agrees: it passed the field checks before and failed in fdi_load.
TEST(Admit, DryRunOfTheFdiSetUpRefusesWhatTheFieldChecksPass)
{
    const cal_board_t b = board_1khz();
    sins_cal_t c = nominal_cal(b);
    c.accel.pos_m[1][0] = 0.9;
    cal_where_t w{};
    for (uint32_t i = 0u; i < 2u; i++) {
        EXPECT_EQ(cal_quad_check(i == 0u ? &c.accel : &c.gyro, i == 0u ? &b.accel : &b.gyro, &w), 0);
    }
    EXPECT_EQ(cal_admit(&c, &b, &w), -SINS_ECAL_FIXED);
    EXPECT_STREQ(w.triad, "accel");
    EXPECT_STREQ(w.field, "pos_m");
    static pipe_cfg_t pc;
    static pipe_state_t ps;
    EXPECT_EQ(pipe_build(&c, &b, &pc, &ps), -SINS_ECAL_FIXED);
    // 0.1 m: admitted, and the build of what was admitted succeeds
    c.accel.pos_m[1][0] = 0.1;
    EXPECT_EQ(cal_admit(&c, &b, &w), 0);
    EXPECT_EQ(pipe_build(&c, &b, &pc, &ps), 0);
    EXPECT_TRUE(pc.lever.on);
    EXPECT_TRUE(pc.fdi.enabled);
}

// Issue 10, defect 4: one error space. Every code has its own name, and the
// frame decoder's reasons are codes of that space (they collided with
// SINS_ENOENT and SINS_EINVAL before).
TEST(Errors, OneSpaceEveryCodeHasItsOwnName)
{
    std::vector<std::string> names;
    for (int32_t e = 1; e <= SINS_E_MAX; e++) {
        const std::string n = sins_strerror(-e);
        if (n == "unknown error") continue; // a gap in the numbering
        EXPECT_EQ(sins_strerror(e), n);
        for (const auto &m : names) EXPECT_NE(m, n) << e;
        names.push_back(n);
    }
    EXPECT_EQ(names.size(), 25u); // 6 general, 14 calibration, 5 frame codes
    const int32_t frame[] = {SINS_EFRAME_DLC, SINS_EFRAME_CRC, SINS_EFRAME_CMD, SINS_EFRAME_COUNTER,
                             SINS_EFRAME_ARG};
    for (const int32_t f : frame)
        for (const int32_t o : {SINS_EINVAL, SINS_EEND, SINS_EIO, SINS_EBUSY, SINS_ENOENT, SINS_ENOSPC})
            EXPECT_NE(f, o);
}
