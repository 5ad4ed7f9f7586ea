/*
 * startup_qemu.c - reset handler, vector table and semihosting calls of the
 * mps2-an386 test image (ARMv7-M ARM B1.5.3: vector table; ARM "Semihosting
 * for AArch32 and AArch64" for the BKPT 0xAB calls). Test harness only.
 */
#include "qemu_semi.h"

#include <stdint.h>

#include "cortexm4_crt.h" /* hal/mcu/common/ */

extern uint32_t _estack[]; /* linker script */
extern void initialise_monitor_handles(void);
int qemu_main(int argc, char **argv);
void qemu_reset(void);
void qemu_fault(void);


uint32_t qemu_semi(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void qemu_exit(int code)
{
    const uint32_t blk[2] = {0x20026u /* ADP_Stopped_ApplicationExit */, (uint32_t)code};
    for (;;) {
        (void)qemu_semi(QEMU_SYS_EXIT_EXTENDED, blk);
    }
}

void qemu_fault(void)
{
    static const char msg[] = "sins-qemu: fault\n";
    (void)qemu_semi(QEMU_SYS_WRITE0, msg);
    qemu_exit(3);
}

#define QEMU_MAX_ARGS 16
static char qemu_cmdline[1024];

void qemu_reset(void)
{
    cortexm4_crt_init(); /* FPU on, .data, .bss */
    initialise_monitor_handles();
    uint32_t blk[2] = {(uint32_t)(uintptr_t)qemu_cmdline, sizeof qemu_cmdline - 1u};
    char *argv[QEMU_MAX_ARGS + 1];
    int argc = 0; /* QEMU's command line is the kernel's path, then -append */
    if (qemu_semi(QEMU_SYS_GET_CMDLINE, blk) == 0u) {
        char *s = qemu_cmdline;
        while (*s != '\0' && argc < QEMU_MAX_ARGS) {
            while (*s == ' ') {
                *s++ = '\0';
            }
            if (*s == '\0') {
                break;
            }
            argv[argc++] = s;
            while (*s != '\0' && *s != ' ') {
                s++;
            }
        }
    }
    argv[argc] = 0;
    qemu_exit(qemu_main(argc, argv));
}

typedef void (*qemu_vector_t)(void);

__attribute__((section(".isr_vector"), used)) static const qemu_vector_t qemu_vectors[16] = {
    (qemu_vector_t)(uintptr_t)_estack, qemu_reset, qemu_fault, qemu_fault, qemu_fault,
    qemu_fault, qemu_fault, 0, 0, 0, 0, qemu_fault, qemu_fault, 0, qemu_fault, qemu_fault,
};
