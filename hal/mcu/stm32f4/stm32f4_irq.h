/*
 * stm32f4_irq.h - the exception and interrupt handlers of the board image
 * (vector table in startup_stm32f4.c).
 */
#ifndef SINS_STM32F4_IRQ_H
#define SINS_STM32F4_IRQ_H

void stm32_reset_handler(void);
void stm32_default_handler(void);
void stm32_nmi_handler(void);
void stm32_hardfault_handler(void);
void stm32_fault_handler(void);
void stm32_systick_handler(void);
void stm32_exti4_handler(void);
void stm32_dma2_s0_handler(void);
void stm32_can1_tx_handler(void);

/* Raise FAULT, stop kicking the watchdog and wait for its reset. */
void stm32_fatal(void) __attribute__((noreturn));

#endif
