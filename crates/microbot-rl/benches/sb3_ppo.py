"""Stable-Baselines3 PPO on the task of `benches/train.rs`, timed the same way.

The side-by-side reference for `cargo bench -p microbot-rl` (docs/ppo.md, "Performance"):
the same trivial environment (2-d observation, 2-d action, reward -0.01 |a|^2, episodes
truncated every 100 steps), the same schedule (20 environments x 100 steps per update, 10
epochs, minibatch 64), separate 64-64 networks (tanh, SB3's default, or ReLU), one thread.
Prints environment steps per second of full training (rollout + update), the update's share
and the time per minibatch step, in the format of the Rust bench.

    python3 -m venv /tmp/sb3 && /tmp/sb3/bin/pip install stable-baselines3 gymnasium
    /tmp/sb3/bin/python crates/microbot-rl/benches/sb3_ppo.py [--updates 5] [--minibatch 64]

The environment is a vectorised `VecEnv` (numpy over the 20 copies), so what is timed is SB3's
own rollout and update, not a Python loop over environments.
"""

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv


class Trivial(VecEnv):
    """`Trivial` of benches/train.rs: observations cycle through fixed values, constant cost."""

    def __init__(self, n: int):
        space = gym.spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)
        super().__init__(n, space, gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32))
        self.t = 0
        self.e = np.arange(n)

    def reset(self):
        return np.full((self.num_envs, 2), 0.8, dtype=np.float32)

    def step_async(self, actions):
        self.actions = actions

    def step_wait(self):
        self.t += 1
        a = self.actions
        rewards = (-(a[:, 0] ** 2 + a[:, 1] ** 2) * 0.01).astype(np.float32)
        obs = np.stack(
            [0.6 + 0.4 * ((self.t + self.e) % 7) / 7.0, 0.6 + 0.4 * ((self.t * 3 + self.e) % 5) / 5.0], axis=1
        ).astype(np.float32)
        done = self.t % 100 == 0
        dones = np.full(self.num_envs, done)
        infos = [{"terminal_observation": np.array([0.7, 0.7], dtype=np.float32), "TimeLimit.truncated": True}
                 if done else {} for _ in range(self.num_envs)]
        return obs, rewards, dones, infos

    def close(self):
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name)] * self.num_envs

    def set_attr(self, attr_name, value, indices=None):
        setattr(self, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [None] * self.num_envs

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * self.num_envs


class Timer(BaseCallback):
    """Splits wall time into rollout (collection) and update (train)."""

    def __init__(self):
        super().__init__()
        self.rollout = 0.0
        self.started = None

    def _on_rollout_start(self):
        self.started = time.perf_counter()

    def _on_rollout_end(self):
        self.rollout += time.perf_counter() - self.started

    def _on_step(self):
        return True


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--updates", type=int, default=5)
    p.add_argument("--minibatch", type=int, nargs="*", default=[64, 500])
    p.add_argument("--activation", choices=["tanh", "relu"], nargs="*", default=["tanh", "relu"])
    args = p.parse_args()
    torch.set_num_threads(1)
    print(f"stable-baselines3 {__import__('stable_baselines3').__version__}, torch {torch.__version__}, "
          f"numpy {np.__version__}, torch threads {torch.get_num_threads()}")
    for act in args.activation:
        for mb in args.minibatch:
            fn = torch.nn.Tanh if act == "tanh" else torch.nn.ReLU
            model = PPO("MlpPolicy", Trivial(20), n_steps=100, batch_size=mb, n_epochs=10, learning_rate=3e-4,
                        gamma=0.99, gae_lambda=0.95, clip_range=0.2, max_grad_norm=0.5, vf_coef=0.5, ent_coef=0.0,
                        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=fn),
                        device="cpu", seed=0, verbose=0)
            model.learn(2000)  # warm-up update, as in the Rust bench
            timer = Timer()
            t0 = time.perf_counter()
            model.learn(2000 * args.updates, callback=timer, reset_num_timesteps=False)
            total = time.perf_counter() - t0
            steps = 2000 * args.updates
            upd = total - timer.rollout
            mb_steps = 10 * -(-2000 // mb)
            name = "Tanh" if act == "tanh" else "Relu"
            print(f"SB3 {name} minibatch {mb:>4}: {steps / total:>8.0f} env steps/s of full training; "
                  f"rollout {100 * timer.rollout / total:.1f} % of the time, update {1e3 * upd / args.updates:.1f} ms")
            print(f"SB3 {name} minibatch {mb:>4}: {1e6 * upd / (args.updates * mb_steps):>8.0f} µs per train step "
                  f"(forward + backward + Adam)")


if __name__ == "__main__":
    main()
