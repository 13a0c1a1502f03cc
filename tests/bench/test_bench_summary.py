#!/usr/bin/python3
"""tools/bench_summary.py on made-up Google Benchmark medians: each table's verdicts and ratios."""
import io
import json
import os
import sys
import tempfile
import unittest
from contextlib import redirect_stdout

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))
import bench_summary  # noqa: E402

TICK = "mpc_controller_tick/cl_n30/iterations:10000/manual_time"
PANDA_TICK = "mpc_controller_tick/panda_cl_n30/iterations:10000/manual_time"
UR5_TICK = "mpc_controller_tick/ur5_cl_n30/iterations:10000/manual_time"


def median(name, real_time, unit="ns", **extra):
    return dict({"run_name": name, "aggregate_name": "median", "real_time": real_time, "time_unit": unit}, **extra)


ANCHORS = {
    "source": "made up",
    "unit_ns": {"aba_derivatives": 4000},
    "crocoddyl_us": {"mpc_tick_n30": 450, "mpc_tick_controller_n30": 450},
    "robots": {"iiwa14": {"aba_derivatives": 4000}, "panda": {"aba_derivatives": 4000},
               "ur5": {"aba_derivatives": 1000}},
}


# oslat --json of 10 s: 1000 stalls of 15 us, 2000 of 40 us, 1000 of 64 us or more, the longest 900 us.
OSLAT = {"thread": {"0": {"cpu": 1, "duration": 10.0, "min": 1, "max": 900,
                          "histogram": {"1": 10 ** 9, "15": 1000, "40": 2000, "64": 1000}}}}


def summary(benchmarks, machine=None):
    with tempfile.TemporaryDirectory() as d:
        bench, anchors, oslat = (os.path.join(d, n) for n in ("b.json", "a.json", "o.json"))
        with open(bench, "w") as f:
            json.dump({"context": {"isa": "avx512 (forced)"}, "benchmarks": benchmarks}, f)
        with open(anchors, "w") as f:
            json.dump(ANCHORS, f)
        with open(oslat, "w") as f:
            json.dump(machine, f)
        out = io.StringIO()
        with redirect_stdout(out):
            bench_summary.main(["--anchors", anchors] + (["--machine", oslat] if machine else []) +
                               ["--path", "avx512", bench])
        return out.getvalue()


def line(text, start):
    found = [l for l in text.splitlines() if l.startswith(start)]
    if not found:
        raise AssertionError(f"no line starting {start!r} in:\n{text}")
    return found[0]


class BenchSummary(unittest.TestCase):
    def test_unit_routine_against_its_target_and_pinocchio(self):
        out = summary([median("aba_derivatives", 320.0)])
        self.assertIn("12.5x", line(out, "aba_derivatives"))
        self.assertTrue(line(out, "aba_derivatives").endswith("met"))
        out = summary([median("aba_derivatives", 400.0)])
        self.assertTrue(line(out, "aba_derivatives").endswith("MISSED"))

    def test_tick_median_and_p99_targets(self):
        out = summary([median("mpc_tick_n30", 29.0, "us"), median(TICK, 35.0, "us", p99_us=61.0)])
        self.assertIn("15.5x", line(out, "mpc_tick_n30"))
        self.assertTrue(line(out, "mpc_tick_n30").endswith("met"))
        self.assertTrue(line(out, "mpc_controller_tick/cl_n30").endswith("MISSED"))  # p99 61 > 60

    def test_robot_table_speed_up_and_tick_beside_the_iiwa(self):
        out = summary([median("aba_derivatives", 400.0), median("panda/aba_derivatives", 500.0),
                       median("ur5/aba_derivatives", 300.0), median("panda/node_pass", 600.0),
                       median(TICK, 35.0, "us", p99_us=50.0), median(PANDA_TICK, 39.0, "us", p99_us=50.0),
                       median(UR5_TICK, 28.0, "us", p99_us=40.0)])
        iiwa, panda, ur5 = line(out, "iiwa14 "), line(out, "panda "), line(out, "ur5 ")
        self.assertRegex(iiwa, r"10\.0x +met")
        self.assertIn("8.0x", panda)
        self.assertIn("600", panda)
        self.assertIn("1.114 MISSED", panda)  # 39 / 35: more than 10 % slower than the iiwa
        self.assertRegex(ur5, r"3\.3x +MISSED")  # 1000 / 300 < 4
        self.assertIn("28.00", ur5)
        self.assertIn("0.800 (another joint count: no target)", ur5)  # 28 / 35, no verdict
        out = summary([median(TICK, 35.0, "us", p99_us=50.0), median("panda/aba_derivatives", 500.0),
                       median(PANDA_TICK, 36.0, "us", p99_us=50.0)])
        self.assertIn("1.029 met", line(out, "panda "))

    def test_cpu_stalls_beside_each_p99_target(self):
        out = summary([median("mpc_tick_n30", 29.0, "us"), median(TICK, 38.0, "us", p99_us=61.0, p50_us=35.0)],
                      OSLAT)
        self.assertIn("(oslat, 10 s on CPU 1): 400/s >= 10 us, 300/s >= 30 us, the longest 900 us", out)
        # stalls of >= 60 - 35 us: 300/s; a 35-us tick holds one with probability 1 - exp(-300 * 35e-6)
        self.assertIn("the CPU's stalls alone: 1.04% of ticks of p50 35.0 us past 60 us", out)
        self.assertEqual(1, out.count("the CPU's stalls alone"))  # not beside the median targets
        out = summary([median("mpc_feedback_n30", 1.8, "us", p99_us=0.2, p50_us=0.1)], OSLAT)
        self.assertIn("the CPU's stalls alone: 0.004% of ticks of p50 0.1 us past 1 us", out)  # 400/s * 0.1 us
        self.assertNotIn("the CPU's", summary([median(TICK, 38.0, "us", p99_us=61.0, p50_us=35.0)]))

    def test_stalls_beyond_the_last_bucket_count_as_the_last_bucket(self):
        stalls = bench_summary.cpu_stalls_of(OSLAT)
        self.assertEqual(100.0, bench_summary.stalls_per_s(stalls, 100))
        self.assertEqual(400.0, bench_summary.stalls_per_s(stalls, 14.5))  # whole buckets from 15 us
        self.assertEqual(400.0, bench_summary.stalls_per_s(stalls, 0.5))  # not oslat's own 1-us loop

    def test_a_machine_file_that_is_not_oslats_is_named(self):
        with self.assertRaises(SystemExit) as e:
            summary([median("mpc_tick_n30", 29.0, "us")], {"thread": {}})
        self.assertIn("is not oslat's --json of one thread (KeyError", str(e.exception.code))

    def test_no_robot_rows_no_robot_table(self):
        self.assertNotIn("node_pass ns", summary([median("mpc_tick_n30", 29.0, "us")]))


if __name__ == "__main__":
    unittest.main()
