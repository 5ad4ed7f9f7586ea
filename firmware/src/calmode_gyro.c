/*
 * calmode_gyro.c - the gyro fit of the board's calibration mode (COMPUTE,
 * after the six-position accelerometer calibration; docs/calmode.md, "The
 * gyros"). Double precision, never per sample; run a step per idle call so
 * that the samples never wait.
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
 * Gauss-Newton over the nine entries of A from nominal, a Huber loss from
 * the fourth iteration on (corner 3 x 1.4826 x the median |r|), the
 * Jacobian exact in phi (the right Jacobian of SO(3)), the coning term's
 * derivative left out (second order). Then the diagonal gyro: counts
 * c0 - b0 = v . omega, least squares over the turns' sum A^-1 s.
 */
#include <math.h>
#include <string.h>

#include "sins/calmode.h"
#include "scratch.h"

#define GF (sins_scratch.u.gyrofit)

/* cal_inv3 on a matrix of our own */
static double inv3(double (*a)[3], double (*inv)[3])
{
    return cal_inv3((const double (*)[3])a, inv);
}

static void v3_cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double v3_norm(const double a[3])
{
    return sqrt(v3_dot(a, a));
}

/* [a]x as a matrix */
static void m3_skew(const double a[3], double m[3][3])
{
    m[0][0] = 0.0;
    m[0][1] = -a[2];
    m[0][2] = a[1];
    m[1][0] = a[2];
    m[1][1] = 0.0;
    m[1][2] = -a[0];
    m[2][0] = -a[1];
    m[2][1] = a[0];
    m[2][2] = 0.0;
}

/* (not const: ISO C before C2X cannot pass double[][] as const) */
static void m3_mul(double a[3][3], double b[3][3], double out[3][3])
{
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
}

static void m3_vec(double a[3][3], const double x[3], double out[3])
{
    for (uint32_t i = 0u; i < 3u; i++) {
        out[i] = a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2];
    }
}

/* The gravity direction of a capture's accelerometer means (Q8 counts) in
 * the accelerometers' frame: K^-1 D^-1 (m - b), normalised. */
static void gyro_unit(const cal_quad_t *qa, double (*kinv)[3], const int32_t m_q8[3],
                      double u[3])
{
    double d[3];
    for (uint32_t j = 0u; j < 3u; j++) {
        d[j] = ((double)m_q8[j] / 256.0 - qa->bias[j]) / qa->scale[j];
    }
    m3_vec(kinv, d, u);
    const double n = v3_norm(u);
    for (uint32_t j = 0u; j < 3u; j++) {
        u[j] = n > 0.0 ? u[j] / n : 0.0;
    }
}

/* A turn's bias-free sum s (counts) and bias-corrected coning sum beta. */
static void gyro_sums(const calmode_turn_t *t, const double b[3], double s[3], double beta[3])
{
    const double n = (double)t->run.n;
    double v[3];
    for (uint32_t j = 0u; j < 3u; j++) {
        s[j] = (double)t->run.s[j] - n * b[j];
        v[j] = 2.0 * (double)t->run.w[j] - (n + 1.0) * (double)t->run.s[j];
    }
    double vb[3];
    v3_cross(v, b, vb);
    for (uint32_t j = 0u; j < 3u; j++) {
        beta[j] = (double)CALMODE_CONE_DIV * (double)t->run.cone[j] + vb[j];
    }
}

/* Turn t: the residual r (rad), and with jac non-NULL its Jacobian in A's
 * entries (row-major: column 3i+j is d r / d A[i][j]). */
static void gyro_turn(const calmode_t *cm, uint32_t t, double r[3], double jac[3][9])
{
    const calmode_turn_t *tu = &cm->turn[t];
    const cal_quad_t *qa = &cm->result.accel;
    double kinv[3][3] = {{0.0}};
    (void)cal_inv3(qa->K, kinv); /* K passed cal_six_compute's checks: regular */
    double ua[3], ub[3];
    gyro_unit(qa, kinv, tu->ga_q8, ua);
    gyro_unit(qa, kinv, tu->gb_q8, ub);
    double s[3], beta[3], y[3], atb[3];
    gyro_sums(tu, cm->result.gyro.bias, s, beta);
    m3_vec(GF.ainv, s, y);
    for (uint32_t i = 0u; i < 3u; i++) {
        atb[i] = GF.a[0][i] * beta[0] + GF.a[1][i] * beta[1] + GF.a[2][i] * beta[2];
    }
    const double dt = 1.0 / (double)cm->cfg.rate_hz;
    double phi[3];
    for (uint32_t i = 0u; i < 3u; i++) {
        phi[i] = dt * y[i] + 0.5 * dt * dt * atb[i] / GF.det;
    }
    const double th = v3_norm(phi);
    const double c = cos(th), sn = sin(th);
    double k[3] = {0.0, 0.0, 0.0};
    for (uint32_t i = 0u; i < 3u && th > 0.0; i++) {
        k[i] = phi[i] / th;
    }
    /* v = exp(-[phi]) u_a (Rodrigues) */
    double kxu[3], v[3];
    v3_cross(k, ua, kxu);
    const double ku = v3_dot(k, ua);
    for (uint32_t i = 0u; i < 3u; i++) {
        v[i] = ua[i] * c - sn * kxu[i] + (1.0 - c) * ku * k[i];
    }
    v3_cross(ub, v, r);
    if (jac == NULL) {
        return;
    }
    /* J_r = I - (1 - cos)/th^2 [phi]x + (th - sin)/th^3 [phi]x^2 */
    const double t2 = th * th;
    const double c1 = th > 1e-4 ? (1.0 - c) / t2 : 0.5 - t2 / 24.0;
    const double c2 = th > 1e-4 ? (th - sn) / (t2 * th) : 1.0 / 6.0 - t2 / 120.0;
    double px[3][3], px2[3][3], jr[3][3];
    m3_skew(phi, px);
    m3_mul(px, px, px2);
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            jr[i][j] = (i == j ? 1.0 : 0.0) - c1 * px[i][j] + c2 * px2[i][j];
        }
    }
    /* dr = [u_b]x [v]x J_r dphi, dphi / dA[i][j] = -dt A^-1[:, i] y_j */
    double ubx[3][3], vx[3][3], m1[3][3], p[3][3], q[3][3];
    m3_skew(ub, ubx);
    m3_skew(v, vx);
    m3_mul(ubx, vx, m1);
    m3_mul(m1, jr, p);
    m3_mul(p, GF.ainv, q);
    for (uint32_t row = 0u; row < 3u; row++) {
        for (uint32_t i = 0u; i < 3u; i++) {
            for (uint32_t j = 0u; j < 3u; j++) {
                jac[row][3u * i + j] = -dt * q[row][i] * y[j];
            }
        }
    }
}

/* Cholesky solve of the 9x9 normal equations in place: x = -N^-1 g.
 * Returns false when a pivot is not positive (a direction the turns do not
 * see). */
static bool gyro_solve(double x[9])
{
    double l[9][9];
    memset(l, 0, sizeof l);
    double dmax = 0.0;
    for (uint32_t i = 0u; i < 9u; i++) {
        dmax = GF.nrm[i][i] > dmax ? GF.nrm[i][i] : dmax;
    }
    for (uint32_t i = 0u; i < 9u; i++) {
        for (uint32_t j = 0u; j <= i; j++) {
            double v = GF.nrm[i][j];
            for (uint32_t k = 0u; k < j; k++) {
                v -= l[i][k] * l[j][k];
            }
            if (i == j) {
                if (!(v > 1e-12 * dmax)) {
                    return false;
                }
                l[i][i] = sqrt(v);
            } else {
                l[i][j] = v / l[j][j];
            }
        }
    }
    double z[9];
    for (uint32_t i = 0u; i < 9u; i++) {
        double v = -GF.grad[i];
        for (uint32_t k = 0u; k < i; k++) {
            v -= l[i][k] * z[k];
        }
        z[i] = v / l[i][i];
    }
    for (uint32_t ii = 9u; ii > 0u; ii--) {
        const uint32_t i = ii - 1u;
        double v = z[i];
        for (uint32_t k = i + 1u; k < 9u; k++) {
            v -= l[k][i] * x[k];
        }
        x[i] = v / l[i][i];
    }
    return true;
}

/* The Huber corner from the last iteration's residuals: 3 x 1.4826 x
 * median, at least 20 urad. */
static double gyro_huber(uint32_t n)
{
    double r[CALMODE_TURNS_MAX];
    for (uint32_t i = 0u; i < n; i++) {
        r[i] = GF.r[i];
    }
    for (uint32_t i = 1u; i < n; i++) { /* insertion sort, n <= 12 */
        const double v = r[i];
        uint32_t j = i;
        while (j > 0u && r[j - 1u] > v) {
            r[j] = r[j - 1u];
            j--;
        }
        r[j] = v;
    }
    const double med = (n % 2u) != 0u ? r[n / 2u] : 0.5 * (r[n / 2u - 1u] + r[n / 2u]);
    const double k = 3.0 * 1.4826 * med;
    return k > 20e-6 ? k : 20e-6;
}

static void gyro_iter_begin(calmode_t *cm)
{
    GF.det = inv3(GF.a, GF.ainv);
    memset(GF.nrm, 0, sizeof GF.nrm);
    memset(GF.grad, 0, sizeof GF.grad);
    GF.ss = 0.0;
    GF.huber = cm->fit_iter >= 3u ? gyro_huber(cm->n_turns) : 0.0;
}

static void gyro_ev(canp_reply_t *ev, uint8_t err, uint8_t aux, uint32_t payload)
{
    ev->code = CANP_EV_GYRO;
    ev->err = err;
    ev->aux = aux;
    ev->payload = payload;
}

static uint32_t gyro_urad(double r)
{
    const double u = r * 1e6;
    return (u >= 0.0 && u < 4294967295.0) ? (uint32_t)lround(u) : UINT32_MAX;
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

/* The fit converged: the triad's axes and scales from A, the diagonal
 * gyro from the turns; into cm->result.gyro when they pass the checks. */
static void gyro_finish(calmode_t *cm, const cal_nominal_t *nom_g)
{
    const uint32_t n = cm->n_turns;
    double ss = 0.0;
    uint32_t in = 0u;
    for (uint32_t t = 0u; t < n; t++) {
        if (GF.huber <= 0.0 || GF.r[t] <= GF.huber) {
            ss += GF.r[t] * GF.r[t];
            in++;
        }
    }
    const double rms = in > 0u ? sqrt(ss / (double)in) : 1.0;
    if (GF.step > 1e-6 || in + 2u < CALMODE_TURNS_MIN || !(rms <= CALMODE_FIT_RMS_MAX)) {
        gyro_ev(&cm->gyro_ev, CANP_ERR_CALCHECK, 0xFFu, gyro_urad(rms));
        return;
    }
    cal_quad_t q = cm->result.gyro;
    for (uint32_t i = 0u; i < 3u; i++) {
        const double sc = v3_norm(GF.a[i]);
        q.scale[i] = sc;
        for (uint32_t j = 0u; j < 3u; j++) {
            q.K[i][j] = GF.a[i][j] / sc;
        }
    }
    if ((nom_g->present & 8u) != 0u) {
        /* c0 - b0 = v . omega: normal equations over the turns' sum A^-1 s */
        double m[3][3], rhs[3] = {0.0, 0.0, 0.0};
        memset(m, 0, sizeof m);
        (void)inv3(GF.a, GF.ainv);
        for (uint32_t t = 0u; t < n; t++) {
            double s[3], beta[3], y[3];
            gyro_sums(&cm->turn[t], q.bias, s, beta);
            m3_vec(GF.ainv, s, y);
            const double s0 = (double)cm->turn[t].run.s[3] - (double)cm->turn[t].run.n * q.bias[3];
            for (uint32_t i = 0u; i < 3u; i++) {
                rhs[i] += y[i] * s0;
                for (uint32_t j = 0u; j < 3u; j++) {
                    m[i][j] += y[i] * y[j];
                }
            }
        }
        double inv[3][3];
        if (inv3(m, inv) == 0.0) {
            gyro_ev(&cm->gyro_ev, CANP_ERR_INCOMPLETE, CALMODE_AUX_AXES | 3u, n);
            return;
        }
        double v[3];
        m3_vec(inv, rhs, v);
        const double sc = v3_norm(v);
        q.scale[3] = sc;
        for (uint32_t j = 0u; j < 3u; j++) {
            q.Kp[j] = sc > 0.0 ? v[j] / sc : 0.0;
        }
    }
    double kinv[3][3];
    if (inv3(q.K, kinv) == 0.0) {
        gyro_ev(&cm->gyro_ev, CANP_ERR_CALCHECK, 0xFFu, gyro_urad(rms));
        return;
    }
    for (uint32_t j = 0u; j < 3u; j++) {
        q.K0[j] = q.Kp[0] * kinv[0][j] + q.Kp[1] * kinv[1][j] + q.Kp[2] * kinv[2][j];
    }
    if (cal_quad_check(&q, nom_g, NULL) < 0) {
        gyro_ev(&cm->gyro_ev, CANP_ERR_CALCHECK, 0xFFu, gyro_urad(rms));
        return;
    }
    cm->result.gyro = q;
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
        double r[3], jac[3][9];
        gyro_turn(cm, t, r, jac);
        const double rn = v3_norm(r);
        GF.r[t] = rn;
        const double w = (GF.huber > 0.0 && rn > GF.huber) ? GF.huber / rn : 1.0;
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
    for (uint32_t i = 0u; i < 9u; i++) {
        for (uint32_t j = i + 1u; j < 9u; j++) {
            GF.nrm[i][j] = GF.nrm[j][i];
        }
    }
    double x[9];
    const bool ok = gyro_solve(x);
    bool done = !ok;
    if (ok) {
        double step = 0.0;
        for (uint32_t k = 0u; k < 9u; k++) {
            GF.a[k / 3u][k % 3u] += x[k];
            const double d = fabs(x[k]) / nom_g->scale_nom;
            step = d > step ? d : step;
        }
        GF.step = step;
        cm->fit_iter++;
        done = (cm->fit_iter >= 5u && step < 1e-10) || cm->fit_iter >= CALMODE_FIT_ITER_MAX;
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
