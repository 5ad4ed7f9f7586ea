// The fixed-point quad against the double-precision Eigen reference:
// 10^6+ random samples over random calibrations (misalignment up to 5 deg,
// scale +-20 %, bias up to 10 % of full scale, inputs up to the 20-bit full
// scale) and the edges. Bounds: accel and its residual 1e-5 m/s^2, gyro and
// its residual 1e-6 rad/s.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sensor_model.hpp"
#include "sins_ref/ref.hpp"

extern "C" {
#include "sins/cal.h"
#include "sins/quad.h"
}

namespace {

constexpr double kPi = SINS_PI;

struct Config {
    const char *name;
    double scale_nom;  // counts per unit
    int32_t fs;
    uint32_t frac;
    double bound;
};

// ICM-42688-P 20-bit (high-resolution FIFO): 8192 LSB/g, 131 LSB/dps.
const Config kAccel20{"accel20", 8192.0 / 9.80665, 524287, SINS_ACCEL_FRAC, 1e-5};
const Config kGyro20{"gyro20", cal_scale_nom_gyro(131.0), 524287, SINS_GYRO_FRAC, 1e-6};
// 16-bit: 4096 LSB/g (+-8 g), 16.4 LSB/dps (+-2000 dps).
const Config kAccel16{"accel16", 4096.0 / 9.80665, 32767, SINS_ACCEL_FRAC, 1e-5};
const Config kGyro16{"gyro16", cal_scale_nom_gyro(16.4), 32767, SINS_GYRO_FRAC, 1e-6};

// A random calibration from the tests' one sensor model: axes up to 5 deg
// off, scales +-20 %, biases up to 10 % of full scale.
sins_ref::Quad random_quad(const Config &c, std::mt19937_64 &rng)
{
    const sensor_model::Quad m = sensor_model::random_quad(rng, c.scale_nom, 0.1 * c.fs, 5.0 * kPi / 180.0, 0.2);
    sins_ref::Quad q;
    q.K = m.K;
    q.Kp = m.u0;
    q.K0 = m.k0();
    q.scale = m.s;
    q.bias = m.b;
    q.fs = c.fs;
    return q;
}

cal_quad_t to_cal(const sins_ref::Quad &q)
{
    cal_quad_t c{};
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            c.K[i][j] = q.K(i, j);
        }
        c.Kp[i] = q.Kp[i];
        c.K0[i] = q.K0[i];
    }
    for (int i = 0; i < 4; i++) {
        c.scale[i] = q.scale[i];
        c.bias[i] = q.bias[i];
    }
    return c;
}

struct Stats {
    double max_err = 0.0;
    long n = 0;
};

void check_one(const Config &c, const quad_coef_t &qc, const sins_ref::QuadRef &ref,
               const std::array<int32_t, 4> &raw, Stats &st)
{
    quad_out_t o;
    const uint32_t flags = quad_run(&qc, raw.data(), &o);
    const std::array<double, 4> rd{double(raw[0]), double(raw[1]), double(raw[2]),
                                   double(raw[3])};
    const sins_ref::Out e = ref.run(rd);
    const double lsb = std::ldexp(1.0, -static_cast<int>(c.frac));
    ASSERT_EQ((flags & QUAD_IN_SAT) != 0u, e.sat) << c.name;
    ASSERT_EQ(flags & QUAD_OUT_SAT, 0u) << c.name << " output clipped";
    for (int i = 0; i < 3; i++) {
        const double err = std::abs(o.x[i] * lsb - e.x[i]);
        st.max_err = std::max(st.max_err, err);
        ASSERT_LE(err, c.bound) << c.name << " axis " << i << " raw " << raw[0] << ","
                                << raw[1] << "," << raw[2] << "," << raw[3];
    }
    const double err = std::abs(o.r * lsb - e.r);
    st.max_err = std::max(st.max_err, err);
    ASSERT_LE(err, c.bound) << c.name << " residual";
    st.n++;
}

void run_random(const Config &c, int ncal, int nsamp, uint64_t seed)
{
    std::mt19937_64 rng(seed);
    const cal_nominal_t nom{c.scale_nom, c.fs, 0xF};
    Stats st;
    std::uniform_int_distribution<int32_t> full(-c.fs, c.fs);
    for (int k = 0; k < ncal; k++) {
        const sins_ref::Quad q = random_quad(c, rng);
        const cal_quad_t cq = to_cal(q);
        quad_coef_t qc;
        ASSERT_EQ(cal_quad_to_coef(&cq, &nom, c.frac, &qc, nullptr), 0) << c.name;
        const sins_ref::QuadRef ref(q);
        for (int s = 0; s < nsamp; s++) {
            check_one(c, qc, ref, {full(rng), full(rng), full(rng), full(rng)}, st);
        }
        // edges: zero, one count, full scale, beyond it (saturated)
        const int32_t f = c.fs;
        const std::array<std::array<int32_t, 4>, 10> edges{{{0, 0, 0, 0},
                                                             {1, 0, 0, 0},
                                                             {0, -1, 0, 1},
                                                             {1, 1, 1, 1},
                                                             {f, f, f, f},
                                                             {-f, -f, -f, -f},
                                                             {f, -f, f, -f},
                                                             {INT32_MAX, INT32_MIN, 0, 5},
                                                             {f + 1, 0, -f - 1, 0},
                                                             {f - 1, 1 - f, 0, f}}};
        for (const auto &e : edges) {
            check_one(c, qc, ref, e, st);
        }
    }
    std::printf("%-8s %ld samples, max |error| %.3g (bound %.0e)\n", c.name, st.n, st.max_err,
                c.bound);
}

}  // namespace

TEST(QuadVsReference, Accel20BitWithin1e5Over1e6Samples)
{
    run_random(kAccel20, 1000, 1000, 1);
}
TEST(QuadVsReference, Gyro20BitWithin1e6Over1e6Samples)
{
    run_random(kGyro20, 1000, 1000, 2);
}
TEST(QuadVsReference, Accel16BitWithin1e5)
{
    run_random(kAccel16, 200, 1000, 3);
}
TEST(QuadVsReference, Gyro16BitWithin1e6)
{
    run_random(kGyro16, 200, 1000, 4);
}

TEST(QuadSaturation, OutputBeyondQRangeIsClippedAndFlagged)
{
    // A tiny scale (1/4 nominal is refused by the checks, so go through a
    // nominal that puts 2^23 counts beyond the Q11.20 range: 2048 m/s^2).
    const cal_nominal_t nom{1000.0, 16777215, 0xF};
    cal_quad_t c{};
    cal_quad_nominal(&c, &nom);
    quad_coef_t qc;
    ASSERT_EQ(cal_quad_to_coef(&c, &nom, SINS_ACCEL_FRAC, &qc, nullptr), 0);
    quad_out_t o;
    const int32_t raw[4] = {16000000, -16000000, 10, 0};
    const uint32_t f = quad_run(&qc, raw, &o);
    EXPECT_EQ(f, QUAD_OUT_SAT);
    EXPECT_EQ(o.x[0], INT32_MAX);
    EXPECT_EQ(o.x[1], -INT32_MAX);
    EXPECT_NEAR(o.x[2] * std::ldexp(1.0, -20), 0.01, 1e-6);
}
