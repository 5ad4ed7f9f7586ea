#!/usr/bin/env python3
"""A DroneCAN node of the reference implementation (PyPI dronecan, pinned,
build/dronecan-venv) on a live bus, reading a sins-linux board:

  vm_dronecan.py IFACE BOARD_NODE SECONDS DSDL_DIR

Runs node 100 for SECONDS: counts RawIMU, sins.FdiStatus, NodeStatus and
GlobalTimeSync from BOARD_NODE through dronecan's own transfer reassembly
and decoding (a transfer with a bad CRC, toggle or tail is dropped by it,
so the counts are of good transfers), asks GetNodeInfo once the board is
heard, and prints one JSON line: the counts, the RawIMU integration
intervals and timestamps, the NodeStatus uptimes, the GetNodeInfo answer.
Exit 0, or 2 for bad usage.
"""
import json
import sys
import time

import dronecan


def main(argv):
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    iface, board, secs, dsdl = argv[0], int(argv[1]), float(argv[2]), argv[3]
    dronecan.load_dsdl(dsdl)
    node = dronecan.make_node(iface, node_id=100)
    st = {"raw_imu": 0, "fdi": 0, "node_status": 0, "time_sync": 0, "raw_dt_us": [], "raw_ts_us": [],
          "uptime_s": [], "health": [], "info": None}

    def mine(e):
        return e.transfer.source_node_id == board

    def on_raw(e):
        if mine(e):
            st["raw_imu"] += 1
            st["raw_dt_us"].append(round(e.message.integration_interval * 1e6))
            st["raw_ts_us"].append(e.message.timestamp.usec)

    def on_fdi(e):
        st["fdi"] += mine(e)

    def on_status(e):
        if mine(e):
            st["node_status"] += 1
            st["uptime_s"].append(e.message.uptime_sec)
            st["health"].append(e.message.health)

    def on_sync(e):
        st["time_sync"] += mine(e)

    def on_info(e):
        if e is None:
            st["info"] = "timeout"
            return
        r = e.response
        st["info"] = {"name": "".join(chr(c) for c in r.name),
                      "sw": [r.software_version.major, r.software_version.minor],
                      "uid": [int(c) for c in r.hardware_version.unique_id]}

    node.add_handler(dronecan.uavcan.equipment.ahrs.RawIMU, on_raw)
    node.add_handler(dronecan.TYPENAMES["sins.FdiStatus"], on_fdi)
    node.add_handler(dronecan.uavcan.protocol.NodeStatus, on_status)
    node.add_handler(dronecan.uavcan.protocol.GlobalTimeSync, on_sync)
    asked = False
    end = time.monotonic() + secs
    while time.monotonic() < end:
        try:
            node.spin(0.05)
        except dronecan.transport.TransferError:
            pass  # dronecan drops the transfer; the counts show it
        if not asked and st["node_status"] > 0:
            node.request(dronecan.uavcan.protocol.GetNodeInfo.Request(), board, on_info, timeout=2)
            asked = True
    node.close()
    print(json.dumps(st))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
