/*
 * sins-cal2txt - host side of the QEMU test: converts a sins-cal/1 file into
 * the sins-caltxt/1 text that the semihosting HAL parses (format in
 * tests/qemu/image/hal_qemu.h). %.17g round-trips every double exactly.
 *   sins-cal2txt CAL.json OUT.txt      exit 0, or 2 with "FILE:LINE: reason"
 */
#include <stdio.h>

#include "cal_json.h"

static void put_arr(FILE *f, const double *v, size_t n)
{
    for (size_t i = 0u; i < n; i++) {
        fprintf(f, " %.17g", v[i]);
    }
    fputc('\n', f);
}

static void put_quad(FILE *f, const cal_quad_t *q)
{
    put_arr(f, &q->K[0][0], 9u);
    put_arr(f, q->Kp, 3u);
    put_arr(f, q->K0, 3u);
    put_arr(f, q->scale, 4u);
    put_arr(f, q->bias, 4u);
    put_arr(f, &q->pos_m[0][0], 12u);
    put_arr(f, q->noise, 4u);
    fprintf(f, " %d %d\n", q->has_pos ? 1 : 0, q->has_noise ? 1 : 0);
    const cal_thermal_t *t = &q->thermal;
    fprintf(f, " %d %.17g %.17g %.17g", q->has_thermal ? 1 : 0, t->t_ref_c, t->t_min_c, t->t_max_c);
    for (size_t i = 0u; i < 4u; i++) {
        fprintf(f, " %u", (unsigned)t->bias_deg[i]);
    }
    for (size_t i = 0u; i < 4u; i++) {
        fprintf(f, " %u", (unsigned)t->scale_deg[i]);
    }
    fputc('\n', f);
    put_arr(f, &t->bias_poly[0][0], 4u * CAL_POLY_MAX);
    put_arr(f, &t->scale_poly[0][0], 4u * CAL_POLY_MAX);
    put_arr(f, t->resid, 4u);
    fprintf(f, " %d %.17g %.17g\n", q->has_resid ? 1 : 0, q->resid.parity, q->resid.norm);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fputs("usage: sins-cal2txt CAL.json OUT.txt\n", stderr);
        return 2;
    }
    char err[1024];
    sins_cal_t cal;
    if (cal_json_load(argv[1], &cal, err, sizeof err) < 0) {
        fprintf(stderr, "sins-cal2txt: %s\n", err);
        return 2;
    }
    FILE *f = fopen(argv[2], "w");
    if (f == NULL) {
        fprintf(stderr, "sins-cal2txt: %s: cannot create\n", argv[2]);
        return 2;
    }
    fprintf(f, "sins-caltxt/1\n %.17g %d %d\n", cal.g_mps2, cal.has_accel ? 1 : 0,
            cal.has_gyro ? 1 : 0);
    put_quad(f, &cal.accel);
    put_quad(f, &cal.gyro);
    if (cal.has_gsens) { /* optional tail (issue 23): the gyro g-sensitivity */
        fputs(" gsens", f);
        put_arr(f, &cal.gsens[0][0], 12u);
    }
    if (fclose(f) != 0) {
        fprintf(stderr, "sins-cal2txt: %s: write error\n", argv[2]);
        return 2;
    }
    return 0;
}
