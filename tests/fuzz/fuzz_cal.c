/*
 * fuzz_cal - libFuzzer target of the sins-cal/1 reader (host-sim/formats/cal_json.c)
 * and of the one admission (sins/admit.h): the input as a file,
 * cal_json_load, cal_json_check against a nominal board (4096 LSB/g,
 * 16.4 LSB/dps, all eight sensors, 1 kHz). Beyond the sanitizers it checks:
 * errors are "FILE:LINE: reason"; cal_json_check says what cal_admit says;
 * the build into a pipeline (pipe_build, the swap of app_load_cal) succeeds
 * exactly when the admission did, and an admitted calibration then runs
 * through the per-sample pipeline; an accepted calibration saved with
 * cal_json_save loads back to the same doubles.
 */
#include <math.h>
#include <stdint.h>

#include "cal_json.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static cal_board_t board;
static pipe_cfg_t pc;
static pipe_state_t ps;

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
    if (cal_board_init(&board, 1000u, 4096.0, 16.4, SINS_G_DEFAULT, 32767, 32767, 0xFu, 0xFu) < 0) {
        abort();
    }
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
    const int ck = cal_json_check(path, &cal, &board, err, sizeof err);
    if (ck < 0) {
        fuzz_check_err(err, path, nl);
    }
    cal_where_t where;
    const int32_t ra = cal_admit(&cal, &board, &where);
    const int32_t rb = pipe_build(&cal, &board, &pc, &ps);
    if ((ck == 0) != (ra == 0) || (ra == 0) != (rb == 0) || (ra < 0 && where.field == NULL)) {
        fprintf(stderr, "cal_json_check %d, cal_admit %d, pipe_build %d\n", ck, (int)ra, (int)rb);
        abort();
    }
    if (ra == 0) {
        /* the admitted configuration through the per-sample pipeline, with
         * counts taken from the input (full scale and beyond included) */
        pipe_in_t in = {0};
        sins_output_t o;
        for (size_t k = 0u; k < 64u; k++) {
            for (uint32_t j = 0u; j < QUAD_N; j++) {
                const size_t at = (k * 8u + j) % (size > 0u ? size : 1u);
                const int32_t v = size > 0u ? (int32_t)((uint32_t)data[at] << 24) >> 8 : 0;
                in.raw_a[j] = v;
                in.raw_g[j] = -v;
            }
            in.t_us += 1000u;
            pipe_step(&pc, &ps, &in, &o);
        }
    }
    if (ck == 0) {
        /* a real file: cal_json_save writes a temporary beside it and renames
         * it (run.sh runs the fuzzers in a temporary directory) */
        static const char out[] = "fuzz_cal_out.json";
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
    }
    (void)close(fd);
    return 0;
}
