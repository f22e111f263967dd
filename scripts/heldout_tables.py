#!/usr/bin/env python3
"""The held-out benchmark's tables for docs/studies.md §11 (docs/preregistration.md), from its
committed files and nothing else:

    python scripts/heldout_tables.py [--run docs/results/study-heldout] [--out RUN/tables.md]
        [--pairs adaptive-cd,adaptive-history,...]

1. **The claims**: every pre-registered claim with its test, the mean difference and its 95 %
   t interval (of the worst condition for a claim over every condition), the seeds ahead, the
   one-sided signed-rank p, Holm's adjustment and the verdict (``study.csv``, ``part = claim``).
2. **Per condition**: for each pair of kinds (``--pairs``; default every pair the claims name),
   both measures, with the two-sided signed-rank p and the t interval (``part = condition``;
   unadjusted).
3. **Every kind's mean displacement per condition** (``study-seeds.csv``: each seed's mean over
   the starts, then the mean over seeds) — the references beside the claims.

The markdown goes to ``--out`` (written atomically) and to standard output.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys


def num(x, digits=3):
    return "—" if x in ("", None) else f"{float(x):+.{digits}f}"


def p(x):
    v = float(x)
    return f"{v:.4f}" if v >= 1e-4 else f"{v:.1e}"


def interval(r, digits=3):
    return f"{num(r['diff'], digits)} [{num(r['lo'], digits)}, {num(r['hi'], digits)}]"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run", default="docs/results/study-heldout")
    ap.add_argument("--out", default=None)
    ap.add_argument("--pairs", default=None, help="a-b,… (default: every pair the claims name)")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(os.path.join(a.run, "study.csv"))))
    seeds = list(csv.DictReader(open(os.path.join(a.run, "study-seeds.csv"))))
    out = []
    out.append("| claim | a − b | measure | over | test | mean difference [95 % t] | seeds a > b | p (one-sided) | Holm | verdict |")
    out.append("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if r["part"] != "claim":
            continue
        name = r["name"].split(" ", 1)[0]
        over = r["condition"].replace("every (worst: ", "every (worst `").replace(")", "`)")
        out.append(
            f"| {name} | {r['a']} − {r['b']} | {r['measure']} | {over} | {r['test']} | {interval(r)} | "
            f"{r['a_ahead_seeds']}/{r['seeds']} | {p(r['p'])} | {p(r['p_holm'])} | **{r['verdict']}** |"
        )
    out.append("")
    out.append("| condition | a − b | displacement [95 % t] | p | efficiency [95 % t] | p |")
    out.append("|---|---|---|---|---|---|")
    if a.pairs:
        pairs = [tuple(p.split("-", 1)) for p in a.pairs.split(",")]
    else:
        pairs = []
        for r in rows:
            if r["part"] == "claim" and (r["a"], r["b"]) not in pairs:
                pairs.append((r["a"], r["b"]))
    conds = []
    for r in rows:
        if r["part"] == "condition" and r["condition"] not in conds:
            conds.append(r["condition"])
    for c in conds:
        for a_, b_ in pairs:
            got = {r["measure"]: r for r in rows if r["part"] == "condition" and r["condition"] == c and r["a"] == a_ and r["b"] == b_}
            if len(got) < 2:
                continue
            d, e = got["displacement"], got["efficiency"]
            out.append(f"| `{c}` | {a_} − {b_} | {interval(d, 2)} | {p(d['p'])} | {interval(e)} | {p(e['p'])} |")
    out.append("")
    kinds = []
    for s in seeds:
        if s["kind"] not in kinds:
            kinds.append(s["kind"])
    out.append("| condition | " + " | ".join(kinds) + " |")
    out.append("|---|" + "---|" * len(kinds))
    for c in conds:
        cells = []
        for k in kinds:
            v = [float(s["displacement"]) for s in seeds if s["condition"] == c and s["kind"] == k]
            cells.append(f"{sum(v) / len(v):.2f}")
        out.append(f"| `{c}` | " + " | ".join(cells) + " |")
    text = "\n".join(out) + "\n"
    path = a.out or os.path.join(a.run, "tables.md")
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
