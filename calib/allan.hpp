// allan.hpp - the overlapping Allan deviation of a uniformly sampled series
// and the fit of its three noise terms (docs/calibration.md, "Noise").
//
// Estimator (IEEE Std 1139 / 952, the same as allantools' oadev with
// frequency data): from the phase x_0 = 0, x_{k+1} = x_k + y_k dt
// (k = 0..n-1, n + 1 phase points), for a cluster of m samples, tau = m dt,
//   avar(tau) = sum_{k=0}^{n-2m} (x_{k+2m} - 2 x_{k+m} + x_k)^2 / (2 tau^2 (n + 1 - 2m)).
// One pass over the phase per cluster size: O(n) per tau, O(n) memory (the
// phase, doubles). y is centred on its mean first (the deviation does not
// see a constant), so the running sum stays small and exact to ~1e-13.
//
// Fit: avar(tau) = N^2 / tau + (0.664 B)^2 + K^2 tau / 3 (white noise, the
// flat floor of bias instability, random walk), non-negative weighted least
// squares on the relative error of each point (weight: its equivalent
// degrees of freedom), over the cluster times of at least kFitMinM samples.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace allan {

// 0.664 = sqrt(2 ln 2 / pi): the flat floor of flicker noise is 0.664 B.
constexpr double kFloor = 0.66435;
// Cluster sizes below this are left out of the fit (a sensor's anti-alias
// filter and decimation correlate neighbouring samples).
constexpr uint64_t kFitMinM = 10;

// Cluster sizes m (samples) for n samples at rate_hz: log-spaced,
// per_decade per decade, from 1 to floor(n / 10) (a tenth of the record),
// always with the m of 1, 10, 100 and 1000 s where they fit; ascending,
// unique. Empty when n < 10.
std::vector<uint64_t> cluster_sizes(size_t n, double rate_hz, int per_decade = 10);

// Overlapping Allan deviation of y[0..n) (units of y) at each m of ms
// (each 1 <= m <= n / 2), into adev (same length). O(n) per m.
void oadev(const double *y, size_t n, double rate_hz, const std::vector<uint64_t> &ms,
           std::vector<double> &adev);

// Equivalent degrees of freedom of an overlapping avar estimate with n
// samples and cluster m, for the noise that dominates there (Riley,
// NIST SP 1065 "simple" forms): alpha 0 white FM, -1 flicker FM, -2 random
// walk FM. Used as the weight of a point.
double edf(size_t n, uint64_t m, int alpha = 0);

struct Term {
    double value = 0;              // N (unit sqrt(s)), B (unit), K (unit / sqrt(s))
    double tau_lo = 0, tau_hi = 0; // where it is the largest of the three terms; 0, 0: nowhere
};

struct Fit {
    Term white, bias_inst, rand_walk;
    double rms_rel = 0;   // RMS relative error of the fitted adev over the fitted points
    size_t points = 0;    // points fitted
    double adev_min = 0;  // the curve's minimum and its tau (the classic read-out
    double tau_min = 0;   // of the bias instability: adev_min / 0.664)
};

// Fit the three terms to (tau, adev) with n samples behind the curve.
Fit fit(const std::vector<double> &tau, const std::vector<double> &adev,
        const std::vector<uint64_t> &ms, size_t n);

// The model's Allan deviation at tau.
double model(const Fit &f, double tau);

}  // namespace allan
