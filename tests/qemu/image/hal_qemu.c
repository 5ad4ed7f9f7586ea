/*
 * hal_qemu.c - sins_hal.h for the mps2-an386 test image (see hal_qemu.h):
 * the sensors are the shared recording source (with the block read), the
 * rows the shared CSV sink (host-sim/ports/), over semihosting.
 */
#include "hal_qemu.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "csv_sink.h"
#include "fdout.h"
#include "sins/fmt.h"
#include "rec_source.h"
#include "sins_hal.h"

#define QEMU_OUTBUF 16384u

static struct {
    rec_source_t src;
    int out_fd;
    csv_sink_t rows;
    char err[REC_ERR_MAX + 64u];
    char obuf[QEMU_OUTBUF];
    /* increments rows and sent CAN frames (optional) */
    int inc_fd;
    csv_sink_t incs;
    char ibuf[4096];
    int can_fd;
    fdout_t can;
    char cbuf[4096];
} qh = {.out_fd = -1, .rows = {.out = {.fd = -1}}, .inc_fd = -1, .incs = {.out = {.fd = -1}},
        .can_fd = -1, .can = {.fd = -1}};

int32_t hal_qemu_open(const char *rec_path, const char *out_path)
{
    qh.out_fd = -1;
    qh.err[0] = '\0';
    /* the block read, like the board: the host replays take the per-sensor path */
    if (rec_source_open(&qh.src, rec_path, true) < 0) {
        (void)snprintf(qh.err, sizeof qh.err, "%s", rec_source_error(&qh.src));
        return -1;
    }
    if (out_path != NULL) {
        qh.out_fd = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (qh.out_fd < 0) {
            (void)snprintf(qh.err, sizeof qh.err, "%s: cannot create: %s", out_path,
                           strerror(errno));
            rec_source_close(&qh.src);
            return -1;
        }
    }
    csv_sink_init(&qh.rows, qh.out_fd, qh.obuf, sizeof qh.obuf);
    return 0;
}

const char *hal_qemu_error(void)
{
    const char *e = rec_source_error(&qh.src);
    return e[0] != '\0' ? e : qh.err;
}

void hal_qemu_puts(const char *s)
{
    csv_sink_puts(&qh.rows, s);
}

int32_t hal_qemu_open_extra(const char *inc_path, const char *can_path)
{
    qh.inc_fd = -1;
    qh.can_fd = -1;
    if (inc_path != NULL) {
        qh.inc_fd = open(inc_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (qh.inc_fd < 0) {
            (void)snprintf(qh.err, sizeof qh.err, "%s: cannot create: %s", inc_path, strerror(errno));
            return -1;
        }
    }
    if (can_path != NULL) {
        qh.can_fd = open(can_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (qh.can_fd < 0) {
            (void)snprintf(qh.err, sizeof qh.err, "%s: cannot create: %s", can_path, strerror(errno));
            return -1;
        }
    }
    csv_sink_init(&qh.incs, qh.inc_fd, qh.ibuf, sizeof qh.ibuf);
    if (inc_path != NULL) {
        csv_sink_puts(&qh.incs, SINS_FMT_INC_HEADER);
    }
    fdout_init(&qh.can, qh.can_fd, qh.cbuf, sizeof qh.cbuf);
    return 0;
}

/* Flush and close one extra output; keeps the first error in *rc. */
static void qemu_close_fd(int *fd, int flush_rc, int32_t *rc)
{
    if (flush_rc < 0 && *rc == 0) {
        *rc = flush_rc;
    }
    if (*fd >= 0 && close(*fd) != 0 && *rc == 0) {
        *rc = -errno;
    }
    *fd = -1;
}

int32_t hal_qemu_close(void)
{
    int32_t rc = csv_sink_flush(&qh.rows);
    qemu_close_fd(&qh.inc_fd, csv_sink_flush(&qh.incs), &rc);
    qemu_close_fd(&qh.can_fd, fdout_flush(&qh.can), &rc);
    csv_sink_init(&qh.incs, -1, qh.ibuf, sizeof qh.ibuf);
    fdout_init(&qh.can, -1, qh.cbuf, sizeof qh.cbuf);
    rec_source_close(&qh.src);
    if (qh.out_fd >= 0 && close(qh.out_fd) != 0 && rc == 0) {
        rc = -errno;
    }
    qh.out_fd = -1;
    csv_sink_init(&qh.rows, -1, qh.obuf, sizeof qh.obuf);
    return rc;
}

static int32_t qemu_cal_fail(const char *path, const char *why)
{
    (void)snprintf(qh.err, sizeof qh.err, "%s:1: %s", path, why);
    return -1;
}

/* The next number of the calibration text, or false at its end or on junk. */
static bool qemu_cal_num(char **s, double *v)
{
    char *end = NULL;
    *v = strtod(*s, &end);
    if (end == *s) {
        return false;
    }
    *s = end;
    return true;
}

static bool qemu_cal_arr(char **s, double *v, size_t n)
{
    for (size_t i = 0u; i < n; i++) {
        if (!qemu_cal_num(s, &v[i])) {
            return false;
        }
    }
    return true;
}

static bool qemu_cal_flag(char **s, bool *b)
{
    double v = 0.0;
    if (!qemu_cal_num(s, &v) || !(v == 0.0 || v == 1.0)) {
        return false;
    }
    *b = v == 1.0;
    return true;
}

/* A polynomial degree, 0..CAL_POLY_MAX. */
static bool qemu_cal_deg(char **s, uint8_t *d)
{
    double v = 0.0;
    if (!qemu_cal_num(s, &v) || !(v >= 0.0 && v <= (double)CAL_POLY_MAX) || v != (double)(uint8_t)v) {
        return false;
    }
    *d = (uint8_t)v;
    return true;
}

/* has_thermal t_ref_c t_min_c t_max_c bias_deg[4] scale_deg[4]
 * bias_poly[4][3] scale_poly[4][3] resid[4] has_resid parity norm */
static bool qemu_cal_models(char **s, cal_quad_t *q)
{
    cal_thermal_t *t = &q->thermal;
    if (!qemu_cal_flag(s, &q->has_thermal) || !qemu_cal_num(s, &t->t_ref_c) ||
        !qemu_cal_num(s, &t->t_min_c) || !qemu_cal_num(s, &t->t_max_c)) {
        return false;
    }
    for (size_t i = 0u; i < 4u; i++) {
        if (!qemu_cal_deg(s, &t->bias_deg[i])) {
            return false;
        }
    }
    for (size_t i = 0u; i < 4u; i++) {
        if (!qemu_cal_deg(s, &t->scale_deg[i])) {
            return false;
        }
    }
    return qemu_cal_arr(s, &t->bias_poly[0][0], 4u * CAL_POLY_MAX) &&
           qemu_cal_arr(s, &t->scale_poly[0][0], 4u * CAL_POLY_MAX) && qemu_cal_arr(s, t->resid, 4u) &&
           qemu_cal_flag(s, &q->has_resid) && qemu_cal_num(s, &q->resid.parity) &&
           qemu_cal_num(s, &q->resid.norm);
}

static bool qemu_cal_quad(char **s, cal_quad_t *q)
{
    return qemu_cal_arr(s, &q->K[0][0], 9u) && qemu_cal_arr(s, q->Kp, 3u) &&
           qemu_cal_arr(s, q->K0, 3u) && qemu_cal_arr(s, q->scale, 4u) &&
           qemu_cal_arr(s, q->bias, 4u) && qemu_cal_arr(s, &q->pos_m[0][0], 12u) &&
           qemu_cal_arr(s, q->noise, 4u) && qemu_cal_flag(s, &q->has_pos) &&
           qemu_cal_flag(s, &q->has_noise) && qemu_cal_models(s, q);
}

int32_t hal_qemu_load_cal(const char *path, sins_cal_t *cal)
{
    static char text[8192];
    const int fd = open(path, O_RDONLY);
    if (fd < 0) {
        return qemu_cal_fail(path, "cannot open");
    }
    const ssize_t n = read(fd, text, sizeof text - 1u);
    (void)close(fd);
    if (n <= 0 || (size_t)n >= sizeof text - 1u) {
        return qemu_cal_fail(path, "empty or too long");
    }
    text[n] = '\0';
    static const char magic[] = "sins-caltxt/1";
    if (strncmp(text, magic, sizeof magic - 1u) != 0) {
        return qemu_cal_fail(path, "expected sins-caltxt/1");
    }
    char *s = text + sizeof magic - 1u;
    memset(cal, 0, sizeof *cal);
    if (!qemu_cal_num(&s, &cal->g_mps2) || !qemu_cal_flag(&s, &cal->has_accel) ||
        !qemu_cal_flag(&s, &cal->has_gyro) || !qemu_cal_quad(&s, &cal->accel) ||
        !qemu_cal_quad(&s, &cal->gyro)) {
        return qemu_cal_fail(path, "malformed or missing number");
    }
    while (*s == ' ' || *s == '\n' || *s == '\t' || *s == '\r') {
        s++;
    }
    if (strncmp(s, "gsens", 5u) == 0) { /* the optional g-sensitivity */
        s += 5;
        cal->has_gsens = true;
        if (!qemu_cal_arr(&s, &cal->gsens[0][0], 12u)) {
            return qemu_cal_fail(path, "malformed or missing number");
        }
        while (*s == ' ' || *s == '\n' || *s == '\t' || *s == '\r') {
            s++;
        }
    }
    if (*s != '\0') {
        return qemu_cal_fail(path, "trailing data");
    }
    return 0;
}

/* ---- sins_hal.h ---- */

int32_t hal_init(void)
{
    return SINS_OK;
}

const sins_board_info_t *hal_board_info(void)
{
    return &qh.src.info;
}

const sins_sensor_t *hal_sensor(sins_sensor_id_t id)
{
    return rec_source_sensor(&qh.src, id);
}

int32_t hal_wait_sample(void)
{
    return rec_source_next(&qh.src);
}

uint64_t hal_time_us(void)
{
    return qh.src.row.t_us;
}

int32_t hal_temp_read(sins_site_t s, int32_t *cdeg)
{
    return rec_source_temp(&qh.src, s, cdeg);
}

void hal_watchdog_kick(void)
{
}

/* Decimal digits of v (no stdio: newlib-nano's printf lacks 64 bits). */
static size_t qemu_dec(char *b, uint64_t v, size_t min_digits)
{
    char t[24];
    size_t n = 0u;
    do {
        t[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u || n < min_digits);
    for (size_t i = 0u; i < n; i++) {
        b[i] = t[n - 1u - i];
    }
    return n;
}

static size_t qemu_hex(char *b, uint32_t v, size_t digits)
{
    static const char hx[] = "0123456789ABCDEF";
    for (size_t i = 0u; i < digits; i++) {
        b[i] = hx[(v >> (4u * (digits - 1u - i))) & 0xFu];
    }
    return digits;
}

/* The sent frames in the candump format of sins-replay --can-out. */
int32_t hal_can_send(const sins_can_frame_t *f)
{
    if (qh.can_fd < 0) {
        return SINS_OK;
    }
    char b[64];
    const uint64_t t = qh.src.row.t_us;
    size_t n = 0u;
    b[n++] = '(';
    n += qemu_dec(b + n, t / 1000000u, 1u);
    b[n++] = '.';
    n += qemu_dec(b + n, t % 1000000u, 6u);
    memcpy(b + n, ") can0 ", 7u);
    n += 7u;
    const bool eff = (f->id & SINS_CAN_EFF) != 0u;
    n += qemu_hex(b + n, f->id & (eff ? SINS_CAN_EFF_MASK : 0x7FFu), eff ? 8u : 3u);
    b[n++] = '#';
    for (uint32_t i = 0u; i < f->dlc && i < 8u; i++) {
        n += qemu_hex(b + n, f->data[i], 2u);
    }
    b[n++] = '\n';
    fdout_put(&qh.can, b, n);
    return SINS_OK;
}

int32_t hal_can_recv(sins_can_frame_t *f)
{
    (void)f;
    return 0;
}

void hal_gpio_write(sins_gpio_t pin, bool level)
{
    (void)pin;
    (void)level;
}

uint32_t hal_nvm_size(void)
{
    return 0u;
}

int32_t hal_nvm_erase(uint32_t addr, uint32_t len)
{
    (void)addr;
    (void)len;
    return -SINS_ENOENT;
}

int32_t hal_nvm_write(uint32_t addr, const void *src, uint32_t len)
{
    (void)addr;
    (void)src;
    (void)len;
    return -SINS_ENOENT;
}

int32_t hal_nvm_read(uint32_t addr, void *dst, uint32_t len)
{
    (void)addr;
    (void)dst;
    (void)len;
    return -SINS_ENOENT;
}

void hal_output(const struct sins_output *o)
{
    csv_sink_row(&qh.rows, o); /* a write error is kept: hal_qemu_close */
}

void hal_output_interval(const struct sins_interval *iv)
{
    csv_sink_interval(&qh.incs, iv); /* a write error is kept: hal_qemu_close */
}
