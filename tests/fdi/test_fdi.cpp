// FDI: detection, false alarms with and without lever-arm compensation,
// per-sensor checks, isolation, reconfiguration, readmission. Synthetic
// boards from fdi_sim.hpp (fixed seeds); every assertion is a behaviour or
// an accuracy bound from docs/fdi.md.
#include <gtest/gtest.h>

#include <cstdio>

#include "fdi_sim.hpp"

extern "C" {
#include "sins/cal_six.h"
}

using namespace fdisim;

namespace {

void run(Board &b, int n)
{
    for (int i = 0; i < n; i++) b.step();
}

// Fraction of trials where a step of `sig` calibrated sigmas on sensor j is
// flagged at delay 0 and at delay <= 1.
void step_trials(int quad, bool diag, double sig, int trials, double &p0, double &p1)
{
    Board b(11);
    run(b, 600);
    const pipe_state_t snap = b.ps;
    std::uniform_int_distribution<int> pick(0, 2);
    int d0 = 0, d1 = 0, used = 0;
    for (int t = 0; t < trials; t++) {
        b.ps = snap;
        b.fault = Fault{};
        run(b, 8);
        if (detected(b.flags, quad)) continue; // a (rare) false alarm just before
        const int j = diag ? 3 : pick(b.rng);
        b.fault.type = F_STEP;
        b.fault.quad = quad;
        b.fault.sensor = j;
        b.fault.size = ((t & 1) ? 1.0 : -1.0) * sig * b.sigma_cal(quad, j);
        b.fault.start = b.n;
        used++;
        const bool a = parity_flag(b.step(), quad);
        const bool c = parity_flag(b.step(), quad);
        d0 += a;
        d1 += (a || c);
    }
    p0 = double(d0) / used;
    p1 = double(d1) / used;
}

} // namespace

TEST(FdiLoad, ThresholdFollowsCalibratedNoise)
{
    Board b(1);
    // sigma_r^2 = sum_j (c_rj noise_j)^2: with equal noise in m/s^2 units the
    // residual's sigma is about sqrt(2) sigma.
    const double sr = std::ldexp(double(b.pc.fdi.q[FDI_ACCEL].p.thr_q), -20) / 5.36;
    const double s = b.cal.accel.noise[0] / b.cal.accel.scale[0];
    EXPECT_NEAR(sr / s, std::sqrt(2.0), 0.05);
    // twice the noise: twice the threshold
    Board b2(1);
    for (double &v : b2.cal.accel.noise) v *= 2.0;
    ASSERT_EQ(b2.load(), 0);
    EXPECT_NEAR(double(b2.pc.fdi.q[FDI_ACCEL].p.thr_q) / b.pc.fdi.q[FDI_ACCEL].p.thr_q, 2.0, 1e-3);
    // without `noise`: the documented default per sensor type
    b2.cal.accel.has_noise = false;
    ASSERT_EQ(b2.load(), 0);
    const double sd = std::ldexp(double(b2.pc.fdi.q[FDI_ACCEL].p.thr_q), -20) / 5.36;
    EXPECT_NEAR(sd / FDI_NOISE_DEFAULT_ACCEL_MPS2, std::sqrt(2.0), 0.05);
    // stuck test: 2 mini-blocks at 3.4 counts; off below ~0.56 count
    EXPECT_EQ(b.pc.fdi.q[FDI_ACCEL].p.stuck_n[0], 2u);
    b2.cal.accel.has_noise = true;
    for (double &v : b2.cal.accel.noise) v = 0.3;
    ASSERT_EQ(b2.load(), 0);
    EXPECT_EQ(b2.pc.fdi.q[FDI_ACCEL].p.stuck_n[0], UINT16_MAX);
}

TEST(FdiFalseAlarm, StaticResidualIsUnitNoiseAndQuiet)
{
    Board b(2);
    const int n = 1000000;
    double z2[2] = {0, 0};
    uint32_t any = 0;
    for (int i = 0; i < n; i++) {
        const uint32_t fl = b.step();
        any |= fl;
        for (int q = 0; q < 2; q++) {
            const double z = b.ps.fdi.st.q[q].z_q16 / 65536.0;
            z2[q] += z * z;
        }
    }
    for (int q = 0; q < 2; q++) {
        EXPECT_NEAR(std::sqrt(z2[q] / n), 1.0, 0.03) << "quad " << q;
        EXPECT_LE(b.ps.fdi.st.q[q].alarms, 1u) << "quad " << q;
    }
    EXPECT_EQ(any & (0xFFu << 4), 0u) << "no sensor isolated";
}

TEST(FdiFalseAlarm, RotatingWithCompensationQuietWithoutNot)
{
    Board b(3);
    b.rotating = true;
    const int n = 1000000;
    double z2 = 0, wmax = 0;
    uint32_t any = 0;
    for (int i = 0; i < n; i++) {
        any |= b.step();
        const double z = b.ps.fdi.st.q[FDI_ACCEL].z_q16 / 65536.0;
        z2 += z * z;
        wmax = std::fmax(wmax, norm(b.w_true));
    }
    EXPECT_GT(wmax, 8.0);
    EXPECT_LE(wmax, 10.0);
    EXPECT_NEAR(std::sqrt(z2 / n), 1.0, 0.05);
    EXPECT_LE(b.ps.fdi.st.q[FDI_ACCEL].alarms, 1u);
    EXPECT_LE(b.ps.fdi.st.q[FDI_GYRO].alarms, 1u);
    EXPECT_EQ(any & (0xFFu << 4), 0u);
    // The same motion with the compensation off: the centripetal terms
    // (about 0.5 R |w|^2) flood the parity test.
    Board c(3);
    c.rotating = true;
    c.pc.lever.on = false;
    int flagged = 0;
    for (int i = 0; i < 20000; i++) flagged += parity_flag(c.step(), FDI_ACCEL);
    EXPECT_GT(flagged, 5000);
}

TEST(FdiDetect, Step21SigmaAxisWithinOneSample)
{
    double p0, p1;
    step_trials(FDI_ACCEL, false, 21.0, 20000, p0, p1);
    std::printf("accel axis 21 sigma: delay 0 %.4f, delay <= 1 %.5f\n", p0, p1);
    EXPECT_GE(p1, 0.999);
    EXPECT_GE(p0, 0.997);
    step_trials(FDI_GYRO, false, 21.0, 5000, p0, p1);
    EXPECT_GE(p1, 0.999);
}

TEST(FdiDetect, Step12SigmaDiagonalWithinOneSample)
{
    double p0, p1;
    step_trials(FDI_ACCEL, true, 12.0, 20000, p0, p1);
    std::printf("accel diagonal 12 sigma: delay 0 %.4f, delay <= 1 %.5f\n", p0, p1);
    EXPECT_GE(p1, 0.999);
    EXPECT_GE(p0, 0.997);
}

TEST(FdiDetect, SmallStepByCusumWithin200Samples)
{
    Board b(5);
    run(b, 600);
    const pipe_state_t snap = b.ps;
    int ok = 0, trials = 300;
    for (int t = 0; t < trials; t++) {
        b.ps = snap;
        b.fault = Fault{F_STEP, FDI_ACCEL, t % 3, ((t & 4) ? 2.0 : -2.0) * b.sigma_cal(0, t % 3), b.n};
        for (int i = 0; i < 200; i++) {
            if (parity_flag(b.step(), FDI_ACCEL)) {
                ok++;
                break;
            }
        }
    }
    EXPECT_GE(double(ok) / trials, 0.99);
    // a single-sample threshold alone could not: 2 sigma is 0.8 sigma_r
}

TEST(FdiDetect, DriftWithin60s)
{
    for (int j = 0; j < 4; j++) {
        Board b(20 + uint64_t(j));
        run(b, 500);
        b.fault = Fault{F_DRIFT, FDI_ACCEL, j, 0.1 * b.sigma_cal(0, j), b.n};
        int64_t at = -1;
        for (int i = 0; i < 60000 && at < 0; i++)
            if (detected(b.step(), FDI_ACCEL)) at = i;
        EXPECT_GE(at, 0) << "sensor " << j;
        EXPECT_GT(at, 1000) << "not a false alarm";
    }
}

TEST(FdiSensor, StuckZeroRailMissingNoisyIsolatedWithKind)
{
    struct C {
        FaultType f;
        uint32_t kind;
        int within;
    } cases[] = {{F_STUCK, FDI_KIND_STUCK, 100}, {F_ZERO, FDI_KIND_ZERO, 100},
                 {F_RAIL, FDI_KIND_RAIL, 100},   {F_MISSING, FDI_KIND_MISSING, 100},
                 {F_NOISY, FDI_KIND_NOISY, 1000}};
    for (const C &c : cases) {
        for (int quad = 0; quad < 2; quad++) {
            Board b(30 + uint64_t(c.f) * 2 + uint64_t(quad));
            run(b, 300);
            const pipe_state_t snap = b.ps;
            int ok = 0, wrong = 0, trials = (c.f == F_NOISY) ? 8 : 40;
            for (int t = 0; t < trials; t++) {
                b.ps = snap;
                const int j = t % 4;
                b.fault = Fault{c.f, quad, j, 4.0, b.n};
                for (int i = 0; i < c.within; i++) {
                    const uint32_t fl = b.step();
                    const int iso = isolated(fl, quad);
                    if (iso >= 0 && iso != j) wrong++;
                    // stuck at a count of 0 is reported as ZERO
                    const uint32_t want =
                        (c.f == F_STUCK && b.fault.held == 0) ? uint32_t(FDI_KIND_ZERO) : c.kind;
                    if (iso == j && kind(fl, quad) == want) {
                        ok++;
                        break;
                    }
                }
            }
            EXPECT_EQ(ok, trials) << "fault " << c.f << " quad " << quad;
            EXPECT_EQ(wrong, 0);
        }
    }
}

namespace {

} // namespace

TEST(FdiIsolate, GravityTestCorrectWhenIsolableNeverWrong)
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int isolable = 0, correct = 0, wrong = 0, untrusted_rest = 0, rest = 0;
    for (int t = 0; t < 60; t++) {
        Board b(100 + uint64_t(t));
        if (t % 4 == 0) b.set_attitude({0.02 * u(rng), 0.02 * u(rng), 1.0}); // nearly level: x, y horizontal
        run(b, 700);
        const int k = t % 4;
        const double sz = (3.0 + 37.0 * (0.5 + 0.5 * u(rng))) * (u(rng) < 0 ? -1 : 1) * b.sigma_cal(0, k);
        const bool iso_ok = accel_isolable(b, k, sz);
        b.fault = Fault{F_STEP, FDI_ACCEL, k, sz, b.n};
        int got = -1;
        bool untr = false;
        for (int i = 0; i < 4000 && got < 0; i++) {
            const uint32_t fl = b.step();
            got = isolated(fl, FDI_ACCEL);
            untr = untr || (fl & SINS_F_ACCEL_UNTRUSTED) != 0u;
        }
        if (got >= 0 && got != k) wrong++;
        if (iso_ok) {
            isolable++;
            correct += (got == k);
        } else {
            rest++;
            untrusted_rest += (got == k || untr);
        }
    }
    std::printf("gravity isolation: %d/%d isolable correct, %d wrong, %d/%d others flagged\n", correct,
                isolable, wrong, untrusted_rest, rest);
    EXPECT_GE(isolable, 20);
    EXPECT_GE(double(correct), 0.99 * isolable);
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(untrusted_rest, rest) << "a detected, unisolable fault is reported as not trusted";
}

TEST(FdiIsolate, HorizontalAxisNotIsolableReportedUntrusted)
{
    Board b(8, true, 0.0);
    b.set_attitude({0, 0, 1});
    run(b, 700);
    b.fault = Fault{F_STEP, FDI_ACCEL, 0, 12.0 * b.sigma_cal(0, 0), b.n};
    int untr = 0, wrong = 0;
    for (int i = 0; i < 3000; i++) {
        const uint32_t fl = b.step();
        untr += (fl & SINS_F_ACCEL_UNTRUSTED) != 0u;
        wrong += isolated(fl, FDI_ACCEL) >= 0;
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_GT(untr, 2900);
}

TEST(FdiIsolate, EarthRateTestPerGyro)
{
    int correct = 0, wrong = 0;
    for (int t = 0; t < 24; t++) {
        Board b(200 + uint64_t(t));
        run(b, 700);
        const int k = t % 4;
        b.fault = Fault{F_STEP, FDI_GYRO, k, ((t & 4) ? 8.0 : -8.0) * b.sigma_cal(1, k), b.n};
        int got = -1;
        for (int i = 0; i < 3000 && got < 0; i++) got = isolated(b.step(), FDI_GYRO);
        correct += (got == k);
        wrong += (got >= 0 && got != k);
        if (got == k) {
            EXPECT_EQ(kind(b.flags, FDI_GYRO), FDI_KIND_BIAS);
        }
    }
    EXPECT_EQ(correct, 24);
    EXPECT_EQ(wrong, 0);
}

namespace {

} // namespace

TEST(FdiReconfigure, OutputErrorFromThreeSensors)
{
    for (int quad = 0; quad < 2; quad++) {
        for (int k = 0; k < 4; k++) {
            Board b(300 + uint64_t(k) + 10 * uint64_t(quad));
            run(b, 300);
            const int n = 20000;
            const double h = sum_sq_err(b, quad, n);
            b.fault = Fault{F_ZERO, quad, k, 0, b.n}; // isolated by its own check
            int i = 0;
            while (isolated(b.step(), quad) != k && i < 200) i++;
            ASSERT_LT(i, 200);
            const uint32_t rbit = quad ? SINS_F_GYRO_RECONF : SINS_F_ACCEL_RECONF;
            const uint32_t pbit = quad ? SINS_F_GYRO_PARITY : SINS_F_ACCEL_PARITY;
            double r = 0;
            V3 m{0, 0, 0};
            for (int s = 0; s < n; s++) {
                const uint32_t fl = b.step();
                ASSERT_NE(fl & rbit, 0u);
                ASSERT_EQ(fl & pbit, 0u) << "no parity with three sensors";
                const V3 e = quad ? b.gyro_err() : b.accel_err();
                r += dot(e, e);
                m = add(m, e);
            }
            const double ratio = std::sqrt(r / h);
            const double th = theory_ratio(b, quad, k);
            std::printf("quad %d without %d: error ratio %.3f (theory %.3f)\n", quad, k, ratio, th);
            EXPECT_NEAR(ratio, th, 0.06 * th);
            EXPECT_LE(ratio, 1.6);
            // unbiased: the failed sensor does not leak into the output
            const double sig = std::sqrt(r / n);
            EXPECT_LT(norm(mul(m, 1.0 / n)), 6.0 * sig / std::sqrt(double(n)));
        }
    }
}

TEST(FdiReconfigure, ReadmittedOnlyAfterHealthyInterval)
{
    Board b(400);
    run(b, 300);
    const int64_t t0 = b.n;
    b.fault = Fault{F_STUCK, FDI_ACCEL, 1, 0, t0, t0 + 2000};
    run(b, 2000);
    EXPECT_EQ(isolated(b.flags, FDI_ACCEL), 1);
    run(b, 9500); // healthy for 9.5 s: still out
    EXPECT_EQ(isolated(b.flags, FDI_ACCEL), 1);
    run(b, 1000); // past 10 s
    EXPECT_EQ(isolated(b.flags, FDI_ACCEL), -1);
    EXPECT_EQ(b.flags & SINS_F_ACCEL_RECONF, 0u);
}

TEST(FdiTiming, LateSampleFlagged)
{
    Board b(500);
    run(b, 10);
    EXPECT_EQ(b.flags & SINS_F_LATE, 0u);
    b.t_us += 5000; // four samples missing
    b.step();
    EXPECT_NE(b.flags & SINS_F_LATE, 0u);
    b.step();
    EXPECT_EQ(b.flags & SINS_F_LATE, 0u);
    EXPECT_EQ(b.ps.fdi.st.late, 1u);
}

TEST(FdiStatus, DisabledWithoutCalibration)
{
    fdi_cfg_t f;
    fdi_state_t st;
    fdi_off(&f, &st);
    int32_t raw[4] = {0, 0, 0, 0};
    quad_out_t qa{}, qg{};
    EXPECT_EQ(fdi_step(&f, &st, 0, raw, raw, 0xFFu, &qa, &qg), 0u);
    quad_coef_t c{};
    EXPECT_EQ(fdi_coef(&f, &st, FDI_ACCEL, &c), &c);
}

TEST(FdiLever, OutputIsSpecificForceAtOriginIncludingTangentialTerms)
{
    // Sensors 4 mm off their own axis lines (r x u != 0): the tangential
    // term wdot x r matters and is estimated from the differenced gyro rate.
    // mode 0: full compensation; 1: tangential coefficients zeroed; 2: off.
    double rms[3];
    for (int mode = 0; mode < 3; mode++) {
        Board b(9);
        b.cal.accel.pos_m[0][1] = 0.004;
        b.cal.accel.pos_m[1][2] = -0.004;
        b.cal.accel.pos_m[3][0] = 0.024;
        ASSERT_EQ(b.load(), 0);
        if (mode == 1)
            for (auto &set : b.pc.lever.c)
                for (auto &row : set)
                    for (int m = 6; m < 9; m++) row[m] = 0;
        b.pc.lever.on = mode != 2;
        b.rotating = true;
        double e2 = 0, z2 = 0;
        const int n = 200000;
        for (int i = 0; i < n; i++) {
            b.step();
            const V3 e = b.accel_err();
            e2 += dot(e, e);
            const double z = b.ps.fdi.st.q[FDI_ACCEL].z_q16 / 65536.0;
            z2 += z * z;
        }
        rms[mode] = std::sqrt(e2 / n);
        if (mode == 0) {
            EXPECT_NEAR(std::sqrt(z2 / n), 1.0, 0.05);
            EXPECT_LE(b.ps.fdi.st.q[FDI_ACCEL].alarms, 1u);
        }
    }
    // healthy static triad noise: sqrt(3) * sqrt(3.4^2 + 1/12) / 417.7 = 0.0141 m/s^2
    EXPECT_LT(rms[0], 0.0141 * 1.05);
    EXPECT_GT(rms[1], 2.0 * rms[0]);
    EXPECT_GT(rms[2], 0.2);
}

TEST(FdiLever, RotatingOutputMatchesStaticNoise)
{
    Board b(12);
    b.rotating = true;
    double e2 = 0;
    const int n = 200000;
    for (int i = 0; i < n; i++) {
        b.step();
        const V3 e = b.accel_err();
        e2 += dot(e, e);
    }
    EXPECT_LT(std::sqrt(e2 / n), 0.0141 * 1.05);
}

TEST(FdiLoad, LeaveOneOutTriadIsTriadPlusGainTimesResidual)
{
    // The gravity test uses f_k = x + g_k r instead of running the four
    // reconstruction sets: check it against quad_run with each set.
    Board b(13);
    std::uniform_int_distribution<int> u(-3000, 3000);
    for (int t = 0; t < 200; t++) {
        int32_t raw[4];
        for (int &v : raw) v = u(b.rng);
        quad_out_t n{};
        quad_run(&b.pc.accel, raw, &n);
        for (int k = 0; k < 4; k++) {
            quad_out_t a{};
            quad_run(&b.pc.fdi.q[FDI_ACCEL].alt[k].coef, raw, &a);
            EXPECT_NEAR(a.r, n.r, 2) << "row r of every set is the four-sensor residual";
            for (int i = 0; i < 3; i++) {
                const double pred = n.x[i] + b.pc.fdi.q[FDI_ACCEL].alt[k].gk_q16[i] / 65536.0 * n.r;
                EXPECT_NEAR(a.x[i], pred, 4.0 + 1e-4 * std::fabs(double(n.r))) << "k " << k << " i " << i;
            }
        }
        // column k of set k is zero: the isolated sensor cannot leak
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) EXPECT_EQ(b.pc.fdi.q[FDI_ACCEL].alt[k].coef.c[i][k], 0);
    }
}

TEST(FdiReconfigure, SecondFailureReportedNotTrusted)
{
    Board b(14);
    run(b, 300);
    b.fault = Fault{F_ZERO, FDI_ACCEL, 0, 0, b.n};
    run(b, 100);
    ASSERT_EQ(isolated(b.flags, FDI_ACCEL), 0);
    EXPECT_EQ(b.flags & SINS_F_ACCEL_UNTRUSTED, 0u);
    b.fault2 = Fault{F_RAIL, FDI_ACCEL, 2, 0, b.n};
    run(b, 100);
    EXPECT_EQ(isolated(b.flags, FDI_ACCEL), 0) << "the first isolation stays";
    EXPECT_NE(b.flags & SINS_F_ACCEL_UNTRUSTED, 0u) << "no parity left to cover the second";
    EXPECT_NE(b.flags & SINS_F_ACCEL_RECONF, 0u);
}

namespace {

// A six-position calibration (cal_six_compute, as sins-calib and the board's
// COMPUTE) of board b's own quads from pose means of n samples, A_0's bias
// moving between the poses by `wander` counts (1 sigma, independently per
// pose: the second chip settling while the board is turned). prev = b.cal:
// gyro axes and scales kept, lever arms kept.
sins_cal_t six_position_of(const Board &b, std::mt19937_64 &rng, double wander, uint32_t n)
{
    std::normal_distribution<double> nd(0.0, 1.0);
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    cal_pose_t poses[CAL_SIX_POSES]{};
    for (unsigned p = 0; p < CAL_SIX_POSES; p++) {
        V3 f{0, 0, 0};
        f[p / 2u] = (p % 2u == 0u) ? kG : -kG;
        for (int j = 0; j < 4; j++) {
            poses[p].mean_a[j] = sensor_model::accel(b.cal.accel, j, Board::ev(f), zero, zero) +
                                 kNa / std::sqrt(double(n)) * nd(rng) + (j == 3 ? wander * nd(rng) : 0.0);
            poses[p].mean_g[j] = sensor_model::gyro(b.cal.gyro, j, zero) + kNg / std::sqrt(double(n)) * nd(rng);
            poses[p].var_a[j] = kNa * kNa + 1.0 / 12.0;
            poses[p].var_g[j] = kNg * kNg + 1.0 / 12.0;
        }
        poses[p].n = n;
    }
    sins_cal_t out{};
    cal_six_report_t rep{};
    if (cal_six_compute(poses, kG, CAL_EQ9_TOL_MPS2, &b.board.accel, &b.board.gyro, &b.cal, &out, &rep) != 0)
        std::abort();
    return out;
}

struct FloorTrial {
    int got = -1;           // isolated sensor after the fault (-1 none)
    int healthy_iso = 0;    // samples with an isolation before the fault
    bool isolable = false;  // the fault is isolable, floors included (accel_isolable)
    double parity = 0;      // the calibration's resid.parity, m/s^2
    double norm = 0;        // and resid.norm
};

// Board `seed` calibrated by six-position with A_0 wandering by 2 counts
// between the poses; then flown at rest with gravity near the diagonal
// (about 55 degrees from level: every axis sensor sees about 0.6 g), on a
// board that is (within) that calibration perturbed within its own
// residual: A_0's bias off the calibrated one by exactly resid.parity (the
// truth is not what the code was given); or (!within) the board itself with
// A_0's bias so, its axis and scale the true ones (the wander also moved the
// calibrated A_0 axis, which the in-sample residual does not show). A bias step of `sig` sigma on axis
// accelerometer k after 1200 samples. floors false: the same calibration
// without its resid block.
FloorTrial floor_trial(uint64_t seed, int k, double sig, bool floors, bool within = true)
{
    FloorTrial r;
    Board b(seed);
    std::mt19937_64 rng(seed * 7919u + 1u);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const sins_cal_t c = six_position_of(b, rng, 2.0, 2000u);
    r.parity = c.accel.resid.parity;
    r.norm = c.accel.resid.norm;
    sins_cal_t truth = b.cal;
    if (within) truth.accel = c.accel;
    truth.accel.bias[3] = c.accel.bias[3];
    truth.accel.bias[3] += ((seed & 1u) ? 1.0 : -1.0) * c.accel.resid.parity * c.accel.scale[3];
    b.cal = c;
    b.cal.accel.has_resid = floors && c.accel.has_resid;
    b.truth = &truth;
    if (b.load() != 0) std::abort();
    b.set_attitude({1.0 + 0.3 * u(rng), 1.0 + 0.3 * u(rng), 1.0 + 0.3 * u(rng)});
    const double size = ((seed & 2u) ? sig : -sig) * b.sigma_cal(0, k);
    r.isolable = accel_isolable(b, k, size, floors);
    for (int i = 0; i < 1200; i++) r.healthy_iso += isolated(b.step(), FDI_ACCEL) != -1;
    b.fault = Fault{F_STEP, FDI_ACCEL, k, size, b.n};
    for (int i = 0; i < 4000 && r.got < 0; i++) r.got = isolated(b.step(), FDI_ACCEL);
    return r;
}

} // namespace

TEST(FdiFloors, SixPositionResidMakesAMiscalibratedTriadIsolateTheRightSensor)
{
    int isolable = 0, right = 0, wrong = 0, healthy = 0;  // with the floors
    int z_right = 0, z_ambiguous = 0, z_wrong = 0, z_healthy = 0; // without, same cases
    double pmin = 1e9, pmax = 0, nmax = 0;
    for (int t = 0; t < 40; t++) {
        const int k = t % 3;
        const FloorTrial a = floor_trial(300 + uint64_t(t), k, 40.0, true);
        const FloorTrial z = floor_trial(300 + uint64_t(t), k, 40.0, false);
        pmin = std::fmin(pmin, a.parity);
        pmax = std::fmax(pmax, a.parity);
        nmax = std::fmax(nmax, a.norm);
        wrong += a.got >= 0 && a.got != k;
        healthy += a.healthy_iso > 0;
        z_healthy += z.healthy_iso > 0;
        if (!a.isolable) continue;
        isolable++;
        right += a.got == k;
        z_right += z.got == k;
        z_ambiguous += z.got == -1;
        z_wrong += z.got >= 0 && z.got != k;
    }
    std::printf("resid.parity %.2f-%.2f mm/s^2, resid.norm <= %.4f mm/s^2; 40 boards, 40-sigma steps: "
                "with floors %d/%d isolable right, %d wrong (all), %d healthy isolations; "
                "without: %d right, %d ambiguous, %d wrong, %d boards with a healthy isolation\n",
                pmin * 1e3, pmax * 1e3, nmax * 1e3, right, isolable, wrong, healthy, z_right, z_ambiguous,
                z_wrong, z_healthy);
    // the producer reports what the wander left: A_0's spread, not noise
    EXPECT_GT(pmin, 3e-4);
    EXPECT_GE(isolable, 30);
    EXPECT_EQ(right, isolable);
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(healthy, 0);
    // without the floors the same cases come out ambiguous or wrong
    EXPECT_GE(z_ambiguous + z_wrong, isolable / 2);
}

TEST(FdiFloors, SixPositionResidIsInSampleABoardBeyondItIsStillMisjudgedSometimes)
{
    // The limit (docs/fdi.md "Floors"): the same boards, but the truth is the
    // wandered board itself, whose A_0 axis the calibration also got wrong by
    // what the in-sample residual cannot show (the six poses fit A_0's four
    // parameters with two to spare). The floors still cut the misjudgements;
    // they do not remove them.
    int right = 0, wrong = 0, healthy = 0, z_right = 0, z_wrong = 0, z_healthy = 0;
    for (int t = 0; t < 40; t++) {
        const int k = t % 3;
        const FloorTrial a = floor_trial(300 + uint64_t(t), k, 40.0, true, false);
        const FloorTrial z = floor_trial(300 + uint64_t(t), k, 40.0, false, false);
        right += a.got == k;
        wrong += a.got >= 0 && a.got != k;
        healthy += a.healthy_iso > 0;
        z_right += z.got == k;
        z_wrong += z.got >= 0 && z.got != k;
        z_healthy += z.healthy_iso > 0;
    }
    std::printf("wandered board, 40 boards: with floors %d right, %d wrong, %d healthy isolations; "
                "without %d right, %d wrong, %d healthy isolations\n",
                right, wrong, healthy, z_right, z_wrong, z_healthy);
    EXPECT_GT(right, z_right);
    EXPECT_LT(2 * (wrong + healthy), z_wrong + z_healthy);
    EXPECT_GT(wrong + healthy, 0) << "if the floors now cover this, say so in docs/fdi.md";
}
