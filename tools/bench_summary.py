#!/usr/bin/python3
"""Prints the benchmark medians beside the anchors (Pinocchio 3.7 / Crocoddyl, measured side by side on
this machine kind: bench/anchors.json, from ../shared/PERFORMANCE.md) and the speed targets of the
project, each with its verdict, for each ISA path of the deployable iiwa-bench (cmake/isa_paths.cmake).

Usage: /usr/bin/python3 tools/bench_summary.py [--anchors ANCHORS_JSON] [--machine OSLAT_JSON]
           --path avx512 GOOGLE_BENCHMARK_JSON [...] [--path avx2 GOOGLE_BENCHMARK_JSON [...]]
A file list without --path is judged by the avx512 path's targets. --machine: rt-tests' oslat --json on the
benchmarks' CPU; each p99 target then shows how many ticks of that p50 the CPU's own stalls alone push past
it."""
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

# Per path: (benchmark, what is compared, target, unit, anchor key in crocoddyl_us or None), the routines'
# bounds in ns. The avx512 path is the one this machine kind runs; the avx2 path's bounds are for CPUs
# without AVX-512. The threads2 rows: --threads 2, the derivative phase's nodes split with a node worker
# on a second CPU.
CONTROLLER_TICK = "mpc_controller_tick/cl_n30/iterations:10000/manual_time"
CONTROLLER_TICK_2 = "mpc_controller_tick/cl_n30/threads:2/iterations:10000/manual_time"
TICK_TARGETS = {
    "avx512": [
        ("mpc_feedback_n30", "p99_us", 1.0, "us", None),
        ("mpc_feedback_n100", "p99_us", 1.0, "us", None),
        ("BM_fddp_iteration_n30", "median", 32.0, "us", "fddp_iteration_cold_n30"),
        ("mpc_tick_n30", "median", 30.0, "us", "mpc_tick_n30"),
        ("mpc_tick_n100", "median", 100.0, "us", "mpc_tick_n100"),
        (CONTROLLER_TICK, "p99_us", 60.0, "us", "mpc_tick_controller_n30"),
        ("mpc_tick_n30_threads2", "median", 22.0, "us", "mpc_tick_n30"),
        ("mpc_tick_n100_threads2", "median", 65.0, "us", "mpc_tick_n100"),
        (CONTROLLER_TICK_2, "p99_us", 60.0, "us", "mpc_tick_controller_n30"),
    ],
    "avx2": [
        ("mpc_feedback_n30", "p99_us", 10.0, "us", None),
        ("mpc_feedback_n100", "p99_us", 10.0, "us", None),
        ("BM_fddp_iteration_n30", "median", None, "us", "fddp_iteration_cold_n30"),
        ("mpc_tick_n30", "median", 55.0, "us", "mpc_tick_n30"),
        ("mpc_tick_n100", "median", 230.0, "us", "mpc_tick_n100"),
        (CONTROLLER_TICK, "p99_us", 90.0, "us", "mpc_tick_controller_n30"),
        ("mpc_tick_n30_threads2", "median", None, "us", "mpc_tick_n30"),
        ("mpc_tick_n100_threads2", "median", None, "us", "mpc_tick_n100"),
        (CONTROLLER_TICK_2, "p99_us", None, "us", "mpc_tick_controller_n30"),
    ],
}
UNIT_TARGETS = {"avx512": {"aba_derivatives": 330.0, "node_pass": 1600.0},
                "avx2": {"aba_derivatives": 1350.0, "node_pass": 1600.0}}
COLD_SOLVE_SPEEDUP = 5.0

# Per robot (robot/): the benchmark names of its ABA derivatives, node pass and closed-loop controller tick
# at N = 30 (bench_dynamics.cpp, bench_robots.cpp, bench_mpc.cpp), judged against Pinocchio's ABA derivatives
# on the same URDF (anchors.json "robots") and, for the tick of an arm of the iiwa's joint count, the iiwa's
# (another joint count's tick is shown beside the iiwa's without a verdict).
ROBOTS = [("iiwa14", "aba_derivatives", "node_pass", CONTROLLER_TICK),
          ("panda", "panda/aba_derivatives", "panda/node_pass", "mpc_controller_tick/panda_cl_n30/iterations:10000/manual_time"),
          ("ur5", "ur5/aba_derivatives", "ur5/node_pass", "mpc_controller_tick/ur5_cl_n30/iterations:10000/manual_time")]
SAME_SIZE_AS_IIWA = {"iiwa14", "panda"}
ROBOT_ABA_SPEEDUP = 4.0
ROBOT_TICK_WITHIN = 0.10


def medians(paths):
    rows, context = {}, None
    for path in paths:
        with open(path) as f:
            data = json.load(f)
        context = context or data.get("context", {})
        for b in data["benchmarks"]:
            if b.get("aggregate_name") != "median":
                continue
            scale = {"ns": 1.0, "us": 1e3, "ms": 1e6}[b["time_unit"]]
            rows[b["run_name"]] = dict(b, real_ns=b["real_time"] * scale)
    return rows, context


def verdict(ok):
    return "met" if ok else "MISSED"


def unit_table(rows, pinocchio, targets):
    print(f"{'routine':26s} {'ours ns':>9s} {'Pinocchio ns':>13s} {'speed-up':>9s} {'target':>9s}")
    for name, b in rows.items():
        if "/" in name or name.startswith(("BM_", "mpc_")):  # robot/routine rows: robot_table
            continue
        t = b["real_ns"]
        ref = pinocchio.get(name)
        target = targets.get(name)
        tail = f" {'<= %d' % target:>9s} {verdict(t <= target)}" if target else ""
        if ref:
            print(f"{name:26s} {t:9.0f} {ref:13d} {ref / t:8.1f}x{tail}")
        else:
            print(f"{name:26s} {t:9.0f} {'-':>13s} {'':9s}{tail}")


def robot_table(rows, robots):
    """ABA derivatives beside Pinocchio's on each robot's URDF (>= 4x), node pass, the tick beside the iiwa's."""
    if not robots or not any(aba in rows for _, aba, _, _ in ROBOTS):
        return
    print(f"\n{'robot':8s} {'aba_derivatives ns':>19s} {'Pinocchio ns':>13s} {'speed-up':>9s} {'>= %gx' % ROBOT_ABA_SPEEDUP:>7s} "
          f"{'node_pass ns':>13s} {'tick N=30 us':>13s} {'/ iiwa':>7s}")
    iiwa_tick = rows.get(ROBOTS[0][3], {}).get("real_ns")
    for robot, aba, node, tick in ROBOTS:
        if aba not in rows:
            continue
        ours, ref = rows[aba]["real_ns"], robots.get(robot, {}).get("aba_derivatives")
        ratio = f"{ref / ours:8.1f}x {verdict(ref / ours >= ROBOT_ABA_SPEEDUP):>7s}" if ref else f"{'-':>9s} {'':7s}"
        node_ns = f"{rows[node]['real_ns']:13.0f}" if node in rows else f"{'-':>13s}"
        t = rows.get(tick, {}).get("real_ns") if tick else None
        tick_us = f"{t * 1e-3:13.2f}" if t else f"{'-':>13s}"
        rel = ""
        if t and iiwa_tick and robot != ROBOTS[0][0]:
            rel = f"{t / iiwa_tick:7.3f}"
            if robot in SAME_SIZE_AS_IIWA:
                rel += f" {verdict(abs(t / iiwa_tick - 1.0) <= ROBOT_TICK_WITHIN)} (within {ROBOT_TICK_WITHIN:.0%})"
            else:
                rel += " (another joint count: no target)"
        print(f"{robot:8s} {ours:19.0f} {ref if ref else '-':>13} {ratio} {node_ns} {tick_us} {rel}")


def cpu_stalls_of(oslat):
    """oslat's --json (one thread): its CPU, seconds, its loop's own period and the largest stall in us, and
    {us: count} (1-us buckets, the last one holding every longer stall)."""
    thread = oslat["thread"]["0"]
    return {"cpu": thread["cpu"], "seconds": thread["duration"], "min_us": thread["min"], "max_us": thread["max"],
            "histogram": {int(us): n for us, n in thread["histogram"].items()}}


def read_stalls(path):
    try:
        with open(path) as f:
            return cpu_stalls_of(json.load(f))
    except (OSError, ValueError, KeyError, TypeError) as e:
        sys.exit(f"bench_summary: --machine {path} is not oslat's --json of one thread ({type(e).__name__}: {e})")


def stalls_per_s(stalls, at_least_us):
    """Stalls of at least this many us per second, and longer than oslat's own loop (the last bucket's, if it
    is beyond oslat's buckets)."""
    at_least_us = min(max(math.ceil(at_least_us), stalls["min_us"] + 1), max(stalls["histogram"]))
    return sum(n for us, n in stalls["histogram"].items() if us >= at_least_us) / stalls["seconds"]


def stalls_line(stalls):
    return (f"the CPU's own stalls (oslat, {stalls['seconds']:.0f} s on CPU {stalls['cpu']}): "
            f"{stalls_per_s(stalls, 10):.0f}/s >= 10 us, {stalls_per_s(stalls, 30):.0f}/s >= 30 us, "
            f"the longest {stalls['max_us']} us")


def stalled_past(stalls, typical_us, target_us):
    """The share of ticks of typical_us that one stall of the CPU alone makes longer than target_us (stalls
    as a Poisson stream of oslat's rate)."""
    return 1.0 - math.exp(-stalls_per_s(stalls, target_us - typical_us) * typical_us * 1e-6)


def tick_table(rows, crocoddyl, targets, stalls=None):
    print(f"\n{'benchmark':28s} {'median us':>10s} {'p99 us':>8s} {'target':>16s} {'Crocoddyl us':>13s} {'ratio':>7s}")
    for name, figure, target, _, anchor in targets:
        b = rows.get(name)
        if b is None:
            continue
        median = b["real_ns"] * 1e-3
        p99 = b.get("p99_us", float("nan"))
        ours = median if figure == "median" else b[figure]
        ref = crocoddyl.get(anchor) if anchor else None
        ratio = f"{ref / median:6.1f}x" if ref else "-"  # the anchors are Crocoddyl's medians
        short = name.split("/iterations")[0]
        what = ("median" if figure == "median" else "p99") + (f" <= {target:g}" if target else "")
        judged = verdict(ours <= target) if target else ""
        print(f"{short:28s} {median:10.2f} {p99:8.2f} {what:>16s} {ref if ref else '-':>13} {ratio:>7s} {judged}")
        typical = b.get("p50_us")
        if stalls and figure == "p99_us" and target and typical and typical < target:
            print(f"{'':28s} the CPU's stalls alone: {100 * stalled_past(stalls, typical, target):.3g}% of ticks of "
                  f"p50 {typical:.1f} us past {target:g} us")
    worker_table(rows)


def worker_table(rows):
    """The node worker's own wake-up (release to the start of its job) in the two-thread rows."""
    two = [(n, b) for n, b in rows.items() if "threads" in n and "wake_p50_us" in b]
    if not two:
        return
    print(f"\n{'node worker wake-up':40s} {'p50 us':>8s} {'p99 us':>8s} {'misses':>7s}")
    for name, b in two:
        print(f"{name.split('/iterations')[0]:40s} {b['wake_p50_us']:8.2f} {b['wake_p99_us']:8.2f} "
              f"{b.get('worker_misses', 0):7.0f}")


def cold_table(rows):
    cold = {n: b for n, b in rows.items() if n.startswith("BM_cold_solve/")}
    if not cold:
        return
    print(f"\n{'cold solve':40s} {'ours us':>9s} {'Crocoddyl us':>13s} {'speed-up':>9s} {'target':>8s}")
    for name, b in cold.items():
        ref = b.get("crocoddyl_us")
        ours = b.get("cpu_us", b["real_ns"] * 1e-3)
        if ref:
            print(f"{name[14:]:40s} {ours:9.1f} {ref:13.1f} {ref / ours:8.2f}x {'>= %gx' % COLD_SOLVE_SPEEDUP:>8s} "
                  f"{verdict(ref / ours >= COLD_SOLVE_SPEEDUP)}")
        else:
            print(f"{name[14:]:40s} {ours:9.1f} {'-':>13s}")


def path_files(argv):
    """[(path, [files])] from "--path NAME FILE... --path NAME FILE..." (no --path: avx512)."""
    groups, name_next = [], False
    for a in argv:
        if a == "--path":
            groups.append(["", []])
            name_next = True
        elif name_next:
            groups[-1][0] = a
            name_next = False
        else:
            if not groups:
                groups.append(["avx512", []])
            groups[-1][1].append(a)
    for name, files in groups:
        if name not in TICK_TARGETS or not files:
            sys.exit(f"bench_summary: path '{name}' needs files and one of {', '.join(TICK_TARGETS)}\n" + __doc__)
    return groups


def option(argv, name, default):
    """(the value after `name`, argv without the two) or (default, argv)."""
    if name not in argv:
        return default, argv
    i = argv.index(name)
    if i + 1 >= len(argv):
        sys.exit(f"bench_summary: {name} needs a file\n" + __doc__)
    return argv[i + 1], argv[:i] + argv[i + 2:]


def main(argv):
    anchors_path, argv = option(argv, "--anchors", os.path.join(HERE, "..", "bench", "anchors.json"))
    machine_path, argv = option(argv, "--machine", None)
    if not argv:
        sys.exit(__doc__)
    with open(anchors_path) as f:
        anchors = json.load(f)
    print(f"anchors: {anchors['source']}")
    stalls = read_stalls(machine_path) if machine_path else None
    if stalls:
        print(stalls_line(stalls))
    for path, files in path_files(argv):
        rows, context = medians(files)
        print(f"\n=== ISA path {path}: {context.get('executable', '?')} (isa {context.get('isa', '?')}, code pages "
              f"{context.get('code_pages', '?')}) on {context.get('host_name', '?')} ({context.get('num_cpus', '?')} CPUs), "
              "medians of the repetitions")
        unit_table(rows, anchors["unit_ns"], UNIT_TARGETS[path])
        tick_table(rows, anchors["crocoddyl_us"], TICK_TARGETS[path], stalls)
        cold_table(rows)
        robot_table(rows, anchors.get("robots", {}))


if __name__ == "__main__":
    main(sys.argv[1:])
