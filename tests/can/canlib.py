"""Test-side helpers: a minimal DBC parser (BO_/SG_ lines, Intel byte order
only, which is all docs/can/sins.dbc uses), CRC-8 SAE J1850, candump logs.
Deliberately independent of the C code: the tests compare the two."""
import re

BO_RE = re.compile(r'^BO_ (\d+) (\w+): (\d+) (\w+)\s*$')
SG_RE = re.compile(r'^\s+SG_ (\w+) : (\d+)\|(\d+)@([01])([+-]) \(([^,]+),([^)]+)\) '
                   r'\[([^|]+)\|([^\]]+)\] "([^"]*)" (.*)$')


class Signal:
    def __init__(self, m):
        self.name = m[1]
        self.start, self.length = int(m[2]), int(m[3])
        if m[4] != '1':
            raise ValueError('only Intel byte order is supported: ' + self.name)
        self.signed = m[5] == '-'
        self.factor, self.offset = float(m[6]), float(m[7])
        self.min, self.max = float(m[8]), float(m[9])
        self.unit = m[10]

    def raw(self, data):
        w = int.from_bytes(bytes(data).ljust(8, b'\0'), 'little')
        v = (w >> self.start) & ((1 << self.length) - 1)
        if self.signed and v >> (self.length - 1):
            v -= 1 << self.length
        return v

    def phys(self, data):
        return self.raw(data) * self.factor + self.offset

    def put(self, w, raw):
        mask = (1 << self.length) - 1
        return (w & ~(mask << self.start)) | ((raw & mask) << self.start)


class Message:
    def __init__(self, m):
        self.id, self.name, self.dlc, self.sender = int(m[1]), m[2], int(m[3]), m[4]
        self.signals = {}

    def decode(self, data):
        return {n: s.raw(data) for n, s in self.signals.items()}

    def phys(self, data):
        return {n: s.phys(data) for n, s in self.signals.items()}

    def encode(self, **raw):
        w = 0
        for n, v in raw.items():
            w = self.signals[n].put(w, v)
        return bytearray(w.to_bytes(8, 'little'))


def load_dbc(path):
    msgs = {}
    cur = None
    for line in open(path):
        m = BO_RE.match(line)
        if m:
            cur = Message(m)
            msgs[cur.name] = cur
            continue
        m = SG_RE.match(line)
        if m:
            if cur is None:
                raise ValueError('SG_ before BO_')
            cur.signals[m[1]] = Signal(m)
        elif not line.strip():
            cur = None
    return msgs


def crc8_j1850(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frame_crc(can_id, data):
    return crc8_j1850(bytes([can_id & 0xFF, (can_id >> 8) & 0x07]) + bytes(data[:7]))


def read_candump(path):
    out = []
    pat = re.compile(r'^\((\d+)\.(\d{6})\) (\S+) ([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#([0-9A-Fa-f]*)$')
    for n, line in enumerate(open(path), 1):
        m = pat.match(line.rstrip('\n'))
        if not m:
            raise ValueError('%s:%d: not a candump line: %r' % (path, n, line))
        cid = int(m[4], 16) | (EFF if len(m[4]) == 8 else 0)
        out.append((int(m[1]) * 1000000 + int(m[2]), cid, bytes.fromhex(m[5])))
    return out


EFF = 0x80000000  # a 29-bit identifier (8 hex digits in the log), as SINS_CAN_EFF


def candump_line(t_us, can_id, data):
    if can_id & EFF:
        return '(%d.%06d) can0 %08X#%s\n' % (t_us // 1000000, t_us % 1000000, can_id & 0x1FFFFFFF,
                                             bytes(data).hex().upper())
    return '(%d.%06d) can0 %03X#%s\n' % (t_us // 1000000, t_us % 1000000, can_id,
                                         bytes(data).hex().upper())


def nonce_mix(k):
    """The deterministic unlock nonce of the k-th UNLOCK since start-up
    (firmware upload_nonce_mix, the default hal_nonce of the simulation and
    the emulated Cortex-M): MurmurHash3's finaliser of k ^ 0x5EC0DE01, never 0."""
    h = (k ^ 0x5EC0DE01) & 0xFFFFFFFF
    h ^= h >> 16
    h = (h * 0x85EBCA6B) & 0xFFFFFFFF
    h ^= h >> 13
    h = (h * 0xC2B2AE35) & 0xFFFFFFFF
    h ^= h >> 16
    return h or 1


class Checks:
    """A test script's checks: check(cond, what) prints ok/FAIL and counts
    the failures; finish() prints the count and exits 1 on any."""

    def __init__(self):
        self.fails = 0

    def __call__(self, cond, what):
        print(('ok   ' if cond else 'FAIL ') + what, flush=True)
        if not cond:
            self.fails += 1
        return cond

    def finish(self):
        import sys
        print('%d failed' % self.fails)
        sys.exit(1 if self.fails else 0)

