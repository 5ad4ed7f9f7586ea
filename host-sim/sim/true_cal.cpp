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
        if (sc.has_thermal()) { /* the thermal truth: it holds everywhere; the
                                   part's range, widened to the profile's */
            cal_thermal_t &t = q.thermal;
            q.has_thermal = true;
            t.t_ref_c = sc.temp.t_ref_c;
            t.t_min_c = std::fmin(CAL_THERM_T_MIN_C, std::fmin(sc.temp.start_c, sc.temp.end_c));
            t.t_max_c = std::fmax(CAL_THERM_T_MAX_C, std::fmax(sc.temp.start_c, sc.temp.end_c));
            for (int i = 0; i < 4; i++) {
                uint8_t db = 0, ds = 0;
                for (int k = 0; k < 3; k++) {
                    t.bias_poly[i][k] = sc.s[a][i].bias_tc[k];
                    t.scale_poly[i][k] = sc.s[a][i].scale_tc[k];
                    db = sc.s[a][i].bias_tc[k] != 0.0 ? static_cast<uint8_t>(k + 1) : db;
                    ds = sc.s[a][i].scale_tc[k] != 0.0 ? static_cast<uint8_t>(k + 1) : ds;
                }
                t.bias_deg[i] = db;
                t.scale_deg[i] = ds;
                t.resid[i] = 0.0;
            }
        }
    }
    cal.has_gsens = sc.has_gsens(); /* the gyros' g-sensitivity, rad/s per m/s^2 */
    for (int i = 0; i < 4; i++) {
        for (int c = 0; c < 3; c++) {
            cal.gsens[i][c] = sc.s[1][i].gsens[c];
        }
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
