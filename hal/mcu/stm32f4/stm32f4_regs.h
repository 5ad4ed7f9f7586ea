/*
 * stm32f4_regs.h - register definitions of the STM32F405/407 peripherals
 * that the board HAL uses, written from RM0090 (Rev 19) and, for the core
 * peripherals, the ARMv7-M Architecture Reference Manual / PM0214.
 * Only the registers and bits used are named.
 */
#ifndef SINS_STM32F4_REGS_H
#define SINS_STM32F4_REGS_H

#include <stdint.h>

#define STM32_REG(addr) (*(volatile uint32_t *)(addr))

/* ---- core (PM0214 4.3-4.4, ARMv7-M C1.8 DWT) ---- */
#define SCB_CPACR STM32_REG(0xE000ED88u)   /* PM0214 4.6.1 */
#define SCB_VTOR STM32_REG(0xE000ED08u)
#define SCB_SHPR3 STM32_REG(0xE000ED20u)
#define SYST_CSR STM32_REG(0xE000E010u)    /* PM0214 4.5 SysTick */
#define SYST_RVR STM32_REG(0xE000E014u)
#define SYST_CVR STM32_REG(0xE000E018u)
#define NVIC_ISER(n) STM32_REG(0xE000E100u + 4u * (n)) /* PM0214 4.3 */
#define NVIC_ICER(n) STM32_REG(0xE000E180u + 4u * (n))
#define NVIC_ICPR(n) STM32_REG(0xE000E280u + 4u * (n)) /* clear-pending: the NVIC latches a pending IRQ */
#define NVIC_IPR_BYTE(irq) (*(volatile uint8_t *)(0xE000E400u + (irq)))
#define DEMCR STM32_REG(0xE000EDFCu)       /* ARMv7-M C1.6.5, TRCENA bit 24 */
#define DWT_CTRL STM32_REG(0xE0001000u)    /* ARMv7-M C1.8.7, CYCCNTENA bit 0 */
#define DWT_CYCCNT STM32_REG(0xE0001004u)
#define DWT_LAR STM32_REG(0xE0001FB0u)
/* DBGMCU (RM0090 38.16.4): stop the IWDG while the core is halted by a debugger */
#define DBGMCU_CR STM32_REG(0xE0042004u)
#define DBGMCU_CR_DBG_SLEEP (1u << 0) /* the core clock (and DWT CYCCNT) keep running in WFI sleep */
#define DBGMCU_APB1_FZ STM32_REG(0xE0042008u)
#define DBGMCU_APB1_FZ_IWDG (1u << 12)

/* ---- RCC (RM0090 section 6.3) ---- */
#define RCC_BASE 0x40023800u
#define RCC_CR STM32_REG(RCC_BASE + 0x00u)
#define RCC_CR_HSEON (1u << 16)
#define RCC_CR_HSERDY (1u << 17)
#define RCC_CR_PLLON (1u << 24)
#define RCC_CR_PLLRDY (1u << 25)
#define RCC_PLLCFGR STM32_REG(RCC_BASE + 0x04u)
#define RCC_PLLCFGR_SRC_HSE (1u << 22)
#define RCC_CFGR STM32_REG(RCC_BASE + 0x08u)
#define RCC_CFGR_SW_PLL 2u
#define RCC_CFGR_SWS_MASK (3u << 2)
#define RCC_CFGR_SWS_PLL (2u << 2)
#define RCC_CFGR_PPRE1_DIV4 (5u << 10)
#define RCC_CFGR_PPRE2_DIV2 (4u << 13)
#define RCC_AHB1ENR STM32_REG(RCC_BASE + 0x30u)
#define RCC_AHB1ENR_GPIOA (1u << 0)
#define RCC_AHB1ENR_GPIOB (1u << 1)
#define RCC_AHB1ENR_GPIOC (1u << 2)
#define RCC_AHB1ENR_DMA2 (1u << 22)
#define RCC_APB2ENR_TIM1 (1u << 0)
#define RCC_APB1ENR STM32_REG(RCC_BASE + 0x40u)
#define RCC_APB1ENR_CAN1 (1u << 25)
#define RCC_APB1ENR_PWR (1u << 28)
#define RCC_APB2ENR STM32_REG(RCC_BASE + 0x44u)
#define RCC_APB2ENR_SPI1 (1u << 12)
#define RCC_APB2ENR_SYSCFG (1u << 14)
#define RCC_CSR STM32_REG(RCC_BASE + 0x74u)
#define RCC_CSR_RMVF (1u << 24)
#define RCC_CSR_FLAGS_SHIFT 25u /* BORRSTF 25, PINRSTF 26, PORRSTF 27, SFTRSTF 28, IWDGRSTF 29, WWDGRSTF 30, LPWRRSTF 31 */

/* ---- PWR (RM0090 section 5.4.1): voltage scale 1 for 168 MHz ---- */
#define PWR_CR STM32_REG(0x40007000u)
#define PWR_CR_VOS (1u << 14)

/* ---- FLASH interface (RM0090 section 3.9) ---- */
#define FLASH_BASE_R 0x40023C00u
#define FLASH_ACR STM32_REG(FLASH_BASE_R + 0x00u)
#define FLASH_ACR_LATENCY_5WS 5u
#define FLASH_ACR_PRFTEN (1u << 8)
#define FLASH_ACR_ICEN (1u << 9)
#define FLASH_ACR_DCEN (1u << 10)
#define FLASH_ACR_DCRST (1u << 12)
#define FLASH_KEYR STM32_REG(FLASH_BASE_R + 0x04u)
#define FLASH_KEY1 0x45670123u
#define FLASH_KEY2 0xCDEF89ABu
#define FLASH_SR STM32_REG(FLASH_BASE_R + 0x0Cu)
#define FLASH_SR_EOP (1u << 0)
#define FLASH_SR_OPERR (1u << 1)
#define FLASH_SR_WRPERR (1u << 4)
#define FLASH_SR_PGAERR (1u << 5)
#define FLASH_SR_PGPERR (1u << 6)
#define FLASH_SR_PGSERR (1u << 7)
#define FLASH_SR_ERRORS 0xF2u /* OPERR, WRPERR, PGAERR, PGPERR, PGSERR */
#define FLASH_SR_BSY (1u << 16)
#define FLASH_CR STM32_REG(FLASH_BASE_R + 0x10u)
#define FLASH_CR_PG (1u << 0)
#define FLASH_CR_SER (1u << 1)
#define FLASH_CR_SNB_SHIFT 3u
#define FLASH_CR_PSIZE_X8 (0u << 8)
#define FLASH_CR_PSIZE_X32 (2u << 8)
#define FLASH_CR_STRT (1u << 16)
#define FLASH_CR_LOCK (1u << 31)

/* ---- GPIO (RM0090 section 8.4) ---- */
#define GPIOA_BASE 0x40020000u
#define GPIOB_BASE 0x40020400u
#define GPIOC_BASE 0x40020800u
#define GPIO_MODER(b) STM32_REG((b) + 0x00u)
#define GPIO_OSPEEDR(b) STM32_REG((b) + 0x08u)
#define GPIO_PUPDR(b) STM32_REG((b) + 0x0Cu)
#define GPIO_IDR(b) STM32_REG((b) + 0x10u)
#define GPIO_BSRR(b) STM32_REG((b) + 0x18u)
#define GPIO_AFRL(b) STM32_REG((b) + 0x20u)
#define GPIO_AFRH(b) STM32_REG((b) + 0x24u)
#define GPIO_MODE_IN 0u
#define GPIO_MODE_OUT 1u
#define GPIO_MODE_AF 2u

/* ---- TIM1 (RM0090 section 14.4): the 32 kHz CLKIN of both sensors on PA8 ---- */
#define TIM1_BASE 0x40010000u
#define TIM1_CR1 STM32_REG(TIM1_BASE + 0x00u)
#define TIM_CR1_CEN (1u << 0)
#define TIM1_EGR STM32_REG(TIM1_BASE + 0x14u)
#define TIM_EGR_UG (1u << 0)
#define TIM1_CCMR1 STM32_REG(TIM1_BASE + 0x18u)
#define TIM_CCMR1_OC1M_PWM1 (6u << 4)
#define TIM_CCMR1_OC1PE (1u << 3)
#define TIM1_CCER STM32_REG(TIM1_BASE + 0x20u)
#define TIM_CCER_CC1E (1u << 0)
#define TIM1_CNT STM32_REG(TIM1_BASE + 0x24u)
#define TIM1_PSC STM32_REG(TIM1_BASE + 0x28u)
#define TIM1_ARR STM32_REG(TIM1_BASE + 0x2Cu)
#define TIM1_CCR1 STM32_REG(TIM1_BASE + 0x34u)
#define TIM1_BDTR STM32_REG(TIM1_BASE + 0x44u)
#define TIM_BDTR_MOE (1u << 15)

/* ---- SYSCFG (RM0090 section 9.2) and EXTI (section 12.3) ---- */
#define SYSCFG_EXTICR2 STM32_REG(0x40013800u + 0x0Cu) /* EXTI4..7 */
#define EXTI_BASE 0x40013C00u
#define EXTI_IMR STM32_REG(EXTI_BASE + 0x00u)
#define EXTI_RTSR STM32_REG(EXTI_BASE + 0x08u)
#define EXTI_PR STM32_REG(EXTI_BASE + 0x14u)

/* ---- DMA2 (RM0090 section 10.5); stream n registers at 0x10 + 0x18 n ---- */
#define DMA2_BASE 0x40026400u
#define DMA2_LISR STM32_REG(DMA2_BASE + 0x00u)
#define DMA2_LIFCR STM32_REG(DMA2_BASE + 0x08u)
#define DMA_SCR(s) STM32_REG(DMA2_BASE + 0x10u + 0x18u * (s))
#define DMA_SNDTR(s) STM32_REG(DMA2_BASE + 0x14u + 0x18u * (s))
#define DMA_SPAR(s) STM32_REG(DMA2_BASE + 0x18u + 0x18u * (s))
#define DMA_SM0AR(s) STM32_REG(DMA2_BASE + 0x1Cu + 0x18u * (s))
#define DMA_SCR_EN (1u << 0)
#define DMA_SCR_TEIE (1u << 2)
#define DMA_SCR_TCIE (1u << 4)
#define DMA_SCR_DIR_M2P (1u << 6)
#define DMA_SCR_MINC (1u << 10)
#define DMA_SCR_CHSEL(c) ((uint32_t)(c) << 25)
/* LISR/LIFCR flag groups: stream 0 at bit 0, stream 3 at bit 22 */
#define DMA_S0_ALL 0x0000003Du
#define DMA_S0_TCIF (1u << 5)
#define DMA_S0_TEIF (1u << 3)
#define DMA_S3_ALL (0x3Du << 22)
#define DMA_S3_TEIF (1u << 25)

/* ---- SPI1 (RM0090 section 28.5) ---- */
#define SPI1_BASE 0x40013000u
#define SPI1_CR1 STM32_REG(SPI1_BASE + 0x00u)
#define SPI_CR1_CPHA (1u << 0)
#define SPI_CR1_CPOL (1u << 1)
#define SPI_CR1_MSTR (1u << 2)
#define SPI_CR1_BR_DIV4 (1u << 3) /* 84 MHz / 4 = 21 MHz (ICM-42688-P: 24 MHz max) */
#define SPI_CR1_SPE (1u << 6)
#define SPI_CR1_SSI (1u << 8)
#define SPI_CR1_SSM (1u << 9)
#define SPI1_CR2 STM32_REG(SPI1_BASE + 0x04u)
#define SPI_CR2_RXDMAEN (1u << 0)
#define SPI_CR2_TXDMAEN (1u << 1)
#define SPI1_SR STM32_REG(SPI1_BASE + 0x08u)
#define SPI_SR_RXNE (1u << 0)
#define SPI_SR_TXE (1u << 1)
#define SPI_SR_BSY (1u << 7)
#define SPI1_DR STM32_REG(SPI1_BASE + 0x0Cu)
#define SPI1_DR_ADDR (SPI1_BASE + 0x0Cu)

/* ---- bxCAN1 (RM0090 section 32.9) ---- */
#define CAN1_BASE 0x40006400u
#define CAN_MCR STM32_REG(CAN1_BASE + 0x000u)
#define CAN_MCR_INRQ (1u << 0)
#define CAN_MCR_SLEEP (1u << 1)
#define CAN_MCR_TXFP (1u << 2)
#define CAN_MCR_ABOM (1u << 6)
#define CAN_MSR STM32_REG(CAN1_BASE + 0x004u)
#define CAN_MSR_INAK (1u << 0)
#define CAN_MSR_SLAK (1u << 1)
#define CAN_TSR STM32_REG(CAN1_BASE + 0x008u)
#define CAN_TSR_RQCP0 (1u << 0) /* mailbox m: bit 8 m */
#define CAN_TSR_TXOK0 (1u << 1)
#define CAN_TSR_ABRQ0 (1u << 7)
#define CAN_TSR_TME0 (1u << 26)
#define CAN_RF0R STM32_REG(CAN1_BASE + 0x00Cu)
#define CAN_RF0R_FMP0 3u
#define CAN_RF0R_FOVR0 (1u << 4)
#define CAN_RF0R_RFOM0 (1u << 5)
#define CAN_IER STM32_REG(CAN1_BASE + 0x014u)
#define CAN_IER_TMEIE (1u << 0)
#define CAN_ESR STM32_REG(CAN1_BASE + 0x018u)
#define CAN_ESR_BOFF (1u << 2)
#define CAN_ESR_TEC_SHIFT 16u
#define CAN_ESR_REC_SHIFT 24u
#define CAN_BTR STM32_REG(CAN1_BASE + 0x01Cu)
#define CAN_TIR(m) STM32_REG(CAN1_BASE + 0x180u + 0x10u * (m))
#define CAN_TDTR(m) STM32_REG(CAN1_BASE + 0x184u + 0x10u * (m))
#define CAN_TDLR(m) STM32_REG(CAN1_BASE + 0x188u + 0x10u * (m))
#define CAN_TDHR(m) STM32_REG(CAN1_BASE + 0x18Cu + 0x10u * (m))
#define CAN_TIR_TXRQ (1u << 0)
#define CAN_RI0R STM32_REG(CAN1_BASE + 0x1B0u)
#define CAN_RDT0R STM32_REG(CAN1_BASE + 0x1B4u)
#define CAN_RDL0R STM32_REG(CAN1_BASE + 0x1B8u)
#define CAN_RDH0R STM32_REG(CAN1_BASE + 0x1BCu)
#define CAN_RIR_IDE (1u << 2)
#define CAN_RIR_RTR (1u << 1)
#define CAN_FMR STM32_REG(CAN1_BASE + 0x200u)
#define CAN_FMR_FINIT (1u << 0)
#define CAN_FM1R STM32_REG(CAN1_BASE + 0x204u)
#define CAN_FS1R STM32_REG(CAN1_BASE + 0x20Cu)
#define CAN_FFA1R STM32_REG(CAN1_BASE + 0x214u)
#define CAN_FA1R STM32_REG(CAN1_BASE + 0x21Cu)
#define CAN_FR1(bank) STM32_REG(CAN1_BASE + 0x240u + 8u * (bank))
#define CAN_FR2(bank) STM32_REG(CAN1_BASE + 0x244u + 8u * (bank))

/* ---- IWDG (RM0090 section 21.4) ---- */
#define IWDG_KR STM32_REG(0x40003000u)
#define IWDG_PR STM32_REG(0x40003004u)
#define IWDG_RLR STM32_REG(0x40003008u)
#define IWDG_SR STM32_REG(0x4000300Cu)
#define IWDG_KEY_UNLOCK 0x5555u
#define IWDG_KEY_RELOAD 0xAAAAu
#define IWDG_KEY_START 0xCCCCu

/* ---- interrupt numbers (RM0090 section 12.2, table 61) ---- */
#define IRQ_EXTI4 10u
#define IRQ_CAN1_TX 19u
#define IRQ_DMA2_STREAM0 56u
#define IRQ_COUNT 82u

#endif /* SINS_STM32F4_REGS_H */
