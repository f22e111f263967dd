"""The planar robot steering to a target (``experiments::world::target``) as a Gymnasium
environment: ``gym.make("microbot/PlanarTarget-v0", medium="friction")``.

A linkage of spheres in the plane — arms that stretch, joints that bend — swims in a viscous
fluid or crawls on a dry substrate (``microbot_physics::planar``). With ``medium="shore"`` each
course starts in the fluid and its target lies on a substrate beyond a straight shore across the
way, ``shore_at`` of it along (default 0.5); a sphere touches the substrate where its centre has
crossed, and the robot is not told where the shore is. ``flow_speed`` puts every course (in the
viscous fluid) in a constant background flow blowing along the lab direction ``flow_direction``
(radians), and ``kt`` adds thermal noise at ``k_BT = kt`` (``microbot_physics::planar``'s
surroundings; the noise is seeded by ``reset``'s seed); the robot is told of neither. Each episode puts a target at
``distance`` arm lengths in a random direction, and ``obstacles`` disks of radius
``obstacle_radius`` between the robot and it; no sphere ever ends a step inside one.

* **Observation** (float32, bounded): the arm lengths, the joint angles, the target's distance
  over ``distance`` (saturated at 10) and the cosine and sine of its bearing in the robot's frame;
  with obstacles, the nearest one's surface distance and bearing likewise.
* **Action**: the length rates, then the joint rates, in ``[-1, 1]`` (the physics clips at the
  bounds).
* **Reward**: the step's progress towards the target; ``terminated`` within
  ``success_radius``, ``truncated`` after ``max_steps``.
* ``info``: ``positions`` (the spheres, in the lab), ``heading``, ``target``, ``obstacles``,
  and with a shore ``shore`` (``normal``, ``offset``: the substrate is where
  ``normal · x >= offset``) — after the step that ends an episode, where it ended.

``render_mode="rgb_array"`` makes :meth:`PlanarTargetEnv.render` return the course seen from
above as a ``uint8`` array of shape ``(height, width, 3)`` (default 400 × 400): the camera fixed
on the square between the start and the target, true to scale, a faint grid of unit squares,
the target's success circle in red, the obstacles dark, sphere 1 (whose arm is the heading)
ringed in red, the medium's colour behind (``experiments::movie::plane``). After the step that
ends an episode it shows where the episode ended. ``render_mode="human"`` shows each step in a
pygame window where a display exists.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _checks, _core, _render

_MAX_SEED = 2**63 - 1


class PlanarTargetEnv(gym.Env):
    """One planar robot steering to a target (see the module documentation)."""

    metadata = {"render_modes": list(_render.MODES), "render_fps": _render.FPS}

    def __init__(self, medium="viscous", spheres=3, distance=10.0, success_radius=1.0, max_steps=1000,
                 obstacles=0, obstacle_radius=1.0, joint_max=2 * math.pi / 3, pairwise="oseen", friction=None,
                 shore_at=None, flow_speed=None, flow_direction=0.0, kt=0.0, render_mode=None, width=400, height=400):
        self.render_mode = _render.check(render_mode)
        self._size = _render.size(width, height)
        self._ended = False
        self._window = _render.Window("microbot_locomotion.PlanarTargetEnv") if render_mode == "human" else None
        spheres = _checks.integer("spheres", spheres, 3, 64)
        if not isinstance(medium, str):
            raise TypeError(f"medium: expected 'viscous' or 'friction', got {type(medium).__name__}")
        if friction is not None:
            friction = [_checks.real(f"friction[{i}]", c) for i, c in enumerate(friction)]
        self._core = _core.Planar(
            1, medium, spheres, _checks.real("distance", distance), _checks.real("success_radius", success_radius),
            _checks.integer("max_steps", max_steps, 1), _checks.integer("obstacles", obstacles, 0, 1 << 16),
            _checks.real("obstacle_radius", obstacle_radius), _checks.real("joint_max", joint_max), pairwise, friction,
            None if shore_at is None else _checks.real("shore_at", shore_at),
            None if flow_speed is None else _checks.real("flow_speed", flow_speed),
            _checks.real("flow_direction", flow_direction), _checks.real("kt", kt),
        )
        lo, hi = self._core.obs_bounds()
        self.observation_space = spaces.Box(np.array(lo, np.float32), np.array(hi, np.float32), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (self._core.act_dim,), np.float32)

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            seed = _checks.integer("seed", seed)
        super().reset(seed=seed)
        s = seed if seed is not None else int(self.np_random.integers(_MAX_SEED))
        obs = np.frombuffer(self._core.reset(s), dtype=np.float32).copy()
        self._ended = False
        if self._window is not None:
            self.render()
        return obs, self._info()

    def step(self, action):
        a = _checks.array("action", action, (self._core.act_dim,), np.float32, "length and joint rates, in [-1, 1]")
        obs, rew, term, trunc, final = self._core.step(a.tobytes())
        terminated, truncated = bool(term[0]), bool(trunc[0])
        ended = terminated or truncated
        self._ended = ended
        out = np.frombuffer(final if ended else obs, dtype=np.float32).copy()
        if self._window is not None:
            self.render()
        return out, float(np.frombuffer(rew, dtype=np.float32)[0]), terminated, truncated, self._info()

    def render(self):
        """The course as it stands (where it ended, after an episode's last step): a
        ``(height, width, 3)`` ``uint8`` frame for ``"rgb_array"``, shown in the window (and None
        returned) for ``"human"``; None without a render mode."""
        if self.render_mode is None:
            return None
        picture = _render.frame(self._core, 0, *self._size, self._ended)
        if self._window is None:
            return picture
        self._window.show(picture)
        return None

    def close(self):
        if self._window is not None:
            self._window.close()
        super().close()

    def _info(self):
        # After the step that ended an episode, where it ended (the core has begun the next).
        ended = self._core.finished(0) if self._ended else None
        if ended is not None:
            positions, heading, target, obstacles, shore = ended
        else:
            c = self._core
            positions, heading, target, obstacles = c.positions(0), c.heading(0), c.target(0), c.obstacles(0)
            shore = c.shore(0)
        info = {
            "positions": np.asarray(positions, dtype=np.float64),
            "heading": heading,
            "target": np.asarray(target, dtype=np.float64),
            "obstacles": np.asarray(obstacles, dtype=np.float64).reshape(-1, 2),
        }
        if shore is not None:
            info["shore"] = {"normal": np.asarray(shore[0], dtype=np.float64), "offset": float(shore[1])}
        return info
