#!/usr/bin/env python3
"""context-detect against the change-point detectors a user would pick instead.

Run by `bash crates/context-detect/benches/compare_peers.sh` (docs/context-detection.md,
"Against the peers"), which builds `microbot` and a venv with the pinned peers.

Series: the seven annotated series of the Turing Change Point Dataset (TCPD; van den Burg &
Williams 2020) that the `river` package ships in `river.drift.datasets`, with the annotations of
every annotator. Two are shipped raw and converted here exactly as TCPD's scripts do
(brent_spot: every 10th day from the year 2000; apple: every 3rd day after the first, Close and
Volume), so that the annotations' indices apply; bitcoin is cut where TCPD's ends (2019-06-19,
774 points; river's copy runs 48 points further).

Metric (TCPDBench's): a detection is a true positive for an annotated point within 5 points,
each matched once; the start 0 is added to every set; precision against the union of the
annotators' points, recall averaged over annotators, F1 = 2PR/(P+R). Delay: for online methods,
the mean over true positives of (index of the alarm that reported the point − annotated point).

Methods (every one gets the same input: each series standardised with its own mean and standard
deviation — look-ahead for an online method, but one scale for all; context-detect is also run on
the raw series, which it standardises online):

* context-detect (`microbot detect`, no --x: a Gaussian partial model per context; its points are
  the estimated starts `change_at`, its alarms the rows of the events; "context-detect, alarms"
  scores the same runs on their alarms, as the river detectors are scored);
* river's ADWIN, PageHinkley and KSWIN (online, univariate: run on each dimension, detections
  merged within the margin; the point is the alarm);
* the `changepoint` package's Bocpd (Bayesian online change-point detection, Adams & MacKay 2007,
  Normal-Gamma prior; points: the MAP segmentation of the run-length history);
* ruptures' Pelt (offline reference; cost l2, penalty BIC `d log n` by default);
* zero: no change point at all.

Protocols: each method's defaults, and the best F1 over a small grid per series ("oracle" in
TCPDBench's words: an upper bound of what tuning could give).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from itertools import product

import numpy as np

MARGIN = 5


# ---------------------------------------------------------------- data


def load_series():
    """(name, values n × d as float64, annotations {annotator: [points]}) for each series."""
    from river.drift import datasets as rds

    out = []
    for cls, name in [
        (rds.AirlinePassengers, "airline_passengers"),
        (rds.Apple, "apple"),
        (rds.Bitcoin, "bitcoin"),
        (rds.BrentSpotPrice, "brent_spot"),
        (rds.Occupancy, "occupancy"),
        (rds.RunLog, "run_log"),
        (rds.UKCoalEmploy, "uk_coal_employ"),
    ]:
        ds = cls()
        with open(ds.path, newline="") as fp:
            rows = list(csv.DictReader(fp))
        if name == "brent_spot":
            # TCPD's convert.py: chronological, every 10th, from the first day of 2000.
            rows = [r for i, r in enumerate(rows) if i % 10 == 0]
            start = next(i for i, r in enumerate(rows) if r["day"].endswith("2000"))
            values = [[float(r["DPB"])] for r in rows[start:]]
        elif name == "bitcoin":
            # TCPD's get_bitcoin.py ends the series on 2019-06-19; river's copy runs on to November.
            end = next(i for i, r in enumerate(rows) if r["date"] == "2019-06-19")
            values = [[float(r["price"])] for r in rows[: end + 1]]
        elif name == "apple":
            # TCPD's get_apple.py: drop the first row, every 3rd, Close and Volume.
            rows = rows[1:]
            values = [[float(r["Close"]), float(r["Volume"])] for i, r in enumerate(rows) if i % 3 == 0]
        else:
            cols = [c for c in rows[0] if c not in ("time", "date", "Date", "day", "Year")]
            values = [[float(r[c]) for c in cols] for r in rows]
        x = np.asarray(values, dtype=np.float64)
        top = max((p for pts in ds.annotations.values() for p in pts), default=0)
        assert top < len(x), f"{name}: annotation {top} beyond {len(x)} points"
        out.append((name, x, {k: list(v) for k, v in ds.annotations.items()}))
    return out


def standardise(x, ddof=0):
    sd = x.std(axis=0, ddof=ddof)
    sd[sd == 0] = 1.0
    return (x - x.mean(axis=0)) / sd


# ---------------------------------------------------------------- metric


def true_positives(truth, found, margin=MARGIN):
    """Annotated points matched by a detection within the margin, each detection used once
    (closest first, as TCPDBench)."""
    found = set(found)
    tp = set()
    for tau in sorted(truth):
        close = sorted((abs(tau - x), x) for x in found if abs(tau - x) <= margin)
        if close:
            tp.add(tau)
            found.remove(close[0][1])
    return tp


def f1(annotations, points, margin=MARGIN):
    per = [set(v) | {0} for v in annotations.values()]
    found = set(points) | {0}
    union = set().union(*per)
    p = len(true_positives(union, found, margin)) / len(found)
    r = sum(len(true_positives(t, found, margin)) / len(t) for t in per) / len(per)
    return 0.0 if p + r == 0 else 2 * p * r / (p + r), p, r


def delay(annotations, points, alarms, margin=MARGIN):
    """Mean (alarm − annotated point) over the matched pairs of the union of annotations."""
    union = sorted(set().union(*[set(v) for v in annotations.values()]))
    free = dict(zip(points, alarms))
    out = []
    for tau in union:
        close = sorted((abs(tau - x), x) for x in free if abs(tau - x) <= margin)
        if close:
            x = close[0][1]
            out.append(free.pop(x) - tau)
    return float(np.mean(out)) if out else None


# ---------------------------------------------------------------- methods


def merge(points, margin=MARGIN):
    """Sorted points, dropping any within the margin of a kept earlier one."""
    kept = []
    for p in sorted(points):
        if not kept or p - kept[-1] > margin:
            kept.append(p)
    return kept


def per_dimension(make, x):
    """Run a univariate river detector on every dimension; alarms merged."""
    found = []
    for j in range(x.shape[1]):
        det = make()
        for t, v in enumerate(x[:, j]):
            det.update(float(v))
            if det.drift_detected:
                found.append(t)
    pts = merge(found)
    return pts, pts


def adwin(x, delta=0.002):
    from river.drift import ADWIN

    return per_dimension(lambda: ADWIN(delta=delta), x)


def page_hinkley(x, threshold=50.0, delta=0.005, min_instances=30):
    from river.drift import PageHinkley

    return per_dimension(lambda: PageHinkley(min_instances=min_instances, delta=delta, threshold=threshold), x)


def kswin(x, alpha=0.005, window_size=100, stat_size=30):
    from river.drift import KSWIN

    n = len(x)
    if window_size > n:
        return [], []
    return per_dimension(lambda: KSWIN(alpha=alpha, window_size=window_size, stat_size=stat_size, seed=42), x)


def bocpd(x, lam=100.0):
    import changepoint as cpl

    found = []
    for j in range(x.shape[1]):
        det = cpl.Bocpd(cpl.NormalGamma(), lam)
        hist = [det.step(float(v)) for v in x[:, j]]
        found += [int(c) for c in cpl.map_changepoints(hist) if c > 0]
    pts = merge(found)
    return pts, [None] * len(pts)


def offline(algo, x, pen=None, model="l2"):
    """ruptures' `algo` (Pelt, Binseg) over x, penalty `d log n` by default: its change points."""
    n, d = x.shape
    pen = d * math.log(n) if pen is None else pen
    bk = algo(model=model, min_size=2, jump=1).fit(x).predict(pen=pen)
    pts = [b for b in bk if b < n]
    return pts, [None] * len(pts)


def pelt(x, pen=None, model="l2"):
    import ruptures as rpt

    return offline(rpt.Pelt, x, pen, model)


def binseg(x, pen=None, model="l2"):
    import ruptures as rpt

    return offline(rpt.Binseg, x, pen, model)


def zero(x):
    return [], []


MICROBOT = None


def detect_rows(x, **opts):
    """`microbot detect` over the series (columns y0.., no inputs): its output rows, split."""
    cols = [f"y{j}" for j in range(x.shape[1])]
    text = ",".join(cols) + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in x)
    args = [MICROBOT, "detect", "--input", "-", "--y", ",".join(cols)]
    for k, v in opts.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    out = subprocess.run(args, input=text, capture_output=True, text=True, check=True).stdout
    return [line.split(",") for line in out.splitlines()[1:]]


def ours(x, **opts):
    """The estimated starts (`change_at`, 0-based) and the alarm rows of `microbot detect`."""
    events = [r for r in detect_rows(x, **opts) if r[2] != "none"]
    return [int(r[4]) - 1 for r in events], [int(r[0]) - 1 for r in events]


def ours_alarms(x, **opts):
    """The same run scored on its alarms (the rows of its events), as the river detectors are."""
    _, alarms = ours(x, **opts)
    return alarms, alarms


def contexts_of(x, **opts):
    """How many contexts `microbot detect` opens, and how many of its events are returns."""
    events = [r[2] for r in detect_rows(x, **opts)]
    return 1 + events.count("new"), events.count("switch")


def grid(**axes):
    keys = list(axes)
    return [dict(zip(keys, vals)) for vals in product(*(axes[k] for k in keys))]


METHODS = {
    # name: (function, default options, grid, online?)
    "context-detect": (ours, {}, grid(threshold=[2, 5, 9.4, 20, 50], min_samples=[2, 5, 10, 20], kappa=[1.5, 2, 3]), True),
    "context-detect, alarms": (
        ours_alarms,
        {},
        grid(threshold=[2, 5, 9.4, 20, 50], min_samples=[2, 5, 10, 20], kappa=[1.5, 2, 3]),
        True,
    ),
    "ADWIN": (adwin, {}, grid(delta=[1e-5, 1e-4, 1e-3, 0.002, 0.01, 0.05, 0.1, 0.3, 0.5]), True),
    "PageHinkley": (
        page_hinkley,
        {},
        grid(threshold=[2, 5, 10, 20, 50, 100], delta=[0.005, 0.05, 0.2], min_instances=[5, 30]),
        True,
    ),
    "KSWIN": (
        kswin,
        {},
        [o for o in grid(alpha=[1e-4, 1e-3, 0.005, 0.05], window_size=[30, 50, 100], stat_size=[10, 20, 30])
         if 2 * o["stat_size"] <= o["window_size"]],  # river samples stat_size of window − stat_size
        True,
    ),
    "BOCPD": (bocpd, {}, grid(lam=[10, 30, 100, 300, 1000]), False),  # MAP points: no alarm times
    "Pelt (offline)": (pelt, {}, grid(pen=[0.5, 1, 2, 5, 10, 20, 50, 100, 200], model=["l2", "rbf"]), False),
    "zero": (zero, {}, [{}], False),
}


def main():
    global MICROBOT
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--microbot", default="target/release/microbot")
    ap.add_argument("--out", default="docs/results/detect-peers")
    ap.add_argument("--redraw", action="store_true", help="only rewrite table.md from OUT/results.json")
    args = ap.parse_args()
    MICROBOT = args.microbot
    if args.redraw:
        result = json.load(open(os.path.join(args.out, "results.json")))
        write_atomic(os.path.join(args.out, "table.md"), table(result["rows"], result["versions"]))
        return
    series = load_series()
    rows = []
    t0 = time.time()
    for name, raw, ann in series:
        x = standardise(raw)
        for method, (fn, defaults, space, online) in METHODS.items():
            f_def, p_def, r_def = f1(ann, (pts := fn(x, **defaults))[0])
            d_def = delay(ann, *pts) if online else None
            scores = [f1(ann, fn(x, **o)[0])[0] for o in space]
            best = max(((f, i) for i, f in enumerate(scores)), key=lambda t: (t[0], -t[1]))
            rows.append(
                {
                    "series": name,
                    "n": len(x),
                    "dims": x.shape[1],
                    "method": method,
                    "f1_default": f_def,
                    "precision_default": p_def,
                    "recall_default": r_def,
                    "detections_default": len(pts[0]),
                    "delay_default": d_def,
                    "f1_grid": best[0],
                    "grid_best": space[best[1]],
                    "grid_size": len(space),
                    "grid_f1": scores,
                }
            )
            print(f"{name:20s} {method:16s} F1 default {f_def:.3f}  grid {best[0]:.3f}", file=sys.stderr)
        f_raw = f1(ann, ours(raw)[0])[0]
        k, returns = contexts_of(raw)
        rows.append({"series": name, "n": len(x), "dims": x.shape[1], "method": "context-detect (raw)", "f1_default": f_raw,
                     "contexts_default": k, "returns_default": returns})
    os.makedirs(args.out, exist_ok=True)
    versions = {}
    for mod in ["river", "ruptures", "changepoint", "numpy"]:
        try:
            from importlib.metadata import version

            versions[mod] = version(mod)
        except Exception:  # noqa: BLE001
            versions[mod] = "?"
    result = {"margin": MARGIN, "versions": versions, "seconds": round(time.time() - t0, 1), "rows": rows}
    write_atomic(os.path.join(args.out, "results.json"), json.dumps(result, indent=1) + "\n")
    write_atomic(os.path.join(args.out, "table.md"), table(rows, versions))
    print(table(rows, versions))


def table(rows, versions):
    methods = list(METHODS)
    names = sorted({r["series"] for r in rows})
    get = {(r["series"], r["method"]): r for r in rows}
    out = io.StringIO()
    for proto, key in [("defaults", "f1_default"), ("best of the grid per series", "f1_grid")]:
        out.write(f"\n**F1 (margin {MARGIN}), {proto}**\n\n")
        out.write("| series | n × d | " + " | ".join(methods) + " |\n")
        out.write("|---|---|" + "---|" * len(methods) + "\n")
        for s in names:
            r0 = get[(s, methods[0])]
            vals = [get[(s, m)][key] for m in methods]
            top = max(vals)
            cells = [f"**{v:.3f}**" if v == top else f"{v:.3f}" for v in vals]
            out.write(f"| {s} | {r0['n']} × {r0['dims']} | " + " | ".join(cells) + " |\n")
        means = [np.mean([get[(s, m)][key] for s in names]) for m in methods]
        out.write("| **mean** | | " + " | ".join(f"{v:.3f}" for v in means) + " |\n")
    out.write(f"\n**Paired over the {len(names)} series: {methods[0]} − X** (mean difference of F1, 95 % Student t interval; *ahead*/*behind* when the interval excludes 0)\n\n")
    out.write("| X | defaults | best of the grid |\n|---|---|---|\n")
    for m in methods[1:]:
        cells = []
        for key in ["f1_default", "f1_grid"]:
            d = np.array([get[(s, methods[0])][key] - get[(s, m)][key] for s in names])
            lo, hi = t_interval(d)
            verdict = "ahead" if lo > 0 else "behind" if hi < 0 else "tie"
            cells.append(f"{verdict} {d.mean():+.3f} [{lo:+.3f}, {hi:+.3f}]")
        out.write(f"| {m} | " + " | ".join(cells) + " |\n")
    out.write("\n**Detection delay, defaults** (mean alarm − annotated point over true positives, in points)\n\n")
    online = [m for m in methods if METHODS[m][3]]
    out.write("| series | " + " | ".join(online) + " |\n|---|" + "---|" * len(online) + "\n")
    for s in names:
        cells = []
        for m in online:
            d = get[(s, m)]["delay_default"]
            cells.append("–" if d is None else f"{d:.1f}")
        out.write(f"| {s} | " + " | ".join(cells) + " |\n")
    out.write("\n**context-detect on the raw series** (it standardises online): F1, contexts opened, returns to a known context\n\n")
    out.write("| series | F1 | contexts | returns |\n|---|---|---|---|\n")
    for s in names:
        r = get[(s, "context-detect (raw)")]
        out.write(f"| {s} | {r['f1_default']:.3f} | {r['contexts_default']} | {r['returns_default']} |\n")
    out.write("\nVersions: " + ", ".join(f"{k} {v}" for k, v in versions.items()) + ".\n")
    return out.getvalue()


# Two-sided 95 % quantiles of Student's t, by degrees of freedom.
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
        11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 16: 2.120, 17: 2.110, 18: 2.101, 19: 2.093, 20: 2.086,
        21: 2.080, 22: 2.074, 23: 2.069, 24: 2.064, 25: 2.060, 26: 2.056, 27: 2.052, 28: 2.048, 29: 2.045, 30: 2.042}


def t_interval(d):
    n = len(d)
    half = T975[n - 1] * d.std(ddof=1) / math.sqrt(n)
    return d.mean() - half, d.mean() + half


def write_atomic(path, text):
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path) or ".", prefix=".tmp-")
    with os.fdopen(fd, "w") as fp:
        fp.write(text)
    os.replace(tmp, path)


if __name__ == "__main__":
    main()
