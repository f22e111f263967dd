"""Recurrent PPO — ``microbot_rl``'s GRU learner — on any Gymnasium environment with Box spaces,
with sb3-contrib ``RecurrentPPO``'s names and habits.

A GRU reads the observations one step at a time and the PPO heads read its state, so the policy
can act on what it saw before (a pendulum without its velocity, a task whose rules change
unannounced). Training runs entirely in Rust: the learner's own rollout loop calls the
environment's ``step`` once per lockstep step of all its copies, stores the rollout as sequences
and back-propagates through time (docs/ppo.md, *Recurrent PPO*).

>>> import gymnasium as gym
>>> import microbot_locomotion as mbl
>>> model = mbl.RecurrentPPO(gym.make("Pendulum-v1"), n_steps=32, batch_size=32, seed=1)
>>> model = model.learn(64)
>>> action, state = model.predict(gym.make("Pendulum-v1").reset(seed=0)[0], deterministic=True)
>>> action.shape, state.shape
((1,), (1, 128))
"""

from __future__ import annotations

import json
import os
import sys
import time

import gymnasium as gym
import numpy as np

from . import _checks, _core
from ._adapters import _box


class _Lockstep:
    """A Gymnasium vector environment (same-step autoreset) in the byte protocol of
    ``microbot_locomotion._core.Recurrent``: ``reset()`` and ``step(actions)`` answering with float32
    observations, float32 rewards, uint8 flags and the ended episodes' final observations."""

    def __init__(self, env, seed):
        if isinstance(env, gym.vector.VectorEnv):
            mode = env.metadata.get("autoreset_mode", gym.vector.AutoresetMode.NEXT_STEP)
            if mode != gym.vector.AutoresetMode.SAME_STEP:
                raise ValueError(
                    f"env: a vector environment must reset in the same step (autoreset_mode=SAME_STEP), got {mode}: "
                    "make it with gym.make_vec(..., vector_kwargs={'autoreset_mode': gym.vector.AutoresetMode.SAME_STEP})"
                )
            self.venv = env
            obs_space, act_space = env.single_observation_space, env.single_action_space
        elif isinstance(env, gym.Env):
            self.venv = gym.vector.SyncVectorEnv([lambda: env], autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
            obs_space, act_space = env.observation_space, env.action_space
        else:
            raise TypeError(f"env: expected a gymnasium.Env or a gymnasium.vector.VectorEnv, got {type(env).__name__}")
        self.obs_dim, self.act_dim = _box(obs_space, "observation"), _box(act_space, "action")
        self.observation_space, self.action_space = obs_space, act_space
        self.low = np.broadcast_to(act_space.low, act_space.shape).reshape(-1).astype(np.float32)
        self.high = np.broadcast_to(act_space.high, act_space.shape).reshape(-1).astype(np.float32)
        self.n, self.seed = self.venv.num_envs, seed

    def _flat(self, obs):
        return np.asarray(obs, dtype=np.float32).reshape(self.n, self.obs_dim)

    def reset(self):
        obs, _ = self.venv.reset(seed=self.seed)
        self.seed = None  # a later reset continues the environments' streams
        return self._flat(obs).tobytes()

    def step(self, actions):
        a = np.frombuffer(actions, dtype=np.float32).reshape(self.n, self.act_dim)
        a = np.clip(a, self.low, self.high).reshape((self.n, *self.action_space.shape))
        obs, reward, terminated, truncated, info = self.venv.step(a)
        obs = self._flat(obs)
        final = obs.copy()
        ended = np.logical_or(terminated, truncated)
        if ended.any():
            for i in np.flatnonzero(ended):
                final[i] = np.asarray(info["final_obs"][i], dtype=np.float32).reshape(-1)
        return (
            obs.tobytes(),
            np.asarray(reward, dtype=np.float32).tobytes(),
            np.asarray(terminated, dtype=np.uint8).tobytes(),
            np.asarray(truncated, dtype=np.uint8).tobytes(),
            final.tobytes(),
        )


def _heads(net_arch):
    if net_arch is None:
        return [64, 64], [64, 64]
    if isinstance(net_arch, dict):
        return list(net_arch.get("pi", [64, 64])), list(net_arch.get("vf", [64, 64]))
    return list(net_arch), list(net_arch)


class RecurrentPPO:
    """PPO with a GRU torso (``microbot_rl::recurrent``), sb3-contrib ``RecurrentPPO``'s API.

    Parameters
    ----------
    env : gymnasium.Env or gymnasium.vector.VectorEnv
        Box observation and action spaces; a vector environment must use same-step autoreset.
        Actions are clipped to the action space's bounds (the log-probabilities are of the
        unclipped sample, as in SB3).
    n_steps, batch_size, n_epochs : int
        Steps per environment per rollout (128), steps per minibatch (128: ``batch_size //
        bptt_len`` sequences), passes per update (10).
    learning_rate, gamma, gae_lambda, clip_range, ent_coef, vf_coef, max_grad_norm
        As in SB3 (3e-4 constant, 0.99, 0.95, 0.2, 0.0, 0.5, 0.5).
    normalize_advantage : bool
        Per minibatch (True).
    target_kl : float, optional
        Stop an update's epochs once the approximate KL exceeds it.
    policy_kwargs : dict, optional
        ``gru_hidden_size`` (64), ``net_arch`` (heads above the GRU: a list for both or
        ``dict(pi=[…], vf=[…])``, default 64-64), ``shared_gru`` (False: the critic has its own
        GRU, as sb3-contrib's ``enable_critic_lstm``), ``activation_fn`` (``"tanh"`` or
        ``"relu"``), ``log_std_init`` (0.0), ``bptt_len`` (32: back-propagation through time is
        truncated at sequences of this many steps).
    seed : int
        Seeds the learner and the first ``env.reset``: the same seed gives the same run.
    verbose : int
        1 prints each update's mean episode return.

    A bad value is refused naming it (``ValueError``).
    """

    def __init__(
        self,
        env,
        *,
        n_steps=128,
        batch_size=128,
        n_epochs=10,
        learning_rate=3e-4,
        gamma=0.99,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.0,
        vf_coef=0.5,
        max_grad_norm=0.5,
        normalize_advantage=True,
        target_kl=None,
        policy_kwargs=None,
        seed=0,
        verbose=0,
    ):
        self.seed = _checks.integer("seed", seed)
        self.n_steps = _checks.integer("n_steps", n_steps, lo=1)
        batch_size = _checks.integer("batch_size", batch_size, lo=1)
        n_epochs = _checks.integer("n_epochs", n_epochs, lo=1)
        learning_rate, gamma, gae_lambda, clip_range, ent_coef, vf_coef, max_grad_norm = (
            _checks.real(name, v)
            for name, v in [
                ("learning_rate", learning_rate), ("gamma", gamma), ("gae_lambda", gae_lambda),
                ("clip_range", clip_range), ("ent_coef", ent_coef), ("vf_coef", vf_coef),
                ("max_grad_norm", max_grad_norm),
            ]
        )
        target_kl = None if target_kl is None else _checks.real("target_kl", target_kl)
        kwargs = dict(policy_kwargs or {})
        known = {"gru_hidden_size", "net_arch", "shared_gru", "activation_fn", "log_std_init", "bptt_len"}
        unknown = sorted(set(kwargs) - known)
        if unknown:
            raise ValueError(f"policy_kwargs: unknown key {unknown[0]!r} (known: {', '.join(sorted(known))})")
        actor_hidden, critic_hidden = _heads(kwargs.get("net_arch"))
        self.params = dict(
            ppo=dict(
                actor_hidden=actor_hidden,
                critic_hidden=critic_hidden,
                activation=kwargs.get("activation_fn", "tanh"),
                learning_rate=learning_rate,
                anneal_lr=False,
                gamma=gamma,
                gae_lambda=gae_lambda,
                epochs=n_epochs,
                minibatch_size=batch_size,
                clip_coef=clip_range,
                vf_coef=vf_coef,
                ent_coef=ent_coef,
                max_grad_norm=max_grad_norm,
                norm_adv=bool(normalize_advantage),
                target_kl=target_kl,
                init_log_std=kwargs.get("log_std_init", 0.0),
                seed=self.seed,
            ),
            gru_hidden=_checks.integer("policy_kwargs: gru_hidden_size", kwargs.get("gru_hidden_size", 64), lo=1),
            bptt_len=_checks.integer("policy_kwargs: bptt_len", kwargs.get("bptt_len", 32), lo=1),
            shared_torso=bool(kwargs.get("shared_gru", False)),
        )
        self.verbose = verbose
        self.env = None
        self._core = None
        if env is not None:
            self._bind(env)
            self._core = _core.Recurrent(json.dumps(self.params), self._env.obs_dim, self._env.act_dim, self._env.n)
        self.episode_returns = []

    def _bind(self, env):
        self._env = _Lockstep(env, self.seed)
        self.env = env
        self.observation_space, self.action_space = self._env.observation_space, self._env.action_space

    @property
    def num_timesteps(self):
        """Environment steps collected so far (all copies)."""
        return self._core.env_steps

    def learn(self, total_timesteps, progress_bar=False):
        """Train for at least ``total_timesteps`` environment steps (whole rollouts of
        ``n_steps × num_envs``); returns ``self``."""
        total = _checks.integer("total_timesteps", total_timesteps, lo=1)
        per = self.n_steps * self._env.n
        rollouts = -(-total // per)
        start = time.monotonic()
        for k in range(rollouts):
            returns, _stats = self._core.learn_rollout(self._env, self.n_steps)
            self.episode_returns.extend(returns)
            if progress_bar:
                rate = (k + 1) * per / max(time.monotonic() - start, 1e-9)
                sys.stderr.write(f"\r{(k + 1) * per}/{rollouts * per} steps, {rate:,.0f} steps/s")
            if self.verbose and returns:
                print(f"steps {self.num_timesteps}: mean episode return {np.mean(returns):.4g}")
        if progress_bar:
            sys.stderr.write("\n")
        return self

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        """sb3-contrib's ``predict``: actions for one observation or a batch, from the hidden
        ``state`` (``None``: zeros) that ``episode_start`` (bools, one per row) resets; returns
        ``(actions, state)``, the actions clipped to the action space."""
        obs = np.asarray(observation, dtype=np.float32)
        single = obs.reshape(-1).size == self._env.obs_dim and obs.ndim <= len(self.observation_space.shape)
        rows = obs.reshape(1 if single else -1, self._env.obs_dim)
        n = rows.shape[0]
        starts = [False] * n if episode_start is None else [bool(s) for s in np.asarray(episode_start).reshape(-1)]
        if len(starts) != n:
            raise ValueError(f"episode_start: expected {n} flags, got {len(starts)}")
        if state is None:
            state_bytes = self._core.zero_state(n)
        else:
            state_bytes = np.asarray(state, dtype=np.float32).tobytes()
        actions, new_state = self._core.act(rows.tobytes(), state_bytes, starts, bool(deterministic))
        a = np.clip(np.asarray(actions, dtype=np.float32).reshape(n, -1), self._env.low, self._env.high)
        a = a.reshape((n, *self.action_space.shape))
        new_state = np.frombuffer(new_state, dtype=np.float32).reshape(n, -1).copy()
        return (a[0] if single else a), new_state

    def save(self, path):
        """Write the whole learner (weights, optimiser, stream, open episodes) as one JSON file,
        atomically."""
        path = os.fspath(path)
        tmp = f"{path}.tmp{os.getpid()}"
        with open(tmp, "w") as f:
            json.dump({"format": "microbot RecurrentPPO v1", "params": self.params, "n_steps": self.n_steps,
                       "core": self._core.to_json()}, f)
        os.replace(tmp, path)

    @classmethod
    def load(cls, path, env=None):
        """A learner saved by :meth:`save`; ``env`` (optional) to go on learning or to predict
        with its spaces."""
        with open(os.fspath(path)) as f:
            saved = json.load(f)
        if saved.get("format") != "microbot RecurrentPPO v1":
            raise ValueError(f"{path}: not a microbot RecurrentPPO file")
        self = cls.__new__(cls)
        self.params, self.n_steps, self.verbose, self.episode_returns = saved["params"], saved["n_steps"], 0, []
        self.seed = self.params["ppo"]["seed"]
        if env is None:
            raise ValueError("env: load needs the environment (its spaces clip and shape the actions)")
        self._bind(env)
        self._core = _core.Recurrent.from_json(saved["core"], self._env.n)
        return self
