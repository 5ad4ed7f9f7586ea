// bench_core: samples per second of the fixed-point quad beside the Eigen
// double reference on the same data (one core); and, with --write-rec, a
// recording of N rows for the replay benchmark. Prints; asserts nothing.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "sins_ref/ref.hpp"

extern "C" {
#include "sins/cal.h"
#include "sins/quad.h"
}

namespace {

int write_rec(const char *path, long n)
{
    FILE *f = std::fopen(path, "w");
    if (f == nullptr) return 2;
    std::fprintf(f, "# sins-recording v1\n# rate_hz=1000\n# accel_lsb_per_g=4096\n"
                    "# gyro_lsb_per_dps=16.4\nt_us,ax,ay,az,a0,gx,gy,gz,g0\n");
    std::mt19937 rng(1);
    std::normal_distribution<double> nz(0.0, 3.0);
    for (long i = 0; i < n; i++) {
        std::fprintf(f, "%ld,%d,%d,%d,%d,%d,%d,%d,%d\n", i * 1000, int(12 + nz(rng)),
                     int(-40 + nz(rng)), int(4101 + nz(rng)), int(2370 + nz(rng)), int(nz(rng)),
                     int(nz(rng)), int(nz(rng)), int(nz(rng)));
    }
    return std::fclose(f) == 0 ? 0 : 2;
}

}  // namespace

int main(int argc, char **argv)
{
    if (argc == 4 && std::strcmp(argv[1], "--write-rec") == 0) {
        return write_rec(argv[2], std::atol(argv[3]));
    }
    const long n = 4000000;
    std::mt19937 rng(5);
    std::uniform_int_distribution<int32_t> u(-32767, 32767);
    std::vector<int32_t> raw(static_cast<size_t>(n) * 4);
    for (auto &v : raw) v = u(rng);
    std::vector<double> rawd(raw.begin(), raw.end());

    const cal_nominal_t nom{417.68, 32767, 0xF};
    cal_quad_t c{};
    cal_quad_nominal(&c, &nom);
    c.K[0][1] = 0.01;
    c.K[0][0] = std::sqrt(1.0 - 1e-4);
    double inv[3][3];
    cal_inv3(c.K, inv);
    for (int j = 0; j < 3; j++) c.K0[j] = c.Kp[0] * inv[0][j] + c.Kp[1] * inv[1][j] + c.Kp[2] * inv[2][j];
    quad_coef_t qc;
    if (cal_quad_to_coef(&c, &nom, SINS_ACCEL_FRAC, &qc, nullptr) != 0) return 1;
    sins_ref::Quad rq;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) rq.K(i, j) = c.K[i][j];
    rq.K0 = rq.Kp * rq.K.inverse();
    rq.scale.setConstant(417.68);
    const sins_ref::QuadRef ref(rq);

    using clk = std::chrono::steady_clock;
    int64_t sink = 0;
    auto t0 = clk::now();
    for (long i = 0; i < n; i++) {
        quad_out_t o;
        sink += quad_run(&qc, &raw[static_cast<size_t>(i) * 4], &o);
        sink += o.x[0] ^ o.x[1] ^ o.x[2] ^ o.r;
    }
    auto t1 = clk::now();
    double dsink = 0.0;
    for (long i = 0; i < n; i++) {
        const double *p = &rawd[static_cast<size_t>(i) * 4];
        const sins_ref::Out o = ref.run({p[0], p[1], p[2], p[3]});
        dsink += o.x[0] + o.x[1] + o.x[2] + o.r;
    }
    auto t2 = clk::now();
    const double tf = std::chrono::duration<double>(t1 - t0).count();
    const double td = std::chrono::duration<double>(t2 - t1).count();
    std::printf("core quad (fixed point):   %.1f M samples/s (one quad: 3x3 correction + parity)\n",
                n / tf / 1e6);
    std::printf("Eigen double reference:    %.1f M samples/s\n", n / td / 1e6);
    std::printf("ratio fixed/Eigen:         %.2f (target >= 1)\n", td / tf);
    std::printf("(checksums %lld %.3f)\n", static_cast<long long>(sink), dsink);
    return 0;
}
