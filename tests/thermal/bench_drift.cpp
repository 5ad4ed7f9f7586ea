// make bench: Monte Carlo on the drifting board (issue 11, drift_board.hpp):
// warming -10 -> +55 C while turning and accelerating, at 1 kHz, through the
// firmware's pipeline, on three worlds: calm (no vibration), the realistic
// board (vibration from sins-sim's engine, bias instability, chips
// synchronised, the calibration with its noise model: sins-cal/1 "allan")
// and the same with chip B on its own clock. Side by side,
// without the thermal model, with the exact one and with a model off by up
// to 10 % per coefficient (its error as the fit residual): parity-flagged
// samples per sample, alarm episodes, isolations; then the detection delay
// of 25-sigma and 2-sigma steps on random sensors at random times, without
// and with the model. Prints figures, asserts nothing.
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
    const char *wname[3] = {"calm", "realistic", "realistic, chips unsync"};
    auto world = [](int w) { return w == 0 ? World{} : realistic_world(w == 2); };
    const char *mname[3] = {"none", "exact", "10 % off + resid"};
    std::printf("drifting board: %d runs of %ld s at 1 kHz, -10 -> +55 C, manoeuvring; realistic: vibration "
                "(6000 -> 6600 rpm, 0.1 g / 0.5 dps at the fundamental, 20-400 Hz broadband), bias instability "
                "40 ug / 10 deg/h; unsync: chip B 20 ppm, 0.2 ms at the start\n",
                runs, secs);
    std::printf("%-24s %-18s %14s %14s %10s %10s %8s\n", "world", "thermal model", "accel flag/smp", "gyro flag/smp",
                "episodes a", "episodes g", "isolated");
    for (int wi = 0; wi < 3; wi++) {
        for (int mode = 0; mode < 3; mode++) {
            long pa = 0, pg = 0, iso = 0, n = 0;
            uint32_t ea = 0, eg = 0;
            for (int r = 0; r < runs; r++) {
                Flight f(1000 + uint64_t(r));
                if (mode == 0) {
                    f.given.accel.has_thermal = f.given.gyro.has_thermal = false;
                } else if (mode == 2) {
                    perturb_model(f);
                }
                const bool ok = f.set_world(world(wi));
                if (wi > 0) with_noise_model(f); // the realistic board's calibration has its noise model
                if (!ok || f.load() != 0) {
                    std::fprintf(stderr, "bench_drift: world or calibration refused\n");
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
            std::printf("%-24s %-18s %14.3g %14.3g %10u %10u %8ld\n", wname[wi], mname[mode], double(pa) / double(n),
                        double(pg) / double(n), ea, eg, iso);
        }
    }
    std::printf("detection delay (samples from the step to the quad's parity flag; without the model the flag may "
                "already be up)\n");
    std::printf("%-24s %-18s %6s %8s %10s %6s %8s\n", "world", "thermal model", "sigma", "trials", "mean delay", "max",
                "missed");
    for (int wi = 0; wi < 2; wi++) {
        for (int mode : {0, 1, 2}) {
            for (double sig : {25.0, 2.0}) {
                long sum = 0, worst = -1, missed = 0, k = 0;
                std::mt19937_64 rng(7);
                for (int r = 0; r < 4 * runs; r++, k++) {
                    Flight f(2000 + uint64_t(r));
                    if (mode == 0) {
                        f.given.accel.has_thermal = f.given.gyro.has_thermal = false;
                    } else if (mode == 2) {
                        perturb_model(f);
                    }
                    const bool ok = f.set_world(world(wi));
                    if (wi > 0) with_noise_model(f);
                    if (!ok || f.load() != 0) return 1;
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
                std::printf("%-24s %-18s %6.0f %8ld %10.1f %6ld %8ld\n", wname[wi], mname[mode], sig, k,
                            k > missed ? double(sum) / double(k - missed) : 0.0, worst, missed);
            }
        }
    }
    return 0;
}
