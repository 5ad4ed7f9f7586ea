// bench_fdi: Monte Carlo figures of the FDI (make bench). Synthetic boards
// from fdi_sim.hpp (ICM-42688-class noise, calibrated, 1 kHz), faults of
// each type on each sensor at random times and sizes. Prints a table;
// asserts nothing. Usage: bench_fdi [fault-free samples, default 1e7].
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "fdi_sim.hpp"

using namespace fdisim;

namespace {

const char *qn(int q) { return q == FDI_ACCEL ? "accel" : "gyro"; }
const char *sn(int j) { return j == 3 ? "0" : (j == 0 ? "x" : (j == 1 ? "y" : "z")); }

void false_alarms(long n, bool rot, bool comp)
{
    Board b(1000 + (rot ? 1 : 0) + (comp ? 2 : 0));
    b.rotating = rot;
    b.pc.lever.on = comp;
    long flagged = 0, iso = 0;
    for (long i = 0; i < n; i++) {
        const uint32_t fl = b.step();
        flagged += detected(fl, FDI_ACCEL) || detected(fl, FDI_GYRO);
        iso += (fl & (0xFFu << 4)) != 0u;
    }
    const double hours = double(n) / 1000.0 / 3600.0;
    const unsigned a = b.ps.fdi.st.q[0].alarms, g = b.ps.fdi.st.q[1].alarms;
    std::printf("| %s%s | %.0e | %u | %u | %.2f | %.2e | %ld | %ld |\n",
                rot ? "rotating <= 10 rad/s" : "static", rot ? (comp ? ", compensated" : ", NOT compensated") : "",
                double(n), a, g, double(a + g) / hours, double(a + g) / double(n), flagged, iso);
}

struct Trial {
    int detected = 0, n = 0;
    double sum_delay = 0, max_delay = 0;
    int within = 0;
};

// Fault on (quad, j): delay until `cond` (detection, or isolation with kind).
Trial run_fault(int quad, int j, FaultType ft, double size_sigma, int trials, int limit, int within, bool iso_kind,
                uint64_t seed)
{
    Board b(seed);
    for (int i = 0; i < 600; i++) b.step();
    const pipe_state_t snap = b.ps;
    std::uniform_int_distribution<int> pre(5, 300);
    Trial t;
    for (int k = 0; k < trials; k++) {
        b.ps = snap;
        b.fault = Fault{};
        const int p = (ft == F_STEP && limit < 10) ? 8 : pre(b.rng);
        for (int i = 0; i < p; i++) b.step();
        if (detected(b.flags, quad)) continue;
        const double sg = b.sigma_cal(quad, j);
        b.fault = Fault{ft, quad, j, ((k & 1) ? 1.0 : -1.0) * size_sigma * (ft == F_NOISY ? 1.0 / sg : sg), b.n};
        if (ft == F_NOISY) b.fault.size = size_sigma;
        t.n++;
        for (int i = 0; i < limit; i++) {
            const uint32_t fl = b.step();
            bool hit = detected(fl, quad);
            if (iso_kind) hit = isolated(fl, quad) == j;
            if (hit) {
                t.detected++;
                t.sum_delay += i;
                t.max_delay = std::fmax(t.max_delay, i);
                t.within += (i <= within);
                break;
            }
        }
    }
    return t;
}

void row(const char *what, int quad, int j, const Trial &t, int within, const char *target)
{
    std::printf("| %s | %s %s | %d | %d | %.2f | %.0f | %.4f (<= %d) | %s |\n", what, qn(quad), sn(j), t.n,
                t.n - t.detected, t.detected ? t.sum_delay / t.detected : -1.0, t.max_delay,
                double(t.within) / t.n, within, target);
}

bool gyro_isolable(const Board &b, int k, double counts)
{
    const fdi_quad_cfg_t &q = b.pc.fdi.q[FDI_GYRO];
    const double blk = std::ldexp(1.0, int(FDI_BLOCK_LOG2));
    const double tlo = double(q.p.tol_lo_q4[k]) / (16.0 * blk);
    const double earth = 7.3e-5 * b.cal.gyro.scale[k];
    return std::fabs(counts) >= 2.0 * tlo + earth + 3.0 * b.sigma_cal(1, k) / std::sqrt(blk);
}

void isolation(int quad, int trials)
{
    std::mt19937_64 rng(77 + uint64_t(quad));
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int isolable = 0, correct = 0, wrong = 0, rest = 0, rest_flagged = 0;
    double delay = 0;
    for (int t = 0; t < trials; t++) {
        Board b(5000 + uint64_t(t) + 100000 * uint64_t(quad));
        const int k = t % 4;
        const double sz = (2.0 + 38.0 * (0.5 + 0.5 * u(rng))) * (u(rng) < 0 ? -1 : 1) * b.sigma_cal(quad, k);
        const int warm = 500 + int(300 * (0.5 + 0.5 * u(rng)));
        for (int i = 0; i < warm; i++) b.step();
        const bool ok = quad == FDI_ACCEL ? accel_isolable(b, k, sz) : gyro_isolable(b, k, sz);
        b.fault = Fault{F_STEP, quad, k, sz, b.n};
        int got = -1, at = -1;
        bool untr = false;
        const uint32_t ub = quad == FDI_ACCEL ? SINS_F_ACCEL_UNTRUSTED : SINS_F_GYRO_UNTRUSTED;
        for (int i = 0; i < 5000 && got < 0; i++) {
            const uint32_t fl = b.step();
            got = isolated(fl, quad);
            at = i;
            untr = untr || (fl & ub) != 0u || parity_flag(fl, quad);
        }
        wrong += (got >= 0 && got != k);
        if (ok) {
            isolable++;
            correct += (got == k);
            if (got == k) delay += at;
        } else {
            rest++;
            rest_flagged += (got == k || untr);
        }
    }
    std::printf("| %s bias step 2..40 sigma, random sensor, attitude, time | %d | %d (%.2f %%) | %.0f | %d | %d | %d of %d |\n",
                qn(quad), isolable, correct, 100.0 * correct / std::max(isolable, 1),
                correct ? delay / correct : -1.0, wrong, rest, rest_flagged, rest);
}

void reconf(int quad)
{
    for (int k = 0; k < 4; k++) {
        Board b(700 + uint64_t(k) + 10 * uint64_t(quad));
        for (int i = 0; i < 300; i++) b.step();
        const int n = 200000;
        const double h = sum_sq_err(b, quad, n);
        b.fault = Fault{F_ZERO, quad, k, 0.0, b.n}; // isolated by its own check
        int i = 0;
        while (isolated(b.step(), quad) != k && i < 20000) i++;
        const double r = sum_sq_err(b, quad, n);
        std::printf("| %s without %s | %.3g | %.3g | %.3f | %.3f | 1.5 |\n", qn(quad), sn(k), std::sqrt(h / n),
                    std::sqrt(r / n), std::sqrt(r / h), theory_ratio(b, quad, k));
    }
}

} // namespace

int main(int argc, char **argv)
{
    const long n = argc > 1 ? std::atol(argv[1]) : 10000000L;
    std::printf("### False alarms (fault-free, 1 kHz; alarms = rising edges of the parity flag)\n\n");
    std::printf("| motion | samples | accel alarms | gyro alarms | per hour | per sample | samples flagged | samples isolated |\n|---|---|---|---|---|---|---|---|\n");
    false_alarms(n, false, true);
    false_alarms(n, true, true);
    false_alarms(n / 10, true, false);

    std::printf("\n### Detection (delay in samples after the first faulty one)\n\n");
    std::printf("| fault | sensor | trials | missed | mean delay | max delay | fraction within | target |\n|---|---|---|---|---|---|---|---|\n");
    for (int quad = 0; quad < 2; quad++) {
        for (int j = 0; j < 4; j++) {
            const double big = j == 3 ? 12.0 : 21.0;
            Trial t = run_fault(quad, j, F_STEP, big, 20000, 3, 0, false, 10 + uint64_t(j + 4 * quad));
            char w[64];
            std::snprintf(w, sizeof w, "step %.0f sigma (delay 0)", big);
            row(w, quad, j, t, 0, ">= 99.9 % within 1 sample");
            t.within = 0;
            std::printf("| step %.0f sigma (delay <= 1) | %s %s | %d | %d | | | %.5f (<= 1) | >= 99.9 %% |\n", big,
                        qn(quad), sn(j), t.n, t.n - t.detected, double(t.detected) / t.n);
        }
        for (int j = 0; j < 4; j++) {
            Trial t = run_fault(quad, j, F_STEP, 2.0, 500, 2000, 200, false, 30 + uint64_t(j + 4 * quad));
            row("step 2 sigma", quad, j, t, 200, "within 200 samples");
        }
        for (int j = 0; j < 4; j++) {
            Trial t = run_fault(quad, j, F_DRIFT, 0.1, 10, 120000, 60000, false, 50 + uint64_t(j + 4 * quad));
            row("drift 0.1 sigma/s", quad, j, t, 60000, "within 60 s");
        }
        const struct {
            FaultType f;
            const char *name;
            int within;
        } ks[] = {{F_STUCK, "stuck (isolated)", 100},
                  {F_ZERO, "zero (isolated)", 100},
                  {F_RAIL, "rail (isolated)", 100},
                  {F_MISSING, "missing (isolated)", 100},
                  {F_NOISY, "noise x4 (isolated)", 1000}};
        for (const auto &kf : ks)
            for (int j = 0; j < 4; j++) {
                Trial t = run_fault(quad, j, kf.f, 4.0, 200, 3000, kf.within, true, 70 + uint64_t(j + 4 * quad));
                row(kf.name, quad, j, t, kf.within, kf.within == 100 ? "within 100 samples" : "-");
            }
    }

    std::printf("\n### Isolation of bias steps (quasi-static board)\n\n");
    std::printf("| case | isolable | correct | mean delay | wrong (any case) | not isolable | of them flagged |\n|---|---|---|---|---|---|---|\n");
    isolation(FDI_ACCEL, 2000);
    isolation(FDI_GYRO, 2000);

    std::printf("\n### Output error after reconfiguration (RMS of |output - truth|, static)\n\n");
    std::printf("| set | healthy RMS | reconfigured RMS | ratio | theory | target |\n|---|---|---|---|---|---|\n");
    reconf(FDI_ACCEL);
    reconf(FDI_GYRO);
    return 0;
}
