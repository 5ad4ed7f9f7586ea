#!/usr/bin/env python3
"""A node of the reference DroneCAN implementation (PyPI dronecan, pinned,
build/dronecan-venv) live on a SocketCAN bus, reading sins-linux boards:

  vm_dronecan.py IFACE DSDL_DIR READY_FILE STOP_FILE OUT.json

Imports dronecan (its DSDL parse takes tens of seconds under TCG), opens
dronecan's own SocketCAN driver (dronecan.driver.SocketCAN: a raw socket
with CAN_RAW_FD_FRAMES, which vcan accepts) as node 100 and touches
READY_FILE. From then on every frame and every transfer goes through
dronecan's transfer layer (dronecan.node.Node: reassembly, toggle, tail,
transfer CRC with the data type signature, DSDL decoding). Every node
heard in a NodeStatus is asked GetNodeInfo once. It runs until STOP_FILE
appears, then drains the socket, waits for the answers and writes one JSON
object to OUT.json: per source node the frames received (counted by a
driver I/O hook, below the transfer layer) and the transfers decoded, per
data type, and its GetNodeInfo answer; the transfer errors dronecan raised;
in arrival order every RawIMU (node, timestamp, integration interval) and
every NodeStatus (node, uptime, health, mode, the kernel's receive time).
Exit 0, or 2 for bad usage.
"""
import json
import os
import socket
import sys
import time


def main(argv):
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    iface, dsdl, ready, stop, out = argv
    import dronecan  # parses the distribution's DSDL

    raw_imu_t = dronecan.uavcan.equipment.ahrs.RawIMU
    status_t = dronecan.uavcan.protocol.NodeStatus
    sync_t = dronecan.uavcan.protocol.GlobalTimeSync
    info_t = dronecan.uavcan.protocol.GetNodeInfo
    # The vendor type only: the distribution's are loaded already and a
    # second parse of them would double the start-up. load_dsdl rebuilds the
    # top-level namespaces from what it parsed, so they are put back after.
    top = {n: getattr(dronecan, n) for n in ("uavcan", "dronecan", "ardupilot", "com", "cuav")}
    dronecan.load_dsdl(dsdl, exclude_dist=True)
    for n, ns in top.items():
        setattr(dronecan, n, ns)
    fdi_t = dronecan.TYPENAMES["sins.FdiStatus"]

    drv = dronecan.driver.SocketCAN(iface)
    # A deep receive queue: the node may lag behind the bus under TCG; the
    # frames wait in the kernel instead of being dropped (root: FORCE).
    try:
        drv.socket.setsockopt(socket.SOL_SOCKET, getattr(socket, "SO_RCVBUFFORCE", 33), 16 << 20)
    except OSError:
        drv.socket.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 16 << 20)
    node = dronecan.node.Node(drv, node_id=100)

    names = {raw_imu_t.default_dtid: "raw_imu", fdi_t.default_dtid: "fdi", status_t.default_dtid: "node_status",
             sync_t.default_dtid: "time_sync"}
    # Everything per source node (the board changes its node ID when told)
    st = {"nodes": {}, "errors": [], "raw": [], "status": [], "other_frames": 0}

    def per(nid):
        return st["nodes"].setdefault(str(nid), {"frames": {}, "transfers": {}, "info": None, "info_frames": 0})

    def frame_hook(direction, frame):
        if direction != "rx" or not frame.extended:
            return
        d = per(frame.id & 0x7F)
        if frame.id & 0x80:  # a service frame: the GetNodeInfo answers
            d["info_frames"] += 1
            return
        name = names.get((frame.id >> 8) & 0xFFFF)
        if name is None:
            st["other_frames"] += 1
        else:
            d["frames"][name] = d["frames"].get(name, 0) + 1

    drv.add_io_hook(frame_hook)

    def count(e, name):
        d = per(e.transfer.source_node_id)["transfers"]
        d[name] = d.get(name, 0) + 1

    def on_raw(e):
        count(e, "raw_imu")
        st["raw"].append([e.transfer.source_node_id, e.message.timestamp.usec,
                          round(e.message.integration_interval * 1e6)])

    def on_fdi(e):
        count(e, "fdi")

    def on_status(e):
        count(e, "node_status")
        st["status"].append([e.transfer.source_node_id, e.message.uptime_sec, e.message.health, e.message.mode,
                             e.transfer.ts_real])

    def on_sync(e):
        count(e, "time_sync")

    def on_info_of(nid):
        def on_info(e):
            if e is None:
                per(nid)["info"] = "timeout"
                return
            r = e.response
            per(nid)["info"] = {"name": "".join(chr(c) for c in r.name),
                                "sw": [r.software_version.major, r.software_version.minor],
                                "hw": [r.hardware_version.major, r.hardware_version.minor],
                                "uid": [int(c) for c in r.hardware_version.unique_id],
                                "health": r.status.health, "mode": r.status.mode,
                                "from": e.transfer.source_node_id}
        return on_info

    node.add_handler(raw_imu_t, on_raw)
    node.add_handler(fdi_t, on_fdi)
    node.add_handler(status_t, on_status)
    node.add_handler(sync_t, on_sync)

    def spin(t):
        try:
            node.spin(t)
        except dronecan.transport.TransferError as ex:  # dronecan refused a transfer
            st["errors"].append(str(ex))

    with open(ready, "w") as f:
        f.write("%d\n" % os.getpid())
    asked = set()
    while not os.path.exists(stop):
        spin(0.05)
        for nid in {s[0] for s in st["status"]} - asked:  # a node heard: GetNodeInfo, once
            node.request(info_t.Request(), nid, on_info_of(nid), timeout=120)
            asked.add(nid)
    # drain what the kernel still holds, and wait for the answers (or their timeouts)
    end = time.monotonic() + 15
    while time.monotonic() < end and any(per(n)["info"] is None for n in asked):
        spin(0.05)
    spin(0)
    node.close()
    with open(out + ".tmp", "w") as f:
        json.dump(st, f)
    os.replace(out + ".tmp", out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
