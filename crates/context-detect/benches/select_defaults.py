#!/usr/bin/env python3
"""Choose context-detect's defaults on series the benchmark does not score.

The benchmark (peers.py) scores the seven TCPD series that the `river` package ships. The
defaults must not be tuned on them, so they are chosen here, on the *other* series of the Turing
Change Point Dataset: those whose JSON files TCPD's public repository holds (clone it and pass
its folder; it is not vendored here: its series carry their own licences). Missing values are
carried forward, as river does for its copies.

For each setting of a small grid — false-alarm budget (the threshold is `ln(1/rate)/θ*`, see
`context_detect::tradeoff`), κ and the gate — the mean F1 (TCPDBench's, margin 5) over the
development series; the best mean is the default. Writes `select-defaults.json` beside the
benchmark's results.

    python crates/context-detect/benches/select_defaults.py --tcpd PATH/TO/TCPD
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import peers  # noqa: E402

SCORED = {"airline_passengers", "apple", "bitcoin", "brent_spot", "occupancy", "run_log", "uk_coal_employ"}


def dev_series(tcpd):
    annotations = json.load(open(os.path.join(tcpd, "annotations.json")))
    out = []
    for name in sorted(os.listdir(os.path.join(tcpd, "datasets"))):
        path = os.path.join(tcpd, "datasets", name, name + ".json")
        if name in SCORED or not os.path.exists(path) or name not in annotations:
            continue
        data = json.load(open(path))
        cols = []
        for s in data["series"]:
            v, last = [], 0.0
            for x in s["raw"]:
                last = last if x is None else float(x)
                v.append(last)
            cols.append(v)
        out.append((name, np.asarray(cols, dtype=np.float64).T, annotations[name]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tcpd", required=True, help="a checkout of TCPD (its annotations.json and datasets/)")
    ap.add_argument("--microbot", default="target/release/microbot")
    ap.add_argument("--out", default="docs/results/detect-peers")
    args = ap.parse_args()
    peers.MICROBOT = args.microbot
    series = dev_series(args.tcpd)
    space = peers.grid(false_alarm_rate=[1e-2, 1e-3, 1e-4, 1e-6, 1e-8], kappa=[1.5, 2, 3], min_samples=[5, 10, 20])
    scores = np.array([[peers.f1(a, peers.ours(peers.standardise(x), **o)[0])[0] for o in space] for _, x, a in series])
    mean = scores.mean(axis=0)
    order = np.argsort(-mean, kind="stable")
    for i in order[:10]:
        print(f"{space[i]}  mean F1 {mean[i]:.3f}")
    result = {
        "series": [n for n, _, _ in series],
        "grid": space,
        "mean_f1": [round(float(m), 4) for m in mean],
        "best": space[int(order[0])],
        "per_series_f1_of_best": {n: round(float(scores[k, order[0]]), 4) for k, (n, _, _) in enumerate(series)},
    }
    os.makedirs(args.out, exist_ok=True)
    peers.write_atomic(os.path.join(args.out, "select-defaults.json"), json.dumps(result, indent=1) + "\n")
    print(f"{len(series)} development series; best {result['best']}", file=sys.stderr)


if __name__ == "__main__":
    main()
