/*
 * calmode_gyro.c - the gyro fit of the board's calibration mode (COMPUTE,
 * after the six-position accelerometer calibration; docs/calmode.md, "The
 * gyros"). Never per sample; run a step per idle call so that the samples
 * never wait. Precision (issue 24): the turn's residual, its Jacobian, the
 * normal equations and their solve in single precision (gf_t: the FPU's
 * own instructions on the board, no soft-double calls); in double what is
 * done once per turn or once per fit: the turns' integer sums less the
 * bias (int64, up to 2^40), the gravity directions (from the double
 * calibration), the triad A being fitted and its inverse, the diagonal.
 *
 * Model: the raw triad counts c = A omega + b (A = D K: the scales times
 * the unit axes, in the accelerometers' frame; b from the poses' means).
 * Over turn t the board summed s = sum (c - b), w = sum k c_k and the coning
 * sum; the rotation vector of the turn, to second order (Bortz; exact for a
 * turn about a fixed axis), is
 *   phi = dt A^-1 s + dt^2 / (2 det A) A^T beta,
 *   beta = 256 cone + (2 w - (n + 1) s) x b          (the bias taken out)
 * ((A^-1 x) x (A^-1 y) = A^T (x x y) / det A). The gravity measured before
 * the turn, u_a, must come out as the one after it, u_b:
 *   r_t = u_b x (exp(-[phi]) u_a)   (about the angle of the miss, rad).
 * Gauss-Newton over the nine entries of A from nominal, robust (a Huber
 * loss, then the turns beyond 5 robust sigmas left out: gyro_weights), the
 * Jacobian exact in phi (the right Jacobian of SO(3)), the coning term's
 * derivative left out (second order). Then the diagonal gyro: counts
 * c0 - b0 = v . omega, least squares over the turns' sum A^-1 s.
 */
#include <math.h>
#include <string.h>

#include "sins/calmode.h"
#include "scratch.h"
#include "dmath.h"

#define GF (sins_scratch.u.gyrofit)

typedef float gf_t;

/* sin and cos of x by their series at x / 2 (|x / 2| <= pi / 2 after the
 * reduction; the first term left out, x^12 / 12!, is below 1e-7 there,
 * single precision's resolution), then the double angle: no libm. */
static void gyro_sincos(gf_t x, gf_t *sn, gf_t *cs)
{
    const gf_t pi = (gf_t)SINS_PI;
    const gf_t tau = 2.0f * pi;
    if ((x > pi || x < -pi) && x < 1e6f && x > -1e6f) { /* beyond: no turn, the fit fails */
        x -= (gf_t)(int32_t)(x / tau + (x < 0.0f ? -0.5f : 0.5f)) * tau;
    }
    const gf_t h = 0.5f * x, h2 = h * h;
    gf_t sh = 0.0f, ch = 0.0f;
    for (uint32_t k = 11u; k >= 3u; k -= 2u) { /* Horner over the odd and even terms */
        sh = h2 / ((gf_t)k * (gf_t)(k - 1u)) * (1.0f - sh);
        ch = h2 / ((gf_t)(k - 1u) * (gf_t)(k - 2u)) * (1.0f - ch);
    }
    sh = h * (1.0f - sh);
    ch = 1.0f - ch;
    *sn = 2.0f * sh * ch;
    *cs = 1.0f - 2.0f * sh * sh;
}

/* cal_inv3 on a matrix of our own */
static double inv3(double (*a)[3], double (*inv)[3])
{
    return cal_inv3((const double (*)[3])a, inv);
}

static double v3_norm(const double a[3])
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

static void m3_vec(double a[3][3], const double x[3], double out[3])
{
    for (uint32_t i = 0u; i < 3u; i++) {
        out[i] = a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2];
    }
}

static void v3f_cross(const gf_t a[3], const gf_t b[3], gf_t out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static gf_t v3f_dot(const gf_t a[3], const gf_t b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static gf_t v3f_norm(const gf_t a[3])
{
    return sqrtf(v3f_dot(a, a));
}

/* [a]x as a matrix */
static void m3f_skew(const gf_t a[3], gf_t m[3][3])
{
    m[0][0] = 0.0f;
    m[0][1] = -a[2];
    m[0][2] = a[1];
    m[1][0] = a[2];
    m[1][1] = 0.0f;
    m[1][2] = -a[0];
    m[2][0] = -a[1];
    m[2][1] = a[0];
    m[2][2] = 0.0f;
}

/* (not const: ISO C before C2X cannot pass gf_t[][] as const) */
static void m3f_mul(gf_t a[3][3], gf_t b[3][3], gf_t out[3][3])
{
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
}

static void m3f_vec(gf_t a[3][3], const gf_t x[3], gf_t out[3])
{
    for (uint32_t i = 0u; i < 3u; i++) {
        out[i] = a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2];
    }
}

/* The gravity direction of a capture's accelerometer means (Q8 counts) in
 * the accelerometers' frame: K^-1 D^-1 (m - b), normalised (double: the
 * calibration's), handed on in single precision. */
static void gyro_unit(const cal_quad_t *qa, double (*kinv)[3], const int32_t m_q8[3],
                      gf_t u[3])
{
    double d[3], v[3];
    for (uint32_t j = 0u; j < 3u; j++) {
        d[j] = ((double)m_q8[j] / 256.0 - qa->bias[j]) / qa->scale[j];
    }
    m3_vec(kinv, d, v);
    const double n = v3_norm(v);
    for (uint32_t j = 0u; j < 3u; j++) {
        u[j] = n > 0.0 ? (gf_t)(v[j] / n) : 0.0f;
    }
}

/* A turn's bias-free sum s (counts) and bias-corrected coning sum beta, in
 * double: the int64 sums less n times the bias (each up to 2^40, their
 * difference small) would lose the difference in single precision. */
static void gyro_sums(const calmode_turn_t *t, const double b[3], double s[3], double beta[3])
{
    const double n = (double)t->run.n;
    double v[3];
    for (uint32_t j = 0u; j < 3u; j++) {
        s[j] = (double)t->run.s[j] - n * b[j];
        v[j] = 2.0 * (double)t->run.w[j] - (n + 1.0) * (double)t->run.s[j];
    }
    beta[0] = (double)CALMODE_CONE_DIV * (double)t->run.cone[0] + (v[1] * b[2] - v[2] * b[1]);
    beta[1] = (double)CALMODE_CONE_DIV * (double)t->run.cone[1] + (v[2] * b[0] - v[0] * b[2]);
    beta[2] = (double)CALMODE_CONE_DIV * (double)t->run.cone[2] + (v[0] * b[1] - v[1] * b[0]);
}

/* Turn t: the residual r (rad) into GF.res, and with jac its Jacobian in
 * A's entries into GF.jac (row-major: column 3i+j is d r / d A[i][j]). */
/* (noinline: the frames of the turn, the finish and the diagonal are not
 * stacked in calmode_fit_step's; the image's stack budget) */
static __attribute__((noinline)) void gyro_turn(const calmode_t *cm, uint32_t t, bool jac)
{
    const calmode_turn_t *tu = &cm->turn[t];
    const cal_quad_t *qa = &cm->result.accel;
    gf_t ua[3], ub[3];
    gyro_unit(qa, GF.kinv, tu->ga_q8, ua);
    gyro_unit(qa, GF.kinv, tu->gb_q8, ub);
    double sd[3], betad[3];
    gyro_sums(tu, cm->result.gyro.bias, sd, betad);
    gf_t s[3], beta[3], y[3];
    for (uint32_t i = 0u; i < 3u; i++) {
        s[i] = (gf_t)sd[i];
        beta[i] = (gf_t)betad[i];
    }
    m3f_vec(GF.ainv, s, y);
    const gf_t dt = 1.0f / (gf_t)cm->cfg.rate_hz;
    gf_t phi[3];
    for (uint32_t i = 0u; i < 3u; i++) {
        const gf_t atb = GF.af[0][i] * beta[0] + GF.af[1][i] * beta[1] + GF.af[2][i] * beta[2];
        phi[i] = dt * y[i] + 0.5f * dt * dt * atb / GF.det;
    }
    const gf_t th = v3f_norm(phi);
    gf_t sn, c;
    gyro_sincos(th, &sn, &c);
    gf_t k[3] = {0.0f, 0.0f, 0.0f};
    for (uint32_t i = 0u; i < 3u && th > 0.0f; i++) {
        k[i] = phi[i] / th;
    }
    /* v = exp(-[phi]) u_a (Rodrigues) */
    gf_t kxu[3], v[3];
    v3f_cross(k, ua, kxu);
    const gf_t ku = v3f_dot(k, ua);
    for (uint32_t i = 0u; i < 3u; i++) {
        v[i] = ua[i] * c - sn * kxu[i] + (1.0f - c) * ku * k[i];
    }
    v3f_cross(ub, v, GF.res);
    if (!jac) {
        return;
    }
    /* J_r = I - (1 - cos)/th^2 [phi]x + (th - sin)/th^3 [phi]x^2, with
     * [phi]x^2 = phi phi^T - th^2 I; below 0.5 rad their series to t2^2
     * (the next terms below 4e-7: the differences would lose digits in
     * single precision) */
    const gf_t t2 = th * th;
    const gf_t c1 = th > 0.5f ? (1.0f - c) / t2 : 0.5f - t2 / 24.0f + t2 * t2 / 720.0f;
    const gf_t c2 = th > 0.5f ? (th - sn) / (t2 * th)
                              : 1.0f / 6.0f - t2 / 120.0f + t2 * t2 / 5040.0f;
    gf_t (*const jr)[3] = GF.t3[0];
    gf_t (*const m1)[3] = GF.t3[1];
    gf_t (*const p)[3] = GF.t3[2];
    m3f_skew(phi, jr);
    const gf_t uv = v3f_dot(ub, v);
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            const gf_t id = i == j ? 1.0f : 0.0f;
            jr[i][j] = id - c1 * jr[i][j] + c2 * (phi[i] * phi[j] - t2 * id);
            m1[i][j] = v[i] * ub[j] - uv * id; /* [u_b]x [v]x */
        }
    }
    /* dr = [u_b]x [v]x J_r dphi, dphi / dA[i][j] = -dt A^-1[:, i] y_j */
    m3f_mul(m1, jr, p);
    m3f_mul(p, GF.ainv, jr);
    for (uint32_t row = 0u; row < 3u; row++) {
        for (uint32_t i = 0u; i < 3u; i++) {
            for (uint32_t j = 0u; j < 3u; j++) {
                GF.jac[row][3u * i + j] = -dt * jr[row][i] * y[j];
            }
        }
    }
}

/* Cholesky solve of the 9x9 normal equations, in place in their lower
 * triangle: x = -N^-1 g. Returns false when a pivot is not positive (a
 * direction the turns do not see: below GYRO_PIVOT_MIN of the largest
 * diagonal, single precision's rounding of it). */
#define GYRO_PIVOT_MIN 1e-6f

/* Converged: the largest relative step below this (single precision's
 * solve: its rounding gives steps of about 1e-7); the finish refuses a fit
 * whose last step is above ten times it. */
#define GYRO_STEP_DONE 1e-6
static bool gyro_solve(gf_t x[9])
{
    gf_t (*const l)[9] = GF.nrm;
    gf_t dmax = 0.0f;
    for (uint32_t i = 0u; i < 9u; i++) {
        dmax = l[i][i] > dmax ? l[i][i] : dmax;
    }
    for (uint32_t i = 0u; i < 9u; i++) {
        for (uint32_t j = 0u; j <= i; j++) {
            gf_t v = l[i][j];
            for (uint32_t k = 0u; k < j; k++) {
                v -= l[i][k] * l[j][k];
            }
            if (i == j) {
                if (!(v > GYRO_PIVOT_MIN * dmax)) {
                    return false;
                }
                l[i][i] = sqrtf(v);
            } else {
                l[i][j] = v / l[j][j];
            }
        }
    }
    gf_t z[9] = {0.0f};
    for (uint32_t i = 0u; i < 9u; i++) {
        gf_t v = -GF.grad[i];
        for (uint32_t k = 0u; k < i; k++) {
            v -= l[i][k] * z[k];
        }
        z[i] = v / l[i][i];
    }
    for (uint32_t ii = 9u; ii > 0u; ii--) {
        const uint32_t i = ii - 1u;
        gf_t v = z[i];
        for (uint32_t k = i + 1u; k < 9u; k++) {
            v -= l[k][i] * x[k];
        }
        x[i] = v / l[i][i];
    }
    return true;
}

/* The median of the last iteration's |residuals|. */
static gf_t gyro_median(uint32_t n)
{
    if (n == 0u || n > CALMODE_TURNS_MAX) {
        return 0.0f; /* not reached: the fit starts with CALMODE_TURNS_MIN turns */
    }
    gf_t r[CALMODE_TURNS_MAX] = {0.0f};
    for (uint32_t i = 0u; i < n; i++) {
        r[i] = GF.r[i];
    }
    for (uint32_t i = 1u; i < n; i++) { /* insertion sort, n <= 12 */
        const gf_t v = r[i];
        uint32_t j = i;
        while (j > 0u && r[j - 1u] > v) {
            r[j] = r[j - 1u];
            j--;
        }
        r[j] = v;
    }
    return (n % 2u) != 0u ? r[n / 2u] : 0.5f * (r[n / 2u - 1u] + r[n / 2u]);
}

/* The weights of the turns from the last iteration's residuals: the first
 * iteration plain; then a Huber loss whose corner is 3 robust sigmas
 * (1.4826 x the median) clamped to [20 urad, 1 mrad], which no disturbed
 * turn can lift; from CALMODE_FIT_CUT_ITER on, a turn beyond 5 robust
 * sigmas (at least 100 urad) is out and the rest are fitted plainly. */
static void gyro_weights(const calmode_t *cm)
{
    const uint32_t n = cm->n_turns;
    const gf_t sig = n > 0u && cm->fit_iter > 0u ? 1.4826f * gyro_median(n) : 0.0f;
    for (uint32_t t = 0u; t < n; t++) {
        gf_t w = 1.0f;
        if (cm->fit_iter >= CALMODE_FIT_CUT_ITER) {
            const gf_t cut = 5.0f * sig > 100e-6f ? 5.0f * sig : 100e-6f;
            w = GF.r[t] <= cut ? 1.0f : 0.0f;
        } else if (cm->fit_iter > 0u) {
            gf_t k = 3.0f * sig;
            k = k < 20e-6f ? 20e-6f : (k > 1e-3f ? 1e-3f : k);
            w = GF.r[t] > k ? k / GF.r[t] : 1.0f;
        }
        GF.w[t] = w;
    }
}

static void gyro_iter_begin(calmode_t *cm)
{
    /* A and its inverse in double, handed to the turns in single precision */
    GF.det = (gf_t)inv3(GF.a, GF.ainvd);
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            GF.af[i][j] = (gf_t)GF.a[i][j];
            GF.ainv[i][j] = (gf_t)GF.ainvd[i][j];
        }
    }
    (void)inv3(cm->result.accel.K, GF.kinv); /* K passed cal_six_compute's checks */
    memset(GF.nrm, 0, sizeof GF.nrm);
    memset(GF.grad, 0, sizeof GF.grad);
    GF.ss = 0.0f;
    gyro_weights(cm);
}

static void gyro_ev(canp_reply_t *ev, uint8_t err, uint8_t aux, uint32_t payload)
{
    ev->code = CANP_EV_GYRO;
    ev->err = err;
    ev->aux = aux;
    ev->payload = payload;
}

static uint32_t gyro_urad(gf_t r)
{
    const double u = (double)r * 1e6;
    return (u >= 0.0 && u < 4294967295.0) ? (uint32_t)dmath_llround(u) : UINT32_MAX;
}

/* The rotation axes of the turns span three dimensions: the scatter matrix
 * of the unit axes (turns of at least 0.3 rad) has det / (trace / 3)^3 at
 * least 0.05 (0 for turns about two axes only, 1 for an even spread). */
static bool gyro_axes_spread(const calmode_t *cm, const cal_nominal_t *nom_g)
{
    double m[3][3];
    memset(m, 0, sizeof m);
    const double dt = 1.0 / (double)cm->cfg.rate_hz;
    for (uint32_t t = 0u; t < cm->n_turns; t++) {
        double s[3], beta[3];
        gyro_sums(&cm->turn[t], cm->result.gyro.bias, s, beta);
        const double n = v3_norm(s);
        if (n * dt / nom_g->scale_nom < 0.3) {
            continue;
        }
        for (uint32_t i = 0u; i < 3u; i++) {
            for (uint32_t j = 0u; j < 3u; j++) {
                m[i][j] += s[i] * s[j] / (n * n);
            }
        }
    }
    double inv[3][3];
    const double det = inv3(m, inv);
    const double tr = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    return tr > 0.0 && det / (tr * tr * tr) >= 0.05;
}

int32_t calmode_gyro_begin(calmode_t *cm, const cal_nominal_t *nom_g)
{
    if (nom_g == NULL || (nom_g->present & 7u) != 7u || !cm->result.has_gyro) {
        gyro_ev(&cm->gyro_ev, CANP_ERR_INCOMPLETE, CALMODE_AUX_AXES, cm->n_turns);
        return 0;
    }
    if (cm->n_turns < CALMODE_TURNS_MIN) {
        gyro_ev(&cm->gyro_ev, CANP_ERR_INCOMPLETE, (uint8_t)(CALMODE_TURNS_MIN - cm->n_turns),
                cm->n_turns);
        return 0;
    }
    if (!gyro_axes_spread(cm, nom_g)) {
        gyro_ev(&cm->gyro_ev, CANP_ERR_INCOMPLETE, CALMODE_AUX_AXES | 3u, cm->n_turns);
        return 0;
    }
    memset(&GF, 0, sizeof GF);
    for (uint32_t i = 0u; i < 3u; i++) {
        GF.a[i][i] = nom_g->scale_nom;
    }
    cm->fit_t = 0u;
    cm->fit_iter = 0u;
    gyro_iter_begin(cm);
    return 1;
}

/* The diagonal gyro: c0 - b0 = v . omega, least squares over the turns'
 * sums A^-1 s; into q's Kp and scale[3]. False when the turns do not fix it. */
static __attribute__((noinline)) bool gyro_diagonal(const calmode_t *cm, cal_quad_t *q)
{
    double (*const m)[3] = GF.m3[0];
    double (*const inv)[3] = GF.m3[1];
    double rhs[3] = {0.0, 0.0, 0.0};
    memset(GF.m3, 0, sizeof GF.m3);
    (void)inv3(GF.a, GF.ainvd);
    for (uint32_t t = 0u; t < cm->n_turns; t++) {
        double s[3], beta[3], y[3];
        gyro_sums(&cm->turn[t], q->bias, s, beta);
        m3_vec(GF.ainvd, s, y);
        const double s0 = (double)cm->turn[t].run.s[3] - (double)cm->turn[t].run.n * q->bias[3];
        for (uint32_t i = 0u; i < 3u; i++) {
            rhs[i] += y[i] * s0;
            for (uint32_t j = 0u; j < 3u; j++) {
                m[i][j] += y[i] * y[j];
            }
        }
    }
    if (inv3(m, inv) == 0.0) {
        return false;
    }
    double v[3];
    m3_vec(inv, rhs, v);
    const double sc = v3_norm(v);
    if (!(sc > 0.0)) {
        return false;
    }
    q->scale[3] = sc;
    for (uint32_t j = 0u; j < 3u; j++) {
        q->Kp[j] = v[j] / sc;
    }
    return true;
}

/* The fit converged: the triad's axes and scales from A, the diagonal
 * gyro from the turns, into cm->result.gyro when they pass the checks
 * (else it keeps the six-position's nominal axes). */
static __attribute__((noinline)) void gyro_finish(calmode_t *cm, const cal_nominal_t *nom_g)
{
    const uint32_t n = cm->n_turns;
    gf_t ss = 0.0f;
    uint32_t in = 0u;
    for (uint32_t t = 0u; t < n; t++) {
        if (GF.w[t] > 0.0f) {
            ss += GF.r[t] * GF.r[t];
            in++;
        }
    }
    const gf_t rms = in > 0u ? sqrtf(ss / (gf_t)in) : 1.0f;
    if (GF.step > GYRO_STEP_DONE * 10.0 || in + 2u < CALMODE_TURNS_MIN ||
        !((double)rms <= CALMODE_FIT_RMS_MAX)) {
        gyro_ev(&cm->gyro_ev, CANP_ERR_CALCHECK, 0xFFu, gyro_urad(rms));
        return;
    }
    cal_quad_t *q = &cm->result.gyro;
    double *const keep = GF.keep; /* K, Kp, K0, scale: back when the result fails */
    memcpy(&keep[0], q->K, sizeof q->K);
    memcpy(&keep[9], q->Kp, sizeof q->Kp);
    memcpy(&keep[12], q->K0, sizeof q->K0);
    memcpy(&keep[15], q->scale, sizeof q->scale);
    for (uint32_t i = 0u; i < 3u; i++) {
        const double sc = v3_norm(GF.a[i]);
        q->scale[i] = sc;
        for (uint32_t j = 0u; j < 3u; j++) {
            q->K[i][j] = GF.a[i][j] / sc;
        }
    }
    bool ok = (nom_g->present & 8u) == 0u || gyro_diagonal(cm, q);
    double (*const kinv)[3] = GF.m3[0];
    ok = ok && inv3(q->K, kinv) != 0.0;
    for (uint32_t j = 0u; j < 3u && ok; j++) {
        q->K0[j] = q->Kp[0] * kinv[0][j] + q->Kp[1] * kinv[1][j] + q->Kp[2] * kinv[2][j];
    }
    if (!ok || cal_quad_check(q, nom_g, NULL) < 0) {
        memcpy(q->K, &keep[0], sizeof q->K);
        memcpy(q->Kp, &keep[9], sizeof q->Kp);
        memcpy(q->K0, &keep[12], sizeof q->K0);
        memcpy(q->scale, &keep[15], sizeof q->scale);
        gyro_ev(&cm->gyro_ev, CANP_ERR_CALCHECK, 0xFFu, gyro_urad(rms));
        return;
    }
    gyro_ev(&cm->gyro_ev, CANP_OK, (uint8_t)in, gyro_urad(rms));
}

int32_t calmode_fit_step(calmode_t *cm, const cal_nominal_t *nom_g, canp_reply_t *rep,
                         canp_reply_t *ev)
{
    if (cm->state != CALMODE_FITTING) {
        return 0;
    }
    const uint32_t n = cm->n_turns;
    if (cm->fit_t < n) { /* one turn into the normal equations */
        const uint32_t t = cm->fit_t;
        gyro_turn(cm, t, true);
        const gf_t *r = GF.res;
        gf_t (*const jac)[9] = GF.jac;
        const gf_t rn = v3f_norm(r);
        GF.r[t] = rn;
        const gf_t w = GF.w[t];
        GF.ss += w * rn * rn;
        for (uint32_t i = 0u; i < 9u; i++) {
            GF.grad[i] += w * (jac[0][i] * r[0] + jac[1][i] * r[1] + jac[2][i] * r[2]);
            for (uint32_t j = 0u; j <= i; j++) {
                GF.nrm[i][j] += w * (jac[0][i] * jac[0][j] + jac[1][i] * jac[1][j] +
                                     jac[2][i] * jac[2][j]);
            }
        }
        cm->fit_t++;
        return 0;
    }
    /* the end of an iteration: solve, step, and either go on or finish */
    gf_t *const x = GF.x;
    const bool ok = gyro_solve(x);
    bool done = !ok;
    if (ok) {
        double step = 0.0;
        for (uint32_t k = 0u; k < 9u; k++) {
            GF.a[k / 3u][k % 3u] += (double)x[k];
            const double d = fabs((double)x[k]) / nom_g->scale_nom;
            step = d > step ? d : step;
        }
        GF.step = step;
        cm->fit_iter++;
        done = (cm->fit_iter > CALMODE_FIT_CUT_ITER && step < GYRO_STEP_DONE) ||
               cm->fit_iter >= CALMODE_FIT_ITER_MAX;
    }
    if (!done) {
        cm->fit_t = 0u;
        gyro_iter_begin(cm);
        return 0;
    }
    if (!ok) {
        gyro_ev(&cm->gyro_ev, CANP_ERR_INCOMPLETE, CALMODE_AUX_AXES | 3u, n);
    } else {
        gyro_finish(cm, nom_g);
    }
    cm->state = CALMODE_COMPUTED;
    *rep = cm->fit_rep;
    *ev = cm->gyro_ev;
    return 1;
}
