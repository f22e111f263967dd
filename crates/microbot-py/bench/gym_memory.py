#!/usr/bin/env python3
"""Memory on a task no one here wrote: Pendulum-v1 without its velocity, microbot's recurrent PPO
beside sb3-contrib's RecurrentPPO with the RL Zoo's tuned settings.

    python crates/microbot-py/bench/gym_memory.py [--seeds 5] [--jobs 2] [--out docs/results/gym-memory]

The task is the RL Zoo's ``PendulumNoVel-v1``: Pendulum-v1 with the angular velocity masked to 0
in the observation (``rl_zoo3.wrappers.MaskVelocityWrapper``), so that a policy must infer the
velocity from the angles it has seen. Four agents per seed, the same training budget (the Zoo's
10⁵ steps on 4 environments) and the same test:

* ``recurrent`` — :class:`microbot_locomotion.RecurrentPPO` (GRU, Rust) with the Zoo's ``ppo_lstm``
  settings for PendulumNoVel-v1 (``n_steps`` 1024, ``batch_size`` 128, 10 epochs, Adam 10⁻³,
  γ = 0.9, λ = 0.95, clip 0.2, no entropy bonus, ReLU, 64 recurrent units per head, heads [64])
  and its observation and reward normalisation (``Normalize`` below: SB3's ``VecNormalize`` rule
  on a Gymnasium vector env, frozen for the test). Not available
  to it: the Zoo's state-dependent exploration (gSDE) and its orthogonal-init switch;
* ``sb3_recurrent`` — sb3-contrib's ``RecurrentPPO`` (LSTM) with exactly the Zoo's settings
  (gSDE with ``sde_sample_freq`` 4, ``ortho_init=False``, ``VecNormalize(gamma=0.9)``);
* ``ppo`` — SB3's PPO with the Zoo's Pendulum-v1 settings (gSDE), blind to the velocity;
* ``ppo_stack4`` — the same on ``VecFrameStack(n_stack=4)``: memory of the last four observations.

Each trained agent is frozen and run deterministically on 10 test episodes from fixed reset seeds,
the same for every agent of a seed (paired). Reported: the mean test return per agent and seed,
the paired differences ``recurrent − X`` over seeds (mean, 95 % t interval, verdict;
``microbot_locomotion.paired``) and the training throughput (environment steps per second of wall time,
each job in a worker process on one thread). The target registered before the run
(docs/python.md, *Memory on Gymnasium*): ``recurrent`` not behind ``sb3_recurrent`` (the paired
interval's upper end ≥ 0), and ≥ 10× its training steps per second.

Output: ``results.json`` (every number) and ``summary.md`` (the tables), written atomically.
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

N_ENVS, TRAIN, GAMMA = 4, 100_000, 0.9
TEST_EPISODES, TEST_SEED = 10, 10_000
# The Zoo's hyperparams/ppo_lstm.yml (PendulumNoVel-v1) and hyperparams/ppo.yml (Pendulum-v1),
# rl-baselines3-zoo at 22e3ff2 (2026-04-23).
ZOO_LSTM = dict(n_steps=1024, batch_size=128, gae_lambda=0.95, gamma=GAMMA, n_epochs=10, ent_coef=0.0,
                learning_rate=1e-3, clip_range=0.2)
ZOO_PPO = dict(n_steps=1024, gae_lambda=0.95, gamma=GAMMA, n_epochs=10, ent_coef=0.0, learning_rate=1e-3,
               clip_range=0.2, use_sde=True, sde_sample_freq=4)
AGENTS = ["recurrent", "sb3_recurrent", "ppo", "ppo_stack4"]


class MaskVelocity(gym.ObservationWrapper):
    """rl_zoo3's MaskVelocityWrapper for Pendulum-v1: the observation (cos θ, sin θ, θ̇) with θ̇
    set to 0."""

    def observation(self, obs):
        return obs * np.array([1.0, 1.0, 0.0], dtype=obs.dtype)


class Normalize(gym.vector.VectorWrapper):
    """SB3's ``VecNormalize`` rule for a same-step Gymnasium vector env (Gymnasium's own
    normalisation wrappers refuse that mode): observations standardised by a running mean and
    variance updated with every batch (the ended episodes' final observations normalised too, not
    counted), rewards divided by the running standard deviation of the discounted return, both
    clipped at ±10, ε = 10⁻⁸. ``frozen`` statistics are what the test reads."""

    def __init__(self, env, gamma, clip=10.0, eps=1e-8):
        from gymnasium.wrappers.utils import RunningMeanStd

        super().__init__(env)
        self.obs_rms = RunningMeanStd(shape=env.single_observation_space.shape)
        self.ret_rms = RunningMeanStd(shape=())
        self.returns = np.zeros(env.num_envs)
        self.gamma, self.clip, self.eps = gamma, clip, eps

    def normalize(self, obs):
        x = (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.eps)
        return np.clip(x, -self.clip, self.clip).astype(np.float32)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.obs_rms.update(obs)
        self.returns[:] = 0.0
        return self.normalize(obs), info

    def step(self, actions):
        obs, reward, terminated, truncated, info = self.env.step(actions)
        self.obs_rms.update(obs)
        self.returns = self.returns * self.gamma + reward
        self.ret_rms.update(self.returns)
        reward = np.clip(reward / np.sqrt(self.ret_rms.var + self.eps), -self.clip, self.clip)
        if "final_obs" in info:
            final = info["final_obs"].copy()
            for i in np.flatnonzero(info["_final_obs"]):
                final[i] = self.normalize(np.asarray(final[i]))
            info = {**info, "final_obs": final}
        self.returns[np.logical_or(terminated, truncated)] = 0.0
        return self.normalize(obs), reward, terminated, truncated, info


def make():
    return MaskVelocity(gym.make("Pendulum-v1"))


def test_returns(act, seed):
    """Mean return of ``act(obs, start) -> action`` over the test episodes of ``seed``."""
    env, out = make(), []
    for k in range(TEST_EPISODES):
        obs, _ = env.reset(seed=TEST_SEED + 100 * seed + k)
        total, start, done = 0.0, True, False
        while not done:
            obs, r, term, trunc, _ = env.step(act(obs, start))
            total, start, done = total + r, False, term or trunc
        out.append(total)
    return out


def recurrent_learner(make_env, seed):
    """microbot's RecurrentPPO with the Zoo's ``ppo_lstm`` settings on ``N_ENVS`` copies of
    ``make_env`` behind :class:`Normalize`: ``(model, venv)``, not yet trained."""
    venv = gym.vector.SyncVectorEnv([make_env] * N_ENVS, autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
    venv = Normalize(venv, GAMMA)
    model = mbl.RecurrentPPO(
        venv, seed=seed, **ZOO_LSTM,
        policy_kwargs=dict(gru_hidden_size=64, net_arch=dict(pi=[64], vf=[64]), activation_fn="relu"),
    )
    return model, venv


def recurrent_actor(model, venv):
    """The trained recurrent learner as ``act(obs, episode_start) -> action``: deterministic,
    observations normalised by the frozen statistics, the memory carried between calls."""
    state = {}

    def act(obs, start):
        a, state["h"] = model.predict(venv.normalize(obs), state=state.get("h"), episode_start=[start],
                                      deterministic=True)
        return a

    return act


def sb3_learner(agent, make_env, seed):
    """``agent`` (``sb3_recurrent``, ``ppo`` or ``ppo_stack4``) with the Zoo's settings on
    ``N_ENVS`` copies of ``make_env``, on one torch thread: ``(model, venv)``, not yet trained."""
    import torch
    from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack, VecNormalize

    torch.set_num_threads(1)
    venv = DummyVecEnv([make_env] * N_ENVS)
    if agent == "sb3_recurrent":
        from sb3_contrib import RecurrentPPO

        venv = VecNormalize(venv, gamma=GAMMA)
        model = RecurrentPPO(
            "MlpLstmPolicy", venv, seed=seed, device="cpu", verbose=0, **ZOO_LSTM, use_sde=True, sde_sample_freq=4,
            policy_kwargs=dict(ortho_init=False, activation_fn=torch.nn.ReLU, lstm_hidden_size=64,
                               enable_critic_lstm=True, net_arch=dict(pi=[64], vf=[64])),
        )
    else:
        from stable_baselines3 import PPO

        if agent == "ppo_stack4":
            venv = VecFrameStack(venv, n_stack=4)
        model = PPO("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, **ZOO_PPO)
    return model, venv


def sb3_actor(agent, model, venv):
    """A trained :func:`sb3_learner` as ``act(obs, episode_start) -> action``, deterministic."""
    state = {}

    def act(obs, start):
        x = obs[None]
        if agent == "sb3_recurrent":
            x = venv.normalize_obs(x)
            a, state["h"] = model.predict(x, state=state.get("h"), episode_start=np.array([start]), deterministic=True)
            return a[0]
        if agent == "ppo_stack4":
            # VecFrameStack's layout: the last four observations side by side, zeros before the start.
            if start:
                state["stack"] = np.zeros((1, 4 * x.shape[1]), np.float32)
            state["stack"] = np.concatenate([state["stack"][:, x.shape[1]:], x.astype(np.float32)], axis=1)
            x = state["stack"]
        return model.predict(x, deterministic=True)[0][0]

    return act


def train_recurrent(seed):
    model, venv = recurrent_learner(make, seed)
    t0 = time.perf_counter()
    model.learn(TRAIN)
    wall = time.perf_counter() - t0
    return dict(train_seconds=wall, steps=model.num_timesteps, test=test_returns(recurrent_actor(model, venv), seed))


def train_sb3(seed, agent):
    model, venv = sb3_learner(agent, make, seed)
    t0 = time.perf_counter()
    model.learn(TRAIN)
    wall = time.perf_counter() - t0
    return dict(train_seconds=wall, steps=int(model.num_timesteps), test=test_returns(sb3_actor(agent, model, venv), seed))


def job(task):
    seed, agent = task
    row = train_recurrent(seed) if agent == "recurrent" else train_sb3(seed, agent)
    row["test_return"] = float(np.mean(row["test"]))
    row["steps_per_second"] = row["steps"] / row["train_seconds"]
    print(f"{agent} seed {seed}: test {row['test_return']:.1f}, {row['steps_per_second']:.0f} steps/s", flush=True)
    return seed, agent, row


def summarise(doc):
    seeds, res = doc["seeds"], doc["results"]
    lines = [
        "# Memory on Gymnasium: Pendulum-v1 without its velocity\n",
        f"Made by `{doc['command']}` in {doc['wall_seconds']:.0f} s ({doc['jobs']} jobs, one thread each), "
        f"{doc['machine']}. Training {TRAIN} steps on {N_ENVS} environments; test: {TEST_EPISODES} deterministic "
        "episodes from fixed reset seeds per agent and seed.\n",
        "| agent | test return per seed | mean | training env steps/s (mean) |",
        "|---|---|---|---|",
    ]
    for a in AGENTS:
        rows = [res[a][str(s)] for s in seeds]
        per = ", ".join(f"{r['test_return']:.1f}" for r in rows)
        lines.append(f"| {a} | {per} | {np.mean([r['test_return'] for r in rows]):.1f} | "
                     f"{np.mean([r['steps_per_second'] for r in rows]):.0f} |")
    lines += ["", "| recurrent − X | per seed (test return) | mean [95 % interval] | verdict |", "|---|---|---|---|"]
    ours = [res["recurrent"][str(s)]["test_return"] for s in seeds]
    for x in AGENTS[1:]:
        diffs, mean, ci, verdict = mbl.paired(ours, [res[x][str(s)]["test_return"] for s in seeds])
        ci_text = "—" if ci is None else f"[{ci[0]:+.1f}, {ci[1]:+.1f}]"
        lines.append(f"| {x} | {', '.join(f'{d:+.1f}' for d in diffs)} | {mean:+.1f} {ci_text} | {verdict} |")
    speed = [res["recurrent"][str(s)]["steps_per_second"] / res["sb3_recurrent"][str(s)]["steps_per_second"]
             for s in seeds]
    lines += ["", f"Training throughput, recurrent ÷ sb3_recurrent per seed: {', '.join(f'{v:.1f}' for v in speed)}.", ""]
    return "\n".join(lines)


def write_atomic(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="docs/results/gym-memory")
    ap.add_argument("--quick", action="store_true", help="a fiftieth of the training (a smoke test of the script)")
    args = ap.parse_args()
    global TRAIN
    if args.quick:
        TRAIN //= 50
    seeds = list(range(args.seeds))
    # The slowest agent first, so that the two workers finish together.
    tasks = [(s, a) for a in ["sb3_recurrent", "ppo", "ppo_stack4", "recurrent"] for s in seeds]
    t0 = time.perf_counter()
    with mp.get_context("fork").Pool(args.jobs) as pool:
        done = pool.map(job, tasks, chunksize=1)
    results = {a: {} for a in AGENTS}
    for seed, agent, row in done:
        results[agent][str(seed)] = row
    doc = dict(
        command="python " + " ".join(sys.argv), seeds=seeds, jobs=args.jobs, wall_seconds=time.perf_counter() - t0,
        machine=f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores", train=TRAIN,
        zoo_lstm=ZOO_LSTM, zoo_ppo=ZOO_PPO, results=results,
    )
    os.makedirs(args.out, exist_ok=True)
    write_atomic(os.path.join(args.out, "results.json"), json.dumps(doc, indent=1) + "\n")
    text = summarise(doc)
    write_atomic(os.path.join(args.out, "summary.md"), text)
    print(text)


if __name__ == "__main__":
    main()
