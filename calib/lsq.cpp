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
    // resid (the FDI floors): the held-out figures, not the fit's in-sample
    // ones (docs/calibration.md "What the calibration cannot explain")
    // (none with 9 poses: no held-out figure)
    cal.accel.has_resid = lsq_accel_loo(d, ps, g, board.accel, fit, params, &cal.accel.resid);
    GyroLsq gy;
    if (board.gyro.present != 0 && d.gyro()) {
        gy = lsq_gyro(d, sg, opt, cal, board.gyro, params, warnings);
        lsq_positions(d, gy, opt, cal, params, warnings);
        if (d.has(REC_G0)) {
            // the gyro's: the parity residual (row r of cal_quad_rows) of
            // each still pose's mean (in-sample: the stills are in the fit),
            // compensated as the board compensates (gyro.gsens, when
            // written: m_j - s_j gsens_j . f, f the pose's corrected accel
            // triad)
            double c[QUAD_N][QUAD_N], o[QUAD_N];
            cal_quad_rows(&cal.gyro, true, c, o);
            double s2 = 0;
            for (const Pose &p : ps) {
                const Eigen::Vector3d f =
                    correct(cal.accel, Eigen::Vector3d(p.mean[REC_AX], p.mean[REC_AY], p.mean[REC_AZ]));
                double r = o[QUAD_ROW_R];
                for (int j = 0; j < 4; j++) {
                    const double dj = cal.has_gsens ? cal.gyro.scale[j] * (cal.gsens[j][0] * f[0] +
                                                                           cal.gsens[j][1] * f[1] +
                                                                           cal.gsens[j][2] * f[2])
                                                    : 0.0;
                    r += c[QUAD_ROW_R][j] * (p.mean[REC_GX + j] - dj);
                }
                s2 += r * r;
            }
            cal.gyro.resid.parity = std::sqrt(s2 / double(ps.size()));
            cal.gyro.resid.norm = 0.0;
            cal.gyro.has_resid = true;
            std::printf("gyro parity residual of the still poses (in-sample): RMS %.3g rad/s\n",
                        cal.gyro.resid.parity);
        }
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
