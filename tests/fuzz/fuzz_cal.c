/*
 * fuzz_cal - libFuzzer target of the sins-cal/1 reader (host-sim/cal_json.c):
 * the input as a file, cal_json_load, cal_json_check against a nominal
 * board (4096 LSB/g, 16.4 LSB/dps, all eight sensors), and
 * cal_quad_to_coef on each triad directly, as app_load_cal does. Beyond the
 * sanitizers it checks: errors are "FILE:LINE: reason"; cal_json_check and
 * cal_quad_to_coef agree; an accepted calibration saved with cal_json_save
 * loads back to the same doubles.
 */
#include <math.h>
#include <stdint.h>

#include "cal_json.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static sins_app_t app;

static int same(const double *a, const double *b, size_t n)
{
    for (size_t i = 0u; i < n; i++) {
        if (!(a[i] == b[i])) {
            return 0;
        }
    }
    return 1;
}

static int same_quad(const cal_quad_t *a, const cal_quad_t *b)
{
    return same(&a->K[0][0], &b->K[0][0], 9u) && same(a->Kp, b->Kp, 3u) &&
           same(a->K0, b->K0, 3u) && same(a->scale, b->scale, 4u) &&
           same(a->bias, b->bias, 4u) && a->has_pos == b->has_pos &&
           a->has_noise == b->has_noise && (!a->has_pos || same(&a->pos_m[0][0], &b->pos_m[0][0], 12u)) &&
           (!a->has_noise || same(a->noise, b->noise, 4u));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    char err[1024];
    const int fd = fuzz_memfd("cal", data, size, path, sizeof path);
    /* physical lines + 1 */
    unsigned long long nl = 1u + (size > 0u && data[size - 1u] != '\n');
    for (size_t i = 0u; i < size; i++) {
        nl += (data[i] == '\n');
    }
    app.nom_accel.scale_nom = 4096.0 / SINS_G_DEFAULT;
    app.nom_accel.fs_counts = 32767;
    app.nom_accel.present = 0xFu;
    app.nom_gyro.scale_nom = 16.4 * 180.0 / 3.14159265358979323846;
    app.nom_gyro.fs_counts = 32767;
    app.nom_gyro.present = 0xFu;
    /* the line finder runs on any text, not only on JSON that parsed */
    static const char *const keys[][2] = {{"format", NULL}, {"accel", "K"}, {"gyro", "scale"},
                                          {"accel", "pos_m"}, {"g_mps2", NULL}};
    for (size_t k = 0u; k < sizeof keys / sizeof keys[0]; k++) {
        if (cal_json_line_of(path, keys[k][0], keys[k][1]) > nl) {
            abort();
        }
    }
    static sins_cal_t cal;
    if (cal_json_load(path, &cal, err, sizeof err) < 0) {
        fuzz_check_err(err, path, nl);
        (void)close(fd);
        return 0;
    }
    const int ck = cal_json_check(path, &cal, &app, err, sizeof err);
    if (ck < 0) {
        fuzz_check_err(err, path, nl);
    }
    int coef_ok = 1;
    quad_coef_t coef;
    if (cal.has_accel && cal_quad_to_coef(&cal.accel, &app.nom_accel, SINS_ACCEL_FRAC, &coef) < 0) {
        coef_ok = 0;
    }
    if (cal.has_gyro && cal_quad_to_coef(&cal.gyro, &app.nom_gyro, SINS_GYRO_FRAC, &coef) < 0) {
        coef_ok = 0;
    }
    const int g_ok = cal.g_mps2 > 9.7 && cal.g_mps2 < 9.9;
    if ((ck == 0) != (coef_ok && g_ok)) {
        fprintf(stderr, "cal_json_check %d but coefficients %d, g %d\n", ck, coef_ok, g_ok);
        abort();
    }
    if (ck == 0) {
        char out[64];
        const int fd2 = fuzz_memfd("cal-out", (const unsigned char *)"", 0u, out, sizeof out);
        static sins_cal_t back;
        if (cal_json_save(out, &cal, NULL, err, sizeof err) < 0 ||
            cal_json_load(out, &back, err, sizeof err) < 0) {
            fprintf(stderr, "round trip: %s\n", err);
            abort();
        }
        if (back.g_mps2 != cal.g_mps2 || back.has_accel != cal.has_accel ||
            back.has_gyro != cal.has_gyro || (cal.has_accel && !same_quad(&cal.accel, &back.accel)) ||
            (cal.has_gyro && !same_quad(&cal.gyro, &back.gyro))) {
            abort();
        }
        (void)close(fd2);
    }
    (void)close(fd);
    return 0;
}
