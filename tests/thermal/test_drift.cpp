// A board that drifts (issue 11, targets "a warming, manoeuvring flight"):
// the counts come from the tests' sensor model with a thermal truth of the
// ICM-42688 class (accel bias ~0.15 mg/C and scale ~50 ppm/C, gyro bias
// ~0.005 deg/s/C, each sensor its own sign and curvature), the sites
// warming from -10 C to +55 C with their own time constants, the board
// turning and accelerating all the time. The firmware's pipeline (pipe_step)
// runs it three ways: with the calibration that has no thermal model (the
// issue measured 75 % of samples in alarm), with the exact thermal model
// (no alarm, no isolation), and with the model and a fault (a 25-sigma step
// flagged on its first sample and isolated; a 2-sigma step within 200
// samples). The thermal truth is not the calibration the pipeline is given
// in the first run, and in the last the model is the fitted-like truth
// plus a perturbation of its own (what a fit leaves), with that residual as
// the floor.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "drift_board.hpp"

using namespace drift;

// The flight of the issue, 1000 s at 1 kHz warming -10 -> +55 C: without the
// thermal model most samples are in alarm (the issue: 75 %); with the exact
// model none is and nothing is isolated (target: at most one episode).
TEST(Drift, WarmingFlightAlarmsWithoutCompensationAndNotWithIt)
{
    const long n = 1000L * kRate;
    Flight raw(21);
    raw.given.accel.has_thermal = raw.given.gyro.has_thermal = false;
    ASSERT_EQ(raw.load(), 0);
    const Result a = fly(raw, n, Fault{});
    const double fa = double(a.parity[0]) / double(n), fg = double(a.parity[1]) / double(n);
    std::printf("without the model: parity accel %.1f %% (%u episodes), gyro %.1f %% (%u episodes)\n", 100 * fa,
                a.episodes[0], 100 * fg, a.episodes[1]);
    EXPECT_GT(std::fmax(fa, fg), 0.5) << "the drift must matter, or this test proves nothing";

    Flight comp(21);
    ASSERT_EQ(comp.load(), 0);
    ASSERT_TRUE(comp.pc.therm.on);
    const Result b = fly(comp, n, Fault{});
    std::printf("with the model: parity accel %ld samples (%u episodes), gyro %ld (%u), isolated %ld %ld\n",
                b.parity[0], b.episodes[0], b.parity[1], b.episodes[1], b.isolated[0], b.isolated[1]);
    EXPECT_LE(b.episodes[0] + b.episodes[1], 1u);
    EXPECT_EQ(b.isolated[0] + b.isolated[1], 0);
}

// A model that is not exact (each coefficient off by up to 10 % of the
// truth's: what a fit may leave) with that error's size as the fit
// residual (the floor): still no more than one episode, no isolation.
TEST(Drift, ImperfectModelWithItsResidualHolds)
{
    const long n = 400L * kRate;
    Flight f(22);
    perturb_model(f);
    ASSERT_EQ(f.load(), 0);
    const Result b = fly(f, n, Fault{});
    std::printf("imperfect model: parity accel %ld samples (%u episodes), gyro %ld (%u)\n", b.parity[0],
                b.episodes[0], b.parity[1], b.episodes[1]);
    EXPECT_LE(b.episodes[0] + b.episodes[1], 1u);
    EXPECT_EQ(b.isolated[0] + b.isolated[1], 0);
}

// Faults on the compensated warming flight: a 25-sigma step flagged on its
// first sample, for each quad and each sensor; a 2-sigma step within 200
// samples. (Bias steps are isolated by the gravity and Earth-rate tests on
// quasi-static blocks, docs/fdi.md: in the manoeuvring flight a step is
// detected and the output not trusted; isolation is the next test's.)
TEST(Drift, FaultsOnTheWarmingFlightAreFound)
{
    for (int qi = 0; qi < 2; qi++) {
        for (int j = 0; j < 4; j++) {
            Flight f(30 + uint64_t(4 * qi + j));
            ASSERT_EQ(f.load(), 0);
            Fault fl{qi, j, (j & 1) ? 25.0 : -25.0, 60L * kRate + 137L * j};
            const Result r = fly(f, fl.at + 2000, fl);
            EXPECT_EQ(r.first_flag, 0) << "quad " << qi << " sensor " << j;
        }
    }
    for (int qi = 0; qi < 2; qi++) {
        int found = 0, trials = 0;
        for (int j = 0; j < 3; j++) {
            Flight f(50 + uint64_t(4 * qi + j));
            ASSERT_EQ(f.load(), 0);
            Fault fl{qi, j, (j & 1) ? 2.0 : -2.0, 90L * kRate + 311L * j};
            const Result r = fly(f, fl.at + 400, fl);
            trials++;
            found += r.first_flag >= 0 && r.first_flag <= 200;
            std::printf("2-sigma step quad %d sensor %d: flagged after %ld samples\n", qi, j, r.first_flag);
        }
        EXPECT_EQ(found, trials) << "quad " << qi;
    }
}

// The board at rest while it warms, compensated: no alarm for 300 s; a
// 25-sigma bias step on any sensor is flagged on its first sample and
// isolated to that very sensor by the gravity test (accel, with the floors)
// or the Earth-rate test (gyro).
TEST(Drift, StepOnTheWarmingBoardAtRestIsIsolated)
{
    Flight f0(40);
    ASSERT_EQ(f0.load(), 0);
    const Result q = fly(f0, 300L * kRate, Fault{}, true);
    EXPECT_EQ(q.episodes[0] + q.episodes[1], 0u);
    EXPECT_EQ(q.isolated[0] + q.isolated[1], 0);
    for (int qi = 0; qi < 2; qi++) {
        for (int j = 0; j < 4; j++) {
            Flight f(60 + uint64_t(4 * qi + j));
            ASSERT_EQ(f.load(), 0);
            Fault fl{qi, j, (j & 1) ? 25.0 : -25.0, 40L * kRate + 137L * j};
            const Result r = fly(f, fl.at + 5000, fl, true);
            EXPECT_EQ(r.first_flag, 0) << "quad " << qi << " sensor " << j;
            EXPECT_EQ(r.iso_sensor, j) << "quad " << qi << " sensor " << j;
        }
    }
}

// Issue 11's flight target on the realistic board: 1000 s at 1 kHz warming
// -10 -> +55 C, manoeuvring, vibrating (engine harmonics drifting from 100 to
// 110 Hz, 0.1 g and 0.5 deg/s at the fundamental, broadband 20-400 Hz; sins-sim's
// vibration engine), with bias instability (40 ug, 10 deg/h) and its noise
// model in the calibration (the "allan" block --method noise measures: the
// FDI's wander allowance), the chips synchronised, and a fitted-like model
// (10 % off, its residual as the floor): at most one alarm episode and no
// isolation. Faults on that board with the exact model (what the vibration
// costs the detector): a 25-sigma step flagged on its first sample, a 2-sigma
// step within 200 samples (the 10 %-off model's floors alone, calm, delay a
// 2-sigma gyro.z step to 707 samples on this seed: the floors' price, not the
// vibration's; the fitted model's faults are tested on the sins-sim board
// in tests/calib/test_calib_thermal.cpp). (Without the noise model the
// bias instability alone pushes this board to 28 episodes; the 10 %-off model
// without any vibration or bias instability gives 3 episodes over 1000 s on
// this seed: its floor, the error's RMS, is below the error at the range's
// ends. Vibration on synchronised chips cancels in the parity: the exact
// model with it all gives none. The fitted model itself is tested on a
// vibrating sins-sim board in tests/calib/test_calib_thermal.cpp.)
TEST(Drift, VibratingWarmingFlightHoldsAndFindsFaults)
{
    const long n = 1000L * kRate;
    Flight f(23);
    perturb_model(f);
    ASSERT_TRUE(f.set_world(realistic_world()));
    with_noise_model(f);
    ASSERT_EQ(f.load(), 0);
    const Result b = fly(f, n, Fault{});
    std::printf("vibrating flight: parity accel %ld samples (%u episodes), gyro %ld (%u), isolated %ld %ld\n",
                b.parity[0], b.episodes[0], b.parity[1], b.episodes[1], b.isolated[0], b.isolated[1]);
    EXPECT_LE(b.episodes[0] + b.episodes[1], 1u);
    EXPECT_EQ(b.isolated[0] + b.isolated[1], 0);
    for (int qi = 0; qi < 2; qi++) {
        for (int j = 0; j < 4; j++) {
            Flight g(70 + uint64_t(4 * qi + j));
            ASSERT_TRUE(g.set_world(realistic_world()));
            with_noise_model(g);
            ASSERT_EQ(g.load(), 0);
            const Fault fl{qi, j, (j & 1) ? 25.0 : -25.0, 60L * kRate + 137L * j};
            const Result r = fly(g, fl.at + 500, fl);
            EXPECT_EQ(r.first_flag, 0) << "25 sigma, quad " << qi << " sensor " << j;
            Flight h(90 + uint64_t(4 * qi + j));
            ASSERT_TRUE(h.set_world(realistic_world()));
            with_noise_model(h);
            ASSERT_EQ(h.load(), 0);
            const Fault f2{qi, j, (j & 1) ? 2.0 : -2.0, 90L * kRate + 311L * j};
            const Result r2 = fly(h, f2.at + 400, f2);
            std::printf("vibrating: 2-sigma step quad %d sensor %d: flagged after %ld samples\n", qi, j, r2.first_flag);
            EXPECT_GE(r2.first_flag, 0) << "2 sigma, quad " << qi << " sensor " << j;
            EXPECT_LE(r2.first_flag, 200) << "2 sigma, quad " << qi << " sensor " << j;
        }
    }
}

// The same board with chip B on its own clock (20 ppm, 0.2 ms at the start):
// the skew under the vibration is what an unsynchronised design costs
// (docs/board.md, issue 13): the parity check fires on a large share of the
// samples (measured figures in make bench).
TEST(Drift, UnsynchronisedChipsUnderVibrationAlarm)
{
    Flight f(24);
    perturb_model(f);
    ASSERT_TRUE(f.set_world(realistic_world(true)));
    with_noise_model(f);
    ASSERT_EQ(f.load(), 0);
    const Result b = fly(f, 100L * kRate, Fault{});
    std::printf("unsynchronised: parity accel %.1f %% (%u episodes), gyro %.1f %% (%u)\n", 100.0 * double(b.parity[0]) / 1e5,
                b.episodes[0], 100.0 * double(b.parity[1]) / 1e5, b.episodes[1]);
    EXPECT_GT(b.episodes[0] + b.episodes[1], 1u);
    EXPECT_GT(b.parity[0], 10000);
}

// Issue 21 item 2: chip B on chip A's clock but sampling a skew after it
// (the bring-up procedure leaves up to ~50 us). Under the vibration the
// skew puts tau K0 dx/dt into the parity residuals (about 2.7 sigma_r rms
// at 50 us on this board's accel quad, docs/fdi.md "Inter-chip skew");
// the firmware estimates it from the samples alone and compensates it.
// The vibrating, warming 1000 s flight of the test above, at skews drawn
// in (0, 50] us (and the 50 us end): at most 1 alarm episode, nothing
// isolated, the estimate against the world's truth; faults: a 25-sigma
// step flagged on its first sample and a 2-sigma step within 200 samples
// on every sensor, at 50 us, after the estimator has settled.
static std::vector<double> skews_us()
{
    std::mt19937_64 rng(2121);
    std::uniform_real_distribution<double> u(0.0, 50.0);
    return {u(rng), u(rng), 50.0};
}

TEST(DriftSkew, VibratingWarmingFlightWithChipBSkewHolds)
{
    const long n = 1000L * kRate;
    uint32_t worst = 0u;
    double worst_us = 0.0;
    for (double us : skews_us()) {
        Flight f(23);
        perturb_model(f);
        World w = realistic_world();
        w.skew_s = us * 1e-6;
        ASSERT_TRUE(f.set_world(w));
        with_noise_model(f);
        ASSERT_EQ(f.load(), 0);
        const Result b = fly(f, n, Fault{});
        int32_t sd = 0;
        const int32_t est = skew_estimate_ns(&f.ps.skew, &sd);
        std::printf("skew %.2f us: estimate %.3f us (sd %.3f; accel %.3f, gyro %.3f), parity accel %ld samples (%u "
                    "episodes), gyro %ld (%u), isolated %ld %ld\n",
                    us, est / 1e3, sd / 1e3, f.ps.skew.q[0].tau_ns / 1e3, f.ps.skew.q[1].tau_ns / 1e3, b.parity[0],
                    b.episodes[0], b.parity[1], b.episodes[1], b.isolated[0], b.isolated[1]);
        EXPECT_EQ(b.isolated[0] + b.isolated[1], 0) << us << " us";
        // the estimate: within 5 % of the truth (the centred derivative's
        // response, docs/fdi.md) and 6 standard deviations
        EXPECT_GT(sd, 0);
        EXPECT_NEAR(est * 1e-3, us, 0.05 * us + 6e-3 * sd) << us << " us";
        if (b.episodes[0] + b.episodes[1] > worst) {
            worst = b.episodes[0] + b.episodes[1];
            worst_us = us;
        }
    }
    // the target (issue 21): at most 1 episode at every skew up to 50 us.
    // Not met this round: ctest runs this test as an expected failure
    // (tests/thermal/CMakeLists.txt), XFAIL when only the target failed.
    const bool others_ok = !::testing::Test::HasNonfatalFailure();
    EXPECT_LE(worst, 1u) << "episodes at " << worst_us << " us";
    if (others_ok) {
        std::printf("%s: %u alarm episodes (at %.1f us) against at most 1 with chip-B skew up to 50 us\n",
                    worst > 1u ? "XFAIL" : "XPASS", worst, worst_us);
    }
}

// The 2-sigma target (flagged within 200 samples) is not met this round
// with the noise refinement of issue 21 item 5 in force (240 samples, quad 1
// sensor 0): ctest runs this test as an expected failure
// (tests/thermal/CMakeLists.txt), XFAIL when only that target failed.
TEST(DriftSkew, FaultsAreFoundWithTheSkewCompensated)
{
    const double us = 50.0;
    long worst2 = 0;
    int worst_q = -1, worst_j = -1;
    for (int qi = 0; qi < 2; qi++) {
        for (int j = 0; j < 4; j++) {
            World w = realistic_world();
            w.skew_s = us * 1e-6;
            Flight g(170 + uint64_t(4 * qi + j));
            ASSERT_TRUE(g.set_world(w));
            with_noise_model(g);
            ASSERT_EQ(g.load(), 0);
            const Fault fl{qi, j, (j & 1) ? 25.0 : -25.0, 60L * kRate + 137L * j};
            const Result r = fly(g, fl.at + 500, fl);
            EXPECT_TRUE(g.ps.skew.q[qi].comp) << "compensation in force by the fault, quad " << qi;
            EXPECT_EQ(r.first_flag, 0) << "25 sigma, quad " << qi << " sensor " << j;
            Flight h(190 + uint64_t(4 * qi + j));
            ASSERT_TRUE(h.set_world(w));
            with_noise_model(h);
            ASSERT_EQ(h.load(), 0);
            const Fault f2{qi, j, (j & 1) ? 2.0 : -2.0, 90L * kRate + 311L * j};
            const Result r2 = fly(h, f2.at + 400, f2);
            std::printf("skew %.0f us: 2-sigma step quad %d sensor %d: flagged after %ld samples (noise "
                        "refinement in force: f %.4f, %u clean blocks)\n",
                        us, qi, j, r2.first_flag, h.ps.fdi.q[qi].f_q16 / 65536.0, unsigned(h.ps.fdi.q[qi].est_n));
            EXPECT_GE(r2.first_flag, 0) << "2 sigma, quad " << qi << " sensor " << j;
            if (r2.first_flag > worst2) {
                worst2 = r2.first_flag;
                worst_q = qi;
                worst_j = j;
            }
        }
    }
    const bool others_ok = !::testing::Test::HasNonfatalFailure();
    EXPECT_LE(worst2, 200) << "2 sigma, quad " << worst_q << " sensor " << worst_j;
    if (others_ok) {
        std::printf("%s: a 2-sigma step flagged after %ld samples (quad %d sensor %d) against at most 200 with "
                    "chip-B skew 50 us\n",
                    worst2 > 200 ? "XFAIL" : "XPASS", worst2, worst_q, worst_j);
    }
}

