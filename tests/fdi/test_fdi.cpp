// FDI: detection (the targets themselves: false alarms, first-sample, 2-sigma
// and drift detection), false alarms with and without lever-arm compensation,
// per-sensor checks, isolation, reconfiguration, readmission, the nominal
// gyro axes of a six-position calibration. Synthetic
// boards from fdi_sim.hpp (fixed seeds); every assertion is a behaviour or
// an accuracy bound from docs/fdi.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <initializer_list>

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

double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The detection theory of the board in force (docs/fdi.md section 1): the
// residual row c_rj (output units per count) and the calibrated noise give
// sigma_r; a step of A sigma_j on sensor j moves r by mu_j = A sigma_j |c_rj|
// / sigma_r; with the threshold k sigma_r the first faulty sample is flagged
// with probability Phi(mu_j - k) + Phi(-mu_j - k) (Gaussian residual: the
// rounding of 1-count gyro noise makes the tails lighter, by < 0.001 % here).
struct Theory {
    double k = 0, sr = 0;
    double mu[4] = {0, 0, 0, 0};
    double p0[4] = {0, 0, 0, 0};
};

Theory theory(const Board &b, int quad, double a_axis, double a_diag)
{
    const quad_coef_t &c = quad == FDI_ACCEL ? b.pc.accel : b.pc.gyro;
    const int f = quad == FDI_ACCEL ? 20 : 21;
    double cr[4], s2 = 0;
    for (int j = 0; j < 4; j++) {
        cr[j] = std::ldexp(double(c.c[QUAD_ROW_R][j]), -int(c.shift) - f);
        s2 += std::pow(cr[j] * b.sigma_cal(quad, j), 2);
    }
    Theory t;
    t.sr = std::sqrt(s2);
    t.k = std::ldexp(double(b.pc.fdi.q[quad].p.thr_q), -f) / t.sr;
    for (int j = 0; j < 4; j++) {
        t.mu[j] = (j == 3 ? a_diag : a_axis) * b.sigma_cal(quad, j) * std::fabs(cr[j]) / t.sr;
        t.p0[j] = phi(t.mu[j] - t.k) + phi(-t.mu[j] - t.k);
    }
    return t;
}

// The same probability exactly, for the board in its present state at rest
// (the true readings constant from sample to sample): each sensor's count is
// its reading plus Gaussian noise, rounded (fdi_sim.hpp), so r is a weighted
// sum of four lattice variables; with 1-count gyro noise the lattice is
// coarse (the diagonal's count step is 0.68 sigma_r) and the tail depends on
// where the readings sit between counts, which the smooth theory above
// averages out. Counts of sensors x, y, z enumerated over +-(9 sigma + 1),
// the diagonal's summed in closed form. dy: added to sensor js's reading (a
// step). The residual is the coefficient row applied to the counts (exact
// but for its last-bit rounding).
double exact_flag_p(Board &b, int quad, int js, double dy)
{
    const quad_coef_t &c = quad == FDI_ACCEL ? b.pc.accel : b.pc.gyro;
    const int f = quad == FDI_ACCEL ? 20 : 21;
    const int32_t zero[4] = {0, 0, 0, 0};
    quad_out_t o{};
    quad_run(&c, zero, &o);
    double cr[4], y[4], sg[4];
    for (int j = 0; j < 4; j++) {
        cr[j] = std::ldexp(double(c.c[QUAD_ROW_R][j]), -int(c.shift) - f);
        y[j] = b.sensor_true(quad, j) + (j == js ? dy : 0.0);
        sg[j] = b.nc[quad][j];
    }
    const double r0 = std::ldexp(double(o.r), -f), thr = std::ldexp(double(b.ps.fdi.q[quad].thr_q), -f);
    auto pc = [&](int j, double cnt) { // P(count == cnt)
        return 0.5 * (std::erfc(-(cnt + 0.5 - y[j]) / (sg[j] * std::sqrt(2.0))) -
                      std::erfc(-(cnt - 0.5 - y[j]) / (sg[j] * std::sqrt(2.0))));
    };
    auto below = [&](double cnt) { return 0.5 * std::erfc((y[3] - cnt) / (sg[3] * std::sqrt(2.0))); }; // P(m < cnt)
    auto above = [&](double cnt) { return 0.5 * std::erfc((cnt - y[3]) / (sg[3] * std::sqrt(2.0))); }; // P(m > cnt)
    int lo[3], hi[3];
    for (int j = 0; j < 3; j++) {
        lo[j] = int(std::floor(y[j] - 9.0 * sg[j] - 1.0));
        hi[j] = int(std::ceil(y[j] + 9.0 * sg[j] + 1.0));
    }
    double p = 0;
    for (int a = lo[0]; a <= hi[0]; a++) {
        const double pa = pc(0, a);
        for (int e = lo[1]; e <= hi[1]; e++) {
            const double pe = pa * pc(1, e);
            for (int g = lo[2]; g <= hi[2]; g++) {
                const double part = r0 + cr[0] * a + cr[1] * e + cr[2] * g;
                // counts of sensor 0 that keep |part + cr3 m| <= thr
                double m1 = (-thr - part) / cr[3], m2 = (thr - part) / cr[3];
                if (m1 > m2) std::swap(m1, m2);
                const double first = std::ceil(m1), last = std::floor(m2);
                p += pe * pc(2, g) * (below(first - 0.5) + above(last + 0.5));
            }
        }
    }
    return p;
}

// Steps of `sig` calibrated sigmas (sign alternating) on sensor j of quad:
// trials from one quiet snapshot, each one healthy sample, then the faulty
// one (delay 0) and the next (delay 1). Counts trials flagged at delay 0 and
// at delay <= 1 by the parity flag; a trial whose healthy sample already
// flags (a false alarm, ~1e-7) is not counted.
struct StepCount {
    long used = 0, d0 = 0, d1 = 0;
};

StepCount step_trials(Board &b, int quad, int j, double sig, long trials)
{
    const pipe_state_t start = b.ps; // the board as loaded (every sensor's trials begin there)
    b.fault = Fault{};
    run(b, 600);
    const pipe_state_t snap = b.ps;
    StepCount s;
    for (long t = 0; t < trials; t++) {
        b.ps = snap;
        b.fault = Fault{};
        b.step(); // absorbs the snapshot's time stamp (a "late" sample)
        if (detected(b.flags, quad)) continue;
        b.fault.type = F_STEP;
        b.fault.quad = quad;
        b.fault.sensor = j;
        b.fault.size = ((t & 1) ? 1.0 : -1.0) * sig * b.sigma_cal(quad, j);
        b.fault.start = b.n;
        s.used++;
        const bool a = parity_flag(b.step(), quad);
        const bool c = parity_flag(b.step(), quad);
        s.d0 += a;
        s.d1 += (a || c);
    }
    b.fault = Fault{};
    b.ps = start;
    return s;
}

// A board of the detection tests: the sensors' noise equal in SI units (the
// targets' premise, docs/fdi.md "Why 5.36"), no noise model, floors or
// nominal axes, so the threshold in force is 5.36 sigma_r exactly.
void detect_board(Board &b)
{
    ASSERT_EQ(b.equal_si_noise(), 0);
    for (int q = 0; q < 2; q++) {
        ASSERT_FALSE(b.pc.fdi.q[q].p.wander);
        ASSERT_EQ(b.pc.fdi.q[q].p.runc_q16, 0);
        ASSERT_EQ(b.pc.fdi.q[q].p.cus_k_q16, FDI_CUSUM_K_Q16);
    }
}

// First-sample detection of steps of A_axis (x, y, z) or A_diag (0) sigma on
// the sensors `js` of quad: >= 99.9 % each (the target), `trials` each.
void first_sample(int quad, std::initializer_list<int> js, double a, long trials)
{
    Board b(11);
    detect_board(b);
    const Theory th = theory(b, quad, 21.0, 12.0);
    EXPECT_NEAR(th.k, FDI_K_THR_X100 / 100.0, 1e-3);
    for (const int j : js) {
        const StepCount s = step_trials(b, quad, j, a, trials);
        const double p0 = double(s.d0) / double(s.used), p1 = double(s.d1) / double(s.used);
        const double se = std::sqrt(th.p0[j] * (1.0 - th.p0[j]) / double(s.used));
        const double dy = a * b.sigma_cal(quad, j);
        const double ex = 0.5 * (exact_flag_p(b, quad, j, dy) + exact_flag_p(b, quad, j, -dy));
        std::printf("%s sensor %d, %.0f sigma: delay 0 %.5f (%ld missed of %ld; theory %.5f +- %.5f, mu %.3f "
                    "sigma_r, k %.3f; exact at rest %.5f), delay <= 1 %.6f\n",
                    quad == FDI_ACCEL ? "accel" : "gyro", j, a, p0, s.used - s.d0, s.used, th.p0[j], se, th.mu[j],
                    th.k, ex, p1);
        EXPECT_GE(s.used, trials - 2);
        EXPECT_GE(p0, 0.999) << "sensor " << j << ": the target, on the first faulty sample";
    }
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

// False alarms: the target is at most 1 per 10^7 samples per quad, with
// the board's true noise 5 % above what its calibration states (issue 21
// item 5: the thresholds start from the calibration's noise and the board
// refines them from the residual's own spread, fdi.c fdi_refine). Theory
// (docs/fdi.md "Why 5.36"): once refined, a Gaussian residual crosses 5.36
// sigma_r with probability 2 Q(5.36) = 8.3e-8 per sample (7.8e-8 for the
// 1-count gyros); the CUSUM adds < 1e-9; at the calibration's thresholds it
// would be 2 Q(5.36 / 1.05) = 3.3e-7. Asserted two ways per quad:
// - by direct count: at most 1 alarm (rising edge of the parity flag) in
//   the 10^7 samples. The count is Poisson of mean 0.83 (P(> 1) = 0.20 per
//   quad at the target's rate, 0.84 at the calibration's thresholds);
// - from the residual's own tail: the count beyond 4 sigma_r (expected 633,
//   +-4 %) gives the tail's effective sigma to 0.3 %, and the rate at k =
//   5.36 follows from it to +-7 %: at most 1e-7. The count beyond 4.5 must
//   not exceed that sigma's (a tail heavier than Gaussian shows there).
// The refinement's factor must have found the 5 % (within 1 %: its standard
// error is 0.2 %). Seeds: those these tests always had (2 static, 3 rotating).
namespace {

// Q(x) = P(N(0,1) > x) and its inverse (bisection; x in [0, 10]).
double q_tail(double x) { return 0.5 * std::erfc(x / std::sqrt(2.0)); }
double q_inv(double p)
{
    double lo = 0.0, hi = 10.0;
    for (int i = 0; i < 100; i++) {
        const double m = 0.5 * (lo + hi);
        (q_tail(m) > p ? lo : hi) = m;
    }
    return 0.5 * (lo + hi);
}

struct TailRate {
    double rate[2] = {0, 0}; // from the tail, per sample
    unsigned alarms[2] = {0, 0};
    unsigned spike_alarms[2] = {0, 0}; // alarms raised on a spike's sample
    unsigned spikes_flagged[2] = {0, 0};
    double f[2] = {0, 0}; // the refinement's factor at the end
    double wmax = 0;
};

// n samples of board b as it is: per quad the false-alarm rate from the
// residual's tail, the alarms counted (those on a spike's sample apart),
// z's rms (1 within 3 %), no isolation. With `assert_target`: the target
// (above) asserted both ways.
TailRate false_alarms(Board &b, const char *what, long n, bool assert_target)
{
    double z2[2] = {0, 0};
    long t40[2] = {0, 0}, t45[2] = {0, 0};
    uint32_t any = 0;
    TailRate tr;
    for (long i = 0; i < n; i++) {
        unsigned before[2] = {b.ps.fdi.st.q[0].alarms, b.ps.fdi.st.q[1].alarms};
        const int64_t at = b.n;
        const uint32_t fl = b.step();
        any |= fl;
        for (int q = 0; q < 2; q++) {
            const double z = b.ps.fdi.st.q[q].z_q16 / 65536.0;
            z2[q] += z * z;
            t40[q] += std::fabs(z) > 4.0;
            t45[q] += std::fabs(z) > 4.5;
            bool spike = false;
            for (const auto &sp : b.spikes) spike |= sp.n == at && sp.quad == q;
            if (spike) {
                tr.spikes_flagged[q] += parity_flag(fl, q);
                tr.spike_alarms[q] += b.ps.fdi.st.q[q].alarms - before[q];
            }
        }
        tr.wmax = std::fmax(tr.wmax, norm(b.w_true));
    }
    for (int q = 0; q < 2; q++) {
        const double zr = std::sqrt(z2[q] / double(n));
        // the tail's sigma: the one whose Gaussian puts t40 beyond 4.0
        const double sig = 4.0 / q_inv(double(t40[q]) / (2.0 * double(n)));
        tr.rate[q] = 2.0 * q_tail(5.36 / sig);
        const double e45 = 2.0 * double(n) * q_tail(4.5 / sig);
        tr.alarms[q] = b.ps.fdi.st.q[q].alarms;
        tr.f[q] = b.ps.fdi.q[q].f_q16 / 65536.0;
        const unsigned fa = tr.alarms[q] - tr.spike_alarms[q];
        std::printf("%s, quad %d, %ld samples: beyond 4.0 sigma %ld (Gaussian %.0f), beyond 4.5 %ld (%.1f from the "
                    "tail's sigma %.4f): rate at 5.36 %.3g per sample (target 1e-7); %u alarms (%u of them on a "
                    "spike, %u spikes flagged): direct count %.3g per sample; refined noise factor %.4f, z rms %.4f\n",
                    what, q, n, t40[q], 2.0 * double(n) * q_tail(4.0), t45[q], e45, sig, tr.rate[q], tr.alarms[q],
                    tr.spike_alarms[q], tr.spikes_flagged[q], double(fa) / double(n), tr.f[q], zr);
        if (!assert_target) continue;
        EXPECT_NEAR(zr, 1.0, 0.03) << what << ", quad " << q;
        EXPECT_GT(t40[q], 300) << what << ", quad " << q << ": a tail to measure";
        EXPECT_LE(tr.rate[q], 1e-7) << what << ", quad " << q << ": the target from the tail";
        EXPECT_LE(double(fa), 1e-7 * double(n)) << what << ", quad " << q << ": the target by direct count";
        // one-sided: a tail heavier than the Gaussian's fails (the 1-count
        // gyros' rounding at rest makes theirs lighter)
        EXPECT_LE(double(t45[q]), e45 + 3.5 * std::sqrt(e45) + 1.0)
            << what << ", quad " << q << ": the tail beyond 4.5 no heavier than the Gaussian's";
    }
    EXPECT_EQ(any & (0xFFu << 4), 0u) << what << ": no sensor isolated";
    return tr;
}

// The board of the false-alarm tests: noise 5 % above its calibration's.
constexpr double kNoiseOver = 1.05;

} // namespace

TEST(FdiFalseAlarm, StaticAtMostOnePer1e7SamplesPerQuadOnEstimatedNoise)
{
    // what failed before the refinement (issue 21: 1.21e-7 with 1 % more
    // noise): the calibration's thresholds alone, 2 10^6 samples
    {
        Board c(2);
        c.noise_over_cal(kNoiseOver);
        c.pc.fdi.q[0].p.refine = c.pc.fdi.q[1].p.refine = false;
        const TailRate t = false_alarms(c, "static, refinement off", 2000000, false);
        for (int q = 0; q < 2; q++) {
            EXPECT_GT(t.rate[q], 2e-7) << "quad " << q << ": without the refinement the target is missed";
            EXPECT_EQ(t.f[q], 1.0);
        }
    }
    Board b(2);
    b.noise_over_cal(kNoiseOver);
    const TailRate t = false_alarms(b, "static", 10000000, true);
    for (int q = 0; q < 2; q++) EXPECT_NEAR(t.f[q], kNoiseOver, 0.01) << "quad " << q;
}

// The same, rotating at up to 10 rad/s with the lever arms (R = 2 cm)
// compensated. What the compensation leaves in the accel residual (the gyro
// noise through 2 w^T M_j dw, the estimated wdot through the misalignments'
// tangential terms) is below 0.04 sigma_r at 10 rad/s: z's rms within 0.1 %
// of the static one by theory, so the same 0.83 per 10^7. Without the
// compensation the centripetal terms (0.5 R |w|^2, up to 60 sigma_r) flood
// the test: that is what makes this one able to fail.
TEST(FdiFalseAlarm, RotatingCompensatedAtMostOnePer1e7SamplesPerQuadOnEstimatedNoise)
{
    Board b(3);
    b.rotating = true;
    b.noise_over_cal(kNoiseOver);
    const TailRate t = false_alarms(b, "rotating", 10000000, true);
    for (int q = 0; q < 2; q++) EXPECT_NEAR(t.f[q], kNoiseOver, 0.01) << "quad " << q;
    EXPECT_GT(t.wmax, 8.0);
    EXPECT_LE(t.wmax, 10.0 + 1e-4) << "10 rad/s plus Earth rate";
    Board c(3);
    c.rotating = true;
    c.pc.lever.on = false;
    int flagged = 0;
    for (int i = 0; i < 20000; i++) flagged += parity_flag(c.step(), FDI_ACCEL);
    EXPECT_GT(flagged, 5000);
}

// Rare outliers (issue 21: 15-sigma outliers, 4 in 10^7 samples, passed the
// tail test): a single-sample spike of 15 sigma on one sensor is a fault of
// one sample, and the detector treats it as one. It cannot be told from the
// first sample of a step (which the first-sample target must flag), so it
// is flagged on its sample when it crosses the threshold (axis sensor: 15 /
// sqrt(6) = 6.1 sigma_r, flagged with probability Phi(6.1 - 5.36) = 0.78;
// diagonal 10.6 sigma_r: always), counted as one alarm, the flag held 64
// samples (state "detected, not trusted"), then cleared; no sensor is
// isolated (the noise test needs 7 outliers in a block, the gravity and
// Earth-rate tests see 15/256 sigma in a block mean); the blocks it falls in
// teach the noise refinement nothing. So the direct count sees the spikes
// (at the 4 in 10^7 the tail extrapolation did not: 4 samples
// beyond 4 sigma_r among 633) and the rest of the run keeps the target.
// Here 40 spikes in 2 10^6 samples (the behaviour per spike is the same),
// each on a random sensor and quad, at least 8000 samples apart.
TEST(FdiFalseAlarm, RareOutliersFlaggedOneAlarmEachNeverIsolatedNotLearnt)
{
    Board b(4);
    b.noise_over_cal(kNoiseOver);
    std::mt19937_64 rng(44);
    const long n = 2000000;
    const int ns = 40;
    double expect[2] = {0, 0};
    int per[2] = {0, 0};
    for (int i = 0; i < ns; i++) {
        const int q = int(rng() % 2), j = int(rng() % 4);
        const double sz = ((rng() & 1) ? 15.0 : -15.0) * kNoiseOver * b.sigma_cal(q, j);
        b.spikes.push_back({int64_t(40000 + i * 48000 + int64_t(rng() % 40000)), q, j, sz});
        per[q]++;
        expect[q] += j == 3 ? 1.0 : phi(15.0 / std::sqrt(6.0) - 5.36);
    }
    const TailRate t = false_alarms(b, "spikes", n, false);
    for (int q = 0; q < 2; q++) {
        std::printf("quad %d: %d spikes, %u flagged (theory %.1f), %u alarms on them, %u other alarms\n", q, per[q],
                    t.spikes_flagged[q], expect[q], t.spike_alarms[q], t.alarms[q] - t.spike_alarms[q]);
        EXPECT_NEAR(double(t.spikes_flagged[q]), expect[q], 4.0 * std::sqrt(expect[q] * 0.25) + 1.0) << "quad " << q;
        EXPECT_EQ(t.spike_alarms[q], t.spikes_flagged[q]) << "quad " << q << ": one alarm per flagged spike";
        EXPECT_LE(double(t.alarms[q] - t.spike_alarms[q]), 1e-7 * double(n) + 1.0) << "quad " << q;
        EXPECT_GT(double(t.alarms[q]) / double(n), 1e-7) << "quad " << q << ": the direct count does";
        EXPECT_NEAR(t.f[q], kNoiseOver, 0.01) << "quad " << q << ": the refinement did not learn the spikes";
        EXPECT_EQ(b.ps.fdi.st.q[q].state, FDI_ST_OK) << "quad " << q;
    }
}

// First-sample detection: the target is 99.9 % of 21-sigma steps on an axis
// sensor and of 12-sigma steps on the diagonal flagged on the first faulty
// sample, asserted per sensor. Theory (equal noise, the board's own
// coefficients printed beside each figure): an axis step reaches r as
// 21/sqrt(6) = 8.57 sigma_r, so Phi(8.57 - 5.36) = 99.934 %; the diagonal's
// as 12/sqrt(2) = 8.49 sigma_r, 99.911 %. The misses expected are 0.66 and
// 0.89 per mille against the target's 1.0: 10^5 trials per axis sensor
// resolve the axis margin (66 +- 8 misses against 100 allowed, 4 sigma),
// 10^6 per diagonal the diagonal's (890 +- 30 against 1000, 3.7 sigma).
TEST(FdiDetect, Step21SigmaAccelAxisOnFirstSample) { first_sample(FDI_ACCEL, {0, 1, 2}, 21.0, 100000); }
TEST(FdiDetect, Step12SigmaAccelDiagonalOnFirstSample) { first_sample(FDI_ACCEL, {3}, 12.0, 1000000); }
TEST(FdiDetect, Step21SigmaGyroAxisOnFirstSample) { first_sample(FDI_GYRO, {0, 1, 2}, 21.0, 100000); }
TEST(FdiDetect, Step12SigmaGyroDiagonalOnFirstSample) { first_sample(FDI_GYRO, {3}, 12.0, 1000000); }

// 2-sigma steps: the target is "within 200 samples", asserted for every
// trial, every sensor of both quads. Theory (the CUSUM of section 1 with the
// threshold, simulated 2e6 times from a zero start): axis sensors (0.82
// sigma_r) mean 59, 99.99th percentile 165, P(delay > 200) = 3.5e-6, so the
// 6 x 1000 axis trials here pass with probability 0.98; diagonal (1.41
// sigma_r) mean 24, none above 59.
TEST(FdiDetect, Step2SigmaByCusumWithin200Samples)
{
    for (int quad = 0; quad < 2; quad++) {
        Board b(5 + uint64_t(quad) * 1000);
        run(b, 600);
        const pipe_state_t snap = b.ps;
        for (int j = 0; j < 4; j++) {
            const int trials = 1000;
            int ok = 0;
            long sum = 0, mx = 0;
            for (int t = 0; t < trials; t++) {
                b.ps = snap;
                b.fault = Fault{};
                b.step();
                b.fault = Fault{F_STEP, quad, j, ((t & 1) ? 2.0 : -2.0) * b.sigma_cal(quad, j), b.n};
                for (int i = 0; i < 200; i++) {
                    if (parity_flag(b.step(), quad)) {
                        ok++;
                        sum += i;
                        mx = std::max(mx, long(i));
                        break;
                    }
                }
            }
            std::printf("2 sigma, quad %d sensor %d: %d of %d within 200, mean %.1f, max %ld\n", quad, j, ok, trials,
                        ok ? double(sum) / ok : -1.0, mx);
            EXPECT_EQ(ok, trials) << "quad " << quad << " sensor " << j;
        }
    }
}

// The detection targets of issue 21 (issue 11's: 25 sigma on the first
// sample, 2 sigma within 200) on a board whose true noise is 5 % above its
// calibration's, once the refinement has found it (10^5 samples: 390 clean
// blocks). Sigma is the sensor's true noise. Every sensor of both quads,
// each trial from the refined snapshot: 0-63 healthy samples (asserted
// clear: no parity flag, nothing detected), then the step. Theory: 25
// sigma on an axis sensor moves r by 25/sqrt(6) = 10.2 sigma_r (refined),
// on the diagonal 17.7: a miss on the first sample has probability
// Phi(5.36 - 10.2) = 6e-7; 2 sigma by the CUSUM as at the calibration's
// noise (mean 59 samples on an axis sensor, P(> 200) = 3.5e-6).
TEST(FdiDetect, OnEstimatedNoise25SigmaFirstSample2SigmaWithin200EverySensor)
{
    Board b(7);
    b.noise_over_cal(kNoiseOver);
    run(b, 100000);
    for (int q = 0; q < 2; q++) {
        ASSERT_GE(b.ps.fdi.q[q].est_n, FDI_EST_MIN);
        EXPECT_NEAR(b.ps.fdi.q[q].f_q16 / 65536.0, kNoiseOver, 0.01) << "quad " << q;
    }
    const pipe_state_t snap = b.ps;
    std::uniform_int_distribution<int> pre(0, 63);
    for (int q = 0; q < 2; q++) {
        for (int j = 0; j < 4; j++) {
            const double sg = kNoiseOver * b.sigma_cal(q, j);
            int before = 0, first = 0, within = 0;
            long sum = 0, mx = 0;
            const int t25 = 5000, t2 = 500;
            for (int t = 0; t < t25 + t2; t++) {
                b.ps = snap;
                b.fault = Fault{};
                const int np = 1 + pre(b.rng);
                bool clear = true;
                for (int i = 0; i < np; i++) clear &= !detected(b.step(), q);
                before += !clear;
                const double a = t < t25 ? 25.0 : 2.0;
                b.fault = Fault{F_STEP, q, j, ((t & 1) ? a : -a) * sg, b.n};
                if (t < t25) {
                    first += parity_flag(b.step(), q);
                    continue;
                }
                for (int i = 0; i < 200; i++) {
                    if (parity_flag(b.step(), q)) {
                        within++;
                        sum += i;
                        mx = std::max(mx, long(i));
                        break;
                    }
                }
            }
            std::printf("refined noise, quad %d sensor %d: %d of %d trials clear before the fault; 25 sigma on the "
                        "first sample %d of %d; 2 sigma within 200 %d of %d (mean %.1f, max %ld)\n",
                        q, j, t25 + t2 - before, t25 + t2, first, t25, within, t2, within ? double(sum) / within : -1.0,
                        mx);
            EXPECT_EQ(before, 0) << "quad " << q << " sensor " << j << ": a clear flag before the fault";
            EXPECT_EQ(first, t25) << "quad " << q << " sensor " << j << ": 25 sigma on the first sample";
            EXPECT_EQ(within, t2) << "quad " << q << " sensor " << j << ": 2 sigma within 200 samples";
        }
    }
}

// The same targets on a warming board whose thermal model is a fit, not
// the generator's: each sensor's bias follows its die temperature (ICM-42688
// class: up to 0.6 counts/C and 0.004 counts/C^2 accel, 0.2 and 0.002 gyro),
// the die lags its site's sensor by 20 s, which the fit is not told. The fit
// (bias = a dT + b dT^2 per sensor against the site's temperature, least
// squares on 1 s means of a 1500 s sweep at rest from -20 to +70 C, each site
// with its own time constant) carries the RMS of its residual as
// thermal.resid (the floors, docs/fdi.md); the flight is another warm-up
// (-10 to +55 C, other time constants), so the lag's error is another. On it
// the board at rest: at most one alarm episode in 600 s, nothing isolated;
// at ten moments of the warm-up, every sensor: 25-sigma steps flagged on the
// first sample, each trial clear for 1-64 healthy samples before the fault.
// The 2-sigma target (within 200 samples, every trial) is NOT met on this
// board: the fit's residual raises the CUSUM's reference (the floors) and
// the lag's error is an offset the step may have to overcome. It stays
// asserted as an expected failure (ctest fdi.fitted_thermal_2sigma_target,
// sins_expected_failure): the test prints "XFAIL: <figure> against <target>"
// when only that target failed, "XPASS: ..." when it is met.
namespace {
double sweep_site_c(int j, double t) { return 70.0 - 90.0 * std::exp(-t / (400.0 + 30.0 * j)); }
double flight_site_c(int j, double t) { return 55.0 - 65.0 * std::exp(-t / (250.0 + 40.0 * j)); }
} // namespace

TEST(FdiDetect, FittedThermalModelWithUnknownLag25SigmaFirstSampleEverySensor)
{
    std::mt19937_64 rng(77);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto setup = [&](Board &b, double (*site)(int, double)) {
        b.thermal = true;
        b.die_lag_s = 20.0;
        b.site_c = site;
    };
    double tb[2][4][2];
    for (int q = 0; q < 2; q++)
        for (int j = 0; j < 4; j++) {
            tb[q][j][0] = (q == 0 ? 0.6 : 0.2) * u(rng);
            tb[q][j][1] = (q == 0 ? 0.004 : 0.002) * u(rng);
        }
    // the sweep, and the fit
    Board s(31);
    setup(s, sweep_site_c);
    std::memcpy(s.tb, tb, sizeof tb);
    const int per = 1000, secs = 1500;
    std::vector<double> T[4], y[2][4];
    for (int k = 0; k < secs; k++) {
        double ts[4] = {0, 0, 0, 0}, ys[2][4] = {};
        for (int i = 0; i < per; i++) {
            s.step();
            const double t = double(s.n - 1) / s.rate;
            for (int j = 0; j < 4; j++) {
                ts[j] += sweep_site_c(j, t);
                for (int q = 0; q < 2; q++) ys[q][j] += s.last_raw[q][j] - s.sensor_true(q, j);
            }
        }
        for (int j = 0; j < 4; j++) {
            T[j].push_back(ts[j] / per - 25.0);
            for (int q = 0; q < 2; q++) y[q][j].push_back(ys[q][j] / per);
        }
    }
    Board b(31);
    setup(b, flight_site_c);
    std::memcpy(b.tb, tb, sizeof tb);
    for (int q = 0; q < 2; q++) {
        cal_quad_t &cq = q == 0 ? b.cal.accel : b.cal.gyro;
        cq.has_thermal = true;
        cal_thermal_t &m = cq.thermal;
        m = cal_thermal_t{};
        m.t_ref_c = 25.0;
        m.t_min_c = -20.0;
        m.t_max_c = 70.0;
        for (int j = 0; j < 4; j++) {
            Eigen::MatrixXd A(secs, 2);
            Eigen::VectorXd v(secs);
            for (int k = 0; k < secs; k++) {
                A(k, 0) = T[j][k];
                A(k, 1) = T[j][k] * T[j][k];
                v(k) = y[q][j][k];
            }
            const Eigen::Vector2d c = A.colPivHouseholderQr().solve(v);
            m.bias_poly[j][0] = c(0);
            m.bias_poly[j][1] = c(1);
            m.bias_deg[j] = 2;
            m.resid[j] = std::sqrt((A * c - v).squaredNorm() / secs);
            std::printf("quad %d sensor %d: truth %.4f %.5f, fitted %.4f %.5f (the lag unknown), resid %.3f counts\n", q,
                        j, tb[q][j][0], tb[q][j][1], c(0), c(1), m.resid[j]);
            EXPECT_GT(std::fabs(c(0) - tb[q][j][0]) + std::fabs(c(1) - tb[q][j][1]), 1e-4)
                << "the model is not the generator's";
        }
    }
    ASSERT_EQ(b.load(), 0);
    // the flight: at rest, warming; trials at ten moments of it
    std::uniform_int_distribution<int> pre(0, 63);
    int checks = 0;
    long n2 = 0, ok2 = 0, worst2 = 0;
    for (int c = 0; c < 10; c++) {
        run(b, c == 0 ? 30000 : 60000);
        for (int q = 0; q < 2; q++) {
            for (int j = 0; j < 4; j++) {
                const double sg = b.nc[q][j];
                int before = 0, first = 0, within = 0;
                const int t25 = 100, t2 = 30;
                long mx = 0;
                for (int t = 0; t < t25 + t2; t++) {
                    Board tr = b;
                    tr.rng.seed(uint64_t(1000003 * c + 1009 * t + 31 * (4 * q + j)));
                    const int np = 1 + pre(tr.rng);
                    bool clear = true;
                    for (int i = 0; i < np; i++) clear &= !detected(tr.step(), q);
                    before += !clear;
                    const double a = t < t25 ? 25.0 : 2.0;
                    tr.fault = Fault{F_STEP, q, j, ((t & 1) ? a : -a) * sg, tr.n};
                    if (t < t25) {
                        first += parity_flag(tr.step(), q);
                        continue;
                    }
                    for (int i = 0; i < 200; i++) {
                        if (parity_flag(tr.step(), q)) {
                            within++;
                            mx = std::max(mx, long(i));
                            break;
                        }
                    }
                }
                if (c % 3 == 0 || before || first < t25 || within < t2)
                    std::printf("t = %.0f s (site 0 at %.1f C), quad %d sensor %d: clear before %d of %d, 25 sigma on "
                                "the first sample %d of %d, 2 sigma within 200 %d of %d (max %ld)\n",
                                double(b.n) / b.rate, flight_site_c(0, double(b.n) / b.rate), q, j,
                                t25 + t2 - before, t25 + t2, first, t25, within, t2, mx);
                EXPECT_EQ(before, 0) << "t " << b.n << " quad " << q << " sensor " << j;
                EXPECT_EQ(first, t25) << "t " << b.n << " quad " << q << " sensor " << j;
                n2 += t2;
                ok2 += within;
                worst2 = std::max(worst2, long(t2 - within));
                checks++;
            }
        }
    }
    EXPECT_EQ(checks, 80);
    for (int q = 0; q < 2; q++) {
        std::printf("the 570 s warm-up, quad %d: %u alarm episodes, refined noise factor %.4f, threshold floor %s\n", q,
                    b.ps.fdi.st.q[q].alarms, b.ps.fdi.q[q].f_q16 / 65536.0,
                    b.pc.fdi.q[q].p.cus_k_q16 > FDI_CUSUM_K_Q16 ? "on" : "off");
        EXPECT_LE(b.ps.fdi.st.q[q].alarms, 1u) << "quad " << q;
        EXPECT_EQ(isolated(b.flags, q), -1) << "quad " << q;
    }
    if (!::testing::Test::HasFailure())
        std::printf("%s: 2-sigma steps within 200 samples in %ld of %ld trials (at most %ld missed of 30 on one sensor "
                    "and moment) against all\n",
                    ok2 == n2 ? "XPASS" : "XFAIL", ok2, n2, worst2);
}

// Drift of 0.1 sigma/s: the target is "within 60 s", every sensor of both
// quads. Theory: the mean drift reaches the CUSUM's reference (0.4 sigma_r)
// after 9.8 s on an axis sensor, 5.7 s on the diagonal: detection in about
// 11 s and 6.5 s, far inside 60 s; none can come before 1 s (0.04 sigma_r),
// so an earlier flag would be a false alarm.
TEST(FdiDetect, Drift0p1SigmaPerSecondWithin60s)
{
    for (int quad = 0; quad < 2; quad++) {
        for (int j = 0; j < 4; j++) {
            Board b(20 + uint64_t(j) + 10 * uint64_t(quad));
            run(b, 500);
            b.fault = Fault{F_DRIFT, quad, j, 0.1 * b.sigma_cal(quad, j), b.n};
            int64_t at = -1;
            for (int i = 0; i < 60000 && at < 0; i++)
                if (detected(b.step(), quad)) at = i;
            std::printf("drift, quad %d sensor %d: detected after %.2f s\n", quad, j, double(at) / 1000.0);
            EXPECT_GE(at, 0) << "quad " << quad << " sensor " << j;
            EXPECT_GT(at, 1000) << "not a false alarm";
        }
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

// A board calibrated with the six-position method only (cal_six_compute, the
// board's own COMPUTE): the accelerometers are calibrated, the gyro axes and
// scales stay nominal (gravity cannot see them). The truth's gyros are off
// nominal by what the design allows for (docs/fdi.md "Floors", nominal gyro
// axes: 2 % of axis and scale): scales within 1 %, axes within 5 mrad per
// component (|du| <= 8.7 mrad), so |ds| + |du| <= 1.9 %. In turns (up to 10
// rad/s) the uncalibrated axes put up to ~0.5 rad/s (~300 sigma_r) in the
// gyro residual; the allowance e |w|_1 (e = 0.02 sum_j |c_rj| s_j) bounds
// that term, so by design the gyro check raises no alarm (expected 2 Q(5.36)
// per sample at most: 0.008 in this flight), says so with flag 31 on every
// sample, and isolates nothing. The same flight without the allowance
// (runc_q16 = 0) floods the gyro check: what makes this test able to fail.
namespace {

sins_cal_t six_position_of(const Board &b)
{
    cal_pose_t poses[CAL_SIX_POSES]{};
    for (unsigned p = 0; p < CAL_SIX_POSES; p++) {
        Eigen::Vector3d f = Eigen::Vector3d::Zero();
        f[p / 2u] = (p % 2u == 0u) ? kG : -kG; // +x, -x, +y, -y, +z, -z up
        for (int j = 0; j < 4; j++) {
            // noise-free pose means (cal_six's exact recovery, test_cal_six.cpp)
            poses[p].mean_a[j] = sensor_model::accel(b.cal.accel, j, f, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
            poses[p].mean_g[j] = sensor_model::gyro(b.cal.gyro, j, Eigen::Vector3d::Zero());
            poses[p].var_a[j] = b.nc[0][j] * b.nc[0][j] + 1.0 / 12.0;
            poses[p].var_g[j] = b.nc[1][j] * b.nc[1][j] + 1.0 / 12.0;
        }
        poses[p].n = 10000;
    }
    sins_cal_t six{};
    cal_six_report_t rep{};
    const int32_t rc =
        cal_six_compute(poses, kG, CAL_EQ9_TOL_MPS2, &b.board.accel, &b.board.gyro, nullptr, &six, &rep);
    EXPECT_EQ(rc, 0);
    return six;
}

struct TurnCount {
    long n = 0, gyro_flag = 0, accel_flag = 0, nominal = 0, isolated = 0;
};

TurnCount fly_turns(bool allowance)
{
    Board b(600, false); // sensors at the origin: six-position has no lever arms
    for (int j = 0; j < 4; j++) b.cal.gyro.scale[j] = kSg * (1.0 + 0.5 * (b.cal.gyro.scale[j] / kSg - 1.0));
    const sins_cal_t six = six_position_of(b);
    EXPECT_TRUE(six.has_gyro);
    for (int j = 0; j < 4; j++) { // the truth within the design's 2 %: |s u - s_nom u_nom| / s_nom
        const Eigen::Vector3d d = b.cal.gyro.scale[j] * sensor_model::axis(b.cal.gyro, j) -
                                  six.gyro.scale[j] * sensor_model::axis(six.gyro, j);
        EXPECT_LE(d.norm() / six.gyro.scale[j], 0.02) << "gyro " << j;
    }
    EXPECT_EQ(b.load(six), 0);
    EXPECT_GT(b.pc.fdi.q[FDI_GYRO].p.runc_q16, 0) << "nominal gyro axes recognised";
    if (!allowance) b.pc.fdi.q[FDI_GYRO].p.runc_q16 = 0;
    b.rotating = true;
    TurnCount c;
    for (long i = 0; i < 100000; i++) {
        const uint32_t fl = b.step();
        c.n++;
        c.gyro_flag += parity_flag(fl, FDI_GYRO);
        c.accel_flag += parity_flag(fl, FDI_ACCEL);
        c.nominal += (fl & SINS_F_GYRO_NOMINAL_AXES) != 0u;
        c.isolated += (fl & (0xFFu << 4)) != 0u;
    }
    return c;
}

} // namespace

TEST(FdiNominalAxes, SixPositionOnlyTurnsRaiseNoGyroAlarmWithFlag31)
{
    const TurnCount a = fly_turns(true);
    std::printf("six-position only, turns <= 10 rad/s, with the allowance: gyro parity on %ld of %ld samples, "
                "accel %ld, flag 31 on %ld, isolated %ld\n",
                a.gyro_flag, a.n, a.accel_flag, a.nominal, a.isolated);
    EXPECT_EQ(a.gyro_flag, 0);
    EXPECT_EQ(a.accel_flag, 0);
    EXPECT_EQ(a.nominal, a.n) << "flag 31 on every sample";
    EXPECT_EQ(a.isolated, 0);
    const TurnCount w = fly_turns(false);
    std::printf("the same flight without the allowance: gyro parity on %ld of %ld samples, isolated %ld\n",
                w.gyro_flag, w.n, w.isolated);
    EXPECT_GT(w.gyro_flag, w.n / 2) << "without the allowance the turns flood the gyro check";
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
