// lsq.cpp - the lsq method of sins-calib (docs/calibration.md "Least
// squares"): the accel triad and A_0 from the pose means, their
// leave-one-pose-out check, the gyro triad and G_0 from the turns, the
// accelerometer positions, the noise figures.
#include "lsq.hpp"

#include <cmath>
#include <cstdio>

namespace sins_calib {

void lsq_run(const Data &d, Segmentation &sg, double g, const cal_board_t &board,
             const LsqOptions &opt, sins_cal_t &cal, json_t *params, json_t *warnings)
{
    const std::vector<Pose> &ps = sg.poses;
    const AccelLsq fit = lsq_accel(d, ps, g, board.accel, cal, params);
    lsq_accel_loo(d, ps, g, board.accel, fit, params);
    GyroLsq gy;
    if (board.gyro.present != 0 && d.gyro()) {
        gy = lsq_gyro(d, sg, cal, board.gyro, params, warnings);
        lsq_positions(d, gy, opt, cal, params, warnings);
        if (opt.eval_stills != nullptr) lsq_gyro_eval_stills(d, gy, cal, opt.eval_stills, params);
    } else if (opt.eval_stills != nullptr) {
        refuse("--eval-stills %s: the recording has no gyro triad to evaluate", opt.eval_stills);
    }
    // Noise: pooled one-sample sigma over the still periods.
    double wsum = 0;
    for (const Pose &p : ps) wsum += p.n;
    for (int k = 0; k < 4; k++) {
        for (int t2 = 0; t2 < 2; t2++) {
            const int s = (t2 == 0 ? REC_AX : REC_GX) + k;
            double v = 0;
            for (const Pose &p : ps) v += p.var[s] * p.n;
            double sd = d.has(s) ? std::sqrt(v / wsum) : 1.0;
            if (!(sd > 0)) sd = 1.0 / std::sqrt(12.0);
            (t2 == 0 ? cal.accel : cal.gyro).noise[k] = sd;
        }
    }
    cal.accel.has_noise = cal.gyro.has_noise = true;
}

}  // namespace sins_calib
