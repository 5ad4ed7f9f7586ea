/*
 * main_qemu.c - the mps2-an386 test image: the unchanged application over
 * the semihosting HAL.
 *   sins-qemu IN.csv OUT.csv [CAL.txt]        replay, like sins-replay
 *   sins-qemu --count IN.csv [CAL.txt]        instructions per app_step
 *   sins-qemu --count-f32 IN.csv [CAL.txt]    the same for the float32 build
 * Exit 0, or 2 on bad input (reason on stderr, "FILE:LINE: reason").
 * --count needs QEMU's -icount shift=0: SysTick then counts one per
 * executed instruction (instructions, not cycles).
 */
#include <stdio.h>
#include <string.h>

#include "hal_qemu.h"
#include "sins/app.h"
#include "sins/fmt.h"
#include "sins_hal.h"
#include "step_f32.h"

int qemu_main(int argc, char **argv);

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u) /* ARMv7-M ARM B3.3 */
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_MASK 0x00FFFFFFu

static sins_app_t app;
static quad_f32_t fa;
static quad_f32_t fg;

static int fail(const char *msg)
{
    fprintf(stderr, "sins-qemu: %s\n", msg);
    return 2;
}

static inline uint32_t ticks(void)
{
    return SYST_CVR;
}

static int count(bool f32)
{
    SYST_RVR = SYST_MASK;
    SYST_CVR = 0u;
    SYST_CSR = 5u; /* enable, processor clock, no interrupt */
    /* Overhead of the two reads around an empty region. */
    uint32_t ovh = UINT32_MAX;
    for (int i = 0; i < 16; i++) {
        const uint32_t t0 = ticks();
        const uint32_t t1 = ticks();
        const uint32_t d = (t0 - t1) & SYST_MASK;
        ovh = d < ovh ? d : ovh;
    }
    sins_output_t out;
    sins_output_f32_t outf;
    uint32_t lo = UINT32_MAX;
    uint32_t hi = 0u;
    uint64_t sum = 0u;
    uint64_t n = 0u;
    int32_t rc;
    while ((rc = hal_wait_sample()) == SINS_OK) {
        const uint32_t t0 = ticks();
        if (f32) {
            app_step_f32(&app, &fa, &fg, &outf);
        } else {
            app_step(&app, &out);
        }
        const uint32_t t1 = ticks();
        const uint32_t d = ((t0 - t1) & SYST_MASK) - ovh;
        lo = d < lo ? d : lo;
        hi = d > hi ? d : hi;
        sum += d;
        n++;
    }
    if (rc != -SINS_EEND || n == 0u) {
        return fail(hal_qemu_error());
    }
    printf("%s instructions per sample: min %lu max %lu mean %lu (%lu samples)\n",
           f32 ? "float32" : "fixed", (unsigned long)lo, (unsigned long)hi,
           (unsigned long)(sum / n), (unsigned long)n);
    return 0;
}

int qemu_main(int argc, char **argv)
{
    int a = 1;
    int mode = 0;
    if (argc > 1 && strcmp(argv[1], "--count") == 0) {
        mode = 1;
        a = 2;
    } else if (argc > 1 && strcmp(argv[1], "--count-f32") == 0) {
        mode = 2;
        a = 2;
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
    if (hal_qemu_open(in, outp) < 0 || hal_init() < 0) {
        return fail(hal_qemu_error());
    }
    int32_t rc = app_init(&app);
    if (rc < 0) {
        return fail(sins_strerror(rc));
    }
    if (calp != NULL) {
        rc = app_load_cal(&app, &cal);
        if (rc < 0) {
            return fail(sins_strerror(rc));
        }
    }
    int status = 0;
    if (mode != 0) {
        quad_f32_from_coef(&app.accel, SINS_ACCEL_FRAC, &fa);
        quad_f32_from_coef(&app.gyro, SINS_GYRO_FRAC, &fg);
        f32_sensors_bind();
        status = count(mode == 2);
    } else {
        hal_qemu_puts(SINS_FMT_HEADER);
        rc = app_run(&app);
        if (rc < 0) {
            status = fail(hal_qemu_error());
        }
    }
    if (hal_qemu_close() < 0 && status == 0) {
        status = fail("write error");
    }
    return status;
}
