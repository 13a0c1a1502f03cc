#!/usr/bin/python3
"""The two ISA paths of one binary compute the same: runs iiwa-isa-check with --isa avx512 and --isa avx2
(cmake/isa_paths.cmake) and requires every output (each matrix of the node pass at 32 states, each of 200
closed-loop MPC ticks' commands, the final state) to agree within 1e-12, relative to the output's largest
entry where that exceeds 1 (as the checks against Pinocchio judge a matrix).
Exit 77 (CTest: skipped) on a CPU without AVX-512, naming the reason.

Usage: compare_paths.py IIWA_ISA_CHECK WORK_DIR"""
import json
import os
import subprocess
import sys

TOLERANCE = 1e-12


def run(exe, path, out):
    r = subprocess.run([exe, "--isa", path, "--out", out], capture_output=True, text=True, timeout=300)
    return r.returncode, r.stderr


def outputs(j, prefix=""):
    """(name, [numbers]) for every list of numbers in the document: one matrix or vector each."""
    if isinstance(j, dict):
        for k, v in j.items():
            yield from outputs(v, f"{prefix}.{k}" if prefix else k)
    elif isinstance(j, list) and j and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in j):
        yield prefix, [float(v) for v in j]
    elif isinstance(j, list):
        for i, v in enumerate(j):
            yield from outputs(v, f"{prefix}[{i}]")
    elif isinstance(j, (int, float)) and not isinstance(j, bool):
        yield prefix, [float(j)]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    exe, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    outs = {}
    for path in ("avx512", "avx2"):
        out = os.path.join(work, f"{path}.json")
        rc, err = run(exe, path, out)
        if rc == 2 and "lacks" in err and path == "avx512":
            print(f"SKIP: this CPU has no avx512 path: {err.strip()}")
            sys.exit(77)
        if rc != 0:
            sys.exit(f"{exe} --isa {path} exited {rc}: {err}")
        with open(out) as f:
            outs[path] = json.load(f)
        if outs[path]["isa"] != path or outs[path]["selection"] != "forced":
            sys.exit(f"--isa {path} ran path {outs[path]['isa']} ({outs[path]['selection']})")
    a = dict(outputs({k: v for k, v in outs["avx512"].items() if k not in ("isa", "selection")}))
    b = dict(outputs({k: v for k, v in outs["avx2"].items() if k not in ("isa", "selection")}))
    numbers = sum(len(v) for v in a.values())
    if a.keys() != b.keys() or any(len(a[k]) != len(b[k]) for k in a) or len(a) < 500:
        sys.exit(f"the two paths wrote different or too few outputs ({len(a)} / {len(b)})")
    worst, where, differ = 0.0, "", 0
    for k, xs in a.items():
        scale = max(1.0, max(abs(x) for x in xs))
        for i, (x, y) in enumerate(zip(xs, b[k])):
            differ += x != y
            e = abs(x - y) / scale
            if not e <= worst:
                worst, where = e, f"{k}[{i}]"
    print(f"{len(a)} outputs ({numbers} numbers), {differ} not bit-identical, largest difference {worst:.3g} "
          f"at {where} (tolerance {TOLERANCE:g})")
    if not worst <= TOLERANCE:
        sys.exit(f"FAILED: the avx512 and avx2 paths differ by {worst:.3g} at {where}")


if __name__ == "__main__":
    main()
