/*
 * simulator.cpp - see simulator.hpp and docs/scenario.md.
 */
#include "simulator.hpp"

#include <cmath>

extern "C" {
#include "sins/cal.h"
}

namespace sim {

namespace {

constexpr double kPi = SINS_PI; // sins/cal.h: the one pi

/* The splitmix64 output function (its state increment is the caller's). */
uint64_t splitmix64(uint64_t x)
{
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/* Quaternion of rotation vector v (rad). */
Eigen::Quaterniond expq(const Eigen::Vector3d &v)
{
    const double a = v.norm();
    if (a < 1e-300) {
        return Eigen::Quaterniond(1, 0, 0, 0);
    }
    const double h = 0.5 * a;
    const double k = std::sin(h) / a;
    return Eigen::Quaterniond(std::cos(h), v.x() * k, v.y() * k, v.z() * k);
}

/* Rotation vector of q (rad), shortest way. */
Eigen::Vector3d logq(Eigen::Quaterniond q)
{
    if (q.w() < 0.0) {
        q.coeffs() = -q.coeffs();
    }
    const Eigen::Vector3d v = q.vec();
    const double s = v.norm();
    if (s < 1e-300) {
        return Eigen::Vector3d::Zero();
    }
    return v * (2.0 * std::atan2(s, q.w()) / s);
}

/* The flight-like profile at tau: body rate, its derivative, navigation acceleration. */
void flight_at(double tau, double amp, Eigen::Vector3d &w, Eigen::Vector3d &wd, Eigen::Vector3d &a)
{
    constexpr double d = kPi / 180.0;
    const double wx[3] = {2 * kPi * 0.5, 2 * kPi * 0.3, 2 * kPi * 0.15}; /* rad/s */
    const double aw[3] = {40 * d, 15 * d, 20 * d};                         /* roll, pitch, yaw */
    for (int k = 0; k < 3; k++) {
        w[k] = amp * aw[k] * std::sin(wx[k] * tau);
        wd[k] = amp * aw[k] * wx[k] * std::cos(wx[k] * tau);
    }
    a = amp * Eigen::Vector3d(3.0 * std::sin(2 * kPi * 0.1 * tau), 1.5 * std::sin(2 * kPi * 0.2 * tau),
                              2.0 * std::sin(2 * kPi * 0.4 * tau));
}

/* Minimum-jerk profile s(x), x in [0, 1], and its first two derivatives. */
void min_jerk(double x, double &s, double &s1, double &s2)
{
    const double x2 = x * x;
    s = x2 * x * (10.0 - 15.0 * x + 6.0 * x2);
    s1 = 30.0 * x2 * (1.0 - x) * (1.0 - x);
    s2 = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x);
}

/* Correlation times of the bias instability terms: two per decade over the
 * band (at least one). */
std::vector<double> flicker_taus(const sensor_t &s)
{
    std::vector<double> t;
    const double lo = s.bi_tau_s[0], hi = s.bi_tau_s[1];
    const int n = 1 + static_cast<int>(std::floor(2.0 * std::log10(hi / lo) + 1e-9));
    for (int k = 0; k < n; k++) {
        t.push_back(lo * std::pow(10.0, 0.5 * k));
    }
    return t;
}

double gm_avar(double q, double T, double tau)
{
    const double x = tau / T;
    if (x < 1e-3) {
        /* the closed form cancels catastrophically for tau << T (a fast
         * rate with the default band): its series, relative error < 1e-7 */
        return q * x * (2.0 / 3.0 - x * (0.5 - x * 7.0 / 30.0));
    }
    return q * (2.0 * x - 3.0 + 4.0 * std::exp(-x) - std::exp(-2.0 * x)) / (x * x);
}

/* Variance of each term for B = 1 count: the log-mean of the summed Allan
 * variance over [2 lo, hi] equals 0.664^2 (2 ln 2 / pi). */
double flicker_q_unit(const sensor_t &s)
{
    const std::vector<double> T = flicker_taus(s);
    const double a = std::log10(2.0 * s.bi_tau_s[0]);
    const double b = std::log10(std::fmax(s.bi_tau_s[1], 2.0 * s.bi_tau_s[0]));
    double sl = 0.0;
    int n = 0;
    for (double l = a; l <= b + 1e-9; l += 0.05) {
        double v = 0.0;
        for (double t : T) {
            v += gm_avar(1.0, t, std::pow(10.0, l));
        }
        sl += std::log(v);
        n++;
    }
    return 2.0 * std::log(2.0) / kPi / std::exp(sl / n);
}

} // namespace

double flicker_avar_unit(const sensor_t &s, double tau)
{
    const double q = flicker_q_unit(s);
    double v = 0.0;
    for (double t : flicker_taus(s)) {
        v += gm_avar(q, t, tau);
    }
    return v;
}

void simulator::flicker_init(int a, int b, uint64_t seed)
{
    const sensor_t &s = sc_.s[a][b];
    flick_[a][b] = normal_gen(splitmix64(seed * 64u + 40u + static_cast<uint64_t>(a * 4 + b) +
                                         0x9E3779B97F4A7C15ull));
    if (!(s.bi > 0.0)) {
        return;
    }
    const double sd = s.bi * std::sqrt(flicker_q_unit(s));
    const double dt = 1.0 / static_cast<double>(sc_.rate_hz);
    flicker_t &f = fl_[a][b];
    for (double T : flicker_taus(s)) {
        const double e = std::exp(-dt / T);
        f.a.push_back(e);
        f.c.push_back(std::sqrt(1.0 - e * e) * sd);
        f.x.push_back(sd * flick_[a][b].next()); /* stationary from the start */
    }
}

double simulator::flicker_next(int a, int b)
{
    flicker_t &f = fl_[a][b];
    double v = 0.0;
    for (size_t k = 0u; k < f.x.size(); k++) {
        v += f.x[k];
        f.x[k] = f.a[k] * f.x[k] + f.c[k] * flick_[a][b].next();
    }
    return v;
}

xoshiro256::xoshiro256(uint64_t seed)
{
    for (uint64_t &w : s_) {
        seed += 0x9E3779B97F4A7C15ull;
        w = splitmix64(seed);
    }
}

double normal_gen::next()
{
    if (have_) {
        have_ = false;
        return spare_;
    }
    double u, v, s;
    do {
        u = static_cast<double>(eng_.next() >> 11) * 0x1p-52 - 1.0;
        v = static_cast<double>(eng_.next() >> 11) * 0x1p-52 - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    have_ = true;
    return u * m;
}

simulator::simulator(const scenario_t &sc, uint64_t seed) : sc_(sc)
{
    const double rate = static_cast<double>(sc.rate_hz);
    double cum = 0.0;
    for (const segment_t &sg : sc.seg) {
        cum += sg.move_s + sg.duration_s;
        seg_end_.push_back(static_cast<uint64_t>(std::llround(cum * rate)));
    }
    n_ = seg_end_.empty() ? 0u : seg_end_.back();
    for (const fault_t &fl : sc.faults) {
        /* the first sample at or after the time (1 us tolerance) */
        f0_.push_back(static_cast<uint64_t>(std::ceil(fl.t0 * rate - 1e-6)));
        f1_.push_back(std::isinf(fl.t1) ? UINT64_MAX
                                        : static_cast<uint64_t>(std::ceil(fl.t1 * rate - 1e-6)));
    }
    q_start_ = sc.q_init;
    q_flight_ = sc.q_init;
    world_ = sc.vib.on || sc.samp.any();
    lead_ = sc.samp.chip_b_sync && sc.samp.b_after_s > 0.0;
    period_b_ = 1.0 / rate / (1.0 + sc.samp.drift_ppm * 1e-6);
    if (sc.vib.on) {
        const double delays[3] = {sc.samp.delay_s[0], sc.samp.delay_s[1], 0.0};
        vib_.init(sc, seed, period_b_, delays);
    }
    for (double &t : temp_) {
        t = sc.temp.profile_at(0.0);
    }
    for (int t = 0; t < 2; t++) {
        for (int i = 0; i < 4; i++) {
            const uint64_t k = static_cast<uint64_t>(t * 4 + i);
            white_[t][i] = normal_gen(splitmix64(seed * 64u + k * 3u + 0x9E3779B97F4A7C15ull));
            walk_[t][i] = normal_gen(splitmix64(seed * 64u + k * 3u + 1u + 0x9E3779B97F4A7C15ull));
            burst_[t][i] = normal_gen(splitmix64(seed * 64u + k * 3u + 2u + 0x9E3779B97F4A7C15ull));
            flicker_init(t, i, seed);
        }
    }
}

simulator::motion_t simulator::motion_at(double back) const
{
    if (back == 0.0) {
        return hist_[i_ % kHist];
    }
    /* linear between the samples around it; before the first sample: the
     * first; back in [-1, 0) (chip B after chip A) needs lead_: sample
     * i_ + 1 is held */
    const double kf = std::floor(back);
    const double fr = back - kf;
    const int64_t k = static_cast<int64_t>(kf);
    auto at = [this](int64_t kb) {
        const int64_t idx = static_cast<int64_t>(i_) - kb;
        return hist_[static_cast<uint64_t>(idx < 0 ? 0 : idx) % kHist];
    };
    const motion_t m0 = at(k), m1 = at(k + 1);
    motion_t m;
    m.f = m0.f + (m1.f - m0.f) * fr;
    m.w = m0.w + (m1.w - m0.w) * fr;
    m.wd = m0.wd + (m1.wd - m0.wd) * fr;
    return m;
}

/* Orientation at the end of segment s started at q0. */
static Eigen::Quaterniond seg_end(const segment_t &s, const Eigen::Quaterniond &q0)
{
    switch (s.kind) {
    case seg_kind::static_pose: return s.q;
    case seg_kind::rotate: return (q0 * expq(s.rate * s.duration_s)).normalized();
    case seg_kind::sine: {
        const double om = 2 * kPi * s.freq_hz;
        return (q0 * expq(s.rate * ((1.0 - std::cos(om * s.duration_s)) / om))).normalized();
    }
    case seg_kind::flight: break;
    }
    return q0;
}

void simulator::motion(uint64_t i, Eigen::Quaterniond &q, Eigen::Vector3d &w, Eigen::Vector3d &wd,
                       Eigen::Vector3d &a_nav)
{
    /* advance to the segment holding t */
    while (seg_ + 1u < sc_.seg.size() && i >= seg_end_[seg_]) {
        const segment_t &s = sc_.seg[seg_];
        if (s.kind == seg_kind::flight) {
            /* finish the integration up to the segment end */
            Eigen::Vector3d fw, fwd, fa;
            const double tend = s.duration_s;
            flight_at(tend, s.amp, fw, fwd, fa);
            q_start_ = (q_flight_ * expq((fw + flight_w_) * (0.5 * (tend - flight_tau_)))).normalized();
        } else {
            q_start_ = seg_end(s, q_start_);
        }
        seg_++;
        q_flight_ = q_start_;
        flight_tau_ = 0.0;
        flight_w_.setZero();
    }
    const segment_t &s = sc_.seg[seg_];
    const uint64_t i0 = seg_ == 0u ? 0u : seg_end_[seg_ - 1u];
    const double tau = static_cast<double>(i - i0) / static_cast<double>(sc_.rate_hz);
    a_nav.setZero();
    wd.setZero();
    w.setZero();
    switch (s.kind) {
    case seg_kind::static_pose:
        if (tau < s.move_s) {
            const Eigen::Vector3d v = logq(q_start_.conjugate() * s.q);
            double m, m1, m2;
            min_jerk(tau / s.move_s, m, m1, m2);
            q = q_start_ * expq(v * m);
            w = v * (m1 / s.move_s);
            wd = v * (m2 / (s.move_s * s.move_s));
        } else {
            q = s.q;
        }
        break;
    case seg_kind::rotate:
        q = q_start_ * expq(s.rate * tau);
        w = s.rate;
        break;
    case seg_kind::sine: {
        const double om = 2 * kPi * s.freq_hz;
        q = q_start_ * expq(s.rate * ((1.0 - std::cos(om * tau)) / om));
        w = s.rate * std::sin(om * tau);
        wd = s.rate * (om * std::cos(om * tau));
        break;
    }
    case seg_kind::flight: {
        flight_at(tau, s.amp, w, wd, a_nav);
        if (tau > flight_tau_) { /* trapezoidal step from the previous sample */
            q_flight_ = (q_flight_ * expq((w + flight_w_) * (0.5 * (tau - flight_tau_)))).normalized();
            flight_tau_ = tau;
        }
        flight_w_ = w;
        q = q_flight_;
        break;
    }
    }
}

void simulator::next(sample_t &out)
{
    const double rate = static_cast<double>(sc_.rate_hz);
    const double t = static_cast<double>(i_) / rate;
    out.t_us = i_ * 1000000u / sc_.rate_hz;
    Eigen::Quaterniond q;
    Eigen::Vector3d w, wd, a_nav;
    Eigen::Vector3d f;
    if (lead_) { /* sample i_ was computed one step ahead (the first now); then i_ + 1 */
        if (i_ == 0u) {
            motion(0u, q, w, wd, a_nav);
            hist_[0] = motion_t{q.conjugate() * (a_nav + Eigen::Vector3d(0.0, 0.0, sc_.g)), w, wd};
        }
        const motion_t cur = hist_[i_ % kHist];
        motion(i_ + 1u, q, w, wd, a_nav);
        hist_[(i_ + 1u) % kHist] = motion_t{q.conjugate() * (a_nav + Eigen::Vector3d(0.0, 0.0, sc_.g)), w, wd};
        f = cur.f;
        w = cur.w;
        wd = cur.wd;
    } else {
        motion(i_, q, w, wd, a_nav);
        f = q.conjugate() * (a_nav + Eigen::Vector3d(0.0, 0.0, sc_.g));
    }
    out.f = f;
    out.w = w;
    /* the world (vibration, anti-alias delays, chip B's clock): each part
     * type of each chip reads the motion at its own instant */
    motion_t in[2][2]; /* chip A, chip B; accel, gyro */
    if (world_) {
        hist_[i_ % kHist] = motion_t{f, w, wd};
        double t_b = t;
        const bool b_own = !sc_.samp.chip_b_sync || sc_.samp.b_after_s != 0.0; /* chip B at its own instant */
        if (sc_.samp.chip_b_sync && sc_.samp.b_after_s != 0.0) { /* chip A's clock, b_after_s later */
            t_b = t + sc_.samp.b_after_s;
            if (sc_.vib.on) {
                vib_.set_grid(1, static_cast<int64_t>(i_), t_b);
            }
        }
        if (!sc_.samp.chip_b_sync) { /* chip B's latest sample at or before t */
            const double j = std::floor((t + sc_.samp.skew_s) / period_b_ + 1e-9);
            t_b = j * period_b_ - sc_.samp.skew_s;
            if (sc_.vib.on) {
                vib_.set_grid(1, static_cast<int64_t>(j), t_b);
            }
        }
        if (sc_.vib.on) {
            vib_.set_grid(0, static_cast<int64_t>(i_), t);
            vib_at_t v;
            vib_.eval(0, 2, v); /* the truth: chip A's instant, no delay */
            out.f = expq(v.th).conjugate() * f + v.a;
            out.w = w + v.w;
        }
        for (int c = 0; c < (b_own ? 2 : 1); c++) {
            for (int a = 0; a < 2; a++) {
                const double back = ((c == 0 ? 0.0 : t - t_b) + sc_.samp.delay_s[a]) * rate;
                motion_t &m = in[c][a];
                m = motion_at(back);
                if (sc_.vib.on) {
                    vib_at_t v;
                    vib_.eval(c, a, v);
                    m.f = expq(v.th).conjugate() * m.f + v.a;
                    m.w += v.w;
                    m.wd += v.wd;
                }
            }
        }
        if (!b_own) {
            in[1][0] = in[0][0];
            in[1][1] = in[0][1];
        }
    }
    out.missing = false;
    out.active = 0u;

    double scale_k[2][4] = {{1, 1, 1, 1}, {1, 1, 1, 1}};
    double add[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
    int over[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}}; /* 0 none, 1 stuck, 2 zero, 3 sat+, 4 sat- */
    for (size_t k = 0u; k < sc_.faults.size(); k++) {
        const fault_t &fl = sc_.faults[k];
        if (!(i_ >= f0_[k] && i_ < f1_[k])) {
            continue;
        }
        if (k < 32u) {
            out.active |= 1u << k;
        }
        const int a = fl.triad, b = fl.idx;
        switch (fl.kind) {
        case fault_kind::bias_step: add[a][b] += fl.value; break;
        case fault_kind::drift: add[a][b] += fl.value * (t - fl.t0); break;
        case fault_kind::noise_burst: add[a][b] += fl.value * burst_[a][b].next(); break;
        case fault_kind::scale_change: scale_k[a][b] *= fl.value; break;
        case fault_kind::stuck: over[a][b] = 1; break;
        case fault_kind::zero: over[a][b] = 2; break;
        case fault_kind::saturation: over[a][b] = fl.value > 0.0 ? 3 : 4; break;
        case fault_kind::missing: out.missing = true; break;
        }
    }
    const double sqdt = std::sqrt(1.0 / rate);
    if (sc_.temp.on) { /* the sites follow the profile through their lag (exact first order) */
        const double pt = sc_.temp.profile_at(t);
        for (int b = 0; b < 4; b++) {
            if (i_ > 0u) {
                const double l = sc_.temp.lag_s[b];
                temp_[b] = l > 0.0 ? temp_[b] + (pt - temp_[b]) * -std::expm1(-1.0 / (rate * l)) : pt;
            }
            out.temp_c[b] = temp_[b];
        }
    }
    for (int a = 0; a < 2; a++) {
        const double fs = static_cast<double>(sc_.fs[a]);
        for (int b = 0; b < 4; b++) {
            const sensor_t &s = sc_.s[a][b];
            Eigen::Vector3d fi;
            Eigen::Vector3d fo = f; /* the specific force at the origin (the g-sensitivity's) */
            if (world_) { /* the motion at this part's instant (chip B: the diagonal site) */
                const motion_t &m = in[b == 3 ? 1 : 0][a];
                fi = a == 0 ? m.f : m.w;
                fo = m.f;
                if (a == 0 && sc_.has_pos) {
                    fi += m.wd.cross(s.pos) + m.w.cross(m.w.cross(s.pos));
                }
            } else if (a == 0) {
                fi = f;
                if (sc_.has_pos) {
                    fi += wd.cross(s.pos) + w.cross(w.cross(s.pos));
                }
            } else {
                fi = w;
            }
            double sc_t = 1.0;
            double b_t = 0.0;
            if (sc_.temp.on) { /* the thermal truth at the site's temperature */
                const double d = temp_[b] - sc_.temp.t_ref_c;
                sc_t += d * (s.scale_tc[0] + d * (s.scale_tc[1] + d * s.scale_tc[2]));
                b_t = d * (s.bias_tc[0] + d * (s.bias_tc[1] + d * s.bias_tc[2]));
            }
            double v = s.scale * sc_t * scale_k[a][b] * s.u.dot(fi) + s.bias + b_t;
            if (a == 1 && s.gsens.squaredNorm() > 0.0) { /* g-sensitivity: scale (u . w + g . f) */
                v += s.scale * sc_t * scale_k[a][b] * s.gsens.dot(fo);
            }
            if (s.rw > 0.0) {
                v += rw_[a][b];
                rw_[a][b] += s.rw * sqdt * walk_[a][b].next();
            }
            if (s.sigma > 0.0) {
                v += s.sigma * white_[a][b].next();
            }
            if (s.bi > 0.0) {
                v += flicker_next(a, b);
            }
            v += add[a][b];
            v = v > fs ? fs : (v < -fs ? -fs : v);
            /* round half away from zero (as llround), |v| <= fs < 2^31 */
            int32_t c = static_cast<int32_t>(v >= 0.0 ? v + 0.5 : v - 0.5);
            switch (over[a][b]) {
            case 1: c = have_prev_ ? prev_[a][b] : c; break;
            case 2: c = 0; break;
            case 3: c = sc_.fs[a]; break;
            case 4: c = -sc_.fs[a]; break;
            default: break;
            }
            out.m[a][b] = c;
            prev_[a][b] = c;
        }
    }
    have_prev_ = true;
    i_++;
}

} // namespace sim
