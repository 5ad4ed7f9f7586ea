"""candump log lines, `(SECONDS.USEC) IFACE ID#HEXDATA`, as sins-replay reads
and writes them (docs/can.md): classic frames, 3-hex-digit identifiers or
8-hex-digit 29-bit ones (DroneCAN), the latter as EFF | id here."""
import re

from .recording import InputError

LINE = re.compile(r'^\((\d+)\.(\d{6})\) (\S+) ([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#([0-9A-Fa-f]{0,16})$')
EFF, EFF_MASK = 0x80000000, 0x1FFFFFFF


def fmt(t_us, fid, data):
    if t_us < 0:
        t_us = 0
    if fid & EFF:
        return "(%d.%06d) can0 %08X#%s" % (t_us // 1000000, t_us % 1000000, fid & EFF_MASK,
                                           bytes(data).hex().upper())
    return "(%d.%06d) can0 %03X#%s" % (t_us // 1000000, t_us % 1000000, fid, bytes(data).hex().upper())


def read(path):
    """[(t_us, id, bytes)], in file order; times must not go backwards."""
    try:
        with open(path, "r", encoding="utf-8", errors="strict") as f:
            lines = f.read().split("\n")
    except OSError as e:
        raise InputError("%s: cannot open (%s)" % (path, e.strerror))
    except UnicodeDecodeError:
        raise InputError("%s: not UTF-8 text" % path)
    out, last = [], 0
    for i, l in enumerate(lines):
        l = l.rstrip("\r")
        if not l.strip():
            continue
        m = LINE.match(l)
        if not m or len(m.group(5)) % 2:
            raise InputError("%s:%d: not a candump line '(SECONDS.USEC) IFACE ID#DATA' with a "
                             "3-digit (or 8-digit 29-bit) identifier" % (path, i + 1))
        t = int(m.group(1)) * 1000000 + int(m.group(2))
        if t < last:
            raise InputError("%s:%d: time goes backwards" % (path, i + 1))
        last = t
        fid = int(m.group(4), 16)
        if len(m.group(4)) == 8:
            if fid > EFF_MASK:
                raise InputError("%s:%d: identifier beyond 29 bits" % (path, i + 1))
            fid |= EFF
        elif fid > 0x7FF:
            raise InputError("%s:%d: identifier beyond 11 bits" % (path, i + 1))
        out.append((t, fid, bytes.fromhex(m.group(5))))
    return out
