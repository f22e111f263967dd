#!/usr/bin/env python3
"""Stable-Baselines3's PPO learns to crawl: a learning curve on the friction robot, from Python.

    python crates/microbot-py/bench/sb3_friction.py [--steps N] [--seed S] [--fig3a results/fig3a.csv]

SB3's PPO with the paper profile's settings (configs/paper.toml: 20 robots × 100 steps per
update, minibatch 64, 10 epochs, learning rate 3·10⁻⁴, γ = 0.99, λ = 0.95, clip 0.2, separate
64-64 ReLU networks, gradient norm 0.5) on `microbot_locomotion.sb3.RobotVecEnv(20, medium="friction")`,
torch on one thread. Prints the mean training-episode reward (the centroid displacement per
100-step episode) per 10⁵ steps, and — with --fig3a, a `microbot reproduce` run's fig3a.csv —
the friction specialist of that run (microbot-rl, same settings) at the same numbers of steps.
"""

from __future__ import annotations

import argparse
import csv
import time
from collections import defaultdict

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecMonitor

from microbot_locomotion.sb3 import RobotVecEnv

ENVS, STEPS_PER_EPISODE = 20, 100


class EpisodeLog(BaseCallback):
    """Every finished training episode's return, with the step count at its end."""

    def __init__(self):
        super().__init__()
        self.rows = []

    def _on_step(self):
        for info in self.locals["infos"]:
            if "episode" in info:
                self.rows.append((self.num_timesteps, info["episode"]["r"]))
        return True


def microbot_curve(path, bucket):
    """Mean reward per bucket of steps of the friction specialists in a fig3a.csv (all seeds)."""
    sums = defaultdict(list)
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["kind"] == "friction_specialist":
                steps = (int(row["episode"]) + 1) * STEPS_PER_EPISODE
                sums[(steps - 1) // bucket].append(float(row["reward"]))
    return {k: float(np.mean(v)) for k, v in sums.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=500_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--bucket", type=int, default=100_000)
    ap.add_argument("--fig3a", help="a microbot reproduce run's fig3a.csv, for its friction specialists")
    a = ap.parse_args()
    torch.set_num_threads(1)
    venv = VecMonitor(RobotVecEnv(ENVS, medium="friction"))
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=STEPS_PER_EPISODE,
        batch_size=64,
        n_epochs=10,
        learning_rate=3e-4,
        gamma=0.99,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.0,
        vf_coef=0.5,
        max_grad_norm=0.5,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=torch.nn.ReLU),
        seed=a.seed,
        device="cpu",
    )
    log = EpisodeLog()
    t0 = time.perf_counter()
    model.learn(total_timesteps=a.steps, callback=log)
    wall = time.perf_counter() - t0
    buckets = defaultdict(list)
    for steps, r in log.rows:
        buckets[(steps - 1) // a.bucket].append(r)
    ours = microbot_curve(a.fig3a, a.bucket) if a.fig3a else {}
    print(f"# SB3 {__import__('stable_baselines3').__version__} PPO on microbot friction, seed {a.seed}, "
          f"{a.steps} steps in {wall:.0f} s ({a.steps / wall:.0f} steps/s)")
    print("| steps | SB3 PPO: mean episode reward | episodes |" + (" microbot-rl friction specialists |" if ours else ""))
    print("|---|---|---|" + ("---|" if ours else ""))
    for k in sorted(buckets):
        end = (k + 1) * a.bucket
        extra = f" {ours[k]:.3f} |" if k in ours else (" |" if ours else "")
        print(f"| ≤ {end:,} | {np.mean(buckets[k]):.3f} | {len(buckets[k])} |{extra}")


if __name__ == "__main__":
    main()
