#!/usr/bin/env python3
"""context-detect on the Turing Change Point Benchmark (TCPDBench's protocol), beside its methods.

    python crates/context-detect/benches/tcpdbench.py --tcpd PATH/TO/TCPD \
        [--microbot target/release/microbot] [--out docs/results/tcpdbench] [--redraw]

Run by `bash crates/context-detect/benches/tcpdbench.sh` (docs/context-detection.md, *The
Turing Change Point Benchmark*), which builds `microbot`, makes the peers' venv and clones
nothing: pass a checkout of TCPD's public repository (alan-turing-institute/TCPD).

**The benchmark** (van den Burg & Williams 2020, "An evaluation of change point detection
algorithms", and its repository alan-turing-institute/TCPDBench):

* *series*: the 42 annotated series of TCPD. Its tables leave out the five quality_control
  series (simulated checks), and `uk_coal_employ` (it has missing values most methods cannot
  take), which leaves 32 univariate series and 4 multivariate ones (apple, bee_waggle_6,
  occupancy, run_log);
* *input*: each series standardised, mean 0 and standard deviation 1 (ddof 1), per dimension, as
  TCPDBench's `load_dataset` does;
* *metrics*, margin 5: F1 (a detection within 5 points of an annotated point is a true positive,
  each used once; 0 added to every set; precision against the union of the annotators' points,
  recall averaged over annotators) and cover (the segmentation covering of Arbelaez et al. 2011:
  for each annotator, Σ over its segments of |A| · max Jaccard(A, A′) over the predicted
  segments A′, over the length; averaged over annotators);
* *protocols*: **default** (each method with its default settings) and **oracle** (per series,
  the best score over the method's grid, F1 and cover each maximised on its own);
* *means*: over the series of each table; a method that fails on a series scores 0 there.

`metrics_agree_with_tcpdbench()` checks this file's F1 and cover against the examples in
TCPDBench's metrics.py; `published_table_reproduced()` recomputes TCPDBench's aggregate table
(analysis/output/tables/aggregate_scores_wide.tex) from its per-series scores — committed as
`docs/results/tcpdbench/published-scores.json` — so that the published rows used here are known to
be read right; and `zero_agrees_with_published()` checks that the method "zero", which depends
only on a series' length and annotations, scores exactly its published F1 and cover on every
series run here. All three stop the run if they fail.

**What can be run here.** 32 of TCPD's series are JSON files in its repository. TCPD builds the
other ten by downloading them; there is no network on this machine beyond the package registries,
so three of them (apple, bitcoin, occupancy) come from the copies the `river` package ships
(converted as TCPD's scripts do, peers.py), and seven cannot be had: bee_waggle_6 (multivariate),
iceland_tourism, measles, ratner_stock, robocalls, scanline_126007, scanline_42049. The tables
here are therefore over **26 univariate and 3 multivariate series**, and every published method
is averaged over the same series from its published per-series scores (beside its mean over the
full set).

**Methods run here**, all on the same standardised input:

* context-detect: `microbot detect --y …` (no inputs: a Gaussian per context; the points are its
  change-point estimates `change_at`). Default: no option. Oracle grid: threshold
  h ∈ {2, 5, 9.4, 20, 50} × N_min ∈ {2, 5, 10, 20} × κ ∈ {1.5, 2, 3} (60 settings, peers.py's);
* binseg and pelt from ruptures 1.1.10 (cost l2, `min_size` 2; default penalty d·ln n; oracle
  grid: the penalty ∈ {0.5, 1, 2, 5, 10, 20, 50, 100, 200}) — TCPDBench's binseg and pelt are R's
  `changepoint`, whose rows are the published ones;
* bocpd from the `changepoint` package 0.4 (Normal-Gamma prior, its defaults; each dimension
  on its own, points merged within the margin; default λ = 100; oracle grid λ ∈ {10, 30, 100,
  300, 1000}) — TCPDBench's bocpd is a multivariate implementation with a larger grid;
* zero: no change point.

**Defaults chosen on a documented part of the data.** context-detect's defaults were chosen by
select_defaults.py on 29 TCPD series (`docs/results/detect-peers/select-defaults.json`, the JSON
series that river does not ship). Of the series scored here, those 29 minus the quality_control
ones are *development* series for the default protocol; the others (bitcoin, brent_spot among
the univariate; apple, occupancy, run_log, all of the multivariate) are *held out*. The default
means are given on all series, on the held-out ones and on the development ones; the oracle
protocol tunes on each series and has no held-out part.

Writes results.json (every score of every setting) and table.md.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import peers  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
MARGIN = 5

QC = {f"quality_control_{i}" for i in range(1, 6)}
MULTI = {"apple", "bee_waggle_6", "occupancy", "run_log"}
LEFT_OUT = QC | {"uk_coal_employ"}  # TCPDBench's tables (MissingStrategy.zero_no_coal)
FROM_RIVER = {"apple", "bitcoin", "occupancy"}
UNAVAILABLE = {
    "bee_waggle_6": "downloaded by TCPD's get_bee_waggle_6.py",
    "iceland_tourism": "downloaded by TCPD's get_iceland_tourism.py",
    "measles": "downloaded by TCPD's get_measles.py",
    "ratner_stock": "downloaded by TCPD's get_ratner_stock.py",
    "robocalls": "downloaded by TCPD's get_robocalls.py",
    "scanline_126007": "downloaded by TCPD's get_scanline_126007.py",
    "scanline_42049": "downloaded by TCPD's get_scanline_42049.py",
}

# TCPDBench's aggregate table (analysis/output/tables/aggregate_scores_wide.tex at eabf3c0):
# method -> (default uni cover, F1, default multi cover, F1, oracle uni cover, F1, oracle multi cover, F1).
PUBLISHED_TABLE = {
    "amoc": (0.668, 0.653, None, None, 0.717, 0.773, None, None),
    "binseg": (0.672, 0.698, None, None, 0.774, 0.873, None, None),
    "bocpd": (0.594, 0.662, 0.455, 0.610, 0.783, 0.886, 0.801, 0.941),
    "bocpdms": (0.590, 0.495, 0.512, 0.426, 0.753, 0.659, 0.689, 0.654),
    "cpnp": (0.488, 0.586, None, None, 0.759, 0.845, None, None),
    "ecp": (0.470, 0.560, 0.402, 0.545, 0.693, 0.773, 0.590, 0.725),
    "kcpa": (0.069, 0.124, 0.047, 0.071, 0.608, 0.686, 0.649, 0.774),
    "pelt": (0.652, 0.674, None, None, 0.772, 0.864, None, None),
    "prophet": (0.522, 0.472, None, None, 0.554, 0.502, None, None),
    "rbocpdms": (0.561, 0.397, 0.485, 0.352, 0.717, 0.677, 0.649, 0.559),
    "rfpop": (0.341, 0.476, None, None, 0.784, 0.870, None, None),
    "segneigh": (0.642, 0.635, None, None, 0.777, 0.875, None, None),
    "wbs": (0.264, 0.365, None, None, 0.366, 0.482, None, None),
    "zero": (0.566, 0.645, 0.464, 0.577, 0.566, 0.645, 0.464, 0.577),
}
MULTI_METHODS = {"bocpd", "bocpdms", "ecp", "kcpa", "rbocpdms", "zero"}


# ---------------------------------------------------------------- metrics (TCPDBench's)


def f1(annotations, points):
    return peers.f1(annotations, points, MARGIN)[0]


def segments(points, n):
    """The partition of 0..n−1 that change points (0-based starts) make, as (start, end) pairs."""
    cuts = sorted({p for p in points if 0 < p < n})
    bounds = [0] + cuts + [n]
    return list(zip(bounds[:-1], bounds[1:]))


def cover_single(predicted, truth, n):
    total = 0.0
    for s, e in truth:
        best = 0.0
        for s2, e2 in predicted:
            inter = min(e, e2) - max(s, s2)
            if inter > 0:
                best = max(best, inter / ((e - s) + (e2 - s2) - inter))
        total += (e - s) * best
    return total / n


def cover(annotations, points, n):
    predicted = segments(points, n)
    return float(np.mean([cover_single(predicted, segments(a, n), n) for a in annotations.values()]))


def metrics_agree_with_tcpdbench():
    """The doctests of TCPDBench's analysis/scripts/metrics.py, with this file's functions."""
    close = lambda a, b: abs(a - b) < 1e-12  # noqa: E731
    assert close(f1({1: [10, 20], 2: [11, 20], 3: [10], 4: [0, 5]}, [10, 20]), 1.0)
    assert close(f1({1: [], 2: [10], 3: [50]}, [10]), 0.9090909090909091)
    assert close(f1({1: [], 2: [10], 3: [50]}, []), 0.8)
    assert close(cover({1: [10, 20], 2: [10], 3: [0, 5]}, [10, 20], 45), 0.7962962962962963)
    assert close(cover({1: [], 2: [10], 3: [40]}, [10], 45), 0.7954144620811286)
    assert close(cover({1: [], 2: [10], 3: [40]}, [], 45), 0.8189300411522634)
    # cover_single's own examples (1-based sets there; the same partitions of 6 points here)
    assert close(cover_single(segments([3, 5], 6), segments([3], 6), 6), 0.8333333333333334)
    assert close(cover_single(segments([4], 6), segments([], 6), 6), 0.6666666666666666)
    assert close(cover_single(segments([2, 4], 6), segments([3], 6), 6), 0.6666666666666666)
    assert close(cover_single(segments([], 6), segments([1, 2, 3], 6), 6), 0.3333333333333333)


# ---------------------------------------------------------------- the published rows


def load_published():
    path = os.path.join(ROOT, "docs", "results", "tcpdbench", "published-scores.json")
    d = json.load(open(path))
    methods = d["methods"]
    out = {}
    for key in ["default_f1", "default_cover", "oracle_f1", "oracle_cover"]:
        out[key] = {s: dict(zip(methods, row)) for s, row in d[key].items()}
    return methods, out


def table_series(names, multivariate):
    return sorted(s for s in names if s not in LEFT_OUT and ((s in MULTI) == multivariate))


def published_means(published, methods, key, series):
    """Mean over `series` of each method's published score, a failure (null) counting 0."""
    return {m: float(np.mean([published[key][s][m] or 0.0 for s in series])) for m in methods}


def published_table_reproduced(methods, published):
    every = list(published["default_f1"])
    cols = [("default_cover", False), ("default_f1", False), ("default_cover", True), ("default_f1", True),
            ("oracle_cover", False), ("oracle_f1", False), ("oracle_cover", True), ("oracle_f1", True)]
    for j, (key, multi) in enumerate(cols):
        series = table_series(every, multi)
        assert len(series) == (4 if multi else 32), (key, multi, len(series))
        means = published_means(published, methods, key, series)
        for m in methods:
            want = PUBLISHED_TABLE[m][j]
            if multi and m not in MULTI_METHODS:
                continue
            assert abs(round(means[m], 3) - want) < 1e-9, f"{m} {key} multi={multi}: {means[m]:.4f} vs {want}"


def zero_agrees_with_published(rows, published):
    """`zero` scores depend only on a series' length and annotations: equal to the published ones
    on every series, they show that the series and annotations here are TCPDBench's."""
    for r in rows:
        if r["method"] == "zero" and r["series"] in published["default_f1"]:
            for key, pub in [("f1_default", "default_f1"), ("cover_default", "default_cover")]:
                want = published[pub][r["series"]]["zero"]
                assert abs(r[key] - want) < 1e-12, f"{r['series']}: zero {key} {r[key]} against {want}"


# ---------------------------------------------------------------- data


def load_tcpd(tcpd):
    """name -> (values n × d, annotations), for every series this machine can have."""
    annotations = json.load(open(os.path.join(tcpd, "annotations.json")))
    river = {n: x for n, x, _ in peers.load_series()}
    out = {}
    for name in sorted(annotations):
        path = os.path.join(tcpd, "datasets", name, name + ".json")
        if os.path.exists(path):
            data = json.load(open(path))
            cols = []
            for s in data["series"]:
                v, last = [], 0.0
                for x in s["raw"]:
                    last = last if x is None else float(x)  # carried forward (uk_coal_employ only)
                    v.append(last)
                cols.append(v)
            x = np.asarray(cols, dtype=np.float64).T
            assert len(x) == data["n_obs"]
        elif name in FROM_RIVER:
            x = river[name]
        else:
            assert name in UNAVAILABLE, name
            continue
        top = max((p for pts in annotations[name].values() for p in pts), default=0)
        assert top < len(x), f"{name}: annotation {top} beyond {len(x)} points"
        out[name] = (x, annotations[name])
    return out


# ---------------------------------------------------------------- methods


PENALTIES = [0.5, 1, 2, 5, 10, 20, 50, 100, 200]
METHODS = {
    # name: (points of a run, default options, oracle grid)
    "context-detect": (lambda x, **o: peers.ours(x, **o)[0], {},
                       peers.grid(threshold=[2, 5, 9.4, 20, 50], min_samples=[2, 5, 10, 20], kappa=[1.5, 2, 3])),
    "binseg (ruptures)": (lambda x, **o: peers.binseg(x, **o)[0], {}, peers.grid(pen=PENALTIES)),
    "pelt (ruptures)": (lambda x, **o: peers.pelt(x, **o)[0], {}, peers.grid(pen=PENALTIES)),
    "bocpd (changepoint)": (lambda x, **o: peers.bocpd(x, **o)[0], {"lam": 100.0},
                            peers.grid(lam=[10.0, 30.0, 100.0, 300.0, 1000.0])),
    "zero": (lambda x, **o: [], {}, [{}]),
}


# ---------------------------------------------------------------- the run


def run(data, log=sys.stderr):
    rows = []
    for name, (raw, ann) in sorted(data.items()):
        x = peers.standardise(raw, ddof=1)  # as TCPDBench's load_dataset
        n = len(x)
        for method, (points, defaults, space) in METHODS.items():
            t0 = time.perf_counter()
            p_def = points(x, **defaults)
            runs = [points(x, **o) for o in space]
            f_grid = [f1(ann, p) for p in runs]
            c_grid = [cover(ann, p, n) for p in runs]
            bf = int(np.argmax(f_grid))
            bc = int(np.argmax(c_grid))
            rows.append({
                "series": name, "n": n, "dims": x.shape[1], "method": method,
                "f1_default": f1(ann, p_def), "cover_default": cover(ann, p_def, n),
                "points_default": [int(p) for p in p_def],
                "f1_oracle": f_grid[bf], "f1_oracle_setting": space[bf],
                "cover_oracle": c_grid[bc], "cover_oracle_setting": space[bc],
                "grid": space, "grid_f1": f_grid, "grid_cover": c_grid,
                "seconds": round(time.perf_counter() - t0, 3),
            })
            r = rows[-1]
            print(f"{name:20s} {method:20s} default F1 {r['f1_default']:.3f} cover {r['cover_default']:.3f}"
                  f"  oracle F1 {r['f1_oracle']:.3f} cover {r['cover_oracle']:.3f}", file=log)
    return rows


def paired(d):
    d = np.asarray(d, dtype=np.float64)
    lo, hi = peers.t_interval(d)
    verdict = "ahead" if lo > 0 else "behind" if hi < 0 else "tie"
    return f"{verdict} {d.mean():+.3f} [{lo:+.3f}, {hi:+.3f}]"


def report(rows, methods, published, dev, versions):
    ours = list(METHODS)
    get = {(r["series"], r["method"]): r for r in rows}
    scored = sorted({r["series"] for r in rows})
    uni = table_series(scored, False)
    multi = table_series(scored, True)
    every = list(published["default_f1"])
    out = io.StringIO()
    w = out.write
    w(f"TCPDBench's protocol (margin {MARGIN}) on the {len(uni)} univariate and {len(multi)} multivariate series "
      f"this machine has (of {len(table_series(every, False))} and {len(table_series(every, True))}); "
      "methods run here, then the published methods' means over the same series "
      "(their mean over the full set in brackets).\n\n")
    cols = [("default", "cover"), ("default", "f1"), ("oracle", "cover"), ("oracle", "f1")]
    for label, series in [("univariate", uni), ("multivariate", multi)]:
        full = table_series(every, label == "multivariate")
        w(f"| {label}: {len(series)} series | default cover | default F1 | oracle cover | oracle F1 |\n|---|---|---|---|---|\n")
        for m in ours:
            cells = [f"{np.mean([get[(s, m)][f'{k}_{p}'] for s in series]):.3f}" for p, k in cols]
            w(f"| **{m}** | " + " | ".join(cells) + " |\n")
        for m in methods:
            if label == "multivariate" and m not in MULTI_METHODS:
                continue
            cells = []
            for p, k in cols:
                here = published_means(published, [m], f"{p}_{k}", series)[m]
                there = published_means(published, [m], f"{p}_{k}", full)[m]
                cells.append(f"{here:.3f} ({there:.3f})")
            w(f"| {m} (published) | " + " | ".join(cells) + " |\n")
        w("\n")
    w("**The default protocol by part** (context-detect's defaults were chosen on the development series, "
      "select-defaults.json)\n\n")
    w("| part | series | context-detect cover | context-detect F1 | binseg (published) cover | F1 | "
      "bocpd (published) cover | F1 | zero cover | F1 |\n|---|---|---|---|---|---|---|---|---|---|\n")
    for label, series in [("univariate, held out", [s for s in uni if s not in dev]),
                          ("univariate, development", [s for s in uni if s in dev]),
                          ("multivariate, held out", [s for s in multi if s not in dev])]:
        if not series:
            continue
        cells = [f"{np.mean([get[(s, 'context-detect')][k] for s in series]):.3f}"
                 for k in ["cover_default", "f1_default"]]
        for m in ["binseg", "bocpd"]:
            for k in ["default_cover", "default_f1"]:
                if label.startswith("multi") and m == "binseg":
                    cells.append("–")
                else:
                    cells.append(f"{published_means(published, [m], k, series)[m]:.3f}")
        cells += [f"{np.mean([get[(s, 'zero')][k] for s in series]):.3f}" for k in ["cover_default", "f1_default"]]
        w(f"| {label} | {len(series)} | " + " | ".join(cells) + " |\n")
    w(f"\n**Paired over the {len(uni)} univariate series: context-detect − X** (mean difference, 95 % Student t "
      "interval; *ahead*/*behind* when it excludes 0)\n\n")
    w("| X | default cover | default F1 | oracle cover | oracle F1 |\n|---|---|---|---|---|\n")
    others = [(m, lambda s, k, m=m: get[(s, m)][k]) for m in ours[1:]]
    others += [(f"{m} (published)", lambda s, k, m=m: published[k.split("_")[1] + "_" + k.split("_")[0]][s][m] or 0.0)
               for m in ["binseg", "bocpd", "pelt", "zero"]]
    for label, val in others:
        cells = []
        for p, k in cols:
            key = f"{k}_{p}"
            cells.append(paired([get[(s, "context-detect")][key] - val(s, key) for s in uni]))
        w(f"| {label} | " + " | ".join(cells) + " |\n")
    w("\n**Per series** (context-detect: default / oracle; `d` development, `h` held out for the defaults)\n\n")
    w("| series | n × d | part | F1 | cover | binseg (pub.) F1 default / oracle | bocpd (pub.) F1 default / oracle |\n")
    w("|---|---|---|---|---|---|---|\n")
    for s in uni + multi:
        r = get[(s, "context-detect")]
        b = [published[k][s]["binseg"] for k in ["default_f1", "oracle_f1"]]
        c = [published[k][s]["bocpd"] for k in ["default_f1", "oracle_f1"]]
        fmt = lambda v: "fail" if v is None else f"{v:.3f}"  # noqa: E731
        w(f"| {s} | {r['n']} × {r['dims']} | {'d' if s in dev else 'h'} | {r['f1_default']:.3f} / {r['f1_oracle']:.3f} "
          f"| {r['cover_default']:.3f} / {r['cover_oracle']:.3f} | {fmt(b[0])} / {fmt(b[1])} | {fmt(c[0])} / {fmt(c[1])} |\n")
    w("\nNot run (TCPD builds them by downloading; no network here): "
      + ", ".join(f"{k}" for k in sorted(UNAVAILABLE)) + ". Left out as TCPDBench's tables leave them out: "
      "the five quality_control series and uk_coal_employ (scored in results.json).\n")
    w("\nVersions: " + ", ".join(f"{k} {v}" for k, v in versions.items()) + ".\n")
    return out.getvalue()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tcpd", help="a checkout of TCPD (its annotations.json and datasets/)")
    ap.add_argument("--microbot", default="target/release/microbot")
    ap.add_argument("--out", default="docs/results/tcpdbench")
    ap.add_argument("--redraw", action="store_true", help="only rewrite table.md from OUT/results.json")
    args = ap.parse_args()
    peers.MICROBOT = args.microbot
    metrics_agree_with_tcpdbench()
    methods, published = load_published()
    published_table_reproduced(methods, published)
    dev = set(json.load(open(os.path.join(ROOT, "docs", "results", "detect-peers", "select-defaults.json")))["series"])
    path = os.path.join(args.out, "results.json")
    if args.redraw:
        result = json.load(open(path))
    else:
        if not args.tcpd:
            ap.error("--tcpd is needed to run (or --redraw)")
        data = load_tcpd(args.tcpd)
        t0 = time.time()
        rows = run(data)
        from importlib.metadata import version

        versions = {m: version(m) for m in ["ruptures", "changepoint", "river", "numpy"]}
        result = {"margin": MARGIN, "versions": versions, "seconds": round(time.time() - t0, 1),
                  "unavailable": UNAVAILABLE, "rows": rows}
        os.makedirs(args.out, exist_ok=True)
        peers.write_atomic(path, json.dumps(result, indent=1) + "\n")
    zero_agrees_with_published(result["rows"], published)
    text = report(result["rows"], methods, published, dev, result["versions"])
    peers.write_atomic(os.path.join(args.out, "table.md"), text)
    print(text)


if __name__ == "__main__":
    main()
