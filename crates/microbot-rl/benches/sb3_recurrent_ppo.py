"""sb3-contrib's RecurrentPPO on the task of benches/recurrent.rs, for the side-by-side run of
compare_sb3_recurrent.sh: the same oscillator (3 observations, 1 action, 200-step episodes),
8 environments x 128 steps per rollout, minibatches of 128 steps, 10 epochs, a 64-unit LSTM
per head (sb3-contrib has no GRU; an LSTM holds 4/3 of a GRU's weights) and 64-64 heads.
Prints environment steps per second of training (rollout + update) over the timed updates,
after one untimed update."""

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from sb3_contrib import RecurrentPPO
from stable_baselines3.common.vec_env import DummyVecEnv


class Spin(gym.Env):
    """s <- rotate(s) + 0.1 a, reward -|s|^2, episodes of 200 steps (benches/recurrent.rs)."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float32)
    action_space = gym.spaces.Box(-2.0, 2.0, (1,), np.float32)

    def __init__(self, e):
        self.e = e

    def reset(self, seed=None, options=None):
        self.s = np.array([1.0, 0.0, 0.1 * self.e], np.float32)
        self.t = 0
        return self.s.copy(), {}

    def step(self, a):
        x, y, z = self.s
        u = float(np.clip(a[0], -2.0, 2.0))
        r = -(x * x + y * y + z * z)
        self.s = np.array([0.995 * x - 0.0998 * y, 0.0998 * x + 0.995 * y + 0.1 * u, 0.9 * z], np.float32)
        self.t += 1
        return self.s.copy(), float(r), False, self.t == 200, {}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--updates", type=int, default=5)
    args = p.parse_args()
    torch.set_num_threads(1)
    env = DummyVecEnv([lambda e=e: Spin(e) for e in range(8)])
    model = RecurrentPPO(
        "MlpLstmPolicy", env, n_steps=128, batch_size=128, n_epochs=10, seed=0, device="cpu",
        policy_kwargs=dict(lstm_hidden_size=64, net_arch=dict(pi=[64, 64], vf=[64, 64])),
    )
    model.learn(8 * 128)
    start = time.perf_counter()
    model.learn(8 * 128 * args.updates, reset_num_timesteps=False)
    took = time.perf_counter() - start
    print(f"sb3-contrib RecurrentPPO (torch {torch.__version__}, 1 thread): "
          f"{8 * 128 * args.updates / took:.0f} env steps/s of training")


if __name__ == "__main__":
    main()
