#!/usr/bin/python3
"""The demo's narration and result table.

    demo_report.py progress [--wall]   < deliberator progress lines (key=value, one per event);
                                       --wall: times from wall_s (real time, where t_s is
                                       the wall clock's stamp, not seconds of the run)
    demo_report.py table TRIAL_DIR     the result table of one run (deliberator.json, summary.json)
    demo_report.py compare DIR NAME... the hallway comparison of several runs
"""

import json
import os
import shlex
import sys


def fields(line):
    out = {}
    try:
        parts = shlex.split(line)
    except ValueError:
        return out
    for p in parts:
        if "=" in p:
            k, v = p.split("=", 1)
            out[k] = v
    return out


def progress(clock="t_s"):
    shown = set()
    for line in sys.stdin:
        f = fields(line.strip())
        ev, t = f.get("event"), "%7.1f s" % float(f.get(clock, "0"))
        if ev == "start":
            print("%s  mission: strategy %s, %s targets, %s OPs each" % (
                t, f.get("strategy"), f.get("targets"), f.get("ops_per_target")))
        elif ev == "decide" and f.get("choice"):
            print("%s  decide: %s for target %s -> %s (%s)" % (
                t, f.get("op"), f.get("target"), f.get("choice"), f.get("reason", "")))
        elif ev == "send":
            print("%s  OP dispatched: %s (target %s, allowed data: %s)" % (
                t, f.get("op"), f.get("target"), f.get("allowed")))
        elif ev == "item":
            key = (f.get("op_id"), f.get("hierarchy_id"))
            if f.get("status") == "running" and key not in shown:
                shown.add(key)
                print("%s    hierarchy chosen: %s over %s" % (
                    t, f.get("arbiter"), f.get("behaviors", "").replace(",", ", ")))
            elif f.get("status") in ("failed", "plan_failed"):
                print("%s    %s %s" % (t, f.get("op"), f.get("status").replace("_", " ")))
        elif ev == "complete":
            print("%s    goals reached: %s in %.1f s (charge %s %%)" % (
                t, f.get("op"), float(f.get("duration_s", "0")), f.get("charge_pct")))
        elif ev == "battery":
            print("%s    battery %s %%" % (t, f.get("charge_pct")))
        elif ev == "resources":
            print("%s    resources now: %s" % (t, f.get("available", "").replace(",", ", ")))
        elif ev == "devices":
            print("%s    devices failed: %s" % (t, f.get("failed", "").replace(",", ", ")))
        elif ev == "failed":
            print("%s    FAILED: %s (%s)" % (t, f.get("op"), f.get("why", "")))
        elif ev in ("mission_complete", "mission_failed"):
            print("%s  %s %s" % (t, ev.replace("_", " "), f.get("reason", "")))
        sys.stdout.flush()


def print_table(rows):
    """rows[0] is the header; columns padded to their widest cell."""
    widths = [max(len(str(r[i])) for r in rows) for i in range(len(rows[0]))]
    print()
    for i, r in enumerate(rows):
        print("  " + "  ".join(str(c).ljust(w) for c, w in zip(r, widths)))
        if i == 0:
            print("  " + "  ".join("-" * w for w in widths))


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError):
        return None


def table(trial):
    d = load(os.path.join(trial, "deliberator.json")) or {}
    s = load(os.path.join(trial, "summary.json")) or {}
    rows = [("target", "OP", "sensors", "arbiter", "behaviors", "outcome", "s")]
    for op in d.get("ops", []):
        sensors = [x for x in ("sonar", "laser") if x in op.get("allowed_data", [])]
        rows.append((op.get("target", ""), op.get("name", ""), "+".join(sensors) or "-",
                     op.get("arbiter") or "-", ", ".join(op.get("behaviors", [])) or "-",
                     op.get("outcome", ""), "%.1f" % op.get("duration_s", 0.0)))
    print_table(rows)
    print()
    print("  mission: %s (%s)" % (d.get("result", "?"), d.get("reason", "") or "all targets"))
    print("  targets delivered (ground truth): %s" % s.get("delivered", "?"))
    print("  remaining charge at the end of the mission: %s %%" % (
        "%.1f" % d["charge_end_pct"] if d.get("charge_end_pct") is not None else "?"))
    print("  mission time (simulated): %.1f s   wall time: %.2f s   collisions: %s" % (
        d.get("mission_time_s", float("nan")), d.get("wall_time_s", float("nan")), s.get("collisions", "?")))


def compare(base, names):
    rows = [("library", "reached", "time to goal s", "final error m", "path m", "switches")]
    for n in names:
        s = load(os.path.join(base, n, "summary.json")) or {}
        ops = [o for o in s.get("ops", []) if o.get("status") == "complete"]
        goal = (5.0, 4.0)
        err = ((s.get("truth", {}).get("x_m", 0) - goal[0]) ** 2 + (s.get("truth", {}).get("y_m", 0) - goal[1]) ** 2) ** 0.5
        rows.append((n, "yes" if ops else "no", "%.1f" % ops[0]["ended_s"] if ops else "-", "%.3f" % err,
                     "%.2f" % s.get("path_length_m", 0.0), str(s.get("behavior_switches", "?"))))
    print_table(rows)
    print("\n  paper (Fig. 3): 28 s and 0.2 m without VFH, 12 s and < 0.05 m with it")


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "progress":
        progress("wall_s" if "--wall" in sys.argv[2:] else "t_s")
    elif len(sys.argv) == 3 and sys.argv[1] == "table":
        table(sys.argv[2])
    elif len(sys.argv) >= 4 and sys.argv[1] == "compare":
        compare(sys.argv[2], sys.argv[3:])
    else:
        sys.exit(__doc__)
