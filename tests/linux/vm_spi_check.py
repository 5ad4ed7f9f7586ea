#!/usr/bin/python3
"""Checks of the SPI fault run of tests/linux/vm_spi.sh (in the guest).

  vm_spi_check.py REC.csv ROWS.csv MODEL.json LO HI

REC: the recording served; ROWS: sins-linux's output rows (--out); MODEL:
spi-model's --stats (lost_rows: the rows whose packet each chip's full FIFO
dropped); chip B was silent for rows LO..HI. Rows are 0-based indices of
REC's data rows, found by their time. Two lines on stdout, each "ok: ..."
or "FAIL: ...":
  overflow  the rows missing from ROWS are exactly chip A's lost rows, and
            every row's time is one of REC's;
  chip B    flag 18 (A0, G0 read errors) on exactly: the rows whose chip B
            packet only chip B lost, and one run of rows from at most a
            FIFO before LO (read with chip B's first bad read) through the
            silence until its re-initialisation (at most 250 rows after HI).
Exit 0 when both hold, 1 otherwise.
"""
import json
import sys

FLAG_READ_ERROR = 1 << 18
FIFO_PKTS = 102


def main(argv):
    rec, rows_path, model, lo, hi = argv[0], argv[1], argv[2], int(argv[3]), int(argv[4])
    times = []
    with open(rec, encoding="utf-8") as f:
        header = True
        for line in f:
            if line.startswith("#"):
                continue
            if header:
                header = False
                continue
            if line.strip():
                times.append(line.split(",", 1)[0])
    index = {t: i for i, t in enumerate(times)}
    present, flagged, bad_t = set(), set(), 0
    with open(rows_path, encoding="utf-8") as f:
        for line in f:
            p = line.strip().split(",")
            i = index.get(p[0])
            if i is None:
                bad_t += 1
                continue
            present.add(i)
            if int(p[-1], 16) & FLAG_READ_ERROR:
                flagged.add(i)
    st = json.load(open(model, encoding="utf-8"))
    lost_a = set(st["chips"][0]["lost_rows"])
    lost_b = set(st["chips"][1]["lost_rows"])
    ok = True

    missing = set(range(len(times))) - present
    if bad_t or missing != lost_a or not lost_a:
        ok = False
        print("FAIL: overflow: %d rows at a time not in the recording; missing %d rows, chip A lost %d "
              "(missing not lost: %s; lost not missing: %s)"
              % (bad_t, len(missing), len(lost_a), sorted(missing - lost_a)[:8], sorted(lost_a - missing)[:8]))
    else:
        print("ok: overflow: the %d rows missing are exactly those chip A's full FIFO dropped (%d-%d), "
              "every row at its recording time" % (len(missing), min(missing), max(missing)))

    only_b = lost_b - lost_a
    run = sorted(flagged - only_b)
    contiguous = bool(run) and run[-1] - run[0] + 1 == len(run)
    if not (only_b <= flagged and contiguous and lo - FIFO_PKTS <= run[0] <= lo and hi < run[-1] <= hi + 250):
        ok = False
        print("FAIL: chip B: flag 18 on %d rows; packets only chip B lost %d (flagged %d); the rest %s"
              % (len(flagged), len(only_b), len(only_b & flagged),
                 "from %d to %d, %d rows" % (run[0], run[-1], len(run)) if run else "none"))
    else:
        print("ok: chip B: flag 18 on rows %d-%d (silent %d-%d; re-initialised after it) and on the %d rows "
              "whose packet only chip B's full FIFO dropped, on no other" % (run[0], run[-1], lo, hi, len(only_b)))
    return 0 if ok else 1


if __name__ == "__main__":
    if len(sys.argv) != 6:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1:]))
