#!/usr/bin/python3
"""Tests of sins-can's DBC reader and frame checks (host, no CAN needed).
   test_sins_can.py SINS_CAN_SCRIPT DBC"""
import importlib.machinery
import importlib.util
import struct
import sys
import unittest

loader = importlib.machinery.SourceFileLoader("sins_can", sys.argv[1])
spec = importlib.util.spec_from_loader("sins_can", loader)
sc = importlib.util.module_from_spec(spec)
loader.exec_module(sc)
DBC = sys.argv[2]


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


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
