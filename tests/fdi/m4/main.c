/* Cortex-M4 instruction count harness for quad_run + fdi_step (tests/fdi/m4/count.sh). */
#include "sins/fdi.h"
#include "sins/fdi_cal.h"
#include "sins/quad.h"
#include "sins/cal.h"
#include <math.h>
void mark_begin(void) __attribute__((noinline));
void mark_end(void) __attribute__((noinline));
void mark_begin(void) { __asm volatile("nop"); }
void mark_end(void) { __asm volatile("nop"); }
static fdi_t f;
static sins_cal_t cal;
static quad_coef_t ca, cg;
static uint32_t lcg = 1;
static int32_t rnd(void) { lcg = lcg * 1664525u + 1013904223u; return (int32_t)((lcg >> 24) & 7u) - 3; }
int main(void);
int main(void)
{
    cal_nominal_t na = {417.68, 32767, 15u}, ng = {939.65, 32767, 15u};
    cal.g_mps2 = 9.80665; cal.has_accel = cal.has_gyro = true;
    cal_quad_nominal(&cal.accel, &na); cal_quad_nominal(&cal.gyro, &ng);
    cal.accel.has_pos = WITH_POS;
    for (int j = 0; j < 4; j++) for (int a = 0; a < 3; a++) cal.accel.pos_m[j][a] = (j == 3 || j == a) ? 0.02 : 0.0;
    cal_quad_to_coef(&cal.accel, &na, 20u, &ca); cal_quad_to_coef(&cal.gyro, &ng, 21u, &cg);
    fdi_load(&f, &cal, &na, &ng, 1000u);
    quad_out_t qa, qg;
    int32_t ra[4], rg[4];
    uint64_t t = 0;
    for (int n = 0; n < 40; n++) {
        for (int j = 0; j < 4; j++) { ra[j] = (j == 2 ? 4096 : (j == 3 ? 2365 : 0)) + rnd(); rg[j] = rnd(); }
        if (n >= 20) mark_begin();
        quad_run(fdi_coef(&f, 0u, &ca), ra, &qa);
        quad_run(fdi_coef(&f, 1u, &cg), rg, &qg);
        (void)fdi_step(&f, t, ra, rg, 0u, &qa, &qg);
        if (n >= 20) mark_end();
        t += 1000u;
    }
    for (;;) { __asm volatile("bkpt 0xab" :: ); }
}
extern unsigned _estack;
void reset(void);
void reset(void)
{
    extern unsigned _sidata, _sdata, _edata, _sbss, _ebss;
    unsigned *s = &_sidata, *d = &_sdata;
    while (d < &_edata) *d++ = *s++;
    for (d = &_sbss; d < &_ebss;) *d++ = 0;
    *(volatile unsigned *)0xE000ED88 |= 0xFu << 20;
    __asm volatile("dsb; isb");
    main();
    for (;;) {}
}
__attribute__((section(".vectors"))) const void *vectors[] = {&_estack, (void *)reset};
