#!/usr/bin/python3
"""Tests of tools/lib/experiment_stats.py and tools/lib/experiment_config.py (tools/experiment's
statistics and frozen configuration)."""

import math
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "lib"))
import experiment_config as config  # noqa: E402
import experiment_stats as stats  # noqa: E402


class Bootstrap(unittest.TestCase):
    def test_same_seed_same_interval_and_interval_brackets_the_mean(self):
        rng = random.Random(1)
        values = [rng.gauss(10.0, 2.0) for _ in range(30)]
        a = stats.bootstrap_mean(values, seed="x", resamples=2000)
        b = stats.bootstrap_mean(values, seed="x", resamples=2000)
        self.assertEqual(a, b)
        self.assertEqual(a["n"], 30)
        self.assertLess(a["ci"][0], a["mean"])
        self.assertGreater(a["ci"][1], a["mean"])
        # about 1.96 standard errors either side of the mean
        se = statistics.stdev(values) / math.sqrt(len(values))
        self.assertAlmostEqual(a["ci"][1] - a["ci"][0], 2 * 1.96 * se, delta=0.2 * 2 * 1.96 * se)

    def test_interval_narrows_with_more_trials(self):
        rng = random.Random(2)
        small = [rng.gauss(0.0, 1.0) for _ in range(10)]
        large = [rng.gauss(0.0, 1.0) for _ in range(200)]
        w = [s["ci"][1] - s["ci"][0] for s in
             (stats.bootstrap_mean(v, seed=3, resamples=2000) for v in (small, large))]
        self.assertGreater(w[0], 2 * w[1])

    def test_missing_values_left_out_and_degenerate_cases(self):
        s = stats.bootstrap_mean([1.0, None, float("nan"), 3.0], seed=0, resamples=500)
        self.assertEqual(s["n"], 2)
        self.assertEqual(s["mean"], 2.0)
        self.assertEqual(stats.bootstrap_mean([], seed=0)["mean"], None)
        self.assertEqual(stats.bootstrap_mean([4.0], seed=0)["ci"], [4.0, 4.0])

    def test_paired_difference_sees_a_shift_hidden_by_the_spread_between_seeds(self):
        rng = random.Random(4)
        base = [rng.uniform(0.0, 100.0) for _ in range(30)]  # seeds differ a lot...
        shifted = [x + 1.0 + rng.gauss(0.0, 0.1) for x in base]  # ...the strategy by 1 point
        paired = stats.bootstrap_paired_difference(shifted, base, seed=5, resamples=2000)
        unpaired = stats.bootstrap_difference(shifted, base, seed=5, resamples=2000)
        self.assertAlmostEqual(paired["mean"], 1.0, delta=0.1)
        self.assertGreater(paired["ci"][0], 0.5)
        self.assertLess(unpaired["ci"][0], 0.0)  # independent groups cannot tell
        self.assertEqual(paired["pairs"], 30)

    def test_paired_difference_uses_only_complete_pairs(self):
        d = stats.bootstrap_paired_difference([1.0, None, 5.0], [0.0, 2.0, None], seed=0)
        self.assertEqual(d["pairs"], 1)
        self.assertEqual(d["mean"], 1.0)

    def test_relative_difference(self):
        d = stats.bootstrap_paired_relative([11.0, 22.0, 33.0], [10.0, 20.0, 30.0], seed=0,
                                            resamples=500)
        self.assertAlmostEqual(d["mean"], 10.0)
        self.assertAlmostEqual(d["ci"][0], 10.0)
        self.assertAlmostEqual(d["ci"][1], 10.0)
        self.assertIsNone(stats.bootstrap_paired_relative([1.0], [0.0], seed=0)["ci"])

    def test_energy_integrates_the_draw(self):
        rows = [{"t_s": "%.1f" % (0.1 * k), "draw_w": "36"} for k in range(1, 1001)]
        self.assertAlmostEqual(stats.energy_wh(rows), 36.0 * 100.0 / 3600.0, places=6)


class Config(unittest.TestCase):
    """On a copy of the repository's configuration and the files it names, in a git work tree
    of its own."""

    def setUp(self):
        self.dir = tempfile.mkdtemp()
        cfg = config.load(os.path.join(ROOT, "tools", "experiment.yaml"))
        for rel in config.input_files(cfg) + ["tools/experiment.yaml"]:
            os.makedirs(os.path.dirname(os.path.join(self.dir, rel)), exist_ok=True)
            shutil.copy(os.path.join(ROOT, rel), os.path.join(self.dir, rel))
        self.path = os.path.join(self.dir, "tools", "experiment.yaml")
        self.git("init", "-q")
        self.git("add", "-A")
        self.git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "inputs")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def git(self, *args):
        subprocess.run(["git", "-C", self.dir] + list(args), check=True)

    def check(self):
        return config.check(config.load(self.path), self.dir, self.path)

    def test_unfrozen_never_matches(self):
        c = self.check()
        self.assertIsNone(c["frozen_commit"])
        self.assertFalse(c["matches"])

    def test_frozen_matches_until_an_input_changes(self):
        head = config.freeze(self.path, self.dir)
        self.git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qam", "freeze")
        c = self.check()
        self.assertEqual(c["frozen_commit"], head)
        self.assertTrue(c["matches"], c)
        plan = os.path.join(self.dir, "tools", "plans", "collect.yaml")
        with open(plan, "a") as f:
            f.write("# changed\n")
        c = self.check()
        self.assertFalse(c["matches"])
        self.assertIn("tools/plans/collect.yaml", c["inputs_changed"])
        self.assertIn("tools/plans/collect.yaml", c["uncommitted_code_changes"])

    def test_code_committed_after_the_freeze_is_seen(self):
        config.freeze(self.path, self.dir)
        self.git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qam", "freeze")
        os.makedirs(os.path.join(self.dir, "core"))
        with open(os.path.join(self.dir, "core", "x.cc"), "w") as f:
            f.write("int x;\n")
        with open(os.path.join(self.dir, "docs.md"), "w") as f:
            f.write("x\n")
        self.git("add", "-A")
        self.git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "code")
        c = self.check()
        self.assertFalse(c["matches"])
        self.assertEqual(c["code_changed_since_freeze"], ["core/x.cc", "docs.md"])

    def test_repeated_values_are_checked_against_their_files(self):
        world = os.path.join(self.dir, "sim_ode", "worlds", "power.yaml")
        with open(world) as f:
            text = f.read()
        cap = config.load(self.path)["power"]["scaled_capacity_wh"]
        with open(world, "w") as f:
            f.write(text.replace("capacity_wh: %g" % cap, "capacity_wh: %g" % (cap + 1)))
        self.assertTrue(any("capacity_wh" in p for p in self.check()["inconsistent"]))
        with self.assertRaises(config.ConfigError):
            config.freeze(self.path, self.dir)

    def test_freeze_refuses_uncommitted_changes(self):
        with open(os.path.join(self.dir, "behaviors", "lib.yaml"), "a") as f:
            f.write("# x\n")
        with self.assertRaises(config.ConfigError):
            config.freeze(self.path, self.dir)

    def test_seed_roles(self):
        cfg = config.load(self.path)
        self.assertEqual(config.seed_role(cfg, list(range(1, 31))), "exploration")
        self.assertEqual(config.seed_role(cfg, list(range(101, 131))), "confirmation")
        self.assertEqual(config.seed_role(cfg, [40, 41]), "other")
        with self.assertRaises(config.ConfigError):
            config.seed_role(cfg, list(range(95, 105)))


class CommandLine(unittest.TestCase):
    def test_confirmation_seeds_refused_before_anything_runs_when_not_frozen(self):
        cfg = config.load(os.path.join(ROOT, "tools", "experiment.yaml"))
        if cfg["frozen"]["commit"]:
            self.skipTest("the configuration is frozen")
        r = subprocess.run([os.path.join(ROOT, "tools", "experiment"), "power", "--first-seed",
                            "101", "--seeds", "1", "--no-build", "--out", tempfile.mkdtemp()],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("confirmation seeds", r.stderr)


if __name__ == "__main__":
    unittest.main()
