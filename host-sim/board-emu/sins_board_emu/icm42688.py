"""ICM-42688-P register model (datasheet DS-000347 rev 1.8), host-agnostic.

One chip on a byte-wise SPI bus: cs(False/True) frames a transaction; each
byte() exchanges one byte (the first of a transaction is the address, bit 7
set for a read; reads auto-increment, except at FIFO_DATA, which pops the
FIFO). Banks 0-4 with the reset values the driver relies on; soft reset
(DEVICE_CONFIG bit 0) restores them and sets RESET_DONE; INT_STATUS clears
on read. The owner calls sample() at each output-data instant with the
native counts (accel 8192 LSB/g, gyro 131 LSB/dps: shared INTERFACES.md
section 8) and the temperature: a FIFO packet is queued when the sensors
are on and the FIFO enabled, and data_ready() tells whether INT1 pulses
(UI_DRDY routed to INT1, push-pull, active high).

The packet is what the silicon sends (fifo_packet below, docs/board.md
"Chip facts"): packet 4 of 20 bytes, whose 20-bit containers hold 18 bits
of accel (bits 19:2, bits 1:0 zero) and 19 bits of gyro (bits 19:1, bit 0
zero), the counts clipped to the chip's range (+-16 g, +-2000 dps). Reserved
bits the model knows of keep their reset value: a write that would change
them is refused (the bits stay, the write is counted in violations), so a
driver that clears them reads back another value.

No time of its own: the host (the board emulator, or a spidev front end)
drives it. Faults for tests: whoami (a wrong WHO_AM_I), all_ones (MISO stuck
high), powered (False: the chip does not answer, MISO reads 0xFF).

Two ways in: byte() one byte at a time (the board emulator's SPI1 and DMA),
or stream()/xfer() a whole transfer at once (the spidev front end,
tests/vm/spi-model), which gives exactly what byte() would, faster.
FIFO_LOST_PKT0/1 (0x6C/0x6D, low byte first) count the packets lost to a
full FIFO since the last reset or FIFO flush, saturating at 0xFFFF.
"""

BANK0_RESET = {
    0x11: 0x00,  # DEVICE_CONFIG
    0x13: 0x05,  # DRIVE_CONFIG
    0x14: 0x00,  # INT_CONFIG
    0x16: 0x00,  # FIFO_CONFIG: bypass
    0x4B: 0x00,  # SIGNAL_PATH_RESET
    0x4C: 0x30,  # INTF_CONFIG0
    0x4D: 0x91,  # INTF_CONFIG1: AFSR 10 (on), CLKSEL 01
    0x4E: 0x00,  # PWR_MGMT0: sensors off
    0x4F: 0x06,  # GYRO_CONFIG0
    0x50: 0x06,  # ACCEL_CONFIG0
    0x51: 0x16,  # GYRO_CONFIG1
    0x52: 0x11,  # GYRO_ACCEL_CONFIG0
    0x53: 0x0D,  # ACCEL_CONFIG1
    0x5F: 0x00,  # FIFO_CONFIG1
    0x60: 0x00,
    0x61: 0x00,
    0x63: 0x00,  # INT_CONFIG0
    0x64: 0x10,  # INT_CONFIG1: INT_ASYNC_RESET 1
    0x65: 0x10,  # INT_SOURCE0: RESET_DONE_INT1_EN
    0x76: 0x00,  # REG_BANK_SEL
}
BANK1_RESET = {0x0B: 0xA0, 0x0C: 0x0D, 0x0D: 0xAA, 0x0E: 0x80, 0x7B: 0x00}
BANK2_RESET = {0x03: 0x30, 0x04: 0x40, 0x05: 0x62}

WHO_AM_I = 0x75
INT_STATUS = 0x2D
FIFO_COUNTH = 0x2E
FIFO_COUNTL = 0x2F
FIFO_DATA = 0x30
FIFO_LOST_PKT0 = 0x6C
FIFO_LOST_PKT1 = 0x6D
REG_BANK_SEL = 0x76
FIFO_BYTES = 2048
PKT4 = 20
READ_ONLY = {WHO_AM_I, INT_STATUS, FIFO_COUNTH, FIFO_COUNTL, FIFO_DATA, FIFO_LOST_PKT0, FIFO_LOST_PKT1}
SIGNAL_PATH_RESET = 0x4B
ABORT_AND_RESET = 0x08
PWR_MGMT0 = 0x4E

# Reserved bits with the value they must keep: (bank, register) -> (mask, value).
# From the reset values (datasheet register map, rev 1.8) and the named bits
# of PX4's register map; a driver must write them back as read.
RESERVED = {
    (0, 0x4C): (0x0C, 0x00),  # INTF_CONFIG0 bits 3:2
    (0, 0x4D): (0x30, 0x10),  # INTF_CONFIG1 bits 5:4 (reset 0x91: bit 4 set)
    (0, 0x4E): (0xC0, 0x00),  # PWR_MGMT0 bits 7:6
    (0, 0x64): (0x8F, 0x00),  # INT_CONFIG1 bits 7, 3:0
    (1, 0x0B): (0xFC, 0xA0),  # GYRO_CONFIG_STATIC2 bits 7:2 (reset 0xA0)
    (1, 0x7B): (0xF9, 0x00),  # INTF_CONFIG5 bits 7:3, 0
    (2, 0x03): (0x80, 0x00),  # ACCEL_CONFIG_STATIC2 bit 7
}

# The chip's data range in native counts: 18-bit accel, 19-bit gyro, clipped
# symmetric (the container value -524288 is the invalid-sample marker).
ACCEL_FS = 131071
GYRO_FS = 262143
ACCEL_SHIFT = 2
GYRO_SHIFT = 1
INVALID = -524288


def clip(v, fs):
    return fs if v > fs else (-fs if v < -fs else int(v))


def container(count, fs, shift):
    """The 20-bit two's complement container of a native count (clipped)."""
    return (clip(count, fs) << shift) & 0xFFFFF


def fifo_packet(accel_counts, gyro_counts, temp_cdeg, tmst=0):
    """Packet 4 (20 bytes) as the chip emits it for these native counts
    (three ints each: accel 8192 LSB/g, gyro 131 LSB/dps) and temperature
    (centi-degrees C): header 0x78, accel x, y, z bits 19:12 and 11:4, gyro
    likewise, temperature 16 bit, timestamp 16 bit, then per axis accel
    bits 3:0 in the high nibble and gyro bits 3:0 in the low nibble; the
    counts shifted into the container (accel bits 19:2, gyro bits 19:1),
    the low bits zero, clipped at +-131071 / +-262143 (shared INTERFACES.md
    section 8)."""
    t = temp_raw(temp_cdeg) & 0xFFFF
    ua = [container(v, ACCEL_FS, ACCEL_SHIFT) for v in accel_counts]
    ug = [container(v, GYRO_FS, GYRO_SHIFT) for v in gyro_counts]
    out = bytearray([0x78])
    for u in ua + ug:
        out += bytes([(u >> 12) & 0xFF, (u >> 4) & 0xFF])
    out += bytes([t >> 8, t & 0xFF, (tmst >> 8) & 0xFF, tmst & 0xFF])
    for a, g in zip(ua, ug):
        out.append(((a & 0xF) << 4) | (g & 0xF))
    return bytes(out)


def temp_raw(cdeg):
    """The FIFO temperature word of a temperature in centi-degrees."""
    v = int(round((cdeg / 100.0 - 25.0) * 132.48))
    return max(-32768, min(32767, v))


class Icm42688:
    def __init__(self, name, whoami=0x47):
        self.name = name
        self.whoami_value = whoami
        self.all_ones = False
        self.powered = True
        self.packets = 0      # packets queued in all
        self.overflows = 0    # packets lost to a full FIFO
        self.resets = 0
        self.violations = []  # (bank, register, value written): reserved bits it would have changed
        self.starts = 0       # signal-path starts (sensors on, ABORT_AND_RESET)
        self.on_start = None  # callback(chip) at each start: the board times the sampling phase
        self.reset()

    # ---- state ----
    def reset(self):
        self.banks = [dict(BANK0_RESET), dict(BANK1_RESET), dict(BANK2_RESET), {}, {}]
        self.int_status = 0x10  # RESET_DONE
        self.fifo = bytearray()
        self.lost = 0  # FIFO_LOST_PKT
        self.in_xfer = False
        self.addr = None
        self.read = False
        self.tmst = 0
        self.resets += 1

    def reg(self, addr, bank=0):
        return self.banks[bank].get(addr, 0)

    def bank(self):
        return self.banks[0].get(REG_BANK_SEL, 0) & 7

    # ---- configuration as the data path sees it ----
    def sensors_on(self):
        p = self.reg(0x4E)
        return (p & 0x03) == 0x03 and (p & 0x0C) == 0x0C  # accel LN, gyro LN

    def fifo_on(self):
        return (self.reg(0x16) >> 6) != 0 and (self.reg(0x5F) & 0x03) == 0x03

    def hires(self):
        return (self.reg(0x5F) & 0x10) != 0

    def rtc_mode(self):
        """RTC mode with pin 9 as CLKIN: the chip samples on the CLKIN clock."""
        return (self.reg(0x4D) & 0x04) != 0 and ((self.reg(0x7B, 1) >> 1) & 3) == 2

    def afsr_off(self):
        return (self.reg(0x4D) >> 6) == 1

    def aaf(self):
        """(gyro enabled, delt, deltsqr, bitshift), (accel ...). GYRO_CONFIG_STATIC2
        bit 1 is GYRO_AAF_DIS, bit 0 GYRO_NF_DIS (PX4's register map)."""
        g = ((self.reg(0x0B, 1) & 2) == 0, self.reg(0x0C, 1) & 0x3F,
             self.reg(0x0D, 1) | ((self.reg(0x0E, 1) & 0x0F) << 8), self.reg(0x0E, 1) >> 4)
        a = ((self.reg(0x03, 2) & 1) == 0, (self.reg(0x03, 2) >> 1) & 0x3F,
             self.reg(0x04, 2) | ((self.reg(0x05, 2) & 0x0F) << 8), self.reg(0x05, 2) >> 4)
        return g, a

    def drdy_on_int1(self):
        """INT1 gives a rising edge on data ready: routed, push-pull, active high."""
        return (self.reg(0x65) & 0x08) != 0 and (self.reg(0x14) & 0x03) == 0x03

    def odr_1khz(self):
        return (self.reg(0x4F) & 0x0F) == 6 and (self.reg(0x50) & 0x0F) == 6

    # ---- data ----
    def sample(self, accel, gyro, temp_cdeg, dt_us=1000):
        """One output-data instant. Returns True when INT1 pulses."""
        if not self.powered or not self.sensors_on():
            return False
        self.tmst = (self.tmst + dt_us) & 0xFFFF
        self.int_status |= 0x08  # DATA_RDY
        if self.fifo_on():
            pkt = self.packet(accel, gyro, temp_cdeg)
            if len(self.fifo) + len(pkt) > FIFO_BYTES:
                if (self.reg(0x16) >> 6) == 1:      # stream: the oldest packet goes
                    del self.fifo[:len(pkt)]
                else:                               # stop on full: the new one is lost
                    pkt = b''
                self.overflows += 1
                self.lost = min(self.lost + 1, 0xFFFF)
                self.int_status |= 0x02             # FIFO_FULL
            self.fifo += pkt
            self.packets += 1
        return self.drdy_on_int1()

    def packet(self, accel, gyro, temp_cdeg):
        if self.hires():
            return fifo_packet(accel, gyro, temp_cdeg, self.tmst)
        # packet 3: 16-bit data (the container's bits 19:4), 8-bit temperature
        out = bytearray([0x68])
        u20 = [container(v, ACCEL_FS, ACCEL_SHIFT) for v in accel] + \
              [container(v, GYRO_FS, GYRO_SHIFT) for v in gyro]
        for u in u20:
            out += bytes([(u >> 12) & 0xFF, (u >> 4) & 0xFF])
        out.append(max(-128, min(127, int(round((temp_cdeg / 100.0 - 25.0) * 2.07)))) & 0xFF)
        out += bytes([self.tmst >> 8, self.tmst & 0xFF])
        return bytes(out)

    # ---- SPI ----
    def cs(self, active):
        if active:
            self.in_xfer = True
            self.addr = None
        else:
            self.in_xfer = False

    def byte(self, b):
        if not self.powered or self.all_ones:
            return 0xFF
        if not self.in_xfer:
            return 0xFF
        if self.addr is None:
            self.read = (b & 0x80) != 0
            self.addr = b & 0x7F
            return 0x00
        a = self.addr
        bank = self.bank()
        if self.read:
            v = self.read_reg(a, bank)
            if not (bank == 0 and a == FIFO_DATA):
                self.addr = (a + 1) & 0x7F
            return v
        self.write_reg(a, bank, b)
        self.addr = (a + 1) & 0x7F
        return 0x00

    def stream(self, tx):
        """The bytes clocked out while tx is clocked in, inside a transaction
        (chip select already active): what byte() gives one at a time, with
        a read at FIFO_DATA popping the FIFO in one slice."""
        n = len(tx)
        if not self.powered or self.all_ones or not self.in_xfer:
            return b'\xff' * n
        out = bytearray(n)
        i = 0
        while i < n:
            if self.read and self.addr == FIFO_DATA and self.bank() == 0:
                take = self.fifo[:n - i]
                del self.fifo[:n - i]
                out[i:i + len(take)] = take
                out[i + len(take):] = b'\x80' * (n - i - len(take))  # HEADER_MSG: empty
                break
            out[i] = self.byte(tx[i])
            i += 1
        return bytes(out)

    def xfer(self, tx):
        """One whole transaction: chip select active for the length of tx."""
        self.cs(True)
        rx = self.stream(tx)
        self.cs(False)
        return rx

    def read_reg(self, a, bank):
        if a == REG_BANK_SEL:
            return self.banks[0].get(REG_BANK_SEL, 0)
        if bank == 0:
            if a == WHO_AM_I:
                return self.whoami_value
            if a == INT_STATUS:
                v = self.int_status
                self.int_status = 0
                return v
            if a == FIFO_COUNTH:
                return (len(self.fifo) >> 8) & 0xFF
            if a == FIFO_COUNTL:
                return len(self.fifo) & 0xFF
            if a == FIFO_LOST_PKT0:
                return self.lost & 0xFF
            if a == FIFO_LOST_PKT1:
                return (self.lost >> 8) & 0xFF
            if a == FIFO_DATA:
                if not self.fifo:
                    return 0x80  # HEADER_MSG: empty
                v = self.fifo[0]
                del self.fifo[0]
                return v
        return self.banks[bank].get(a, 0)

    def write_reg(self, a, bank, v):
        if a == REG_BANK_SEL:
            self.banks[0][REG_BANK_SEL] = v & 7
            return
        if bank == 0 and a in READ_ONLY:
            return
        if bank == 0 and a == 0x11 and (v & 1):
            self.reset()  # soft reset: every register to its default, RESET_DONE
            return
        if bank == 0 and a == SIGNAL_PATH_RESET:
            if v & 0x02:
                self.fifo = bytearray()  # FIFO_FLUSH
                self.lost = 0
            if v & ABORT_AND_RESET and self.sensors_on():
                self.started()  # the signal path restarts: a new sampling phase
            return
        if bank == 0 and a == 0x16 and (v >> 6) == 0:
            self.fifo = bytearray()
            self.lost = 0
        r = RESERVED.get((bank, a))
        if r is not None and (v & r[0]) != r[1]:
            self.violations.append((bank, a, v & 0xFF))
            v = (v & ~r[0]) | r[1]  # refused: the reserved bits keep their value
        was_on = self.sensors_on()
        self.banks[bank][a] = v & 0xFF
        if bank == 0 and a == PWR_MGMT0 and self.sensors_on() and not was_on:
            self.started()

    def started(self):
        self.starts += 1
        if self.on_start is not None:
            self.on_start(self)
