"""Every register address and bit field the emulator's models use, by the
names of ST's SVD file (STM32F40x.svd) and ARM's core registers. The test
tests/board/check_svd.py checks each peripheral one against the SVD, and
the firmware's stm32f4_regs.h against both."""

# (peripheral, register): address
REGS = {
    ('RCC', 'CR'): 0x40023800, ('RCC', 'PLLCFGR'): 0x40023804, ('RCC', 'CFGR'): 0x40023808,
    ('RCC', 'AHB1ENR'): 0x40023830, ('RCC', 'APB1ENR'): 0x40023840, ('RCC', 'APB2ENR'): 0x40023844,
    ('RCC', 'CSR'): 0x40023874,
    ('PWR', 'CR'): 0x40007000,
    ('FLASH', 'ACR'): 0x40023C00, ('FLASH', 'KEYR'): 0x40023C04, ('FLASH', 'SR'): 0x40023C0C,
    ('FLASH', 'CR'): 0x40023C10,
    ('GPIOA', 'MODER'): 0x40020000, ('GPIOB', 'MODER'): 0x40020400, ('GPIOC', 'MODER'): 0x40020800,
    ('SYSCFG', 'EXTICR2'): 0x4001380C,
    ('EXTI', 'IMR'): 0x40013C00, ('EXTI', 'RTSR'): 0x40013C08, ('EXTI', 'FTSR'): 0x40013C0C,
    ('EXTI', 'SWIER'): 0x40013C10, ('EXTI', 'PR'): 0x40013C14,
    ('DMA2', 'LISR'): 0x40026400, ('DMA2', 'LIFCR'): 0x40026408,
    ('DMA2', 'S0CR'): 0x40026410, ('DMA2', 'S0NDTR'): 0x40026414, ('DMA2', 'S0PAR'): 0x40026418,
    ('DMA2', 'S0M0AR'): 0x4002641C, ('DMA2', 'S3CR'): 0x40026458, ('DMA2', 'S3NDTR'): 0x4002645C,
    ('DMA2', 'S3PAR'): 0x40026460, ('DMA2', 'S3M0AR'): 0x40026464,
    ('SPI1', 'CR1'): 0x40013000, ('SPI1', 'CR2'): 0x40013004, ('SPI1', 'SR'): 0x40013008,
    ('SPI1', 'DR'): 0x4001300C,
    ('CAN1', 'MCR'): 0x40006400, ('CAN1', 'MSR'): 0x40006404, ('CAN1', 'TSR'): 0x40006408,
    ('CAN1', 'RF0R'): 0x4000640C, ('CAN1', 'IER'): 0x40006414, ('CAN1', 'ESR'): 0x40006418,
    ('CAN1', 'BTR'): 0x4000641C, ('CAN1', 'TI0R'): 0x40006580, ('CAN1', 'TDT0R'): 0x40006584,
    ('CAN1', 'TDL0R'): 0x40006588, ('CAN1', 'TDH0R'): 0x4000658C, ('CAN1', 'RI0R'): 0x400065B0,
    ('CAN1', 'RDT0R'): 0x400065B4, ('CAN1', 'RDL0R'): 0x400065B8, ('CAN1', 'RDH0R'): 0x400065BC,
    ('CAN1', 'FMR'): 0x40006600, ('CAN1', 'FM1R'): 0x40006604, ('CAN1', 'FS1R'): 0x4000660C,
    ('CAN1', 'FFA1R'): 0x40006614, ('CAN1', 'FA1R'): 0x4000661C, ('CAN1', 'F0R1'): 0x40006640,
    ('CAN1', 'F0R2'): 0x40006644,
    ('IWDG', 'KR'): 0x40003000, ('IWDG', 'PR'): 0x40003004, ('IWDG', 'RLR'): 0x40003008,
    ('IWDG', 'SR'): 0x4000300C,
    ('TIM1', 'CR1'): 0x40010000, ('TIM1', 'EGR'): 0x40010014, ('TIM1', 'CCMR1_Output'): 0x40010018,
    ('TIM1', 'CCER'): 0x40010020, ('TIM1', 'PSC'): 0x40010028, ('TIM1', 'ARR'): 0x4001002C,
    ('TIM1', 'CCR1'): 0x40010034, ('TIM1', 'BDTR'): 0x40010044,
    ('DBG', 'DBGMCU_CR'): 0xE0042004, ('DBG', 'DBGMCU_APB1_FZ'): 0xE0042008,
}

# (peripheral, register, field): (bit offset, width)
FIELDS = {
    ('RCC', 'CR', 'HSEON'): (16, 1), ('RCC', 'CR', 'HSERDY'): (17, 1),
    ('RCC', 'CR', 'PLLON'): (24, 1), ('RCC', 'CR', 'PLLRDY'): (25, 1),
    ('RCC', 'PLLCFGR', 'PLLM0'): (0, 1), ('RCC', 'PLLCFGR', 'PLLN0'): (6, 1),
    ('RCC', 'PLLCFGR', 'PLLP0'): (16, 1), ('RCC', 'PLLCFGR', 'PLLSRC'): (22, 1),
    ('RCC', 'PLLCFGR', 'PLLQ0'): (24, 1),
    ('RCC', 'CFGR', 'SW0'): (0, 1), ('RCC', 'CFGR', 'SWS0'): (2, 1), ('RCC', 'CFGR', 'PPRE1'): (10, 3),
    ('RCC', 'CFGR', 'PPRE2'): (13, 3), ('RCC', 'CFGR', 'HPRE'): (4, 4),
    ('RCC', 'AHB1ENR', 'GPIOAEN'): (0, 1), ('RCC', 'AHB1ENR', 'GPIOBEN'): (1, 1),
    ('RCC', 'AHB1ENR', 'GPIOCEN'): (2, 1), ('RCC', 'AHB1ENR', 'DMA2EN'): (22, 1),
    ('RCC', 'APB1ENR', 'CAN1EN'): (25, 1), ('RCC', 'APB1ENR', 'PWREN'): (28, 1),
    ('RCC', 'APB2ENR', 'TIM1EN'): (0, 1), ('RCC', 'APB2ENR', 'SPI1EN'): (12, 1),
    ('RCC', 'APB2ENR', 'SYSCFGEN'): (14, 1),
    ('RCC', 'CSR', 'RMVF'): (24, 1), ('RCC', 'CSR', 'BORRSTF'): (25, 1), ('RCC', 'CSR', 'PADRSTF'): (26, 1),
    ('RCC', 'CSR', 'PORRSTF'): (27, 1), ('RCC', 'CSR', 'SFTRSTF'): (28, 1), ('RCC', 'CSR', 'WDGRSTF'): (29, 1),
    ('RCC', 'CSR', 'WWDGRSTF'): (30, 1), ('RCC', 'CSR', 'LPWRRSTF'): (31, 1),
    ('FLASH', 'ACR', 'LATENCY'): (0, 3), ('FLASH', 'ACR', 'PRFTEN'): (8, 1), ('FLASH', 'ACR', 'ICEN'): (9, 1),
    ('FLASH', 'ACR', 'DCEN'): (10, 1), ('FLASH', 'ACR', 'DCRST'): (12, 1),
    ('FLASH', 'SR', 'EOP'): (0, 1), ('FLASH', 'SR', 'OPERR'): (1, 1), ('FLASH', 'SR', 'WRPERR'): (4, 1),
    ('FLASH', 'SR', 'PGAERR'): (5, 1), ('FLASH', 'SR', 'PGPERR'): (6, 1), ('FLASH', 'SR', 'PGSERR'): (7, 1),
    ('FLASH', 'SR', 'BSY'): (16, 1),
    ('FLASH', 'CR', 'PG'): (0, 1), ('FLASH', 'CR', 'SER'): (1, 1), ('FLASH', 'CR', 'SNB'): (3, 4),
    ('FLASH', 'CR', 'PSIZE'): (8, 2), ('FLASH', 'CR', 'STRT'): (16, 1), ('FLASH', 'CR', 'LOCK'): (31, 1),
    ('DMA2', 'LISR', 'TCIF0'): (5, 1), ('DMA2', 'LISR', 'TEIF0'): (3, 1), ('DMA2', 'LISR', 'TCIF3'): (27, 1),
    ('DMA2', 'LISR', 'TEIF3'): (25, 1),
    ('DMA2', 'S0CR', 'EN'): (0, 1), ('DMA2', 'S0CR', 'TEIE'): (2, 1), ('DMA2', 'S0CR', 'TCIE'): (4, 1),
    ('DMA2', 'S0CR', 'DIR'): (6, 2), ('DMA2', 'S0CR', 'MINC'): (10, 1), ('DMA2', 'S0CR', 'CHSEL'): (25, 3),
    ('SPI1', 'CR1', 'CPHA'): (0, 1), ('SPI1', 'CR1', 'CPOL'): (1, 1), ('SPI1', 'CR1', 'MSTR'): (2, 1),
    ('SPI1', 'CR1', 'BR'): (3, 3), ('SPI1', 'CR1', 'SPE'): (6, 1), ('SPI1', 'CR1', 'SSI'): (8, 1),
    ('SPI1', 'CR1', 'SSM'): (9, 1), ('SPI1', 'CR2', 'RXDMAEN'): (0, 1), ('SPI1', 'CR2', 'TXDMAEN'): (1, 1),
    ('SPI1', 'SR', 'RXNE'): (0, 1), ('SPI1', 'SR', 'TXE'): (1, 1), ('SPI1', 'SR', 'BSY'): (7, 1),
    ('CAN1', 'MCR', 'INRQ'): (0, 1), ('CAN1', 'MCR', 'SLEEP'): (1, 1), ('CAN1', 'MCR', 'TXFP'): (2, 1),
    ('CAN1', 'MCR', 'ABOM'): (6, 1), ('CAN1', 'MSR', 'INAK'): (0, 1), ('CAN1', 'MSR', 'SLAK'): (1, 1),
    ('CAN1', 'TSR', 'RQCP0'): (0, 1), ('CAN1', 'TSR', 'TXOK0'): (1, 1), ('CAN1', 'TSR', 'ABRQ0'): (7, 1),
    ('CAN1', 'TSR', 'RQCP1'): (8, 1), ('CAN1', 'TSR', 'TXOK1'): (9, 1), ('CAN1', 'TSR', 'ABRQ1'): (15, 1),
    ('CAN1', 'TSR', 'RQCP2'): (16, 1), ('CAN1', 'TSR', 'TXOK2'): (17, 1), ('CAN1', 'TSR', 'ABRQ2'): (23, 1),
    ('CAN1', 'TSR', 'TME0'): (26, 1), ('CAN1', 'TSR', 'TME1'): (27, 1), ('CAN1', 'TSR', 'TME2'): (28, 1),
    ('CAN1', 'RF0R', 'FMP0'): (0, 2), ('CAN1', 'RF0R', 'FULL0'): (3, 1), ('CAN1', 'RF0R', 'FOVR0'): (4, 1),
    ('CAN1', 'RF0R', 'RFOM0'): (5, 1), ('CAN1', 'IER', 'TMEIE'): (0, 1),
    ('CAN1', 'ESR', 'EWGF'): (0, 1), ('CAN1', 'ESR', 'EPVF'): (1, 1), ('CAN1', 'ESR', 'BOFF'): (2, 1),
    ('CAN1', 'ESR', 'TEC'): (16, 8), ('CAN1', 'ESR', 'REC'): (24, 8),
    ('CAN1', 'BTR', 'BRP'): (0, 10), ('CAN1', 'BTR', 'TS1'): (16, 4), ('CAN1', 'BTR', 'TS2'): (20, 3),
    ('CAN1', 'BTR', 'SJW'): (24, 2),
    ('CAN1', 'TI0R', 'TXRQ'): (0, 1), ('CAN1', 'TI0R', 'RTR'): (1, 1), ('CAN1', 'TI0R', 'IDE'): (2, 1),
    ('CAN1', 'TI0R', 'STID'): (21, 11), ('CAN1', 'TDT0R', 'DLC'): (0, 4), ('CAN1', 'FMR', 'FINIT'): (0, 1),
    ('IWDG', 'PR', 'PR'): (0, 3), ('IWDG', 'RLR', 'RL'): (0, 12),
    ('TIM1', 'CR1', 'CEN'): (0, 1), ('TIM1', 'EGR', 'UG'): (0, 1), ('TIM1', 'CCMR1_Output', 'OC1M'): (4, 3),
    ('TIM1', 'CCMR1_Output', 'OC1PE'): (3, 1), ('TIM1', 'CCER', 'CC1E'): (0, 1),
    ('TIM1', 'BDTR', 'MOE'): (15, 1),
    ('DBG', 'DBGMCU_CR', 'DBG_SLEEP'): (0, 1), ('DBG', 'DBGMCU_APB1_FZ', 'DBG_IWDEG_STOP'): (12, 1),
}

# Fields ST's STM32F40x.svd lacks, from RM0090 (section 5.4.1): checked by
# hand, listed so that no one looks for them in the SVD.
NOT_IN_SVD = {('PWR', 'CR', 'VOS'): (14, 1)}

# Interrupt numbers (SVD <interrupt>): name -> number
IRQS = {'EXTI4': 10, 'CAN1_TX': 19, 'DMA2_Stream0': 56}


def a(per, reg):
    return REGS[(per, reg)]


def bit(per, reg, field):
    off, w = FIELDS[(per, reg, field)]
    return ((1 << w) - 1) << off
