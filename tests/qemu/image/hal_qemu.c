/*
 * hal_qemu.c - sins_hal.h for the mps2-an386 test image (see hal_qemu.h).
 */
#include "hal_qemu.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rec.h"
#include "sins/fmt.h"
#include "sins_hal.h"

#define QEMU_OUTBUF 16384u

static struct {
    rec_reader_t rd;
    rec_row_t row;
    sins_board_info_t info;
    int out_fd;
    bool write_err;
    size_t olen;
    char err[REC_ERR_MAX + 64u];
    char obuf[QEMU_OUTBUF];
} qh;

static int32_t qemu_read(void *ctx, int32_t *counts)
{
    *counts = qh.row.v[(uintptr_t)ctx];
    return 0;
}

/* ctx: the first sensor's index (SINS_SENSOR_AX or SINS_SENSOR_GX) */
static uint32_t qemu_read_quad(void *ctx, int32_t counts[4])
{
    const int32_t *v = &qh.row.v[(uintptr_t)ctx];
    counts[0] = v[0];
    counts[1] = v[1];
    counts[2] = v[2];
    counts[3] = v[3];
    return 0u;
}

static const sins_sensor_ops_t qemu_ops = {qemu_read, qemu_read_quad};
static const sins_sensor_t qemu_sensors[SINS_SENSOR_COUNT] = {
    {&qemu_ops, (void *)(uintptr_t)0}, {&qemu_ops, (void *)(uintptr_t)1},
    {&qemu_ops, (void *)(uintptr_t)2}, {&qemu_ops, (void *)(uintptr_t)3},
    {&qemu_ops, (void *)(uintptr_t)4}, {&qemu_ops, (void *)(uintptr_t)5},
    {&qemu_ops, (void *)(uintptr_t)6}, {&qemu_ops, (void *)(uintptr_t)7},
};

int32_t hal_qemu_open(const char *rec_path, const char *out_path)
{
    qh.out_fd = -1;
    qh.olen = 0u;
    qh.write_err = false;
    if (rec_open(&qh.rd, rec_path) < 0) {
        (void)snprintf(qh.err, sizeof qh.err, "%s", qh.rd.err);
        return -1;
    }
    if (out_path != NULL) {
        qh.out_fd = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (qh.out_fd < 0) {
            (void)snprintf(qh.err, sizeof qh.err, "%s: cannot create", out_path);
            rec_close(&qh.rd);
            return -1;
        }
    }
    const rec_header_t *h = &qh.rd.hdr;
    qh.info.rate_hz = h->rate_hz;
    qh.info.accel_lsb_per_g = h->accel_lsb_per_g;
    qh.info.gyro_lsb_per_dps = h->gyro_lsb_per_dps;
    qh.info.g_mps2 = h->g_mps2;
    qh.info.accel_fs_counts = h->accel_fs_counts;
    qh.info.gyro_fs_counts = h->gyro_fs_counts;
    return 0;
}

const char *hal_qemu_error(void)
{
    if (qh.rd.err[0] != '\0') {
        return qh.rd.err;
    }
    return qh.err;
}

static void qemu_flush(void)
{
    size_t done = 0u;
    while (qh.out_fd >= 0 && done < qh.olen) {
        const ssize_t n = write(qh.out_fd, qh.obuf + done, qh.olen - done);
        if (n <= 0) {
            qh.write_err = true;
            break;
        }
        done += (size_t)n;
    }
    qh.olen = 0u;
}

void hal_qemu_puts(const char *s)
{
    const size_t n = strlen(s);
    if (qh.olen + n > sizeof qh.obuf) {
        qemu_flush();
    }
    memcpy(qh.obuf + qh.olen, s, n);
    qh.olen += n;
}

int32_t hal_qemu_close(void)
{
    qemu_flush();
    rec_close(&qh.rd);
    if (qh.out_fd >= 0 && close(qh.out_fd) != 0) {
        qh.write_err = true;
    }
    qh.out_fd = -1;
    return qh.write_err ? -1 : 0;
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

static bool qemu_cal_quad(char **s, cal_quad_t *q)
{
    return qemu_cal_arr(s, &q->K[0][0], 9u) && qemu_cal_arr(s, q->Kp, 3u) &&
           qemu_cal_arr(s, q->K0, 3u) && qemu_cal_arr(s, q->scale, 4u) &&
           qemu_cal_arr(s, q->bias, 4u) && qemu_cal_arr(s, &q->pos_m[0][0], 12u) &&
           qemu_cal_arr(s, q->noise, 4u) && qemu_cal_flag(s, &q->has_pos) &&
           qemu_cal_flag(s, &q->has_noise);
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
    return &qh.info;
}

const sins_sensor_t *hal_sensor(sins_sensor_id_t id)
{
    if ((uint32_t)id >= SINS_SENSOR_COUNT || !qh.rd.hdr.present[id]) {
        return NULL;
    }
    return &qemu_sensors[id];
}

int32_t hal_wait_sample(void)
{
    const int rc = rec_next(&qh.rd, &qh.row);
    if (rc == 1) {
        return SINS_OK;
    }
    return rc == 0 ? -SINS_EEND : -SINS_EIO;
}

uint64_t hal_time_us(void)
{
    return qh.row.t_us;
}

void hal_watchdog_kick(void)
{
}

int32_t hal_can_send(const sins_can_frame_t *f)
{
    (void)f;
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
    if (qh.out_fd < 0) {
        return;
    }
    if (qh.olen + SINS_FMT_ROW_MAX > sizeof qh.obuf) {
        qemu_flush();
    }
    qh.olen += sins_fmt_row(qh.obuf + qh.olen, o);
}
