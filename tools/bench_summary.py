#!/usr/bin/python3
"""Prints the dynamics benchmark medians beside Pinocchio 3.7's on this machine (ns per call)."""
import json
import sys

# Pinocchio 3.7, same URDF and armature, g++ 12 -O3, this machine kind: (low, high) medians, ns.
PINOCCHIO = {
    "ee_placement": (243, 316), "ee_jacobian": (404, 563), "crba": (435, 609), "rnea": (810, 830),
    "aba": (1660, 2070), "rnea_derivatives": (2870, 2870), "aba_derivatives": (4040, 4140), "minv": (1220, 1220),
    # Pinocchio has no fused node routine: its ABA derivatives alone (a lower bound of what a node costs there).
    "node_pass": (4040, 4140),
}


def main(path):
    with open(path) as f:
        data = json.load(f)
    rows = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median":
            rows[b["run_name"]] = b["real_time"] if b["time_unit"] == "ns" else b["real_time"] * 1e3
    print(f"{'routine':26s} {'ours ns':>9s} {'Pinocchio ns':>14s} {'speed-up':>9s}")
    for name, t in rows.items():
        ref = PINOCCHIO.get(name)
        if ref:
            print(f"{name:26s} {t:9.0f} {ref[0]:>6d}-{ref[1]:<7d} {ref[0] / t:5.1f}-{ref[1] / t:.1f}x")
        else:
            print(f"{name:26s} {t:9.0f} {'-':>14s}")


if __name__ == "__main__":
    main(sys.argv[1])
