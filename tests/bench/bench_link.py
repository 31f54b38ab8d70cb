#!/usr/bin/env python3
"""Link throughput benchmark: mesh upload bytes/s and matrix updates/s through fixel.api over
the pty against `fixel-sim serve`, at an emulated 921600 baud (92160 bytes/s, the simulator's
--rate) and unthrottled.

Method: one simulator per mode; HELLO, then (1) a mesh blob of about 110 KB uploaded with
upload_mesh (MESH_CREATE, WRITEs of the negotiated payload, COMMIT), timed from the call to
the COMMIT's ACK, reported as blob bytes/s and as a share of the link's raw byte rate; (2) 3000
SET_MATRIX requests sent back to back (pipelined within the credit window), timed until the
last is acknowledged. Best of 3 runs each. Goals: uploads >= 90 % of the raw rate, >= 500
matrix updates/s at 921600 baud (the wire's limit is about 1150/s: 80 bytes a matrix).
Writes tests/bench/link_results.json and prints a table.
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path
from typing import Dict, List

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "host"))

import numpy as np  # noqa: E402

from fixel import protocol as P  # noqa: E402
from fixel.api import Device  # noqa: E402
from fixel.transport.serial import SerialTransport  # noqa: E402
from fixel.transport.sim import SimProcess, sim_binary  # noqa: E402

BAUD = 921600
RAW_RATE = BAUD // 10  # 8N1: 10 bits a byte
RUNS = 3
MATRICES = 3000


def grid_blob(n: int) -> bytes:
    pos = [[P.q16(x / n - 0.5), P.q16(y / n - 0.5), 0] for y in range(n) for x in range(n)]
    idx = []
    for y in range(n - 1):
        for x in range(n - 1):
            a = y * n + x
            idx += [(a, a + 1, a + n + 1), (a, a + n + 1, a + n)]
    return P.mesh_blob(pos, idx, [0x808080] * (n * n))


def bench_mode(rate: int) -> Dict[str, float]:
    sim = SimProcess({"rate": str(rate), "width": "160", "height": "120"})
    try:
        dev = Device(SerialTransport(sim.path, exclusive=False))
        blob = grid_blob(64)
        uploads: List[float] = []
        for run in range(RUNS):
            t0 = time.perf_counter()
            dev.upload_mesh(0, blob)
            uploads.append(len(blob) / (time.perf_counter() - t0))
        assert dev.mesh_status(0).crc == P.crc32(blob)
        dev.upload_mesh(2, grid_blob(2))
        dev.set_object(0, 2)
        m = np.eye(4)
        rates: List[float] = []
        for _ in range(RUNS):
            t0 = time.perf_counter()
            for i in range(MATRICES):
                m[0, 3] = (i % 100) / 100.0
                dev.set_matrix(0, m)
            dev.sync()
            rates.append(MATRICES / (time.perf_counter() - t0))
        stats = dev.stats()
        dev.close()
        return {
            "rate_bytes_per_s": float(rate),
            "upload_bytes": float(len(blob)),
            "upload_bytes_per_s": max(uploads),
            "upload_share_of_raw": max(uploads) / rate if rate else 0.0,
            "matrix_updates_per_s": max(rates),
            "max_payload": float(dev.link.max_payload),
            "window_bytes": float(dev.link.window),
            "retransmits": float(dev.link.stats.retransmits),
            "device_overruns": float(stats["rx_overruns"]),
        }
    finally:
        sim.stop()


def main() -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0].replace("\n", " "))
    ap.add_argument("--out", type=Path, default=HERE / "link_results.json",
                    help="results file (default: tests/bench/link_results.json)")
    a = ap.parse_args()
    if not sim_binary().exists():
        print(f"bench-link: simulator not built ({sim_binary()})")
        return 1
    results = {"921600 baud": bench_mode(RAW_RATE), "unthrottled": bench_mode(0)}
    slow = results["921600 baud"]
    goals = {
        "upload >= 90% of raw rate at 921600": slow["upload_share_of_raw"] >= 0.90,
        "matrix updates >= 500/s at 921600": slow["matrix_updates_per_s"] >= 500,
    }
    out = {"method": __doc__.strip().splitlines()[0], "machine": platform.platform(),
           "results": results, "goals": goals}
    a.out.write_text(json.dumps(out, indent=2) + "\n")
    print(f"{'mode':<14}{'upload B/s':>14}{'% of raw':>10}{'matrices/s':>12}{'payload':>9}{'window':>8}{'retx':>6}{'overruns':>9}")
    for mode, r in results.items():
        share = f"{100 * r['upload_share_of_raw']:.1f}" if r["rate_bytes_per_s"] else "-"
        print(f"{mode:<14}{r['upload_bytes_per_s']:>14.0f}{share:>10}{r['matrix_updates_per_s']:>12.0f}"
              f"{r['max_payload']:>9.0f}{r['window_bytes']:>8.0f}{r['retransmits']:>6.0f}{r['device_overruns']:>9.0f}")
    for goal, ok in goals.items():
        print(f"  goal {goal}: {'met' if ok else 'NOT met'}")
    print(f"results written to {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
