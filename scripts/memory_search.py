#!/usr/bin/env python3
"""The memory rivals' tuning search in the robot's world (issue 45, item 3), fixed before its run.

    python scripts/memory_search.py [--jobs 2] [--bin target/release/microbot]
        [--work runs/memory-search] [--out docs/results/memory-search]

Every setting is trained with ``microbot train`` on the paper's configuration cut to 4000
episodes (``extends = "paper"``, ``training.episodes = 4000``), seeds 0, 1 and 2, and scored as
``microbot train`` scores it: the deterministic episode reward of its policy in each training
medium from the fixed scoring states. The same seeds' specialists at the same budget are the
reference.

The grid (registered before the first run; 12 settings of the ``recurrent`` kind, and every
setting of the memoryless and windowed baselines):

* ``recurrent``: ``gru_hidden`` ∈ {32, 64} × ``bptt_len`` ∈ {16, 100} × ``ppo.learning_rate`` ∈
  {3·10⁻⁴ (the paper's), 10⁻³}, separate GRUs (8 settings); and ``shared_torso = true`` with
  ``gru_hidden = 64`` × ``bptt_len`` ∈ {16, 100} × the two rates (4 settings);
* ``history``: ``training.history_steps`` ∈ {1, 4, 16};
* ``single``: no setting.

Round 2, registered after round 1 and before its own run: round 1 found no memory policy that
swims (every one at most half the fluid specialist), and the candidate cause is one value head
fitting returns 26× apart. Round 2 trains ``history`` with k ∈ {1, 4} and round 1's best
``recurrent`` (``gru_hidden = 64``, ``bptt_len = 16``, ``ppo.learning_rate = 3·10⁻⁴``), each with
``training.reward_scale_horizon = 1000`` (the label-free running reward scale; a medium stays
10⁴ steps), same seeds, same rule.

Round 3, registered after round 2 and before its own run: round 2's scale lifted the swim of
both memory kinds; round 3 sweeps its horizon for round 2's two best settings (``recurrent``
h64/b16/lr3·10⁻⁴ and ``history`` k = 4): ``reward_scale_horizon`` ∈ {300, 3000}, same seeds,
same rule. The paper-scale run takes the best of all rounds.

The rule: a setting's score is the mean over the three seeds of ``min(r_viscous / s_viscous,
r_friction / s_friction)``, ``r`` its deterministic episode reward and ``s`` the same seed's
specialist's. The best setting of each kind is the one with the highest score; the memory
target of the issue (≥ 90 % of each specialist in both media in ≥ 8 of 10 seeds) is then tested
at paper scale with ten seeds. Output: ``results.json`` (every reward) and ``summary.md``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import multiprocessing as mp
import os
import subprocess
import sys
import time

EPISODES, SEEDS = 4000, [0, 1, 2]
BASE = f'extends = "paper"\n[run]\nlabel = "memory-search"\nseeds = {len(SEEDS)}\n'


def settings():
    """``(name, kind, config text)`` of every setting of the grid (module docs)."""
    out = []
    grid = [(h, b, lr, False) for h, b, lr in itertools.product([32, 64], [16, 100], [3e-4, 1e-3])]
    grid += [(64, b, lr, True) for b, lr in itertools.product([16, 100], [3e-4, 1e-3])]
    for h, b, lr, shared in grid:
        name = f"recurrent-h{h}-b{b}-lr{lr:g}" + ("-shared" if shared else "")
        text = (
            BASE + f"[training]\nepisodes = {EPISODES}\n[training.recurrent]\ngru_hidden = {h}\nbptt_len = {b}\n"
            f"shared_torso = {str(shared).lower()}\n[ppo]\nlearning_rate = {lr}\n"
        )
        out.append((name, "recurrent", text))
    for k in [1, 4, 16]:
        out.append((f"history-k{k}", "history", BASE + f"[training]\nepisodes = {EPISODES}\nhistory_steps = {k}\n"))
    out.append(("single", "single", BASE + f"[training]\nepisodes = {EPISODES}\n"))
    # Round 2 (module docs).
    scale = "reward_scale_horizon = 1000\n"
    for k in [1, 4]:
        out.append((f"history-k{k}-scale1000", "history",
                    BASE + f"[training]\nepisodes = {EPISODES}\nhistory_steps = {k}\n{scale}"))
    out.append(("recurrent-h64-b16-lr0.0003-scale1000", "recurrent",
                BASE + f"[training]\nepisodes = {EPISODES}\n{scale}[training.recurrent]\ngru_hidden = 64\n"
                "bptt_len = 16\nshared_torso = false\n[ppo]\nlearning_rate = 0.0003\n"))
    # Round 3 (module docs).
    for h in [300, 3000]:
        scale = f"reward_scale_horizon = {h}\n"
        out.append((f"history-k4-scale{h}", "history",
                    BASE + f"[training]\nepisodes = {EPISODES}\nhistory_steps = 4\n{scale}"))
        out.append((f"recurrent-h64-b16-lr0.0003-scale{h}", "recurrent",
                    BASE + f"[training]\nepisodes = {EPISODES}\n{scale}[training.recurrent]\ngru_hidden = 64\n"
                    "bptt_len = 16\nshared_torso = false\n[ppo]\nlearning_rate = 0.0003\n"))
    for medium in ["viscous", "friction"]:
        out.append((f"{medium}_specialist", f"{medium}_specialist", BASE + f"[training]\nepisodes = {EPISODES}\n"))
    return out


def job(task):
    name, kind, text, seed, work, binary = task
    folder = os.path.join(work, name)
    os.makedirs(folder, exist_ok=True)
    config = os.path.join(folder, "config.in.toml")
    with open(config, "w") as f:
        f.write(text)
    out = os.path.join(folder, f"s{seed}")
    result = os.path.join(out, "jobs", f"{kind}-s{seed}.json")
    if not os.path.exists(result):
        subprocess.run([binary, "train", "--config", config, "--kind", kind, "--seed", str(seed), "--out", out],
                       check=True, capture_output=True)
    with open(result) as f:
        doc = json.load(f)
    scores = doc["result"]["scores"]  # per training medium (viscous, friction), per scoring state
    rewards = [sum(s) / len(s) for s in scores]
    print(f"{name} seed {seed}: viscous {rewards[0]:.4f}, friction {rewards[1]:.4f} ({doc['seconds']:.0f} s)",
          flush=True)
    return name, seed, dict(viscous=rewards[0], friction=rewards[1], seconds=doc["seconds"])


def summarise(doc):
    res = doc["results"]
    spec = {m: {s: res[f"{m}_specialist"][str(s)][m] for s in SEEDS} for m in ["viscous", "friction"]}
    rows = []
    for name, kind, _ in settings():
        if kind.endswith("specialist"):
            continue
        per = [res[name][str(s)] for s in SEEDS]
        ratios = [(p["viscous"] / spec["viscous"][s], p["friction"] / spec["friction"][s]) for p, s in zip(per, SEEDS)]
        score = sum(min(r) for r in ratios) / len(ratios)
        rows.append((score, name, kind, ratios))
    lines = [
        "# The memory rivals' tuning search (robot, 4000 episodes)\n",
        f"Made by `{doc['command']}` (a job already in the work folder is read, not trained again; the "
        f"{sum(len(v) for v in res.values())} jobs' own training times add up to "
        f"{sum(r['seconds'] for v in res.values() for r in v.values()):.0f} s on one core each). "
        "Each setting trained at the paper's "
        f"configuration cut to {EPISODES} episodes, seeds {SEEDS}; a seed's ratio is its deterministic episode "
        "reward over the same seed's specialist's; the score is the mean over seeds of the smaller ratio of the "
        "two media (the rule registered in scripts/memory_search.py).\n",
        "| specialist | seed 0 | seed 1 | seed 2 |",
        "|---|---|---|---|",
    ]
    for m in ["viscous", "friction"]:
        lines.append(f"| {m} | " + " | ".join(f"{spec[m][s]:.4f}" for s in SEEDS) + " |")
    lines += ["", "| setting | score | viscous ÷ specialist per seed | friction ÷ specialist per seed |", "|---|---|---|---|"]
    for score, name, _, ratios in sorted(rows, key=lambda r: -r[0]):
        v = ", ".join(f"{r[0]:.2f}" for r in ratios)
        f = ", ".join(f"{r[1]:.2f}" for r in ratios)
        lines.append(f"| {name} | {score:.3f} | {v} | {f} |")
    best = {}
    for score, name, kind, _ in rows:
        if kind not in best or score > best[kind][0]:
            best[kind] = (score, name)
    lines += ["", "Best setting per kind: " + "; ".join(f"`{k}`: {n} ({s:.3f})" for k, (s, n) in best.items()) + ".", ""]
    return "\n".join(lines)


def write_atomic(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--bin", default="target/release/microbot")
    ap.add_argument("--work", default="runs/memory-search")
    ap.add_argument("--out", default="docs/results/memory-search")
    args = ap.parse_args()
    tasks = [(n, k, t, s, args.work, args.bin) for n, k, t in settings() for s in SEEDS]
    # The long jobs first, so that the workers finish together.
    tasks.sort(key=lambda t: t[1] != "recurrent")
    t0 = time.perf_counter()
    with mp.Pool(args.jobs) as pool:
        done = pool.map(job, tasks, chunksize=1)
    results = {}
    for name, seed, row in done:
        results.setdefault(name, {})[str(seed)] = row
    doc = dict(command="python " + " ".join(sys.argv), wall_seconds=time.perf_counter() - t0, episodes=EPISODES,
               seeds=SEEDS, settings={n: t for n, _, t in settings()}, results=results)
    os.makedirs(args.out, exist_ok=True)
    write_atomic(os.path.join(args.out, "results.json"), json.dumps(doc, indent=1) + "\n")
    text = summarise(doc)
    write_atomic(os.path.join(args.out, "summary.md"), text)
    print(text)


if __name__ == "__main__":
    main()
