"""The robot as a Stable-Baselines3 ``VecEnv`` (``pip install microbot[sb3]``).

``RobotVecEnv(num_envs, **kwargs)`` steps ``num_envs`` robots in one call, with SB3's conventions:
same-step autoreset, the last observation of an ended episode in ``infos[i]["terminal_observation"]``
and ``infos[i]["TimeLimit.truncated"] = True`` (the robot's episodes end by time limit only).
The keyword arguments are those of :class:`microbot.RobotEnv`.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from . import RobotVectorEnv

__all__ = ["RobotVecEnv"]


class RobotVecEnv(VecEnv):
    def __init__(self, num_envs=1, **kwargs):
        self._venv = RobotVectorEnv(num_envs, **kwargs)
        super().__init__(int(num_envs), self._venv.single_observation_space, self._venv.single_action_space)
        self._seed = None
        self._actions = None

    def reset(self):
        obs, _ = self._venv.reset(seed=self._seed)
        self._seed = None
        return obs

    def seed(self, seed=None):
        self._seed = seed
        return [seed] * self.num_envs

    def step_async(self, actions):
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, -1)

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self._venv.step(self._actions)
        dones = terminated | truncated
        infos = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, infos

    def close(self):
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self._venv, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name, value, indices=None):
        raise AttributeError(f"RobotVecEnv: {attr_name} cannot be set")

    def env_method(self, method_name, *args, indices=None, **kwargs):
        raise AttributeError(f"RobotVecEnv: no per-environment method {method_name}")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(self._indices(indices))

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else list(indices)
