// make bench: Monte Carlo on the drifting board (issue 11, drift_board.hpp):
// warming -10 -> +55 C while turning and accelerating, at 1 kHz, through the
// firmware's pipeline. Side by side, without the thermal model and with the
// exact one and with a model off by up to 10 % per coefficient (its error
// as the fit residual): parity-flagged samples per sample, alarm episodes,
// isolations; then, with the model, the detection delay of 25-sigma and
// 2-sigma steps on random sensors at random times. Prints figures, asserts
// nothing.
//   bench_drift [SECONDS_PER_RUN [RUNS]]
#include <cstdio>
#include <cstdlib>

#include "drift_board.hpp"

using namespace drift;

int main(int argc, char **argv)
{
    const long secs = argc > 1 ? std::atol(argv[1]) : 300;
    const int runs = argc > 2 ? std::atoi(argv[2]) : 4;
    if (secs <= 0 || runs <= 0) {
        std::fprintf(stderr, "usage: bench_drift [SECONDS_PER_RUN [RUNS]]\n");
        return 2;
    }
    std::printf("drifting board: %d runs of %ld s at 1 kHz, -10 -> +55 C, manoeuvring\n", runs, secs);
    std::printf("%-22s %14s %14s %10s %10s %8s\n", "model", "accel flag/smp", "gyro flag/smp", "episodes a", "episodes g",
                "isolated");
    for (int mode = 0; mode < 3; mode++) {
        long pa = 0, pg = 0, iso = 0, n = 0;
        uint32_t ea = 0, eg = 0;
        for (int r = 0; r < runs; r++) {
            Flight f(1000 + uint64_t(r));
            if (mode == 0) {
                f.given.accel.has_thermal = f.given.gyro.has_thermal = false;
            } else if (mode == 2) {
                std::uniform_real_distribution<double> u(-1.0, 1.0);
                for (cal_quad_t *q : {&f.given.accel, &f.given.gyro}) {
                    for (int j = 0; j < 4; j++) {
                        double e[CAL_POLY_MAX] = {0, 0, 0}, emax = 0;
                        for (int k = 0; k < int(CAL_POLY_MAX); k++) {
                            e[k] = 0.1 * u(f.rng) * q->thermal.bias_poly[j][k];
                            q->thermal.bias_poly[j][k] += e[k];
                        }
                        for (double T = -10.0; T <= 55.0; T += 1.0) emax = std::fmax(emax, std::fabs(poly(e, 2, T - 25.0)));
                        q->thermal.resid[j] = emax / std::sqrt(3.0);
                    }
                }
            }
            if (f.load() != 0) {
                std::fprintf(stderr, "bench_drift: calibration refused\n");
                return 1;
            }
            const Result res = fly(f, secs * long(kRate), Fault{});
            pa += res.parity[0];
            pg += res.parity[1];
            ea += res.episodes[0];
            eg += res.episodes[1];
            iso += res.isolated[0] + res.isolated[1];
            n += res.samples;
        }
        const char *name[3] = {"none", "exact", "10 % off + resid"};
        std::printf("%-22s %14.3g %14.3g %10u %10u %8ld\n", name[mode], double(pa) / double(n), double(pg) / double(n),
                    ea, eg, iso);
    }
    for (double sig : {25.0, 2.0}) {
        long sum = 0, worst = -1, missed = 0, k = 0;
        std::mt19937_64 rng(7);
        for (int r = 0; r < 4 * runs; r++, k++) {
            Flight f(2000 + uint64_t(r));
            if (f.load() != 0) return 1;
            const int qi = r & 1, j = int(rng() % 4u);
            const long at = 30L * kRate + long(rng() % (30u * kRate));
            const Fault fl{qi, j, (rng() & 1u) ? sig : -sig, at};
            const Result res = fly(f, at + 1000, fl);
            if (res.first_flag < 0) {
                missed++;
                continue;
            }
            sum += res.first_flag;
            worst = res.first_flag > worst ? res.first_flag : worst;
        }
        std::printf("%4.0f-sigma steps, thermal model: %ld trials, mean delay %.1f samples, max %ld, missed within "
                    "1000: %ld\n",
                    sig, k, k > missed ? double(sum) / double(k - missed) : 0.0, worst, missed);
    }
    std::printf("unsynchronised chips (chip B's skew): not modelled yet in sins-sim (issue 11, open)\n");
    return 0;
}
