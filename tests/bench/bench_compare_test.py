#!/usr/bin/python3
"""scripts/bench_compare.py on hand-made result files: the same figures, a case slower beyond
its threshold, one faster, a case missing on either side, a case without a peer, a different
device (refused), a folder of baselines (the one of this device), the threshold widened by the baseline's spread, and a baseline made from runs."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "bench_compare.py")
CONTEXT = {"gesturecl_device": "cpu0", "gesturecl_platform": "Portable Computing Language",
           "gesturecl_driver_version": "3.1", "gesturecl_commit": "abc", "timing": "device"}


def result(cases, context=CONTEXT):
    """cases: {name: (time_ms, ratio or None)} with two repetitions each."""
    benchmarks = []
    for name, (ms, ratio) in cases.items():
        for rep in range(2):
            b = {"name": name, "run_name": name, "run_type": "iteration", "repetition_index": rep,
                 "real_time": ms * 1e6, "time_unit": "ns", "wall_ms": ms}
            if ratio is not None:
                b["ratio"] = ratio
            benchmarks.append(b)
        benchmarks.append({"name": name + "_median", "run_name": name, "run_type": "aggregate",
                           "aggregate_name": "median", "real_time": 1.0, "time_unit": "ns"})
    return {"context": dict(context), "benchmarks": benchmarks}


class BenchCompare(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()

    def write(self, name, data):
        path = os.path.join(self.dir, name)
        with open(path, "w") as f:
            json.dump(data, f)
        return path

    def run_script(self, *args):
        p = subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    def verdicts(self, out):
        rows = {}
        for line in out.splitlines():
            if line.startswith("| `"):
                cells = [c.strip() for c in line.strip("|").split("|")]
                rows[cells[0].strip("`")] = cells[-1].strip("*")
        return rows

    def test_same_slower_faster_missing_new_and_no_peer(self):
        base = self.write("base.json", result({"a": (1.0, 0.8), "b": (2.0, 0.8), "c": (3.0, 0.8),
                                               "gone": (1.0, 0.5), "nopeer": (1.0, None)}))
        cur = self.write("cur.json", result({"a": (1.1, 0.78), "b": (2.0, 0.5), "c": (3.0, 1.2),
                                              "fresh": (1.0, 0.9), "nopeer": (5.0, None)}))
        summary = os.path.join(self.dir, "summary.md")
        code, out, err = self.run_script(base, cur, "--summary", summary)
        self.assertEqual(code, 0, err)  # report only without --fail-on-regression
        v = self.verdicts(out)
        self.assertEqual(v, {"a": "same", "b": "slower", "c": "faster", "gone": "missing",
                             "fresh": "new", "nopeer": "no peer"})
        self.assertIn("-37.5%", out)  # b: 0.5 / 0.8 - 1
        self.assertIn("+400.0%", out)  # nopeer's time: 5.0 / 1.0 - 1
        self.assertIn("| ours ms | peer ms | ratio |", out)
        with open(summary) as f:
            self.assertEqual(f.read().strip(), out.strip())
        code, _, _ = self.run_script(base, cur, "--fail-on-regression")
        self.assertEqual(code, 1)

    def test_identical_files_pass_even_when_failing_on_regression(self):
        base = self.write("base.json", result({"a": (1.0, 0.8), "b": (2.0, 1.1)}))
        code, out, _ = self.run_script(base, base, "--fail-on-regression")
        self.assertEqual(code, 0)
        self.assertEqual(set(self.verdicts(out).values()), {"same"})

    def test_only_a_missing_case_fails(self):
        base = self.write("base.json", result({"a": (1.0, 0.8), "b": (2.0, 1.1)}))
        cur = self.write("cur.json", result({"a": (1.0, 0.8)}))
        code, out, _ = self.run_script(base, cur, "--fail-on-regression")
        self.assertEqual(code, 1)
        self.assertEqual(self.verdicts(out)["b"], "missing")

    def test_another_device_is_refused(self):
        base = self.write("base.json", result({"a": (1.0, 0.8)}))
        other = dict(CONTEXT, gesturecl_device="NVIDIA H100")
        cur = self.write("cur.json", result({"a": (1.0, 0.8)}, other))
        code, out, err = self.run_script(base, cur)
        self.assertEqual(code, 2)
        self.assertIn("another device", err)
        self.assertIn("NVIDIA H100", err)

    def test_a_folder_of_baselines_gives_the_one_of_this_device(self):
        folder = os.path.join(self.dir, "baselines")
        os.mkdir(folder)
        with open(os.path.join(folder, "xeon.json"), "w") as f:
            json.dump(result({"a": (1.0, 0.8)}, dict(CONTEXT, gesturecl_device="xeon")), f)
        with open(os.path.join(folder, "epyc.json"), "w") as f:
            json.dump(result({"a": (1.0, 0.4)}, dict(CONTEXT, gesturecl_device="epyc")), f)
        cur = self.write("cur.json", result({"a": (1.0, 0.8)}, dict(CONTEXT, gesturecl_device="xeon")))
        code, out, err = self.run_script(folder, cur, "--fail-on-regression")
        self.assertEqual(code, 0, err)
        self.assertEqual(self.verdicts(out)["a"], "same")  # against xeon.json's 0.8, not epyc's 0.4
        self.assertIn("xeon.json", out)
        cur = self.write("cur2.json", result({"a": (1.0, 0.8)}, dict(CONTEXT, gesturecl_device="epyc")))
        code, out, _ = self.run_script(folder, cur)
        self.assertEqual(self.verdicts(out)["a"], "faster")  # 0.8 against epyc.json's 0.4
        code, out, _ = self.run_script("--which", folder, cur)
        self.assertEqual((code, out.strip()), (0, os.path.join(folder, "epyc.json")))
        other = self.write("cur3.json", result({"a": (1.0, 0.8)}, dict(CONTEXT, gesturecl_device="NVIDIA H100")))
        code, _, err = self.run_script(folder, other)
        self.assertEqual(code, 2)
        self.assertIn("no baseline", err)
        code, out, _ = self.run_script("--which", folder, other)
        self.assertEqual((code, out), (2, ""))
        self.assertIn("NVIDIA H100", err)
        self.assertIn("epyc.json: 'epyc'", err)

    def test_bad_files_are_named(self):
        bad = self.write("bad.json", {"x": 1})
        code, _, err = self.run_script(bad, bad)
        self.assertEqual(code, 2)
        self.assertIn("bad.json", err)
        code, _, err = self.run_script(os.path.join(self.dir, "nothing.json"), bad)
        self.assertEqual(code, 2)
        self.assertIn("nothing.json", err)

    def test_a_baseline_from_runs_records_the_spread_that_widens_the_threshold(self):
        runs = [self.write(f"run{i}.json", result({"a": (1.0, r)})) for i, r in enumerate([0.7, 0.9, 1.1])]
        baseline = os.path.join(self.dir, "baseline.json")
        code, _, err = self.run_script("--make-baseline", *runs, "-o", baseline)
        self.assertEqual(code, 0, err)
        with open(baseline) as f:
            b = json.load(f)
        case = b["benchmarks"][0]
        self.assertAlmostEqual(case["ratio"], 0.9)
        self.assertAlmostEqual(case["ratio_spread"], 0.2 / 0.9)
        self.assertEqual(b["context"]["baseline_runs"], 3)
        # -30 % is beyond the default 25 % but within 2 x 22 % = 44 %: the same.
        cur = self.write("cur.json", result({"a": (1.0, 0.63)}))
        code, out, _ = self.run_script(baseline, cur, "--fail-on-regression")
        self.assertEqual(code, 0, out)
        self.assertEqual(self.verdicts(out)["a"], "same")
        cur = self.write("cur2.json", result({"a": (1.0, 0.45)}))
        code, out, _ = self.run_script(baseline, cur, "--fail-on-regression")
        self.assertEqual(code, 1)
        self.assertEqual(self.verdicts(out)["a"], "slower")


if __name__ == "__main__":
    unittest.main()
