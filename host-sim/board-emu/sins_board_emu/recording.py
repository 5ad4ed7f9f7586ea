"""Recording v1 (shared INTERFACES.md section 2) as the board emulator
serves it: the board's native units or a refusal.

Errors are raised as InputError("FILE:LINE: reason") or ("FILE: reason").
"""

# The board's native units (shared INTERFACES.md section 8): the chips' 18-bit
# accel and 19-bit gyro counts after the driver drops the container's zero bits.
NATIVE = {"rate_hz": 1000.0, "accel_lsb_per_g": 8192.0, "gyro_lsb_per_dps": 131.0,
          "accel_fs_counts": 131071.0, "gyro_fs_counts": 262143.0, "g_mps2": 9.80665}
DEFAULTS = {"accel_fs_counts": 32767.0, "gyro_fs_counts": 32767.0, "g_mps2": 9.80665}
# A count beyond the chip's range is what the sensor would see: the chip
# clips it (icm42688.py). Beyond the 20-bit container's range it is refused.
FS20 = 524287
CHIP_A = ("ax", "ay", "az", "gx", "gy", "gz")
CHIP_B = ("a0", "g0")
MIN_DT_US = 500  # the chips sample at 1 kHz: two rows closer than this cannot be served


class InputError(Exception):
    pass


def _int(s, path, ln, col, lo, hi):
    t = s.strip()
    body = t[1:] if t[:1] in "+-" else t
    if not body.isdigit() or not body.isascii():
        raise InputError("%s:%d: %s: '%s' is not a decimal integer" % (path, ln, col, t))
    v = int(t)
    if v < lo or v > hi:
        raise InputError("%s:%d: %s: %s is out of range" % (path, ln, col, t))
    return v


class Recording:
    """rows: list of (t_us, {col: value}, line); chip_b: a0 and g0 present."""

    def __init__(self, path):
        self.path = path
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as e:
            raise InputError("%s: cannot open (%s)" % (path, e.strerror))
        if not data:
            raise InputError("%s: empty" % path)
        if data.startswith(b"\xef\xbb\xbf"):
            data = data[3:]
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            raise InputError("%s: not UTF-8 text" % path)
        lines = text.split("\n")
        if lines and lines[-1] == "":
            lines.pop()
        lines = [l[:-1] if l.endswith("\r") else l for l in lines]
        while lines and lines[-1] == "":
            lines.pop()
        if not lines or lines[0] != "# sins-recording v1":
            raise InputError("%s:1: the first line must be '# sins-recording v1'" % path)
        meta, i = {}, 1
        while i < len(lines) and lines[i].startswith("#"):
            kv = lines[i][1:].strip()
            if "=" in kv:
                k, v = kv.split("=", 1)
                meta[k.strip()] = (v.strip(), i + 1)
            i += 1
        if i >= len(lines):
            raise InputError("%s:%d: no header line" % (path, i + 1))
        self.meta = meta
        self._check_meta(meta)
        header_ln = i + 1
        cols = [c.strip() for c in lines[i].split(",")]
        if len(set(cols)) != len(cols):
            raise InputError("%s:%d: a column is named twice" % (path, header_ln))
        for c in ("t_us",) + CHIP_A:
            if c not in cols:
                raise InputError("%s:%d: column %s missing: the board's chip A gives ax ay az gx gy gz"
                                 % (path, header_ln, c))
        has_b = [c in cols for c in CHIP_B]
        if any(has_b) and not all(has_b):
            raise InputError("%s:%d: a0 and g0 come from one chip (chip B): both or neither"
                             % (path, header_ln))
        self.chip_b = all(has_b)
        self.cols = cols
        want = [c for c in cols if c in CHIP_A + CHIP_B + ("t_us", "temp_x", "temp_y", "temp_z", "temp_0")]
        idx = {c: cols.index(c) for c in want}
        self.rows = []
        last_t = None
        for j in range(i + 1, len(lines)):
            ln = j + 1
            line = lines[j]
            if line == "":
                raise InputError("%s:%d: empty line inside the data" % (path, ln))
            f = line.split(",")
            if len(f) != len(cols):
                raise InputError("%s:%d: %d fields, the header has %d" % (path, ln, len(f), len(cols)))
            t = _int(f[idx["t_us"]], path, ln, "t_us", 0, (1 << 64) - 1)
            if last_t is not None and t <= last_t:
                raise InputError("%s:%d: t_us %d does not increase" % (path, ln, t))
            if last_t is not None and t - last_t < MIN_DT_US:
                raise InputError("%s:%d: t_us %d comes %d us after the previous row: the board's "
                                 "chips sample at 1 kHz" % (path, ln, t, t - last_t))
            last_t = t
            v = {}
            for c in want:
                if c == "t_us":
                    continue
                if c.startswith("temp_"):
                    v[c] = _int(f[idx[c]], path, ln, c, -2 ** 31, 2 ** 31 - 1)
                else:
                    x = _int(f[idx[c]], path, ln, c, -2 ** 31, 2 ** 31 - 1)
                    if x > FS20 or x < -FS20:
                        raise InputError("%s:%d: %s: %d is beyond the 20-bit range of the board's "
                                         "FIFO data (+-%d)" % (path, ln, c, x, FS20))
                    v[c] = x
            self.rows.append((t, v, ln))
        if not self.rows:
            raise InputError("%s: no data rows" % path)

    def _check_meta(self, meta):
        if "rate_hz" not in meta:
            raise InputError("%s:1: rate_hz missing" % self.path)
        for k, want in NATIVE.items():
            if k in meta:
                s, ln = meta[k]
                try:
                    got = float(s)
                except ValueError:
                    raise InputError("%s:%d: %s: '%s' is not a number" % (self.path, ln, k, s))
                if abs(got - want) > 1e-9 * abs(want):
                    raise InputError("%s:%d: %s=%s, the board's native value is %s (18-bit accel, "
                                     "19-bit gyro: 8192 LSB/g full scale 131071, 131 LSB/dps full scale "
                                     "262143, 1 kHz)" % (self.path, ln, k, s, "%g" % want))
            elif k in ("accel_lsb_per_g", "gyro_lsb_per_dps", "accel_fs_counts", "gyro_fs_counts"):
                raise InputError("%s:1: %s missing: the board's native value is %g (a recording in "
                                 "other units is refused)" % (self.path, k, want))

    def temps(self, v):
        """(chip A, chip B) temperatures in centi-degrees (25 C when absent)."""
        a = v.get("temp_x", v.get("temp_y", v.get("temp_z", 2500)))
        return a, v.get("temp_0", 2500)
