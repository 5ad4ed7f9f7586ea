/*
 * main_qemu.c - the mps2-an386 test image: the unchanged application over
 * the semihosting HAL.
 *   sins-qemu [--inc INC.csv] [--can CAN.log] [--dronecan] IN.csv OUT.csv [CAL.txt]
 *                                             replay, like sins-replay (with
 *                                             --increments, --can-out, --can-proto)
 *   sins-qemu --count IN.csv [CAL.txt]        instructions per app_step
 *   sins-qemu --count-f32 IN.csv [CAL.txt]    the same for the float32 build
 * Exit 0, or 2 on bad input (reason on stderr, "FILE:LINE: reason").
 * --count runs the step only; the instructions are counted from QEMU's
 * -d exec log (scripts/mcu_icount.py): QEMU gives instructions, not cycles.
 */
#include <stdio.h>
#include <string.h>

#include "hal_qemu.h"
#include "sins/app.h"
#include "sins/fmt.h"
#include "sins_hal.h"
#include "step_f32.h"

int qemu_main(int argc, char **argv);

static sins_app_t app;
static quad_f32_t fa;
static quad_f32_t fg;

/* "FILE:LINE: reason" or "FILE: reason" on stderr, exit 2 */
static int fail(const char *msg)
{
    fprintf(stderr, "%s\n", msg);
    return 2;
}

/* app_step (or app_step_f32) once per row, nothing written: the
 * instructions are counted outside, from QEMU's execution log
 * (scripts/mcu_icount.py). */
static int count(bool f32)
{
    sins_output_t out;
    sins_output_f32_t outf;
    uint64_t n = 0u;
    int32_t rc;
    while ((rc = hal_wait_sample()) == SINS_OK) {
        if (f32) {
            app_step_f32(&app, &fa, &fg, &outf);
        } else {
            app_step(&app, &out);
        }
        n++;
    }
    if (rc != -SINS_EEND || n == 0u) {
        return fail(hal_qemu_error());
    }
    printf("%s: %lu samples\n", f32 ? "float32" : "fixed", (unsigned long)n);
    return 0;
}

int qemu_main(int argc, char **argv)
{
    int a = 1;
    int mode = 0;
    const char *inc_path = NULL;
    const char *can_path = NULL;
    app_config_t acfg;
    app_config_default(&acfg);
    while (argc - a >= 2 && (strcmp(argv[a], "--inc") == 0 || strcmp(argv[a], "--can") == 0 ||
                             strcmp(argv[a], "--dronecan") == 0)) {
        if (strcmp(argv[a], "--dronecan") == 0) {
            acfg.can_proto = APP_PROTO_DRONECAN;
            a++;
            continue;
        }
        if (strcmp(argv[a], "--inc") == 0) {
            inc_path = argv[a + 1];
        } else {
            can_path = argv[a + 1];
        }
        a += 2;
    }
    if (argc > a && strcmp(argv[a], "--count") == 0) {
        mode = 1;
        a++;
    } else if (argc > a && strcmp(argv[a], "--count-f32") == 0) {
        mode = 2;
        a++;
    }
    const int need = mode == 0 ? 2 : 1;
    if (argc - a < need || argc - a > need + 1) {
        return fail("usage: sins-qemu IN.csv OUT.csv [CAL.txt] | --count[-f32] IN.csv [CAL.txt]");
    }
    const char *in = argv[a];
    const char *outp = mode == 0 ? argv[a + 1] : NULL;
    const char *calp = argc - a > need ? argv[a + need] : NULL;
    sins_cal_t cal;
    if (calp != NULL && hal_qemu_load_cal(calp, &cal) < 0) {
        return fail(hal_qemu_error());
    }
    if (hal_qemu_open(in, outp) < 0 || hal_qemu_open_extra(inc_path, can_path) < 0 || hal_init() < 0) {
        return fail(hal_qemu_error());
    }
    char msg[256];
    int32_t rc = app_init(&app, &acfg);
    if (rc < 0) {
        (void)snprintf(msg, sizeof msg, "%s: %s", in, sins_strerror(rc));
        return fail(msg);
    }
    if (calp != NULL) {
        rc = app_load_cal(&app, &cal, NULL);
        if (rc < 0) {
            (void)snprintf(msg, sizeof msg, "%s: %s", calp, sins_strerror(rc));
            return fail(msg);
        }
    }
    int status = 0;
    if (mode != 0) {
        quad_f32_from_coef(&app_pipe(&app)->accel, SINS_ACCEL_FRAC, &fa);
        quad_f32_from_coef(&app_pipe(&app)->gyro, SINS_GYRO_FRAC, &fg);
        status = count(mode == 2);
    } else {
        hal_qemu_puts(SINS_FMT_HEADER);
        rc = app_run(&app);
        if (rc < 0) {
            status = fail(hal_qemu_error());
        }
    }
    const int32_t werr = hal_qemu_close();
    if (werr < 0 && status == 0) {
        (void)snprintf(msg, sizeof msg, "%s: write error: %s", outp != NULL ? outp : "-",
                       strerror((int)-werr));
        status = fail(msg);
    }
    return status;
}
