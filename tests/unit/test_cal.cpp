// Loading calibrations: the checks that refuse an unusable one, and the
// previous coefficients kept in force after a refusal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

extern "C" {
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
    for (double s : {0.0, -417.68, 417.68 / 2.1, 417.68 * 2.1}) {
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
