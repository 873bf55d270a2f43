"""Statistics of the paper's experiments (tools/experiment, issue 13 line 3).

Intervals are percentile bootstrap intervals: resample the trials with replacement, take the
statistic of each resample, and report the (1 - level) / 2 and (1 + level) / 2 quantiles of those
statistics. The resampling generator is seeded (tools/experiment.yaml, `bootstrap.seed`), so the
same trials always give the same interval. Differences between two strategies are paired by seed
when every trial counts (a seed fixes the world's noise, so trials of one seed under two
strategies are not independent): the seeds are resampled and the mean of the per-seed differences
taken. Over completed trials only, the two sets of seeds differ, so the two groups are resampled
independently.
"""

import math
import random

DEFAULT_RESAMPLES = 10000
DEFAULT_LEVEL = 0.95


def _clean(values):
    return [float(v) for v in values
            if v is not None and not (isinstance(v, float) and math.isnan(v))]


def quantile(sorted_values, q):
    """The q-quantile (0..1) of an ascending list, linear between order statistics."""
    if not sorted_values:
        return None
    pos = q * (len(sorted_values) - 1)
    lo = int(math.floor(pos))
    hi = min(lo + 1, len(sorted_values) - 1)
    return sorted_values[lo] + (sorted_values[hi] - sorted_values[lo]) * (pos - lo)


def _interval(stats, level):
    stats.sort()
    return [quantile(stats, (1.0 - level) / 2.0), quantile(stats, (1.0 + level) / 2.0)]


def _mean(values):
    return sum(values) / len(values)


def bootstrap_mean(values, seed, resamples=DEFAULT_RESAMPLES, level=DEFAULT_LEVEL):
    """{"n", "mean", "ci": [lo, hi], "level"} of the mean of values (None and NaN left out);
    mean and ci are None when there is nothing to average."""
    v = _clean(values)
    out = {"n": len(v), "mean": _mean(v) if v else None, "ci": None, "level": level}
    if len(v) >= 2:
        rng = random.Random(seed)
        n = len(v)
        out["ci"] = _interval([_mean([v[rng.randrange(n)] for _ in range(n)])
                               for _ in range(resamples)], level)
    elif v:
        out["ci"] = [v[0], v[0]]
    return out


def bootstrap_paired_difference(a, b, seed, resamples=DEFAULT_RESAMPLES, level=DEFAULT_LEVEL):
    """The mean of a[i] - b[i] over the pairs where both are numbers, with its interval: a and b
    are aligned (the same seed at the same index)."""
    pairs = [(x, y) for x, y in zip(a, b) if _clean([x]) and _clean([y])]
    d = bootstrap_mean([float(x) - float(y) for x, y in pairs], seed, resamples, level)
    d["pairs"] = d.pop("n")
    return d


def bootstrap_difference(a, b, seed, resamples=DEFAULT_RESAMPLES, level=DEFAULT_LEVEL):
    """mean(a) - mean(b) for two independent groups, each resampled on its own."""
    va, vb = _clean(a), _clean(b)
    out = {"n_a": len(va), "n_b": len(vb), "mean": None, "ci": None, "level": level}
    if not va or not vb:
        return out
    out["mean"] = _mean(va) - _mean(vb)
    if len(va) < 2 and len(vb) < 2:
        out["ci"] = [out["mean"], out["mean"]]
        return out
    rng = random.Random(seed)
    na, nb = len(va), len(vb)
    out["ci"] = _interval([_mean([va[rng.randrange(na)] for _ in range(na)]) -
                           _mean([vb[rng.randrange(nb)] for _ in range(nb)])
                           for _ in range(resamples)], level)
    return out


def energy_wh(power_rows):
    """Energy drawn over a trial, in Wh, from power.csv's rows (t_s, draw_w): each row's draw
    held from the row before it (the first row from t = 0)."""
    total, t_prev = 0.0, 0.0
    for r in power_rows:
        t = float(r["t_s"])
        total += float(r["draw_w"]) * max(0.0, t - t_prev)
        t_prev = t
    return total / 3600.0


def rounded(entry, digits=4):
    """A copy of a statistics entry with its numbers rounded for summary.json."""
    def r(x):
        return None if x is None else round(x, digits)
    out = dict(entry)
    for k in ("mean",):
        if k in out:
            out[k] = r(out[k])
    if out.get("ci"):
        out["ci"] = [r(x) for x in out["ci"]]
    return out


def bootstrap_paired_relative(a, b, seed, resamples=DEFAULT_RESAMPLES, level=DEFAULT_LEVEL):
    """100 * (mean(a) / mean(b) - 1) over the aligned pairs where both are numbers (the paper's
    "17 % more charge"), with its interval from resampling the pairs; None where mean(b) is 0."""
    pairs = [(float(x), float(y)) for x, y in zip(a, b) if _clean([x]) and _clean([y])]
    out = {"pairs": len(pairs), "mean": None, "ci": None, "level": level}

    def rel(ps):
        den = sum(y for _, y in ps)
        return None if den == 0 else 100.0 * (sum(x for x, _ in ps) / den - 1.0)

    if not pairs:
        return out
    out["mean"] = rel(pairs)
    rng = random.Random(seed)
    n = len(pairs)
    stats = [r for r in (rel([pairs[rng.randrange(n)] for _ in range(n)]) for _ in range(resamples))
             if r is not None]
    if stats:
        out["ci"] = _interval(stats, level)
    return out
