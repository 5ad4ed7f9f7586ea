#!/usr/bin/python3 -I
"""make demo, section 5: the board calibrates itself over CAN, gyros
included (issue 12 item 4), then flies with that calibration.

The demo board (its JSON from scripts/demo.sh) is turned by hand through
eleven faces (the six of the method, then five more reached by turns about
other axes), held 3 s on each, then flies the demo's flight profile (no
fault) and comes to a tilted rest: one recording. A command log drives the
board's own procedure over CAN as `sins-can calibrate` would (ENTER, a
CAPTURE on each face, UNLOCK + COMPUTE, UNLOCK + COMMIT, READ_CAL of every
page), and sins-replay runs the unchanged firmware over it: the calibration
the board computes and commits is the one in force for the flight. The
report gives what the board says (EV_GYRO), the calibration read back
(READ_CAL, decoded by sins-can's own page decoder) against the simulated
truth, and both parity checks' alarms in the turns of the flight. The same
recording with the six faces only (gyro axes left nominal) shows what the
gyro parity check does without the fit, and a second recording with a
small gyro bias step in the flight how soon each calibration flags it.
  demo_boardcal.py BIN OUT SEED SRC_ROOT
Prints the section on stdout, progress on stderr. Exit 0; 1 when the turns
are not quiet with the board's calibration (the bare-root test reads the
report line)."""
import importlib.machinery
import importlib.util
import json
import math
import os
import subprocess
import sys

FACES = ["+x", "-x", "+y", "-y", "+z", "-z", "+x", "+y", "+z", "-x", "-y"]
HOLD_S, MOVE_S = 3.0, 1.5          # each face held 3 s; turned by hand in 1.5 s
PERIOD_S = HOLD_S + MOVE_S          # face p is still from p * PERIOD_S
ENTER, CAPTURE, COMPUTE, COMMIT, READ_CAL, UNLOCK = 1, 2, 3, 4, 7, 9
EV_POSE, EV_GYRO = 0x41, 0x43
CMD_ID, REPLY_ID = 0x110, 0x111
BOARD = "tests/board/data/board_gyro.scenario.json"  # its board; the segments are the demo's
FAULT_COUNTS, FAULT_IN_FLIGHT_S = 20, 7.5   # a small gyro.y bias step, 7.5 s into the flight
TURN_DPS = 3.0                      # a row is in a turn when the true rate exceeds this


def load_sins_can(bin_dir):
    """sins-can (build/host/bin, a configured copy of host-sim/clients/sins_can.py) as a module."""
    loader = importlib.machinery.SourceFileLoader("sins_can", os.path.join(bin_dir, "sins-can"))
    spec = importlib.util.spec_from_loader("sins_can", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


def nonce(k):
    """sins-replay's deterministic nonce of the k-th UNLOCK (a real board's
    are its own, which sins-can reads from UNLOCK's reply)."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "can"))
    from canlib import nonce_mix  # the one copy of firmware upload_nonce_mix
    return nonce_mix(k)


def command_log(sc, path, n_faces, commit_after_s):
    """The commands of the procedure for the first n_faces faces; returns the COMMIT time (s)."""
    lines, ctr = [], 0

    def cmd(t_s, code, aux=0, arg=0):
        nonlocal ctr
        d = bytearray([code, (ctr & 15) << 4, aux]) + arg.to_bytes(4, "little") + bytes(1)
        d[7] = sc.frame_crc(CMD_ID, d)
        t_us = int(round(t_s * 1e6))
        lines.append("(%d.%06d) can0 %03X#%s\n" % (t_us // 1000000, t_us % 1000000, CMD_ID, d.hex().upper()))
        ctr += 1
    cmd(0.05, ENTER)
    for p in range(n_faces):
        cmd(p * PERIOD_S + 0.4, CAPTURE)
    t_compute = (n_faces - 1) * PERIOD_S + 2.8
    t_commit = t_compute + commit_after_s
    cmd(t_compute - 0.02, UNLOCK)
    cmd(t_compute, COMPUTE, arg=nonce(1))
    cmd(t_commit - 0.02, UNLOCK)
    cmd(t_commit, COMMIT, arg=nonce(2))
    for k in range(sc.CAL_PAGES):
        cmd(t_commit + 0.3 + 0.005 * k, READ_CAL, aux=k)
    with open(path, "w") as f:
        f.writelines(lines)
    return t_commit


def replies(sc, path):
    out = []
    with open(path) as f:
        for line in f:
            fr = sc.parse_candump_line(line)
            if fr and fr[2] == REPLY_ID:
                d = fr[3]
                out.append((fr[0], d[0], d[1] & 15, d[2], int.from_bytes(d[3:7], "little")))
    return out


def board_description(truth, scen):
    """What the board knows before its calibration, as the calibration in
    force (sins-cal/1): nominal axes and scales, zero biases, the datasheet's
    noise and the accelerometers' positions from the board's layout
    (sins-sim's, board_radius_m). COMPUTE replaces the axes, scales, biases
    and noise and keeps the positions (cal_six_compute), so the lever arms
    are compensated in flight (docs/fdi.md, section 2)."""
    g = truth["g_mps2"]
    d = 1.0 / math.sqrt(3.0)  # the firmware's ideal diagonal, bit for bit (docs/fdi.md: nominal gyro axes)
    nom = {"accel": scen["accel_lsb_per_g"] / g, "gyro": scen["gyro_lsb_per_dps"] * 180.0 / math.pi}
    desc = {"format": "sins-cal/1", "g_mps2": g,
            "source": "demo: the board's description (nominal axes and scales, layout positions)"}
    for tri in ("accel", "gyro"):
        q = {"K": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], "Kp": [d] * 3, "K0": [d] * 3,
             "scale": [nom[tri]] * 4, "bias": [0.0] * 4, "noise": truth[tri]["noise"]}
        if tri == "accel":
            q["pos_m"] = truth[tri]["pos_m"]
        desc[tri] = q
    return desc


def read_rows(path):
    with open(path) as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    head = lines[0].strip().split(",")
    return head, [ln.rstrip("\n").split(",") for ln in lines[1:]]


def angle(u, v):
    c = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    return math.atan2(math.sqrt(sum(x * x for x in c)), sum(a * b for a, b in zip(u, v)))


def main():
    bin_dir, out, seed, root = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
    sc = load_sins_can(bin_dir)
    with open(os.path.join(root, BOARD)) as f:
        scen = json.load(f)
    segs = [{"type": "static", "face_up": FACES[0], "duration_s": HOLD_S}]
    segs += [{"type": "static", "face_up": f, "move_s": MOVE_S, "duration_s": HOLD_S} for f in FACES[1:]]
    segs += [{"type": "static", "face_up": FACES[-1], "duration_s": 4.0},  # COMPUTE, COMMIT, READ_CAL
             {"type": "static", "face_up": "+z", "move_s": MOVE_S, "duration_s": 2.0},
             {"type": "flight", "duration_s": 20.0},
             {"type": "static", "rpy_deg": [35, 30, 0], "move_s": 2.0, "duration_s": 4.0}]
    scen.update({"format": "sins-scenario/1", "seed": seed + 5, "segments": segs,
                 "name": "demo: calibrated by the board itself (eleven faces turned by hand), then the flight"})
    scn, rec = os.path.join(out, "boardcal.scenario.json"), os.path.join(out, "boardcal.csv")
    truth_cal, truth_csv = os.path.join(out, "boardcal.true.cal.json"), os.path.join(out, "boardcal.truth.csv")
    with open(scn, "w") as f:
        json.dump(scen, f, indent=1)
    dur = sum(s.get("move_s", 0) + s["duration_s"] for s in segs)
    print("demo: simulating the board turned by hand through eleven faces, then the flight (%.1f s at %d Hz)"
          % (dur, scen["rate_hz"]), file=sys.stderr)
    subprocess.run([bin_dir + "/sins-sim", scn, "-o", rec, "--truth", truth_csv, "--cal-out", truth_cal], check=True)
    truth = json.load(open(truth_cal))
    desc = board_description(truth, scen)
    desc_path = os.path.join(out, "boardcal.desc.cal.json")
    with open(desc_path, "w") as f:
        json.dump(desc, f, indent=1)
    # the truth's rate per row: the turns of the flight
    th, tr = read_rows(truth_csv)
    wi = [th.index(c) for c in ("wx", "wy", "wz")]
    rate = {int(r[0]): math.sqrt(sum(float(r[i]) ** 2 for i in wi)) for r in tr}
    t_fly = (len(FACES) - 1) * PERIOD_S + HOLD_S + 4.0   # the end of the calibration stills

    runs = {}
    for tag, n_faces, after in (("board", len(FACES), 1.5), ("six", 6, 0.15)):
        log, can_out = os.path.join(out, "boardcal_%s.in.log" % tag), os.path.join(out, "boardcal_%s.out.log" % tag)
        t_commit = command_log(sc, log, n_faces, after)
        print("demo: sins-replay over CAN: the board's procedure with %d faces, COMMIT, then the flight" % n_faces,
              file=sys.stderr)
        res = os.path.join(out, "boardcal_%s.out.csv" % tag)
        subprocess.run([bin_dir + "/sins-replay", "--cal", desc_path, "--can-in", log, "--can-out", can_out, rec, "-o", res], check=True)
        rs = replies(sc, can_out)
        head, rows = read_rows(res)
        ti, fi, rai, rgi = head.index("t_us"), head.index("flags"), head.index("ra"), head.index("rg")
        turn = [r for r in rows if int(r[ti]) >= t_fly * 1e6 and rate.get(int(r[ti]), 0) > math.radians(TURN_DPS)]
        after_commit = [r for r in rows if int(r[ti]) > (t_commit + 0.1) * 1e6]
        fl = [int(r[fi], 16) for r in turn]
        runs[tag] = {
            "replies": rs, "n_turn": len(turn), "n_after": len(after_commit),
            "acc_turn": sum(1 for f in fl if f & 1), "gyr_turn": sum(1 for f in fl if f & 2),
            "acc_after": sum(1 for r in after_commit if int(r[fi], 16) & 1),
            "gyr_after": sum(1 for r in after_commit if int(r[fi], 16) & 2),
            "ra_rms": math.sqrt(sum(float(r[rai]) ** 2 for r in turn) / max(1, len(turn))),
            "rg_rms": math.sqrt(sum(float(r[rgi]) ** 2 for r in turn) / max(1, len(turn))),
            "nocal": sum(1 for r in after_commit if int(r[fi], 16) & 0x8000),
            "nominal": sum(1 for f in fl if f & 0x80000000)}

    # the same board with a small gyro fault in the flight: how soon each calibration's gyro check sees it
    t_fault = t_fly + MOVE_S + 2.0 + FAULT_IN_FLIGHT_S
    fscn, frec = os.path.join(out, "boardcal_fault.scenario.json"), os.path.join(out, "boardcal_fault.csv")
    scen["faults"] = [{"sensor": "gyro.y", "kind": "bias_step", "t_s": t_fault, "value": FAULT_COUNTS}]
    with open(fscn, "w") as f:
        json.dump(scen, f, indent=1)
    print("demo: the same with a gyro.y bias step of %d counts at %.1f s, both calibrations" % (FAULT_COUNTS, t_fault),
          file=sys.stderr)
    subprocess.run([bin_dir + "/sins-sim", fscn, "-o", frec], check=True)
    for tag in ("board", "six"):
        res = os.path.join(out, "boardcal_fault_%s.out.csv" % tag)
        subprocess.run([bin_dir + "/sins-replay", "--cal", desc_path, "--can-in",
                        os.path.join(out, "boardcal_%s.in.log" % tag), frec, "-o", res], check=True)
        head, rows = read_rows(res)
        ti, fi = head.index("t_us"), head.index("flags")
        hit = [int(r[ti]) for r in rows if int(r[ti]) >= t_fault * 1e6 and int(r[fi], 16) & 2]
        runs[tag]["detect_s"] = (hit[0] * 1e-6 - t_fault) if hit else None

    b = runs["board"]
    rs = b["replies"]
    poses = [r for r in rs if r[1] == EV_POSE]
    comp = [r for r in rs if r[1] == COMPUTE]
    gyro = [r for r in rs if r[1] == EV_GYRO]
    com = [r for r in rs if r[1] == COMMIT]
    pages = {r[3]: r[4] for r in rs if r[1] == READ_CAL and r[2] == 0}
    print()
    print("5. The board calibrates itself, gyros included (issue 12 item 4), then flies")
    print("   %d faces turned by hand (the six of the method, then +x, +y, +z, -x, -y: turns about all three axes),"
          % len(FACES))
    print("   %.0f s each, driven over CAN by a command log as `sins-can calibrate` does (ENTER, CAPTURE per face,"
          % HOLD_S)
    print("   UNLOCK + COMPUTE, UNLOCK + COMMIT, READ_CAL); sins-replay runs the firmware; the committed")
    print("   calibration flies the demo's flight (20 s, no fault). Files: boardcal.*")
    print("   captures: %s; turns recorded: %d" % (
        " ".join("OK" if r[2] == 0 else "REPEATED" if r[2] == 3 else "err%d" % r[2] for r in poses),
        (poses[-1][4] >> 8) & 0xFF if poses else 0))
    if comp:
        print("   COMPUTE: err %d, eq. 9 max %.6f m/s^2, reply %.0f ms after the command (the gyro fit)"
              % (comp[0][2], comp[0][4] * 1e-6, (comp[0][0] - ((len(FACES) - 1) * PERIOD_S + 2.8)) * 1e3))
    if gyro:
        g = gyro[0]
        what = {0: "fitted from %d turns, RMS turn residual %d urad" % (g[3], g[4]),
                6: "INCOMPLETE: %d more turns%s" % (g[3] & 0x7F, ", about other axes" if g[3] & 0x80 else ""),
                8: "the fit failed (RMS %d urad)" % g[4]}.get(g[2], "error %d" % g[2])
        print("   EV_GYRO: %s" % what)
    else:
        print("   EV_GYRO: none")
    if com:
        print("   COMMIT: err %d, slot %d, sequence %d" % (com[0][2], com[0][3], com[0][4]))
    ok_cal = len(pages) == sc.CAL_PAGES
    if ok_cal:
        cal = sc.cal_of_pages([pages[k] for k in range(sc.CAL_PAGES)])
        print("   read back (READ_CAL, float32) against the truth:")
        print("   sensor            axis err [urad]   scale err [ppm]   bias err [counts]")
        for tri in ("accel", "gyro"):
            f, t = cal[tri], truth[tri]
            for i, n in enumerate("xyz0"):
                a = angle(f["K"][i] if i < 3 else f["Kp"], t["K"][i] if i < 3 else t["Kp"])
                print("   board %s.%s %18.1f %17.0f %19.2f" % (tri, n, a * 1e6, (f["scale"][i] / t["scale"][i] - 1) * 1e6,
                                                         f["bias"][i] - t["bias"][i]))
    else:
        print("   read back: %d of %d READ_CAL pages" % (len(pages), sc.CAL_PAGES))
    six = runs["six"]
    print("   parity alarms in the flight's turns (%d rows with |w| > %g deg/s), rows with flag bit 0 / bit 1:"
          % (b["n_turn"], TURN_DPS))
    print("     board's calibration (gyros fitted): accel %d, gyro %d (ra rms %.5f m/s^2, rg rms %.6f rad/s)"
          % (b["acc_turn"], b["gyr_turn"], b["ra_rms"], b["rg_rms"]))
    print("     six faces only (gyro axes nominal): accel %d, gyro %d (ra rms %.5f m/s^2, rg rms %.6f rad/s)"
          % (six["acc_turn"], six["gyr_turn"], six["ra_rms"], six["rg_rms"]))
    print("     (flag 31, nominal gyro axes: the gyro check allows 2 %% of |w| in turns, on %d of those rows with the"
          % six["nominal"])
    print("     six faces only, on %d with the board's fit: its residual is %.1f times smaller)"
          % (b["nominal"], six["rg_rms"] / max(b["rg_rms"], 1e-12)))
    print("   after COMMIT, all %d rows: accel %d, gyro %d alarm rows; flag 15 (no calibration) on %d"
          % (b["n_after"], b["acc_after"], b["gyr_after"], b["nocal"]))

    def when(x):
        return "never" if x is None else "%.3f s after it" % x
    print("   a gyro.y bias step of %d counts (%.2f deg/s) %.1f s into the flight (boardcal_fault.*): gyro parity"
          % (FAULT_COUNTS, FAULT_COUNTS / scen["gyro_lsb_per_dps"], FAULT_IN_FLIGHT_S))
    print("     flagged %s with the board's calibration, %s with the six faces only"
          % (when(b["detect_s"]), when(six["detect_s"])))
    quiet = (ok_cal and gyro and gyro[0][2] == 0 and com and com[0][2] == 0 and b["n_turn"] > 0 and
             b["acc_turn"] == 0 and b["gyr_turn"] == 0 and b["nocal"] == 0 and b["detect_s"] is not None)
    if quiet:
        print("   board's own calibration: both parity checks quiet in the turns")
    else:
        print("   board's own calibration: NOT QUIET in the turns (or not committed): see above")
    return 0 if quiet else 1


if __name__ == "__main__":
    sys.exit(main())
