#!/usr/bin/env python3
"""Every register address and bit field that the board HAL
(hal/mcu/stm32f4/stm32f4_regs.h) and the emulator's models
(host-sim/board-emu/sins_board_emu/regs.py) use, checked against ST's own
description: STM32F40x.svd from the PyPI package cmsis-svd 0.4 (in the
emulator's venv). The core's registers that the SVD does not describe
(SCB, SysTick, DWT, DEMCR) are checked against PM0214 / the ARMv7-M ARM,
written out below. The check must find a wrong address: it is run once on a
copy of the header with one address changed, and has to fail there.
  check_svd.py SRC_ROOT"""
import os
import re
import sys
import xml.etree.ElementTree as ET

root = sys.argv[1]
sys.path.insert(0, os.path.join(root, 'host-sim', 'board-emu'))
import cmsis_svd  # noqa: E402
from sins_board_emu import regs as R  # noqa: E402

SVD = os.path.join(os.path.dirname(cmsis_svd.__file__), 'data', 'STMicro', 'STM32F40x.svd')
fails = 0
checked = 0


def check(cond, what):
    global fails, checked
    checked += 1
    if not cond:
        print('FAIL ' + what)
        fails += 1


def num(s):
    s = s.strip().lower()
    return int(s, 16) if s.startswith('0x') else int(s)


def load_svd(path):
    per, irqs = {}, {}
    top = ET.parse(path).getroot().find('peripherals')
    raw = {p.find('name').text: p for p in top.findall('peripheral')}
    for name, p in raw.items():
        base = num(p.find('baseAddress').text)
        src = raw[p.get('derivedFrom')] if p.get('derivedFrom') else p
        regs = {}
        for r in src.find('registers').findall('register'):
            fields = {}
            fs = r.find('fields')
            for f in (fs.findall('field') if fs is not None else []):
                fields[f.find('name').text] = (num(f.find('bitOffset').text), num(f.find('bitWidth').text))
            regs[r.find('name').text] = (num(r.find('addressOffset').text), fields)
        per[name] = (base, regs)
        for it in p.findall('interrupt'):
            irqs[it.find('name').text] = num(it.find('value').text)
    return per, irqs


per, irqs = load_svd(SVD)


def svd_addr(p, r):
    base, regs = per[p]
    return base + regs[r][0]


def svd_field(p, r, f):
    fields = per[p][1][r][1]
    if f in fields:
        return fields[f]
    # a field the SVD splits into bits (SW0, SW1): their union
    parts = sorted(v for k, v in fields.items() if re.fullmatch(re.escape(f) + r'\d', k))
    if parts and all(parts[i][0] + 1 == parts[i + 1][0] for i in range(len(parts) - 1)):
        return (parts[0][0], len(parts))
    raise KeyError(f)


def mask(off, w):
    return ((1 << w) - 1) << off


# ---- 1. the emulator's register map -------------------------------------
for (p, r), a in R.REGS.items():
    ok = p in per and r in per[p][1] and svd_addr(p, r) == a
    check(ok, 'emulator %s.%s at %#x: SVD says %s' % (p, r, a, hex(svd_addr(p, r)) if ok or (
        p in per and r in per[p][1]) else 'no such register'))
for (p, r, f), (off, w) in R.FIELDS.items():
    try:
        got = svd_field(p, r, f)
    except KeyError:
        got = None
    check(got == (off, w), 'emulator %s.%s.%s bits %d+%d: SVD %s' % (p, r, f, off, w, got))
for name, n in R.IRQS.items():
    check(irqs.get(name + '_IRQ') == n, 'emulator IRQ %s = %d: SVD %s' % (name, n, irqs.get(name + '_IRQ')))

# ---- 2. the firmware's stm32f4_regs.h -----------------------------------
hdr = open(os.environ.get('SINS_REGS_H', os.path.join(root, 'hal', 'mcu', 'stm32f4', 'stm32f4_regs.h'))).read()
defs = {}
for m in re.finditer(r'^#define (\w+)(\([^)]*\))? (.+?)\s*(/\*.*)?$', hdr, re.M):
    if m.group(2) is None:
        defs[m.group(1)] = m.group(3)


def ev(expr, depth=0):
    e = re.sub(r'\b(0x[0-9A-Fa-f]+|\d+)u\b', r'\1', expr)
    e = e.replace('(volatile uint32_t *)', '').replace('(volatile uint8_t *)', '')

    def sub(m):
        n = m.group(0)
        return '(' + str(ev(defs[n], depth + 1)) + ')' if n in defs else n
    e = re.sub(r'\b[A-Z_][A-Z0-9_]*\b', sub, e)
    return eval(e, {'STM32_REG': lambda x: x}, {})


def fw_reg(macro, p, r, off=0):
    try:
        v = ev(defs[macro])
    except Exception as e:
        check(False, 'stm32f4_regs.h %s: cannot evaluate (%s)' % (macro, e))
        return
    check(v == svd_addr(p, r) + off, 'stm32f4_regs.h %s = %#x: SVD %s.%s at %#x' % (macro, v, p, r, svd_addr(p, r) + off))


def fw_bits(macro, p, r, f, value=None):
    """A bit macro equal to the field's mask, or a field value placed within it."""
    v = ev(defs[macro])
    off, w = svd_field(p, r, f)
    if value is None:
        check(v == mask(off, w), 'stm32f4_regs.h %s = %#x: SVD %s.%s.%s is %#x' % (macro, v, p, r, f, mask(off, w)))
    else:
        check(v == value << off and value < (1 << w),
              'stm32f4_regs.h %s = %#x: SVD %s.%s.%s at bit %d width %d' % (macro, v, p, r, f, off, w))


REG_MAP = {
    'RCC_CR': ('RCC', 'CR'), 'RCC_PLLCFGR': ('RCC', 'PLLCFGR'), 'RCC_CFGR': ('RCC', 'CFGR'),
    'RCC_AHB1ENR': ('RCC', 'AHB1ENR'), 'RCC_APB1ENR': ('RCC', 'APB1ENR'), 'RCC_APB2ENR': ('RCC', 'APB2ENR'),
    'RCC_CSR': ('RCC', 'CSR'), 'PWR_CR': ('PWR', 'CR'), 'FLASH_ACR': ('FLASH', 'ACR'),
    'FLASH_KEYR': ('FLASH', 'KEYR'), 'FLASH_SR': ('FLASH', 'SR'), 'FLASH_CR': ('FLASH', 'CR'),
    'SYSCFG_EXTICR2': ('SYSCFG', 'EXTICR2'), 'EXTI_IMR': ('EXTI', 'IMR'), 'EXTI_RTSR': ('EXTI', 'RTSR'),
    'EXTI_PR': ('EXTI', 'PR'), 'DMA2_LISR': ('DMA2', 'LISR'), 'DMA2_LIFCR': ('DMA2', 'LIFCR'),
    'SPI1_CR1': ('SPI1', 'CR1'), 'SPI1_CR2': ('SPI1', 'CR2'), 'SPI1_SR': ('SPI1', 'SR'), 'SPI1_DR': ('SPI1', 'DR'),
    'SPI1_DR_ADDR': ('SPI1', 'DR'),
    'CAN_MCR': ('CAN1', 'MCR'), 'CAN_MSR': ('CAN1', 'MSR'), 'CAN_TSR': ('CAN1', 'TSR'),
    'CAN_RF0R': ('CAN1', 'RF0R'), 'CAN_IER': ('CAN1', 'IER'), 'CAN_ESR': ('CAN1', 'ESR'), 'CAN_BTR': ('CAN1', 'BTR'),
    'CAN_RI0R': ('CAN1', 'RI0R'), 'CAN_RDT0R': ('CAN1', 'RDT0R'), 'CAN_RDL0R': ('CAN1', 'RDL0R'),
    'CAN_RDH0R': ('CAN1', 'RDH0R'), 'CAN_FMR': ('CAN1', 'FMR'), 'CAN_FM1R': ('CAN1', 'FM1R'),
    'CAN_FS1R': ('CAN1', 'FS1R'), 'CAN_FFA1R': ('CAN1', 'FFA1R'), 'CAN_FA1R': ('CAN1', 'FA1R'),
    'IWDG_KR': ('IWDG', 'KR'), 'IWDG_PR': ('IWDG', 'PR'), 'IWDG_RLR': ('IWDG', 'RLR'), 'IWDG_SR': ('IWDG', 'SR'),
    'TIM1_CR1': ('TIM1', 'CR1'), 'TIM1_EGR': ('TIM1', 'EGR'), 'TIM1_CCMR1': ('TIM1', 'CCMR1_Output'),
    'TIM1_CCER': ('TIM1', 'CCER'), 'TIM1_PSC': ('TIM1', 'PSC'), 'TIM1_ARR': ('TIM1', 'ARR'),
    'TIM1_CCR1': ('TIM1', 'CCR1'), 'TIM1_BDTR': ('TIM1', 'BDTR'),
    'DBGMCU_APB1_FZ': ('DBG', 'DBGMCU_APB1_FZ'), 'DBGMCU_CR': ('DBG', 'DBGMCU_CR'),
    'RCC_BASE': ('RCC', 'CR'), 'FLASH_BASE_R': ('FLASH', 'ACR'), 'GPIOA_BASE': ('GPIOA', 'MODER'),
    'GPIOB_BASE': ('GPIOB', 'MODER'), 'GPIOC_BASE': ('GPIOC', 'MODER'), 'EXTI_BASE': ('EXTI', 'IMR'),
    'DMA2_BASE': ('DMA2', 'LISR'), 'SPI1_BASE': ('SPI1', 'CR1'), 'CAN1_BASE': ('CAN1', 'MCR'),
    'TIM1_BASE': ('TIM1', 'CR1'),
}
for macro, (p, r) in REG_MAP.items():
    if macro in defs:
        fw_reg(macro, p, r)
    else:
        check(False, 'stm32f4_regs.h: %s is gone (update the map)' % macro)
# registers given by macros with an argument: check their instance
for name, args, p, r in (('GPIO_MODER', ('GPIOA_BASE',), 'GPIOA', 'MODER'), ('GPIO_OSPEEDR', ('GPIOA_BASE',), 'GPIOA', 'OSPEEDR'),
                         ('GPIO_PUPDR', ('GPIOA_BASE',), 'GPIOA', 'PUPDR'), ('GPIO_IDR', ('GPIOC_BASE',), 'GPIOC', 'IDR'),
                         ('GPIO_BSRR', ('GPIOB_BASE',), 'GPIOB', 'BSRR'), ('GPIO_AFRL', ('GPIOA_BASE',), 'GPIOA', 'AFRL'),
                         ('GPIO_AFRH', ('GPIOA_BASE',), 'GPIOA', 'AFRH'),
                         ('DMA_SCR', ('0',), 'DMA2', 'S0CR'), ('DMA_SNDTR', ('0',), 'DMA2', 'S0NDTR'),
                         ('DMA_SPAR', ('3',), 'DMA2', 'S3PAR'), ('DMA_SM0AR', ('3',), 'DMA2', 'S3M0AR'),
                         ('CAN_TIR', ('2',), 'CAN1', 'TI2R'), ('CAN_TDTR', ('1',), 'CAN1', 'TDT1R'),
                         ('CAN_TDLR', ('0',), 'CAN1', 'TDL0R'), ('CAN_TDHR', ('2',), 'CAN1', 'TDH2R'),
                         ('CAN_FR1', ('0',), 'CAN1', 'F0R1'), ('CAN_FR2', ('0',), 'CAN1', 'F0R2'),
                         ('NVIC_ISER', ('0',), 'NVIC', 'ISER0'), ('NVIC_ICER', ('0',), 'NVIC', 'ICER0'),
                         ('NVIC_ICPR', ('0',), 'NVIC', 'ICPR0')):
    m = re.search(r'^#define %s\((\w+)\) (.+)$' % name, hdr, re.M)
    if not m:
        check(False, 'stm32f4_regs.h: %s(...) missing' % name)
        continue
    body = re.sub(r'\b%s\b' % m.group(1), '(%s)' % args[0], m.group(2).split('/*')[0])
    v = ev(body)
    check(v == svd_addr(p, r), 'stm32f4_regs.h %s(%s) = %#x: SVD %s.%s at %#x' % (name, args[0], v, p, r, svd_addr(p, r)))
m = re.search(r'^#define NVIC_IPR_BYTE\(irq\) \(\*\(volatile uint8_t \*\)\((0x[0-9A-F]+)u \+ \(irq\)\)\)', hdr, re.M)
check(m is not None and num(m.group(1)) == svd_addr('NVIC', 'IPR0'), 'stm32f4_regs.h NVIC_IPR_BYTE at NVIC.IPR0')

BITS = [
    ('RCC_CR_HSEON', 'RCC', 'CR', 'HSEON'), ('RCC_CR_HSERDY', 'RCC', 'CR', 'HSERDY'),
    ('RCC_CR_PLLON', 'RCC', 'CR', 'PLLON'), ('RCC_CR_PLLRDY', 'RCC', 'CR', 'PLLRDY'),
    ('RCC_PLLCFGR_SRC_HSE', 'RCC', 'PLLCFGR', 'PLLSRC'),
    ('RCC_AHB1ENR_GPIOA', 'RCC', 'AHB1ENR', 'GPIOAEN'), ('RCC_AHB1ENR_GPIOB', 'RCC', 'AHB1ENR', 'GPIOBEN'),
    ('RCC_AHB1ENR_GPIOC', 'RCC', 'AHB1ENR', 'GPIOCEN'), ('RCC_AHB1ENR_DMA2', 'RCC', 'AHB1ENR', 'DMA2EN'),
    ('RCC_APB1ENR_CAN1', 'RCC', 'APB1ENR', 'CAN1EN'), ('RCC_APB1ENR_PWR', 'RCC', 'APB1ENR', 'PWREN'),
    ('RCC_APB2ENR_SPI1', 'RCC', 'APB2ENR', 'SPI1EN'), ('RCC_APB2ENR_SYSCFG', 'RCC', 'APB2ENR', 'SYSCFGEN'),
    ('RCC_APB2ENR_TIM1', 'RCC', 'APB2ENR', 'TIM1EN'), ('RCC_CSR_RMVF', 'RCC', 'CSR', 'RMVF'),
    ('FLASH_ACR_PRFTEN', 'FLASH', 'ACR', 'PRFTEN'), ('FLASH_ACR_ICEN', 'FLASH', 'ACR', 'ICEN'),
    ('FLASH_ACR_DCEN', 'FLASH', 'ACR', 'DCEN'), ('FLASH_ACR_DCRST', 'FLASH', 'ACR', 'DCRST'),
    ('FLASH_SR_EOP', 'FLASH', 'SR', 'EOP'), ('FLASH_SR_OPERR', 'FLASH', 'SR', 'OPERR'),
    ('FLASH_SR_WRPERR', 'FLASH', 'SR', 'WRPERR'), ('FLASH_SR_PGAERR', 'FLASH', 'SR', 'PGAERR'),
    ('FLASH_SR_PGPERR', 'FLASH', 'SR', 'PGPERR'), ('FLASH_SR_PGSERR', 'FLASH', 'SR', 'PGSERR'),
    ('FLASH_SR_BSY', 'FLASH', 'SR', 'BSY'), ('FLASH_CR_PG', 'FLASH', 'CR', 'PG'), ('FLASH_CR_SER', 'FLASH', 'CR', 'SER'),
    ('FLASH_CR_STRT', 'FLASH', 'CR', 'STRT'), ('FLASH_CR_LOCK', 'FLASH', 'CR', 'LOCK'),
    ('DMA_SCR_EN', 'DMA2', 'S0CR', 'EN'), ('DMA_SCR_TEIE', 'DMA2', 'S0CR', 'TEIE'),
    ('DMA_SCR_TCIE', 'DMA2', 'S0CR', 'TCIE'), ('DMA_SCR_MINC', 'DMA2', 'S0CR', 'MINC'),
    ('DMA_S0_TCIF', 'DMA2', 'LISR', 'TCIF0'), ('DMA_S0_TEIF', 'DMA2', 'LISR', 'TEIF0'),
    ('DMA_S3_TEIF', 'DMA2', 'LISR', 'TEIF3'),
    ('SPI_CR1_CPHA', 'SPI1', 'CR1', 'CPHA'), ('SPI_CR1_CPOL', 'SPI1', 'CR1', 'CPOL'), ('SPI_CR1_MSTR', 'SPI1', 'CR1', 'MSTR'),
    ('SPI_CR1_SPE', 'SPI1', 'CR1', 'SPE'), ('SPI_CR1_SSI', 'SPI1', 'CR1', 'SSI'), ('SPI_CR1_SSM', 'SPI1', 'CR1', 'SSM'),
    ('SPI_CR2_RXDMAEN', 'SPI1', 'CR2', 'RXDMAEN'), ('SPI_CR2_TXDMAEN', 'SPI1', 'CR2', 'TXDMAEN'),
    ('SPI_SR_RXNE', 'SPI1', 'SR', 'RXNE'), ('SPI_SR_TXE', 'SPI1', 'SR', 'TXE'), ('SPI_SR_BSY', 'SPI1', 'SR', 'BSY'),
    ('CAN_MCR_INRQ', 'CAN1', 'MCR', 'INRQ'), ('CAN_MCR_SLEEP', 'CAN1', 'MCR', 'SLEEP'), ('CAN_MCR_TXFP', 'CAN1', 'MCR', 'TXFP'),
    ('CAN_MCR_ABOM', 'CAN1', 'MCR', 'ABOM'), ('CAN_MSR_INAK', 'CAN1', 'MSR', 'INAK'), ('CAN_MSR_SLAK', 'CAN1', 'MSR', 'SLAK'),
    ('CAN_TSR_RQCP0', 'CAN1', 'TSR', 'RQCP0'), ('CAN_TSR_TXOK0', 'CAN1', 'TSR', 'TXOK0'),
    ('CAN_TSR_ABRQ0', 'CAN1', 'TSR', 'ABRQ0'), ('CAN_TSR_TME0', 'CAN1', 'TSR', 'TME0'),
    ('CAN_RF0R_FOVR0', 'CAN1', 'RF0R', 'FOVR0'), ('CAN_RF0R_RFOM0', 'CAN1', 'RF0R', 'RFOM0'),
    ('CAN_IER_TMEIE', 'CAN1', 'IER', 'TMEIE'), ('CAN_ESR_BOFF', 'CAN1', 'ESR', 'BOFF'),
    ('CAN_TIR_TXRQ', 'CAN1', 'TI0R', 'TXRQ'), ('CAN_RIR_IDE', 'CAN1', 'RI0R', 'IDE'), ('CAN_RIR_RTR', 'CAN1', 'RI0R', 'RTR'),
    ('CAN_FMR_FINIT', 'CAN1', 'FMR', 'FINIT'),
    ('TIM_CR1_CEN', 'TIM1', 'CR1', 'CEN'), ('TIM_EGR_UG', 'TIM1', 'EGR', 'UG'),
    ('TIM_CCMR1_OC1PE', 'TIM1', 'CCMR1_Output', 'OC1PE'), ('TIM_CCER_CC1E', 'TIM1', 'CCER', 'CC1E'),
    ('TIM_BDTR_MOE', 'TIM1', 'BDTR', 'MOE'), ('DBGMCU_APB1_FZ_IWDG', 'DBG', 'DBGMCU_APB1_FZ', 'DBG_IWDEG_STOP'),
    ('DBGMCU_CR_DBG_SLEEP', 'DBG', 'DBGMCU_CR', 'DBG_SLEEP'),
]
VALUES = [  # field values: (macro, per, reg, field, value)
    ('RCC_CFGR_SW_PLL', 'RCC', 'CFGR', 'SW', 2), ('RCC_CFGR_SWS_PLL', 'RCC', 'CFGR', 'SWS', 2),
    ('RCC_CFGR_SWS_MASK', 'RCC', 'CFGR', 'SWS', 3), ('RCC_CFGR_PPRE1_DIV4', 'RCC', 'CFGR', 'PPRE1', 5),
    ('RCC_CFGR_PPRE2_DIV2', 'RCC', 'CFGR', 'PPRE2', 4), ('FLASH_ACR_LATENCY_5WS', 'FLASH', 'ACR', 'LATENCY', 5),
    ('FLASH_CR_PSIZE_X32', 'FLASH', 'CR', 'PSIZE', 2), ('SPI_CR1_BR_DIV4', 'SPI1', 'CR1', 'BR', 1),
    ('TIM_CCMR1_OC1M_PWM1', 'TIM1', 'CCMR1_Output', 'OC1M', 6), ('CAN_RF0R_FMP0', 'CAN1', 'RF0R', 'FMP0', 3),
]
for macro, p, r, f in BITS:
    if macro in defs:
        fw_bits(macro, p, r, f)
    else:
        check(False, 'stm32f4_regs.h: %s is gone (update the map)' % macro)
for macro, p, r, f, v in VALUES:
    fw_bits(macro, p, r, f, v)
# multi-bit fields the code shifts into place: the shift is the field's offset
for macro, p, r, f in (('FLASH_CR_SNB_SHIFT', 'FLASH', 'CR', 'SNB'), ('CAN_ESR_TEC_SHIFT', 'CAN1', 'ESR', 'TEC'),
                       ('CAN_ESR_REC_SHIFT', 'CAN1', 'ESR', 'REC'), ('RCC_CSR_FLAGS_SHIFT', 'RCC', 'CSR', 'BORRSTF')):
    check(ev(defs[macro]) == svd_field(p, r, f)[0], 'stm32f4_regs.h %s: SVD %s.%s.%s at bit %d'
          % (macro, p, r, f, svd_field(p, r, f)[0]))
for macro, name in (('IRQ_EXTI4', 'EXTI4_IRQ'), ('IRQ_CAN1_TX', 'CAN1_TX_IRQ'), ('IRQ_DMA2_STREAM0', 'DMA2_Stream0_IRQ')):
    check(ev(defs[macro]) == irqs.get(name), 'stm32f4_regs.h %s = %s: SVD %s = %s' % (macro, ev(defs[macro]), name, irqs.get(name)))

# fields the SVD lacks (RM0090 by hand, regs.NOT_IN_SVD)
for (p, r, f), (off, w) in R.NOT_IN_SVD.items():
    try:
        svd_field(p, r, f)
        check(False, '%s.%s.%s is in the SVD now: move it out of NOT_IN_SVD' % (p, r, f))
    except KeyError:
        pass
check(ev(defs['PWR_CR_VOS']) == mask(*R.NOT_IN_SVD[('PWR', 'CR', 'VOS')]), 'stm32f4_regs.h PWR_CR_VOS: RM0090 5.4.1 bit 14')

# ---- 3. core registers (not in ST's SVD): PM0214 / ARMv7-M ---------------
CORE = {'SCB_CPACR': 0xE000ED88, 'SCB_VTOR': 0xE000ED08, 'SCB_SHPR3': 0xE000ED20, 'SYST_CSR': 0xE000E010,
        'SYST_RVR': 0xE000E014, 'SYST_CVR': 0xE000E018, 'DEMCR': 0xE000EDFC, 'DWT_CTRL': 0xE0001000,
        'DWT_CYCCNT': 0xE0001004, 'DWT_LAR': 0xE0001FB0}
for macro, a in CORE.items():
    check(ev(defs[macro]) == a, 'stm32f4_regs.h %s = %#x: PM0214 %#x' % (macro, ev(defs[macro]), a))

print('%d register addresses, fields and interrupt numbers checked against %s: %d wrong'
      % (checked, os.path.basename(SVD), fails))
sys.exit(1 if fails else 0)
