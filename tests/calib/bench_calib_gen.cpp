// bench_calib_gen OUT.json SECONDS: a sins-sim scenario (sins-scenario/1) at
// 1 kHz of uniformly random static poses (2 s minimum-jerk turn, 10 s
// still each), ICM-42688-class noise, random axes (~10 mrad), scales
// (+-3 %) and biases, for the sins-calib benchmark (scripts/bench.sh runs
// sins-sim on it).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

extern "C" {
#include "sins/cal.h"
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: bench_calib_gen OUT.json SECONDS\n");
        return 2;
    }
    const double secs = std::atof(argv[2]);
    if (!(secs > 0.0 && secs < 1e6)) {
        std::fprintf(stderr, "bench_calib_gen: SECONDS must be in (0, 1e6)\n");
        return 2;
    }
    FILE *f = std::fopen(argv[1], "w");
    if (f == nullptr) {
        std::perror(argv[1]);
        return 2;
    }
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double pi = SINS_PI, mis = 0.01 / std::sqrt(3.0) * 180.0 / pi;
    std::fprintf(f, "{\"format\": \"sins-scenario/1\", \"name\": \"bench 1 kHz poses\", "
                    "\"rate_hz\": 1000, \"seed\": 7, \"accel_lsb_per_g\": 4096, \"gyro_lsb_per_dps\": 16.4");
    const char *kind[2] = {"accel", "gyro"};
    const double density[2] = {70.0, 2.8}, bias[2] = {0.04 * 4096.0, 50.0};
    for (int k = 0; k < 2; k++) {
        std::fprintf(f, ", \"%s\": {\"all\": {\"noise_density\": %.3f}", kind[k], density[k]);
        for (const char *n : {"x", "y", "z", "0"})
            std::fprintf(f, ", \"%s\": {\"misalign_deg\": [%.9f, %.9f, %.9f], \"scale_err\": %.9f, \"bias\": %.6f}",
                         n, mis * u(rng), mis * u(rng), mis * u(rng), 0.03 * u(rng), bias[k] * u(rng));
        std::fprintf(f, "}");
    }
    std::fprintf(f, ", \"segments\": [");
    const long n = static_cast<long>(secs / 12.0) + 1;
    for (long k = 0; k < n; k++)
        std::fprintf(f, "%s{\"type\": \"static\", \"rpy_deg\": [%.9f, %.9f, %.9f], \"move_s\": 2, \"duration_s\": 10}\n",
                     k ? ", " : "", 180.0 * u(rng), std::asin(u(rng)) * 180.0 / pi, 180.0 * u(rng));
    std::fprintf(f, "]}\n");
    return std::fclose(f) == 0 ? 0 : 2;
}
