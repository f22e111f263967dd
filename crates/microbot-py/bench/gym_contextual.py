#!/usr/bin/env python3
"""Context detection on environments no one here wrote: Pendulum-v1 and MountainCarContinuous-v0
with a physical constant switched every N steps, never announced.

    python crates/microbot-py/bench/gym_contextual.py [--seeds 5] [--jobs 2] [--env pendulum]
        [--out docs/results/gym-contextual]
    python crates/microbot-py/bench/gym_contextual.py --sweep    # the detector's model and threshold

Four agents per environment and seed, trained on the same switching environment:

* ``contextual`` — :class:`microbot_locomotion.ContextualPPO` (the Rust PPO learner with the Rust detector,
  one learner per detected context), the detector seeing ``(s, a) → (r, s' − s)``;
* ``oracle`` — the same learner told the true context (one learner per context, no detector);
* ``single`` — the same learner, one policy through the switches (told "context 0" always): the
  contextual agent without detection, and the Rust learner beside SB3's on the same task;
* ``ppo`` — Stable-Baselines3's PPO, blind: it sees the observation only;
* ``ppo_stack4`` — SB3's PPO on ``VecFrameStack(n_stack=4)``: memory of the last four
  observations, from which the constant can be inferred.

Every agent uses the same PPO settings (below: 2048 steps per update, minibatch 64, 10 epochs,
Adam 10⁻³, γ = 0.9, λ = 0.95, clip 0.2, separate 64-64 tanh networks, gradient norm 0.5, no
entropy bonus, constant learning rate). After training, each is frozen and run deterministically
on a test of the same switching period from a fixed reset seed (the same for every agent of a
seed, so that the comparison is paired), the contextual agent's detector following. Reported:
the mean episode return in the test and over the last quarter of training, the detection delay
after each true switch (the first detector event within ``--window`` steps of it) and the
events outside those windows (false alarms), the training wall time. Paired differences
(contextual − each other agent) over seeds with 95 % t intervals (``microbot_locomotion.paired``).

Jobs run in ``--jobs`` worker processes, each on one thread (torch and the Rust learner), so the
wall times are per agent on one core of this machine. Output: ``results.json`` (every number, per
seed) and ``summary.md`` (the tables), written atomically.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import sys
import time

os.environ.setdefault("RAYON_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import microbot_locomotion as mbl  # noqa: E402

# The switched constant of each environment: its attribute on env.unwrapped, the values it cycles
# through, the steps between switches, training steps, test steps.
ENVS = {
    "pendulum": dict(id="Pendulum-v1", attribute="g", values=[10.0, 3.0], every=5000, train=100_000, test=20_000),
    "mountaincar": dict(
        id="MountainCarContinuous-v0", attribute="power", values=[0.0015, 0.0008], every=10_000, train=100_000,
        test=20_000,
    ),
}

# One set of PPO settings for every agent, in SB3's names (ContextualPPO takes them too).
PPO = dict(n_steps=2048, batch_size=64, n_epochs=10, learning_rate=1e-3, gamma=0.9, gae_lambda=0.95, clip_range=0.2)
OURS = dict(PPO)
AGENTS = ["contextual", "oracle", "single", "ppo", "ppo_stack4"]
TEST_SEED = 10_000
# The comparisons that say where a difference comes from: knowing the context (oracle − single),
# the learner (single − ppo), memory (ppo_stack4 − ppo).
PAIRS = [("oracle", "single"), ("oracle", "ppo"), ("single", "ppo"), ("ppo_stack4", "ppo")]


def make(name):
    e = ENVS[name]  # in a worker, the settings its task carried (main's, after --quick)
    return mbl.Switching(gym.make(e["id"]), e["attribute"], e["values"], e["every"])


def delays(switches, detections, window, end):
    """Per true switch before step ``end`` (the run's length), the steps to the first detection
    within ``window`` after it (None: missed); the detections outside every window (false
    alarms)."""
    switches = [s for s in switches if s < end]
    steps = sorted(d["step"] for d in detections)
    out, used = [], set()
    for s in switches:
        hit = next((t for t in steps if s <= t < s + window), None)
        out.append(None if hit is None else hit - s)
    for t in steps:
        if any(s <= t < s + window for s in switches):
            used.add(t)
    return out, len([t for t in steps if t not in used])


def told(agent, env):
    """What the agent is told of ``env``'s context before each step: nothing (it detects), the
    truth (the oracle), or always context 0 (one policy)."""
    return {"contextual": None, "oracle": lambda: env.context, "single": lambda: 0}[agent]


def train_ours(name, seed, kind, window):
    env = make(name)
    agent = mbl.ContextualPPO(env, seed=seed, told=told(kind, env), contexts=len(ENVS[name]["values"]) if kind == "oracle" else 1, **OURS)
    t0 = time.perf_counter()
    agent.learn(ENVS[name]["train"])
    wall = time.perf_counter() - t0
    returns = agent.episode_returns
    train_tail = float(np.mean(returns[len(returns) * 3 // 4 :]))
    test_env = make(name)
    dep = agent.deploy(test_env, ENVS[name]["test"], seed=TEST_SEED + seed, told=told(kind, test_env))
    row = dict(
        train_seconds=wall, train_tail_return=train_tail, test_return=float(np.mean(dep.episode_returns)),
        test_episodes=len(dep.episode_returns), contexts=agent.n_contexts,
    )
    if kind == "contextual":
        e = ENVS[name]
        d_train, fa_train = delays(env.switches, agent.detections, window, e["train"])
        # The test starts in the first value; if training ended in another, the test's first step
        # is a switch too (the detector's first event there is its detection, not a false alarm).
        last = ((e["train"] - 1) // e["every"]) % len(e["values"])
        test_switches = ([0] if last != 0 else []) + test_env.switches
        d_test, fa_test = delays(test_switches, dep.detections, window, e["test"])
        row.update(
            train_delays=d_train, train_false_alarms=fa_train, test_delays=d_test, test_false_alarms=fa_test,
            train_events=len(agent.detections), test_events=len(dep.detections),
            train_detection_steps=[d["step"] for d in agent.detections],
            test_detection_steps=[d["step"] for d in dep.detections], test_switches=test_switches,
        )
    return row


def train_sb3(name, seed, stack):
    import torch
    from stable_baselines3 import PPO as SB3PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack, VecMonitor

    torch.set_num_threads(1)
    box = {}

    def build():
        box["env"] = make(name)
        return box["env"]

    venv = VecMonitor(DummyVecEnv([build]))
    if stack:
        venv = VecFrameStack(venv, n_stack=4)
    model = SB3PPO(
        "MlpPolicy", venv, seed=seed, device="cpu", verbose=0, ent_coef=0.0, vf_coef=0.5, max_grad_norm=0.5,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=torch.nn.Tanh), **PPO,
    )
    returns = []

    from stable_baselines3.common.callbacks import BaseCallback

    class Log(BaseCallback):
        def _on_step(self):
            for info in self.locals["infos"]:
                if "episode" in info:
                    returns.append(info["episode"]["r"])
            return True

    t0 = time.perf_counter()
    model.learn(ENVS[name]["train"], callback=Log())
    wall = time.perf_counter() - t0
    # The test: the same switching schedule and reset seed as the other agents of this seed.
    tvenv = DummyVecEnv([lambda: make(name)])
    if stack:
        tvenv = VecFrameStack(tvenv, n_stack=4)
    tvenv.seed(TEST_SEED + seed)
    obs = tvenv.reset()
    test_returns, ret = [], 0.0
    for _ in range(ENVS[name]["test"]):
        action, _ = model.predict(obs, deterministic=True)
        obs, r, done, _ = tvenv.step(action)
        ret += float(r[0])
        if done[0]:
            test_returns.append(ret)
            ret = 0.0
    return dict(
        train_seconds=wall, train_tail_return=float(np.mean(returns[len(returns) * 3 // 4 :])),
        test_return=float(np.mean(test_returns)), test_episodes=len(test_returns),
    )


# The detector's model and threshold, chosen by this sweep (--sweep): Pendulum-v1, g cycling
# 10 ↔ 3 every 5000 steps, 50 000 training steps, seed 0.
# None: context-detect's default threshold (one false alarm per 10⁸ steps of an exact Gaussian
# model), read from the crate.
SWEEP = [
    ("polynomial", None),
    ("polynomial", 100.0),
    ("ensemble", None),
    ("ensemble", 100.0),
]


def sweep_job(task):
    model, threshold, window = task
    if threshold is None:
        threshold = mbl.Detector().params["threshold"]
    env = mbl.Switching(gym.make("Pendulum-v1"), "g", [10.0, 3.0], every=5000)
    agent = mbl.ContextualPPO(env, seed=0, model=model, detector=dict(threshold=threshold), **OURS)
    t0 = time.perf_counter()
    agent.learn(50_000)
    wall = time.perf_counter() - t0
    d, fa = delays(env.switches, agent.detections, window, 50_000)
    return dict(model=model, threshold=threshold, delays=d, false_alarms=fa, contexts=agent.n_contexts, seconds=wall)


def sweep(args):
    with mp.get_context("spawn").Pool(args.jobs) as pool:
        rows = pool.map(sweep_job, [(m, h, args.window) for m, h in SWEEP], chunksize=1)
    lines = [
        "# The detector's model and threshold on Pendulum-v1\n",
        f"Made by `python {' '.join(sys.argv)}`: g cycling 10 ↔ 3 every 5000 steps, 50 000 training steps, seed 0, "
        f"PPO settings of the comparison; an event within {args.window} steps after a switch is its detection.\n",
        "| model | threshold h | delays after the 9 switches (steps; — missed) | false alarms | contexts | wall time (s) |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['model']} | {r['threshold']:.4g} | {', '.join(fmt(d, 0) for d in r['delays'])} | {r['false_alarms']} | "
            f"{r['contexts']} | {r['seconds']:.0f} |"
        )
    os.makedirs(args.out, exist_ok=True)
    write_atomic(os.path.join(args.out, "detector-sweep.json"), json.dumps(rows, indent=1) + "\n")
    write_atomic(os.path.join(args.out, "detector-sweep.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


def job(task):
    name, seed, agent, window, settings = task
    ENVS[name] = settings  # a spawned worker re-imports this module: take main's settings
    if agent in ("contextual", "oracle", "single"):
        row = train_ours(name, seed, agent, window)
    else:
        row = train_sb3(name, seed, agent == "ppo_stack4")
    print(f"{name} {agent} seed {seed}: test {row['test_return']:.1f}, {row['train_seconds']:.0f} s", flush=True)
    return name, seed, agent, row


def fmt(v, digits=1):
    return "—" if v is None else f"{v:.{digits}f}"


def summarise(results, seeds, window):
    lines = []
    for name, per_agent in results.items():
        e = ENVS[name]
        lines.append(f"## {e['id']}, `{e['attribute']}` cycling {e['values']} every {e['every']} steps\n")
        lines.append(f"Training {e['train']} steps, test {e['test']} steps (deterministic, frozen), {len(seeds)} seeds.\n")
        lines.append("| agent | test return (mean over seeds) | last-quarter training return | training wall time (s) |")
        lines.append("|---|---|---|---|")
        for a in AGENTS:
            rows = [per_agent[a][s] for s in seeds]
            lines.append(
                f"| {a} | {np.mean([r['test_return'] for r in rows]):.4g} | "
                f"{np.mean([r['train_tail_return'] for r in rows]):.4g} | {np.mean([r['train_seconds'] for r in rows]):.0f} |"
            )
        lines.append("")
        for first, others in [("contextual", AGENTS[1:]), ("other pairs", PAIRS)]:
            lines.append(f"| {first} − X | per seed (test return) | mean [95 % interval] | verdict |".replace(
                "other pairs − X", "A − B"))
            lines.append("|---|---|---|---|")
            for x in others:
                a, b = ("contextual", x) if first == "contextual" else x
                ours = [per_agent[a][s]["test_return"] for s in seeds]
                theirs = [per_agent[b][s]["test_return"] for s in seeds]
                diffs, mean, ci, verdict = mbl.paired(ours, theirs)
                ci_text = "—" if ci is None else f"[{ci[0]:+.4g}, {ci[1]:+.4g}]"
                per_seed = ", ".join(f"{d:+.4g}" for d in diffs)
                label = b if first == "contextual" else f"{a} − {b}"
                lines.append(f"| {label} | {per_seed} | {mean:+.4g} {ci_text} | {verdict} |")
            lines.append("")
        lines.append(
            f"Detection by the contextual agent (an event within {window} steps after a true switch is its detection; "
            "in the test, its first step is a switch when training ended in the other value):\n"
        )
        lines.append("| seed | contexts | test delays (steps; — missed) | test false alarms | training: switches detected | training false alarms |")
        lines.append("|---|---|---|---|---|---|")
        for s in seeds:
            r = per_agent["contextual"][s]
            detected = sum(d is not None for d in r["train_delays"])
            lines.append(
                f"| {s} | {r['contexts']} | {', '.join(fmt(d, 0) for d in r['test_delays'])} | {r['test_false_alarms']} | "
                f"{detected} of {len(r['train_delays'])} | {r['train_false_alarms']} |"
            )
        lines.append("")
    return "\n".join(lines)


def write_atomic(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def header(doc, jobs):
    return (
        f"# Context detection on Gymnasium environments\n\nMade by `{doc['command']}` in "
        f"{doc['wall_seconds']:.0f} s ({jobs} jobs).\n\n"
    )


def resummarise(args):
    with open(os.path.join(args.out, "results.json")) as f:
        doc = json.load(f)
    results = {n: {a: {int(s): r for s, r in per.items()} for a, per in v.items()} for n, v in doc["results"].items()}
    for n, e in doc["envs"].items():
        ENVS[n] = e
    text = header(doc, doc["jobs"]) + summarise(results, doc["seeds"], doc["window"])
    write_atomic(os.path.join(args.out, "summary.md"), text)
    print(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--env", choices=list(ENVS), action="append")
    ap.add_argument("--window", type=int, default=500, help="steps after a switch within which an event is its detection")
    ap.add_argument("--out", default="docs/results/gym-contextual")
    ap.add_argument("--quick", action="store_true", help="a twentieth of the steps (a smoke test of the script)")
    ap.add_argument("--sweep", action="store_true", help="only the sweep of the detector's model and threshold")
    ap.add_argument("--summarise", action="store_true", help="only rewrite OUT/summary.md from OUT/results.json")
    ap.add_argument(
        "--only", choices=AGENTS, action="append",
        help="train only these agents and take the others from OUT/results.json (a run of the same settings)",
    )
    args = ap.parse_args()
    if args.sweep:
        return sweep(args)
    if args.summarise:
        return resummarise(args)
    if args.quick:
        for e in ENVS.values():
            e.update(train=e["train"] // 20, test=e["test"] // 20, every=e["every"] // 20)
    names = args.env or list(ENVS)
    seeds = list(range(args.seeds))
    agents = args.only or AGENTS
    tasks = [(n, s, a, args.window, ENVS[n]) for n in names for s in seeds for a in agents]
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(args.jobs) as pool:
        done = pool.map(job, tasks, chunksize=1)
    results = {n: {a: {} for a in AGENTS} for n in names}
    previous = None
    if args.only:
        with open(os.path.join(args.out, "results.json")) as f:
            previous = json.load(f)
        if previous["envs"] != {n: ENVS[n] for n in names} or previous["ppo"] != PPO or previous["seeds"] != seeds:
            sys.exit("--only: OUT/results.json was made with other settings; run every agent")
        for n in names:
            for a in AGENTS:
                if a not in agents:
                    results[n][a] = {int(s): r for s, r in previous["results"][n][a].items()}
    for name, seed, agent, row in done:
        results[name][agent][seed] = row
    os.makedirs(args.out, exist_ok=True)
    command = "python " + " ".join(sys.argv)
    if previous is not None:
        command = f"{previous['command']}, then {command}"
    doc = dict(
        command=command, envs={n: ENVS[n] for n in names}, ppo=PPO, seeds=seeds,
        window=args.window, jobs=args.jobs, wall_seconds=time.perf_counter() - t0 + (previous["wall_seconds"] if previous else 0.0), machine=platform.platform(),
        results={n: {a: {str(s): r for s, r in per.items()} for a, per in v.items()} for n, v in results.items()},
    )
    write_atomic(os.path.join(args.out, "results.json"), json.dumps(doc, indent=1) + "\n")
    text = header(doc, args.jobs) + summarise(results, seeds, args.window)
    write_atomic(os.path.join(args.out, "summary.md"), text)
    print(text)


if __name__ == "__main__":
    main()
