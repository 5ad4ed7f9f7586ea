// gravity.cpp - normal gravity of the WGS 84 ellipsoid (docs/calibration.md
// "Local gravity"). Source: NIMA TR8350.2, "Department of Defense World
// Geodetic System 1984", 3rd ed., 2000: eq. 4-1 (Somigliana's closed form
// on the ellipsoid) and eq. 4-3 (the second-order expansion in height).
#include "calib.hpp"

#include <cmath>

namespace sins_calib {

double normal_gravity(double lat_deg, double h_m)
{
    constexpr double a = 6378137.0;                 // semi-major axis, m
    constexpr double f = 1.0 / 298.257223563;       // flattening
    constexpr double m = 0.00344978650684;          // omega^2 a^2 b / GM
    constexpr double gamma_e = 9.7803253359;        // normal gravity at the equator, m/s^2
    constexpr double k = 0.00193185265241;          // (b gamma_p) / (a gamma_e) - 1
    constexpr double e2 = 6.69437999014e-3;         // first eccentricity squared
    const double s = std::sin(lat_deg * kPi / 180.0);
    const double s2 = s * s;
    const double g0 = gamma_e * (1.0 + k * s2) / std::sqrt(1.0 - e2 * s2);
    return g0 * (1.0 - 2.0 / a * (1.0 + f + m - 2.0 * f * s2) * h_m + 3.0 / (a * a) * h_m * h_m);
}

}  // namespace sins_calib
