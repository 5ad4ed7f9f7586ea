#!/usr/bin/python3
"""Writes the committed robustness corpus (run from anywhere; rewrites the
files next to this script). Each bad file X gets X.expect holding
'LINE: reason-prefix', the exact line and the start of the reason that the
reader must print after 'X:'. The expectations are stated here by hand, from
the format rules, not taken from a run of the reader.
  recording/: read by sins-replay X -o OUT
  cal/:       read by sins-replay --cal X recording/good_lf.csv -o OUT
"""
import json
import os

here = os.path.dirname(os.path.abspath(__file__))
rec_dir = os.path.join(here, "recording")
cal_dir = os.path.join(here, "cal")
os.makedirs(rec_dir, exist_ok=True)
os.makedirs(cal_dir, exist_ok=True)


def put(d, name, data, expect=None):
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    if expect is not None:
        with open(os.path.join(d, name + ".expect"), "w") as f:
            f.write(expect + "\n")


PRE = "# sins-recording v1\n# rate_hz=200\n# accel_lsb_per_g=4096\n# gyro_lsb_per_dps=16.4\n"
HDR = "t_us,ax,ay,az,a0,temp_c,gx,gy,gz,g0\n"
ROWS = ["0,4006,91,34,2330,21.5,-3,10,-13,-21",
        "5000,4003,94,37,2326,x,-1,12,-15,-21",
        "10000,4005,-100,33,2332,,-1,19,-15,-22",
        "15000,-32768,32767,4096,2364,21.6,-32768,32767,0,1",
        "20000,4010,95,36,2329,21.6,2,11,-14,-20"]
good = PRE + HDR + "\n".join(ROWS) + "\n"

# ---- good recordings: must replay to the same bytes as good_lf.csv ----
put(rec_dir, "good_lf.csv", good)
put(rec_dir, "good_crlf.csv", good.replace("\n", "\r\n"))
put(rec_dir, "good_bom.csv", b"\xef\xbb\xbf" + good.encode())
put(rec_dir, "good_trailing_blank.csv", good + "\n\n\n")
put(rec_dir, "good_bom_crlf_blank.csv",
    b"\xef\xbb\xbf" + (good + "\n\r\n\n").replace("\n", "\r\n").replace("\r\r", "\r").encode())
put(rec_dir, "good_no_final_newline.csv", good.rstrip("\n"))
put(rec_dir, "good_crlf_blank_no_final.csv", (good + "\n").replace("\n", "\r\n") + "\r\n")

# ---- bad recordings (line numbers: preamble 1-4, header 5, rows 6-10) ----
def rows_with(i, new):
    r = list(ROWS)
    r[i] = new
    return PRE + HDR + "\n".join(r) + "\n"

R = rec_dir
put(R, "bad_empty.csv", "", " empty file")
put(R, "bad_magic_only.csv", "# sins-recording v1\n", "2: no header line")
put(R, "bad_preamble_only.csv", PRE, "5: no header line")
put(R, "bad_header_only.csv", PRE + HDR, "5: no data rows after the header")
put(R, "bad_header_only_blank_tail.csv", PRE + HDR + "\n\n", "7: no data rows after the header")
put(R, "bad_wrong_magic.csv", good.replace("v1", "v2", 1), "1: first line is not '# sins-recording v1'")
put(R, "bad_magic_trailing_space.csv", good.replace("v1\n", "v1 \n", 1), "1: first line is not")
put(R, "bad_bom_twice.csv", b"\xef\xbb\xbf\xef\xbb\xbf" + good.encode(), "1: first line is not")
put(R, "bad_no_rate.csv", good.replace("# rate_hz=200\n", ""), "4: metadata 'rate_hz' is missing")
put(R, "bad_rate_zero.csv", good.replace("rate_hz=200", "rate_hz=0"), "2: metadata rate_hz='0' is not an integer")
put(R, "bad_rate_text.csv", good.replace("rate_hz=200", "rate_hz=fast"), "2: metadata rate_hz='fast'")
put(R, "bad_rate_float.csv", good.replace("rate_hz=200", "rate_hz=200.5"), "2: metadata rate_hz='200.5'")
put(R, "bad_rate_huge.csv", good.replace("rate_hz=200", "rate_hz=99999999999999999999999"), "2: metadata rate_hz=")
put(R, "bad_lsb_nan.csv", good.replace("accel_lsb_per_g=4096", "accel_lsb_per_g=nan"), "3: metadata accel_lsb_per_g='nan'")
put(R, "bad_lsb_inf.csv", good.replace("gyro_lsb_per_dps=16.4", "gyro_lsb_per_dps=inf"), "4: metadata gyro_lsb_per_dps='inf'")
put(R, "bad_lsb_negative.csv", good.replace("accel_lsb_per_g=4096", "accel_lsb_per_g=-4096"), "3: metadata accel_lsb_per_g='-4096'")
put(R, "bad_g_out_of_range.csv", good.replace("# gyro_lsb", "# g_mps2=1.5\n# gyro_lsb"), "4: metadata g_mps2='1.5'")
put(R, "bad_fs_zero.csv", good.replace("# gyro_lsb", "# accel_fs_counts=0\n# gyro_lsb"), "4: metadata accel_fs_counts='0'")
put(R, "bad_metadata_no_equals.csv", good.replace("# gyro_lsb", "# just a comment\n# gyro_lsb"), "4: metadata line is not '# key=value'")
put(R, "bad_metadata_long.csv", good.replace("# gyro_lsb", "# note=" + "n" * 600 + "\n# gyro_lsb"), "4: metadata line is too long")
put(R, "bad_rate_twice.csv", good.replace("# gyro_lsb", "# rate_hz=100\n# gyro_lsb"), "4: metadata 'rate_hz' is given twice")
put(R, "bad_lsb_twice.csv", good.replace("# gyro_lsb_per_dps=16.4\n", "# gyro_lsb_per_dps=16.4\n# note=1\n# gyro_lsb_per_dps=131\n"), "6: metadata 'gyro_lsb_per_dps' is given twice")
put(R, "good_unknown_key_twice.csv", good.replace("# gyro_lsb", "# note=a\n# note=b\n# gyro_lsb"))
put(R, "bad_missing_column_ay.csv", good.replace(HDR, "t_us,ax,az,a0,temp_c,gx,gy,gz,g0\n"), "5: header lacks the required column 'ay'")
put(R, "bad_missing_column_t.csv", good.replace(HDR, "time,ax,ay,az,a0,temp_c,gx,gy,gz,g0\n"), "5: header lacks the required column 't_us'")
put(R, "bad_duplicated_column.csv", good.replace(HDR, "t_us,ax,ay,az,a0,temp_c,gx,gy,gx,g0\n"), "5: duplicated column 'gx'")
put(R, "bad_duplicated_t.csv", good.replace(HDR, "t_us,ax,ay,az,a0,temp_c,gx,gy,t_us,g0\n"), "5: duplicated column 't_us'")
put(R, "bad_empty_column_name.csv", good.replace(HDR, "t_us,ax,ay,az,a0,,gx,gy,gz,g0\n"), "5: header column 6 has an empty name")
put(R, "bad_header_trailing_comma.csv", good.replace(HDR, HDR.rstrip("\n") + ",\n"), "5: header column 11 has an empty name")
put(R, "bad_too_many_columns.csv", good.replace(HDR, HDR.rstrip("\n") + "".join(",c%d" % i for i in range(300)) + "\n"), "5: header has more than 256 columns")
put(R, "bad_truncated_last_line.csv", (PRE + HDR + "\n".join(ROWS[:4]) + "\n" + ROWS[4][:9]), "10: row has 2 fields, the header has 10")
put(R, "bad_truncated_mid_field.csv", (PRE + HDR + "\n".join(ROWS[:4]) + "\n20000,4010,95,36,2329,21.6,2,11,-14,"), "10: g0 '' is not a decimal integer")
put(R, "bad_row_short.csv", rows_with(1, "5000,4003,94,37"), "7: row has 4 fields, the header has 10")
put(R, "bad_row_long.csv", rows_with(2, ROWS[2] + ",7"), "8: row has more fields than the header's 10")
put(R, "bad_non_numeric.csv", rows_with(2, "10000,4005,abc,33,2332,,-1,19,-15,-22"), "8: ay 'abc' is not a decimal integer")
put(R, "bad_float_value.csv", rows_with(1, "5000,4003.5,94,37,2326,x,-1,12,-15,-21"), "7: ax '4003.5' is not a decimal integer")
put(R, "bad_space_in_value.csv", rows_with(1, "5000, 4003,94,37,2326,x,-1,12,-15,-21"), "7: ax ' 4003' is not a decimal integer")
put(R, "bad_empty_value.csv", rows_with(3, "15000,1,2,3,4,5,,7,8,9"), "9: gx '' is not a decimal integer")
put(R, "bad_sign_only.csv", rows_with(3, "15000,1,2,3,-,5,6,7,8,9"), "9: a0 '-' is not a decimal integer")
put(R, "bad_nan_value.csv", rows_with(4, "20000,NaN,95,36,2329,21.6,2,11,-14,-20"), "10: ax 'NaN' is not a decimal integer")
put(R, "bad_hex_value.csv", rows_with(4, "20000,0x10,95,36,2329,21.6,2,11,-14,-20"), "10: ax '0x10' is not a decimal integer")
put(R, "bad_out_of_range_pos.csv", rows_with(2, "10000,4005,100,2147483648,2332,,-1,19,-15,-22"), "8: az '2147483648' is out of signed 32-bit range")
put(R, "bad_out_of_range_neg.csv", rows_with(2, "10000,4005,100,33,2332,,-1,19,-15,-2147483649"), "8: g0 '-2147483649' is out of signed 32-bit range")
put(R, "bad_out_of_range_long.csv", rows_with(2, "10000,4005,100,33,2332,,-1,19," + "9" * 5000 + ",-2"), "8: gz '9999999999")
put(R, "bad_t_overflow.csv", rows_with(4, "18446744073709551616,4010,95,36,2329,21.6,2,11,-14,-20"), "10: t_us '18446744073709551616' is not an unsigned 64-bit integer")
put(R, "bad_t_negative.csv", rows_with(0, "-1,4006,91,34,2330,21.5,-3,10,-13,-21"), "6: t_us '-1' is not an unsigned 64-bit integer")
put(R, "bad_t_float.csv", rows_with(1, "5000.0,4003,94,37,2326,x,-1,12,-15,-21"), "7: t_us '5000.0' is not an unsigned")
put(R, "bad_t_repeated.csv", rows_with(2, "5000,4005,100,33,2332,,-1,19,-15,-22"), "8: t_us 5000 is not greater than the previous row's 5000")
put(R, "bad_t_decreasing.csv", rows_with(4, "12000,4010,95,36,2329,21.6,2,11,-14,-20"), "10: t_us 12000 is not greater than the previous row's 15000")
put(R, "bad_blank_between_rows.csv", PRE + HDR + ROWS[0] + "\n" + ROWS[1] + "\n\n" + ROWS[2] + "\n", "8: blank line between data rows")
put(R, "bad_blank_crlf_between_rows.csv", (PRE + HDR + ROWS[0] + "\n\n" + ROWS[1] + "\n").replace("\n", "\r\n"), "7: blank line between data rows")
put(R, "bad_nul_byte.csv", rows_with(3, "15000,1,2\x003,4,5,6,7,8,9"), "9: NUL byte in line")
put(R, "bad_cr_only_line_ends.csv", good.replace("\n", "\r"), "1: first line is not")
put(R, "bad_comment_after_header.csv", rows_with(1, "# comment"), "7: t_us '# comment' is not an unsigned")
put(R, "bad_long_line_70k.csv", rows_with(2, "10000," + "1" * 70000), "8: line is longer than 65536 bytes")
put(R, "bad_long_line_at_eof.csv", PRE + HDR + ROWS[0] + "\n" + "2" * 70000, "7: line is longer than 65536 bytes")

# ---- calibrations: good ideal, then bad variants (line of the offending field) ----
S3 = 0.5773502691896258
ACC_S = 4096 / 9.80665
GYR_S = 16.4 * 180 / 3.141592653589793
def quad(scale, pos=False):
    q = {"K": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "Kp": [S3, S3, S3], "K0": [S3, S3, S3],
         "scale": [scale] * 4, "bias": [0.0, 0.0, 0.0, 0.0]}
    if pos:
        q["pos_m"] = [[0.02, 0, 0], [0, 0.02, 0], [0, 0, 0.02], [0.02, 0.02, 0.02]]
        q["noise"] = [3.4, 3.4, 3.4, 3.4]
    return q
base = {"format": "sins-cal/1", "g_mps2": 9.80665, "accel": quad(ACC_S, True), "gyro": quad(GYR_S)}

def dump(d):
    return json.dumps(d, indent=2) + "\n"

def line_of(text, needle, after=None):
    """1-based line of the first line containing needle (after the line containing 'after')."""
    start = 0
    lines = text.split("\n")
    if after is not None:
        start = next(i for i, l in enumerate(lines) if after in l)
    return next(i for i, l in enumerate(lines) if i >= start and needle in l) + 1

C = cal_dir
good_cal = dump(base)
put(C, "good.json", good_cal)
put(C, "good_crlf.json", good_cal.replace("\n", "\r\n"))
put(C, "good_bom.json", b"\xef\xbb\xbf" + good_cal.encode())
put(C, "good_one_line.json", json.dumps(base) + "\n")
put(C, "good_extra_keys.json", dump(dict(base, report={"date": "2026-12-13", "rms": [1, 2]}, accel=dict(base["accel"], comment="x"))))
put(C, "good_no_gyro.json", dump({k: v for k, v in base.items() if k != "gyro"}))
# a g-sensitivity of zero (issue 23): given, but it changes no byte
put(C, "good_gsens_zero.json", dump(dict(base, gyro=dict(base["gyro"], gsens=[[0.0, 0.0, 0.0]] * 4))))
GS = [[1e-4, -2e-4, 3e-4], [0.0, 1e-4, 0.0], [2e-4, 0.0, -1e-4], [1e-4, 1e-4, 1e-4]]

def bad(name, d, needle, reason, after=None, elem=None):
    """elem: the index of the offending element of needle's array (indent 2:
    one number per line; rows of 3 numbers take 5 lines): the line of the
    element itself, as the admission reports it."""
    text = d if isinstance(d, str) else dump(d)
    line = line_of(text, needle, after) if needle else 1
    if elem is not None:
        line += 1 + elem * (5 if needle in ('"K"', '"pos_m"', '"gsens"') else 1)
    put(C, name, text, "%d: %s" % (line, reason))

def mod(f):
    d = json.loads(json.dumps(base))
    f(d)
    return d

put(C, "bad_empty.json", "", " empty file")
put(C, "bad_syntax_truncated.json", good_cal[: good_cal.index('"gyro"')], "")
with open(os.path.join(C, "bad_syntax_truncated.json.expect"), "w") as f:
    f.write("%d: \n" % (good_cal[: good_cal.index('"gyro"')].count("\n") + 1))
bad("bad_syntax_comma.json", good_cal.replace('"g_mps2": 9.80665,', '"g_mps2": 9.80665,,'), '"g_mps2"', "")
bad("bad_syntax_nan.json", good_cal.replace('"g_mps2": 9.80665', '"g_mps2": NaN'), '"g_mps2"', "")
bad("bad_syntax_inf.json", good_cal.replace('"g_mps2": 9.80665', '"g_mps2": Infinity'), '"g_mps2"', "")
bad("bad_overflow_number.json", good_cal.replace('"g_mps2": 9.80665', '"g_mps2": 1e999'), '"g_mps2"', "")
bad("bad_duplicated_key.json", good_cal.replace('"g_mps2": 9.80665,', '"g_mps2": 9.80665,\n  "g_mps2": 9.81,'), '"g_mps2": 9.81', "duplicate object key")
bad("bad_duplicated_nested_key.json", good_cal.replace('"Kp": [', '"K0": [1, 2, 3],\n    "Kp": [', 1), '"K0"', "duplicate object key", '"Kp"')
bad("bad_top_array.json", "[1, 2]\n", None, "top level is not a JSON object")
bad("bad_missing_format.json", mod(lambda d: d.pop("format")), None, "missing field 'format'")
bad("bad_wrong_format.json", mod(lambda d: d.update(format="sins-cal/2")), '"format"', 'format: expected "sins-cal/1"')
bad("bad_format_number.json", mod(lambda d: d.update(format=1)), '"format"', 'format: expected "sins-cal/1"')
bad("bad_missing_g.json", mod(lambda d: d.pop("g_mps2")), None, "g_mps2: missing field")
bad("bad_g_string.json", mod(lambda d: d.update(g_mps2="9.8")), '"g_mps2"', "g_mps2: is not a number")
bad("bad_g_out_of_range.json", mod(lambda d: d.update(g_mps2=1.62)), '"g_mps2"', "g_mps2: ")
bad("bad_accel_not_object.json", mod(lambda d: d.update(accel=[1])), '"accel"', "accel: must be an object")
bad("bad_missing_K.json", mod(lambda d: d["accel"].pop("K")), '"accel"', "accel.K: missing field")
bad("bad_missing_bias.json", mod(lambda d: d["gyro"].pop("bias")), '"gyro"', "gyro.bias: missing field")
bad("bad_missing_K0.json", mod(lambda d: d["gyro"].pop("K0")), '"gyro"', "gyro.K0: missing field")
bad("bad_scale_non_numeric.json", mod(lambda d: d["accel"]["scale"].__setitem__(2, "417")), '"scale"', "accel.scale: holds a value that is not a number")
bad("bad_scale_null.json", mod(lambda d: d["gyro"]["scale"].__setitem__(0, None)), '"scale"', "gyro.scale: holds a value that is not a number", '"gyro"')
bad("bad_bias_bool.json", mod(lambda d: d["accel"]["bias"].__setitem__(0, True)), '"bias"', "accel.bias: holds a value that is not a number")
bad("bad_K_non_numeric.json", mod(lambda d: d["accel"]["K"][1].__setitem__(1, "1")), '"K"', "accel.K: holds a value that is not a number")
bad("bad_scale_3_entries.json", mod(lambda d: d["accel"]["scale"].pop()), '"scale"', "accel.scale: must be an array of 4 numbers")
bad("bad_bias_5_entries.json", mod(lambda d: d["gyro"]["bias"].append(0)), '"bias"', "gyro.bias: must be an array of 4 numbers", '"gyro"')
bad("bad_Kp_scalar.json", mod(lambda d: d["accel"].update(Kp=0.5)), '"Kp"', "accel.Kp: must be an array of 3 numbers")
bad("bad_K_2_rows.json", mod(lambda d: d["accel"]["K"].pop()), '"K"', "accel.K: must be 3 rows of 3 numbers")
bad("bad_K_row_4.json", mod(lambda d: d["gyro"]["K"][0].append(0)), '"K"', "gyro.K: a row is not an array of 3 numbers", '"gyro"')
bad("bad_pos_3_rows.json", mod(lambda d: d["accel"]["pos_m"].pop()), '"pos_m"', "accel.pos_m: must be 4 rows of 3 numbers")
bad("bad_noise_2.json", mod(lambda d: d["accel"].update(noise=[1, 2])), '"noise"', "accel.noise: must be an array of 4 numbers")
bad("bad_K0_inconsistent.json", mod(lambda d: d["accel"]["K0"].__setitem__(1, S3 + 1e-6)), '"K0"', "accel.K0[1]: ", elem=1)
bad("bad_K_singular.json", mod(lambda d: d["gyro"]["K"].__setitem__(1, [1, 0, 0])), '"K"', "gyro.K: ", '"gyro"')
bad("bad_K_zero.json", mod(lambda d: d["accel"].update(K=[[0, 0, 0], [0, 0, 0], [0, 0, 0]])), '"K"', "accel.K[0]: ", elem=0)
bad("bad_K_not_unit.json", mod(lambda d: d["accel"]["K"].__setitem__(0, [2, 0, 0])), '"K"', "accel.K[0]: ", elem=0)
bad("bad_scale_negative.json", mod(lambda d: d["gyro"]["scale"].__setitem__(2, -1.0)), '"scale"', "gyro.scale[2]: ", '"gyro"', elem=2)
bad("bad_scale_zero.json", mod(lambda d: d["accel"]["scale"].__setitem__(0, 0.0)), '"scale"', "accel.scale[0]: ", elem=0)
bad("bad_scale_too_large.json", mod(lambda d: d["accel"]["scale"].__setitem__(3, ACC_S * 3)), '"scale"', "accel.scale[3]: ", elem=3)
bad("bad_scale_huge.json", mod(lambda d: d["accel"]["scale"].__setitem__(3, 1e300)), '"scale"', "accel.scale[3]: ", elem=3)
bad("bad_bias_huge.json", mod(lambda d: d["accel"]["bias"].__setitem__(1, 1e300)), '"bias"', "accel.bias[1]: ", elem=1)
bad("bad_pos_far.json", mod(lambda d: d["accel"]["pos_m"].__setitem__(0, [5.0, 0, 0])), '"pos_m"', "accel.pos_m[0]: ", elem=0)
# within 1 m, so every field check passes, but 0.9 m off its axis line the
# lever-arm coefficients do not fit their Q format at 200 Hz: the admission's
# dry run of the FDI set-up refuses it, at the field's line (issue 10)
bad("bad_pos_09m_lever.json", mod(lambda d: d["accel"]["pos_m"].__setitem__(1, [0.9, 0, 0])), '"pos_m"', "accel.pos_m: calibration does not fit the fixed-point formats")
bad("bad_noise_negative.json", mod(lambda d: d["accel"]["noise"].__setitem__(0, -1.0)), '"noise"', "accel.noise[0]: ", elem=0)
# gyro.gsens (issue 23): four rows of three, at most 0.01 rad/s per m/s^2, gyro only
def with_gs(g):
    return mod(lambda d: d["gyro"].update(gsens=g))
bad("bad_gsens_3_rows.json", with_gs(GS[:3]), '"gsens"', "gyro.gsens: must be 4 rows of 3 numbers")
bad("bad_gsens_scalar.json", with_gs(1e-4), '"gsens"', "gyro.gsens: must be 4 rows of 3 numbers")
bad("bad_gsens_row_2.json", with_gs(GS[:3] + [[1e-4, 1e-4]]), '"gsens"', "gyro.gsens: a row is not an array of 3 numbers")
bad("bad_gsens_string.json", with_gs(GS[:3] + [[1e-4, "1e-4", 1e-4]]), '"gsens"', "gyro.gsens: holds a value that is not a number")
bad("bad_gsens_in_accel.json", mod(lambda d: d["accel"].update(gsens=GS)), '"gsens"', "accel.gsens: only the gyro triad has a g-sensitivity")
bad("bad_gsens_too_large.json", with_gs(GS[:2] + [[2e-4, 0.0101, -1e-4]] + GS[3:]), '"gsens"',
    "gyro.gsens[2]: calibration gyro g-sensitivity is beyond 0.01 rad/s per m/s^2", elem=2)
bad("bad_gsens_negative_large.json", with_gs(GS[:3] + [[1e-4, 1e-4, -0.02]]), '"gsens"',
    "gyro.gsens[3]: calibration gyro g-sensitivity is beyond", elem=3)
bad("bad_huge_integer.json", good_cal.replace('"g_mps2": 9.80665', '"g_mps2": 1' + '0' * 400), '"g_mps2"', "")
put(C, "bad_nul_byte.json", good_cal.replace('"gyro"', '"gy\x00ro"'), "")
with open(os.path.join(C, "bad_nul_byte.json.expect"), "w") as f:
    f.write("%d: \n" % line_of(good_cal, '"gyro"'))
put(C, "bad_bom_twice.json", b"\xef\xbb\xbf\xef\xbb\xbf" + good_cal.encode(), "1: ")
put(C, "bad_trailing_garbage.json", good_cal + "{}\n", "%d: end of file expected" % (good_cal.count("\n") + 1))
