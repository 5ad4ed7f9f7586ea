# The VM suite's live DroneCAN case (issue 14), sourced by vm_suite.sh (its
# start_linux, stop_linux, pass, fail, $work, $py, $pulse, $pull):
#
# 11. sins-linux --can-proto dronecan read live on vcan0 by a node of the
#     reference implementation (PyPI dronecan, pinned, build/dronecan-venv;
#     tests/linux/vm_dronecan.py, node 100, on dronecan's own SocketCAN
#     driver and transfer layer): every frame part of a transfer dronecan
#     decoded (no transfer error), one RawIMU per interval of --decim rows
#     (20 at 100 Hz: 5 a second, which the Python node keeps up with),
#     each stamped with the time of its interval's last row, NodeStatus in
#     every second of the board clock, GetNodeInfo answered (name, version,
#     unique ID). In the middle of the run `sins-can config --node-id 50`
#     moves the board from node 42 to node 50 (kept in the store of case
#     7's calibration); a restart without options boots as node 50 in
#     DroneCAN mode, answers GetNodeInfo there and `sins-can config` reads
#     node ID 50 back.
#
# dronecan parses its DSDL at import: under TCG on a loaded machine that
# takes tens of seconds, and over 9p (a round trip per stat) minutes. So the
# package is unpacked into the guest's tmpfs first (from the tarball
# scripts/dronecan-venv.sh leaves in the venv, one read over 9p), and the
# board starts only once the node says it is ready.

dc_decim=20   # 5 intervals a second at 100 Hz: a light load for the Python node under TCG
dc_site=$(ls -d "$SINS_REPO"/build/dronecan-venv/lib/python3*/site-packages 2>/dev/null | head -1)
if [[ -z $dc_site || ! -d $dc_site/dronecan ]]; then
    fail "DroneCAN live" "no dronecan in build/dronecan-venv (scripts/dronecan-venv.sh makes it: make test runs it)"
else
    dc_py=/tmp/dronecan-py
    mkdir -p "$dc_py"
    if [[ -f $SINS_REPO/build/dronecan-venv/dronecan-pkg.tar ]]; then
        tar -C "$dc_py" -xf "$SINS_REPO/build/dronecan-venv/dronecan-pkg.tar"
    else
        cp -r "$dc_site/dronecan" "$dc_py/"
    fi
    rm -f "$work/dc.ready" "$work/dc.stop" "$work/dc.json"
    t_import=$SECONDS
    PYTHONPATH=$dc_py $py -u "$SINS_REPO/tests/linux/vm_dronecan.py" "$SINS_CAN" "$SINS_REPO/docs/can/dsdl/sins" \
        "$work/dc.ready" "$work/dc.stop" "$work/dc.json" 2> "$work/dc.err" &
    dcpid=$!
    for ((i = 0; i < 1200; i++)); do   # at most 600 s: the import under TCG
        [[ -f $work/dc.ready ]] && break
        kill -0 "$dcpid" 2>/dev/null || break
        sleep 0.5
    done
    echo "linux-vm: the dronecan node ready after $((SECONDS - t_import)) s"
    # a copy of case 7's calibrated store (CONFIG keeps a setting with the calibration)
    dc_store="$work/store11.bin"
    rm -f "$dc_store"
    [[ -s ${store:-} ]] && cp "$store" "$dc_store"
    if [[ ! -f $work/dc.ready ]]; then
        kill "$dcpid" 2>/dev/null; wait "$dcpid" 2>/dev/null
        fail "DroneCAN live" "the dronecan node did not start: $(tail -3 "$work/dc.err")"
    elif ! start_linux --can-proto dronecan --decim $dc_decim --store "$dc_store" --loop --out "$work/rows10a.csv"; then
        touch "$work/dc.stop"
        wait "$dcpid"
    else
        "$pulse" "$pull" 100000 100 > /dev/null &
        tpid=$!
        sleep 3
        t_cfg=$SECONDS
        cout=$(timeout 90 "$sc" config --can "$SINS_CAN" --node-id 50 2>&1)
        crc=$?
        echo "linux-vm: sins-can config --node-id 50 took $((SECONDS - t_cfg)) s"
        sleep 3
        kill "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null
        sleep 0.3
        stop_linux
        t_restart=$(date +%s.%N)
        rout="(no restart)"
        if start_linux --store "$dc_store" --loop --out "$work/rows10b.csv"; then
            "$pulse" "$pull" 100000 100 > /dev/null &
            tpid=$!
            sleep 3
            rout=$(timeout 90 "$sc" config --can "$SINS_CAN" 2>&1)
            sleep 1
            kill "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null
            sleep 0.3
            stop_linux
        fi
        touch "$work/dc.stop"
        wait "$dcpid"
        if [[ $crc -eq 0 ]] && grep -q "protocol dronecan, decimation $dc_decim, node ID 50, .*kept in the store" <<< "$cout" &&
            grep -q "protocol dronecan, decimation $dc_decim, node ID 50," <<< "$rout"; then
            pass "node ID by CONFIG: '$cout'; after a restart without options: '$rout'"
        else
            fail "node ID by CONFIG" "rc=$crc '$cout'; after a restart '$rout' (store: ${store:-none})"
        fi
        if out=$($py - "$work/dc.json" "$work/rows10a.csv" "$work/rows10b.csv" "$dc_decim" "$t_restart" "$rate" <<'PYEOF'
import json, os, sys
st = json.load(open(sys.argv[1]))
runs = [[int(l.split(",")[0]) for l in open(p).read().splitlines()] if os.path.exists(p) else [] for p in sys.argv[2:4]]
decim, t_restart, rate = int(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6])
why = []
# every frame belongs to a transfer dronecan decoded
per = {"raw_imu": 7, "fdi": 1, "node_status": 1, "time_sync": 1}
nodes = st["nodes"]
for nid, d in nodes.items():
    for k, f in per.items():
        if d["frames"].get(k, 0) != f * d["transfers"].get(k, 0):
            why.append("node %s %s: %d frames for %d transfers decoded" % (nid, k, d["frames"].get(k, 0),
                                                                           d["transfers"].get(k, 0)))
    if d["transfers"].get("fdi", 0) != d["transfers"].get("raw_imu", 0):
        why.append("node %s: %d FdiStatus for %d RawIMU" % (nid, d["transfers"].get("fdi", 0),
                                                            d["transfers"].get("raw_imu", 0)))
if st["errors"]:
    why.append("%d transfer errors: %s" % (len(st["errors"]), st["errors"][:2]))
if st["other_frames"]:
    why.append("%d frames of other data types" % st["other_frames"])
if sorted(nodes) != ["42", "50"]:
    why.append("nodes heard: %s, want 42 then 50" % sorted(nodes))
# one RawIMU per interval of decim rows, stamped with its last row's time; 42 first, then 50 only
want = [r[decim * k + decim - 1] for r in runs for k in range(len(r) // decim)]
raw = st["raw"]
ts = [r[1] for r in raw]
if ts != want:
    bad = next((k for k in range(min(len(ts), len(want))) if ts[k] != want[k]), min(len(ts), len(want)))
    why.append("%d RawIMU for %d intervals of %d + %d rows; first difference at %d: %s vs %s"
               % (len(ts), len(want), len(runs[0]), len(runs[1]), bad, ts[bad:bad + 1], want[bad:bad + 1]))
src = [r[0] for r in raw]
n42 = src.count(42)
if n42 < 10 or src != [42] * n42 + [50] * (len(src) - n42) or len(src) - n42 < 10:
    why.append("RawIMU sources: %d from 42 then %d others, not 42 then 50 only" % (n42, len(src) - n42))
# the integration interval: the interval's steps between rows, each clipped
# to two sample periods of the recording (samples lost: incr.c), 0 first
dt_max = (2000000 + rate - 1) // rate
dts = []
for r in runs:
    steps = [0] + [min(b - a, dt_max) for a, b in zip(r, r[1:])]
    dts += [sum(steps[decim * k:decim * k + decim]) for k in range(len(r) // decim)]
if [x[2] for x in raw] != dts:
    bad = next((k for k in range(min(len(raw), len(dts))) if raw[k][2] != dts[k]), 0)
    why.append("integration interval %d: %s us, the rows' steps %s us" % (bad, raw[bad][2:3], dts[bad:bad + 1]))
# NodeStatus (and GlobalTimeSync) in every second of the board clock, per node and run
segs = {}
for nid, up, health, mode, rx in st["status"]:
    segs.setdefault((nid, rx > t_restart), []).append((up, rx))
gap = 0.0
for key, v in sorted(segs.items()):
    up = [u for u, _ in v]
    if any(b - a != 1 for a, b in zip(up, up[1:])):
        why.append("node %d run %d: NodeStatus uptimes %s" % (key[0], key[1] + 1, up))
    gap = max([gap] + [b - a for (_, a), (_, b) in zip(v, v[1:])])
if sorted(segs) != [(42, False), (50, False), (50, True)] or min(len(v) for v in segs.values()) < 2:
    why.append("NodeStatus by node and run: %s" % {k: len(v) for k, v in segs.items()})
if gap > 1.5:
    why.append("NodeStatus received %.2f s apart" % gap)
for nid, d in nodes.items():
    if d["transfers"].get("time_sync", 0) != d["transfers"].get("node_status", 0):
        why.append("node %s: %d GlobalTimeSync for %d NodeStatus" % (nid, d["transfers"].get("time_sync", 0),
                                                                     d["transfers"].get("node_status", 0)))
uid = list(b"sins-imu") + [0] * 7 + [1]
for nid in ("42", "50"):
    info = nodes.get(nid, {}).get("info")
    if not isinstance(info, dict) or info["name"] != "org.sins-imu.board" or info["sw"] != [1, 4] or \
            info["hw"] != [1, 0] or info["uid"] != uid or info["from"] != int(nid) or nodes[nid]["info_frames"] != 9:
        why.append("GetNodeInfo of node %s: %r" % (nid, info))
if why:
    print("; ".join(why))
    sys.exit(1)
frames = sum(sum(d["frames"].values()) + d["info_frames"] for d in nodes.values())
info = nodes["50"]["info"]
print("%d RawIMU (%d from node 42, then %d from node 50; one per %d of %d + %d rows, stamped with their last row), "
      "NodeStatus in every second (%s; received at most %.2f s apart), GlobalTimeSync with each; %d frames, every "
      "one in a decoded transfer, 0 transfer errors; GetNodeInfo of 42 and 50: '%s' %d.%d, unique ID %s" %
      (len(ts), n42, len(ts) - n42, decim, len(runs[0]), len(runs[1]),
       ", ".join("node %d run %d: %d" % (k[0], k[1] + 1, len(v)) for k, v in sorted(segs.items())), gap, frames,
       info["name"], info["sw"][0], info["sw"][1], bytes(info["uid"]).hex()))
PYEOF
        ); then
            pass "DroneCAN live, python-dronecan node 100: $out"
        else
            fail "DroneCAN live" "$out $(tail -3 "$work/dc.err")"
        fi
    fi
fi
