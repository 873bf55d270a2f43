#!/usr/bin/python3
"""Draw where a frame's time goes in the controller, from the figures of one bench run.

    tools/plot_phases.py [--bench results/bench.json] [--out docs/phases.png]

Left: the controller's phases per frame (p50 bar, p99 whisker) from `tools/bench --only lcm`
(`lcm_phase_*`: perception after the command; `lcm_before_tick_phase_*`: before the tick),
and from `tools/bench --only rt` when present (`rt_phase_*`, 1 ms real time under stress-ng,
SCHED_FIFO). Right: P2AT_FRAME to P2AT_CMD, p50 and p99, of both controllers and of the bare echo, their
ratios to the echo's written on the bars. Every figure is one run's: bench.json is rewritten by every run.
"""

import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PHASES = ["receive", "checks", "sense", "perception", "tick", "publish"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", default=os.path.join(ROOT, "results", "bench.json"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "phases.png"))
    a = ap.parse_args()
    try:
        b = json.load(open(a.bench))
    except (OSError, ValueError) as e:
        print("plot_phases.py: %s: %s" % (a.bench, e), file=sys.stderr)
        return 2
    series = [(p, label) for p, label in
              [("lcm_phase_", "lockstep, perception after the command"),
               ("lcm_before_tick_phase_", "lockstep, perception before the tick"),
               ("rt_phase_", "real time 1 ms, SCHED_FIFO, stress-ng")]
              if p + "tick_p50_us" in b]
    if not series:
        print("plot_phases.py: %s has no phase figures (run tools/bench --only lcm)" % a.bench,
              file=sys.stderr)
        return 2
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.5),
                                      gridspec_kw={"width_ratios": [3, 1.4]})
    width = 0.8 / len(series)
    for i, (prefix, label) in enumerate(series):
        xs = [k + (i - (len(series) - 1) / 2) * width for k in range(len(PHASES))]
        p50 = [b[prefix + p + "_p50_us"] for p in PHASES]
        p99 = [b[prefix + p + "_p99_us"] for p in PHASES]
        left.bar(xs, p50, width, label=label + " (p50; whisker p99)")
        left.errorbar(xs, p50, yerr=[[0] * len(p50), [max(0.0, h - l) for h, l in zip(p99, p50)]],
                      fmt="none", ecolor="black", capsize=3, lw=1)
    left.set_xticks(range(len(PHASES)))
    left.set_xticklabels(["receive and\ndecode", "checks", "sense into\nstate",
                          "perception", "tick", "encode and\npublish"])
    left.set_yscale("log")
    left.set_ylim(0.1, None)
    left.set_ylabel("us per frame (log)")
    left.set_title("ubf_controller: wall time per phase of a frame")
    left.legend(fontsize=8)
    left.grid(axis="y", alpha=0.3)

    sides = [("lcm_frame_to_cmd", "after\ncommand"), ("lcm_before_tick_frame_to_cmd", "before\ntick"),
             ("lcm_echo", "bare\necho")]
    sides = [(k, n) for k, n in sides if k + "_p99_us" in b]
    top = 0.0
    for j, q in enumerate(["p50", "p99"]):
        echo = b.get("lcm_echo_%s_us" % q)
        xs = [i + (j - 0.5) * 0.4 for i in range(len(sides))]
        values = [b.get("%s_%s_us" % (k, q), 0.0) for k, _ in sides]
        bars = right.bar(xs, values, 0.4, label=q, color=["C2", "C3"][j])
        for bar, v in zip(bars, values):
            note = "%.0f" % v + ("\n%.2fx" % (v / echo) if echo else "")
            right.annotate(note, (bar.get_x() + bar.get_width() / 2, v), ha="center",
                           va="bottom", fontsize=7)
        top = max([top] + values)
    right.set_xticks(range(len(sides)))
    right.set_xticklabels([n for _, n in sides])
    right.set_yscale("log")
    right.set_ylim(10, top * 4)
    right.set_ylabel("us (log), ratio to the echo's")
    right.set_title("P2AT_FRAME -> P2AT_CMD")
    right.legend(fontsize=8)
    right.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)
    print("plot_phases.py: wrote %s" % a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
