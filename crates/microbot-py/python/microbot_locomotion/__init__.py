"""microbot — the amphibious three-sphere micro-robot of Zou et al. (CNSNS 128, 2024) for Python.

One set of Rust code behind thin Python classes (the compiled core is ``microbot_locomotion._core``):

* :class:`RobotEnv` — a ``gymnasium.Env`` (registered as ``microbot/Robot-v0``): observation the
  arm lengths, action the arm rates in ``[-1, 1]`` scaled by ``rate_max``, reward the
  centroid displacement, ``episode_steps`` (100) steps from arm lengths drawn uniformly. The
  medium is fixed or follows a ``schedule`` of ``(medium, steps)`` segments that is never
  announced to the agent, as in the paper; ``test="fig4b"`` gives one of the configuration's test
  schedules exactly as ``microbot evaluate`` runs it.
* :class:`RobotVectorEnv` — ``gymnasium.make_vec("microbot/Robot-v0", num_envs=n,
  vectorization_mode="vector_entry_point")``: ``n`` robots stepped in one call (same-step
  autoreset). :func:`microbot_locomotion.sb3.RobotVecEnv` is the same for Stable-Baselines3.
* :class:`Detector` — the MCUSUM change-point detector (``context-detect``) on numpy streams.
* :func:`load_agent` — a trained agent of a ``cargo xtask reproduce`` run folder.
* :class:`ContextualPPO` — the paper's method (PPO with context detection) on any Gymnasium
  environment with Box spaces; :class:`Switching` makes one non-stationary without telling.
* :class:`RecurrentPPO` — PPO with a GRU torso (``microbot_rl::recurrent``), sb3-contrib
  ``RecurrentPPO``'s names, on any Gymnasium environment with Box spaces.
"""

from __future__ import annotations

import json
import math
import os

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _checks, _core, _render
from .contextual import ContextualPPO, Switching

#: The package's version: the Rust workspace's, compiled in (pyproject.toml reads the same).
__version__ = _core.__version__
from .planar import PlanarTargetEnv
from .recurrent import RecurrentPPO


def paired(a, b):
    """The paired comparison of ``a`` against ``b`` (one value per seed, same order), as the
    project's reports make it: ``(differences, mean, (lo, hi) or None, verdict)`` with the 95 %
    Student-t interval of the mean difference and ``verdict`` one of ``ahead``, ``behind``,
    ``tie`` (the interval holds 0) and ``undetermined`` (fewer than two pairs)."""
    a = np.asarray(a, dtype=np.float64).ravel()
    b = np.asarray(b, dtype=np.float64).ravel()
    return _core.paired(a.tolist(), b.tolist())

__all__ = ["RobotEnv", "RobotVectorEnv", "PlanarTargetEnv", "Detector", "load_agent", "Agent", "ContextualPPO", "RecurrentPPO", "Switching", "paired", "EVENTS"]

_MAX_SEED = 2**63 - 1


def _medium_spec(medium):
    """A medium given as a dict (a ``[[media]]`` entry): its name and its JSON, checked by name."""
    spec = dict(medium)
    for key, value in spec.items():
        if not isinstance(key, str):
            raise TypeError(f"medium: keys must be str, got {type(key).__name__} {key!r}")
        named = [(f"{key}.{k}", v) for k, v in value.items()] if isinstance(value, dict) else [(key, value)]
        for what, v in named:
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"medium: {what} must be finite, got {v}")
    name = spec.setdefault("name", "custom")
    if not isinstance(name, str):
        raise TypeError(f"medium: name must be a str, got {type(name).__name__} {name!r}")
    try:
        text = json.dumps(spec)
    except TypeError as e:
        raise TypeError(f"medium: {e}") from None
    return name, text


def _core_robot(num_envs, config, medium, schedule, spheres, kt, seed, test=None):
    """The compiled robot, every argument checked and refused by name."""
    num_envs = _checks.integer("num_envs", num_envs, 1, 1 << 20)
    medium_spec = None
    if isinstance(medium, dict):
        medium, medium_spec = _medium_spec(medium)
    for name, value in [("medium", medium), ("test", test)]:
        if value is not None and not isinstance(value, str):
            raise TypeError(f"{name}: expected a name (str){' or a dict' if name == 'medium' else ''}, got {type(value).__name__} {value!r}")
    if config is not None and not isinstance(config, (str, os.PathLike)):
        raise TypeError(f"config: expected a path, got {type(config).__name__} {config!r}")
    if schedule is not None:
        if isinstance(schedule, (str, bytes)) or not hasattr(schedule, "__iter__"):
            raise TypeError(f"schedule: expected a list of (medium, steps) pairs, got {type(schedule).__name__}")
        pairs = []
        for k, seg in enumerate(schedule):
            if not (isinstance(seg, (tuple, list)) and len(seg) == 2 and isinstance(seg[0], str)):
                raise TypeError(f"schedule: segment {k} must be a (medium, steps) pair, got {seg!r}")
            pairs.append((seg[0], _checks.integer(f"schedule: segment {k} ({seg[0]!r}) steps", seg[1], 1)))
        schedule = pairs
    if spheres is not None:
        spheres = _checks.integer("spheres", spheres, 0, 1 << 16)
    if kt is not None:
        kt = _checks.real("kt", kt)
    return _core.Robot(
        num_envs,
        config=None if config is None else os.fspath(config),
        medium=medium,
        schedule=schedule,
        spheres=spheres,
        kt=kt,
        seed=_checks.integer("seed", seed),
        test=test,
        medium_spec=medium_spec,
    )


def _spaces(core):
    obs = spaces.Box(low=np.float32(core.arm_min), high=np.float32(core.arm_max), shape=(core.arms,), dtype=np.float32)
    act = spaces.Box(low=np.float32(-1.0), high=np.float32(1.0), shape=(core.arms,), dtype=np.float32)
    return obs, act


class RobotEnv(gym.Env):
    """The robot of the paper as a Gymnasium environment.

    Parameters
    ----------
    medium : str or dict, optional
        One of the configuration's media (the paper's: ``viscous``, ``friction``); default the first
        of its training cycle. A dict is a further medium, a ``[[media]]`` entry of the
        configuration, e.g. ``{"kind": "viscoelastic", "beta": 0.5, "relaxation_time": 1.0,
        "flow": {"kind": "oscillatory", "amplitude": 0.02, "period": 5.0}}`` (``name`` defaults
        to ``custom``).
    config : str or path, optional
        A profile TOML such as ``configs/paper.toml``: its robot, media and episode length (default:
        the paper's).
    schedule : list of (str, int), optional
        ``(medium, steps)`` segments, repeated: a non-stationary world (instead of ``medium``).
    spheres : int, optional
        Spheres of the chain (default the configuration's, 3).
    kt : float, optional
        Strength of the Brownian noise in every medium (default the configuration's, 0).
    test : str, optional
        One of the configuration's ``[[evaluation.tests]]`` (the paper's ``fig4a``, ``fig4b``,
        ``fig5``), instead of ``medium`` and ``schedule``: its schedule, its starting point, an
        episode that never ends, and — for ``reset()`` without a seed — its initial state, so that
        a trained agent driven through it meets exactly what ``microbot evaluate`` gives it.

    ``info`` holds ``medium`` (of the step just taken), ``x`` (the centroid) and ``model_input``:
    the arm lengths before the step (``float64``) and the rates the physics applied after its
    clipping — what a trained agent's detector sees (:meth:`Agent.observe`); ``stress``, the
    polymer stresses on the spheres in a viscoelastic medium (empty elsewhere), and
    ``advection``, what a background flow carried the centroid in the step (the reward minus it is
    the displacement relative to the flow). The observation is the arm lengths only: the stresses
    are hidden from the policy, as the medium is.

    ``render_mode="rgb_array"`` makes :meth:`render` return the robot drawn as a ``uint8`` array
    of shape ``(height, width, 3)`` (default 240 × 600; the camera follows the centroid, true to
    scale, the media as the figures colour them) — what ``gymnasium.wrappers.RecordVideo``
    records; ``render_mode="human"`` shows each step in a pygame window where a display exists.
    """

    metadata = {"render_modes": list(_render.MODES), "render_fps": _render.FPS}

    def __init__(self, medium=None, config=None, schedule=None, spheres=None, kt=None, test=None,
                 render_mode=None, width=_render.WIDTH, height=_render.HEIGHT):
        self.render_mode = _render.check(render_mode)
        self._size = _render.size(width, height)
        self._args = (config, medium, schedule, spheres, kt)
        self._core = _core_robot(1, config, medium, schedule, spheres, kt, 0, test)
        self.observation_space, self.action_space = _spaces(self._core)
        self._obs = None
        self._window = _render.Window("microbot_locomotion.RobotEnv") if render_mode == "human" else None

    def render(self):
        """The robot as it stands: a ``(height, width, 3)`` ``uint8`` frame for ``"rgb_array"``,
        shown in the window (and None returned) for ``"human"``; None without a render mode."""
        if self.render_mode is None:
            return None
        picture = _render.frame(self._core, 0, *self._size)
        if self._window is None:
            return picture
        self._window.show(picture)
        return None

    def close(self):
        if self._window is not None:
            self._window.close()
        super().close()

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            seed = _checks.integer("seed", seed)
        super().reset(seed=seed)
        # Every stream of the core (initial arm lengths, Brownian noise) restarts from a seed:
        # the one given, else the next draw of the generator the first reset seeded, so a run of
        # resets is deterministic too.
        if seed is not None:
            s = seed
        elif self._core.test_seed is not None:
            s = self._core.test_seed
        else:
            s = int(self.np_random.integers(_MAX_SEED))
        self._obs = np.frombuffer(self._core.reset(s), dtype=np.float32).copy()
        if self._window is not None:
            self.render()
        return self._obs.copy(), self._info()

    def step(self, action):
        a = _checks.array("action", action, (self._core.arms,), np.float32, "arm rates (one per arm, in [-1, 1])")
        a = a * np.float32(self._core.rate_max)
        obs, rew, trunc, final = self._core.step(a.tobytes())
        truncated = bool(trunc[0])
        # At an episode's end the core has already begun the next one; Gymnasium's caller resets.
        self._obs = np.frombuffer(obs, dtype=np.float32).copy()
        out = np.frombuffer(final, dtype=np.float32).copy() if truncated else self._obs.copy()
        reward = float(np.frombuffer(rew, dtype=np.float64)[0])
        if self._window is not None:
            self.render()
        return out, reward, False, truncated, self._info()

    def _info(self):
        return {
            "medium": self._core.last_media()[0],
            "x": self._core.centroids()[0],
            "model_input": np.asarray(self._core.model_inputs(), dtype=np.float64),
            "stress": np.asarray(self._core.stresses()[0], dtype=np.float64),
            "advection": self._core.advections()[0],
        }


class RobotVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` robots stepped in one call (Gymnasium's vector API, same-step autoreset).

    The keyword arguments are those of :class:`RobotEnv`. ``info`` is Gymnasium's vector form:
    per key an array over the robots and its mask ``_key`` — ``medium``, ``x``, ``advection``
    and ``model_input`` (one row per robot), as :class:`RobotEnv`'s info — and, for the robots
    whose episode ended at the step, ``final_obs`` and ``final_info`` (the ended step's info).
    ``reset(seed=s)`` seeds every robot's streams from ``s`` (one batched core: its Brownian
    noise is one stream per medium for all the robots); ``reset(seed=[s_0, …, s_{n-1}])`` gives
    robot ``i`` streams of its own from ``s_i`` (None: drawn), so that it is the very robot
    ``RobotEnv(...).reset(seed=s_i)`` gives, step for step. ``render_mode="rgb_array"`` makes
    :meth:`render` return one frame per robot, as :class:`RobotEnv` draws it.
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP, "render_modes": ["rgb_array"],
                "render_fps": _render.FPS}

    def __init__(self, num_envs=1, medium=None, config=None, schedule=None, spheres=None, kt=None,
                 render_mode=None, width=_render.WIDTH, height=_render.HEIGHT):
        self.render_mode = _render.check(render_mode, ("rgb_array",))
        self._size = _render.size(width, height)
        self.num_envs = _checks.integer("num_envs", num_envs, 1, 1 << 20)
        self._core = _core_robot(self.num_envs, config, medium, schedule, spheres, kt, 0)
        self.single_observation_space, self.single_action_space = _spaces(self._core)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self._shape = (self.num_envs, self._core.arms)
        self._rng = None

    def reset(self, *, seed=None, options=None):
        # All robots start anew: from a seed each (a list), or from one seed, else from the next
        # draw of the generator the first seeded reset made.
        if isinstance(seed, (list, tuple, np.ndarray)):
            if len(seed) != self.num_envs:
                raise ValueError(f"seed: {len(seed)} seeds for {self.num_envs} robots")
            if self._rng is None:
                self._rng = np.random.default_rng()
            seeds = [int(self._rng.integers(_MAX_SEED)) if s is None else _checks.integer(f"seed[{i}]", s)
                     for i, s in enumerate(seed)]
            self._obs = np.frombuffer(self._core.reset_each(seeds), dtype=np.float32).reshape(self._shape).copy()
            return self._obs.copy(), {}
        if seed is not None:
            seed = _checks.integer("seed", seed)
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        s = int(seed) if seed is not None else int(self._rng.integers(_MAX_SEED))
        self._obs = np.frombuffer(self._core.reset(s), dtype=np.float32).reshape(self._shape).copy()
        return self._obs.copy(), {}

    def render(self):
        """One ``(height, width, 3)`` ``uint8`` frame per robot (a tuple) for ``"rgb_array"``;
        None without a render mode."""
        if self.render_mode is None:
            return None
        return tuple(_render.frame(self._core, i, *self._size) for i in range(self.num_envs))

    def _infos(self):
        """The step's info in Gymnasium's vector form (every key for every robot)."""
        every = np.ones(self.num_envs, dtype=bool)
        values = {
            "medium": np.array(self._core.last_media(), dtype=object),
            "x": np.asarray(self._core.centroids(), dtype=np.float64),
            "advection": np.asarray(self._core.advections(), dtype=np.float64),
            "model_input": np.asarray(self._core.model_inputs(), dtype=np.float64).reshape(self.num_envs, -1),
        }
        info = {}
        for k, v in values.items():
            info[k], info["_" + k] = v, every.copy()
        return info

    def step(self, actions):
        a = _checks.array("actions", actions, self._shape, np.float32, "arm rates (one per arm of every robot, in [-1, 1])")
        a = np.ascontiguousarray(a * np.float32(self._core.rate_max))
        obs, rew, trunc, final = self._core.step(a.tobytes())
        self._obs = np.frombuffer(obs, dtype=np.float32).reshape(self._shape).copy()
        rewards = np.frombuffer(rew, dtype=np.float64).copy()
        truncated = np.frombuffer(trunc, dtype=np.uint8).astype(bool)
        info = self._infos()
        if truncated.any():
            final_obs = np.frombuffer(final, dtype=np.float32).reshape(self._shape)
            # One object per environment (np.array of equal-shaped arrays would make a 2-D array
            # of Python floats instead).
            per_env = np.empty(self.num_envs, dtype=object)
            for i in np.flatnonzero(truncated):
                per_env[i] = final_obs[i].copy()
            ended = {k: (truncated.copy() if k.startswith("_") else v.copy()) for k, v in info.items()}
            info.update(final_obs=per_env, _final_obs=truncated.copy(), final_info=ended, _final_info=truncated.copy())
        return self._obs.copy(), rewards, np.zeros(self.num_envs, dtype=bool), truncated, info


class Detector:
    """The MCUSUM change-point detector with a linear-Gaussian partial model per context.

    ``Detector(inputs=0, outputs=1, degree=2, **params)``: without inputs each context's model is
    a Gaussian of the targets; with inputs, a Bayesian linear regression on polynomial features
    of degree ``degree``. ``params`` are ``context_detect::DetectorParams`` fields, named the same
    (``threshold``, ``kappa``, ``min_samples``, ``sigma_max``, ``density_floor``,
    ``variance_epsilon``, ``standardise``, ``forget_on_switch``, ``forget_after_change``,
    ``hold_while_suspect``, ``likelihood_on``, ``max_contexts``); unset ones take the defaults for
    any stream. It pickles (its whole state).
    """

    def __init__(self, inputs=0, outputs=1, degree=2, **params):
        self._inputs = _checks.integer("inputs", inputs, 0, 1 << 16)
        self._outputs = _checks.integer("outputs", outputs, 1, 1 << 16)
        degree = _checks.integer("degree", degree, 1, 8)
        for name, value in params.items():
            # Checked here by kind, so that a refusal names the parameter (JSON has no NaN, and
            # the parser would say where in a JSON text it stopped, not which value was wrong);
            # ranges and unknown names are the compiled detector's to refuse.
            kind = _checks.DETECTOR_KINDS.get(name)
            if kind == "real" or (kind == "real?" and value is not None):
                params[name] = _checks.real(name, value)
            elif kind == "int" or (kind == "int?" and value is not None):
                params[name] = _checks.integer(name, value)
            elif kind == "bool" and not isinstance(value, (bool, np.bool_)):
                raise TypeError(f"{name}: expected True or False, got {type(value).__name__} {value!r}")
            elif kind == "list?" and value is not None:
                if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                    raise TypeError(f"{name}: expected a list of target indices, got {type(value).__name__}")
                params[name] = [_checks.integer(f"{name}[{i}]", v) for i, v in enumerate(value)]
        try:
            text = json.dumps(params, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise TypeError(f"params: every value must be a number, a bool, a list or None ({e})") from None
        self._core = _core.Detector(self._inputs, self._outputs, degree, text)
        self._built = f"the detector was built with inputs={self._inputs}, outputs={self._outputs}"

    @classmethod
    def _restore(cls, state):
        self = cls.__new__(cls)
        if not isinstance(state, str):
            raise TypeError(f"state: expected the JSON text of a saved detector, got {type(state).__name__}")
        try:
            self._core = _core.Detector.from_state(state)
        except ValueError as e:
            raise ValueError(f"state: not a saved detector ({e})") from None
        saved = json.loads(state)["spec"]
        self._inputs, self._outputs = saved["inputs"], saved["outputs"]
        self._built = f"the detector was built with inputs={self._inputs}, outputs={self._outputs}"
        return self

    def __reduce__(self):
        return (Detector._restore, (self._core.state_json(),))

    def observe(self, x, y):
        """One transition; returns ``(event, context, change_at)``, event ``"none"``,
        ``"switch"`` or ``"new"`` (context and change_at are None without an event). ``x`` is
        None (or empty) for a detector without inputs, as in :meth:`run`."""
        if x is None:
            if self._inputs:
                raise ValueError(f"x: expected shape ({self._inputs},) ({self._built}); got None")
            x = []
        x = _checks.array("x", x, (self._inputs,), np.float64, "inputs", self._built)
        y = _checks.array("y", y, (self._outputs,), np.float64, "targets", self._built)
        return self._core.observe(x.tolist(), y.tolist())

    def run(self, X, Y):
        """A whole stream: ``X`` of shape (n, inputs) (or None without inputs), ``Y`` (n, outputs)
        or (n,). Returns ``(contexts, events)``: the context after each row and its event, the
        strings :meth:`observe` returns (``"none"``, ``"switch"``, ``"new"``: :data:`EVENTS`)."""
        built = self._built
        Y = _checks.matrix("Y", Y, self._outputs, "targets", built)
        n = len(Y)
        if X is None:
            if self._inputs:
                raise ValueError(f"X: expected shape ({n}, {self._inputs}) ({built}); got None")
            X = np.zeros((n, 0))
        elif self._inputs == 0:
            raise ValueError(f"X: {built}: each context's model is a Gaussian of the targets; pass X=None")
        else:
            X = _checks.matrix("X", X, self._inputs, "inputs", built)
            if len(X) != n:
                raise ValueError(f"X: {len(X)} rows where Y has {n}")
        contexts, events = self._core.run(X.ravel().tolist(), Y.ravel().tolist())
        return np.asarray(contexts, dtype=np.int64), EVENTS[np.frombuffer(events, dtype=np.uint8)]

    @property
    def context(self):
        """The active context."""
        return self._core.context

    @property
    def n_contexts(self):
        """Contexts known."""
        return self._core.n_contexts

    @property
    def params(self):
        """The parameters in force."""
        return json.loads(self._core.params_json())


#: The detector's events, as every interface of the package names them: :meth:`Detector.observe`
#: and :meth:`Agent.observe` return one, :meth:`Detector.run` and ``ContextualPPO.deploy`` arrays
#: of them.
EVENTS = np.array(["none", "switch", "new"])


class Agent:
    """A trained agent of a run folder (:func:`load_agent`), with the interface of
    :class:`ContextualPPO`: :meth:`predict` (clipped to the action space), :meth:`observe`."""

    def __init__(self, run_dir, job):
        if not isinstance(run_dir, (str, os.PathLike)):
            raise TypeError(f"run_dir: expected a path, got {type(run_dir).__name__} {run_dir!r}")
        if not isinstance(job, str):
            raise TypeError(f"job: expected a job name such as 'cd-s0', got {type(job).__name__} {job!r}")
        self._core = _core.Agent(os.fspath(run_dir), job)

    def act(self, obs):
        """The deterministic action (the policy's mean) at the arm lengths ``obs``.

        It is not clipped and may leave ``[-1, 1]``: the environment's physics clips the rates to
        ``±rate_max``, as it did in training, so ``env.step(agent.act(obs))`` is what the agent did.
        """
        o = _finite_row("obs", obs, np.float32, "the arm lengths")
        return np.asarray(self._core.act(o.tolist()), dtype=np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """``(action, None)``: the deterministic action at the arm lengths ``observation``,
        clipped to the action space ``[-1, 1]`` (what the physics does to it anyway), as SB3 and
        :meth:`ContextualPPO.predict` return it. Only the deterministic policy is saved, so
        ``deterministic=False`` is refused."""
        del state, episode_start
        if not deterministic:
            raise ValueError("deterministic: a loaded agent acts with its policy's mean only (deterministic=True)")
        return np.clip(self.act(observation), -1.0, 1.0), None

    def observe(self, obs, action, reward, next_obs=None, info=None):
        """Feed the agent's detector one transition; returns ``(event, context, change_at)``,
        the same as :meth:`ContextualPPO.observe` (``event`` one of :data:`EVENTS`).

        ``obs`` is the observation the action was taken at, ``reward``, ``next_obs`` and
        ``info`` what ``env.step(action)`` returned (the older call ``observe(obs, action,
        reward, info)`` is read as the same): ``info["model_input"]`` carries the arm lengths in
        ``float64`` and the rates the physics applied (after clipping to ``±rate_max`` and to the
        arm bounds), which is what the detector saw in training. A ``ValueError`` names a
        missing or foreign ``info``. The step is the one the last :meth:`act` at ``obs`` began: a
        policy with a memory (``history``, ``recurrent``) moves it once per step.
        """
        if info is None and isinstance(next_obs, dict):
            info = next_obs
        if not isinstance(info, dict) or "model_input" not in info:
            raise ValueError("info: pass the info dict env.step returned (it carries model_input)")
        o = _finite_row("obs", obs, np.float32, "the arm lengths").tolist()
        a = _finite_row("action", action, np.float32, "the arm rates").tolist()
        # Its length and finiteness are the compiled core's to check (naming info's model_input).
        x = np.asarray(info["model_input"], dtype=np.float64).ravel().tolist()
        return self._core.observe(o, a, _checks.real("reward", reward), x)

    @property
    def context(self):
        """The context the agent's detector selects (0 without a detector)."""
        return self._core.context

    @property
    def n_contexts(self):
        return self._core.n_contexts


def _finite_row(name, value, dtype, what):
    """``value`` as a flat finite array (its length is checked by the compiled core)."""
    try:
        n = np.asarray(value, dtype=dtype).size
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name}: expected {what} as numbers ({e})") from None
    return _checks.array(name, value, (n,), dtype, what)


def load_agent(run_dir, job):
    """The agent ``job`` (e.g. ``"cd-s0"``) of the run folder ``run_dir``."""
    return Agent(run_dir, job)


gym.register(id="microbot/Robot-v0", entry_point="microbot_locomotion:RobotEnv", vector_entry_point="microbot_locomotion:RobotVectorEnv")
gym.register(id="microbot/PlanarTarget-v0", entry_point="microbot_locomotion.planar:PlanarTargetEnv")
