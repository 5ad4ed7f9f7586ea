/*
 * true_cal.cpp - the scenario's true calibration as sins-cal/1 (see
 * simulator.hpp). Kept apart from the engine so that the engine and the
 * scenario reader link without the firmware core (the fuzzer).
 */
#include "simulator.hpp"

extern "C" {
#include "cal_json.h"
}

#include <cmath>

namespace sim {

bool scenario_true_cal(const scenario_t &sc, const std::string &scen_path, const std::string &path,
                       std::string &err)
{
    sins_cal_t cal{};
    cal.g_mps2 = sc.g;
    cal.has_accel = true;
    cal.has_gyro = true;
    for (int a = 0; a < 2; a++) {
        cal_quad_t &q = a == 0 ? cal.accel : cal.gyro;
        for (int r = 0; r < 3; r++) {
            for (int c = 0; c < 3; c++) {
                q.K[r][c] = sc.s[a][r].u[c];
            }
        }
        for (int c = 0; c < 3; c++) {
            q.Kp[c] = sc.s[a][3].u[c];
        }
        double inv[3][3];
        if (cal_inv3(q.K, inv) == 0.0) {
            err = scen_path + ": the scenario's axes are singular: no calibration for --cal-out";
            return false;
        }
        for (int c = 0; c < 3; c++) {
            q.K0[c] = q.Kp[0] * inv[0][c] + q.Kp[1] * inv[1][c] + q.Kp[2] * inv[2][c];
        }
        for (int i = 0; i < 4; i++) {
            q.scale[i] = sc.s[a][i].scale;
            q.bias[i] = sc.s[a][i].bias;
            q.noise[i] = std::sqrt(sc.s[a][i].sigma * sc.s[a][i].sigma + 1.0 / 12.0);
            for (int c = 0; c < 3; c++) {
                q.pos_m[i][c] = a == 0 ? sc.s[a][i].pos[c] : 0.0;
            }
        }
        q.has_noise = true;
        q.has_pos = a == 0 && sc.has_pos;
    }
    char ebuf[512];
    std::string name;
    for (char ch : sc.name) {
        name += (ch == '"' || ch == '\\' || static_cast<unsigned char>(ch) < 0x20u) ? '_' : ch;
    }
    const std::string extra = "{\"note\": \"true calibration of sins-sim scenario '" + name + "'\"}";
    if (cal_json_save(path.c_str(), &cal, extra.c_str(), ebuf, sizeof ebuf) != 0) {
        err = ebuf;
        return false;
    }
    return true;
}

} // namespace sim
