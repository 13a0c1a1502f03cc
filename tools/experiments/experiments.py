#!/usr/bin/python3
"""Experiments of Kleff et al., "High-Frequency Nonlinear Model Predictive Control of a Manipulator"
(ICRA 2021), reproduced in simulation with iiwa-sim (and iiwa-tsid-vs-ocp for the Appendix).

    /usr/bin/python3 tools/experiments/experiments.py EXPERIMENT [--bin DIR] [--out DIR] [--config FILE] [--jobs J]

EXPERIMENT: fig5 | fig6 | fig78 | fig9 | tsid | push | summary | all. Every experiment writes into the
results folder (default results/experiments/):
    runs/<name>.json, runs/<name>.csv   the iiwa-sim summaries and per-tick logs
    <experiment>*.png                  plots
    <experiment>.json                  the figures' numbers, the paper's values, the exact commands
and then regenerates summary.md from every <experiment>.json present (so each experiment can be run
alone, and `all` runs them all). No number in the summary is typed in here except the paper's values
(PAPER below), which are quoted from the paper for comparison.

Needs Debian's python3-matplotlib (hence /usr/bin/python3). See tools/experiments/README.md.
"""
import argparse
import concurrent.futures
import copy
import functools
import json
import math
import os
import re
import shlex
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_CONFIG = os.path.join(REPO, "robot", "tasks", "pick_place.yaml")
URDF = os.path.join(REPO, "robot", "iiwa14", "iiwa14.urdf")

# The paper's values (hardware, their cost scale), quoted for comparison only.
PAPER = {
    "fig5_cost_ol": 31934.0,
    "fig5_cost_cl": 19978.0,
    "fig8_cost_360ms": 14182.0,
    "fig8_cost_900ms": 10048.0,
}
PLANTS = {  # what each plant of iiwa-sim --plant is (the values: sim/README.md and each run's `plant` section)
    "ideal": "the controller's own model (URDF + 0.1 kg m^2 rotor inertia), no friction, exact sensors, no delay.",
    "iiwa": "joint friction (Stürz et al. 2017), link inertial parameters off the URDF's, KUKA's own gravity model, "
            "encoder quantisation, joint torque sensor offset and noise, velocity from differentiated positions, "
            "one cycle of actuation delay (the values: the top-level summary.md and sim/README.md).",
    "iiwa_observer": "the `iiwa` plant, every MPC run (CL and OL) with the offset-free MPC's joint-torque disturbance "
                     "observer on (`--disturbance-observer on`, the task file's gains; control/disturbance_observer.hpp).",
    "ideal_observer": "the `ideal` plant with the disturbance observer on (told the plant's delay, 0 ticks): what the "
                      "observer costs where there is nothing to estimate.",
}
# What each of PLANTS runs: the iiwa-sim plant and the controller options of every run.
OBSERVER = ["--disturbance-observer", "on"]
VARIANTS = {
    "ideal": ("ideal", []),
    "iiwa": ("iiwa", []),
    "iiwa_observer": ("iiwa", OBSERVER),
    "ideal_observer": ("ideal", OBSERVER + ["--set", "mpc.disturbance_observer.delay_ticks=0"]),
}
HORIZONS = [1, 2, 4, 6, 8, 12, 16, 20, 24, 30]  # N at delta = 30 ms: T_h = 30 ... 900 ms
RECOVERY_MM = 5.0  # push test: deviation threshold for "recovered"
REACH_MM = 10.0  # Fig. 9: "reached the target" threshold


# ----------------------------------------------------------------------------------------------------
# Running iiwa-sim
# ----------------------------------------------------------------------------------------------------
class Ctx:
    """Where the binaries and results are, and the config every run starts from."""

    def __init__(self, args, variant="ideal", out=None):
        self.bin = os.path.abspath(args.bin)
        self.variant = variant
        self.plant, self.ctrl_args = VARIANTS[variant][0], list(VARIANTS[variant][1])
        self.out = os.path.abspath(out or args.out)
        self.config = os.path.abspath(args.config)
        self.jobs = max(1, args.jobs)
        self.runs = os.path.join(self.out, "runs")
        os.makedirs(self.runs, exist_ok=True)
        with open(self.config) as f:
            self.config_text = f.read()

    def rel(self, path):
        """Path as written in the summary's commands (relative to the repo when inside it)."""
        p = os.path.relpath(path, REPO)
        return path if p.startswith("..") else p


def config_number(text, section, key):
    """A scalar `key:` of a top-level `section:` in the task YAML (None when absent)."""
    m = re.search(r"^%s:[ \t]*(?:#[^\n]*)?\n((?:[ \t]+.*\n|[ \t]*\n)*)" % re.escape(section), text, re.M)
    if not m:
        return None
    k = re.search(r"^[ \t]+%s:\s*([^#\n]+)" % re.escape(key), m.group(1), re.M)
    if not k:
        return None
    v = k.group(1).strip()
    try:
        return float(v)
    except ValueError:
        return v


def config_list(text, section, key):
    v = config_number(text, section, key)
    if isinstance(v, str) and v.startswith("["):
        return [float(x) for x in v.strip("[]").split(",")]
    return v


def horizon_args(ctx, n):
    """--horizon N, plus what keeps the config valid for a small N: mpc.relinearise_nodes (if the config
    has it) must be <= N; -1 (all nodes) is the same as 'min(value, N)' for N below it."""
    args = ["--horizon", str(n)]
    r = config_number(ctx.config_text, "mpc", "relinearise_nodes")
    if isinstance(r, float) and r > n:
        args += ["--set", "mpc.relinearise_nodes=-1"]
    return args


def sim_command(ctx, name, controller, extra=(), config=None):
    cfg = config or ctx.config
    cmd = [os.path.join(ctx.bin, "iiwa-sim"), "--controller", controller, "--config", cfg, "--plant", ctx.plant, *ctx.ctrl_args, *extra,
           "--json", os.path.join(ctx.runs, name + ".json"), "--csv", os.path.join(ctx.runs, name + ".csv"), "--quiet"]
    return cmd


def printable(ctx, cmd):
    return " ".join(shlex.quote(ctx.rel(c) if os.path.isabs(c) else c) for c in cmd)


def run_all(ctx, jobs):
    """jobs: list of (name, cmd). Runs them (ctx.jobs at a time); returns {name: (json, csv)}."""

    def one(job):
        name, cmd = job
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode == 2 or not os.path.exists(os.path.join(ctx.runs, name + ".json")):
            raise RuntimeError("%s failed (%d): %s\n%s" % (name, p.returncode, printable(ctx, cmd), p.stderr))
        return name, load_run(ctx, name)

    with concurrent.futures.ThreadPoolExecutor(max_workers=ctx.jobs) as ex:
        return dict(ex.map(one, jobs))


def load_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


def load_run(ctx, name):
    with open(os.path.join(ctx.runs, name + ".json")) as f:
        j = json.load(f)
    return j, load_csv(os.path.join(ctx.runs, name + ".csv"))


def urdf_limits():
    """Velocity and effort limits of the 7 revolute joints, from the URDF."""
    vmax, eff = [], []
    for j in ET.parse(URDF).getroot().iter("joint"):
        if j.get("type") == "revolute":
            lim = j.find("limit")
            vmax.append(float(lim.get("velocity")))
            eff.append(float(lim.get("effort")))
    return np.array(vmax), np.array(eff)


# ----------------------------------------------------------------------------------------------------
# Metrics from the logs
# ----------------------------------------------------------------------------------------------------
def stack(c, prefix):
    return np.stack([c["%s%d" % (prefix, j)] for j in range(1, 8)], axis=1)


def ee(c):
    return np.stack([c["ee_x"], c["ee_y"], c["ee_z"]], axis=1)


def arrival_stats(j):
    e = [a["ee_error_mm"] for a in j["arrivals"]]
    return {"mean_mm": float(np.mean(e)), "max_mm": float(np.max(e)), "last_mm": float(e[-1]),
            "max_after_first_mm": float(np.max(e[1:])) if len(e) > 1 else None} if e else {}


def torque_stats(c):
    tc = stack(c, "tau_cmd")  # gravity excluded
    return {"rms_nm": float(np.sqrt(np.mean(tc ** 2))), "peak_nm": float(np.max(np.abs(tc)))}


def ee_speed(c):
    t = c["t"]
    return np.linalg.norm(np.gradient(ee(c), t, axis=0), axis=1)


def safety_summary(j):
    """Would KUKA's controller have stopped this run? iiwa-sim's `safety` section (the simulated robot observes
    the limits it would enforce: position, velocity, commanded torque) reduced to the first violation."""
    s = j.get("safety") or {}
    first = s.get("first_violation")
    return {"would_stop": bool(s.get("violations", 0)), "violations": s.get("violations", 0),
            "by_limit": s.get("violations_by_limit", {}),
            "first": None if not first else {k: first[k] for k in ("t", "joint", "limit_kind", "value", "limit", "ratio")}}


def fmt_safety(x):
    """'no' or 'yes: t = 0.52 s, A4 velocity 1.9 x limit (12 violations)'."""
    if not x["would_stop"]:
        return "no"
    f = x["first"]
    what = "%s %s" % (f["joint"], f["limit_kind"])
    size = "%s x limit" % fmt(f["ratio"], 5) if f.get("ratio") is not None else "non-finite"
    return "**yes**: t = %s s, %s %s (%d violation%s)" % (fmt(f["t"], 3), what, size, x["violations"],
                                                          "" if x["violations"] == 1 else "s")


def fmt(v, digits=4):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "**no**"
    if isinstance(v, (int, np.integer)):
        return str(v)
    a = abs(v)
    if a != 0 and (a >= 1e5 or a < 1e-3):
        return "%.3g" % v
    return ("%%.%dg" % digits) % v


def write_json(ctx, name, data):
    with open(os.path.join(ctx.out, name + ".json"), "w") as f:
        json.dump(data, f, indent=2)


# ----------------------------------------------------------------------------------------------------
# Plot helpers
# ----------------------------------------------------------------------------------------------------
def plot_ee(ax_col, runs, labels, title=None):
    """x, y, z of the end effector for several runs (one axis per coordinate) with the targets."""
    for k, ax in enumerate(ax_col):
        axis = "xyz"[k]
        for (j, c), lab in zip(runs, labels):
            ax.plot(c["t"], c["ee_" + axis], label=lab, lw=1.2)
        c0 = runs[0][1]
        ax.plot(c0["t"], c0["target_" + axis], "k--", lw=0.8, label="target")
        ax.set_ylabel("ee %s [m]" % axis)
        ax.grid(alpha=0.3)
    ax_col[0].legend(fontsize=7, loc="best")
    if title:
        ax_col[0].set_title(title)
    ax_col[-1].set_xlabel("t [s]")


def save(fig, ctx, name):
    fig.tight_layout()
    path = os.path.join(ctx.out, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return os.path.basename(path)


# ----------------------------------------------------------------------------------------------------
# Fig. 5: closed-loop vs open-loop MPC, the paper's parameters
# ----------------------------------------------------------------------------------------------------
def fig5(ctx):
    jobs = [("fig5_cl", sim_command(ctx, "fig5_cl", "cl")), ("fig5_ol", sim_command(ctx, "fig5_ol", "ol"))]
    nominal = copy.copy(ctx)  # the open loop without the variant's controller options (the paper's OL)
    nominal.ctrl_args = []
    if ctx.ctrl_args:
        jobs.append(("fig5_ol_nominal", sim_command(nominal, "fig5_ol_nominal", "ol")))
    r = run_all(ctx, jobs)
    (jc, cc), (jo, co) = r["fig5_cl"], r["fig5_ol"]
    fig, axs = plt.subplots(5, 1, figsize=(9, 11), sharex=True)
    plot_ee(axs[:3], [(jc, cc), (jo, co)], ["closed loop", "open loop"], "Fig. 5: CL vs OL MPC (N=30, delta=30 ms)")
    axs[3].semilogy(cc["t"], np.maximum(cc["x1_error"], 1e-9), label="closed loop")
    axs[3].semilogy(co["t"], np.maximum(co["x1_error"], 1e-9), label="open loop")
    axs[3].set_ylabel("|x^ - x1*|")
    axs[3].legend(fontsize=7)
    axs[3].grid(alpha=0.3)
    axs[4].plot(cc["t"], np.cumsum(cc["running_cost"]), label="closed loop")
    axs[4].plot(co["t"], np.cumsum(co["running_cost"]), label="open loop")
    axs[4].set_ylabel("cumulative running cost")
    axs[4].set_xlabel("t [s]")
    axs[4].legend(fontsize=7)
    axs[4].grid(alpha=0.3)
    png = save(fig, ctx, "fig5.png")
    kp = config_list(ctx.config_text, "open_loop", "kp")
    kd = config_list(ctx.config_text, "open_loop", "kd")
    data = {
        "png": [png],
        "commands": [printable(ctx, c) for _, c in jobs],
        "pd_gains": {"kp": kp, "kd": kd},
        "cost_cl": jc["running_cost"], "cost_ol": jo["running_cost"],
        "ratio_ol_cl": jo["running_cost"] / jc["running_cost"],
        "paper_ratio": PAPER["fig5_cost_ol"] / PAPER["fig5_cost_cl"],
        "x1_error_cl": jc["tracking_error_mean"], "x1_error_ol": jo["tracking_error_mean"],
        "arrival_cl": arrival_stats(jc), "arrival_ol": arrival_stats(jo),
        "solve_us_cl": jc["solve_us"], "solve_us_ol": jo["solve_us"],
        "status": [jc["status"], jo["status"]],
    }
    if "fig5_ol_nominal" in r:
        jn = r["fig5_ol_nominal"][0]
        data.update({"cost_ol_nominal": jn["running_cost"], "ratio_ol_nominal_cl": jn["running_cost"] / jc["running_cost"],
                     "x1_error_ol_nominal": jn["tracking_error_mean"], "arrival_ol_nominal": arrival_stats(jn)})
    data["observer"] = jc.get("controller_report", {}).get("disturbance_observer")
    data["claim_holds"] = data["cost_cl"] < data["cost_ol"]
    write_json(ctx, "fig5", data)


# ----------------------------------------------------------------------------------------------------
# Fig. 6: open-loop MPC with reduced weights (alpha = 20, beta = 0.8)
# ----------------------------------------------------------------------------------------------------
def fig6(ctx):
    red = ["--set", "task.alpha=20", "--set", "task.beta=0.8"]
    jobs = [("fig6_ol", sim_command(ctx, "fig6_ol", "ol", red)), ("fig6_cl", sim_command(ctx, "fig6_cl", "cl", red))]
    r = run_all(ctx, jobs)
    (jo, co), (jc, cc) = r["fig6_ol"], r["fig6_cl"]
    fig, axs = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    plot_ee(axs[:3], [(jo, co), (jc, cc)], ["open loop", "closed loop"], "Fig. 6: reduced weights (alpha=20, beta=0.8)")
    for c, lab in ((co, "open loop"), (cc, "closed loop")):
        axs[3].plot(c["t"], 1e3 * np.linalg.norm(ee(c) - np.stack([c["target_x"], c["target_y"], c["target_z"]], 1), axis=1), label=lab)
    axs[3].set_ylabel("|p_ee - target| [mm]")
    axs[3].set_xlabel("t [s]")
    axs[3].legend(fontsize=7)
    axs[3].grid(alpha=0.3)
    png = save(fig, ctx, "fig6.png")
    data = {
        "png": [png], "commands": [printable(ctx, c) for _, c in jobs],
        "cost_ol": jo["running_cost"], "cost_cl": jc["running_cost"],
        "arrival_ol": arrival_stats(jo), "arrival_cl": arrival_stats(jc),
        "x1_error_ol": jo["tracking_error_mean"], "x1_error_cl": jc["tracking_error_mean"],
        "status": [jo["status"], jc["status"]],
    }
    # The paper's point: with smaller task weights the open loop (PD around the plan) no longer gets to the
    # targets as well as the closed loop does.
    data["claim_holds"] = data["arrival_ol"]["mean_mm"] > data["arrival_cl"]["mean_mm"]
    write_json(ctx, "fig6", data)


# ----------------------------------------------------------------------------------------------------
# Fig. 7-8: horizon sweep
# ----------------------------------------------------------------------------------------------------
def fig78(ctx):
    jobs = [("fig78_N%02d" % n, sim_command(ctx, "fig78_N%02d" % n, "cl", horizon_args(ctx, n))) for n in HORIZONS]
    r = run_all(ctx, jobs)
    vmax, _ = urdf_limits()
    delta = config_number(ctx.config_text, "ocp", "node_dt")
    rows = []
    for n in HORIZONS:
        j, c = r["fig78_N%02d" % n]
        rows.append({"N": n, "T_h_ms": 1e3 * n * delta, "cost": j["running_cost"], "saturation": j["velocity_saturation"],
                     "hits": j["velocity_limit_hits"], "max_ratio": j["max_velocity_ratio"],
                     "arrival_mean_mm": arrival_stats(j)["mean_mm"], "status": j["status"],
                     "solve_us_median": j["solve_us"]["median"], "safety": safety_summary(j),
                     "guard_trips": j["guard"]["trips"], "guard_limited": j["guard"]["limited_cycles"]})
    # Joint velocities for three horizons.
    show = [n for n in (4, 12, 30) if n in HORIZONS]
    fig, axs = plt.subplots(len(show), 1, figsize=(9, 2.6 * len(show)), sharex=True)
    for ax, n in zip(np.atleast_1d(axs), show):
        c = r["fig78_N%02d" % n][1]
        v = stack(c, "v") / vmax
        for i in range(7):
            ax.plot(c["t"], v[:, i], lw=0.8, label="A%d" % (i + 1))
        ax.axhline(1, color="k", ls="--", lw=0.7)
        ax.axhline(-1, color="k", ls="--", lw=0.7)
        ax.set_ylabel("v / v_max")
        ax.set_title("N = %d (T_h = %.0f ms)" % (n, 1e3 * n * delta), fontsize=9)
        ax.grid(alpha=0.3)
    np.atleast_1d(axs)[0].legend(ncol=7, fontsize=6)
    np.atleast_1d(axs)[-1].set_xlabel("t [s]")
    png1 = save(fig, ctx, "fig7_velocities.png")
    th = [x["T_h_ms"] for x in rows]
    fig, axs = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    axs[0].plot(th, [x["saturation"] for x in rows], "o-", label="mean |v|/v_max (time and joint average)")
    axs[0].plot(th, [x["hits"] for x in rows], "s-", label="fraction of (tick, joint) at |v| >= v_max")
    axs[0].set_ylabel("velocity saturation")
    axs[0].legend(fontsize=7)
    axs[1].plot(th, [x["max_ratio"] for x in rows], "o-")
    axs[1].axhline(1, color="k", ls="--", lw=0.7)
    axs[1].set_ylabel("max |v|/v_max")
    axs[2].semilogy(th, [x["cost"] for x in rows], "o-")
    axs[2].set_ylabel("running cost (10 s)")
    axs[2].set_xlabel("T_h = N delta [ms]")
    for ax in axs:
        ax.grid(alpha=0.3)
    axs[0].set_title("Fig. 8: closed-loop MPC vs preview horizon")
    png2 = save(fig, ctx, "fig8_saturation.png")
    by_n = {x["N"]: x for x in rows}
    sat = [x["saturation"] for x in rows]
    peak = int(np.argmax(sat))
    # Monotone decrease after the peak (N = 1 barely moves: it is too short-sighted to act at all).
    violations = sum(1 for a, b in zip(sat[peak:], sat[peak + 1:]) if b > a)
    data = {
        "png": [png1, png2], "commands": [printable(ctx, c) for _, c in jobs], "rows": rows,
        "saturation_peak_N": rows[peak]["N"], "monotone_violations_after_peak": violations,
        "cost_360": by_n.get(12, {}).get("cost"), "cost_900": by_n.get(30, {}).get("cost"),
        "would_stop_N": [x["N"] for x in rows if x["safety"]["would_stop"]],
    }
    data["claim_saturation_decreases"] = violations == 0 and sat[-1] < sat[peak]
    data["claim_cost"] = data["cost_900"] is not None and data["cost_900"] < data["cost_360"]
    write_json(ctx, "fig78", data)


# ----------------------------------------------------------------------------------------------------
# Fig. 9: control weight R = 1e-2 vs 1e-4
# ----------------------------------------------------------------------------------------------------
def fig9(ctx):
    jobs = [("fig9_R1e-2", sim_command(ctx, "fig9_R1e-2", "cl", ["--set", "ocp.control_weight=1e-2"])),
            ("fig9_R1e-4", sim_command(ctx, "fig9_R1e-4", "cl", ["--set", "ocp.control_weight=1e-4"]))]
    r = run_all(ctx, jobs)
    vmax, eff = urdf_limits()
    (j2, c2), (j4, c4) = r["fig9_R1e-2"], r["fig9_R1e-4"]
    fig, axs = plt.subplots(4, 2, figsize=(12, 10), sharex=True)
    plot_ee(axs[:3, 0], [(j2, c2), (j4, c4)], ["R = 1e-2", "R = 1e-4"], "Fig. 9: end effector")
    axs[3, 0].plot(c2["t"], ee_speed(c2), label="R = 1e-2")
    axs[3, 0].plot(c4["t"], ee_speed(c4), label="R = 1e-4")
    axs[3, 0].set_ylabel("ee speed [m/s]")
    axs[3, 0].set_xlabel("t [s]")
    axs[3, 0].legend(fontsize=7)
    for k, (c, lab) in enumerate(((c2, "R = 1e-2"), (c4, "R = 1e-4"))):
        v = stack(c, "v") / vmax
        tc = stack(c, "tau_cmd")
        for i in range(7):
            axs[k, 1].plot(c["t"], v[:, i], lw=0.7)
            axs[2 + k, 1].plot(c["t"], tc[:, i], lw=0.7, label="A%d" % (i + 1))
        axs[k, 1].set_ylabel("v / v_max (%s)" % lab)
        axs[2 + k, 1].set_ylabel("tau - g [Nm] (%s)" % lab)
    axs[2, 1].legend(ncol=4, fontsize=6)
    axs[3, 1].set_xlabel("t [s]")
    for ax in axs.flat:
        ax.grid(alpha=0.3)
    png = save(fig, ctx, "fig9.png")

    def summary(j, c):
        t, err = c["t"], 1e3 * np.linalg.norm(ee(c) - np.stack([c["target_x"], c["target_y"], c["target_z"]], 1), axis=1)
        half = 0.5 * config_number(ctx.config_text, "task", "cycle_period")
        reach = []  # per half cycle after the first: time after the target switch until |p - p*| < REACH_MM
        for h in range(1, int(round(t[-1] / half)) + 1):
            sel = np.where((t >= h * half) & (t < (h + 1) * half) & (err < REACH_MM))[0]
            if len(sel):
                reach.append(t[sel[0]] - h * half)
        acc = np.linalg.norm(np.gradient(np.gradient(ee(c), t, axis=0), t, axis=0), axis=1)
        d = {"reach_s": float(np.median(reach)) if reach else None, "peak_ee_acc": float(np.percentile(acc, 99.9)),"cost": j["running_cost"], "saturation": j["velocity_saturation"], "hits": j["velocity_limit_hits"],
             "max_ratio": j["max_velocity_ratio"], "peak_ee_speed": float(np.max(ee_speed(c))),
             "arrival": arrival_stats(j), "status": j["status"],
             "torque_saturated_fraction": float(np.mean(np.abs(stack(c, "tau_applied")) >= eff - 1e-9))}
        d.update(torque_stats(c))
        return d

    data = {"png": [png], "commands": [printable(ctx, c) for _, c in jobs],
            "R1e-2": summary(j2, c2), "R1e-4": summary(j4, c4)}
    a, b = data["R1e-2"], data["R1e-4"]
    data["claim_torque"] = b["rms_nm"] > a["rms_nm"] and b["peak_nm"] > a["peak_nm"]
    data["claim_faster"] = b["reach_s"] is not None and a["reach_s"] is not None and b["reach_s"] < a["reach_s"]
    data["claim_peak_speed"] = b["peak_ee_speed"] > a["peak_ee_speed"]
    data["reach_mm"] = REACH_MM
    write_json(ctx, "fig9", data)


# ----------------------------------------------------------------------------------------------------
# Appendix: N = 1 OCP vs the matched TSID
# ----------------------------------------------------------------------------------------------------
def node_weight(ctx, t, delta):
    """The pick-and-place node weight of [t, t + delta] in one half cycle (solver/pick_place.cpp, eq. 12-16),
    for the constant-gain TSID run only (matched at the arrival's terminal node)."""
    a = config_number(ctx.config_text, "task", "alpha")
    b = config_number(ctx.config_text, "task", "beta")
    s = config_number(ctx.config_text, "task", "weight_scale")
    return s * (math.exp(a * (t + delta - b)) - math.exp(a * (t - b))) / a


def tsid(ctx):
    tool = os.path.join(ctx.bin, "iiwa-tsid-vs-ocp")
    # States: the N = 30 closed loop (Fig. 5's run) and the N = 1 closed loop.
    jobs = [("tsid_cl_N30", sim_command(ctx, "tsid_cl_N30", "cl")),
            ("tsid_cl_N01", sim_command(ctx, "tsid_cl_N01", "cl", horizon_args(ctx, 1)))]
    r = run_all(ctx, jobs)
    cmds = [printable(ctx, c) for _, c in jobs]
    res = {}
    for name in ("tsid_cl_N30", "tsid_cl_N01"):
        out = os.path.join(ctx.runs, name + "_compare.json")
        cmd = [tool, "--config", ctx.config, "--states", os.path.join(ctx.runs, name + ".csv"), "--stride", "10",
               "--samples-csv", os.path.join(ctx.runs, name + "_samples.csv"), "--json", out]
        if name == "tsid_cl_N01":  # also the matched TSID (time-varying gains) in closed loop
            cmd[-2:-2] = ["--tsid-loop-csv", os.path.join(ctx.runs, "tsid_matched_tv.csv")]
        subprocess.run(cmd, check=True)
        cmds.append(printable(ctx, cmd))
        with open(out) as f:
            res[name] = json.load(f)
    m = res["tsid_cl_N30"]["mapping"]
    # Constant-gain TSID through iiwa-sim: the matched gains with w_task at the terminal weight of the last
    # node before an arrival (the largest the OCP uses), and the config's own TSID gains.
    half = 0.5 * config_number(ctx.config_text, "task", "cycle_period")
    delta = m["delta"]
    w_ref = node_weight(ctx, half - delta, delta)
    sets = {"tsid.kp_task": m["kp_task"], "tsid.kd_task": m["kd_task"], "tsid.w_task": m["w_task_over_w_p"] * w_ref,
            "tsid.kp_post": m["kp_post"], "tsid.kd_post": m["kd_post"], "tsid.w_post": m["w_post"], "tsid.w_tau": m["w_tau"]}
    extra = []
    for k, v in sets.items():
        extra += ["--set", "%s=%.10g" % (k, v)]
    jobs2 = [("tsid_matched_const", sim_command(ctx, "tsid_matched_const", "tsid", extra)),
             ("tsid_config_gains", sim_command(ctx, "tsid_config_gains", "tsid"))]
    r.update(run_all(ctx, jobs2))
    cmds += [printable(ctx, c) for _, c in jobs2]
    tv = load_csv(os.path.join(ctx.runs, "tsid_matched_tv.csv"))
    n1 = r["tsid_cl_N01"][1]
    dev = 1e3 * np.linalg.norm(ee(tv) - ee(n1), axis=1)
    dq = np.linalg.norm(stack(tv, "q") - stack(n1, "q"), axis=1)
    dtau = np.linalg.norm(stack(tv, "tau_applied") - stack(n1, "tau_applied"), axis=1)
    const = r["tsid_matched_const"][1]
    dev_const = 1e3 * np.linalg.norm(ee(const) - ee(n1), axis=1)
    first = n1["t"] < 0.5 * config_number(ctx.config_text, "task", "cycle_period")  # before the first arrival

    # Plots: torque difference along the N = 30 states; closed loops.
    s = load_csv(os.path.join(ctx.runs, "tsid_cl_N30_samples.csv"))
    fig, axs = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    axs[0].plot(s["t"], s["du_norm"], label="|tau_ocp - g|")
    axs[0].plot(s["t"], s["diff_abs"], label="|tau_ocp - tau_tsid|")
    axs[0].plot(s["t"], s["jdot_part_abs"], label="part from Jdot v (1 - c)")
    axs[0].set_ylabel("[Nm]")
    axs[0].set_yscale("log")
    axs[0].legend(fontsize=7)
    axs[0].set_title("Appendix: N = 1 OCP vs matched TSID at states of the N = 30 closed loop")
    axs[1].semilogy(s["t"], np.maximum(s["diff_rel"], 1e-12))
    axs[1].set_ylabel("|dtau| / max(|tau_ocp - g|, 1 Nm)")
    axs[2].semilogy(s["t"], np.maximum(s["w_task"], 1e-20), label="w_task = w_p (delta^4 + eps delta^2)")
    axs[2].axhline(m["w_post"], color="C1", ls="--", label="w_post")
    axs[2].axhline(m["w_tau"], color="C2", ls=":", label="w_tau = R delta")
    axs[2].set_ylabel("TSID weights")
    axs[2].set_xlabel("t [s]")
    axs[2].legend(fontsize=7)
    for ax in axs:
        ax.grid(alpha=0.3)
    png1 = save(fig, ctx, "appendix_torques.png")
    fig, axs = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    plot_ee(axs[:3], [(None, n1), (None, tv), (None, const)],
            ["N = 1 OCP (cl MPC)", "matched TSID, time-varying gains", "matched TSID, constant gains"],
            "Appendix: closed loops")
    axs[3].plot(n1["t"], dev, label="|p(TSID tv) - p(N=1)|")
    axs[3].plot(n1["t"], dev_const, label="|p(TSID const) - p(N=1)|")
    axs[3].set_ylabel("[mm]")
    axs[3].set_xlabel("t [s]")
    axs[3].legend(fontsize=7)
    axs[3].grid(alpha=0.3)
    png2 = save(fig, ctx, "appendix_closed_loop.png")
    # Relative difference vs the size of the OCP's step |q1 - q0| (the linearisation error grows with it).
    s1 = load_csv(os.path.join(ctx.runs, "tsid_cl_N01_samples.csv"))
    edges = [0.0, 0.002, 0.005, 0.01, 0.02, 0.05, np.inf]
    bins = []
    fig, ax = plt.subplots(1, 1, figsize=(7, 5))
    for lab, smp in (("states of the N = 30 run", s), ("states of the N = 1 run", s1)):
        ok = smp["du_norm"] >= res["tsid_cl_N30"]["compare"]["relative_floor_nm"]
        for bar, mk in ((0, "o"), (1, "x")):
            sel = ok & (smp["barrier_active"] == bar)
            ax.loglog(smp["step_q"][sel], np.maximum(smp["diff_rel"][sel], 1e-12), mk, ms=3,
                      label="%s%s" % (lab, ", terminal barrier active" if bar else ""))
    both = {k: np.concatenate([s[k], s1[k]]) for k in ("step_q", "diff_rel", "du_norm", "barrier_active")}
    ok = (both["du_norm"] >= res["tsid_cl_N30"]["compare"]["relative_floor_nm"]) & (both["barrier_active"] == 0)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = ok & (both["step_q"] >= lo) & (both["step_q"] < hi)
        if sel.any():
            bins.append({"lo": lo, "hi": None if np.isinf(hi) else hi, "n": int(sel.sum()),
                         "median": float(np.median(both["diff_rel"][sel])), "max": float(np.max(both["diff_rel"][sel]))})
    ax.set_xlabel("|q1 - q0| of the N = 1 OCP [rad]")
    ax.set_ylabel("|tau_ocp - tau_tsid| / |tau_ocp - g|")
    ax.set_title("Appendix: mismatch vs step size (samples with |tau_ocp - g| >= 1 Nm)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    png3 = save(fig, ctx, "appendix_scaling.png")
    c30, c01 = res["tsid_cl_N30"]["compare"], res["tsid_cl_N01"]["compare"]
    data = {
        "png": [png1, png3, png2], "commands": cmds, "mapping": m, "step_bins": bins, "w_ref_const": w_ref, "const_sets": sets,
        "compare_N30_states": c30, "compare_N01_states": c01,
        "loop": {
            "cost_n1": r["tsid_cl_N01"][0]["running_cost"], "cost_tsid_tv": res["tsid_cl_N01"]["tsid_loop"]["running_cost"],
            "cost_tsid_const": r["tsid_matched_const"][0]["running_cost"],
            "cost_tsid_config": r["tsid_config_gains"][0]["running_cost"],
            "arrival_n1": arrival_stats(r["tsid_cl_N01"][0]), "arrival_tsid_tv": arrival_stats(res["tsid_cl_N01"]["tsid_loop"]),
            "arrival_tsid_const": arrival_stats(r["tsid_matched_const"][0]),
            "arrival_tsid_config": arrival_stats(r["tsid_config_gains"][0]),
            "ee_dev_tv_mm": {"mean": float(dev.mean()), "max": float(dev.max()), "max_first_half_cycle": float(dev[first].max())},
            "q_dev_tv_rad": {"mean": float(dq.mean()), "max": float(dq.max())},
            "tau_dev_tv_nm": {"median": float(np.median(dtau)), "max": float(dtau.max())},
            "ee_dev_const_mm": {"mean": float(dev_const.mean()), "max": float(dev_const.max())},
        },
    }
    # "TSID ~ N = 1 OCP": the matched torques agree to within 5 % wherever the OCP's torque is >= 1 Nm off gravity.
    data["claim_holds_N30_states"] = c30["relative_diff"]["max"] < 0.05
    data["claim_holds_N01_states"] = c01["relative_diff"]["max"] < 0.05
    write_json(ctx, "tsid", data)


# ----------------------------------------------------------------------------------------------------
# Push test
# ----------------------------------------------------------------------------------------------------
PUSHES = [  # (name, start s, duration s, force N): mid-motion toward target b, and while holding at target a
    ("push_motion", 1.80, 0.10, [0.0, 40.0, 0.0]),
    ("push_hold", 2.30, 0.10, [0.0, 40.0, 0.0]),
]


def push(ctx):
    """Each push on the closed loop and on the open loop, against the same controller's run without push."""
    jobs = [("push_ref", sim_command(ctx, "push_ref", "cl")), ("push_ref_ol", sim_command(ctx, "push_ref_ol", "ol"))]
    for name, start, dur, force in PUSHES:
        cfg = os.path.join(ctx.runs, name + ".yaml")
        with open(cfg, "w") as f:
            f.write(ctx.config_text.rstrip("\n") + "\n\n# Added by tools/experiments/experiments.py (push test)\n"
                    "push:\n  start: %g\n  duration: %g\n  force: [%g, %g, %g]\n" % (start, dur, *force))
        jobs.append((name, sim_command(ctx, name, "cl", config=cfg)))
        jobs.append((name + "_ol", sim_command(ctx, name + "_ol", "ol", config=cfg)))
    r = run_all(ctx, jobs)
    fig, axs = plt.subplots(len(PUSHES), 1, figsize=(9, 3.2 * len(PUSHES)), sharex=True)
    rows = []
    for ax, (name, start, dur, force) in zip(np.atleast_1d(axs), PUSHES):
        for ctrl, run, ref in (("cl", name, "push_ref"), ("ol", name + "_ol", "push_ref_ol")):
            j, c = r[run]
            dev = 1e3 * np.linalg.norm(ee(c) - ee(r[ref][1]), axis=1)
            t = c["t"]
            end = start + dur
            above = np.where((t >= end) & (dev >= RECOVERY_MM))[0]
            rec = (t[above[-1]] + (t[1] - t[0]) - end) if len(above) else 0.0
            recovered = bool(len(above) == 0 or above[-1] < len(t) - 1)
            peak_i = int(np.argmax(dev))
            rows.append({"name": name, "controller": ctrl, "start": start, "duration": dur, "force": force,
                         "peak_mm": float(dev[peak_i]), "peak_t": float(t[peak_i]),
                         "recovery_s": float(rec) if recovered else None, "recovered": recovered,
                         "cost": j["running_cost"], "cost_ref": r[ref][0]["running_cost"],
                         "arrival": arrival_stats(j), "status": j["status"]})
            ax.plot(t, np.maximum(dev, 1e-4), label="%s: |p_ee - p_ee(no push)|" % ("closed loop" if ctrl == "cl" else "open loop"))
        ax.axvspan(start, start + dur, color="r", alpha=0.2, label="push %.0f N, %.0f ms" % (np.linalg.norm(force), 1e3 * dur))
        ax.axhline(RECOVERY_MM, color="k", ls="--", lw=0.7, label="%g mm" % RECOVERY_MM)
        ax.set_yscale("log")
        ax.set_ylim(1e-3, None)
        ax.set_ylabel("deviation [mm]")
        ax.set_title("%s (%s)" % (name, ctx.variant), fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    np.atleast_1d(axs)[-1].set_xlabel("t [s]")
    png = save(fig, ctx, "push.png")
    fig, axs = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    plot_ee(axs, [r["push_ref"]] + [r[p[0]] for p in PUSHES], ["no push"] + [p[0] for p in PUSHES], "Push test: end effector (closed loop)")
    png2 = save(fig, ctx, "push_ee.png")
    data = {"png": [png, png2], "commands": [printable(ctx, c) for _, c in jobs], "rows": rows,
            "threshold_mm": RECOVERY_MM, "claim_holds": all(x["recovered"] for x in rows if x["controller"] == "cl")}
    write_json(ctx, "push", data)


# ----------------------------------------------------------------------------------------------------
# summary.md
# ----------------------------------------------------------------------------------------------------
def summary(ctx):
    def load(name):
        p = os.path.join(ctx.out, name + ".json")
        if not os.path.exists(p):
            return None
        with open(p) as f:
            return json.load(f)

    L = ["# Kleff et al. (ICRA 2021) in simulation: experiments on `%s`" % ctx.variant, "",
         "Plant (`iiwa-sim --plant %s%s`, sim/README.md): %s" % (
             ctx.plant, "".join(" " + a for a in ctx.ctrl_args), PLANTS.get(ctx.variant, "")), "",
         "Generated by `tools/experiments/experiments.py` (see tools/experiments/README.md); every number below "
         "comes from the runs in `runs/` except the paper's, quoted from the paper (hardware). Config: `%s`. "
         "Simulated iiwa 14 at 10 kHz RK4, 1 kHz control, robot-side gravity compensation."
         % ctx.rel(ctx.config), "",
         "**Cost scale.** `running cost` = sum over ticks of the OCP's running cost at the measured state and the "
         "applied torque, x 1 ms (iiwa-sim). The paper's targets and weight scale are not given (our "
         "task.weight_scale and targets are our choice, robot/tasks/pick_place.yaml) and it runs on hardware: "
         "absolute values are not comparable, only orderings and ratios.", ""]

    def cmds(d):
        return ["", "<details><summary>commands</summary>", "", "```"] + d["commands"] + ["```", "", "</details>", ""]

    def imgs(d):
        return [" ".join("![%s](%s)" % (p, p) for p in d["png"]), ""]

    d = load("fig5")
    if d:
        kp, kd = d["pd_gains"]["kp"], d["pd_gains"]["kd"]
        L += ["## Fig. 5: closed-loop vs open-loop MPC (N = 30, delta = 30 ms, 1 FDDP iteration per tick)", "",
              "Open-loop PD (eq. 17): Kp = %s Nm/rad, Kd = %s Nm s/rad." % (kp, kd), "",
              "| quantity | closed loop | open loop | paper CL | paper OL |", "|---|---|---|---|---|",
              "| running cost | %s | %s | %s | %s |" % (fmt(d["cost_cl"]), fmt(d["cost_ol"]), fmt(PAPER["fig5_cost_cl"]), fmt(PAPER["fig5_cost_ol"])),
              "| cost ratio OL / CL | | %s | | %s |" % (fmt(d["ratio_ol_cl"]), fmt(d["paper_ratio"])),
              "| mean \\|x^ - x1*\\| | %s | %s | | |" % (fmt(d["x1_error_cl"]), fmt(d["x1_error_ol"])),
              "| arrival error mean / max (mm) | %s / %s | %s / %s | | |" % (
                  fmt(d["arrival_cl"]["mean_mm"]), fmt(d["arrival_cl"]["max_mm"]), fmt(d["arrival_ol"]["mean_mm"]), fmt(d["arrival_ol"]["max_mm"])),
              "| solve time median / p99 (us) | %s / %s | %s / %s | | |" % (
                  fmt(d["solve_us_cl"]["median"]), fmt(d["solve_us_cl"]["p99"]), fmt(d["solve_us_ol"]["median"]), fmt(d["solve_us_ol"]["p99"])),
              "", "Paper's claim *CL cost < OL cost*: %s (status %s)." % (fmt(d["claim_holds"]), "/".join(d["status"])), ""]
        L += imgs(d) + cmds(d)
    d = load("fig6")
    if d:
        L += ["## Fig. 6: reduced weights (alpha = 20, beta = 0.8)", "",
              "| quantity | open loop | closed loop |", "|---|---|---|",
              "| running cost | %s | %s |" % (fmt(d["cost_ol"]), fmt(d["cost_cl"])),
              "| arrival error mean / max (mm) | %s / %s | %s / %s |" % (
                  fmt(d["arrival_ol"]["mean_mm"]), fmt(d["arrival_ol"]["max_mm"]), fmt(d["arrival_cl"]["mean_mm"]), fmt(d["arrival_cl"]["max_mm"])),
              "| mean \\|x^ - x1*\\| | %s | %s |" % (fmt(d["x1_error_ol"]), fmt(d["x1_error_cl"])),
              "", "The paper gives this figure qualitatively (no numbers). Claim checked: *with the reduced weights "
              "the open loop reaches the targets worse than the closed loop* (mean arrival error OL > CL): %s." % fmt(d["claim_holds"]), ""]
        L += imgs(d) + cmds(d)
    d = load("fig78")
    if d:
        L += ["## Fig. 7-8: preview horizon T_h = N delta (closed loop, delta = 30 ms)", "",
              "Velocity saturation = mean over joints of the time average of |v_i|/v_max,i; hits = fraction of "
              "(tick, joint) with |v_i| >= v_max,i (the OCP's barrier B limits velocity). *KUKA safety stop*: would the "
              "real robot's controller have stopped the arm (a joint beyond its position or velocity limit, a commanded "
              "torque beyond its limit)? The simulated robot observes those limits without stopping (iiwa-sim's "
              "`safety` section; `--safety-stop` enforces them); the first violation and the number of them.", "",
              "| N | T_h (ms) | running cost | saturation | hits | max \\|v\\|/v_max | arrival error mean (mm) | solve median (us) | status | KUKA safety stop |",
              "|---|---|---|---|---|---|---|---|---|---|"]
        for x in d["rows"]:
            L.append("| %d | %.0f | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                x["N"], x["T_h_ms"], fmt(x["cost"]), fmt(x["saturation"]), fmt(x["hits"]), fmt(x["max_ratio"]),
                fmt(x["arrival_mean_mm"]), fmt(x["solve_us_median"]), x["status"],
                fmt_safety(x["safety"]) if "safety" in x else "-"))
        if "would_stop_N" in d:
            L += ["", "Horizons the real robot would have stopped (safety stop): %s." % (
                ", ".join("N = %d" % n for n in d["would_stop_N"]) or "none")]
        L += ["", "| quantity | ours | paper |", "|---|---|---|",
              "| cost at 360 ms (N = 12) | %s | %s |" % (fmt(d["cost_360"]), fmt(PAPER["fig8_cost_360ms"])),
              "| cost at 900 ms (N = 30) | %s | %s |" % (fmt(d["cost_900"]), fmt(PAPER["fig8_cost_900ms"])),
              "| ratio 360 / 900 | %s | %s |" % (fmt(d["cost_360"] / d["cost_900"]), fmt(PAPER["fig8_cost_360ms"] / PAPER["fig8_cost_900ms"])),
              "", "Claims: *cost at 900 ms < cost at 360 ms*: %s. *Saturation decreases with the horizon*: %s "
              "(saturation peaks at N = %d; %d increases after the peak; below it the controller is too short-sighted "
              "to move the arm much at all, see the arrival errors)." % (
                  fmt(d["claim_cost"]), fmt(d["claim_saturation_decreases"]), d["saturation_peak_N"], d["monotone_violations_after_peak"]), ""]
        L += imgs(d) + cmds(d)
    d = load("fig9")
    if d:
        a, b = d["R1e-2"], d["R1e-4"]
        L += ["## Fig. 9: control weight R = 1e-2 vs 1e-4 (closed loop, N = 30)", "",
              "| quantity | R = 1e-2 | R = 1e-4 |", "|---|---|---|"]
        for key, lab in (("rms_nm", "RMS tau - g (Nm)"), ("peak_nm", "peak \\|tau - g\\| (Nm)"),
                         ("torque_saturated_fraction", "fraction of samples at the effort limit"),
                         ("peak_ee_speed", "peak ee speed (m/s)"), ("peak_ee_acc", "ee acceleration, 99.9th percentile (m/s^2)"),
                         ("reach_s", "time from target switch to within %g mm, median over half cycles (s)" % d["reach_mm"]),
                         ("saturation", "velocity saturation"),
                         ("hits", "velocity limit hits"), ("max_ratio", "max \\|v\\|/v_max"), ("cost", "running cost")):
            L.append("| %s | %s | %s |" % (lab, fmt(a[key]), fmt(b[key])))
        L.append("| arrival error mean (mm) | %s | %s |" % (fmt(a["arrival"]["mean_mm"]), fmt(b["arrival"]["mean_mm"])))
        L += ["", "The running cost is each run's own OCP cost (R differs), so the two are not comparable. Paper's claim "
              "*R = 1e-4 gives larger torques and faster motion*: larger torques (RMS and peak): %s; reaches the target "
              "earlier: %s; higher peak ee speed: %s." % (fmt(d["claim_torque"]), fmt(d["claim_faster"]), fmt(d["claim_peak_speed"])), ""]
        L += imgs(d) + cmds(d)
    d = load("tsid")
    if d:
        m, lp = d["mapping"], d["loop"]
        L += ["## Appendix: N = 1 OCP vs TSID (eq. 19)", "",
              "Matched gains (derivation in tools/experiments/README.md and tsid_vs_ocp.cpp): "
              "Kp = 1/(delta^2+eps) = %s, Kd = 1/delta = %s, w_task = w_p (delta^4 + eps delta^2) = %s w_p, "
              "Kp_post = Q_q/(Q_q delta^2 + Q_v) = %s, Kd_post = 1/delta = %s, w_post = Q_q delta^4 + Q_v delta^2 = %s, "
              "w_tau = R delta = %s; Jdot coefficient of the OCP c = (delta^2/2 + eps)/(delta^2 + eps) = %s (TSID: 1)." % (
                  fmt(m["kp_task"]), fmt(m["kd_task"]), fmt(m["w_task_over_w_p"]), fmt(m["kp_post"]), fmt(m["kd_post"]),
                  fmt(m["w_post"]), fmt(m["w_tau"]), fmt(m["jdot_coefficient_c"])), "",
              "Torques at sampled states (N = 1 OCP solved to convergence from the quasi-static guess; relative = "
              "\\|tau_ocp - tau_tsid\\| / \\|tau_ocp - g\\| over samples with \\|tau_ocp - g\\| >= %g Nm):" % d["compare_N30_states"]["relative_floor_nm"], "",
              "| states from | samples (not converged, barrier active) | relative median / p90 / max | relative max, barrier inactive | abs median / max (Nm) | abs, Jdot scaled to c: max (Nm) | Jdot part max (Nm) | \\|tau_ocp - g\\| median / max (Nm) |",
              "|---|---|---|---|---|---|---|---|"]
        for lab, c in (("cl N = 30 run", d["compare_N30_states"]), ("cl N = 1 run", d["compare_N01_states"])):
            L.append("| %s | %d (%d, %d) | %s / %s / %s | %s | %s / %s | %s | %s | %s / %s |" % (
                lab, c["samples"], c["not_converged"], c["barrier_active_samples"], fmt(c["relative_diff"]["median"]),
                fmt(c["relative_diff"]["p90"]), fmt(c["relative_diff"]["max"]),
                fmt(c["relative_diff_barrier_inactive"].get("max")), fmt(c["abs_diff_nm"]["median"]),
                fmt(c["abs_diff_nm"]["max"]), fmt(c["abs_diff_jdot_scaled_nm"]["max"]), fmt(c["jdot_part_nm"]["max"]),
                fmt(c["ocp_torque_minus_gravity_nm"]["median"]), fmt(c["ocp_torque_minus_gravity_nm"]["max"])))
        L += ["", "Relative difference by the OCP's step size |q1 - q0| (both sample sets, barrier inactive, >= 1 Nm):", "",
              "| \\|q1 - q0\\| (rad) | samples | relative median | relative max |", "|---|---|---|---|"]
        for b in d["step_bins"]:
            L.append("| [%g, %s) | %d | %s | %s |" % (b["lo"], "inf" if b["hi"] is None else "%g" % b["hi"], b["n"], fmt(b["median"]), fmt(b["max"])))
        L += ["", "Closed loops (10 s):", "",
              "| controller | running cost | arrival error mean / max (mm) |", "|---|---|---|",
              "| cl MPC, N = 1 (1 iteration/tick) | %s | %s / %s |" % (fmt(lp["cost_n1"]), fmt(lp["arrival_n1"]["mean_mm"]), fmt(lp["arrival_n1"]["max_mm"])),
              "| matched TSID, time-varying gains (iiwa-tsid-vs-ocp) | %s | %s / %s |" % (fmt(lp["cost_tsid_tv"]), fmt(lp["arrival_tsid_tv"]["mean_mm"]), fmt(lp["arrival_tsid_tv"]["max_mm"])),
              "| matched TSID, constant gains, w_task at w_p = %s (iiwa-sim) | %s | %s / %s |" % (fmt(d["w_ref_const"]), fmt(lp["cost_tsid_const"]), fmt(lp["arrival_tsid_const"]["mean_mm"]), fmt(lp["arrival_tsid_const"]["max_mm"])),
              "| TSID, the config's gains (iiwa-sim) | %s | %s / %s |" % (fmt(lp["cost_tsid_config"]), fmt(lp["arrival_tsid_config"]["mean_mm"]), fmt(lp["arrival_tsid_config"]["max_mm"])),
              "", "Time-varying matched TSID vs N = 1 MPC along the run: ee distance max %s mm before the first arrival, "
              "mean %s / max %s mm over the run, |q - q| max %s rad, "
              "torque difference median %s / max %s Nm. Constant-gain TSID vs N = 1 MPC: ee distance mean %s / max %s mm." % (
                  fmt(lp["ee_dev_tv_mm"]["max_first_half_cycle"]), fmt(lp["ee_dev_tv_mm"]["mean"]), fmt(lp["ee_dev_tv_mm"]["max"]), fmt(lp["q_dev_tv_rad"]["max"]),
                  fmt(lp["tau_dev_tv_nm"]["median"]), fmt(lp["tau_dev_tv_nm"]["max"]), fmt(lp["ee_dev_const_mm"]["mean"]), fmt(lp["ee_dev_const_mm"]["max"])),
              "", "Claim *TSID ~ N = 1 OCP* (matched torques within 5 %% wherever the torque is >= 1 Nm off gravity): "
              "along the N = 30 closed loop: %s; along the N = 1 closed loop: %s." % (
                  fmt(d["claim_holds_N30_states"]), fmt(d["claim_holds_N01_states"])), ""]
        L += imgs(d) + cmds(d)
    d = load("push")
    if d:
        L += ["## Push test (closed- and open-loop MPC, N = 30)", "",
              "Deviation = \\|p_ee - p_ee of the same run without push\\|; recovery time = time from the end of the push "
              "until the deviation stays below %g mm for the rest of the run." % d["threshold_mm"], "",
              "| push | controller | start (s) | duration (s) | force (N) | peak deviation (mm) | at t (s) | recovery (s) | arrival error mean (mm) | status |",
              "|---|---|---|---|---|---|---|---|---|---|"]
        for x in d["rows"]:
            L.append("| %s | %s | %g | %g | %s | %s | %s | %s | %s | %s |" % (
                x["name"], x.get("controller", "cl"), x["start"], x["duration"], x["force"], fmt(x["peak_mm"]), fmt(x["peak_t"]),
                fmt(x["recovery_s"]) if x["recovered"] else "not recovered", fmt(x["arrival"]["mean_mm"]), x["status"]))
        L += ["", "Claim *the push is recovered* (closed loop): %s." % fmt(d["claim_holds"]), ""]
        L += imgs(d) + cmds(d)
    L += safety_section(ctx)
    with open(os.path.join(ctx.out, "summary.md"), "w") as f:
        f.write("\n".join(L) + "\n")


def safety_section(ctx):
    """Every iiwa-sim run of the results folder: would the real robot's safety controller have stopped it?"""
    runs = os.path.join(ctx.out, "runs")
    names = sorted(n[:-5] for n in os.listdir(runs) if n.endswith(".json")) if os.path.isdir(runs) else []
    rows = []
    for n in names:
        with open(os.path.join(runs, n + ".json")) as f:
            j = json.load(f)
        if "safety" in j and "controller" in j:
            rows.append("| %s | %s | %s |" % (n, j["controller"], fmt_safety(safety_summary(j))))
    if not rows:
        return []
    return ["## Safety stops of the real robot (every run)", "",
            "KUKA's controller stops the arm (braking, FRI session out of COMMANDING_ACTIVE) when a joint leaves its "
            "position or velocity limit or a commanded torque exceeds the joint's limit (URDF limits). The simulated "
            "robot of these runs counts those would-be stops without stopping (sim/safety_monitor.hpp).", "",
            "| run | controller | would the robot have stopped? |", "|---|---|---|"] + rows + [""]


# ----------------------------------------------------------------------------------------------------
# Ablation: which of the iiwa plant's effects makes the open loop fail (one effect on at a time)
# ----------------------------------------------------------------------------------------------------
def preset_values(ctx, preset):
    """The preset's effect values as iiwa-sim reports them (its summary's `plant` section)."""
    out = os.path.join(ctx.runs, "preset_%s.json" % preset)
    subprocess.run([os.path.join(ctx.bin, "iiwa-sim"), "--controller", "cl", "--config", ctx.config, "--plant", preset,
                    "--duration", "0.001", "--json", out, "--quiet"], check=True)
    with open(out) as f:
        return json.load(f)["plant"]


def yaml_list(v):
    return "[" + ", ".join("%.10g" % x for x in v) + "]"


def ablation_effects(p):
    """(name, what, --set overrides on the ideal plant) for each effect of the iiwa preset `p`."""
    return [
        ("friction", "joint friction (Coulomb + viscous)", ["plant.friction_viscous=" + yaml_list(p["friction_viscous"]),
                                                            "plant.friction_coulomb=" + yaml_list(p["friction_coulomb"])]),
        ("link_inertia", "link inertial parameters x %g" % p["link_inertia_scale"], ["plant.link_inertia_scale=%.10g" % p["link_inertia_scale"]]),
        ("kuka_gravity", "KUKA's gravity model x %g" % p["kuka_gravity_scale"], ["plant.kuka_gravity_scale=%.10g" % p["kuka_gravity_scale"]]),
        ("torque_sensor", "torque sensor offset and noise", ["plant.torque_offset=" + yaml_list(p["torque_offset"]),
                                                             "plant.torque_noise=%.10g" % p["torque_noise"]]),
        ("encoder", "encoder quantisation %.3g rad" % p["encoder_resolution"], ["plant.encoder_resolution=%.10g" % p["encoder_resolution"]]),
        ("velocity_estimate", "velocity from positions (%g Hz)" % p["velocity_cutoff_hz"], ["plant.velocity_cutoff_hz=%.10g" % p["velocity_cutoff_hz"]]),
        ("delay", "actuation delay %d tick" % p["delay_ticks"], ["plant.delay_ticks=%d" % p["delay_ticks"]]),
        ("sensor_chain", "encoder quantisation and velocity from positions together", [
            "plant.encoder_resolution=%.10g" % p["encoder_resolution"], "plant.velocity_cutoff_hz=%.10g" % p["velocity_cutoff_hz"]]),
        ("gravity_residual", "link inertia and KUKA's gravity model together", [
            "plant.link_inertia_scale=%.10g" % p["link_inertia_scale"], "plant.kuka_gravity_scale=%.10g" % p["kuka_gravity_scale"]]),
    ]


def ablation(ctx, observer=False):
    """observer: every run (CL and OL) with the disturbance observer, told the case's actuation delay (the
    transport's latency, which a deployment knows; not the plant's model error)."""
    p = preset_values(ctx, "iiwa")
    cases = [("none", "none (ideal plant)", [], "ideal")] + [(n, w, sets, "ideal") for n, w, sets in ablation_effects(p)]
    cases.append(("all", "all (iiwa plant)", [], "iiwa"))
    jobs = []
    for name, _, sets, plant in cases:
        extra = [x for kv in sets for x in ("--set", kv)]
        if observer:
            delay = p["delay_ticks"] if plant == "iiwa" or any(kv.startswith("plant.delay_ticks=") for kv in sets) else 0
            extra = OBSERVER + ["--set", "mpc.disturbance_observer.delay_ticks=%d" % delay] + extra
        on = copy.copy(ctx)
        on.plant = plant
        for ctrl in ("cl", "ol"):
            run = "abl_%s_%s" % (name, ctrl)
            cmd = sim_command(on, run, ctrl, extra)
            jobs.append((run, cmd))
    r = run_all(ctx, jobs)
    rows = []
    for name, what, _, _ in cases:
        jc, jo = r["abl_%s_cl" % name][0], r["abl_%s_ol" % name][0]
        rows.append({"effect": name, "what": what, "cost_cl": jc["running_cost"], "cost_ol": jo["running_cost"],
                     "ratio_ol_cl": jo["running_cost"] / jc["running_cost"],
                     "x1_error_cl": jc["tracking_error_mean"], "x1_error_ol": jo["tracking_error_mean"],
                     "arrival_cl": arrival_stats(jc), "arrival_ol": arrival_stats(jo), "status": [jc["status"], jo["status"]]})
    data = {"png": [], "commands": [printable(ctx, c) for _, c in jobs], "rows": rows, "preset": p, "observer": observer}
    write_json(ctx, "ablation", data)


# ----------------------------------------------------------------------------------------------------
# The two plants side by side (the top-level summary.md)
# ----------------------------------------------------------------------------------------------------
def load_exp(folder, name):
    path = os.path.join(folder, name + ".json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def table_row(S, label, paper, f):
    """| label | paper | f(plant 1) | ...: a cell is '-' where a plant's experiment is missing."""
    vals = []
    for p in S["plants"]:
        try:
            vals.append(f(S["E"][p]))
        except (TypeError, KeyError):
            vals.append("-")
    return "| %s | %s | %s |" % (label, paper, " | ".join(vals))


def cmp_header(S, minutes):
    E, plants, out = S["E"], S["plants"], S["out"]
    cols = S["cols"]
    L = ["# Kleff et al. (ICRA 2021) in simulation: the ideal and the realistic plant", "",
         "Generated by `tools/experiments/experiments.py` (`make experiments`, %s). Every number comes from the "
         "runs in `<plant>/runs/` except the paper's (hardware, quoted). Plants (sim/README.md):" % minutes, ""]
    L += ["- `%s`: %s Details, plots and commands: [%s/summary.md](%s/summary.md)." % (p, PLANTS.get(p, ""), p, p) for p in plants]
    L += ["", "Cost scale: our targets and weight scale are not the paper's; compare ratios and orderings only.", ""]
    values = {}
    for p in plants:
        path = os.path.join(out, p, "runs", "fig5_cl.json")
        if os.path.exists(path):
            with open(path) as f:
                values[p] = json.load(f).get("plant", {})
    if values:
        keys = [k for k in next(iter(values.values())) if k != "preset"]
        L += ["Each plant's values, as iiwa-sim reports them (the `plant` section of `<plant>/runs/fig5_cl.json`):", "",
              "| key | %s |" % cols, "|---|" + "---|" * len(plants)]
        for k in keys:
            L.append("| %s | %s |" % (k, " | ".join(json.dumps(values.get(p, {}).get(k)) for p in plants)))
        L.append("")

    return L


def cmp_fig56(S):
    E, plants, cols, sep, out = S["E"], S["plants"], S["cols"], S["sep"], S["out"]
    row = functools.partial(table_row, S)
    L = []
    L += ["## Fig. 5: closed-loop vs open-loop MPC", "", "| quantity | paper | %s |" % cols, sep,
          row("running cost CL", fmt(PAPER["fig5_cost_cl"]), lambda e: fmt(e["fig5"]["cost_cl"])),
          row("running cost OL", fmt(PAPER["fig5_cost_ol"]), lambda e: fmt(e["fig5"]["cost_ol"])),
          row("cost ratio OL / CL", fmt(PAPER["fig5_cost_ol"] / PAPER["fig5_cost_cl"]), lambda e: fmt(e["fig5"]["ratio_ol_cl"])),
          row("mean \\|x^ - x1*\\| CL", "-", lambda e: fmt(e["fig5"]["x1_error_cl"])),
          row("mean \\|x^ - x1*\\| OL", "1.6 (0.7 reduced weights)", lambda e: fmt(e["fig5"]["x1_error_ol"])),
          row("arrival error mean CL / OL (mm)", "-", lambda e: "%s / %s" % (fmt(e["fig5"]["arrival_cl"]["mean_mm"]), fmt(e["fig5"]["arrival_ol"]["mean_mm"]))),
          row("CL arrival error max after the first (mm)", "-", lambda e: fmt(e["fig5"]["arrival_cl"]["max_after_first_mm"])),
          row("OL arrival error max after the first (mm)", "-", lambda e: fmt(e["fig5"]["arrival_ol"]["max_after_first_mm"])),
          row("running cost OL without the observer", "-", lambda e: fmt(e["fig5"]["cost_ol_nominal"])),
          row("cost ratio OL without the observer / CL", "-", lambda e: fmt(e["fig5"]["ratio_ol_nominal_cl"])),
          row("mean \\|x^ - x1*\\| OL without the observer", "-", lambda e: fmt(e["fig5"]["x1_error_ol_nominal"])),
          row("CL observer: updates / saturated / non-finite", "-", lambda e: "%d / %d / %d" % (
              e["fig5"]["observer"]["updates"], e["fig5"]["observer"]["saturated"], e["fig5"]["observer"]["non_finite"])),
          row("status CL / OL", "-", lambda e: "/".join(e["fig5"]["status"])), "",
          "The paper's tracking-error norm of the open loop is read off its Fig. 5 (1.6) and 6 (0.7); it is not "
          "defined as a time average there, ours is the mean over ticks.", ""]
    L += ["## Fig. 6: reduced weights (alpha = 20, beta = 0.8)", "", "| quantity | paper | %s |" % cols, sep,
          row("arrival error mean OL / CL (mm)", "OL misses, CL reaches", lambda e: "%s / %s" % (fmt(e["fig6"]["arrival_ol"]["mean_mm"]), fmt(e["fig6"]["arrival_cl"]["mean_mm"]))),
          row("mean \\|x^ - x1*\\| OL / CL", "0.7 (OL)", lambda e: "%s / %s" % (fmt(e["fig6"]["x1_error_ol"]), fmt(e["fig6"]["x1_error_cl"]))),
          row("running cost OL / CL", "-", lambda e: "%s / %s" % (fmt(e["fig6"]["cost_ol"]), fmt(e["fig6"]["cost_cl"]))), ""]
    return L


def cmp_fig78(S):
    E, plants, cols, sep, out = S["E"], S["plants"], S["cols"], S["sep"], S["out"]
    row = functools.partial(table_row, S)
    L = []
    L += ["## Fig. 7-8: horizon sweep (closed loop)", "", "| N | T_h (ms) | %s |" % " | ".join(
        "cost / saturation / max \\|v\\|/v_max / guard trips / arrival mean (mm) / status, `%s`" % p for p in plants),
        "|---|---|" + "---|" * len(plants)]
    base = E[plants[0]]["fig78"]
    if base:
        for i, x in enumerate(base["rows"]):
            cells = []
            for p in plants:
                d = E[p]["fig78"]
                y = d["rows"][i] if d else None
                cells.append("%s / %s / %s / %s / %s / %s" % (fmt(y["cost"]), fmt(y["saturation"]), fmt(y["max_ratio"]),
                                                            y.get("guard_trips", "-"), fmt(y["arrival_mean_mm"]), y["status"]) if y else "-")
            L.append("| %d | %.0f | %s |" % (x["N"], x["T_h_ms"], " | ".join(cells)))
        tripped = [x["N"] for x in base["rows"] if x.get("guard_trips")]
        if tripped:
            rows = {x["N"]: x for x in base["rows"]}
            same = all(E[p]["fig78"] and [x["N"] for x in E[p]["fig78"]["rows"] if x.get("guard_trips")] == tripped for p in plants)
            clean = [n for n in rows if n > max(tripped)]
            L += ["", "**The bump at N = %s** (the non-monotone part of the sweep between N = 1 and N = %d): at these "
                  "horizons the OCP drives joints beyond their velocity limit (max \\|v\\|/v_max %s on the `%s` plant), "
                  "the command guard trips (%s) and holds the arm with the damped hold (status `fallback`), and KUKA's "
                  "safety controller would have stopped the real arm (%s/summary.md). From N = %d on the guard never "
                  "trips and cost and saturation fall with the horizon. The guard trips at the same horizons on %s, "
                  "so the bump is the controller's short horizon, not the plant." % (
                      ", ".join(str(n) for n in tripped), min(clean) if clean else max(tripped),
                      " / ".join("%s at N = %d" % (fmt(rows[n]["max_ratio"]), n) for n in tripped), plants[0],
                      " / ".join("%d times at N = %d" % (rows[n]["guard_trips"], n) for n in tripped), plants[0],
                      min(clean) if clean else max(tripped) + 1,
                      "every plant" if same else "the first plant only (not on every plant)")]
    L += ["", "| quantity | paper | %s |" % cols, sep,
          row("cost 360 ms / 900 ms", fmt(PAPER["fig8_cost_360ms"] / PAPER["fig8_cost_900ms"]), lambda e: fmt(e["fig78"]["cost_360"] / e["fig78"]["cost_900"])),
          row("saturation decreases with T_h", "yes", lambda e: fmt(e["fig78"]["claim_saturation_decreases"])), ""]
    return L


def cmp_fig9(S):
    E, plants, cols, sep, out = S["E"], S["plants"], S["cols"], S["sep"], S["out"]
    row = functools.partial(table_row, S)
    L = []
    L += ["## Fig. 9: R = 1e-2 vs 1e-4 (closed loop)", "", "| quantity | paper | %s |" % cols, sep,
          row("RMS tau - g, R = 1e-2 / 1e-4 (Nm)", "larger at 1e-4", lambda e: "%s / %s" % (fmt(e["fig9"]["R1e-2"]["rms_nm"]), fmt(e["fig9"]["R1e-4"]["rms_nm"]))),
          row("time to target, R = 1e-2 / 1e-4 (s)", "faster at 1e-4", lambda e: "%s / %s" % (fmt(e["fig9"]["R1e-2"]["reach_s"]), fmt(e["fig9"]["R1e-4"]["reach_s"]))),
          row("claims (torque, faster)", "yes, yes", lambda e: "%s, %s" % (fmt(e["fig9"]["claim_torque"]), fmt(e["fig9"]["claim_faster"]))), ""]
    return L


def cmp_push(S):
    E, plants, cols, sep, out = S["E"], S["plants"], S["cols"], S["sep"], S["out"]
    row = functools.partial(table_row, S)
    L = []
    L += ["## Push test (40 N, 100 ms)", "", "| push, controller | paper | %s |" % " | ".join(
        "peak (mm) / recovery (s), `%s`" % p for p in plants), "|---|---|" + "---|" * len(plants)]
    base = E[plants[0]]["push"]
    if base:
        for i, x in enumerate(base["rows"]):
            cells = []
            for p in plants:
                d = E[p]["push"]
                y = d["rows"][i] if d else None
                cells.append("%s / %s" % (fmt(y["peak_mm"]), fmt(y["recovery_s"]) if y["recovered"] else "not recovered") if y else "-")
            paper = "OL answers stiffly" if x.get("controller") == "ol" else "CL complies and recovers"
            L.append("| %s, %s | %s | %s |" % (x["name"], x.get("controller", "cl"), paper, " | ".join(cells)))
    L.append("")
    return L


def ablation_table(d, nominal=None):
    """The rows of one ablation; with `nominal` (the ablation without the observer) also the ratio of the
    nominal open loop's cost to this closed loop's."""
    extra = " ratio OL without observer / CL |" if nominal else ""
    L = ["| effect | cost CL | cost OL | ratio OL / CL |%s mean \\|x^ - x1*\\| CL | mean \\|x^ - x1*\\| OL | arrival mean CL / OL (mm) | CL arrival max after the first (mm) | status |" % extra,
         "|---|---|---|---|" + ("---|" if nominal else "") + "---|---|---|---|---|"]
    base = {x["effect"]: x for x in nominal["rows"]} if nominal else {}
    for x in d["rows"]:
        cell = (" %s |" % fmt(base[x["effect"]]["cost_ol"] / x["cost_cl"]) if x["effect"] in base else " - |") if nominal else ""
        L.append("| %s | %s | %s | %s |%s %s | %s | %s / %s | %s | %s |" % (
            x["what"], fmt(x["cost_cl"]), fmt(x["cost_ol"]), fmt(x["ratio_ol_cl"]), cell, fmt(x["x1_error_cl"]),
            fmt(x["x1_error_ol"]), fmt(x["arrival_cl"].get("mean_mm")), fmt(x["arrival_ol"].get("mean_mm")),
            fmt(x["arrival_cl"].get("max_after_first_mm")), "/".join(x["status"])))
    return L


def ablation_reading(d):
    none = next(x for x in d["rows"] if x["effect"] == "none")
    single = [x for x in d["rows"] if x["effect"] not in ("none", "all", "sensor_chain", "gravity_residual")]
    moved = sorted(single, key=lambda x: -abs(x["ratio_ol_cl"] - none["ratio_ol_cl"]))
    allrow = next(x for x in d["rows"] if x["effect"] == "all")
    return ("on the `iiwa` plant the closed loop %s the open loop on running cost (ratio OL / CL %s; ideal %s; paper %s) "
            "and %s it on the mean tracking error \\|x^ - x1*\\| (%s vs %s). The effects that move the ratio most, one at "
            "a time: %s." % (
                "beats" if allrow["ratio_ol_cl"] > 1 else "does **not** beat", fmt(allrow["ratio_ol_cl"]),
                fmt(none["ratio_ol_cl"]), fmt(PAPER["fig5_cost_ol"] / PAPER["fig5_cost_cl"]),
                "beats" if allrow["x1_error_cl"] < allrow["x1_error_ol"] else "does **not** beat",
                fmt(allrow["x1_error_cl"]), fmt(allrow["x1_error_ol"]),
                ", ".join("%s (%s)" % (x["what"], fmt(x["ratio_ol_cl"])) for x in moved[:3])))


def cmp_ablation(S):
    out = S["out"]
    L = []
    d = S["ablation"] = load_exp(os.path.join(out, "ablation"), "ablation")
    if d:
        L += ["## Which effect matters: one effect of the `iiwa` plant at a time on the ideal plant", ""]
        L += ablation_table(d)
        L += ["", "Read off the table: " + ablation_reading(d)]
        L += ["", "Paper (hardware): ratio OL / CL = %s." % fmt(PAPER["fig5_cost_ol"] / PAPER["fig5_cost_cl"]), "",
              "<details><summary>commands</summary>", "", "```"] + d["commands"] + ["```", "", "</details>", ""]
    o = load_exp(os.path.join(out, "ablation_observer"), "ablation")
    if o:
        L += ["## The same ablation with the offset-free MPC (disturbance observer on, CL and OL)", "",
              "Every run with `--disturbance-observer on` (the task file's gains), the observer told the case's "
              "actuation delay (0, or 1 tick where the delay is on). *ratio OL without observer / CL*: the open loop "
              "of the table above (the paper's open loop) against this closed loop.", ""]
        L += ablation_table(o, d)
        L += ["", "Read off the table: with the observer on both, " + ablation_reading(o), "",
              "<details><summary>commands</summary>", "", "```"] + o["commands"] + ["```", "", "</details>", ""]
    return L


def compare_summary(out, plants, minutes):
    S = {"E": {p: {n: load_exp(os.path.join(out, p), n) for n in ("fig5", "fig6", "fig78", "fig9", "push")} for p in plants},
         "plants": plants, "cols": " | ".join("`%s` plant" % p for p in plants),
         "sep": "|---|" + "---|" * (len(plants) + 1), "out": out, "ablation": None}
    L = cmp_header(S, minutes) + cmp_fig56(S) + cmp_fig78(S) + cmp_fig9(S) + cmp_push(S) + cmp_ablation(S)
    L += compare_plots(out, plants, S["ablation"])
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("\n".join(L) + "\n")


def compare_plots(out, plants, abl):
    """Fig. 5's cumulative cost and ee distance to the target, CL and OL on every plant; the ablation's ratios."""
    runs = {}
    for p in plants:
        for ctrl in ("cl", "ol"):
            path = os.path.join(out, p, "runs", "fig5_%s.csv" % ctrl)
            if os.path.exists(path):
                runs[(p, ctrl)] = load_csv(path)
    L = []
    if runs:
        fig, axs = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
        for (p, ctrl), c in sorted(runs.items()):
            style = "-" if ctrl == "cl" else "--"
            lab = "%s, %s" % (p, "closed loop" if ctrl == "cl" else "open loop")
            axs[0].plot(c["t"], np.cumsum(c["running_cost"]), style, label=lab)
            dist = 1e3 * np.linalg.norm(ee(c) - np.stack([c["target_x"], c["target_y"], c["target_z"]], 1), axis=1)
            axs[1].semilogy(c["t"], np.maximum(dist, 1e-3), style, lw=0.9, label=lab)
        axs[0].set_ylabel("cumulative running cost")
        axs[1].set_ylabel("|p_ee - target| [mm]")
        axs[1].set_xlabel("t [s]")
        for ax in axs:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        axs[0].set_title("Fig. 5 on each plant: closed vs open loop")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "fig5_plants.png"), dpi=110)
        plt.close(fig)
        L.append("![fig5_plants.png](fig5_plants.png)")
    if abl:
        fig, ax = plt.subplots(figsize=(9, 4.5))
        rows = abl["rows"]
        ax.barh(range(len(rows)), [x["ratio_ol_cl"] for x in rows])
        ax.axvline(1.0, color="k", lw=0.8)
        ax.axvline(PAPER["fig5_cost_ol"] / PAPER["fig5_cost_cl"], color="r", ls="--", lw=0.8, label="paper (hardware)")
        ax.set_yticks(range(len(rows)))
        ax.set_yticklabels([x["what"] for x in rows], fontsize=7)
        ax.set_xlabel("running cost OL / CL")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3, axis="x")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "ablation.png"), dpi=110)
        plt.close(fig)
        L.append("![ablation.png](ablation.png)")
    return L + [""] if L else []


EXPERIMENTS = {"fig5": fig5, "fig6": fig6, "fig78": fig78, "fig9": fig9, "tsid": tsid, "push": push}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("experiment", choices=list(EXPERIMENTS) + ["ablation", "summary", "all"])
    ap.add_argument("--bin", default=os.path.join(REPO, "build", "bin"), help="folder with iiwa-sim and iiwa-tsid-vs-ocp")
    ap.add_argument("--out", default=os.path.join(REPO, "results", "experiments"), help="results folder")
    ap.add_argument("--config", default=DEFAULT_CONFIG, help="task YAML every run starts from")
    ap.add_argument("--jobs", type=int, default=2, help="parallel iiwa-sim runs")
    ap.add_argument("--plants", default="ideal,iiwa,iiwa_observer,ideal_observer",
                    help="comma-separated plants (%s: iiwa-sim --plant and its controller options), each in OUT/<plant>/"
                    % ", ".join(PLANTS))
    args = ap.parse_args()
    plants = [p for p in args.plants.split(",") if p]
    unknown = [p for p in plants if p not in PLANTS]
    if unknown:
        ap.error("unknown plant(s) %s (known: %s)" % (", ".join(unknown), ", ".join(PLANTS)))
    t0 = time.time()
    names = list(EXPERIMENTS) if args.experiment == "all" else (
        [] if args.experiment in ("summary", "ablation") else [args.experiment])
    for plant in plants:
        ctx = Ctx(args, plant, os.path.join(args.out, plant))
        for n in names:
            if n == "tsid" and plant != "ideal":  # (a variant: the plant and its controller options)
                continue  # the Appendix compares two controllers' torques at the same states: one plant is enough
            print("experiment %s on the %s plant ..." % (n, plant), flush=True)
            EXPERIMENTS[n](ctx)
        summary(ctx)
    if args.experiment in ("ablation", "all"):
        print("ablation ...", flush=True)
        ablation(Ctx(args, "ideal", os.path.join(args.out, "ablation")))
        print("ablation with the disturbance observer ...", flush=True)
        ablation(Ctx(args, "ideal", os.path.join(args.out, "ablation_observer")), observer=True)
    timing = os.path.join(args.out, "run_time.json")
    if names or args.experiment == "ablation":
        with open(timing, "w") as f:
            json.dump({"experiment": args.experiment, "plants": plants, "jobs": args.jobs,
                       "minutes": (time.time() - t0) / 60.0}, f)
    took = "run time not recorded"
    if os.path.exists(timing):
        with open(timing) as f:
            t = json.load(f)
        took = "last run: `%s` on %s, %.1f min with %d jobs" % (t["experiment"], ", ".join(t["plants"]), t["minutes"], t["jobs"])
    compare_summary(os.path.abspath(args.out), plants, took)
    print("wrote %s" % os.path.join(args.out, "summary.md"))


if __name__ == "__main__":
    sys.exit(main())
