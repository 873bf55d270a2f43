"""The experiments' configuration file (tools/experiment.yaml): loading, checking, freezing.

check() answers, for one run, whether it runs on the frozen configuration: the files the
configuration names have the digests recorded at the freeze, the values the configuration
repeats (battery, OP timeouts) agree with those files, and the code has not changed since the
frozen commit (results/ and docs/ aside). tools/experiment writes the answer into summary.json.
"""

import datetime
import hashlib
import os
import re
import subprocess

import yaml

# Paths under these never change what an experiment does.
NOT_CODE = ("results/", "docs/", "README.md")


class ConfigError(Exception):
    pass


def load(path):
    try:
        with open(path) as f:
            cfg = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise ConfigError("%s: %s" % (path, e))
    for key in ("frozen", "seeds", "bootstrap", "power", "hallway"):
        if not isinstance(cfg, dict) or key not in cfg:
            raise ConfigError("%s: missing section '%s'" % (path, key))
    return cfg


def input_files(cfg):
    """Every file the configuration names, repository-relative, sorted."""
    p, h = cfg["power"], cfg["hallway"]
    files = {p["world"], p["plan"], h["world"], h["plan"]}
    files.update(p["libraries"])
    for libs in h["variants"].values():
        files.update(libs)
    return sorted(files)


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _git(root, *args):
    r = subprocess.run(["git", "-C", root] + list(args), capture_output=True, text=True)
    return r.stdout.rstrip("\n") if r.returncode == 0 else None


def _is_code(path, config_rel):
    return path != config_rel and not path.startswith(NOT_CODE)


def consistency(cfg, root):
    """Values the configuration repeats that disagree with the files they come from."""
    problems = []
    p = cfg["power"]
    with open(os.path.join(root, p["world"])) as f:
        battery = (yaml.safe_load(f) or {}).get("battery", {})
    if battery.get("capacity_wh") != p["scaled_capacity_wh"]:
        problems.append("%s: battery.capacity_wh is %s, the configuration says %s"
                        % (p["world"], battery.get("capacity_wh"), p["scaled_capacity_wh"]))
    if battery.get("initial_pct", 100) != p["initial_charge_pct"]:
        problems.append("%s: battery.initial_pct is %s, the configuration says %s"
                        % (p["world"], battery.get("initial_pct"), p["initial_charge_pct"]))
    for section in ("power", "hallway"):
        s = cfg[section]
        with open(os.path.join(root, s["plan"])) as f:
            plan = yaml.safe_load(f) or {}
        timeouts = (plan.get("deliberator") or {}).get("op_timeout_s", {})
        if timeouts != s["op_timeout_s"]:
            problems.append("%s: deliberator.op_timeout_s is %s, the configuration says %s"
                            % (s["plan"], timeouts, s["op_timeout_s"]))
    return problems


def check(cfg, root, config_path, overrides=()):
    """The configuration check of one run, as summary.json's `config`."""
    config_rel = os.path.relpath(config_path, root)
    frozen = cfg["frozen"] or {}
    recorded = frozen.get("sha256") or {}
    out = {"file": config_rel, "frozen_commit": frozen.get("commit"),
           "frozen_date": frozen.get("date"), "head": _git(root, "rev-parse", "HEAD"),
           "inputs_changed": [], "code_changed_since_freeze": None,
           "uncommitted_code_changes": None, "inconsistent": consistency(cfg, root),
           "overrides": list(overrides)}
    for rel in input_files(cfg):
        digest = sha256(os.path.join(root, rel))
        if recorded and recorded.get(rel) != digest:
            out["inputs_changed"].append(rel)
    status = _git(root, "status", "--porcelain", "--untracked-files=no")
    if status is not None:
        out["uncommitted_code_changes"] = sorted(
            line[3:] for line in status.splitlines() if _is_code(line[3:], config_rel))
    if out["frozen_commit"]:
        diff = _git(root, "diff", "--name-only", out["frozen_commit"], "HEAD")
        if diff is not None:
            out["code_changed_since_freeze"] = sorted(
                x for x in diff.splitlines() if _is_code(x, config_rel))
    out["matches"] = not mismatches(out)
    return out


def mismatches(c):
    """Why a check() does not match the frozen configuration, one phrase per reason."""
    if not c["frozen_commit"]:
        why = ["the configuration is not frozen (tools/experiment freeze)"]
    elif c["code_changed_since_freeze"] is None:
        why = ["the code cannot be compared with the frozen commit %s" % c["frozen_commit"]]
    else:
        why = []
    if c["uncommitted_code_changes"] is None:
        why.append("the repository is not a git work tree")
    if c["inputs_changed"]:
        why.append("inputs changed since the freeze: " + ", ".join(c["inputs_changed"]))
    why += c["inconsistent"]
    if c["overrides"]:
        why.append("options that differ from it: " + "; ".join(c["overrides"]))
    if c["code_changed_since_freeze"]:
        why.append("code changed since the freeze: %d files (%s)" % (
            len(c["code_changed_since_freeze"]), ", ".join(c["code_changed_since_freeze"][:5])))
    if c["uncommitted_code_changes"]:
        why.append("uncommitted changes: " + ", ".join(c["uncommitted_code_changes"][:5]))
    return why


def seed_role(cfg, seeds):
    """'exploration', 'confirmation' or 'other' for a list of seeds; raises when a run mixes
    confirmation seeds with others."""
    def span(name):
        s = cfg["seeds"][name]
        return set(range(s["first"], s["first"] + s["count"]))
    conf = span("confirmation")
    inside = [s for s in seeds if s in conf]
    if inside and len(inside) != len(seeds):
        raise ConfigError("seeds %d..%d mix confirmation seeds (%s) with others; run the "
                          "confirmation seeds on their own"
                          % (min(seeds), max(seeds), _span_text(cfg, "confirmation")))
    if inside:
        return "confirmation"
    return "exploration" if set(seeds) <= span("exploration") else "other"


def _span_text(cfg, name):
    s = cfg["seeds"][name]
    return "%d..%d" % (s["first"], s["first"] + s["count"] - 1)


def freeze(config_path, root):
    """Record HEAD and the input digests in the configuration file; refuses when the code or the
    inputs have uncommitted changes or the configuration disagrees with its files."""
    cfg = load(config_path)
    problems = consistency(cfg, root)
    if problems:
        raise ConfigError("cannot freeze: " + "; ".join(problems))
    config_rel = os.path.relpath(config_path, root)
    status = _git(root, "status", "--porcelain", "--untracked-files=no")
    if status is None:
        raise ConfigError("cannot freeze: %s is not a git work tree" % root)
    dirty = [line[3:] for line in status.splitlines() if _is_code(line[3:], config_rel)]
    if dirty:
        raise ConfigError("cannot freeze: uncommitted changes in " + ", ".join(dirty[:8]))
    head = _git(root, "rev-parse", "HEAD")
    lines = ["frozen:", "  commit: %s" % head,
             "  date: '%s'" % datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d"),
             "  sha256:"]
    lines += ["    %s: %s" % (rel, sha256(os.path.join(root, rel))) for rel in input_files(cfg)]
    with open(config_path) as f:
        text = f.read()
    new, n = re.subn(r"^frozen:\n(?:[ \t]+.*\n)*", "\n".join(lines) + "\n", text, count=1,
                     flags=re.M)
    if n != 1:
        raise ConfigError("%s: no top-level 'frozen:' block to rewrite" % config_path)
    with open(config_path, "w") as f:
        f.write(new)
    return head
