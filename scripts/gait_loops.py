#!/usr/bin/env python3
"""The learned gaits of a run as loops in (L1, L2): period, ranges and enclosed area.

    python3 scripts/gait_loops.py runs/study-mucus-gaits [KIND_SUFFIX]

Reads the run's config.toml (the training cycle names the gait files fig3b.csv, fig3c.csv, … in
order) and each gait file; for every specialist of a medium in that medium (or the kinds ending in
KIND_SUFFIX, default `_specialist`), over the gait's last 48 steps: the stroke period (the first
maximum of the autocorrelation of L1, in steps), the arm ranges, and the loop's signed area over
one period (shoelace) normalised by that of the ellipse of the same ranges a quarter period apart
(π r1 r2 / 4): about 1 for the Najafi–Golestanian loop (1.27 for a square), 0 for a reciprocal
stroke (a line). Prints a Markdown table; the standard library only. With --summary, first a table per medium:
β, λ, De = λ/T (T = 1.2, the learned Newtonian stroke's period), η' and η'' of the Jeffreys fluid at
ω = 2π/T, the specialists' deterministic episode reward (summary.json), the Najafi–Golestanian
prediction η' × (the viscous specialist's reward) — the small-amplitude formula's speed in mucus,
whose elastic term vanishes for equal amplitudes — and the specialists' median loop period and area.

    python3 scripts/gait_loops.py runs/study-mucus-gaits _specialist --summary
"""

import json

import csv
import math
import sys
import tomllib
from collections import defaultdict
from pathlib import Path


def period(x):
    n = len(x)
    m = sum(x) / n
    d = [v - m for v in x]
    var = sum(v * v for v in d) or 1.0
    ac = [sum(d[i] * d[i + k] for i in range(n - k)) / var for k in range(n // 2)]
    for k in range(2, len(ac) - 1):
        if ac[k] >= ac[k - 1] and ac[k] >= ac[k + 1] and ac[k] > 0.3:
            return k
    return None


def loop(l1, l2):
    tail1, tail2 = l1[-48:], l2[-48:]
    p = period(tail1)
    r1, r2 = max(tail1) - min(tail1), max(tail2) - min(tail2)
    if p is None or r1 < 1e-9 or r2 < 1e-9:
        return p, r1, r2, 0.0
    a, b = tail1[-p - 1 :], tail2[-p - 1 :]
    area = 0.5 * sum(a[i] * b[i + 1] - a[i + 1] * b[i] for i in range(p))
    return p, r1, r2, area / (math.pi * r1 * r2 / 4)


T = 1.2


def complex_viscosity(beta, lam, omega):
    wl = omega * lam
    return beta + (1 - beta) / (1 + wl * wl), (1 - beta) * wl / (1 + wl * wl)


def loops_of(run, cycle, suffix):
    out = {}
    for p, name in enumerate(cycle):
        rows = defaultdict(lambda: ([], [], []))
        with open(run / f"fig3{chr(ord('b') + p)}.csv") as f:
            for r in csv.DictReader(f):
                kind = r["kind"]
                if kind == f"{name}{suffix}" or (suffix != "_specialist" and kind.endswith(suffix)):
                    g = rows[(kind, int(r["seed"]))]
                    g[0].append(float(r["l1"]))
                    g[1].append(float(r["l2"]))
                    g[2].append(float(r["displacement"]))
        out[name] = rows
    return out


def summary_table(run, cycle, media, loops):
    s = json.loads((run / "summary.json").read_text())["episode_reward"]
    newton = s["viscous_specialist"]["mean"]
    print("| medium | β | De | η' | η'' | specialist reward (3 seeds) | per seed | NG prediction η' × Newtonian | measured / predicted | median period (steps) | median area / ellipse | seeds that stroke |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in cycle:
        m = media[name]
        beta, lam = m.get("beta", 1.0), m.get("relaxation_time", 0.0)
        e1, e2 = complex_viscosity(beta, lam, 2 * math.pi / T)
        r = s[f"{name}_specialist"]
        pred = e1 * newton
        stats = [loop(l1, l2) for (l1, l2, _) in loops[name].values()]
        stroking = [x for x in stats if x[0] is not None]
        per = sorted(x[0] for x in stroking)
        area = sorted(x[3] for x in stroking)
        med = lambda v: v[len(v) // 2] if v else float("nan")
        seeds = " / ".join(f"{x:.4f}" for x in r["per_seed"])
        print(
            f"| {name} | {beta:g} | {lam / T:g} | {e1:.4f} | {e2:.4f} | {r['mean']:.4f} ± {r['std']:.4f} | {seeds} | "
            f"{pred:.4f} | {r['mean'] / pred:.2f} | {med(per)} | {med(area):+.3f} | {len(stroking)} of {len(stats)} |"
        )
    print()


def main():
    run = Path(sys.argv[1])
    suffix = sys.argv[2] if len(sys.argv) > 2 else "_specialist"
    cfg = tomllib.loads((run / "config.toml").read_text())
    cycle = list(dict.fromkeys(cfg["training"]["cycle"]))
    media = {m["name"]: m for m in cfg["media"]}
    if "--summary" in sys.argv:
        summary_table(run, cycle, media, loops_of(run, cycle, suffix))
    print("| medium | β | λ | kind | seeds | period (steps) | range L1 | range L2 | area / ellipse | final displacement |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, rows in loops_of(run, cycle, suffix).items():
        m = media[name]
        for (kind, seed), (l1, l2, x) in sorted(rows.items()):
            per, r1, r2, a = loop(l1, l2)
            print(
                f"| {name} | {m.get('beta', 1)} | {m.get('relaxation_time', 0)} | {kind} | {seed} | "
                f"{per if per is not None else '—'} | {r1:.3f} | {r2:.3f} | {a:+.3f} | {x[-1]:.4f} |"
            )

if __name__ == "__main__":
    main()
