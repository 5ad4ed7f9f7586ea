// truth.hpp - the sensor model (tests/lib/sensor_model.hpp) under the names
// of the exact-recovery unit tests of cal_six_compute (test_cal_six.cpp:
// pose means straight from the model, no recording). Recordings with noise
// come from sins-sim (test_calib_tool.cpp).
//
// Ranges of a random quad: each axis tilted by up to mis_rad (default
// 10 mrad) in a random direction, scale within +-3 % of nominal, bias up to
// bias_counts (default 40 mg equivalent).

#pragma once

#include "sensor_model.hpp"

namespace truth {

using sensor_model::angle;
using sensor_model::kG;
using sensor_model::kPi;
using sensor_model::Quad;
using sensor_model::random_quad;
using sensor_model::tilt;

}  // namespace truth
