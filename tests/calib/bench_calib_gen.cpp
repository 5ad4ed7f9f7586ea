// bench_calib_gen OUT.csv SECONDS: a recording v1 at 1 kHz of random static
// poses (10 s each, 2 s turns between them) for the sins-calib benchmark.
#include <cstdio>
#include <cstdlib>

#include "truth.hpp"

int main(int argc, char **argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: bench_calib_gen OUT.csv SECONDS\n");
        return 2;
    }
    const double secs = std::atof(argv[2]);
    truth::RecSpec sp;
    std::mt19937 rng(7);
    const truth::Quad qa = truth::random_quad(rng, truth::accel_s_nom(sp), 0.04 * sp.accel_lsb_per_g);
    const truth::Quad qg = truth::random_quad(rng, truth::gyro_s_nom(sp), 50.0);
    std::vector<Eigen::Matrix3d> rots;
    const size_t n = static_cast<size_t>(secs / (sp.pose_s + sp.move_s)) + 1;
    for (size_t k = 0; k < n; k++) rots.push_back(truth::random_rotation(rng));
    return truth::write_rec(argv[1], sp, qa, qg, rots).empty() ? 2 : 0;
}
