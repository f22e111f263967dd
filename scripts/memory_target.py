#!/usr/bin/env python3
"""The memory rivals at paper scale against the target registered in configs/study-memory.toml,
and the detecting agent against them: the tables of docs/studies.md §10.

    python scripts/memory_target.py [--run docs/results/study-memory]
        [--map docs/results/study-breakeven-memory] [--out docs/results/study-memory/target.md]

Reads the run's ``summary.json`` (and the map's ``study.csv``), nothing else:

1. **The target** (registered before the run): a memory kind meets it in a seed when its
   deterministic episode reward is ≥ 90 % of the same seed's specialist's in both media; the
   target is met when the better memory kind does so in ≥ 8 of the 10 seeds. Per kind and seed:
   both ratios.
2. **cd − each memory kind** in every test of the run (final displacement, paired over seeds,
   95 % t interval, the run's own verdicts) and in the episode rewards.
3. **The map**: per memory kind, the cells where cd is ahead, tied or behind, in displacement and
   in per-medium efficiency.

The markdown goes to ``--out`` (written atomically) and to standard output.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys

MEMORY = ["history", "recurrent"]
MEDIA = ["viscous", "friction"]
FRACTION, SEEDS_NEEDED = 0.9, 8


def per_seed(summary, kind, medium):
    """A kind's deterministic episode rewards in a medium, per seed (a specialist's own medium
    is keyed by its name alone)."""
    key = kind if kind == f"{medium}_specialist" else f"{kind}_in_{medium}"
    return summary["episode_reward"][key]["per_seed"]


def target(summary):
    lines = [
        f"## The target: ≥ {FRACTION:.0%} of each specialist in both media in ≥ {SEEDS_NEEDED} of "
        f"{summary['seeds']} seeds\n",
        "Each cell: the kind's deterministic episode reward over the same seed's specialist's "
        "(fluid / friction); ✓ where both are ≥ 0.90.\n",
        "| kind | " + " | ".join(f"seed {s}" for s in range(summary["seeds"])) + " | seeds meeting it |",
        "|---|" + "---|" * summary["seeds"] + "---|",
    ]
    met = {}
    for kind in MEMORY + ["single"]:
        ratios = [
            [a / b for a, b in zip(per_seed(summary, kind, m), per_seed(summary, f"{m}_specialist", m))] for m in MEDIA
        ]
        ok = [all(r[s] >= FRACTION for r in ratios) for s in range(summary["seeds"])]
        met[kind] = sum(ok)
        cells = [f"{ratios[0][s]:.2f} / {ratios[1][s]:.2f}{' ✓' if ok[s] else ''}" for s in range(summary["seeds"])]
        lines.append(f"| {kind} | " + " | ".join(cells) + f" | {met[kind]} |")
    best = max(MEMORY, key=lambda k: met[k])
    verdict = "met" if met[best] >= SEEDS_NEEDED else "not met"
    lines += ["", f"Best memory kind by this count: `{best}` ({met[best]} of {summary['seeds']} seeds): "
              f"the target is **{verdict}**. (`single`, memoryless, for reference.)", ""]
    return lines


def paired(summary):
    lines = [
        "## cd − each memory kind, paired over seeds\n",
        "| measure | cd − | per-seed differences | mean [95 % interval] | verdict |",
        "|---|---|---|---|---|",
    ]
    for p in summary["paired"]:
        if p["against"] in MEMORY:
            ci = p.get("ci95")
            ci_text = "—" if ci is None else f"[{ci[0]:+.3f}, {ci[1]:+.3f}]"
            per = ", ".join(f"{d:+.3f}" for d in p["differences"])
            lines.append(f"| `{p['measure']}` | {p['against']} | {per} | {p['mean']:+.3f} {ci_text} | {p['verdict']} |")
    return lines + [""]


def cells(study_csv):
    with open(study_csv) as f:
        rows = list(csv.DictReader(f))
    lines = [
        "## The break-even map: cells where cd is ahead / tied / behind\n",
        "| cd − | displacement: ahead / tie / behind | efficiency: ahead / tie / behind |",
        "|---|---|---|",
    ]
    for kind in MEMORY:
        mine = [r for r in rows if r["against"] == kind]
        count = lambda col: " / ".join(str(sum(r[col] == v for r in mine)) for v in ("ahead", "tie", "behind"))  # noqa: E731
        lines.append(f"| {kind} | {count('displacement_verdict')} | {count('efficiency_verdict')} |")
    return lines + ["", f"({len(rows) // max(1, len({r['against'] for r in rows}))} cells per kind.)", ""]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--run", default="docs/results/study-memory")
    ap.add_argument("--map", default="docs/results/study-breakeven-memory")
    ap.add_argument("--out", default="docs/results/study-memory/target.md")
    args = ap.parse_args()
    with open(os.path.join(args.run, "summary.json")) as f:
        summary = json.load(f)
    lines = ["# The memory rivals at paper scale\n", f"Made by `python {' '.join(sys.argv)}` from "
             f"`{args.run}/summary.json` and `{args.map}/study.csv`.\n"]
    lines += target(summary) + paired(summary)
    study_csv = os.path.join(args.map, "study.csv")
    if os.path.exists(study_csv):
        lines += cells(study_csv)
    text = "\n".join(lines)
    tmp = f"{args.out}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, args.out)
    print(text)


if __name__ == "__main__":
    main()
