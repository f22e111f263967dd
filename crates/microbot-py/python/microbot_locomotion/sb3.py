"""The robot as a Stable-Baselines3 ``VecEnv`` (``pip install "microbot-locomotion[sb3]"``, or
``pip install "./crates/microbot-py[sb3]"`` from the workspace).

``RobotVecEnv(num_envs, **kwargs)`` steps ``num_envs`` robots in one call, with SB3's conventions:
same-step autoreset, the last observation of an ended episode in ``infos[i]["terminal_observation"]``
and ``infos[i]["TimeLimit.truncated"] = True`` (the robot's episodes end by time limit only).
The keyword arguments are those of :class:`microbot_locomotion.RobotEnv`. Each robot's ``infos[i]`` holds
its ``medium``, ``x``, ``advection`` and ``model_input``, as :class:`microbot_locomotion.RobotEnv`'s info.
The robots are one core: ``get_attr``/``env_method`` give one answer for each robot asked,
``set_attr`` sets an attribute for all of them. ``render_mode="rgb_array"`` gives each robot's
frame to SB3's ``render()`` and ``VecVideoRecorder`` (``get_images``).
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
        """SB3's convention: robot ``i`` is seeded ``seed + i`` at the next reset (each robot's
        streams its own); None leaves the seeds to chance."""
        self._seed = None if seed is None else [seed + i for i in range(self.num_envs)]
        return [None] * self.num_envs if seed is None else list(self._seed)

    def step_async(self, actions):
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, -1)

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self._venv.step(self._actions)
        dones = terminated | truncated
        keys = [k for k in info if not k.startswith("_") and k not in ("final_obs", "final_info")]
        infos = [{k: info[k][i] for k in keys} for i in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, infos

    def close(self):
        pass

    def get_images(self):
        """Each robot's frame (``render_mode="rgb_array"``; None for each robot otherwise): what
        SB3's ``render()`` tiles and ``VecVideoRecorder`` records."""
        frames = self._venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs

    def get_attr(self, attr_name, indices=None):
        return [getattr(self._venv, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name, value, indices=None):
        """Set an attribute the robots share (they are one core): for every robot at once."""
        self._all("set_attr", indices)
        if not hasattr(self._venv, attr_name):
            raise AttributeError(f"RobotVecEnv: the robots have no attribute {attr_name!r}")
        setattr(self._venv, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        """Call a method of the robots' vector environment once and give its result for each
        robot asked (they are one core)."""
        method = getattr(self._venv, method_name, None)
        if not callable(method):
            raise AttributeError(f"RobotVecEnv: the robots have no method {method_name!r}")
        out = method(*args, **kwargs)
        return [out] * len(self._indices(indices))

    def _all(self, what, indices):
        if indices is not None and sorted(self._indices(indices)) != list(range(self.num_envs)):
            raise ValueError(f"RobotVecEnv.{what}: the robots share one core; it applies to all of them (indices=None)")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(self._indices(indices))

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else list(indices)
