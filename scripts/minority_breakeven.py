#!/usr/bin/env python3
"""Where detection pays, read along the minority segment length m = 2ℓ·min(p, 1 − p) of the
break-even map (docs/studies.md §7): per kind compared, the smallest m from which every cell of
the map has the detecting kind ahead, and the largest m of a cell where it is behind.

    python scripts/minority_breakeven.py [--map docs/results/study-breakeven-memory]
        [--measure efficiency] [--out MAP/minority.md]

Reads the map's ``study.csv`` (its verdicts: the 95 % t interval over seeds), nothing else; the
table goes to ``--out`` (written atomically) and to standard output.
"""

from __future__ import annotations

import argparse
import csv
import os


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--map", default="docs/results/study-breakeven-memory")
    ap.add_argument("--measure", default="efficiency", choices=["displacement", "efficiency"])
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    rows = list(csv.DictReader(open(os.path.join(a.map, "study.csv"))))
    kinds = []
    for r in rows:
        if r["against"] not in kinds:
            kinds.append(r["against"])
    out = [f"| against ({a.measure}) | ahead in every cell from m = | largest m behind | cells |", "|---|---|---|---|"]
    for k in kinds:
        cells = sorted(
            (2 * float(r["segment_steps"]) * min(float(r["share"]), 1 - float(r["share"])), r[f"{a.measure}_verdict"])
            for r in rows
            if r["against"] == k
        )
        ahead_from = next((m for i, (m, _) in enumerate(cells) if all(v == "ahead" for _, v in cells[i:])), None)
        behind = [m for m, v in cells if v == "behind"]
        fmt = lambda m: "—" if m is None else f"{m:.0f}"
        out.append(f"| {k} | {fmt(ahead_from)} | {fmt(max(behind) if behind else None)} | {len(cells)} |")
    text = "\n".join(out) + "\n"
    path = a.out or os.path.join(a.map, "minority.md")
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    print(text, end="")


if __name__ == "__main__":
    main()
