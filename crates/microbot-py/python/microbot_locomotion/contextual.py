"""PPO with context detection for any Gymnasium environment: :class:`ContextualPPO`.

The method of Zou et al. (CNSNS 128, 2024), after Alegre et al.'s MBCD (AAMAS 2021) with PPO in place
of SAC, as the Rust crate ``context-ppo`` implements it: an MCUSUM detector (``context-detect``)
watches every transition through one partial model per context, and one PPO learner
(``microbot-rl``) per detected context learns from that context's transitions alone; the
learner of the context the detector believes in acts. Its rules — routing by context, the cut at
the change-point estimate, the trigger that trains nobody, a new context starting as a copy of
the current one, a recurring context resuming its own learner — are the crate's, unit-tested
there. Python only steps the environment.

What the detector sees of a transition ``(s, a, r, s')`` is set by ``sees``:

* ``"transition"`` (the default, MBCD's partial model): ``x = (s, a)``, ``y = (r, s' − s)``;
* ``"reward"``: ``x = (s, a)``, ``y = (r,)`` — enough where only the reward carries the change;
* a callable ``sees(obs, action, reward, next_obs) -> (x, y)`` of your own (called once on zeros
  when the agent is built, to learn the sizes).

``a`` is the action the environment was given (the policy's sample clipped to the action space,
as Stable-Baselines3 clips it). The partial model is MBCD's probabilistic ensemble of networks
(``model="ensemble"``, the default) or a Bayesian linear regression on polynomial features of
``x`` (``model="polynomial"``, ``degree=2``: exact online updates, nothing to train, about three
times faster, and misspecified wherever the dynamics are not polynomial: on Pendulum-v1 it raised
110–125 false alarms in 50 000 steps where the ensemble raised 2; docs/python.md).

:class:`Switching` makes any environment non-stationary without telling the agent: it sets an
attribute of the unwrapped environment (Pendulum's ``g``, MountainCar's ``power``) to the next of
its values every ``every`` steps, counted over the environment's life, across episodes.
"""

from __future__ import annotations

import json
import logging
import math

import numpy as np

from . import _checks, _core, _habits, _saved
from ._adapters import _adapt, _box, _Progress
from .switching import Switching

__all__ = ["ContextualPPO", "Switching", "Deployment"]

log = logging.getLogger("microbot_locomotion")


# PpoParams fields (microbot-rl), by kind: checked here so that a refusal names the setting; the
# ranges are the compiled learner's to refuse, and it names the field too.
_PPO_KINDS = {
    "actor_hidden": "sizes",
    "critic_hidden": "sizes",
    "activation": ("tanh", "relu"),
    "learning_rate": "real",
    "anneal_lr": "bool",
    "total_updates": "int",
    "gamma": "real",
    "gae_lambda": "real",
    "epochs": "int",
    "minibatch_size": "int",
    "clip_coef": "real",
    "clip_value_loss": "bool",
    "vf_coef": "real",
    "ent_coef": "real",
    "max_grad_norm": "real",
    "norm_adv": "bool",
    "target_kl": "real?",
    "adam_eps": "real",
    "init_log_std": "real",
    "normalize_obs": "bool",
    "backend": ("ndarray", "flex"),
}

# Where ContextualPPO's detector departs from context-detect's defaults for any stream: MBCD's
# threshold h = 100, and a model trusted after 1000 transitions of its context. The crate's
# default h ≈ 18.8 is calibrated for a partial model that is the true Gaussian law, which a
# model of a Gymnasium environment never is (docs/python.md: the measurement).
_DETECTOR_DEFAULTS = {"threshold": 100.0, "min_samples": 1000}

# EnsembleParams fields (context-ensemble), for model="ensemble".
_ENSEMBLE_KINDS = {
    "members": "int",
    "hidden": "sizes",
    "weight_decay": "reals",
    "learning_rate": "real",
    "batch_size": "int",
    "holdout_fraction": "real",
    "max_holdout": "int",
    "max_epochs": "int",
    "patience": "int",
    "capacity": "int",
    "memory": ("reservoir", "newest"),
    "first_fit": "int",
    "max_fit_interval": "int",
    "max_logvar": "real",
    "min_logvar": "real",
}


def _typed(group, kinds, params):
    """``params`` checked by kind against ``kinds``; an unknown name is refused with the known ones."""
    out = {}
    for name, value in params.items():
        if name not in kinds:
            known = ", ".join(sorted(kinds))
            raise TypeError(f"{group}: unknown setting {name!r} (known: {known})")
        kind, label = kinds[name], f"{name}" if group == "ppo" else f"{group}[{name!r}]"
        if isinstance(kind, tuple):
            if value not in kind:
                raise ValueError(f"{label}: expected one of {', '.join(map(repr, kind))}, got {value!r}")
        elif kind.endswith("?") and value is None:
            pass
        elif kind in ("real", "real?"):
            value = _checks.real(label, value)
        elif kind in ("int", "int?"):
            value = _checks.integer(label, value)
        elif kind == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise TypeError(f"{label}: expected True or False, got {type(value).__name__} {value!r}")
            value = bool(value)
        elif kind in ("sizes", "reals", "list?"):
            if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                raise TypeError(f"{label}: expected a list, got {type(value).__name__} {value!r}")
            if kind == "reals":
                value = [_checks.real(f"{label}[{i}]", v) for i, v in enumerate(value)]
            else:
                value = [_checks.integer(f"{label}[{i}]", v, 0 if kind == "list?" else 1, 1 << 20) for i, v in enumerate(value)]
        out[name] = value
    if group == "detector" and out.get("sigma_max") == math.inf:
        out["sigma_max"] = None  # JSON's spelling of ∞ for this field
    return out


class Deployment:
    """What :meth:`ContextualPPO.deploy` saw: per step the reward, the context that acted and
    the detector's event (``"none"``, ``"switch"`` to a known context, ``"new"`` context); the
    detections as dicts; the returns of the episodes that ended."""

    def __init__(self, rewards, contexts, events, detections, episode_returns):
        self.rewards, self.contexts, self.events = rewards, contexts, events
        self.detections, self.episode_returns = detections, episode_returns


class ContextualPPO:
    """PPO with one learner per context the detector finds, on any Gymnasium environment with
    Box observation and action spaces (see the module documentation).

    It takes Stable-Baselines3's names: ``ContextualPPO("MlpPolicy", env, n_steps=…)`` or
    ``ContextualPPO(env, …)``.

    Parameters
    ----------
    policy : ``"MlpPolicy"``, optional
        SB3's first argument (the one policy there is: Box observations, a Gaussian policy).
    env : gymnasium.Env or gymnasium.vector.VectorEnv
        A single environment, or a vector environment of one (the detector follows one stream).
    seed : int or None
        Seeds the learners, the detector's models, the first ``env.reset`` and stochastic
        ``predict``: the same seed gives the same run bit for bit. ``None`` (the default, as
        SB3) draws one from the operating system, kept in :attr:`seed`.
    n_steps : int
        A context's learner updates once its rollout holds this many transitions (default 2048).
    learning_rate : float or callable
        The learners' step size (default 3e-4), or SB3's schedule of ``progress_remaining``
        (1 at the start of :meth:`learn`, 0 at its end), read at every step.
    batch_size, n_epochs, clip_range, gamma, gae_lambda, ent_coef, vf_coef, max_grad_norm, normalize_advantage, target_kl
        As in SB3 (the crate's defaults are SB3's: 64, 10, 0.2, 0.99, 0.95, 0, 0.5, 0.5, True, None).
    policy_kwargs : dict
        ``net_arch`` (a list for both heads, or ``dict(pi=…, vf=…)``; default [64, 64]),
        ``activation_fn`` (``torch.nn.Tanh``, the default, or ``torch.nn.ReLU``, or their names),
        ``log_std_init``.
    verbose : int
        0 silent; 1 prints every detection.
    drop_after_change : bool
        On a switch, drop what the old context's rollout received from the change-point estimate
        on (default True, the crate's rule 2).
    new_context : ``"copy"`` or ``"fresh"``
        How a new context's learner starts (default a copy of the current one, as MBCD).
    sees : ``"transition"``, ``"reward"`` or callable
        What the detector sees of each transition (see the module documentation).
    model : ``"ensemble"`` or ``"polynomial"``; degree : int
        Each context's partial model (default MBCD's ensemble; ``degree`` for the polynomial).
    detector : dict
        ``context_detect::DetectorParams`` fields, named the same (``threshold``, ``kappa``,
        ``min_samples``, …); unset ones take that crate's defaults for any stream, except
        ``threshold``, MBCD's 100, and ``min_samples``, 1000 (a model is trusted after 1000
        transitions of its context).
    ensemble : dict
        ``context_ensemble::EnsembleParams`` fields, for ``model="ensemble"``.
    told : callable, optional
        The oracle: ``told()`` returns the true context (an int below ``contexts``) before each
        step, and no detector runs.
    contexts : int
        How many contexts ``told`` names (default 2).
    **ppo
        The other ``microbot_rl::PpoParams`` fields, named the same: ``normalize_obs`` (False),
        ``anneal_lr`` (False here: each context's learner would anneal over its own updates),
        ``clip_value_loss``, ``adam_eps``, ``backend``. The crate's names of the settings above
        (``epochs``, ``minibatch_size``, ``clip_coef``, ``update_every``, ``actor_hidden``, …) are
        refused with SB3's.

    Every bad argument is refused by name (``TypeError`` for the wrong kind, ``ValueError`` out of
    range). The detections are kept in :attr:`detections` and logged on the ``"microbot_locomotion"``
    logger at INFO.
    """

    def __init__(
        self,
        policy="MlpPolicy",
        env=None,
        *,
        learning_rate=3e-4,
        n_steps=2048,
        batch_size=None,
        n_epochs=None,
        gamma=None,
        gae_lambda=None,
        clip_range=None,
        ent_coef=None,
        vf_coef=None,
        max_grad_norm=None,
        normalize_advantage=None,
        target_kl=None,
        policy_kwargs=None,
        seed=None,
        verbose=0,
        drop_after_change=True,
        new_context="copy",
        sees="transition",
        model="ensemble",
        degree=2,
        detector=None,
        ensemble=None,
        told=None,
        contexts=2,
        **ppo,
    ):
        if env is None:
            policy, env = "MlpPolicy", policy
        if policy != "MlpPolicy":
            raise ValueError(f"policy: only 'MlpPolicy' (Box observations and actions), got {policy!r}")
        _habits.refuse_renamed(ppo)
        obs_dim, act_dim = self._bind(env)
        self.seed = _habits.seed_of(seed)
        self.verbose = _checks.integer("verbose", verbose, 0, 2)
        if callable(clip_range):
            raise TypeError("clip_range: a number (a schedule of the clip range is not supported)")
        self._lr = _habits.schedule("learning_rate", learning_rate)
        ppo = {**ppo, "learning_rate": _checks.real("learning_rate", self._lr(1.0))}
        # Checked by SB3's names here; the compiled learner refuses what is out of its ranges.
        for crate, name, value in [("minibatch_size", "batch_size", batch_size), ("epochs", "n_epochs", n_epochs)]:
            if value is not None:
                ppo[crate] = _checks.integer(name, value, 1, 1 << 40)
        for crate, name, value in [
            ("gamma", "gamma", gamma), ("gae_lambda", "gae_lambda", gae_lambda), ("clip_coef", "clip_range", clip_range),
            ("ent_coef", "ent_coef", ent_coef), ("vf_coef", "vf_coef", vf_coef),
            ("max_grad_norm", "max_grad_norm", max_grad_norm), ("target_kl", "target_kl", target_kl),
        ]:
            if value is not None:
                ppo[crate] = _checks.real(name, value)
        if clip_range is not None and not ppo["clip_coef"] > 0:
            raise ValueError(f"clip_range: must be > 0, got {clip_range}")
        if normalize_advantage is not None:
            if not isinstance(normalize_advantage, (bool, np.bool_)):
                raise TypeError(f"normalize_advantage: expected True or False, got {normalize_advantage!r}")
            ppo["norm_adv"] = bool(normalize_advantage)
        if policy_kwargs is not None:
            if not isinstance(policy_kwargs, dict):
                raise TypeError(f"policy_kwargs: expected a dict, got {type(policy_kwargs).__name__}")
            actor, critic, act, log_std, _ = _habits.policy_kwargs(policy_kwargs)
            ppo.update(actor_hidden=actor, critic_hidden=critic, activation=act)
            if log_std is not None:
                ppo["init_log_std"] = log_std
        if new_context not in ("copy", "fresh"):
            raise ValueError(f"new_context: expected 'copy' or 'fresh', got {new_context!r}")
        if not isinstance(drop_after_change, (bool, np.bool_)):
            raise TypeError(f"drop_after_change: expected True or False, got {drop_after_change!r}")
        if told is not None and not callable(told):
            raise TypeError(f"told: expected a callable returning the context, got {type(told).__name__}")
        for name, value in [("detector", detector), ("ensemble", ensemble)]:
            if value is not None and not isinstance(value, dict):
                raise TypeError(f"{name}: expected a dict of settings, got {type(value).__name__}")
        ppo_params = {"anneal_lr": False, **_typed("ppo", _PPO_KINDS, ppo)}
        switching = {
            "update_every": _checks.integer("n_steps", n_steps, 2, 1 << 40),
            "drop_after_change": bool(drop_after_change),
            "new_context": new_context,
        }
        self._sees = sees
        self._told = told
        self.n_steps = switching["update_every"]
        spec = {"obs_dim": obs_dim, "act_dim": act_dim, "ppo": ppo_params, "switching": switching, "seed": self.seed}
        if told is None:
            inputs, outputs = self._sizes(sees, obs_dim, act_dim)
            if model == "polynomial":
                choice = {"kind": "polynomial", "degree": _checks.integer("degree", degree, 1, 8)}
            elif model == "ensemble":
                choice = {"kind": "ensemble"}
            else:
                raise ValueError(f"model: expected 'polynomial' or 'ensemble', got {model!r}")
            if ensemble and model != "ensemble":
                raise ValueError("ensemble: settings for model='ensemble', but model is " + repr(model))
            spec["detection"] = {
                "inputs": inputs,
                "outputs": outputs,
                "model": choice,
                "detector": {**_DETECTOR_DEFAULTS, **_typed("detector", _checks.DETECTOR_KINDS, detector or {})},
                "ensemble": _typed("ensemble", _ENSEMBLE_KINDS, ensemble or {}),
            }
        else:
            if detector:
                raise ValueError("detector: an oracle (told=…) runs no detector")
            spec["detection"] = None
            spec["contexts"] = _checks.integer("contexts", contexts, 1, 1 << 16)
        try:
            text = json.dumps(spec, allow_nan=False)
        except ValueError as e:
            raise ValueError(f"settings: every value must be finite ({e})") from None
        self._init(_core.Contextual(text))
        self._last_lr = self._lr(1.0)

    def _bind(self, env):
        """Take ``env`` (checked) as the agent's environment; returns its observation and action
        sizes."""
        self.env, self._env = env, _adapt(env)
        obs_dim = _box(self._env.observation_space, "observation")
        act_dim = _box(self._env.action_space, "action")
        space = self._env.action_space
        self._low = np.broadcast_to(np.asarray(space.low, np.float32).ravel(), (act_dim,)).copy()
        self._high = np.broadcast_to(np.asarray(space.high, np.float32).ravel(), (act_dim,)).copy()
        self._act_shape = space.shape
        self._n_obs, self._obs_shape = obs_dim, tuple(self._env.observation_space.shape)
        self._vec_env = None
        return obs_dim, act_dim

    def _init(self, core):
        self._core = core
        self.logger = _habits.logger(getattr(self, "verbose", 0))
        self._last_lr = None
        self._obs = None
        self._rng = np.random.default_rng(self.seed)
        self.num_timesteps = 0
        self.detections = []
        self.episode_returns = []
        self.episode_contexts = []
        self._ret = 0.0

    @staticmethod
    def _sizes(sees, obs_dim, act_dim):
        if sees == "transition":
            return obs_dim + act_dim, 1 + obs_dim
        if sees == "reward":
            return obs_dim + act_dim, 1
        if callable(sees):
            z, za = np.zeros(obs_dim, np.float32), np.zeros(act_dim, np.float32)
            x, y = ContextualPPO._call_sees(sees, z, za, 0.0, z)
            return x.size, y.size
        raise ValueError(f"sees: expected 'transition', 'reward' or a callable, got {sees!r}")

    @staticmethod
    def _call_sees(sees, obs, action, reward, next_obs):
        out = sees(obs, action, reward, next_obs)
        if not (isinstance(out, tuple) and len(out) == 2):
            raise TypeError(f"sees: must return a pair (x, y), got {type(out).__name__}")
        x = np.ascontiguousarray(out[0], dtype=np.float64).ravel()
        y = np.ascontiguousarray(out[1], dtype=np.float64).ravel()
        if x.size == 0 or y.size == 0:
            raise ValueError("sees: x and y need at least one value each")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ValueError("sees: returned a non-finite x or y")
        return x, y

    def _seen(self, obs, action, reward, next_obs):
        sees = self._sees
        if sees == "transition":
            x = np.concatenate([obs, action]).astype(np.float64)
            y = np.concatenate([[reward], next_obs.astype(np.float64) - obs]).astype(np.float64)
            return x, y
        if sees == "reward":
            return np.concatenate([obs, action]).astype(np.float64), np.array([reward], np.float64)
        return self._call_sees(sees, obs, action, reward, next_obs)

    def _step(self, env, told, obs, learn, deterministic):
        """One step of ``env`` from ``obs`` (a finite float32 row): be told the context (an
        oracle), act, step, feed the transition. Returns (reward, the episode ended, where the
        next step starts, event, context named, change_at, context that acted)."""
        if told is not None:
            k = _checks.integer("told()", told(), 0, self._core.announceable - 1)
            self._core.announce(k, obs.tobytes(), learn)
        raw = np.asarray(self._core.act(obs.tobytes(), deterministic), dtype=np.float32)
        action = np.clip(raw, self._low, self._high)
        nxt, reward, term, trunc, _, reset = env.step(action.reshape(self._act_shape))
        nxt = _checks.array("env.step: observation", nxt, obs.shape, np.float32, "observation values")
        ended = term or trunc
        if ended:
            reset = _checks.array("env.reset: observation", reset, obs.shape, np.float32, "observation values")
        else:
            reset = nxt
        reward = _checks.real("env.step: reward", float(reward))
        if told is None:
            x, y = self._seen(obs, action, reward, nxt)
            xb, yb = x.tobytes(), y.tobytes()
        else:
            xb = yb = b""
        nb = nxt.tobytes()
        event, to, change_at, _, acted = self._core.observe(
            nb, reward, term, trunc, nb if reset is nxt else reset.tobytes(), xb, yb, learn
        )
        return reward, ended, reset, event, to, change_at, acted

    def _record(self, event, to, change_at):
        d = {"step": self.num_timesteps, "event": event, "context": to, "change_at": change_at}
        self.detections.append(d)
        log.info("step %d: %s context %d (change estimated at detector step %d)", self.num_timesteps, event, to, change_at)
        if self.verbose:
            print(f"step {self.num_timesteps}: {event} context {to} (change estimated at detector step {change_at})")
        return d

    @staticmethod
    def _first_obs(env, seed):
        obs, _ = env.reset(seed=seed)
        n = _box(env.observation_space, "observation")
        return _checks.array("env.reset: observation", obs, (n,), np.float32, "observation values")

    def _obs_dim(self):
        return self._n_obs

    def _need_env(self):
        if self._env is None:
            raise ValueError("env: this agent was loaded without one; call set_env(env) first")

    def learn(self, total_timesteps, callback=None, log_interval=1, tb_log_name="ContextualPPO",
              reset_num_timesteps=False, progress_bar=False):
        """Learn for ``total_timesteps`` steps of the environment, continuing where the last call
        stopped (the first call resets the environment with the agent's seed; SB3's
        ``reset_num_timesteps=True`` restarts the step count, not the learners). ``callback`` is
        SB3's: a ``BaseCallback`` (``EvalCallback``, ``CheckpointCallback``, …), a list of them,
        or a function of ``(locals, globals)``; its ``locals`` hold the step's ``detection`` (a
        dict, or None), ``rewards``, ``dones`` and ``new_obs``, and an ``on_step`` returning False
        stops training. ``log_interval`` and ``tb_log_name`` are accepted for SB3's sake and
        unused. Returns the agent."""
        del log_interval, tb_log_name
        total = _checks.integer("total_timesteps", total_timesteps, 1, 1 << 62)
        self._need_env()
        if reset_num_timesteps:
            self.num_timesteps = 0
        cb = _habits.callback_of(callback)
        if self._obs is None:
            self._obs = self._first_obs(self._env, self.seed)
        bar = _Progress(total) if progress_bar else None
        obs = self._obs
        n_steps = self.n_steps
        if cb is not None:
            cb.init_callback(self)
            cb.on_training_start(locals(), globals())
            cb.on_rollout_start()
        for t in range(total):
            self._follow_schedule(1.0 - t / total)
            reward, ended, obs, event, to, change_at, acted = self._step(self._env, self._told, obs, True, False)
            self.num_timesteps += 1
            self._ret += reward
            if ended:
                self.episode_returns.append(self._ret)
                self.episode_contexts.append(acted)
                self._ret = 0.0
            d = self._record(event, to, change_at) if event != "none" else None
            if bar is not None:
                bar.tick(self._core.n_contexts)
            if cb is not None:
                cb.update_locals({"self": self, "detection": d, "rewards": np.array([reward]),
                                  "dones": np.array([ended]), "new_obs": obs[None], "infos": [{}]})
                if not cb.on_step():
                    break
                if self.num_timesteps % n_steps == 0:
                    cb.on_rollout_end()
                    cb.on_rollout_start()
        self._obs = obs
        if cb is not None:
            cb.on_rollout_end()
            cb.on_training_end()
        if bar is not None:
            bar.close()
        return self

    def _follow_schedule(self, progress_remaining):
        """Set the learners' step size from the learning-rate schedule, where it changed."""
        lr = self._lr(progress_remaining)
        if lr != self._last_lr:
            self._core.set_learning_rate(_checks.real("learning_rate", lr))
            self._last_lr = lr

    def get_env(self):
        """The training environment, as an SB3 ``VecEnv`` where SB3 is installed (what its
        callbacks read), else as given."""
        if self._vec_env is None and self.env is not None:
            try:
                from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv
            except ImportError:
                return self.env
            env = self.env
            self._vec_env = env if isinstance(env, VecEnv) else DummyVecEnv([lambda: env])
        return self._vec_env

    def set_env(self, env):
        """Train and deploy on ``env`` from now on (of the same spaces' sizes); it is reset at
        the next :meth:`learn`."""
        kept = (self.env, self._env, self._low, self._high, self._act_shape, self._n_obs, self._obs_shape)
        if self._bind(env) != (kept[5], kept[2].size):
            self.env, self._env, self._low, self._high, self._act_shape, self._n_obs, self._obs_shape = kept
            raise ValueError("env: its spaces differ in size from the agent's")
        self._obs = None

    def get_vec_normalize_env(self):
        """``None``: no ``VecNormalize`` (what SB3's callbacks ask)."""
        return None

    def deploy(self, env, steps, learn=False, deterministic=True, seed=None, told=None):
        """Run on ``env`` (another instance, e.g. a test schedule) for ``steps`` steps with the
        detector following and, with ``learn``, the learners learning; reset first with
        ``seed``. An oracle is told the context by ``told`` (the training one if not given).
        The training run's own environment and episode are left as they were. Returns a
        :class:`Deployment`."""
        steps = _checks.integer("steps", steps, 1, 1 << 40)
        if told is not None and (self._told is None or not callable(told)):
            raise TypeError("told: a callable, and only for an oracle (built with told=…)")
        told = told or self._told
        env = _adapt(env)
        if _box(env.observation_space, "observation") != self._obs_dim():
            raise ValueError("env: its observations differ in size from the training environment's")
        obs = self._first_obs(env, None if seed is None else _checks.integer("seed", seed))
        rewards, contexts, events = np.empty(steps), np.empty(steps, np.int64), np.full(steps, "none", dtype="<U6")
        detections, returns, ret = [], [], 0.0
        for t in range(steps):
            rewards[t], ended, obs, event, to, change_at, contexts[t] = self._step(env, told, obs, learn, deterministic)
            ret += rewards[t]
            if ended:
                returns.append(float(ret))
                ret = 0.0
            if event != "none":
                events[t] = event
                detections.append({"step": t, "event": event, "context": to, "change_at": change_at})
        return Deployment(rewards, contexts, events, detections, returns)

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        """The action at ``observation`` (one, or a batch of rows) by the current context's
        policy, clipped to the action space: ``(actions, None)``, as Stable-Baselines3 returns.
        Nothing is learned or detected (see :meth:`observe`)."""
        n_obs = self._obs_dim()
        try:
            a = np.asarray(observation, dtype=np.float32)
        except (TypeError, ValueError) as e:
            raise TypeError(f"observation: expected numbers ({e})") from None
        batch = a.shape != self._obs_shape
        if a.size % n_obs or a.size == 0:
            raise ValueError(f"observation: expected rows of {n_obs} values, got shape {a.shape}")
        rows = _checks.array("observation", a, (a.size // n_obs, n_obs), np.float32, "observation values")
        mean = np.asarray(self._core.mean_actions(rows.tobytes(), rows.shape[0]), np.float32).reshape(rows.shape[0], -1)
        if not deterministic:
            std = np.exp(np.asarray(self._core.log_std(), np.float32))
            mean = mean + std * self._rng.standard_normal(mean.shape).astype(np.float32)
        out = np.clip(mean, self._low, self._high)
        return (out.reshape((-1, *self._act_shape)) if batch else out.reshape(self._act_shape)), None

    def observe(self, obs, action, reward, next_obs, info=None):
        """Feed the detector one transition you stepped yourself (``action`` as the environment
        was given it; ``info`` is accepted, for the same call as a trained robot agent's, and
        unused); nothing learns. Returns ``(event, context, change_at)``: ``event`` is
        ``"none"``, ``"switch"`` or ``"new"``."""
        del info
        if self._told is not None:
            raise ValueError("observe: an oracle (told=…) runs no detector")
        n_obs, n_act = self._obs_dim(), self._low.size
        o = _checks.array("obs", obs, (n_obs,), np.float32, "observation values")
        a = _checks.array("action", action, (n_act,), np.float32, "action values")
        r = _checks.real("reward", reward)
        nxt = _checks.array("next_obs", next_obs, (n_obs,), np.float32, "observation values")
        x, y = self._seen(o, a, r, nxt)
        self._core.act(o.tobytes(), True)
        event, to, change_at, _, _ = self._core.observe(
            nxt.tobytes(), r, False, False, nxt.tobytes(), x.tobytes(), y.tobytes(), False
        )
        return event, to, change_at

    @property
    def context(self):
        """The context whose policy acts."""
        return self._core.context

    @property
    def n_contexts(self):
        """Contexts known (one learner each)."""
        return self._core.n_contexts

    @property
    def updates(self):
        """Learner updates done, per context."""
        return self._core.updates()

    def save(self, path):
        """Save the agent (learners, detector, counters, the spaces' bounds) to ``path``, written
        atomically: a zip archive holding ``contextual.json`` where ``path`` ends in ``.zip`` or
        has no suffix (``.zip`` is then added, as SB3 does), the JSON itself otherwise. A custom
        ``sees`` or ``told`` callable or a learning-rate schedule is not saved: pass it again to
        :meth:`load`."""
        _saved.save(self, path)

    @classmethod
    def load(cls, path, env=None, sees=None, told=None):
        """An agent saved by :meth:`save` (``path`` as given, or with ``.zip`` added), on ``env``
        (of the same spaces' sizes) or on none: :meth:`predict` and :meth:`observe` work
        without one, :meth:`learn` after :meth:`set_env`. ``sees`` and ``told`` must be given
        again if they were callables. The environment is reset at the next :meth:`learn`."""
        return _saved.load(cls, path, env, sees, told)
