// decim.hpp - a raw capture's units (issue 21; docs/formats.md, the
// recording's `raw_decim`): a recording made by `sins-can record` from the
// board's raw stream holds, per row, the sum of raw_decim = N samples, one
// count of it at N times the board's nominal sensitivity. sins-calib fits
// in the recording's counts, but every calibration it reads (--base) or
// writes is in the board's own units, so that `sins-can upload` puts it in
// force as it is: scales, biases and the thermal bias polynomials and
// residuals scale by N (counts), the one-sample noise by sqrt(N) (white
// noise: a sum of N samples has sqrt(N) times one sample's); axes, K0,
// positions, the relative scale polynomials, the Allan coefficients (SI)
// and g-sensitivities (SI) are the same.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>

extern "C" {
#include "rec.h"
#include "sins/cal.h"
}

namespace sins_calib {

// f = N: board units to the capture's; f = 1/N: back. f 1: nothing.
inline void cal_decim_scale(sins_cal_t &cal, double f)
{
    if (f == 1.0) return;
    for (cal_quad_t *q : {&cal.accel, &cal.gyro}) {
        for (int i = 0; i < 4; i++) {
            q->scale[i] *= f;
            q->bias[i] *= f;
            q->noise[i] *= std::sqrt(f);
            q->thermal.resid[i] *= f;
            for (unsigned k = 0; k < CAL_POLY_MAX; k++) q->thermal.bias_poly[i][k] *= f;
        }
    }
}

// A recording's raw_decim to the factor into the capture's units.
inline double cal_decim_of(const rec_header_t &h)
{
    return h.raw_decim > 1u ? double(h.raw_decim) : 1.0;
}

}  // namespace sins_calib
