/*
 * startup_stm32f4.c - reset handler and vector table of the SINS board
 * image (STM32F405/407), in C. Vector table layout: PM0214 2.3.4 and
 * RM0090 section 12.2 (table 61, 82 interrupts). The reset handler enables
 * the FPU (PM0214 4.6.1: CPACR CP10/CP11) before any code that may use FP
 * registers, copies .data and .ramfunc from flash, zeroes .bss, and calls
 * main. No libc start-up files, no heap.
 */
#include <stdint.h>

#include "../common/cortexm4_crt.h"
#include "stm32f4_irq.h"
#include "stm32f4_regs.h"

extern uint32_t _estack[]; /* linker script */
int main(void);

void stm32_reset_handler(void)
{
    cortexm4_crt_init(); /* FPU on (PM0214 4.6.1), .data, .bss */
    (void)main();
    for (;;) {
        /* main does not return; the watchdog resets the board if it did */
    }
}

/* Unexpected exceptions: raise FAULT and wait for the watchdog. */
void stm32_default_handler(void)
{
    stm32_fatal();
}

void stm32_nmi_handler(void)
{
    stm32_fatal();
}

void stm32_hardfault_handler(void)
{
    stm32_fatal();
}

void stm32_fault_handler(void)
{
    stm32_fatal();
}

typedef void (*stm32_vector_t)(void);

__attribute__((section(".isr_vector"), used)) static const stm32_vector_t stm32_vectors[16u + IRQ_COUNT] = {
    (stm32_vector_t)(uintptr_t)_estack,
    stm32_reset_handler,
    stm32_nmi_handler,
    stm32_hardfault_handler,
    stm32_fault_handler,
    stm32_fault_handler,
    stm32_fault_handler,
    0, /* reserved */
    0, /* reserved */
    0, /* reserved */
    0, /* reserved */
    stm32_default_handler,
    stm32_default_handler,
    0, /* reserved */
    stm32_default_handler,
    stm32_systick_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_exti4_handler, /* IRQ 10 */
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_can1_tx_handler, /* IRQ 19 */
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_dma2_s0_handler, /* IRQ 56 */
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
    stm32_default_handler,
};
