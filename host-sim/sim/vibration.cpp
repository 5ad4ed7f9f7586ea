/*
 * vibration.cpp - see vibration.hpp and docs/scenario.md "Vibration".
 */
#include "vibration.hpp"
#include "simulator.hpp"

#include <cmath>

extern "C" {
#include "sins/cal.h"
}

namespace sim {

namespace {

constexpr double kPi = SINS_PI; // sins/cal.h: the one pi

double frac(double x) { return x - std::floor(x); }

} // namespace

void vib_engine::init(const scenario_t &sc, uint64_t seed, double period_b, const double delays[3])
{
    v_ = &sc.vib;
    period_[0] = 1.0 / static_cast<double>(sc.rate_hz);
    period_[1] = period_b;
    for (int k = 0; k < 3; k++) {
        delay_[k] = delays[k];
    }
    if (v_->tones <= 0) {
        return;
    }
    /* its own stream (seed * 64 + 48: apart from the sensors' streams) */
    xoshiro256 rng(seed * 64u + 48u + 0x9E3779B97F4A7C15ull);
    auto uni = [&rng]() { return static_cast<double>(rng.next() >> 11) * 0x1p-53; };
    const double lo = v_->band_hz[0], hi = v_->band_hz[1];
    const int n = v_->tones;
    for (int ax = 0; ax < 6; ax++) {
        const double rms = ax < 3 ? v_->acc_rms[ax] : v_->rate_rms[ax - 3];
        for (int k = 0; k < n; k++) {
            tone_t t;
            t.hz = lo + (static_cast<double>(k) + uni()) * (hi - lo) / static_cast<double>(n);
            t.w = 2.0 * kPi * t.hz;
            t.ph = 2.0 * kPi * uni();
            t.amp = rms * std::sqrt(2.0 / static_cast<double>(n));
            if (rms > 0.0) {
                tone_[ax].push_back(t);
            }
        }
        for (int g = 0; g < 2; g++) {
            for (const tone_t &t : tone_[ax]) {
                sr_[g][ax].push_back(std::cos(2.0 * kPi * frac(t.hz * period_[g])));
                si_[g][ax].push_back(std::sin(2.0 * kPi * frac(t.hz * period_[g])));
            }
            zr_[g][ax].assign(tone_[ax].size(), 1.0);
            zi_[g][ax].assign(tone_[ax].size(), 0.0);
        }
        for (int d = 0; d < 3; d++) {
            for (const tone_t &t : tone_[ax]) {
                dr_[d][ax].push_back(std::cos(2.0 * kPi * frac(t.hz * delay_[d])));
                di_[d][ax].push_back(-std::sin(2.0 * kPi * frac(t.hz * delay_[d])));
            }
        }
    }
}

void vib_engine::sync(int g, double t)
{
    for (int ax = 0; ax < 6; ax++) {
        for (size_t k = 0u; k < tone_[ax].size(); k++) {
            const tone_t &x = tone_[ax][k];
            const double p = 2.0 * kPi * frac(x.hz * t) + x.ph;
            zr_[g][ax][k] = std::cos(p);
            zi_[g][ax][k] = std::sin(p);
        }
    }
}

void vib_engine::set_grid(int g, int64_t j, double t)
{
    const int64_t step = j - j_[g];
    t_[g] = t;
    if (step == 0) {
        return;
    }
    if (step < 0 || step > 4 || j - jsync_[g] >= 1024) {
        /* exact: at the start, after a jump, and every 1024 samples */
        sync(g, t);
        jsync_[g] = j;
    } else {
        for (int64_t s = 0; s < step; s++) {
            for (int ax = 0; ax < 6; ax++) {
                double *zr = zr_[g][ax].data(), *zi = zi_[g][ax].data();
                const double *sr = sr_[g][ax].data(), *si = si_[g][ax].data();
                for (size_t k = 0u; k < tone_[ax].size(); k++) {
                    const double r = zr[k] * sr[k] - zi[k] * si[k];
                    zi[k] = zr[k] * si[k] + zi[k] * sr[k];
                    zr[k] = r;
                }
            }
        }
    }
    j_[g] = j;
}

void vib_engine::eval(int g, int d, vib_at_t &out) const
{
    out = vib_at_t{};
    const double tau = t_[g] - delay_[d];
    /* the engine's harmonics, in closed form at tau */
    if (!v_->harm.empty()) {
        const double cyc = v_->cycles_at(tau);
        const double f1 = v_->freq_at(tau);
        for (const vib_harmonic_t &h : v_->harm) {
            const double p = 2.0 * kPi * frac(h.order * cyc) + h.phase;
            const double s = std::sin(p), c = std::cos(p);
            const double om = 2.0 * kPi * h.order * f1;
            out.a += h.acc * s;
            out.w += h.rate * s;
            out.wd += h.rate * (om * c);
            out.th -= h.rate * (c / om);
        }
    }
    /* the broadband tones: the grid's phasor turned back by the delay */
    for (int ax = 0; ax < 6; ax++) {
        const size_t n = tone_[ax].size();
        double v = 0.0, vd = 0.0, vi = 0.0;
        for (size_t k = 0u; k < n; k++) {
            const double re = zr_[g][ax][k] * dr_[d][ax][k] - zi_[g][ax][k] * di_[d][ax][k];
            const double im = zr_[g][ax][k] * di_[d][ax][k] + zi_[g][ax][k] * dr_[d][ax][k];
            const tone_t &t = tone_[ax][k];
            v += t.amp * im;
            vd += t.amp * t.w * re;
            vi -= t.amp / t.w * re;
        }
        if (ax < 3) {
            out.a[ax] += v;
        } else {
            out.w[ax - 3] += v;
            out.wd[ax - 3] += vd;
            out.th[ax - 3] += vi;
        }
    }
}

} // namespace sim
