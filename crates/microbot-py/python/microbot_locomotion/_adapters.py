"""How :class:`microbot_locomotion.ContextualPPO` meets an environment: a single Gymnasium environment or a
vector environment of one, seen through one step signature that hands back, for every
transition, its own final observation and where the next step starts; and the progress line of
``learn(progress_bar=True)``."""

from __future__ import annotations

import sys
import time

import gymnasium as gym
import numpy as np
from gymnasium import spaces


def _box(space, name):
    if not isinstance(space, spaces.Box):
        raise TypeError(f"env: its {name} space must be a gymnasium.spaces.Box, got {type(space).__name__}")
    return int(np.prod(space.shape))


class _Single:
    """A one-environment ``gymnasium.vector.VectorEnv`` seen as a single environment (its
    autoreset handled, so that every transition has its own final observation)."""

    def __init__(self, venv):
        if venv.num_envs != 1:
            raise ValueError(
                f"env: a vector environment must hold exactly 1 environment, got num_envs={venv.num_envs} "
                "(the detector follows one stream of transitions; run one agent per environment)"
            )
        mode = venv.metadata.get("autoreset_mode", gym.vector.AutoresetMode.NEXT_STEP)
        if mode not in (gym.vector.AutoresetMode.NEXT_STEP, gym.vector.AutoresetMode.SAME_STEP):
            raise ValueError(f"env: autoreset mode {mode} is not supported (NEXT_STEP or SAME_STEP)")
        self.venv, self.mode = venv, mode
        self.observation_space = venv.single_observation_space
        self.action_space = venv.single_action_space

    def reset(self, seed=None):
        obs, info = self.venv.reset(seed=seed)
        return obs[0], info

    def step(self, action):
        obs, r, term, trunc, info = self.venv.step(action[None])
        if not (term[0] or trunc[0]):
            return obs[0], r[0], False, False, info, obs[0]
        if self.mode == gym.vector.AutoresetMode.SAME_STEP:
            return info["final_obs"][0], r[0], bool(term[0]), bool(trunc[0]), info, obs[0]
        # NEXT_STEP: the next call resets (its action is ignored) and returns the first observation.
        reset, *_ = self.venv.step(np.zeros_like(action)[None])
        return obs[0], r[0], bool(term[0]), bool(trunc[0]), info, reset[0]


class _Plain:
    """A ``gymnasium.Env`` with the same step signature as :class:`_Single`."""

    def __init__(self, env):
        self.env = env
        self.observation_space, self.action_space = env.observation_space, env.action_space

    def reset(self, seed=None):
        return self.env.reset(seed=seed)

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        reset = self.env.reset()[0] if (term or trunc) else obs
        return obs, r, bool(term), bool(trunc), info, reset


def _adapt(env):
    if isinstance(env, gym.vector.VectorEnv):
        return _Single(env)
    if isinstance(env, gym.Env):
        return _Plain(env)
    raise TypeError(f"env: expected a gymnasium.Env or a gymnasium.vector.VectorEnv, got {type(env).__name__}")


class _Progress:
    """A progress line on stderr with the rate and the time left (tqdm's look, no dependency)."""

    def __init__(self, total):
        self.total, self.done, self.start, self.shown = total, 0, time.monotonic(), -1.0

    def tick(self, contexts):
        self.done += 1
        now = time.monotonic()
        if now - self.shown < 0.5 and self.done < self.total:
            return
        self.shown = now
        rate = self.done / max(now - self.start, 1e-9)
        left = (self.total - self.done) / rate
        sys.stderr.write(
            f"\r{100 * self.done / self.total:5.1f}% {self.done}/{self.total} steps, {rate:,.0f} steps/s, "
            f"{left:,.0f} s left, {contexts} contexts"
        )
        sys.stderr.flush()

    def close(self):
        sys.stderr.write("\n")
