#!/usr/bin/python3 -I
"""sins-can: host client of a sins-imu board over SocketCAN (python-can).

  sins-can calibrate --can IFACE [--base ID] [--yes] [--script]
  sins-can monitor   --can IFACE [--base ID] [--count N] [--timeout S]
  sins-can read-cal  --can IFACE [--base ID] [-o CAL.json]
  sins-can config    --can IFACE [--base ID] [--proto sins|dronecan] [--decim N | --rate HZ] [--node-id N]
                     (the output configuration: set, or read without options)
  sins-can upload    CAL.json --can IFACE [--base ID]
                     (a host-computed calibration into the board's store and in force)
  sins-can decode    --dbc FILE [LOG]     (candump -L log through the DBC)
  sins-can record    (--can IFACE [--decim N] | --log CANDUMP.log) -o REC.csv [--seconds S] [--g G]
                     (the raw stream, CMD RAW, as a recording v1 for sins-calib)

calibrate asks for the six poses, then for more turns onto other faces
until the board has the nine its gyro fit needs ('skip' keeps nominal
gyro axes), and reports what COMPUTE did with the gyros (EV_GYRO).
COMPUTE, COMMIT and UPLOAD are unlocked first (UNLOCK: the board's nonce
is echoed in the command, docs/can.md); the board refuses them while it
moves.

The frames are described by docs/can/sins.dbc; this tool carries its own
small DBC reader (BO_ / SG_ lines, Intel and Motorola byte order, signed,
factor and offset) since cantools is not in Debian 12. Exit status 0, 1 for
a refused calibration or a board that does not answer, 2 for bad usage or
bad input. Errors on stderr: "FILE:LINE: reason" for a position in a file,
"FILE: reason" for the whole file (cannot open, empty, not text), usage
errors with the program's name; never a traceback.
"""
import argparse
import json
import math
import os
import re
import struct
import subprocess
import sys
import time
import zlib

DBC_DEFAULT = os.environ.get("SINS_DBC", "@SINS_DBC@")
VERSION = "@PROJECT_VERSION@"  # CMakeLists.txt's project()
# the one serialiser of the store's payload: the firmware's, in sins-cal2store --upload
CAL2STORE = os.environ.get("SINS_CAL2STORE", "@SINS_CAL2STORE@")
BASE_DEFAULT = 0x100
DBC_BASE = 0x100  # the DBC lists the identifiers at the default base

# Offsets from the base identifier (docs/can.md).
OFF_CMD, OFF_REPLY, OFF_STATUS = 0x10, 0x11, 0x04
OFF_UPLOAD = 0x15  # upload data frames, host -> board
CMD = {"enter": 1, "capture": 2, "compute": 3, "commit": 4, "abort": 5, "status": 6, "read_cal": 7,
       "config": 8, "unlock": 9, "upload": 10, "raw": 11}
EV_PROGRESS, EV_POSE, EV_UPLOAD, EV_GYRO = 0x40, 0x41, 0x42, 0x43
ERR_MOVING, ERR_REPEATED, ERR_TILTED, ERR_INCOMPLETE, ERR_CALCHECK = 2, 3, 4, 6, 8
ERR_LOCKED, ERR_UPLOAD = 14, 15
TURNS_MIN = 9  # the board's gyro fit needs nine turns (CALMODE_TURNS_MIN); the six poses give five
UPLOAD_BEGIN, UPLOAD_END, UPLOAD_CHUNK = 0, 1, 5
LOCKED_WHY = {1: "no nonce in the command", 2: "not the nonce the board issued",
              3: "the nonce is stale (older than 5 s)", 4: "the nonce was superseded by a newer UNLOCK",
              5: "the nonce was used already (a replay)"}
# the admission's codes (firmware sins_types.h, SINS_ECAL_*): an upload's CALCHECK aux
CAL_WHY = {10: "NaN or infinity", 11: "a row of K or Kp is not a unit vector", 12: "K is singular",
           13: "K is ill-conditioned", 14: "a scale is out of range of nominal",
           15: "K0 differs from Kp K^-1", 16: "a bias is at or beyond full scale",
           17: "a sensor position is out of range", 18: "a noise figure is out of range",
           19: "coefficients do not fit the fixed-point formats", 20: "g out of range",
           22: "the thermal model is out of range",
           23: "the gyro g-sensitivity is beyond 0.01 rad/s per m/s^2"}
UPLOAD_WHY = {1: "the image is truncated (length)", 2: "the image's CRC-32 is wrong",
              3: "a chunk arrived out of order (frames lost)", 4: "the session timed out on the board",
              5: "another command interrupted the session", 6: "a data frame was malformed"}
ERR_TEXT = {
    0: "ok",
    1: "command not allowed in this state",
    2: "the board moved while averaging: hold it still",
    3: "this pose was already captured: turn the board to another face",
    4: "no axis is vertical: put the board flat on one face",
    5: "the board never became still in time",
    6: "not all six poses are captured yet",
    7: "the |a| = g check (eq. 9) fails in a pose",
    8: "the result fails the calibration checks",
    9: "writing the calibration to storage failed",
    10: "no calibration is stored",
    11: "a capture is already running",
    12: "refused: the bus load of that configuration would exceed 50 % of 1 Mbit/s",
    13: "refused: that decimation or rate is not possible at this sample rate",
    14: "locked: the command needs the nonce of a fresh UNLOCK",
    15: "the upload was refused",
}
PROTO = {"sins": 0, "dronecan": 1}
POSES = ["+X up", "-X up (X down)", "+Y up", "-Y up (Y down)", "+Z up", "-Z up (Z down)"]
CAL_PAGES = 47


# ---------------------------------------------------------------- DBC ----

class DbcError(Exception):
    pass


class Signal:
    def __init__(self, name, start, length, little, signed, factor, offset, unit):
        self.name, self.start, self.length = name, start, length
        self.little, self.signed = little, signed
        self.factor, self.offset, self.unit = factor, offset, unit

    def raw(self, data):
        """The raw integer of this signal in the frame's bytes."""
        if self.little:
            word = int.from_bytes(bytes(data).ljust(8, b"\0"), "little")
            v = (word >> self.start) & ((1 << self.length) - 1)
        else:
            # Motorola: start is the MSB in the DBC's sawtooth numbering.
            word = int.from_bytes(bytes(data).ljust(8, b"\0"), "big")
            byte, bit = divmod(self.start, 8)
            msb = byte * 8 + (7 - bit)          # index from the first bit on the wire
            lsb = msb + self.length - 1
            if lsb > 63:
                raise DbcError("signal %s runs past the frame" % self.name)
            v = (word >> (63 - lsb)) & ((1 << self.length) - 1)
        if self.signed and v >= 1 << (self.length - 1):
            v -= 1 << self.length
        return v

    def decode(self, data):
        return self.raw(data) * self.factor + self.offset

    def encode_raw(self, v, word_le):
        """Put raw value v into a little-endian 64-bit word (Intel only)."""
        if not self.little:
            raise DbcError("encoding Motorola signals is not supported")
        m = (1 << self.length) - 1
        return (word_le & ~(m << self.start)) | ((int(v) & m) << self.start)


class Message:
    def __init__(self, frame_id, name, dlc):
        self.frame_id, self.name, self.dlc = frame_id, name, dlc
        self.signals = []

    def decode(self, data):
        return {s.name: s.decode(data) for s in self.signals}

    def signal(self, name):
        for s in self.signals:
            if s.name == name:
                return s
        raise DbcError("%s has no signal %s" % (self.name, name))


_BO = re.compile(r"^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)")
_SG = re.compile(r"^SG_\s+(\w+)\s*(?:(M|m\d+)\s*)?:\s*(\d+)\|(\d+)@([01])([+-])\s*"
                 r"\(\s*([-+0-9.eE]+)\s*,\s*([-+0-9.eE]+)\s*\)\s*"
                 r"\[\s*([-+0-9.eE]+)\s*\|\s*([-+0-9.eE]+)\s*\]\s*\"([^\"]*)\"")


def parse_dbc(text, path="<dbc>"):
    """Messages of a DBC text, by frame id. Raises DbcError('PATH:LINE: reason')."""
    msgs = {}
    cur = None
    for n, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if s.startswith("BO_ "):
            m = _BO.match(s)
            if not m:
                raise DbcError("%s:%d: malformed BO_ line" % (path, n))
            fid = int(m.group(1))
            if fid & 0x80000000:
                fid &= 0x1FFFFFFF  # extended-id marker
            cur = Message(fid, m.group(2), int(m.group(3)))
            if cur.dlc > 8:
                raise DbcError("%s:%d: DLC %d of %s is not classic CAN" % (path, n, cur.dlc, cur.name))
            msgs[fid] = cur
        elif s.startswith("SG_ "):
            m = _SG.match(s)
            if not m or cur is None:
                raise DbcError("%s:%d: malformed SG_ line" % (path, n))
            start, length = int(m.group(3)), int(m.group(4))
            try:
                factor, offset = float(m.group(7)), float(m.group(8))
            except ValueError:
                raise DbcError("%s:%d: factor or offset of %s is not a number" % (path, n, m.group(1))) from None
            sig = Signal(m.group(1), start, length, m.group(5) == "1", m.group(6) == "-",
                         factor, offset, m.group(11))
            byte, bit = divmod(start, 8)
            end = start + length if sig.little else byte * 8 + (7 - bit) + length  # Motorola: from the MSB on the wire
            if length < 1 or length > 64 or end > 8 * cur.dlc:
                raise DbcError("%s:%d: signal %s does not fit in %s" % (path, n, sig.name, cur.name))
            cur.signals.append(sig)
        elif s:
            cur = None  # any other keyword ends the message's signal list
    return msgs


class FileError(Exception):
    """A bad input file: the message is 'FILE:LINE: reason' or 'FILE: reason'."""


def read_text(path, what):
    """The lines of a UTF-8 text file ("-": standard input); what names what
    it should hold ('candump -L lines', ...). FileError when it cannot be
    read, is empty, or is not UTF-8 (with the line)."""
    try:
        if path == "-":
            data = sys.stdin.buffer.read()
        else:
            with open(path, "rb") as f:
                data = f.read()
    except OSError as e:
        raise FileError("%s: cannot open: %s" % (path, e.strerror or e)) from e
    if not data.strip():
        raise FileError("%s: empty file: no %s" % (path, what))
    lines = data.split(b"\n")
    for n, raw in enumerate(lines, 1):
        try:
            raw.decode("utf-8")
        except UnicodeDecodeError as e:
            raise FileError("%s:%d: not UTF-8 text (byte %d of the line)" % (path, n, e.start + 1)) from e
    if lines[-1] == b"":
        lines.pop()  # nothing after the last line end
    return [raw.decode("utf-8") for raw in lines]


def load_dbc(path):
    msgs = parse_dbc("\n".join(read_text(path, "BO_ / SG_ lines")), path)
    if not msgs:
        raise DbcError("%s: no BO_ message in the file" % path)
    return msgs


# --------------------------------------------------------- frames ----

def crc8(data):
    """CRC-8 SAE J1850: poly 0x1D, init 0xFF, xor-out 0xFF."""
    c = 0xFF
    for b in data:
        c ^= b
        for _ in range(8):
            c = ((c << 1) ^ 0x1D) & 0xFF if c & 0x80 else (c << 1) & 0xFF
    return c ^ 0xFF


def frame_crc(fid, data):
    return crc8(bytes([fid & 0xFF, (fid >> 8) & 0xFF]) + bytes(data[:7]))


def crc_ok(fid, data):
    return len(data) == 8 and frame_crc(fid, data) == data[7]


def counter_of(fid, data, base):
    """The 4-bit rolling counter: byte 6 high nibble (outputs), byte 1 (CMD, REPLY)."""
    off = fid - base
    return (data[1] >> 4) if off in (OFF_CMD, OFF_REPLY) else (data[6] >> 4)


def parse_candump_line(line):
    """(time, iface, id, data) of a `candump -L` line, or None."""
    m = re.match(r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]+)#((?:[0-9A-Fa-f]{2})*)\s*$", line.strip())
    if not m:
        return None
    return float(m.group(1)), m.group(2), int(m.group(3), 16), bytes.fromhex(m.group(4))


def describe(msgs, fid, data, base):
    """One line: name, signals in their units, counter, CRC check."""
    m = msgs.get(fid - base + DBC_BASE)
    if m is None:
        return "%03X [%d] %s (not in the DBC)" % (fid, len(data), data.hex())
    vals = m.decode(data)
    parts = []
    for s in m.signals:
        v = vals[s.name]
        if s.factor == 1 and s.offset == 0:
            parts.append("%s=%d" % (s.name, int(v)))
        else:
            parts.append("%s=%.6g%s" % (s.name, v, s.unit and " " + s.unit))
    return "%03X %-10s %s%s" % (fid, m.name, " ".join(parts), "" if crc_ok(fid, data) else " CRC-BAD")


# ------------------------------------------------------------ bus ----

class Board:
    def __init__(self, iface, base):
        import can  # Debian's python3-can
        self.can = can
        self.base = base
        # Only the two frames recv() reads (REPLY, STATUS): with every board
        # frame let through (about 1000 a second at 1 kHz) a reader slowed
        # for a moment lets the socket's receive queue overflow, and the
        # kernel drops the frame that was waited for (an EV_POSE: "no
        # answer from the board during the capture").
        self.bus = can.Bus(interface="socketcan", channel=iface, receive_own_messages=False,
                           can_filters=[{"can_id": base + off, "can_mask": 0x7FF, "extended": False}
                                        for off in (OFF_REPLY, OFF_STATUS)])
        self.ctr = int(time.monotonic() * 1000) & 0x0F
        self.pending = []

    def close(self):
        self.bus.shutdown()

    def send(self, cmd, aux=0, arg=0):
        self.ctr = (self.ctr + 1) & 0x0F
        fid = self.base + OFF_CMD
        data = bytearray(8)
        data[0], data[1], data[2] = cmd, self.ctr << 4, aux
        data[3:7] = struct.pack("<I", arg)
        data[7] = frame_crc(fid, data)
        self.bus.send(self.can.Message(arbitration_id=fid, data=bytes(data), is_extended_id=False))

    def send_chunk(self, index, chunk):
        """One upload data frame: chunk index u16, five image bytes, CRC-8."""
        fid = self.base + OFF_UPLOAD
        data = bytearray(8)
        data[0:2] = struct.pack("<H", index)
        data[2:2 + len(chunk)] = chunk
        data[7] = frame_crc(fid, data)
        self.bus.send(self.can.Message(arbitration_id=fid, data=bytes(data), is_extended_id=False))

    def locked(self, name, aux=0, timeout=3.0):
        """UNLOCK, then the command with the nonce in its arg (one try: a
        resend would be a replay). Returns (err, aux, payload)."""
        _, _, nonce = self.command("unlock")
        return self.command(name, aux=aux, timeout=timeout, retries=1, arg=nonce)

    def recv(self, timeout):
        """Next REPLY or STATUS frame as (off, data), or None on timeout."""
        end = time.monotonic() + timeout
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return None
            m = self.bus.recv(timeout=left)
            if m is None:
                return None
            off = m.arbitration_id - self.base
            data = bytes(m.data)
            if off in (OFF_REPLY, OFF_STATUS) and crc_ok(m.arbitration_id, data):
                return off, data

    def command(self, name, aux=0, timeout=3.0, retries=3, arg=0):
        """Send a command; its reply as (err, aux, payload). Events seen meanwhile are queued."""
        code = CMD[name]
        for _ in range(retries):
            self.send(code, aux, arg)
            end = time.monotonic() + timeout
            while True:
                r = self.reply(end)
                if r is None:
                    break
                rcode, err, raux, payload = r
                if rcode == code and (code != CMD["read_cal"] or raux == aux):
                    return err, raux, payload
                if rcode in (EV_PROGRESS, EV_POSE, EV_UPLOAD, EV_GYRO) or (rcode == CMD["upload"] and err):
                    self.pending.append((rcode, err, raux, payload))
        raise TimeoutError("no reply to %s from the board at base 0x%03X" % (name, self.base))

    def event(self, timeout, codes=(EV_PROGRESS, EV_POSE)):
        """The next event of one of codes (queued first), or None on timeout."""
        for k, r in enumerate(self.pending):
            if r[0] in codes:
                return self.pending.pop(k)
        end = time.monotonic() + timeout
        while True:
            r = self.reply(end)
            if r is None or r[0] in codes:
                return r

    def reply(self, end):
        """The next REPLY frame before monotonic time `end`, as (code, err,
        aux, payload), or None."""
        while True:
            r = self.recv(end - time.monotonic())
            if r is None:
                return None
            off, d = r
            if off == OFF_REPLY:
                return d[0], d[1] & 0x0F, d[2], struct.unpack("<I", d[3:7])[0]


def why(err, aux):
    """The board's reason for a refusal, with the detail its aux carries."""
    text = ERR_TEXT.get(err, "error %d" % err)
    if err == ERR_LOCKED:
        text += " (%s)" % LOCKED_WHY.get(aux, "reason %d" % aux)
    elif err == ERR_UPLOAD:
        text += ": %s" % UPLOAD_WHY.get(aux, "reason %d" % aux)
    return text


def locked_still(board, name, timeout=3.0, tries=10, aux=0):
    """An unlocked command, retried while the board says it moves."""
    for _ in range(tries):
        r = board.locked(name, aux=aux, timeout=timeout)
        if r[0] != ERR_MOVING:
            return r
        print("%s: the board is not still: hold it still (retrying)" % name)
        sys.stdout.flush()
        time.sleep(0.5)
    return r


def read_cal(board):
    """The calibration in force as a sins-cal/1 dict, or raise RuntimeError."""
    pages = []
    for p in range(CAL_PAGES):
        err, _, payload = board.command("read_cal", aux=p)
        if err:
            raise RuntimeError("read-cal: the board says: %s" % ERR_TEXT.get(err, "error %d" % err))
        pages.append(payload)
    return cal_of_pages(pages)


def cal_of_pages(pages):
    """A sins-cal/1 dict from the CAL_PAGES READ_CAL payloads (float32 bits,
    page order; docs/can.md): g, then the accel and the gyro quads' K, Kp,
    K0, scales and biases."""
    pages = [struct.unpack("<f", struct.pack("<I", u))[0] for u in pages]
    cal = {"format": "sins-cal/1", "g_mps2": pages[0]}
    for k, name in ((1, "accel"), (24, "gyro")):
        q = pages[k:k + 23]
        cal[name] = {"K": [q[0:3], q[3:6], q[6:9]], "Kp": q[9:12], "K0": q[12:15],
                     "scale": q[15:19], "bias": q[19:23]}
    cal["source"] = "read over CAN (float32 pages)"
    return cal


def config(board, args):
    """CONFIG: set what was asked (or nothing), print what is in force."""
    if args.decim is not None and args.rate is not None:
        print("sins-can: config: --decim and --rate exclude each other", file=sys.stderr)
        return 2
    for name, v in (("--decim", args.decim), ("--rate", args.rate)):
        if v is not None and not 1 <= v <= 0xFFFF:
            print("sins-can: config: %s %d: not in 1..65535" % (name, v), file=sys.stderr)
            return 2
    if args.node_id is not None and not 1 <= args.node_id <= 125:
        print("sins-can: config: --node-id %d: not a node ID 1..125" % args.node_id, file=sys.stderr)
        return 2
    arg = (args.decim or 0) | ((args.rate or 0) << 16)
    if args.node_id is None:
        aux = PROTO[args.proto] if args.proto else 0xFF
    else:  # aux bit 0 the protocol, bits 1-7 the node ID: the protocol in force unless asked
        proto = PROTO[args.proto] if args.proto else None
        if proto is None:
            _, _, now = board.command("config", aux=0xFF, arg=0)
            proto = (now >> 16) & 1
        aux = proto | (args.node_id << 1)
    err, stored, payload = board.command("config", aux=aux, arg=arg)
    proto = {v: k for k, v in PROTO.items()}.get((payload >> 16) & 3, "?")
    print("protocol %s, decimation %d, node ID %d, bus load %.1f %%, %s" %
          (proto, payload & 0xFFFF, stored >> 1, (payload >> 20) / 10.0,
           "kept in the store" if stored & 1 else "not stored (no stored calibration to carry it)"))
    if err:
        print("sins-can: config: the board says: %s" % ERR_TEXT.get(err, "error %d" % err), file=sys.stderr)
        return 1
    return 0


def upload_image(path):
    """The upload image of a sins-cal/1 file: the store's payload, made by
    the firmware's own serialiser (sins-cal2store --upload). FileError with
    its 'FILE:LINE: reason' for a bad file."""
    try:
        p = subprocess.run([CAL2STORE, path, "-", "--upload"], capture_output=True, timeout=60)
    except OSError as e:
        raise RuntimeError("cannot run %s: %s" % (CAL2STORE, e.strerror or e)) from e
    if p.returncode != 0:
        raise FileError(p.stderr.decode("utf-8", "replace").strip() or "%s: refused" % path)
    return p.stdout


def upload_wait(board, want, timeout):
    """Wait for the board's acknowledgement of `want` image bytes. Returns
    None when it came, (err, aux, payload) for the board's refusal, or
    'timeout'."""
    end = time.monotonic() + timeout
    while True:
        r = board.reply(end)
        if r is None:
            break
        code, err, aux, payload = r
        if code == EV_UPLOAD and payload >= want:
            return None
        if code == CMD["upload"] and err:
            return err, aux, payload
    return "timeout"


def upload(board, args):
    """UNLOCK, UPLOAD begin, the image in windows of chunks, UPLOAD end with
    the CRC-32 (IEEE, zlib.crc32) of the image."""
    img = upload_image(args.cal)
    crc = zlib.crc32(img) & 0xFFFFFFFF
    err, window, size = locked_still(board, "upload", aux=UPLOAD_BEGIN)
    if err:
        print("upload: the board refuses: %s" % why(err, window))
        return 1
    if size != len(img):
        print("upload: the board expects an image of %d bytes, this one has %d (another store version)"
              % (size, len(img)))
        return 1
    window = max(1, window)
    chunks = (len(img) + UPLOAD_CHUNK - 1) // UPLOAD_CHUNK
    i = 0
    sent = 0
    try:
        while i < chunks:
            n = min(window, chunks - i)
            want = min((i + n) * UPLOAD_CHUNK, len(img))
            for attempt in range(4):
                for j in range(i, i + n):
                    board.send_chunk(j, img[j * UPLOAD_CHUNK:(j + 1) * UPLOAD_CHUNK])
                    sent += 1
                r = upload_wait(board, want, 1.0)
                if r is None:
                    break
                if r != "timeout":
                    print("upload: the board refuses: %s" % why(r[0], r[1]))
                    return 1
            else:
                print("upload: no acknowledgement of %d bytes from the board: giving up" % want)
                return 1
            i += n
            pct = 100 * want // len(img)
            if pct // 10 != 100 * (want - n * UPLOAD_CHUNK) // len(img) // 10:
                sys.stdout.write("\r  %s sent" % bar(pct))
                sys.stdout.flush()
    except (OSError, board.can.CanError) as e:
        sys.stdout.write("\n")
        raise RuntimeError("upload interrupted after %d of %d bytes: CAN interface '%s': %s; the board "
                           "keeps its calibration (it closes the session after 2 s)"
                           % (min(i * UPLOAD_CHUNK, len(img)), len(img), args.can,
                              getattr(e, "strerror", None) or e)) from e
    sys.stdout.write("\n")
    err, slot, seq = board.command("upload", aux=UPLOAD_END, arg=crc, timeout=10.0, retries=1)
    if err == 8:
        tri = {0: "", 1: "accel ", 2: "gyro "}.get(seq & 3, "")
        idx = (seq >> 8) - 1
        print("upload: the board's admission refuses the calibration: %s%s (code %d%s); the previous "
              "calibration stays in force" % (tri, CAL_WHY.get(slot, "error"), slot,
                                               "" if idx < 0 else ", index %d" % idx))
        return 1
    if err:
        print("upload: the board refuses: %s; the previous calibration stays in force" % why(err, slot))
        return 1
    print("upload: %d bytes (CRC-32 %08x), admitted, stored in slot %d, sequence %d, in force"
          % (len(img), crc, slot, seq))
    return 0


def bar(pct, width=30):
    n = int(width * min(max(pct, 0), 100) / 100)
    return "[" + "#" * n + "." * (width - n) + "] %3d%%" % pct


def ask(prompt, args):
    """A yes/no or Enter answer: from the terminal, or one line of stdin in --script."""
    if args.yes and prompt.endswith("[y/N] "):
        print(prompt + "y (--yes)")
        return "y"
    sys.stdout.write(prompt)
    sys.stdout.flush()
    line = sys.stdin.readline()
    if line == "":
        return None
    if args.script:
        print(line.rstrip("\n"))
    return line.strip()


def capture(board, args):
    """CAPTURE and its progress until the EV_POSE result: (err, aux,
    payload) of EV_POSE, 'refused' when the board refuses the command, or
    None when the board does not answer."""
    out = sys.stdout
    err, _, _ = board.command("capture")
    if err:
        print("capture: the board refuses: %s" % ERR_TEXT.get(err, err))
        return "refused"
    while True:
        ev = board.event(args.pose_timeout)
        if ev is None:
            print("\nno answer from the board during the capture")
            return None
        code, e, aux, payload = ev
        if code == EV_PROGRESS:
            phase = "averaging" if aux == 1 else "waiting until still"
            out.write("\r  %s %s" % (bar(payload), phase))
            out.flush()
            continue
        out.write("\n")
        return e, aux, payload


def gyro_turns(board, args, turns):
    """After the six poses: more captures until the board has TURNS_MIN
    turns for its gyro fit (EV_POSE payload bits 8-15), or the person says
    'skip' (or stdin ends). Any still capture ends a turn: OK, REPEATED or
    TILTED. Returns False when the board stops answering."""
    tries = 0
    while turns < TURNS_MIN:
        need = TURNS_MIN - turns
        if not args.script or tries == 0:
            a = ask("Turn the board onto another face, about a different axis than the last turn, hold it "
                    "still, then press Enter (%d more turn%s for the gyros; 'skip' to keep nominal gyro axes): "
                    % (need, "" if need == 1 else "s"), args)
            if a is None or a.lower() == "skip":
                print("%sgoing on without more turns: the board keeps nominal gyro axes and scales"
                      % ("\n" if a is None else ""))
                return True
        tries += 1
        if tries > args.max_tries:
            print("no turn recorded after %d captures: going on with nominal gyro axes" % (tries - 1))
            return True
        r = capture(board, args)
        if r is None:
            return False
        if r == "refused":
            continue
        e, aux, payload = r
        now = (payload >> 8) & 0xFF
        if e in (0, ERR_REPEATED, ERR_TILTED) and now > turns:
            where = POSES[aux] if aux < 6 else "tilted"
            print("  turn %d recorded (%s%s)" % (now, where, ", a pose captured already: fine" if e == ERR_REPEATED
                                                  else ", not flat: fine for a turn" if e == ERR_TILTED else ""))
            tries = 0
        else:
            print("  no turn recorded: %s" % (ERR_TEXT.get(e, "error %d" % e) if e else "the board counted none"))
        turns = now
    return True


def gyro_result(board):
    """EV_GYRO, which follows a COMPUTE reply whose err is OK: what the
    board did with the gyros, printed."""
    ev = board.event(3.0, codes=(EV_GYRO,))
    if ev is None:
        print("gyros: no EV_GYRO from the board: gyro axes and scales as before (biases from the poses)")
        return
    _, e, aux, payload = ev
    if e == 0:
        print("gyros: axes and scales fitted from %d turns, RMS turn residual %s urad" % (
            aux, ">= 4294967295" if payload == 0xFFFFFFFF else payload))
    elif e == ERR_INCOMPLETE:
        more = aux & 0x7F
        print("gyros: not fitted: %s%s (%d turns recorded); the gyro axes and scales stay nominal, biases "
              "from the poses (calibrate again with more turns)"
              % ("%d more turn%s needed" % (more, "" if more == 1 else "s") if more else "more turns needed",
                 ", about other axes" if aux & 0x80 else "", payload))
    elif e == ERR_CALCHECK:
        print("gyros: the fit failed (no convergence, or RMS turn residual %d urad over 2000: a disturbed "
              "turn); the gyro axes and scales stay nominal, biases from the poses" % payload)
    else:
        print("gyros: %s (aux %d, payload %d); the gyro axes and scales stay nominal"
              % (ERR_TEXT.get(e, "error %d" % e), aux, payload))


def calibrate(board, args):
    err, _, _ = board.command("enter")
    if err == 1:
        print("the board was in calibration mode already: restarting it")
        board.command("abort")
        err, _, _ = board.command("enter")
    if err:
        print("enter: the board refuses: %s" % ERR_TEXT.get(err, err))
        return 1
    mask = 0
    tries = 0
    turns = 0
    while mask != 0x3F:
        want = next(i for i in range(6) if not mask & (1 << i))
        if not args.script or tries == 0:
            if ask("Put the board flat with %s, hold it still, then press Enter: " % POSES[want], args) is None:
                print("\nno answer: aborting")
                board.command("abort")
                return 1
        tries += 1
        if tries > args.max_tries:
            print("giving up after %d captures" % (tries - 1))
            board.command("abort")
            return 1
        r = capture(board, args)
        if r is None:
            board.command("abort")
            return 1
        if r == "refused":
            continue
        e, aux, payload = r
        turns = (payload >> 8) & 0xFF
        if e:
            print("  pose refused: %s" % ERR_TEXT.get(e, "error %d" % e))
        else:
            mask = payload & 0x3F
            print("  captured pose %s (%d of 6)" % (POSES[aux] if aux < 6 else aux, bin(mask).count("1")))
            tries = 0
    if not gyro_turns(board, args, turns):
        board.command("abort")
        return 1
    err, worst, payload = locked_still(board, "compute", timeout=10.0)
    if err in (ERR_LOCKED, ERR_MOVING):
        print("compute: the board refuses: %s" % why(err, worst))
        board.command("abort")
        return 1
    print("compute: eq. 9 check: max | |a| - g | = %.6f m/s^2 over the six poses%s" % (
        payload * 1e-6, "" if worst == 0xFF else " (worst: %s)" % POSES[worst] if worst < 6 else ""))
    if err:
        print("compute: the board refuses the result: %s" % ERR_TEXT.get(err, err))
        board.command("abort")
        return 1
    print("compute: accepted by the board")
    gyro_result(board)
    a = ask("Commit this calibration to the board's storage? [y/N] ", args)
    if a is None or a.lower() not in ("y", "yes"):
        print("not committed: the previous calibration stays in force")
        board.command("abort")
        return 1
    err, slot, seq = locked_still(board, "commit", timeout=10.0)
    if err:
        print("commit: the board refuses: %s" % why(err, slot))
        return 1
    print("commit: stored in slot %d, sequence %d" % (slot, seq))
    cal = read_cal(board)
    acc = cal["accel"]
    print("in force: accel scale %s counts/(m/s^2), bias %s counts" % (
        ", ".join("%.3f" % v for v in acc["scale"]), ", ".join("%.2f" % v for v in acc["bias"])))
    print("          accel K0 %s" % ", ".join("%.6f" % v for v in acc["K0"]))
    gyr = cal["gyro"]
    print("          gyro scale %s counts/(rad/s), Kp %s" % (
        ", ".join("%.3f" % v for v in gyr["scale"]), ", ".join("%.6f" % v for v in gyr["Kp"])))
    return 0


def monitor(args, base):
    msgs = load_dbc(args.dbc)
    import can
    bus = can.Bus(interface="socketcan", channel=args.can, receive_own_messages=False)
    n = 0
    end = time.monotonic() + args.timeout if args.timeout else None
    try:
        while args.count == 0 or n < args.count:
            left = None if end is None else end - time.monotonic()
            if left is not None and left <= 0:
                break
            m = bus.recv(timeout=left if left is not None else 1.0)
            if m is None or m.is_error_frame or m.is_extended_id:
                continue
            if not base <= m.arbitration_id <= base + OFF_RAW + N_RAW - 1:
                continue
            print("%.6f %s" % (m.timestamp, describe(msgs, m.arbitration_id, bytes(m.data), base)))
            sys.stdout.flush()
            n += 1
    except KeyboardInterrupt:
        pass
    finally:
        bus.shutdown()
    return 0


# ------------------------------------------------------- DroneCAN ----
# The board's DroneCAN messages (docs/can.md "DroneCAN mode"): UAVCAN v0
# frames, multi-frame transfers reassembled and their transfer CRC checked,
# the fields decoded as the DSDL says (the reference: PyPI dronecan, in
# can.dronecan_reference_decode). (data type ID, service): name, signature,
# fields (name, kind, bits, count; count None: a dynamic array last, to the
# end of the payload).
DCAN_TYPES = {
    (4, False): ("uavcan.protocol.GlobalTimeSync", 0x20271116A793C2DB,
                 [("previous_transmission_timestamp_usec", "u", 56, 1)]),
    (341, False): ("uavcan.protocol.NodeStatus", 0x0F0868D0C1A7C6F1,
                   [("uptime_sec", "u", 32, 1), ("health", "u", 2, 1), ("mode", "u", 3, 1),
                    ("sub_mode", "u", 3, 1), ("vendor_specific_status_code", "u", 16, 1)]),
    (1003, False): ("uavcan.equipment.ahrs.RawIMU", 0x8280632C40E574B5,
                    [("timestamp.usec", "u", 56, 1), ("integration_interval", "f", 32, 1),
                     ("rate_gyro_latest", "f", 16, 3), ("rate_gyro_integral", "f", 32, 3),
                     ("accelerometer_latest", "f", 16, 3), ("accelerometer_integral", "f", 32, 3),
                     ("covariance", "f", 16, None)]),
    (20720, False): ("sins.FdiStatus", 0xA785178DE35E8614,
                     [("flags", "u", 24, 1), ("accel_residual", "f", 16, 1), ("gyro_residual", "f", 16, 1)]),
    (1, True): ("uavcan.protocol.GetNodeInfo", 0xEE468A8121C46A9E, None),
}


def dcan_crc(sig, payload):
    """CRC-16-CCITT-FALSE over the signature (8 bytes little-endian), then the payload."""
    crc = 0xFFFF
    for b in sig.to_bytes(8, "little") + bytes(payload):
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def dcan_fields(fields, payload):
    """The payload's fields (UAVCAN v0 bit order: bits from each byte's top,
    a value's bytes little-endian); None when it is too short."""
    bits = "".join(format(c, "08b") for c in payload)
    pos = 0
    out = {}
    for name, kind, n, count in fields:
        vals = []
        k = 0
        while count is None and pos + n <= len(bits) or count is not None and k < count:
            s = bits[pos:pos + n]
            if len(s) < n:
                return None
            pos += n
            k += 1
            v = int("".join([s[i:i + 8] for i in range(0, n, 8)][::-1]), 2)
            if kind == "f":
                v = struct.unpack("<e" if n == 16 else "<f", v.to_bytes(n // 8, "little"))[0]
                v = None if v != v else v  # NaN: JSON null
            vals.append(v)
        out[name] = vals[0] if count == 1 else vals
    return out


class DcanReassembly:
    """Transfers of one log: per (source, data type, service), the frames of
    a multi-frame transfer gathered from its start frame to its end frame."""

    def __init__(self):
        self.open = {}

    def frame(self, fid, data):
        """A dict for the frame; 'transfer' set when it ends a transfer."""
        prio, src = fid >> 24 & 0x1F, fid & 0x7F
        service = bool(fid & 0x80)
        dtid = fid >> 16 & 0xFF if service else fid >> 8 & 0xFFFF
        rec = {"priority": prio, "source": src, "data_type_id": dtid, "service": service}
        if service:
            rec["request"] = bool(fid & 0x8000)
            rec["destination"] = fid >> 8 & 0x7F
        if not data:
            rec["error"] = "no tail byte"
            return rec
        tail = data[-1]
        sot, eot, toggle, tid = tail >> 7 & 1, tail >> 6 & 1, tail >> 5 & 1, tail & 0x1F
        rec.update(transfer_id=tid, start=bool(sot), end=bool(eot), toggle=toggle)
        key = (src, dtid, service)
        name, sig, fields = DCAN_TYPES.get((dtid, service), (None, None, None))
        rec["name"] = name
        if sot and eot:
            payload, crc_ok_ = bytes(data[:-1]), True
        else:
            if sot:
                self.open[key] = {"tid": tid, "toggle": 0, "buf": bytearray(data[:-1])}
                if toggle != 0:
                    rec["error"] = "start frame with toggle 1"
                return rec
            t = self.open.get(key)
            if t is None or t["tid"] != tid or toggle != 1 - t["toggle"]:
                self.open.pop(key, None)
                rec["error"] = "frame outside a transfer (toggle or transfer ID)"
                return rec
            t["toggle"] = toggle
            t["buf"] += data[:-1]
            if not eot:
                return rec
            del self.open[key]
            buf = t["buf"]
            payload = bytes(buf[2:])
            crc_ok_ = None if sig is None else buf[0] | buf[1] << 8 == dcan_crc(sig, payload)
        rec["transfer"] = {"payload": payload.hex(), "crc_ok": crc_ok_,
                           "fields": dcan_fields(fields, payload) if fields and crc_ok_ else None}
        return rec


def decode_log(args, base):
    """Decode a candump -L log: one JSON object per frame (for the tests).
    11-bit identifiers: the sins protocol through the DBC; 29-bit (8 hex
    digits): DroneCAN, each frame with its transfer's reassembly state, the
    one ending a transfer with its payload, CRC and fields."""
    msgs = load_dbc(args.dbc)
    dcan = DcanReassembly()
    for n, line in enumerate(read_text(args.log or "-", "candump -L lines"), 1):
        fr = parse_candump_line(line)
        if fr is None:
            if line.strip():
                print("%s:%d: not a candump -L line" % (args.log or "-", n), file=sys.stderr)
                return 2
            continue
        t, _, fid, data = fr
        if re.search(r"\s[0-9A-Fa-f]{8}#", line):
            rec = {"t": t, "id": fid, "extended": True}
            rec.update(dcan.frame(fid, data))
            print(json.dumps(rec))
            continue
        m = msgs.get(fid - base + DBC_BASE)
        rec = {"t": t, "id": fid, "name": m.name if m else None, "crc_ok": crc_ok(fid, data),
               "counter": counter_of(fid, data, base) if len(data) == 8 else None,
               "signals": m.decode(data) if m and len(data) == m.dlc else None}
        print(json.dumps(rec))
    return 0


# ----------------------------------------------------------- record ----
# sins-can record (--can IFACE | --log CANDUMP.log) -o REC.csv [--seconds S]
# [--decim N]: the board's raw stream (CMD 11 RAW, docs/can.md "Raw
# capture") as a recording v1 (docs/formats.md) that sins-calib lsq,
# thermal and noise read as it is. Self-contained: everything it needs is
# in this section.

CMD_RAW = 11
OFF_RAW = 0x16            # RAW_A_XY, RAW_A_Z0, RAW_G_XY, RAW_G_Z0, RAW_TEMP, RAW_TIME
N_RAW = 6
RAW_F_READ_ERR, RAW_F_SAT, RAW_F_START = 1, 2, 4
TEMP_NONE = -4096
REC_FS_MAX = (1 << 24) - 1  # the recording's largest full scale (docs/formats.md)
# The board's native units (shared/INTERFACES.md section 8), from the
# firmware's driver header hal/drivers/icm42688/icm42688.h at configure time.
NATIVE = {"accel_lsb_per_g": float("@SINS_ICM_ACCEL_LSB_PER_G@"),
          "gyro_lsb_per_dps": float("@SINS_ICM_GYRO_LSB_PER_DPS@"),
          "accel_fs_counts": int("@SINS_ICM_ACCEL_FS_COUNTS@"),
          "gyro_fs_counts": int("@SINS_ICM_GYRO_FS_COUNTS@")}
REC_COLS = ["ax", "ay", "az", "a0", "gx", "gy", "gz", "g0"]
TEMP_COLS = ["temp_x", "temp_y", "temp_z", "temp_0"]


def _sfield(w, lsb, bits):
    v = (w >> lsb) & ((1 << bits) - 1)
    return v - (1 << bits) if v >> (bits - 1) else v


class RawAssembler:
    """Frames in (in bus order), complete intervals out. An interval is the
    six raw frames with one counter, RAW_TIME last; a missing frame, a
    counter out of step or a time step off the stream's interval is a loss,
    raised as FileError at the frame's position (no interval is ever
    mixed from two, none silently skipped)."""

    def __init__(self, base):
        self.base = base
        self.cur = {}        # offset -> (word, where)
        self.rows = []       # (t_us, sums[8], temps cdeg[4] or None each, flags)
        self.n = None
        self.ctr = None
        self.t40 = None
        self.t = None
        self.saturated = 0
        self.read_errors = 0
        self.where0 = None

    def frame(self, fid, data, where):
        off = fid - self.base - OFF_RAW
        if not 0 <= off < N_RAW:
            return
        if len(data) != 8:
            raise FileError("%s: raw frame %03X with %d data bytes (8 expected)" % (where, fid, len(data)))
        if frame_crc(fid, data) != data[7]:
            raise FileError("%s: raw frame %03X: CRC-8 wrong (a corrupted frame)" % (where, fid))
        w = int.from_bytes(bytes(data[:7]), "little")
        ctr = w >> 52
        if self.cur and (off in self.cur or ctr != next(iter(self.cur.values())) >> 52):
            raise FileError("%s: raw frame %03X: interval incomplete before it (frames lost: %s missing)"
                            % (where, fid, ", ".join("%03X" % (self.base + OFF_RAW + k)
                                                     for k in range(N_RAW) if k not in self.cur)))
        if not self.cur and off != 0:
            if not self.rows and self.n is None:
                return  # the capture began within an interval: wait for the next one
            raise FileError("%s: raw frame %03X: the interval's first frames (from %03X) are missing"
                            % (where, fid, self.base + OFF_RAW))
        self.cur[off] = w
        if off == N_RAW - 1:
            self._close(where)

    def _close(self, where):
        c = self.cur
        self.cur = {}
        if len(c) != N_RAW:
            raise FileError("%s: raw interval incomplete (frames lost)" % where)
        wt = c[5]
        t40 = wt & ((1 << 40) - 1)
        n = (wt >> 40) & 0xFF
        flags = (wt >> 48) & 0x0F
        ctr = wt >> 52
        if n == 0:
            raise FileError("%s: RAW_TIME with N = 0 (not a raw interval)" % where)
        if self.n is not None and (n != self.n or flags & RAW_F_START):
            raise FileError("%s: a second raw stream starts here (N %d after %d): record one stream per file"
                            % (where, n, self.n))
        if self.ctr is not None and ctr != (self.ctr + 1) & 15:
            raise FileError("%s: raw interval counter %d after %d: %d interval(s) lost"
                            % (where, ctr, self.ctr, (ctr - self.ctr - 1) & 15))
        t = t40 if self.t is None else self.t + ((t40 - self.t40) & ((1 << 40) - 1))
        if self.t is not None and t == self.t:
            raise FileError("%s: raw interval time %d repeats the previous one" % (where, t))
        sums = []
        for k in range(4):
            sums += [_sfield(c[k], 0, 26), _sfield(c[k], 26, 26)]
        temps = []
        for j in range(4):
            f = _sfield(c[4], 13 * j, 13)
            temps.append(None if f == TEMP_NONE else f * 5)  # 0.05 C -> centi-degrees
        self.n, self.ctr, self.t40, self.t = n, ctr, t40, t
        if self.where0 is None:
            self.where0 = where
        self.saturated += bool(flags & RAW_F_SAT)
        self.read_errors += bool(flags & RAW_F_READ_ERR)
        self.rows.append((t, sums, temps, flags, where))


def raw_check_gaps(rows, what):
    """The intervals' time steps: a step over 1.5 times the median is a
    loss of whole intervals (16 of them leave the counter in step)."""
    if len(rows) < 2:
        raise FileError("%s: %d raw interval(s): too few for a recording (is the stream on? "
                        "sins-can record --decim N starts it)" % (what, len(rows)))
    steps = sorted(b[0] - a[0] for a, b in zip(rows, rows[1:]))
    med = steps[len(steps) // 2]
    for k, (a, b) in enumerate(zip(rows, rows[1:])):
        if b[0] - a[0] > 1.5 * med:
            raise FileError("%s: a gap of %d us before this raw interval (the stream's interval is %d us): "
                            "intervals lost" % (b[4], b[0] - a[0], med))
    return med


def raw_recording_text(rows, n, med_us, g_mps2, source):
    """The recording v1: a sum of n samples is one count at n times the
    nominal sensitivity; the full scale likewise (at most 2^24 - 1, the
    format's; a sum beyond it is written at it: saturated); temperatures
    the interval's mean (a site without one in any interval: no column);
    t_us the interval's last sample."""
    fs_a = min(n * NATIVE["accel_fs_counts"], REC_FS_MAX)
    fs_g = min(n * NATIVE["gyro_fs_counts"], REC_FS_MAX)
    rate = max(1, int(round(1e6 / med_us)))
    have_t = [all(r[2][j] is not None for r in rows) for j in range(4)]
    out = ["# sins-recording v1", "# rate_hz=%d" % rate,
           "# accel_lsb_per_g=%.17g" % (n * NATIVE["accel_lsb_per_g"]),
           "# gyro_lsb_per_dps=%.17g" % (n * NATIVE["gyro_lsb_per_dps"]),
           "# g_mps2=%.17g" % g_mps2,
           "# accel_fs_counts=%d" % fs_a, "# gyro_fs_counts=%d" % fs_g,
           "# generator=sins-can record", "# raw_decim=%d" % n,
           "# raw_board_rate_hz=%.6g" % (n * 1e6 / med_us), "# source=%s" % source.replace("\n", " "),
           ",".join(["t_us"] + REC_COLS + [c for c, h in zip(TEMP_COLS, have_t) if h])]
    for t, sums, temps, _, _ in rows:
        v = [max(-fs, min(fs, s)) for s, fs in zip(sums, [fs_a] * 4 + [fs_g] * 4)]
        out.append(",".join([str(t)] + [str(x) for x in v] +
                            [str(temps[j]) for j in range(4) if have_t[j]]))
    return "\n".join(out) + "\n"


def record(args, base):
    asm = RawAssembler(base)
    if args.log is not None:
        src = args.log
        t0 = None
        for k, line in enumerate(read_text(args.log, "candump -L lines"), 1):
            fr = parse_candump_line(line)
            if fr is None:
                if line.strip():
                    raise FileError("%s:%d: not a candump -L line: '(SECONDS.USEC) IFACE ID#HEXDATA'" % (args.log, k))
                continue
            t, _, fid, data = fr
            if args.seconds is not None:
                t0 = t if t0 is None else t0
                if t - t0 > args.seconds:
                    break
            if fid <= 0x7FF:
                asm.frame(fid, data, "%s:%d" % (args.log, k))
        where = args.log
    else:
        import can  # Debian's python3-can
        src = "can " + args.can
        bus = can.Bus(interface="socketcan", channel=args.can, receive_own_messages=False,
                      can_filters=[{"can_id": base, "can_mask": 0x7E0, "extended": False}])
        board = None
        try:
            if args.decim is not None:
                board = Board.__new__(Board)  # the command side only, on the same bus
                board.can, board.base, board.bus, board.pending = can, base, bus, []
                board.ctr = int(time.monotonic() * 1000) & 0x0F
                err, aux, payload = board.command("raw", aux=args.decim)
                if err:
                    raise RuntimeError("RAW %d refused: %s (bus load with it %.1f %%)"
                                       % (args.decim, ERR_TEXT.get(err, "error %d" % err), payload / 10.0))
                print("sins-can: raw stream on: N %d, bus load %.1f %%" % (aux, payload / 10.0), file=sys.stderr)
            end = time.monotonic() + (args.seconds if args.seconds is not None else 1e18)
            k = 0
            while time.monotonic() < end:
                m = bus.recv(timeout=min(1.0, max(0.0, end - time.monotonic())))
                if m is None or m.is_error_frame or m.is_extended_id:
                    continue
                k += 1
                try:
                    asm.frame(m.arbitration_id, bytes(m.data), "%s: frame %d" % (args.can, k))
                except FileError as e:
                    raise RuntimeError(str(e)) from e
        except KeyboardInterrupt:
            pass
        finally:
            if board is not None:
                try:
                    board.command("raw", aux=0)
                except (TimeoutError, OSError):
                    print("sins-can: the board did not answer RAW 0: the stream may still run", file=sys.stderr)
            bus.shutdown()
        where = "can " + args.can
    if asm.cur and len(asm.cur) != N_RAW:
        pass  # the capture ended within an interval: that interval is not complete, left out
    med = raw_check_gaps(asm.rows, where)
    text = raw_recording_text(asm.rows, asm.n, med, args.g, src)
    write_atomic(args.out, text)
    print("sins-can: %s: %d rows (N %d: %d samples each, %.1f s), accel_lsb_per_g %.6g, gyro_lsb_per_dps %.6g%s%s"
          % (args.out, len(asm.rows), asm.n, asm.n, (asm.rows[-1][0] - asm.rows[0][0]) * 1e-6,
             asm.n * NATIVE["accel_lsb_per_g"], asm.n * NATIVE["gyro_lsb_per_dps"],
             "; %d interval(s) with a saturated sample" % asm.saturated if asm.saturated else "",
             "; %d interval(s) with a failed read (their sums hold 0 for it)" % asm.read_errors
             if asm.read_errors else ""), file=sys.stderr)
    return 0


def write_atomic(path, text):
    """Write text to path through a temporary renamed on success; FileError
    'PATH: write error: ...' (no file left) on failure."""
    if os.path.exists(path) and not os.path.isfile(path) and not os.path.isdir(path):
        # /dev/null, a FIFO: written in place (a rename would replace the node)
        try:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            return
        except OSError as e:
            raise FileError("%s: write error: %s" % (path, e.strerror or e)) from e
    tmp = "%s.tmp.%d" % (path, os.getpid())
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except OSError as e:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise FileError("%s: write error: %s" % (path, e.strerror or e)) from e


def main(argv):
    p = argparse.ArgumentParser(prog="sins-can", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version="sins-can %s" % VERSION)
    sub = p.add_subparsers(dest="cmd", required=True)
    for name in ("calibrate", "monitor", "read-cal", "config", "upload", "decode", "record"):
        s = sub.add_parser(name)
        if name == "upload":
            s.add_argument("cal", metavar="CAL.json")
        if name == "record":
            src = s.add_mutually_exclusive_group(required=True)
            src.add_argument("--can", metavar="IFACE")
            src.add_argument("--log", metavar="CANDUMP.log")
            s.add_argument("-o", dest="out", required=True, metavar="REC.csv")
            s.add_argument("--seconds", type=float, metavar="S")
            s.add_argument("--decim", type=int, metavar="N",
                           help="--can: start the stream with RAW N first (1..255), stop it at the end")
            s.add_argument("--g", type=float, default=9.80665, help="the recording's g_mps2")
        elif name != "decode":
            s.add_argument("--can", required=True, metavar="IFACE")
        s.add_argument("--base", default="0x%x" % BASE_DEFAULT, help="base identifier (default 0x100)")
        s.add_argument("--dbc", default=DBC_DEFAULT)
        if name == "calibrate":
            s.add_argument("--yes", action="store_true", help="commit without asking")
            s.add_argument("--script", action="store_true",
                           help="answers from stdin, one per line; refused captures are retried")
            s.add_argument("--max-tries", type=int, default=20)
            s.add_argument("--pose-timeout", type=float, default=30.0)
        if name == "monitor":
            s.add_argument("--count", type=int, default=0)
            s.add_argument("--timeout", type=float, default=0)
        if name == "read-cal":
            s.add_argument("-o", dest="out")
        if name == "config":
            s.add_argument("--proto", choices=sorted(PROTO))
            s.add_argument("--decim", type=int)
            s.add_argument("--rate", type=int, metavar="HZ")
            s.add_argument("--node-id", type=int, metavar="N")
        if name == "decode":
            s.add_argument("log", nargs="?")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return 2 if e.code else 0
    try:
        base = int(args.base, 0)
        if not 0 <= base <= 0x7FF - OFF_REPLY:
            raise ValueError
    except ValueError:
        print("sins-can: --base %s: not a valid base identifier" % args.base, file=sys.stderr)
        return 2
    try:
        if args.cmd == "monitor":
            return monitor(args, base)
        if args.cmd == "decode":
            return decode_log(args, base)
        if args.cmd == "record":
            if args.decim is not None and (args.log is not None or not 1 <= args.decim <= 255):
                print("sins-can: record --decim: 1..255, with --can only", file=sys.stderr)
                return 2
            if args.seconds is not None and not args.seconds > 0:
                print("sins-can: record --seconds %s: not a positive number" % args.seconds, file=sys.stderr)
                return 2
            if not 9.7 <= args.g <= 9.9:
                print("sins-can: record --g %s: outside [9.7, 9.9] m/s^2" % args.g, file=sys.stderr)
                return 2
            return record(args, base)
        board = Board(args.can, base)
        try:
            if args.cmd == "read-cal":
                cal = read_cal(board)
                text = json.dumps(cal, indent=2) + "\n"
                if args.out:
                    write_atomic(args.out, text)
                else:
                    sys.stdout.write(text)
                return 0
            if args.cmd == "config":
                return config(board, args)
            if args.cmd == "upload":
                return upload(board, args)
            return calibrate(board, args)
        finally:
            board.close()
    except (DbcError, FileError) as e:
        print(e, file=sys.stderr)  # FILE:LINE: reason, FILE: reason
        return 2
    except (TimeoutError, RuntimeError) as e:
        print("sins-can: %s" % e, file=sys.stderr)
        return 1
    except BrokenPipeError:  # the reader of stdout has gone (sins-can decode LOG | head): quietly
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except OSError:
            pass
        return 0
    except OSError as e:  # the CAN interface (python-can over SocketCAN)
        print("CAN interface '%s': %s" % (getattr(args, "can", ""), e.strerror or e), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("sins-can: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # python-can's own (can.CanError and kin): no traceback
        print("sins-can: %s: %s" % (type(e).__name__, e), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
