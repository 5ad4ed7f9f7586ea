"""The SINS board: an STM32F405 with its peripherals at register level, two
ICM-42688-P on SPI1, a CAN bus at 1 Mbit/s. Register map: regs.py (checked
against ST's SVD by tests/board/check_svd.py).

Models (RM0090 section numbers in brackets):
- SCB, NVIC, SysTick, DWT, DBGMCU (ARMv7-M; PM0214)
- RCC [6]: HSE and PLL ready flags, the clock tree (SYSCLK, APB1, APB2),
  peripheral clock enables (a peripheral without its clock reads 0 and
  ignores writes), CSR reset flags
- GPIO [8], SYSCFG/EXTI [9, 12]: outputs drive the chips' CS lines, FAULT,
  STATUS, CLKIN; chip A's INT1 on PC4 gives EXTI4 on a rising edge
- NVIC pending as the core latches it (ARMv7-M B3.4): a pending interrupt
  stays pending when its source (EXTI_PR, DMA_LISR) is cleared, until it is
  taken or cleared in NVIC_ICPR
- SPI1 [28] with DMA2 streams 0/3 channel 3 [10]: polled bytes, or a whole
  DMA transfer that takes its bus time (8 bits per byte at APB2 / 2^(BR+1));
  the chips answer only in SPI mode 0 or 3 and at SCK <= 24 MHz (ICM-42688-P
  datasheet, front page and SPI timing), otherwise MISO reads 0xFF and the
  violation is reported
- TIM1 [14]: the 32 kHz CLKIN of both chips when CH1 drives PA8 (AF1), its
  counter (CNT) and so the CLKIN edges; each chip's sampling phase is the
  first CLKIN edge after its signal path starts (sensors on, or
  SIGNAL_PATH_RESET ABORT_AND_RESET) plus a synchroniser delay drawn at
  each start (0-2 us): chip B's skew to chip A follows from the image's own
  bring-up, or is set (--chip-b-skew-us)
- bxCAN1 [32]: init/sleep handshake, bit timing from BTR and APB1, three
  mailboxes (TXFP request order or identifier priority), abort, TX-complete
  interrupt, receive FIFO 0 of three with the filter banks (32-bit mask or
  list), frames that take their bit-stuffed length on the bus, foreign
  traffic, error counters, error passive, bus-off and automatic recovery
  (128 x 11 recessive bits)
- FLASH [3]: keys and lock, sector erase taking its datasheet time (DS8626
  table 40), byte/word programming (16 us), error flags; while busy, a
  fetch from flash (code or vector) stalls the core, and so does a write to
  FLASH_CR (the bus waits until BSY clears, RM0090 3.5.4 / 3.9.7)
- IWDG [21]: keys, prescaler, reload, expiry resets the core (frozen while
  a debugger halts the core when DBGMCU_APB1_FZ.DBG_IWDG_STOP is set)
- reset: IWDG, software (AIRCR.SYSRESETREQ), pin (injected); CSR flags set,
  peripherals back to their reset state, SRAM and flash kept, the sensor
  chips keep running (their own supply)
"""
import random
import struct

from unicorn.arm_const import UC_ARM_REG_PC

from . import regs as R
from .core import (Core, EmuError, FLASH_BASE, FLASH_SIZE, TICK_HZ, TICKS_PER_US, EXC_SYSTICK)
from .icm42688 import Icm42688

HSE_HZ = 8_000_000
HSI_HZ = 16_000_000
LSI_HZ = 32_000
SECTOR_KB = [16, 16, 16, 16, 64] + [128] * 7
# DS8626 table 40, x32 parallelism: (typical, maximum) seconds
ERASE_S = {16: (0.25, 0.5), 64: (0.55, 1.1), 128: (1.0, 2.0)}
PROG_US = 16
IRQ_EXTI4, IRQ_CAN1_TX, IRQ_DMA2_S0 = R.IRQS['EXTI4'], R.IRQS['CAN1_TX'], R.IRQS['DMA2_Stream0']
CSR_BOR, CSR_PIN, CSR_POR, CSR_SFT, CSR_IWDG = 1 << 25, 1 << 26, 1 << 27, 1 << 28, 1 << 29


def sector_base(n):
    return FLASH_BASE + sum(SECTOR_KB[:n]) * 1024


EFF, EFF_MASK = 0x80000000, 0x1FFFFFFF


def can_word(fid):
    """The identifier as bxCAN's TIR / RIR / filter register holds it."""
    if fid & EFF:
        return ((fid & EFF_MASK) << 3) | 4  # EXID, IDE
    return fid << 21


def can_fid(word):
    return ((word >> 3) & EFF_MASK) | EFF if word & 4 else word >> 21


def can_prio(fid):
    """Arbitration order: the 11 base bits first, then (extended) the 18 more."""
    return fid & EFF_MASK if fid & EFF else (fid << 18) | 0x3FFFF


def can_bits(fid, data):
    """Bits on the wire of a standard or extended data frame, with stuff
    bits, and the interframe space."""
    bits = [0]
    if fid & EFF:
        i29 = fid & EFF_MASK
        bits += [(i29 >> (28 - i)) & 1 for i in range(11)]
        bits += [1, 1]  # SRR, IDE
        bits += [(i29 >> (17 - i)) & 1 for i in range(18)]
        bits += [0, 0, 0]  # RTR, r1, r0
    else:
        bits += [(fid >> (10 - i)) & 1 for i in range(11)]
        bits += [0, 0, 0]  # RTR, IDE, r0
    dlc = len(data)
    bits += [(dlc >> (3 - i)) & 1 for i in range(4)]
    for b in data:
        bits += [(b >> (7 - i)) & 1 for i in range(8)]
    crc = 0
    for b in bits:
        nxt = b ^ ((crc >> 14) & 1)
        crc = (crc << 1) & 0x7FFF
        if nxt:
            crc ^= 0x4599
    bits += [(crc >> (14 - i)) & 1 for i in range(15)]
    stuffed, run, last = 0, 0, None
    for b in bits:
        run = run + 1 if b == last else 1
        last = b
        if run == 5:
            stuffed += 1
            run, last = 1, 1 - b
    return len(bits) + stuffed + 1 + 2 + 7 + 3  # CRC delimiter, ACK slot and delimiter, EOF, IFS


class Gpio:
    def __init__(self):
        self.r = {0x00: 0, 0x04: 0, 0x08: 0, 0x0C: 0, 0x10: 0, 0x14: 0, 0x20: 0, 0x24: 0}

    def mode(self, pin):
        return (self.r[0x00] >> (2 * pin)) & 3

    def af(self, pin):
        return (self.r[0x20 if pin < 8 else 0x24] >> (4 * (pin % 8))) & 0xF

    def out(self, pin):
        """The level the pin drives, or None when it is not an output."""
        if self.mode(pin) != 1:
            return None
        return (self.r[0x14] >> pin) & 1


class Board:
    def __init__(self, elf_segments, rec, opts, log):
        self.rec = rec
        self.opts = opts
        self.log = log  # callback(tick, id, data)
        self.trace = opts.get('trace')
        self.core = Core()
        self.core.map_memory()
        self.uc = self.core.uc
        for addr, data in elf_segments:
            self.uc.mem_write(addr, data)
        self.csr = CSR_BOR | CSR_PIN | CSR_POR  # power-on reset
        self.chip = [Icm42688('A', opts.get('whoami_a', 0x47)), Icm42688('B', opts.get('whoami_b', 0x47))]
        if not rec.chip_b:
            self.chip[1].powered = False  # no diagonal chip on this board
        self.rng = random.Random(opts.get('seed', 1))
        self.violations = []  # (tick, what): SPI mode or clock the chips cannot take
        self.phase = [None, None]  # each chip's sampling phase (tick of its first CLKIN edge)
        self.skew_log = []  # (tick, chip B's skew in us) at each start
        for c in self.chip:
            c.on_start = self.chip_started
        self.spurious = 0  # EXTI4 entries with EXTI_PR clear: a stale NVIC pending bit
        self.core.on_enter = self.exception_entered
        self.gpio_log = []
        self.gpio_state = {}
        self.flash_op = None
        self.resets = []
        self.frames_sent = 0
        self.erase_log = []
        self.foreign = []  # pending foreign frames on the bus: (tick, id, dlc)
        self.bus_fault = opts.get('can_fault')  # (tick0, tick1) or None
        self.flash_max = opts.get('flash_timing') == 'max'
        self.reset_peripherals()

    def attach(self, wfi_addrs):
        """Hooks and memory-mapped I/O on the core (after the image is loaded)."""
        self.core.install_hooks(wfi_addrs, self.flash_prog)
        self.uc.mmio_map(0x40000000, 0x80000, self.mmio_read, 0x40000000, self.mmio_write, 0x40000000)
        self.uc.mmio_map(0xE0000000, 0x100000, self.mmio_read, 0xE0000000, self.mmio_write, 0xE0000000)

    # ---- reset ----
    def reset_peripherals(self):
        self.rcc = {0x00: 0x83, 0x04: 0x24003010, 0x08: 0, 0x30: 0x00100000, 0x40: 0, 0x44: 0}
        self.pwr_cr = 0
        self.gpio = {p: Gpio() for p in 'ABCDEFGHI'}
        self.gpio['A'].r[0x00] = 0xA8000000  # SWD pins
        self.gpio['B'].r[0x00] = 0x00000280
        self.syscfg = {}
        self.exti = {0x00: 0, 0x04: 0, 0x08: 0, 0x0C: 0, 0x10: 0, 0x14: 0}
        self.spi = {0x00: 0, 0x04: 0, 0x0C: 0}
        self.spi_rx = 0
        self.spi_rxne = False
        self.dma = {}
        self.dma_lisr = 0
        self.dma_busy = False
        self.tim1 = {}
        self.tim1_t0 = None  # tick when the counter started
        self.flash = {'acr': 0, 'sr': 0, 'cr': 0x80000000, 'key': 0, 'key_fault': False}
        self.iwdg = {'pr': 0, 'rlr': 0xFFF, 'unlock': False, 'running': False}
        self.dbg_cr = 0
        self.dbg_fz = 0
        self.scs = {}
        self.systick = {'csr': 0, 'rvr': 0, 'start': 0, 'cvr_at': 0}
        self.dwt = {'ctrl': 0x40000000, 'base': 0, 'frozen': 0, 'on': False}
        self.demcr = 0
        self.can_reset()
        self.chip_cs = [False, False]
        self.gpio_state = {}
        self.last_int1 = 0
        for c in self.chip:
            c.cs(False)

    def can_reset(self):
        self.can = {'mcr': 0x00010002, 'msr': 0x00000C02, 'ier': 0, 'btr': 0x01230000, 'tec': 0,
                    'rec': 0, 'boff': False, 'fmr': 0x2A1C0E01, 'fm1r': 0, 'fs1r': 0, 'ffa1r': 0,
                    'fa1r': 0, 'filt': {}, 'rqcp': 0, 'txok': 0, 'fovr': False}
        self.mb = [{'tir': 0, 'tdtr': 0, 'tdlr': 0, 'tdhr': 0, 'pending': False, 'order': 0}
                   for _ in range(3)]
        self.rxfifo = []
        self.tx_active = None  # mailbox on the bus
        self.bus_busy_until = 0
        self.req_seq = 0
        self.bus_off_since = None

    def do_reset(self, cause):
        c = self.core
        self.csr |= cause | CSR_PIN
        self.resets.append((c.ticks, cause))
        if self.trace:
            self.trace('reset cause %#x' % cause, c.ticks)
        # a reset in the middle of a flash operation leaves the cells undefined
        if c.flash_busy_until > c.ticks and self.flash_op is not None:
            self.flash_op_interrupted()
        c.flash_busy_until = 0
        keep = [(t, s, fn) for (t, s, fn) in c.events if getattr(fn, 'keep', False)]
        c.events = keep
        import heapq
        heapq.heapify(c.events)
        c.deadlines.clear()
        self.reset_peripherals()
        return c.core_reset()

    # ---- clocks ----
    def sysclk(self):
        sws = (self.rcc[0x08] >> 2) & 3
        if sws == 2:
            p = self.rcc[0x04]
            m, n, pp = p & 0x3F, (p >> 6) & 0x1FF, ((p >> 16) & 3) * 2 + 2
            src = HSE_HZ if p & (1 << 22) else HSI_HZ
            return src // m * n // pp if m else HSI_HZ
        return HSE_HZ if sws == 1 else HSI_HZ

    def hclk(self):
        hpre = (self.rcc[0x08] >> 4) & 0xF
        return self.sysclk() >> (hpre - 7 if hpre >= 8 else 0)

    def apb(self, n):
        pre = (self.rcc[0x08] >> (10 if n == 1 else 13)) & 7
        return self.hclk() >> (pre - 3 if pre >= 4 else 0)

    def timclk(self, n):
        pre = (self.rcc[0x08] >> (10 if n == 1 else 13)) & 7
        return self.apb(n) * (2 if pre >= 4 else 1)

    def clock_changed(self):
        self.core.tpi = max(1, TICK_HZ // self.hclk())

    def en(self, reg, bit):
        return (self.rcc[reg] >> bit) & 1

    # ---- time mapping: recording microseconds <-> ticks ----
    def tick_of(self, t_us):
        return self.t0_tick + (t_us - self.rec.rows[0][0]) * TICKS_PER_US

    def us_of(self, tick):
        return self.rec.rows[0][0] + (tick - self.t0_tick) // TICKS_PER_US

    # ---- MMIO ----
    def mmio_read(self, uc, off, size, base):
        a = base + off
        v = self.read(a & ~3)
        sh = (a & 3) * 8
        return (v >> sh) & ((1 << (8 * size)) - 1)

    def mmio_write(self, uc, off, size, value, base):
        a = base + off
        if size < 4:
            aa = a & ~3
            sh = (a & 3) * 8
            mask = ((1 << (8 * size)) - 1) << sh
            if aa == 0xE000E400 or (0xE000ED18 <= aa <= 0xE000ED20):  # byte-wise priority registers
                old = self.read(aa)
                self.write(aa, (old & ~mask) | ((value << sh) & mask))
                return
            self.write(aa, (value << sh) & mask, partial=(mask, sh))
            return
        self.write(a, value & 0xFFFFFFFF)

    def read(self, a):
        if 0x40020000 <= a < 0x40022400:
            return self.gpio_read(a)
        if 0xE0000000 <= a < 0xE0100000:
            return self.scs_read(a)
        h = self.RD.get(a & ~0x3FF)
        if h is not None:
            return h(self, a)
        return 0

    def write(self, a, v, partial=None):
        if 0x40020000 <= a < 0x40022400:
            return self.gpio_write(a, v)
        if 0xE0000000 <= a < 0xE0100000:
            return self.scs_write(a, v)
        h = self.WR.get(a & ~0x3FF)
        if h is not None:
            h(self, a, v)

    # ---- RCC, PWR ----
    def rcc_read(self, a):
        o = a - 0x40023800
        if o == 0x74:
            return self.csr | 0x0E000000 * 0 | 0x3  # LSION, LSIRDY
        return self.rcc.get(o, 0)

    def rcc_write(self, a, v):
        o = a - 0x40023800
        if o == 0x00:
            v = (v & 0x010D0001) | (self.rcc[0] & 0x0000FF00) | 0x2  # HSION/HSIRDY kept
            if v & (1 << 16):
                v |= 1 << 17  # HSERDY
            if v & (1 << 24):
                v |= 1 << 25  # PLLRDY
            self.rcc[0] = v
        elif o == 0x08:
            sw = v & 3
            if sw == 2 and not (self.rcc[0] & (1 << 25)):
                sw = 0  # PLL not ready: stays on HSI
            self.rcc[0x08] = (v & ~0xC) | (sw << 2)
            self.clock_changed()
        elif o == 0x74:
            if v & (1 << 24):
                self.csr = 0  # RMVF
        else:
            self.rcc[o] = v

    def pwr_read(self, a):
        return self.pwr_cr if a == 0x40007000 else (1 << 14 if a == 0x40007004 else 0)

    def pwr_write(self, a, v):
        if a == 0x40007000 and self.en(0x40, 28):
            self.pwr_cr = v

    # ---- GPIO, SYSCFG, EXTI ----
    def gpio_read(self, a):
        port = 'ABCDEFGHI'[(a - 0x40020000) >> 10]
        if not self.en(0x30, 'ABCDEFGHI'.index(port)):
            return 0
        g = self.gpio[port]
        o = a & 0x3FF
        if o == 0x10:
            idr = g.r[0x14]
            if port == 'C':
                idr = (idr & ~(1 << 4)) | (self.last_int1 << 4)
            return idr
        if o == 0x18:
            return 0
        return g.r.get(o, 0)

    def gpio_write(self, a, v):
        port = 'ABCDEFGHI'[(a - 0x40020000) >> 10]
        if not self.en(0x30, 'ABCDEFGHI'.index(port)):
            return
        g = self.gpio[port]
        o = a & 0x3FF
        if o == 0x18:  # BSRR
            odr = g.r[0x14]
            odr |= v & 0xFFFF
            odr &= ~(v >> 16)
            g.r[0x14] = odr
        elif o == 0x10:
            return
        else:
            g.r[o] = v
        self.pins_changed(port)

    def pins_changed(self, port):
        if port == 'A':
            for chip, pin in ((0, 4), (1, 3)):
                lvl = self.gpio['A'].out(pin)
                active = lvl == 0
                if active != self.chip_cs[chip]:
                    self.chip_cs[chip] = active
                    self.chip[chip].cs(active)
        if port == 'B':
            for pin, name in ((0, 'FAULT'), (1, 'STATUS')):
                lvl = self.gpio['B'].out(pin)
                if lvl is not None and self.gpio_state.get(name) != lvl:
                    self.gpio_state[name] = lvl
                    self.gpio_log.append((self.core.ticks, name, lvl))

    def syscfg_read(self, a):
        return self.syscfg.get(a, 0) if self.en(0x44, 14) else 0

    def syscfg_write(self, a, v):
        if self.en(0x44, 14):
            self.syscfg[a] = v

    def exti_read(self, a):
        return self.exti.get(a - 0x40013C00, 0)

    def exti_write(self, a, v):
        o = a - 0x40013C00
        if o == 0x14:
            # PR cleared: the NVIC keeps what it latched (pending until taken or ICPR)
            self.exti[0x14] &= ~v
        elif o == 0x10:
            self.exti[0x10] = v
            self.exti_line(4, v & (1 << 4))
        else:
            self.exti[o] = v

    def exception_entered(self, exc):
        if exc == 16 + IRQ_EXTI4 and not self.exti.get(0x14, 0) & (1 << 4):
            self.spurious += 1  # no data-ready behind it: what the NVIC kept after PR was cleared
            if self.trace:
                self.trace('EXTI4 taken with EXTI_PR clear (a stale NVIC pending bit)', self.core.ticks)

    def exti_line(self, line, rising):
        if rising and (self.exti[0x00] >> line) & 1:
            self.exti[0x14] |= 1 << line
            if line == 4:
                self.core.set_pending(16 + IRQ_EXTI4)

    def int1_pulse(self):
        """Chip A's INT1 rises (and falls 8 us later): PC4, EXTI4."""
        g = self.gpio['C']
        port_c = ((self.syscfg.get(0x4001380C, 0) & 0xF) == 2)
        if g.mode(4) == 0 and port_c and (self.exti[0x08] >> 4) & 1 and self.en(0x30, 2):
            self.exti_line(4, True)

    # ---- SPI1 and DMA2 ----
    def selected(self):
        return [self.chip[i] for i in (0, 1) if self.chip_cs[i]]

    def spi_exchange(self, b):
        sel = self.selected()
        if not sel:
            return 0xFF
        if not self.spi_mode_ok():
            return 0xFF  # the chips do not decode this mode or clock: MISO floats high
        r = 0xFF
        for c in sel:
            r &= c.byte(b)
        return r

    def spi_ok(self):
        # SPE, master, software NSS high; SCK/MISO/MOSI on AF5
        cr1 = self.spi[0x00]
        pins = all(self.gpio['A'].mode(p) == 2 and self.gpio['A'].af(p) == 5 for p in (5, 6, 7))
        return self.en(0x44, 12) and (cr1 & 0x344) == 0x344 and pins

    SCK_MAX_HZ = 24_000_000  # ICM-42688-P: 24 MHz SPI (datasheet front page, SPI timing table)

    def spi_mode_ok(self):
        """SPI mode 0 or 3 (CPOL = CPHA) and SCK within the chips' limit; a
        violation is reported once per CR1 value."""
        cr1 = self.spi[0x00]
        sck = self.apb(2) / (2 << ((cr1 >> 3) & 7))
        bad = []
        if (cr1 & 1) != ((cr1 >> 1) & 1):
            bad.append('SPI mode %d (CPOL %d, CPHA %d): the ICM-42688-P takes modes 0 and 3'
                       % (((cr1 >> 1) & 1) * 2 + (cr1 & 1), (cr1 >> 1) & 1, cr1 & 1))
        if sck > self.SCK_MAX_HZ:
            bad.append('SCK %.1f MHz above the ICM-42688-P\'s 24 MHz' % (sck / 1e6))
        if bad and not any(v[1] == bad and v[2] == cr1 for v in self.violations):
            self.violations.append((self.core.ticks, bad, cr1))
            if self.trace:
                self.trace('; '.join(bad), self.core.ticks)
        return not bad

    def spi_read(self, a):
        if not self.en(0x44, 12):
            return 0
        o = a - 0x40013000
        if o == 0x08:
            return 0x2 | (1 if self.spi_rxne else 0)
        if o == 0x0C:
            self.spi_rxne = False
            return self.spi_rx
        return self.spi.get(o, 0)

    def spi_write(self, a, v):
        if not self.en(0x44, 12):
            return
        o = a - 0x40013000
        if o == 0x0C:
            if self.spi_ok():
                self.spi_rx = self.spi_exchange(v & 0xFF)
                self.spi_rxne = True
                self.core.advance(self.spi_byte_ticks())
        else:
            self.spi[o] = v

    def spi_byte_ticks(self):
        br = (self.spi[0x00] >> 3) & 7
        return 8 * (2 << br) * TICK_HZ // max(1, self.apb(2))

    def dma_read(self, a):
        if not self.en(0x30, 22):
            return 0
        o = a - 0x40026400
        if o == 0x00:
            return self.dma_lisr
        return self.dma.get(o, 0)

    def dma_write(self, a, v):
        if not self.en(0x30, 22):
            return
        o = a - 0x40026400
        if o == 0x08:
            self.dma_lisr &= ~v  # the NVIC's pending bit stays (as for EXTI)
            return
        if o in (0x10, 0x58):  # S0CR, S3CR
            old = self.dma.get(o, 0)
            self.dma[o] = v
            if (v & 1) and not (old & 1):
                self.dma_maybe_start()
            return
        self.dma[o] = v

    def dma_maybe_start(self):
        s0, s3 = self.dma.get(0x10, 0), self.dma.get(0x58, 0)
        if not (s0 & 1 and s3 & 1) or self.dma_busy:
            return
        cr2 = self.spi.get(0x04, 0)
        if ((s0 >> 25) & 7) != 3 or ((s3 >> 25) & 7) != 3 or (cr2 & 3) != 3 or not self.spi_ok():
            return
        if self.dma.get(0x18, 0) != 0x4001300C or self.dma.get(0x60, 0) != 0x4001300C:
            return
        n = self.dma.get(0x14, 0) & 0xFFFF
        if n == 0 or self.dma.get(0x5C, 0) & 0xFFFF != n:
            return
        tx_addr, rx_addr = self.dma.get(0x64, 0), self.dma.get(0x1C, 0)
        inject = self.opts.get('dma_error')
        fail = inject is not None and self.core.ticks >= inject and not self.opts.get('dma_error_done')
        try:
            tx = bytes(self.uc.mem_read(tx_addr, n))
        except Exception:
            fail = True
            tx = b''
        rx = bytes(self.spi_exchange(b) for b in tx) if not fail else b''
        self.dma_busy = True
        dur = n * self.spi_byte_ticks()

        def done():
            self.dma_busy = False
            self.dma[0x10] &= ~1
            self.dma[0x58] &= ~1
            if fail:
                self.opts['dma_error_done'] = True
                self.dma_lisr |= (1 << 3) | (1 << 25)  # TEIF0, TEIF3
                if s0 & (1 << 2):
                    self.core.set_pending(16 + IRQ_DMA2_S0)
                return
            self.uc.mem_write(rx_addr, rx)
            self.dma[0x14] = 0
            self.dma[0x5C] = 0
            self.dma_lisr |= (1 << 5) | (1 << 4) | (1 << 27) | (1 << 26)  # TC and HT of both
            if s0 & (1 << 4):
                self.core.set_pending(16 + IRQ_DMA2_S0)
        self.core.at(self.core.ticks + dur, done)

    # ---- TIM1: CLKIN ----
    def tim1_read(self, a):
        if not self.en(0x44, 0):
            return 0
        o = a - 0x40010000
        if o == 0x24:
            return self.tim1_cnt()
        return self.tim1.get(o, 0)

    def tim1_write(self, a, v):
        if self.en(0x44, 0):
            o = a - 0x40010000
            if o == 0x00 and v & 1 and not self.tim1.get(0x00, 0) & 1:
                self.tim1_t0 = self.core.ticks  # counting from 0
            if o == 0x00 and not v & 1:
                self.tim1_t0 = None
            if o == 0x14 and v & 1 and self.tim1_t0 is not None:
                self.tim1_t0 = self.core.ticks  # UG: the counter restarts
            self.tim1[o] = v

    def tim1_count_ticks(self):
        """Emulator ticks per counter step (TIM1 on the APB2 timer clock)."""
        return TICK_HZ / max(1, self.timclk(2)) * (self.tim1.get(0x28, 0) + 1)

    def tim1_cnt(self):
        if self.tim1_t0 is None:
            return self.tim1.get(0x24, 0)
        n = int((self.core.ticks - self.tim1_t0) / self.tim1_count_ticks())
        return n % (self.tim1.get(0x2C, 0) + 1)

    def clkin_edge_after(self, tick):
        """The first CLKIN rising edge (counter at 0, PWM 1) at or after tick."""
        period = self.tim1_count_ticks() * (self.tim1.get(0x2C, 0) + 1)
        k = -(-(tick - self.tim1_t0) // period)
        return self.tim1_t0 + k * period

    def sample_period_ticks(self):
        """The chips' sample period: 32 CLKIN periods in RTC mode (ODR code 6:
        ODR = f_CLKIN / 32, icm42688.h), else the 1 ms of the internal clock."""
        f = self.clkin_hz()
        return TICK_HZ * 32 / f if f else TICK_HZ / 1000

    SYNC_US = 2.0  # a chip takes a start on the first CLKIN edge at least 0-2 us later (drawn)

    def chip_started(self, chip):
        """A chip's signal path starts (sensors on, ABORT_AND_RESET): its
        sampling phase is the next CLKIN edge after a synchroniser delay
        drawn now; without CLKIN, the start itself."""
        i = self.chip.index(chip)
        t = self.core.ticks + self.rng.uniform(0.0, self.SYNC_US) * TICKS_PER_US
        if self.clkin_hz() and self.tim1_t0 is not None:
            t = self.clkin_edge_after(t)
        self.phase[i] = t
        self.skew_log.append((self.core.ticks, self.chip_b_skew_us()))

    def chip_b_skew_us(self):
        """Chip B's sampling instant after chip A's, microseconds, within
        (-P/2, P/2] of the sample period P: --chip-b-skew-us when given, else
        from the two chips' phases."""
        if self.opts.get('chip_b_skew_us') is not None:
            return float(self.opts['chip_b_skew_us'])
        if self.phase[0] is None or self.phase[1] is None:
            return 0.0
        p = self.sample_period_ticks()
        d = (self.phase[1] - self.phase[0]) % p
        if d > p / 2:
            d -= p
        return round(d / TICKS_PER_US, 3)

    def clkin_hz(self):
        """The frequency on PA8 when TIM1 CH1 drives it as PWM, else 0."""
        t = self.tim1
        g = self.gpio['A']
        if not (self.en(0x44, 0) and t.get(0x00, 0) & 1 and t.get(0x20, 0) & 1 and t.get(0x44, 0) & 0x8000
                and ((t.get(0x18, 0) >> 4) & 7) in (6, 7) and g.mode(8) == 2 and g.af(8) == 1):
            return 0
        return self.timclk(2) / (t.get(0x28, 0) + 1) / (t.get(0x2C, 0) + 1)

    def chips_locked(self):
        """Both chips sample on the one CLKIN (RTC mode, pin 9, 31-50 kHz driven)."""
        if self.opts.get('chip_b_clock') == 'free':
            return False
        f = self.clkin_hz()
        return 31000 <= f <= 50000 and self.chip[0].rtc_mode() and self.chip[1].rtc_mode()

    # ---- FLASH ----
    def flash_read(self, a):
        o = a - 0x40023C00
        f = self.flash
        if o == 0x00:
            return f['acr']
        if o == 0x0C:
            busy = self.core.flash_busy_until > self.core.ticks
            if busy:
                self.core.advance(10 * TICKS_PER_US)  # the polling quantum of the model (10 us)
            return (f['sr'] & ~(1 << 16)) | ((1 << 16) if self.core.flash_busy_until > self.core.ticks else 0)
        if o == 0x10:
            return f['cr']
        return 0

    def flash_write(self, a, v):
        o = a - 0x40023C00
        f = self.flash
        c = self.core
        if o == 0x00:
            f['acr'] = v & 0x1F07
        elif o == 0x04:
            if f['key_fault']:
                return
            if f['key'] == 0 and v == 0x45670123:
                f['key'] = 1
            elif f['key'] == 1 and v == 0xCDEF89AB:
                f['key'] = 0
                f['cr'] &= ~0x80000000
            else:
                f['key_fault'] = True  # a wrong sequence locks until reset
        elif o == 0x0C:
            f['sr'] &= ~(v & 0xF3)
        elif o == 0x10:
            if f['cr'] & 0x80000000:
                return  # locked
            if c.flash_busy_until > c.ticks:
                # RM0090: a FLASH_CR write while BSY is set stalls the bus until
                # the operation ends (no error): the core waits, then writes
                self.flash_cr_stalls = getattr(self, 'flash_cr_stalls', 0) + 1
                c.advance_to(c.flash_busy_until)
                c.run_due()
            f['cr'] = v & 0x8101037F | (v & (1 << 16))
            if v & (1 << 16) and v & 0x2:  # STRT with SER
                snb = (v >> 3) & 0xF
                if snb > 11:
                    f['sr'] |= 1 << 7
                    return
                kb = SECTOR_KB[snb]
                dur = ERASE_S[kb][1 if self.flash_max else 0]
                c.flash_busy_until = c.ticks + int(dur * TICK_HZ)
                self.flash_op = ('erase', snb)
                self.erase_log.append((c.ticks, snb, dur))
                if self.trace:
                    self.trace('erase sector %d (%.2f s)' % (snb, dur), c.ticks)

                def end():
                    self.uc.mem_write(sector_base(snb), b'\xff' * (kb * 1024))
                    self.flash_op = None
                    f['sr'] |= 1  # EOP
                    f['cr'] &= ~(1 << 16)
                c.at(c.flash_busy_until, end)
                pc = self.uc.reg_read(UC_ARM_REG_PC)
                if FLASH_BASE <= pc < FLASH_BASE + FLASH_SIZE:
                    # the next fetch is from flash: the core stalls until the erase ends
                    c.advance_to(c.flash_busy_until)

    def flash_prog(self, uc, access, addr, size, value, _):
        """A store into flash (Unicorn: write to read-only memory)."""
        f = self.flash
        c = self.core
        if f['cr'] & 0x80000000 or not (f['cr'] & 1) or c.flash_busy_until > c.ticks:
            f['sr'] |= 1 << 7  # PGSERR
            return True
        psize = 1 << ((f['cr'] >> 8) & 3)
        if size != psize:
            f['sr'] |= 1 << 6  # PGPERR
            return True
        if addr % size:
            f['sr'] |= 1 << 5  # PGAERR
            return True
        old = int.from_bytes(bytes(uc.mem_read(addr, size)), 'little')
        new = old & (value & ((1 << (8 * size)) - 1))
        self.flash_op = ('prog', addr, size, old, new)
        c.flash_busy_until = c.ticks + PROG_US * TICKS_PER_US

        def end():
            uc.mem_write(addr, new.to_bytes(size, 'little'))
            self.flash_op = None
            f['sr'] |= 1
        c.at(c.flash_busy_until, end)
        return True

    def flash_op_interrupted(self):
        op = self.flash_op
        r = random.Random(self.core.ticks)
        if op[0] == 'erase':
            snb = op[1]
            n = SECTOR_KB[snb] * 1024
            self.uc.mem_write(sector_base(snb), bytes(r.randrange(256) for _ in range(min(n, 4096))))
        else:
            _, addr, size, old, new = op
            part = old & (new | r.getrandbits(8 * size))
            self.uc.mem_write(addr, part.to_bytes(size, 'little'))
        self.flash_op = None

    # ---- IWDG ----
    def iwdg_read(self, a):
        o = a - 0x40003000
        i = self.iwdg
        return {0x04: i['pr'], 0x08: i['rlr'], 0x0C: 0}.get(o, 0)

    def iwdg_period_ticks(self):
        return (4 << min(self.iwdg['pr'], 6)) * TICK_HZ // LSI_HZ

    def iwdg_write(self, a, v):
        o = a - 0x40003000
        i = self.iwdg
        if o == 0x00:
            k = v & 0xFFFF
            if k == 0x5555:
                i['unlock'] = True
            elif k == 0xAAAA:
                i['unlock'] = False
                if i['running']:
                    self.iwdg_reload()
            elif k == 0xCCCC:
                i['running'] = True
                i['unlock'] = False
                self.iwdg_reload()
        elif o == 0x04 and i['unlock']:
            i['pr'] = v & 7
        elif o == 0x08 and i['unlock']:
            i['rlr'] = v & 0xFFF

    def iwdg_reload(self):
        c = self.core
        c.set_deadline('iwdg', c.ticks + (self.iwdg['rlr'] + 1) * self.iwdg_period_ticks(), self.iwdg_expire)

    def iwdg_expire(self):
        if self.trace:
            self.trace('watchdog expired', self.core.ticks)
        self.core.reset_request = CSR_IWDG

    # ---- bxCAN1 ----
    def can_bit_ticks(self):
        btr = self.can['btr']
        brp, ts1, ts2 = (btr & 0x3FF) + 1, ((btr >> 16) & 0xF) + 1, ((btr >> 20) & 7) + 1
        return (brp * (1 + ts1 + ts2)) * TICK_HZ // max(1, self.apb(1))

    def can_on_bus(self):
        """Normal mode with the 1 Mbit/s of the bus (0.5 % tolerance)."""
        if self.can['msr'] & 3 or self.can['boff']:
            return False
        return abs(self.can_bit_ticks() - TICKS_PER_US) <= TICKS_PER_US * 0.005

    def can_read(self, a):
        if not self.en(0x40, 25):
            return 0
        o = a - 0x40006400
        c = self.can
        if o == 0x000:
            return c['mcr']
        if o == 0x004:
            return c['msr']
        if o == 0x008:
            tsr = c['rqcp'] | c['txok']
            for m in range(3):
                if not self.mb[m]['pending']:
                    tsr |= 1 << (26 + m)
            return tsr
        if o == 0x00C:
            n = min(len(self.rxfifo), 3)
            return n | (8 if n == 3 else 0) | (16 if c['fovr'] else 0)
        if o == 0x010:
            return 0
        if o == 0x014:
            return c['ier']
        if o == 0x018:
            return (min(c['tec'], 255) << 16) | (c['rec'] << 24) | (4 if c['boff'] else 0) | \
                (2 if c['tec'] > 127 or c['rec'] > 127 else 0) | (1 if c['tec'] >= 96 else 0)
        if o == 0x01C:
            return c['btr']
        if 0x180 <= o < 0x1B0:
            m, r = (o - 0x180) // 16, (o - 0x180) % 16
            return self.mb[m][('tir', 'tdtr', 'tdlr', 'tdhr')[r // 4]]
        if 0x1B0 <= o < 0x1C0:
            if not self.rxfifo:
                return 0
            fid, data = self.rxfifo[0]
            r = o - 0x1B0
            d = bytes(data).ljust(8, b'\0')
            return [can_word(fid), len(data), struct.unpack('<I', d[:4])[0], struct.unpack('<I', d[4:])[0]][r // 4]
        if o == 0x200:
            return c['fmr']
        if o == 0x204:
            return c['fm1r']
        if o == 0x20C:
            return c['fs1r']
        if o == 0x214:
            return c['ffa1r']
        if o == 0x21C:
            return c['fa1r']
        if 0x240 <= o < 0x320:
            return c['filt'].get(o, 0)
        return 0

    def can_write(self, a, v):
        if not self.en(0x40, 25):
            return
        o = a - 0x40006400
        c = self.can
        core = self.core
        if o == 0x000:
            if v & (1 << 15):
                self.can_reset()
                return
            c['mcr'] = v & 0x100FF
            msr = c['msr']
            if v & 2:
                msr |= 2
            else:
                msr &= ~2
            if v & 1:
                msr |= 1
                c['msr'] = msr
            elif msr & 1:
                c['msr'] = msr

                def leave():  # 11 recessive bits seen
                    if not (c['mcr'] & 1):
                        c['msr'] &= ~1
                        self.can_kick()
                core.at(core.ticks + 11 * max(self.can_bit_ticks(), 1), leave)
            else:
                c['msr'] = msr
        elif o == 0x008:
            c['rqcp'] &= ~(v & 0x010101)
            c['txok'] &= ~((v & 0x010101) << 1)
            for m in range(3):
                if v & (1 << (7 + 8 * m)) and self.mb[m]['pending'] and self.tx_active != m:
                    self.mb[m]['pending'] = False  # aborted
                    c['rqcp'] |= 1 << (8 * m)
                    self.can_tx_irq()
            if not (c['rqcp'] and c['ier'] & 1):
                core.pending.discard(16 + IRQ_CAN1_TX)
        elif o == 0x00C:
            if v & 0x20 and self.rxfifo:
                self.rxfifo.pop(0)
            if v & 0x10:
                c['fovr'] = False
        elif o == 0x014:
            c['ier'] = v
        elif o == 0x01C:
            if c['msr'] & 1:
                c['btr'] = v & 0xC37F03FF
        elif 0x180 <= o < 0x1B0:
            m, r = (o - 0x180) // 16, (o - 0x180) % 16
            if self.mb[m]['pending']:
                return
            key = ('tir', 'tdtr', 'tdlr', 'tdhr')[r // 4]
            self.mb[m][key] = v
            if key == 'tir' and v & 1:
                self.req_seq += 1
                self.mb[m]['pending'] = True
                self.mb[m]['order'] = self.req_seq
                c['rqcp'] &= ~(1 << (8 * m))
                c['txok'] &= ~(2 << (8 * m))
                self.can_kick()
        elif o == 0x200:
            c['fmr'] = v
        elif c['fmr'] & 1:
            if o == 0x204:
                c['fm1r'] = v
            elif o == 0x20C:
                c['fs1r'] = v
            elif o == 0x214:
                c['ffa1r'] = v
            elif o == 0x21C:
                c['fa1r'] = v
            elif 0x240 <= o < 0x320:
                c['filt'][o] = v
        elif o == 0x21C:
            c['fa1r'] = v

    def can_tx_irq(self):
        if self.can['ier'] & 1 and self.can['rqcp']:
            self.core.set_pending(16 + IRQ_CAN1_TX)

    def can_next_mailbox(self):
        pend = [m for m in range(3) if self.mb[m]['pending']]
        if not pend:
            return None
        if self.can['mcr'] & 4:  # TXFP: request order
            return min(pend, key=lambda m: self.mb[m]['order'])
        return min(pend, key=lambda m: (can_prio(can_fid(self.mb[m]['tir'])), m))

    def can_kick(self):
        """Start the next frame on the bus when it is free."""
        core = self.core
        if self.tx_active is not None or self.bus_busy_until > core.ticks:
            return
        if not self.can_on_bus():
            return
        m = self.can_next_mailbox()
        now = core.ticks
        # foreign traffic due now wins arbitration when its identifier is lower
        if self.foreign and self.foreign[0][0] <= now and (m is None or can_prio(self.foreign[0][1]) <
                                                             can_prio(can_fid(self.mb[m]['tir']))):
            _, fid, dlc = self.foreign.pop(0)
            self.bus_busy_until = now + can_bits(fid, bytes(dlc)) * self.can_bit_ticks()
            core.at(self.bus_busy_until, self.can_kick)
            return
        if m is None:
            return
        mb = self.mb[m]
        fid = can_fid(mb['tir'])
        dlc = min(mb['tdtr'] & 0xF, 8)
        data = (struct.pack('<II', mb['tdlr'], mb['tdhr']))[:dlc]
        bt = self.can_bit_ticks()
        fault = self.bus_fault is not None and self.bus_fault[0] <= now < self.bus_fault[1]
        self.tx_active = m
        if fault:
            # a bit error: an error frame (6 + 8 delimiter bits) and the retransmission
            dur = (20 + 14) * bt
            self.bus_busy_until = now + dur

            def err():
                self.tx_active = None
                c = self.can
                c['tec'] += 8
                if c['tec'] > 255:
                    c['boff'] = True
                    self.bus_off_since = self.core.ticks
                    if self.trace:
                        self.trace('bus-off', self.core.ticks)
                    self.can_schedule_recovery()
                    return
                self.can_kick()
            core.at(self.bus_busy_until, err)
            return
        dur = can_bits(fid, data) * bt
        self.bus_busy_until = now + dur

        def sent():
            self.tx_active = None
            mb['pending'] = False
            c = self.can
            c['rqcp'] |= 1 << (8 * m)
            c['txok'] |= 2 << (8 * m)
            if c['tec'] > 0:
                c['tec'] -= 1
            self.frames_sent += 1
            self.log(self.core.ticks, fid, data)
            self.can_tx_irq()
            self.can_kick()
        core.at(self.bus_busy_until, sent)

    def can_schedule_recovery(self):
        c = self.can
        core = self.core
        start = core.ticks
        if self.bus_fault is not None and self.bus_fault[1] > start:
            start = self.bus_fault[1]
        if not (c['mcr'] & (1 << 6)):
            return  # no automatic recovery: software must re-initialise

        def recover():
            c['boff'] = False
            c['tec'] = 0
            c['rec'] = 0
            if self.trace:
                self.trace('bus-off recovered', self.core.ticks)
            self.can_kick()
        core.at(start + 128 * 11 * self.can_bit_ticks(), recover)

    def can_receive(self, fid, data):
        """A frame from the host lands in FIFO 0 when a filter bank accepts it."""
        c = self.can
        if not self.en(0x40, 25) or not self.can_on_bus():
            return
        if not self.can_filter(fid):
            return
        if len(self.rxfifo) >= 3:
            c['fovr'] = True
            return
        self.rxfifo.append((fid, bytes(data)))

    def can_filter(self, fid):
        c = self.can
        if c['fmr'] & 1:
            return False
        word = can_word(fid)
        for b in range(14):
            if not (c['fa1r'] >> b) & 1 or (c['ffa1r'] >> b) & 1:
                continue  # inactive, or to FIFO 1 (not modelled)
            if not (c['fs1r'] >> b) & 1:
                continue  # 16-bit banks: not used by this image
            r1 = c['filt'].get(0x240 + 8 * b, 0)
            r2 = c['filt'].get(0x244 + 8 * b, 0)
            if (c['fm1r'] >> b) & 1:
                if word in (r1 & ~1, r2 & ~1):
                    return True
            elif (word & r2) == (r1 & r2):
                return True
        return False

    # ---- SCS: SCB, NVIC, SysTick, DWT, DBGMCU ----
    def systick_period(self):
        return (self.systick['rvr'] & 0xFFFFFF) + 1

    def systick_arm(self):
        s = self.systick
        core = self.core
        core.set_deadline('systick', None, None)
        if s['csr'] & 1:
            period = self.systick_period() * core.tpi
            s['start'] = core.ticks

            def tick():
                s['csr'] |= 1 << 16
                if s['csr'] & 2:
                    core.set_pending(EXC_SYSTICK)
                s['start'] = core.ticks
                core.set_deadline('systick', core.ticks + period, tick)
            core.set_deadline('systick', core.ticks + period, tick)

    def scs_read(self, a):
        c = self.core
        s = self.systick
        if a == 0xE000E010:
            v = s['csr']
            s['csr'] &= ~(1 << 16)
            return v
        if a == 0xE000E014:
            return s['rvr']
        if a == 0xE000E018:
            if not s['csr'] & 1:
                return 0
            el = (c.ticks - s['start']) // c.tpi
            return max(0, self.systick_period() - 1 - el)
        if 0xE000E100 <= a < 0xE000E120:
            n = (a - 0xE000E100) * 8
            return sum(1 << i for i in range(32) if (16 + n + i) in c.enabled)
        if 0xE000E200 <= a < 0xE000E220:
            n = (a - 0xE000E200) * 8
            return sum(1 << i for i in range(32) if (16 + n + i) in c.pending)
        if 0xE000E400 <= a < 0xE000E450:
            n = a - 0xE000E400
            return sum((c.prio.get(16 + n + i, 0) & 0xFF) << (8 * i) for i in range(4))
        if a == 0xE000ED08:
            return c.vtor
        if 0xE000ED18 <= a <= 0xE000ED20:
            n = 4 + (a - 0xE000ED18)
            return sum((c.prio.get(n + i, 0) & 0xFF) << (8 * i) for i in range(4))
        if a == 0xE000ED04:
            return c.active[-1] if c.active else 0
        if a == 0xE000ED00:
            return 0x410FC241
        if a == 0xE0001004:
            if self.dwt['on']:
                return (c.cycles - self.dwt['base']) & 0xFFFFFFFF
            return self.dwt['frozen']
        if a == 0xE0001000:
            return self.dwt['ctrl']
        if a == 0xE000EDFC:
            return self.demcr
        if a == 0xE0042004:
            return self.dbg_cr
        if a == 0xE0042008:
            return self.dbg_fz
        if a == 0xE0042000:
            return 0x10076413  # DBGMCU_IDCODE: STM32F405, rev Z
        return self.scs.get(a, 0)

    def scs_write(self, a, v):
        c = self.core
        s = self.systick
        if a == 0xE000E010:
            s['csr'] = v & 7
            self.systick_arm()
        elif a == 0xE000E014:
            s['rvr'] = v & 0xFFFFFF
        elif a == 0xE000E018:
            s['csr'] &= ~(1 << 16)
            self.systick_arm()
        elif 0xE000E100 <= a < 0xE000E120:
            n = (a - 0xE000E100) * 8
            for i in range(32):
                if v >> i & 1:
                    c.enabled.add(16 + n + i)
        elif 0xE000E180 <= a < 0xE000E1A0:
            n = (a - 0xE000E180) * 8
            for i in range(32):
                if v >> i & 1:
                    c.enabled.discard(16 + n + i)
        elif 0xE000E200 <= a < 0xE000E220:
            n = (a - 0xE000E200) * 8
            for i in range(32):
                if v >> i & 1:
                    c.set_pending(16 + n + i)
        elif 0xE000E280 <= a < 0xE000E2A0:
            n = (a - 0xE000E280) * 8
            for i in range(32):
                if v >> i & 1:
                    c.pending.discard(16 + n + i)
        elif 0xE000E400 <= a < 0xE000E450:
            n = a - 0xE000E400
            for i in range(4):
                c.prio[16 + n + i] = (v >> (8 * i)) & 0xF0
        elif 0xE000ED18 <= a <= 0xE000ED20:
            n = 4 + (a - 0xE000ED18)
            for i in range(4):
                c.prio[n + i] = (v >> (8 * i)) & 0xF0
        elif a == 0xE000ED08:
            c.vtor = v & 0xFFFFFF80
        elif a == 0xE000ED04:
            if v & (1 << 26):
                c.set_pending(EXC_SYSTICK)
            if v & (1 << 25):
                c.pending.discard(EXC_SYSTICK)
        elif a == 0xE000ED0C:
            if (v >> 16) == 0x05FA and v & 4:
                c.reset_request = CSR_SFT
        elif a == 0xE0001004:
            if self.dwt['on']:
                self.dwt['base'] = c.cycles - v
            else:
                self.dwt['frozen'] = v
        elif a == 0xE0001000:
            self.dwt['ctrl'] = (self.dwt['ctrl'] & ~1) | (v & 1)
            on = bool(v & 1) and bool(self.demcr & (1 << 24))
            if on and not self.dwt['on']:
                self.dwt['base'] = c.cycles - self.dwt['frozen']
            elif not on and self.dwt['on']:
                self.dwt['frozen'] = (c.cycles - self.dwt['base']) & 0xFFFFFFFF
            self.dwt['on'] = on
        elif a == 0xE000EDFC:
            self.demcr = v
        elif a == 0xE0042004:
            self.dbg_cr = v
        elif a == 0xE0042008:
            self.dbg_fz = v
        else:
            self.scs[a] = v

    # ---- injected events ----
    def debugger_halt(self, ticks):
        """A debugger halts the core: time passes, the IWDG stops if frozen."""
        c = self.core
        if self.trace:
            self.trace('debugger halt %.1f ms (IWDG %s)' % (ticks / TICK_HZ * 1e3,
                       'frozen' if self.dbg_fz & (1 << 12) else 'running'), c.ticks)
        frozen = self.dbg_fz & (1 << 12) and self.opts.get('dbg_freeze') != 'off'
        if frozen and 'iwdg' in c.deadlines:
            c.deadlines['iwdg'] += ticks
        c.advance(ticks)

    RD = {}
    WR = {}


for _base, _r, _w in ((0x40023800, Board.rcc_read, Board.rcc_write),
                      (0x40007000, Board.pwr_read, Board.pwr_write),
                      (0x40013800, Board.syscfg_read, Board.syscfg_write),
                      (0x40013C00, Board.exti_read, Board.exti_write),
                      (0x40013000, Board.spi_read, Board.spi_write),
                      (0x40026400, Board.dma_read, Board.dma_write),
                      (0x40010000, Board.tim1_read, Board.tim1_write),
                      (0x40023C00, Board.flash_read, Board.flash_write),
                      (0x40003000, Board.iwdg_read, Board.iwdg_write),
                      (0x40006400, Board.can_read, Board.can_write)):
    Board.RD[_base] = _r
    Board.WR[_base] = _w
