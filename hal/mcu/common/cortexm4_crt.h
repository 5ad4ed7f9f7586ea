/*
 * cortexm4_crt.h - the C run-time start of every Cortex-M4F image of this
 * project (the board and the QEMU test image): enable the FPU before any
 * code that may touch FP registers (ARMv7-M B3.2.20 CPACR: CP10, CP11 full
 * access; then DSB, ISB), copy .data from its load address, zero .bss.
 * Word loops over the linker script's symbols (4-byte aligned sections).
 * Call first thing in the reset handler; O(.data + .bss).
 */
#ifndef SINS_CORTEXM4_CRT_H
#define SINS_CORTEXM4_CRT_H

#include <stdint.h>

extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[]; /* linker script */

static inline void cortexm4_crt_init(void)
{
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20; /* CPACR */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    const uintptr_t data_len = (uintptr_t)_edata - (uintptr_t)_sdata;
    const uintptr_t bss_len = (uintptr_t)_ebss - (uintptr_t)_sbss;
    volatile uint32_t *dst = _sdata;
    const volatile uint32_t *src = _sidata;
    for (uintptr_t i = 0u; i < data_len / 4u; i++) {
        dst[i] = src[i];
    }
    volatile uint32_t *bss = _sbss;
    for (uintptr_t i = 0u; i < bss_len / 4u; i++) {
        bss[i] = 0u;
    }
}

#endif /* SINS_CORTEXM4_CRT_H */
