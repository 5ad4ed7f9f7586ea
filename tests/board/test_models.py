#!/usr/bin/env python3
"""The board emulator's chip and peripheral models against the silicon
(issue 21), without an image: each check drives the model's registers as
the core would and would fail on the model's old behaviour.
  - the ICM-42688-P packet (sins_board_emu.icm42688.fifo_packet) decoded by
    this file's own reading of the datasheet's packet-4 layout: counts in
    the containers' bits 19:2 (accel) and 19:1 (gyro), the low bits zero,
    clipping at the chip's range, the invalid marker never produced;
  - reserved bits the model knows of refused (INTF_CONFIG1 0x45 clears bit
    4 of its reset value 0x91), GYRO_CONFIG_STATIC2 bit 1 = GYRO_AAF_DIS;
  - NVIC pending latched (EXTI_PR cleared: still pending; NVIC_ICPR clears);
  - SPI: mode 0 or 3 only, SCK <= 24 MHz, otherwise MISO reads 0xFF;
  - FLASH_CR written while BSY: the bus stalls until the operation ends,
    no error (RM0090).
  test_models.py SRC_ROOT   (run with the emulator's venv python)"""
import os
import random
import sys

root = sys.argv[1]
sys.path.insert(0, os.path.join(root, 'host-sim', 'board-emu'))
from sins_board_emu import icm42688  # noqa: E402
from sins_board_emu.board import Board, IRQ_EXTI4  # noqa: E402
from sins_board_emu.core import TICK_HZ  # noqa: E402

fails = 0


def check(cond, what):
    global fails
    print(('ok   ' if cond else 'FAIL ') + what)
    if not cond:
        fails += 1


# ---- an independent decoder of packet 4 (datasheet DS-000347, FIFO packet structure) ----
def s20(u):
    return u - (1 << 20) if u & (1 << 19) else u


def decode(p):
    """(header, accel containers, gyro containers, temperature word, timestamp)."""
    assert len(p) == 20
    acc = [s20((p[1 + 2 * j] << 12) | (p[2 + 2 * j] << 4) | (p[17 + j] >> 4)) for j in range(3)]
    gyr = [s20((p[7 + 2 * j] << 12) | (p[8 + 2 * j] << 4) | (p[17 + j] & 0xF)) for j in range(3)]
    t = (p[13] << 8) | p[14]
    return p[0], acc, gyr, t - 65536 if t & 0x8000 else t, (p[15] << 8) | p[16]


rng = random.Random(21)
good = bad_low = 0
cases = [([0, 0, 0], [0, 0, 0]), ([8192, -8192, 131071], [131, -131, 262143]),
         ([-131071, 1, -1], [-262143, 1, -1])]
cases += [([rng.randint(-131071, 131071) for _ in range(3)], [rng.randint(-262143, 262143) for _ in range(3)])
          for _ in range(2000)]
for a, g in cases:
    h, ca, cg, t, ts = decode(icm42688.fifo_packet(a, g, 2500, 1234))
    good += h == 0x78 and ts == 1234 and t == 0 and [c / 4 for c in ca] == a and [c / 2 for c in cg] == g
    bad_low += any(c & 3 for c in ca) or any(c & 1 for c in cg)
check(good == len(cases) and bad_low == 0,
      'fifo_packet: %d packets decode to their counts: accel = container / 4 (bits 19:2), gyro = container / 2 '
      '(bits 19:1), header 0x78, temperature and timestamp words; low bits always 0' % len(cases))
h, ca, cg, t, ts = decode(icm42688.fifo_packet([163840, -163840, 8192], [300000, -300000, 0], 3500))
check(ca == [131071 * 4, -131071 * 4, 32768] and cg == [262143 * 2, -262143 * 2, 0] and t == 1325,
      'fifo_packet: 20 g and 2290 dps clip at the chip\'s range (+-131071 x 4, +-262143 x 2), not wrapped; '
      '35 C = 1325 (132.48 LSB/C)')
h, ca, cg, t, ts = decode(icm42688.fifo_packet([-131072, -10 ** 6, 0], [-262144, -10 ** 7, 0], 2500))
check(icm42688.INVALID not in ca + cg and ca[0] == ca[1] == -131071 * 4,
      'fifo_packet: no count reaches the invalid-sample marker -524288')
check(decode(icm42688.fifo_packet([8192, 0, 0], [0, 0, 0], 2500))[1][0] == 0x08000,
      'fifo_packet: 1 g on x is container 0x08000 (32768 = 8192 x 4: 32768 LSB/g on the raw value, '
      'as ArduPilot\'s 524288 / 16)')


# ---- the chip's registers ----
def wr(c, reg, v):
    c.xfer(bytes([reg & 0x7F, v]))


def rd(c, reg):
    return c.xfer(bytes([reg | 0x80, 0]))[1]


c = icm42688.Icm42688('A')
check(rd(c, 0x4D) == 0x91, 'INTF_CONFIG1 resets to 0x91')
wr(c, 0x4D, 0x45)
check(rd(c, 0x4D) == 0x55 and c.violations == [(0, 0x4D, 0x45)],
      'INTF_CONFIG1 written 0x45 (the old driver): reserved bit 4 refused, reads back 0x55, counted')
wr(c, 0x4D, 0x55)
check(len(c.violations) == 1, 'INTF_CONFIG1 0x55 (reserved bits kept): accepted')
wr(c, 0x76, 1)
wr(c, 0x0B, 0xA2)
g_on, _ = c.aaf()
wr(c, 0x0B, 0xA1)
g_on2, _ = c.aaf()
wr(c, 0x76, 0)
check(not g_on[0] and g_on2[0], 'GYRO_CONFIG_STATIC2: bit 1 is GYRO_AAF_DIS, bit 0 GYRO_NF_DIS')


# ---- the board's peripherals, driven as the core would ----
class NoRecording:
    chip_b = False
    rows = [(0, {}, 1)]


def board():
    b = Board([], NoRecording(), {}, lambda *a: None)
    b.t0_tick = 0
    return b


b = board()
b.write(0x40023844, 1 << 14)  # RCC_APB2ENR SYSCFGEN
b.write(0x40013C00, 1 << 4)   # EXTI_IMR line 4
b.write(0x40013C08, 1 << 4)   # EXTI_RTSR line 4
exc = 16 + IRQ_EXTI4
b.exti_line(4, True)
check(exc in b.core.pending, 'NVIC: a rising edge on EXTI4 pends its interrupt')
b.write(0x40013C14, 1 << 4)   # EXTI_PR cleared
check(exc in b.core.pending and not b.read(0x40013C14) & 0x10,
      'NVIC: EXTI_PR cleared, the NVIC\'s pending bit stays latched (ARMv7-M B3.4)')
b.write(0xE000E280 + 4 * (IRQ_EXTI4 // 32), 1 << (IRQ_EXTI4 % 32))
check(exc not in b.core.pending, 'NVIC: NVIC_ICPR clears it')


def spi_board():
    b = board()
    b.write(0x40023800, (1 << 16) | (1 << 24))  # RCC_CR HSEON, PLLON
    b.write(0x40023804, 8 | (336 << 6) | (1 << 22) | (7 << 24))  # PLL 168 MHz from HSE
    b.write(0x40023808, (5 << 10) | (4 << 13) | 2)  # APB1 /4, APB2 /2, SW = PLL
    b.write(0x40023830, 1)         # GPIOAEN
    b.write(0x40023844, 1 << 12)   # SPI1EN
    b.write(0x40020000, (2 << 10) | (2 << 12) | (2 << 14) | (1 << 8))  # PA5-7 AF, PA4 out
    b.write(0x40020020, (5 << 20) | (5 << 24) | (5 << 28))  # AF5
    return b


def whoami(b, cr1):
    b.write(0x40013000, cr1)
    b.write(0x40020018, 1 << (4 + 16))  # CS A low
    b.write(0x4001300C, 0xF5)
    b.read(0x4001300C)
    b.write(0x4001300C, 0)
    v = b.read(0x4001300C)
    b.write(0x40020018, 1 << 4)
    return v


MSTR_SSM = 0x344
b = spi_board()
check(b.apb(2) == 84_000_000, 'SPI: APB2 at 84 MHz')
check(whoami(b, MSTR_SSM | 3 | (1 << 3)) == 0x47 and not b.violations, 'SPI: mode 3 at 21 MHz: WHO_AM_I 0x47')
check(whoami(b, MSTR_SSM | 0 | (1 << 3)) == 0x47 and not b.violations, 'SPI: mode 0 at 21 MHz: WHO_AM_I 0x47')
check(whoami(b, MSTR_SSM | 1 | (1 << 3)) == 0xFF and b.violations,
      'SPI: mode 1 (CPHA 1, CPOL 0): the chip does not answer (0xFF), reported: %s'
      % (b.violations[-1][1] if b.violations else '-'))
b = spi_board()
check(whoami(b, MSTR_SSM | 3 | (0 << 3)) == 0xFF and b.violations and 'SCK 42.0 MHz' in b.violations[-1][1][0],
      'SPI: SCK 42 MHz (BR /2) above the chip\'s 24 MHz: no answer, reported')

b = board()
b.write(0x40023C04, 0x45670123)  # FLASH_KEYR
b.write(0x40023C04, 0xCDEF89AB)
b.write(0x40023C10, (2 << 8) | 2 | (11 << 3) | (1 << 16))  # x32, SER, sector 11, STRT
busy_until = b.core.flash_busy_until
t0 = b.core.ticks
b.write(0x40023C10, 2 << 8)  # FLASH_CR written while BSY
sr = b.read(0x40023C0C)
check(busy_until - t0 > TICK_HZ // 2 and b.core.ticks >= busy_until and not sr & (1 << 7) and
      getattr(b, 'flash_cr_stalls', 0) == 1 and b.flash['cr'] == 2 << 8,
      'FLASH_CR written during a %.2f s erase: the core stalls to its end, no PGSERR, the write lands (RM0090)'
      % ((busy_until - t0) / TICK_HZ))

print('%d failed' % fails)
sys.exit(1 if fails else 0)
