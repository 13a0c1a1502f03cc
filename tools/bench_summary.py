#!/usr/bin/python3
"""Prints the dynamics benchmark medians beside the anchors' (Pinocchio 3.7 / Crocoddyl, measured side
by side on this machine kind: bench/anchors.json, from ../shared/PERFORMANCE.md), ns per call.

Usage: /usr/bin/python3 tools/bench_summary.py GOOGLE_BENCHMARK_JSON [ANCHORS_JSON]"""
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def main(path, anchors_path):
    with open(anchors_path) as f:
        anchors = json.load(f)
    pinocchio = anchors["unit_ns"]
    with open(path) as f:
        data = json.load(f)
    rows = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median":
            rows[b["run_name"]] = b["real_time"] if b["time_unit"] == "ns" else b["real_time"] * 1e3
    print(f"anchors: {anchors['source']}")
    print(f"{'routine':26s} {'ours ns':>9s} {'Pinocchio ns':>13s} {'speed-up':>9s}")
    for name, t in rows.items():
        ref = pinocchio.get(name)
        if ref:
            print(f"{name:26s} {t:9.0f} {ref:13d} {ref / t:8.1f}x")
        else:
            print(f"{name:26s} {t:9.0f} {'-':>13s}")


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2] if len(sys.argv) == 3 else os.path.join(HERE, "..", "bench", "anchors.json"))
