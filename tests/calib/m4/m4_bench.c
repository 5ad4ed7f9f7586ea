/*
 * m4_bench.c - cal_six_compute on a Cortex-M4F image under qemu
 * (mps2-an386, -icount shift=0: one instruction per virtual ns). Counts the
 * instructions through SysTick (25 MHz: one tick per 40 instructions) and
 * the soft-double calls through --wrap; prints them by semihosting.
 * Not part of the firmware; a measurement for docs/calibration.md.
 */
#include <stdint.h>
#include <string.h>

#include "m4_case.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _stack_top;
int main(void);
void m4_reset(void);

__attribute__((section(".vectors"), used)) static const uintptr_t m4_vectors[2] = {
    (uintptr_t)&_stack_top, (uintptr_t)&m4_reset};

static int m4_semi(int op, const void *arg)
{
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void m4_reset(void)
{
    uint32_t *s = &_sidata;
    for (uint32_t *d = &_sdata; d < &_edata;) *d++ = *s++;
    for (uint32_t *d = &_sbss; d < &_ebss;) *d++ = 0u;
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20; /* CPACR: FPU on */
    __asm__ volatile("dsb\n isb");
    (void)main();
    (void)m4_semi(0x18, (const void *)0x20026u); /* SYS_EXIT, ApplicationExit (AArch32: by value) */
    for (;;) {
    }
}

/* Soft-double call counters (build with -DM4_COUNT and the --wrap options;
 * without, the wrappers are absent and the instruction count is clean). The
 * __aeabi_ helpers use the base AAPCS (core registers) even in a hard-float
 * build. */
#ifdef M4_COUNT
#define M4_WRAP(name, pcs)                                                                     \
    double pcs __real_##name(double a, double b);                                              \
    double pcs __wrap_##name(double a, double b);                                              \
    static uint32_t m4_n_##name;                                                               \
    double pcs __wrap_##name(double a, double b)                                               \
    {                                                                                          \
        m4_n_##name++;                                                                         \
        return __real_##name(a, b);                                                            \
    }
#define M4_AAPCS __attribute__((pcs("aapcs")))
M4_WRAP(__aeabi_dadd, M4_AAPCS)
M4_WRAP(__aeabi_dsub, M4_AAPCS)
M4_WRAP(__aeabi_dmul, M4_AAPCS)
M4_WRAP(__aeabi_ddiv, M4_AAPCS)
double __real_sqrt(double a);
double __wrap_sqrt(double a);
static uint32_t m4_n_sqrt;
double __wrap_sqrt(double a)
{
    m4_n_sqrt++;
    return __real_sqrt(a);
}
#endif

static void m4_puts(const char *s) { (void)m4_semi(0x04, s); }

static void m4_putu(const char *label, uint32_t v)
{
    char b[48];
    size_t n = strlen(label);
    memcpy(b, label, n);
    char t[12];
    int k = 0;
    do {
        t[k++] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v != 0u);
    while (k > 0) b[n++] = t[--k];
    b[n++] = '\n';
    b[n] = '\0';
    m4_puts(b);
}

static cal_pose_t m4_poses[6];
static sins_cal_t m4_out;
static cal_six_report_t m4_rep;

int main(void)
{
    m4_case_poses(m4_poses);
    const cal_nominal_t na = {M4_CASE_SA, 32767, 0xF};
    const cal_nominal_t ng = {16.4 * 57.29577951308232, 32767, 0xF};
    volatile uint32_t *st = (volatile uint32_t *)0xE000E010u;
    st[1] = 0x00FFFFFFu; /* reload */
    st[2] = 0u;          /* current */
    st[0] = 5u;          /* enable, processor clock */
    const uint32_t t0 = st[2];
    const int32_t rc = cal_six_compute(m4_poses, 9.80665, 0.05, &na, &ng, 0, &m4_out, &m4_rep);
    const uint32_t t1 = st[2];
    /* Scale check: a loop of exactly 2 x 100000 instructions. */
    st[2] = 0u;
    const uint32_t c0 = st[2];
    __asm__ volatile("movs r0, #0\n movt r0, #0\n ldr r0, =100000\n 1: subs r0, #1\n bne 1b"
                     ::: "r0", "cc");
    const uint32_t c1 = st[2];
    m4_putu("rc+100=", (uint32_t)(rc + 100));
    m4_putu("hash=", rc == 0 ? m4_case_hash(&m4_out, &m4_rep) : 0u);
    m4_putu("loop_200000_insn_systicks=", (c0 - c1) & 0x00FFFFFFu);
    m4_putu("systicks=", (t0 - t1) & 0x00FFFFFFu);
#ifdef M4_COUNT
    m4_putu("dadd=", m4_n___aeabi_dadd);
    m4_putu("dsub=", m4_n___aeabi_dsub);
    m4_putu("dmul=", m4_n___aeabi_dmul);
    m4_putu("ddiv=", m4_n___aeabi_ddiv);
    m4_putu("sqrt=", m4_n_sqrt);
#endif
    return 0;
}
