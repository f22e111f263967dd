#!/usr/bin/env python3
"""A context task no one here wrote, where the best policies differ: Pendulum-v1 whose torque
sign flips, unannounced, every 1000 steps — six agents, the RL Zoo's tuned settings, five seeds.

    python crates/microbot-py/bench/gym_signflip.py [--seeds 5] [--jobs 2] [--work runs/gym-signflip]
        [--out docs/results/gym-signflip]

The task: Pendulum-v1 (its full observation cos θ, sin θ, θ̇) behind :class:`SignFlip`, which
multiplies the agent's torque by +1 or −1 and flips that sign every ``EVERY`` = 1000 steps of the
environment's life (five episodes of 200 steps; each vector env counts its own), saying nothing
in the observation or ``info``. A policy good under one sign swings the pendulum away under the
other, so one memoryless policy cannot serve both; a policy that infers the sign (memory,
detection) or is told it (the oracle) can.

Budget: 2·10⁵ training steps for every agent, the Zoo's 10⁵ for Pendulum-v1 per context. Agents
(their settings: the RL Zoo at 22e3ff2, hyperparams/ppo.yml Pendulum-v1 and hyperparams/
ppo_lstm.yml PendulumNoVel-v1, the only tuned recurrent entry for Pendulum):

* ``contextual`` — :class:`microbot_locomotion.ContextualPPO`, the Rust PPO with the Rust detector (MBCD's
  ensemble, threshold 100), one learner per detected context, on one environment; Zoo PPO
  settings (10 epochs, Adam 10⁻³, γ = 0.9, λ = 0.95, clip 0.2, no entropy bonus, minibatch 64,
  4096 steps per update: the Zoo's 1024 on each of 4 envs; SB3's default 64-64 tanh networks).
  Not available to it: gSDE;
* ``recurrent`` — :class:`microbot_locomotion.RecurrentPPO` (GRU, Rust), 4 envs, the ``ppo_lstm`` settings
  and normalisation of gym_memory.py (gSDE and ``ortho_init`` not available);
* ``sb3_recurrent`` — sb3-contrib's ``RecurrentPPO`` (LSTM) with exactly the ``ppo_lstm``
  settings (gSDE, ``VecNormalize(gamma=0.9)``);
* ``ppo`` — SB3's PPO with the Zoo's Pendulum-v1 settings (gSDE), blind to the sign;
* ``ppo_stack4`` — the same on ``VecFrameStack(n_stack=4)``;
* ``oracle`` — the same PPO told the sign: its observation has the sign appended.

Test: each trained agent frozen, deterministic, 20 episodes (4000 steps) of the same task from one
reset seed per seed, the sign starting at +1 and flipping every 1000 steps — the same episodes
(initial states and signs) for every agent of a seed, so the comparison is paired; the
contextual agent's detector follows. Reported per agent and seed: the mean test return, its
mean over the episodes of each sign, and the training throughput (environment steps per second of
wall time, each job in a worker process on one thread, with the machine's load average when it
started and ended).

Registered before the run (docs/python.md, *A context task: the torque's sign flips*):
1. the budget counts only if the oracle solves each context: its mean test return ≥ −200 under
   each sign, averaged over seeds — if not, the run says so and no verdict is drawn;
2. ``recurrent`` not behind ``sb3_recurrent``: the paired 95 % interval's upper end ≥ 0;
3. ``recurrent`` ≥ 10× ``sb3_recurrent``'s training steps per second, per seed.
Every agent's paired difference to ``recurrent`` and to ``contextual`` is reported as well.

Each job writes its result to ``WORK/<agent>-s<seed>.json`` when it ends, and a run reads those
it finds instead of training them again; several runs may share a work folder (a job in training
is locked to its run), and the one that finds every job done writes the summary; ``results.json`` and ``summary.md`` are written
atomically to OUT.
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
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import microbot_locomotion as mbl  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gym_memory  # noqa: E402
from gym_memory import GAMMA, N_ENVS, ZOO_LSTM, ZOO_PPO, write_atomic  # noqa: E402

# The learners, their Zoo settings (hyperparams/ppo.yml Pendulum-v1, ppo_lstm.yml
# PendulumNoVel-v1, rl-baselines3-zoo at 22e3ff2) and their deterministic actors are
# gym_memory.py's.
TRAIN, EVERY = 200_000, 1000
TEST_EPISODES, TEST_SEED, SOLVED = 20, 10_000, -200.0
# ZOO_PPO on one environment: 4 × 1024 steps per update, SB3's default minibatch of 64 and
# 64-64 tanh networks.
OURS = dict(n_steps=N_ENVS * 1024, batch_size=64, n_epochs=10, learning_rate=1e-3, gamma=GAMMA, gae_lambda=0.95,
            clip_range=0.2, ent_coef=0.0, policy_kwargs=dict(net_arch=[64, 64], activation_fn="tanh"))
DETECTOR = dict(threshold=100.0)
AGENTS = ["recurrent", "sb3_recurrent", "contextual", "ppo", "ppo_stack4", "oracle"]


class SignFlip(gym.Wrapper):
    """Multiply the action by ``sign`` (+1, then −1, …), flipping it every ``every`` steps of
    the environment's life, across episodes, unannounced. :attr:`context` is 0 while the sign is
    +1 and 1 while it is −1 (for the oracle and for the test's per-sign returns)."""

    def __init__(self, env, every=EVERY):
        super().__init__(env)
        self.every, self.steps, self.context = every, 0, 0

    def step(self, action):
        sign = 1.0 if self.context == 0 else -1.0
        out = self.env.step(sign * np.asarray(action, dtype=np.float32))
        self.steps += 1
        if self.steps % self.every == 0:
            self.context = 1 - self.context
        return out


class TellSign(gym.ObservationWrapper):
    """The oracle's view: the observation with the sign in force appended (+1 or −1)."""

    def __init__(self, env):
        super().__init__(env)
        low, high = env.observation_space.low, env.observation_space.high
        self.observation_space = gym.spaces.Box(
            np.append(low, -1.0).astype(np.float32), np.append(high, 1.0).astype(np.float32), dtype=np.float32
        )

    def observation(self, obs):
        flip = self.env
        return np.append(obs, 1.0 if flip.context == 0 else -1.0).astype(np.float32)


def make():
    return SignFlip(gym.make("Pendulum-v1"))


def make_oracle():
    return TellSign(make())


def test_run(act, seed, oracle=False):
    """Run ``act(obs, episode_start) -> action`` for the test's episodes on a fresh task (reset
    with this seed's test seed once, then by the env's own generator, as ``deploy`` does);
    returns the episode returns and each episode's sign context."""
    env = make_oracle() if oracle else make()
    flip = env.env if oracle else env
    obs, _ = env.reset(seed=TEST_SEED + seed)
    returns, contexts = [], []
    for _ in range(TEST_EPISODES):
        total, start, done, ctx = 0.0, True, False, flip.context
        while not done:
            obs, r, term, trunc, _ = env.step(act(obs, start))
            total, start, done = total + float(r), False, term or trunc
        returns.append(total)
        contexts.append(ctx)
        obs, _ = env.reset()
    return returns, contexts


def train_contextual(seed):
    env = make()
    agent = mbl.ContextualPPO(env, seed=seed, detector=DETECTOR, **OURS)
    t0 = time.perf_counter()
    agent.learn(TRAIN)
    wall = time.perf_counter() - t0
    test_env = make()
    dep = agent.deploy(test_env, TEST_EPISODES * 200, seed=TEST_SEED + seed)
    # The test's episodes are 200 steps, four of each sign in a row; every fifth episode flips.
    contexts = [(k * 200 // EVERY) % 2 for k in range(len(dep.episode_returns))]
    return dict(train_seconds=wall, steps=TRAIN, test=[float(r) for r in dep.episode_returns], test_contexts=contexts,
                contexts=agent.n_contexts, detections=[d["step"] for d in dep.detections])


def train_recurrent(seed):
    model, venv = gym_memory.recurrent_learner(make, seed)
    t0 = time.perf_counter()
    model.learn(TRAIN)
    wall = time.perf_counter() - t0
    test, contexts = test_run(gym_memory.recurrent_actor(model, venv), seed)
    return dict(train_seconds=wall, steps=model.num_timesteps, test=test, test_contexts=contexts)


def train_sb3(seed, agent):
    # The oracle is SB3's PPO with the Zoo's Pendulum-v1 settings on the told environment.
    model, venv = gym_memory.sb3_learner("ppo" if agent == "oracle" else agent,
                                         make_oracle if agent == "oracle" else make, seed)
    t0 = time.perf_counter()
    model.learn(TRAIN)
    wall = time.perf_counter() - t0
    test, contexts = test_run(gym_memory.sb3_actor(agent, model, venv), seed, oracle=agent == "oracle")
    return dict(train_seconds=wall, steps=int(model.num_timesteps), test=test, test_contexts=contexts)


def job(task):
    import fcntl

    seed, agent, work = task
    path = os.path.join(work, f"{agent}-s{seed}.json")
    # A job is claimed by a lock on its claim file, held while it trains (released if the
    # process dies), so that several runs can share one work folder.
    claim = open(os.path.join(work, f"{agent}-s{seed}.claim"), "w")
    try:
        fcntl.flock(claim, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return seed, agent, None
    if os.path.exists(path):
        with open(path) as f:
            return seed, agent, json.load(f)
    load = os.getloadavg()[0]
    if agent == "recurrent":
        row = train_recurrent(seed)
    elif agent == "contextual":
        row = train_contextual(seed)
    else:
        row = train_sb3(seed, agent)
    row["test_return"] = float(np.mean(row["test"]))
    for c in (0, 1):
        row[f"test_return_sign{c}"] = float(np.mean([r for r, k in zip(row["test"], row["test_contexts"]) if k == c]))
    row["steps_per_second"] = row["steps"] / row["train_seconds"]
    # The machine's one-minute load average when the job started and ended: what else ran.
    row["load_average"] = [load, os.getloadavg()[0]]
    write_atomic(path, json.dumps(row, indent=1) + "\n")
    print(f"{agent} seed {seed}: test {row['test_return']:.1f}, {row['steps_per_second']:.0f} steps/s", flush=True)
    return seed, agent, row


def paired_rows(res, seeds, first, others):
    lines = [f"| {first} − X | per seed (test return) | mean [95 % interval] | verdict |", "|---|---|---|---|"]
    ours = [res[first][str(s)]["test_return"] for s in seeds]
    for x in others:
        diffs, mean, ci, verdict = mbl.paired(ours, [res[x][str(s)]["test_return"] for s in seeds])
        ci_text = "—" if ci is None else f"[{ci[0]:+.1f}, {ci[1]:+.1f}]"
        lines.append(f"| {x} | {', '.join(f'{d:+.1f}' for d in diffs)} | {mean:+.1f} {ci_text} | {verdict} |")
    return lines + [""]


def summarise(doc):
    seeds, res = doc["seeds"], doc["results"]
    mean = lambda a, key: float(np.mean([res[a][str(s)][key] for s in seeds]))  # noqa: E731
    lines = [
        "# A context task on Gymnasium: Pendulum-v1 whose torque sign flips every 1000 steps\n",
        f"Made by `{doc['command']}` (jobs already in the work folder read, not trained again; the jobs' own "
        f"training times add up to {doc['train_seconds']:.0f} s on one core each), {doc['machine']}. Training "
        f"{doc['train']} steps; test: {TEST_EPISODES} deterministic episodes per agent and seed, the sign +1 first and "
        f"flipping every {EVERY} steps, the same episodes for every agent of a seed.\n",
        "| agent | test return per seed | mean | mean, sign +1 | mean, sign −1 | training env steps/s (mean) |",
        "|---|---|---|---|---|---|",
    ]
    for a in AGENTS:
        per = ", ".join(f"{res[a][str(s)]['test_return']:.1f}" for s in seeds)
        lines.append(f"| {a} | {per} | {mean(a, 'test_return'):.1f} | {mean(a, 'test_return_sign0'):.1f} | "
                     f"{mean(a, 'test_return_sign1'):.1f} | {mean(a, 'steps_per_second'):.0f} |")
    solved = min(mean("oracle", "test_return_sign0"), mean("oracle", "test_return_sign1")) >= SOLVED
    lines += ["", f"Registered condition 1, the oracle solves each context (mean ≥ {SOLVED:.0f} under each sign): "
              f"**{'met' if solved else 'not met — the budget is too small for a verdict'}**.", ""]
    lines += paired_rows(res, seeds, "recurrent", [a for a in AGENTS if a != "recurrent"])
    lines += paired_rows(res, seeds, "contextual", [a for a in AGENTS if a != "contextual"])
    speed = [res["recurrent"][str(s)]["steps_per_second"] / res["sb3_recurrent"][str(s)]["steps_per_second"]
             for s in seeds]
    loads = [max(res[a][str(s)]["load_average"]) for s in seeds for a in ("recurrent", "sb3_recurrent")]
    lines += [f"Training throughput, recurrent ÷ sb3_recurrent per seed: {', '.join(f'{v:.1f}' for v in speed)} "
              f"(the machine's one-minute load average at those jobs' starts and ends: at most {max(loads):.1f} on "
              f"{os.cpu_count()} cores; per job in results.json).", ""]
    ctx = [res["contextual"][str(s)] for s in seeds]
    lines += ["Contexts the contextual agent opened in training, per seed: "
              f"{', '.join(str(r['contexts']) for r in ctx)}; its detections in the test (steps; the sign flips at 0, "
              f"1000, 2000 and 3000, the first because training ended on −1): "
              + "; ".join(", ".join(str(d) for d in r["detections"]) or "none" for r in ctx) + ".", ""]
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", default="runs/gym-signflip", help="folder of the finished jobs' results")
    ap.add_argument("--out", default="docs/results/gym-signflip")
    ap.add_argument("--quick", action="store_true", help="a hundredth of the training (a smoke test of the script)")
    args = ap.parse_args()
    global TRAIN
    if args.quick:
        TRAIN //= 100
    seeds = list(range(args.seeds))
    os.makedirs(args.work, exist_ok=True)
    with open(os.path.join(args.work, "settings.json"), "w") as f:
        json.dump(dict(train=TRAIN, every=EVERY, zoo_ppo=ZOO_PPO, zoo_lstm=ZOO_LSTM, ours=OURS, detector=DETECTOR), f)
    # Seed by seed, sb3-contrib's learner next to microbot's (their throughputs are compared in
    # like conditions), so that a run stopped early leaves whole seeds.
    order = ["sb3_recurrent", "recurrent", "contextual", "ppo", "ppo_stack4", "oracle"]
    tasks = [(s, a, args.work) for s in seeds for a in order]
    with mp.get_context("fork").Pool(args.jobs) as pool:
        done = pool.map(job, tasks, chunksize=1)
    results = {a: {} for a in AGENTS}
    for seed, agent, row in done:
        if row is None:  # trained by another run on this work folder: read it if it has ended
            path = os.path.join(args.work, f"{agent}-s{seed}.json")
            if not os.path.exists(path):
                continue
            with open(path) as f:
                row = json.load(f)
        results[agent][str(seed)] = row
    missing = sum(str(s) not in results[a] for a in AGENTS for s in seeds)
    if missing:
        sys.exit(f"{missing} jobs are still training in another run on {args.work}; the last run to end writes {args.out}")
    doc = dict(
        command="python " + " ".join(sys.argv), seeds=seeds, jobs=args.jobs,
        train_seconds=sum(r["train_seconds"] for per in results.values() for r in per.values()),
        machine=f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores", train=TRAIN, every=EVERY,
        zoo_ppo=ZOO_PPO, zoo_lstm=ZOO_LSTM, ours=OURS, detector=DETECTOR, results=results,
    )
    os.makedirs(args.out, exist_ok=True)
    write_atomic(os.path.join(args.out, "results.json"), json.dumps(doc, indent=1) + "\n")
    text = summarise(doc)
    write_atomic(os.path.join(args.out, "summary.md"), text)
    print(text)


if __name__ == "__main__":
    main()
