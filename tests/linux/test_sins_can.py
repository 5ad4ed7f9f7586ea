#!/usr/bin/python3
"""Tests of sins-can's DBC reader and frame checks (host, no CAN needed),
and of its upload's client side against a fake bus.
   test_sins_can.py SINS_CAN_SCRIPT DBC [DATA_DIR]"""
import importlib.machinery
import importlib.util
import errno
import os
import struct
import sys
import tempfile
import unittest
import zlib

loader = importlib.machinery.SourceFileLoader("sins_can", sys.argv[1])
spec = importlib.util.spec_from_loader("sins_can", loader)
sc = importlib.util.module_from_spec(spec)
loader.exec_module(sc)
DBC = sys.argv[2]
DATA = sys.argv[3] if len(sys.argv) > 3 else None


def i26(v):
    return v & ((1 << 26) - 1)


def pair_frame(fid, a, b, ctr):
    """A pair frame built by hand from the layout in docs/can.md."""
    w = i26(a) | (i26(b) << 26) | (ctr << 52)
    d = bytearray(w.to_bytes(8, "little"))
    d[7] = sc.frame_crc(fid, d)
    return bytes(d)


class Dbc(unittest.TestCase):
    def setUp(self):
        self.msgs = sc.load_dbc(DBC)

    def test_messages(self):
        names = {m.name for m in self.msgs.values()}
        for n in ("SINS_ACCEL_XY", "SINS_ACCEL_Z", "SINS_RATE_XY", "SINS_RATE_Z", "SINS_STATUS",
                  "SINS_CMD", "SINS_REPLY"):
            self.assertIn(n, names)
        self.assertEqual(self.msgs[0x100].name, "SINS_ACCEL_XY")

    def test_signed_pairs(self):
        d = pair_frame(0x100, -160694, 33554431, 9)  # -9.808 m/s^2 in Q11.14, int26 max
        v = self.msgs[0x100].decode(d)
        self.assertAlmostEqual(v["AccelX"], -160694 / 16384.0, places=9)
        self.assertAlmostEqual(v["AccelY"], 33554431 / 16384.0, places=9)
        self.assertEqual(v["Counter"], 9)
        self.assertEqual(v["Crc"], d[7])
        self.assertTrue(sc.crc_ok(0x100, d))
        self.assertEqual(sc.counter_of(0x100, d, 0x100), 9)
        r = self.msgs[0x102].decode(pair_frame(0x102, -1, -(1 << 25), 0))
        self.assertAlmostEqual(r["RateX"], -1 / 32768.0, places=12)
        self.assertAlmostEqual(r["RateY"], -1024.0, places=9)

    def test_status(self):
        w = 0x8000C001 | (3 << 32) | (0x15 << 36) | (42 << 42) | (7 << 52)
        d = bytearray(w.to_bytes(8, "little"))
        d[7] = sc.frame_crc(0x104, d)
        v = self.msgs[0x104].decode(bytes(d))
        self.assertEqual((v["Flags"], v["CalState"], v["PoseMask"], v["Progress"], v["Counter"]),
                         (0x8000C001, 3, 0x15, 42, 7))

    def test_reply_and_cmd(self):
        d = bytearray(8)
        d[0], d[1], d[2] = 0x41, (5 << 4) | 3, 2
        d[3:7] = struct.pack("<I", 0x2B)
        d[7] = sc.frame_crc(0x111, d)
        v = self.msgs[0x111].decode(bytes(d))
        self.assertEqual((v["Code"], v["Error"], v["Counter"], v["Aux"], v["Payload"]), (0x41, 3, 5, 2, 0x2B))
        self.assertEqual(sc.counter_of(0x111, bytes(d), 0x100), 5)

    def test_crc(self):
        self.assertEqual(sc.crc8(b"123456789"), 0x4B)  # CRC-8/SAE-J1850 check value
        d = bytearray(pair_frame(0x101, 5, 6, 1))
        d[3] ^= 0x10
        self.assertFalse(sc.crc_ok(0x101, bytes(d)))


class Parser(unittest.TestCase):
    def test_motorola_and_offset(self):
        text = ('BO_ 291 T: 8 X\n'
                ' SG_ Be16 : 7|16@0- (0.5,10) [0|0] "u" X\n'
                ' SG_ Be4 : 19|4@0+ (1,0) [0|0] "" X\n'
                ' SG_ Le12 : 32|12@1- (2,-1) [0|0] "" X\n')
        m = sc.parse_dbc(text)[291]
        d = bytes([0xFF, 0xFE, 0x0A, 0x00, 0xFF, 0x0F, 0, 0])
        v = m.decode(d)
        self.assertEqual(v["Be16"], -2 * 0.5 + 10)     # 0xFFFE = -2
        self.assertEqual(v["Be4"], 0xA)                 # byte 2 bits 3..0
        self.assertEqual(v["Le12"], -1 * 2 - 1)         # 0xFFF = -1

    def test_errors(self):
        with self.assertRaisesRegex(sc.DbcError, r"x.dbc:2: malformed SG_"):
            sc.parse_dbc('BO_ 1 A: 8 X\n SG_ bad line\n', "x.dbc")
        with self.assertRaisesRegex(sc.DbcError, r"x.dbc:1: DLC 64"):
            sc.parse_dbc('BO_ 1 A: 64 X\n', "x.dbc")
        with self.assertRaisesRegex(sc.DbcError, r"does not fit"):
            sc.parse_dbc('BO_ 1 A: 2 X\n SG_ s : 8|16@1+ (1,0) [0|0] "" X\n', "x.dbc")

    def test_candump_line(self):
        self.assertEqual(sc.parse_candump_line("(1.500000) vcan0 104#0102030405060708"),
                         (1.5, "vcan0", 0x104, bytes(range(1, 9))))
        self.assertIsNone(sc.parse_candump_line("garbage"))


class FakeBus:
    """The board's side of an upload, as docs/can.md states it: acknowledges
    every window of chunks (EV_UPLOAD), answers UNLOCK and UPLOAD; the
    link goes down (ENETDOWN) after down_after frames."""
    WINDOW, LEN = 3, None

    def __init__(self, down_after=None, end_err=0):
        self.sent, self.queue, self.img = [], [], bytearray()
        self.down_after, self.end_err = down_after, end_err

    def reply(self, code, err, aux, payload):
        d = bytearray([code, err, aux]) + struct.pack("<I", payload) + bytes(1)
        d[7] = sc.frame_crc(0x111, d)
        self.queue.append(Msg(0x111, bytes(d)))

    def send(self, m):
        if self.down_after is not None and len(self.sent) >= self.down_after:
            raise OSError(errno.ENETDOWN, "Network is down")
        self.sent.append(m)
        d = m.data
        if m.arbitration_id == 0x110 and d[0] == 9:
            self.reply(9, 0, 0, 0x1234567)
        elif m.arbitration_id == 0x110 and d[0] == 10 and d[2] == 0:
            self.reply(10, 0 if struct.unpack("<I", d[3:7])[0] == 0x1234567 else 14, self.WINDOW, self.LEN)
        elif m.arbitration_id == 0x110 and d[0] == 10 and d[2] == 1:
            ok = struct.unpack("<I", d[3:7])[0] == zlib.crc32(bytes(self.img[:self.LEN]))
            self.reply(10, self.end_err or (0 if ok else 15), 1 if not self.end_err else 14, 7)
        elif m.arbitration_id == 0x115:
            assert sc.crc_ok(0x115, d)
            k = struct.unpack("<H", d[0:2])[0]
            assert k * 5 == len(self.img), "in order"
            self.img += d[2:7]
            n = min(len(self.img), self.LEN)
            if (k + 1) % self.WINDOW == 0 or n == self.LEN:
                self.reply(0x42, 0, 0, n)

    def recv(self, timeout=None):
        return self.queue.pop(0) if self.queue else None

    def shutdown(self):
        pass


class Msg:
    def __init__(self, arbitration_id, data, is_extended_id=False):
        self.arbitration_id, self.data = arbitration_id, bytes(data)


class CanMod:
    Message = Msg

    class CanError(Exception):
        pass


def fake_board(bus):
    b = sc.Board.__new__(sc.Board)
    b.can, b.base, b.bus, b.ctr, b.pending = CanMod, 0x100, bus, 0, []
    return b


class Args:
    can = "vcan0"


@unittest.skipUnless(DATA and os.path.exists(sc.CAL2STORE), "needs the data directory and sins-cal2store")
class Upload(unittest.TestCase):
    def setUp(self):
        self.cal = os.path.join(DATA, "demo_poses.cal.json")
        self.img = sc.upload_image(self.cal)
        FakeBus.LEN = len(self.img)

    def test_image_is_the_stores_payload(self):
        self.assertEqual(len(self.img), 1481)  # STORE_PAYLOAD_LEN of store version 5
        self.assertEqual(self.img, sc.upload_image(self.cal), "deterministic")
        g = struct.unpack("<d", self.img[:8])[0]  # the payload starts with g (docs/store.md)
        self.assertAlmostEqual(g, 9.80665, places=9)

    def test_bad_file_gives_file_line_reason(self):
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            f.write('{"format": "sins-cal/1",\n "g_mps2": "nine"}\n')
        try:
            with self.assertRaisesRegex(sc.FileError, r"^%s:(\d+:)? " % f.name):
                sc.upload_image(f.name)
        finally:
            os.unlink(f.name)

    def test_upload_sends_every_chunk_then_the_crc(self):
        bus = FakeBus()
        a = Args()
        a.cal = self.cal
        self.assertEqual(sc.upload(fake_board(bus), a), 0)
        self.assertEqual(bytes(bus.img[:len(self.img)]), self.img)
        data = [m for m in bus.sent if m.arbitration_id == 0x115]
        self.assertEqual(len(data), 297)  # 1481 bytes in chunks of 5 (docs/can.md)
        msgs = sc.load_dbc(DBC)
        self.assertEqual(msgs[0x115].name, "SINS_UPLOAD_DATA")
        v = msgs[0x115].decode(data[1].data)
        self.assertEqual(v["Chunk"], 1)
        self.assertEqual(int(v["Data"]).to_bytes(5, "little"), self.img[5:10])
        cmds = [m.data for m in bus.sent if m.arbitration_id == 0x110]
        self.assertEqual([(d[0], d[2]) for d in cmds], [(9, 0), (10, 0), (10, 1)])
        self.assertEqual(struct.unpack("<I", cmds[1][3:7])[0], 0x1234567, "the nonce echoed")
        self.assertEqual(struct.unpack("<I", cmds[2][3:7])[0], zlib.crc32(self.img), "CRC-32 of the whole")

    def test_interface_down_mid_upload_is_a_clear_error(self):
        a = Args()
        a.cal = self.cal
        with self.assertRaisesRegex(RuntimeError, r"upload interrupted after 45 of 1481 bytes: CAN interface "
                                    r"'vcan0': Network is down; the board keeps its calibration"):
            sc.upload(fake_board(FakeBus(down_after=2 + 10)), a)

    def test_a_refusal_is_reported(self):
        a = Args()
        a.cal = self.cal
        self.assertEqual(sc.upload(fake_board(FakeBus(end_err=8)), a), 1)


class FakeCalBus:
    """The board's side of calibration mode, as docs/can.md states it: each
    CAPTURE gives EV_PROGRESS and EV_POSE (the next result of `poses`, the
    turns in payload bits 8-15: every still capture after the first ends
    one), COMPUTE its reply then EV_GYRO (`gyro`: err, aux, payload), UNLOCK
    a nonce, COMMIT slot 0, READ_CAL a page (1.0 everywhere)."""

    def __init__(self, poses, gyro):
        self.poses, self.gyro = list(poses), gyro
        self.sent, self.queue, self.mask, self.turns, self.still = [], [], 0, 0, 0

    def reply(self, code, err, aux, payload):
        d = bytearray([code, err, aux]) + struct.pack("<I", payload) + bytes(1)
        d[7] = sc.frame_crc(0x111, d)
        self.queue.append(Msg(0x111, bytes(d)))

    def send(self, m):
        self.sent.append(m)
        d = m.data
        code = d[0]
        if code == 2:  # CAPTURE
            self.reply(2, 0, 0, 0)
            self.reply(0x40, 0, 1, 0)
            err, pose = self.poses.pop(0)
            if err in (0, 3, 4):  # a still capture ends a turn (the first starts the chain)
                self.turns += 1 if self.still else 0
                self.still += 1
            if err == 0:
                self.mask |= 1 << pose
            self.reply(0x41, err, pose, self.mask | self.turns << 8)
        elif code == 3:
            self.reply(3, 0, 0xFF, 1234)
            if self.gyro is not None:
                self.reply(0x43, *self.gyro)
        elif code == 9:
            self.reply(9, 0, 0, 0x1234567)
        elif code == 4:
            self.reply(4, 0, 0, 1)
        elif code == 7:
            self.reply(7, 0, d[2], struct.unpack("<I", struct.pack("<f", 1.0))[0])
        else:
            self.reply(code, 0, 0, 0)

    def recv(self, timeout=None):
        return self.queue.pop(0) if self.queue else None

    def shutdown(self):
        pass


class CalArgs:
    can, yes, script, max_tries, pose_timeout = "vcan0", True, True, 20, 1.0


class Calibrate(unittest.TestCase):
    SIX = [(0, p) for p in range(6)]

    def run_cal(self, bus, answers):
        import io
        stdin, stdout = sys.stdin, sys.stdout
        sys.stdin, sys.stdout = io.StringIO(answers), io.StringIO()
        try:
            rc = sc.calibrate(fake_board(bus), CalArgs())
            return rc, sys.stdout.getvalue()
        finally:
            sys.stdin, sys.stdout = stdin, stdout

    def captures(self, bus):
        return sum(1 for m in bus.sent if m.arbitration_id == 0x110 and m.data[0] == 2)

    def test_more_turns_are_asked_until_nine(self):
        # six faces (five turns), then REPEATED, a MOVING one (no turn: retried
        # without a new answer in --script), TILTED, two REPEATED: nine turns
        bus = FakeCalBus(self.SIX + [(3, 4), (2, 0xFF), (4, 0xFF), (3, 0), (3, 2)], (0, 9, 87))
        rc, out = self.run_cal(bus, "\n" * 6 + "\n" * 4)
        self.assertEqual(rc, 0, out)
        self.assertEqual(self.captures(bus), 11)
        self.assertIn("(4 more turns for the gyros; 'skip' to keep nominal gyro axes)", out)
        self.assertIn("(1 more turn for the gyros;", out)
        self.assertEqual(out.count("Turn the board onto another face"), 4, out)
        self.assertIn("turn 6 recorded (+Z up, a pose captured already: fine)", out)
        self.assertIn("no turn recorded: the board moved while averaging", out)
        self.assertIn("turn 7 recorded (tilted, not flat: fine for a turn)", out)
        self.assertIn("gyros: axes and scales fitted from 9 turns, RMS turn residual 87 urad", out)
        cmds = [m.data[0] for m in bus.sent if m.arbitration_id == 0x110]
        self.assertEqual(cmds[-47 - 4:-47], [9, 3, 9, 4], "UNLOCK, COMPUTE, UNLOCK, COMMIT after the turns")

    def test_skip_and_end_of_input_go_on_to_compute(self):
        for answers in ("\n" * 6 + "skip\n", "\n" * 6):
            bus = FakeCalBus(self.SIX, (6, 4, 5))
            rc, out = self.run_cal(bus, answers)
            self.assertEqual(rc, 0, out)
            self.assertEqual(self.captures(bus), 6)
            self.assertIn("going on without more turns: the board keeps nominal gyro axes and scales", out)
            self.assertIn("gyros: not fitted: 4 more turns needed (5 turns recorded); the gyro axes and scales "
                          "stay nominal", out)

    def test_gyro_outcomes_are_reported(self):
        for gyro, want in (((6, 0x80 | 2, 7), "2 more turns needed, about other axes (7 turns recorded)"),
                           ((8, 0xFF, 4100), "the fit failed (no convergence, or RMS turn residual 4100 urad"),
                           (None, "gyros: no EV_GYRO from the board")):
            rc, out = self.run_cal(FakeCalBus(self.SIX, gyro), "\n" * 6 + "skip\n")
            self.assertEqual(rc, 0, out)
            self.assertIn(want, out)

    def test_dbc_names_ev_gyro(self):
        with open(DBC) as f:
            text = f.read()
        self.assertRegex(text, r'VAL_ 273 Code .* 67 "EV_GYRO"')


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
