"""microbot — the amphibious three-sphere micro-robot of Zou et al. (CNSNS 2023) for Python.

One set of Rust code behind thin Python classes (the compiled core is ``microbot._core``):

* :class:`RobotEnv` — a ``gymnasium.Env`` (registered as ``microbot/Robot-v0``): observation the
  arm lengths, action the arm rates in ``[-1, 1]`` scaled by ``rate_max``, reward the
  centroid displacement, ``episode_steps`` (100) steps from arm lengths drawn uniformly. The
  medium is fixed or follows a ``schedule`` of ``(medium, steps)`` segments that is never
  announced to the agent, as in the paper; ``test="fig4b"`` gives one of the configuration's test
  schedules exactly as ``microbot evaluate`` runs it.
* :class:`RobotVectorEnv` — ``gymnasium.make_vec("microbot/Robot-v0", num_envs=n,
  vectorization_mode="vector_entry_point")``: ``n`` robots stepped in one call (same-step
  autoreset). :func:`microbot.sb3.RobotVecEnv` is the same for Stable-Baselines3.
* :class:`Detector` — the MCUSUM change-point detector (``context-detect``) on numpy streams.
* :func:`load_agent` — a trained agent of a ``cargo xtask reproduce`` run folder.
"""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core

__all__ = ["RobotEnv", "RobotVectorEnv", "Detector", "load_agent", "Agent"]

_MAX_SEED = 2**63 - 1


def _core_robot(num_envs, config, medium, schedule, spheres, kt, seed, test=None):
    if schedule is not None:
        schedule = [(str(m), int(s)) for m, s in schedule]
    return _core.Robot(
        int(num_envs),
        config=None if config is None else str(config),
        medium=medium,
        schedule=schedule,
        spheres=spheres,
        kt=kt,
        seed=int(seed),
        test=None if test is None else str(test),
    )


def _spaces(core):
    obs = spaces.Box(low=np.float32(core.arm_min), high=np.float32(core.arm_max), shape=(core.arms,), dtype=np.float32)
    act = spaces.Box(low=np.float32(-1.0), high=np.float32(1.0), shape=(core.arms,), dtype=np.float32)
    return obs, act


class RobotEnv(gym.Env):
    """The robot of the paper as a Gymnasium environment.

    Parameters
    ----------
    medium : str, optional
        One of the configuration's media (the paper's: ``viscous``, ``friction``); default the first
        of its training cycle.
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
    clipping — what a trained agent's detector sees (:meth:`Agent.observe`).
    """

    metadata = {"render_modes": []}

    def __init__(self, medium=None, config=None, schedule=None, spheres=None, kt=None, test=None):
        self._args = (config, medium, schedule, spheres, kt)
        self._core = _core_robot(1, config, medium, schedule, spheres, kt, 0, test)
        self.observation_space, self.action_space = _spaces(self._core)
        self._obs = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        # Every stream of the core (initial arm lengths, Brownian noise) restarts from a seed:
        # the one given, else the next draw of the generator the first reset seeded, so a run of
        # resets is deterministic too.
        if seed is not None:
            s = int(seed)
        elif self._core.test_seed is not None:
            s = self._core.test_seed
        else:
            s = int(self.np_random.integers(_MAX_SEED))
        self._obs = np.frombuffer(self._core.reset(s), dtype=np.float32).copy()
        return self._obs.copy(), self._info()

    def step(self, action):
        a = np.asarray(action, dtype=np.float32).reshape(self._core.arms) * np.float32(self._core.rate_max)
        obs, rew, trunc, final = self._core.step(a.tobytes())
        truncated = bool(trunc[0])
        # At an episode's end the core has already begun the next one; Gymnasium's caller resets.
        self._obs = np.frombuffer(obs, dtype=np.float32).copy()
        out = np.frombuffer(final, dtype=np.float32).copy() if truncated else self._obs.copy()
        reward = float(np.frombuffer(rew, dtype=np.float64)[0])
        return out, reward, False, truncated, self._info()

    def _info(self):
        return {
            "medium": self._core.last_media()[0],
            "x": self._core.centroids()[0],
            "model_input": np.asarray(self._core.model_inputs(), dtype=np.float64),
        }


class RobotVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` robots stepped in one call (Gymnasium's vector API, same-step autoreset).

    The keyword arguments are those of :class:`RobotEnv`.
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}

    def __init__(self, num_envs=1, medium=None, config=None, schedule=None, spheres=None, kt=None):
        self.num_envs = int(num_envs)
        self._core = _core_robot(self.num_envs, config, medium, schedule, spheres, kt, 0)
        self.single_observation_space, self.single_action_space = _spaces(self._core)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self._shape = (self.num_envs, self._core.arms)
        self._rng = None

    def reset(self, *, seed=None, options=None):
        # All robots start anew; their streams derive from one seed (the first of a list), else
        # from the next draw of the generator the first seeded reset made.
        if isinstance(seed, (list, tuple)):
            seed = seed[0]
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        s = int(seed) if seed is not None else int(self._rng.integers(_MAX_SEED))
        self._obs = np.frombuffer(self._core.reset(s), dtype=np.float32).reshape(self._shape).copy()
        return self._obs.copy(), {}

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float32).reshape(self._shape) * np.float32(self._core.rate_max)
        obs, rew, trunc, final = self._core.step(a.tobytes())
        self._obs = np.frombuffer(obs, dtype=np.float32).reshape(self._shape).copy()
        rewards = np.frombuffer(rew, dtype=np.float64).copy()
        truncated = np.frombuffer(trunc, dtype=np.uint8).astype(bool)
        info = {}
        if truncated.any():
            final_obs = np.frombuffer(final, dtype=np.float32).reshape(self._shape)
            # One object per environment (np.array of equal-shaped arrays would make a 2-D array
            # of Python floats instead).
            per_env = np.empty(self.num_envs, dtype=object)
            for i in np.flatnonzero(truncated):
                per_env[i] = final_obs[i].copy()
            info = {"final_obs": per_env, "_final_obs": truncated.copy()}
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
        self._inputs, self._outputs = int(inputs), int(outputs)
        self._core = _core.Detector(self._inputs, self._outputs, int(degree), json.dumps(params))

    @classmethod
    def _restore(cls, state):
        self = cls.__new__(cls)
        self._core = _core.Detector.from_state(state)
        saved = json.loads(state)["spec"]
        self._inputs, self._outputs = saved["inputs"], saved["outputs"]
        return self

    def __reduce__(self):
        return (Detector._restore, (self._core.state_json(),))

    def observe(self, x, y):
        """One transition; returns ``(event, context, change_at)``, event ``"none"``,
        ``"switch"`` or ``"new"`` (context and change_at are None without an event)."""
        x = np.asarray(x, dtype=np.float64).reshape(self._inputs)
        y = np.asarray(y, dtype=np.float64).reshape(self._outputs)
        return self._core.observe(x.tolist(), y.tolist())

    def run(self, X, Y):
        """A whole stream: ``X`` of shape (n, inputs) (or None without inputs), ``Y`` (n, outputs)
        or (n,). Returns ``(contexts, events)``: the context after each row and the event codes
        (0 none, 1 switch, 2 new)."""
        Y = np.asarray(Y, dtype=np.float64).reshape(-1, self._outputs)
        X = np.zeros((len(Y), 0)) if X is None else np.asarray(X, dtype=np.float64).reshape(len(Y), self._inputs)
        contexts, events = self._core.run(X.ravel().tolist(), Y.ravel().tolist())
        return np.asarray(contexts, dtype=np.int64), np.frombuffer(events, dtype=np.uint8).astype(np.int8)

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


class Agent:
    """A trained agent of a run folder (:func:`load_agent`)."""

    def __init__(self, run_dir, job):
        self._core = _core.Agent(str(run_dir), str(job))

    def act(self, obs):
        """The deterministic action (the policy's mean) at the arm lengths ``obs``.

        It is not clipped and may leave ``[-1, 1]``: the environment's physics clips the rates to
        ``±rate_max``, as it did in training, so ``env.step(agent.act(obs))`` is what the agent did.
        """
        return np.asarray(self._core.act(np.asarray(obs, dtype=np.float32).ravel().tolist()), dtype=np.float32)

    def observe(self, obs, action, reward, info):
        """Feed the agent's detector one transition; returns ``(event, context, change_at)``.

        ``obs`` is the observation the action was taken at, ``reward`` and ``info`` what
        ``env.step(action)`` returned: ``info["model_input"]`` carries the arm lengths in
        ``float64`` and the rates the physics applied (after clipping to ``±rate_max`` and to the
        arm bounds), which is what the detector saw in training. A ``ValueError`` names a
        missing or foreign ``info``.
        """
        if not isinstance(info, dict) or "model_input" not in info:
            raise ValueError("info: pass the info dict env.step returned (it carries model_input)")
        o = np.asarray(obs, dtype=np.float32).ravel().tolist()
        a = np.asarray(action, dtype=np.float32).ravel().tolist()
        x = np.asarray(info["model_input"], dtype=np.float64).ravel().tolist()
        return self._core.observe(o, a, float(reward), x)

    @property
    def context(self):
        """The context the agent's detector selects (0 without a detector)."""
        return self._core.context

    @property
    def n_contexts(self):
        return self._core.n_contexts


def load_agent(run_dir, job):
    """The agent ``job`` (e.g. ``"cd-s0"``) of the run folder ``run_dir``."""
    return Agent(run_dir, job)


gym.register(id="microbot/Robot-v0", entry_point="microbot:RobotEnv", vector_entry_point="microbot:RobotVectorEnv")
