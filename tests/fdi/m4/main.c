/* Cortex-M4 instruction count harness for the per-sample pipeline, pipe_step
 * (quads, lever arm, FDI; tests/fdi/m4/count.sh). */
#include "sins/admit.h"
#include "sins/cal.h"
#include "sins/pipeline.h"
#include <math.h>
void mark_begin(void) __attribute__((noinline));
void mark_end(void) __attribute__((noinline));
void mark_begin(void) { __asm volatile("nop"); }
void mark_end(void) { __asm volatile("nop"); }
static pipe_cfg_t pc;
static pipe_state_t ps;
static sins_cal_t cal;
static cal_board_t board;
static uint32_t lcg = 1;
static int32_t rnd(void) { lcg = lcg * 1664525u + 1013904223u; return (int32_t)((lcg >> 24) & 7u) - 3; }
int main(void);
int main(void)
{
    (void)cal_board_init(&board, 1000u, 4096.0, 16.4, 9.80665, 32767, 32767, 15u, 15u);
    cal.g_mps2 = 9.80665; cal.has_accel = cal.has_gyro = true;
    cal_quad_nominal(&cal.accel, &board.accel); cal_quad_nominal(&cal.gyro, &board.gyro);
    cal.accel.has_pos = WITH_POS;
    for (int j = 0; j < 4; j++) for (int a = 0; a < 3; a++) cal.accel.pos_m[j][a] = (j == 3 || j == a) ? 0.02 : 0.0;
    (void)pipe_build(&cal, &board, &pc, &ps);
    pipe_in_t in = {0};
    sins_output_t out;
    for (int n = 0; n < 40; n++) {
        for (int j = 0; j < 4; j++) { in.raw_a[j] = (j == 2 ? 4096 : (j == 3 ? 2365 : 0)) + rnd(); in.raw_g[j] = rnd(); }
        if (n >= 20) mark_begin();
        pipe_step(&pc, &ps, &in, &out);
        if (n >= 20) mark_end();
        in.t_us += 1000u;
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
