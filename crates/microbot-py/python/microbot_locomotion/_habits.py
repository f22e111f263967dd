"""What a Stable-Baselines3 user types, read for the learners of this package: ``policy_kwargs``
(``net_arch``, ``activation_fn``, ``log_std_init``), a seed that may be ``None``, a learning
rate that may be a schedule, and SB3's callbacks (``BaseCallback`` subclasses, a list of them, or
a function of ``(locals, globals)``) driven through their life cycle by a learner that is not an
SB3 algorithm. SB3 itself is imported only when a callback needs it."""

from __future__ import annotations

import numpy as np

from . import _checks

# The learners' old keyword names, refused with the SB3 name to use instead.
RENAMED = {
    "epochs": "n_epochs",
    "minibatch_size": "batch_size",
    "clip_coef": "clip_range",
    "update_every": "n_steps",
    "norm_adv": "normalize_advantage",
    "actor_hidden": "policy_kwargs=dict(net_arch=dict(pi=[...]))",
    "critic_hidden": "policy_kwargs=dict(net_arch=dict(vf=[...]))",
    "activation": "policy_kwargs=dict(activation_fn=torch.nn.Tanh)",
    "init_log_std": "policy_kwargs=dict(log_std_init=...)",
}


def refuse_renamed(kwargs):
    """A ``TypeError`` naming the SB3 spelling of the first old keyword in ``kwargs``."""
    for old, new in RENAMED.items():
        if old in kwargs:
            raise TypeError(f"{old}: renamed to {new}, as Stable-Baselines3 spells it")


def heads(net_arch):
    """``net_arch`` (a list for both heads, or ``dict(pi=…, vf=…)``) as the actor's and the
    critic's hidden sizes (default ``[64, 64]`` each)."""
    if net_arch is None:
        return [64, 64], [64, 64]
    def sizes(key, v):
        label = f"policy_kwargs['net_arch']{key}"
        if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
            raise TypeError(f"{label}: expected a list of layer widths, got {v!r}")
        return [_checks.integer(f"{label}[{i}]", w, 1, 1 << 20) for i, w in enumerate(v)]

    if isinstance(net_arch, dict):
        unknown = sorted(set(net_arch) - {"pi", "vf"})
        if unknown:
            raise ValueError(f"policy_kwargs['net_arch']: unknown key {unknown[0]!r} (known: pi, vf)")
        return sizes("['pi']", net_arch.get("pi", [64, 64])), sizes("['vf']", net_arch.get("vf", [64, 64]))
    both = sizes("", net_arch)
    return both, list(both)


def activation(fn):
    """``activation_fn`` — ``torch.nn.Tanh``/``torch.nn.ReLU`` (the class or an instance) or the
    strings ``"tanh"``/``"relu"`` — as the learners' name."""
    name = fn if isinstance(fn, str) else getattr(fn, "__name__", type(fn).__name__)
    name = name.lower()
    if name not in ("tanh", "relu"):
        raise ValueError(f"policy_kwargs['activation_fn']: expected torch.nn.Tanh or torch.nn.ReLU, got {fn!r}")
    return name


def policy_kwargs(kwargs, extra=()):
    """``policy_kwargs`` checked: ``(actor_hidden, critic_hidden, activation, log_std_init, rest)``
    where ``rest`` holds the keys of ``extra`` the caller reads itself; an unknown key is refused
    with the known ones."""
    kwargs = dict(kwargs or {})
    known = {"net_arch", "activation_fn", "log_std_init", "ortho_init", *extra}
    unknown = sorted(set(kwargs) - known)
    if unknown:
        raise ValueError(f"policy_kwargs: unknown key {unknown[0]!r} (known: {', '.join(sorted(known))})")
    if kwargs.get("ortho_init", True) is not True:
        raise ValueError("policy_kwargs['ortho_init']: only True (the learners initialise orthogonally, as SB3)")
    actor, critic = heads(kwargs.get("net_arch"))
    act = activation(kwargs.get("activation_fn", "tanh"))
    log_std = kwargs.get("log_std_init")
    log_std = None if log_std is None else _checks.real("policy_kwargs['log_std_init']", log_std)
    rest = {k: kwargs[k] for k in extra if k in kwargs}
    return actor, critic, act, log_std, rest


def seed_of(seed):
    """``seed`` checked, or for ``None`` one drawn from the operating system's entropy (kept, so
    that the run can be repeated with it)."""
    if seed is None:
        return int(np.random.SeedSequence().entropy % (2**63 - 1))
    return _checks.integer("seed", seed, 0, 2**63 - 1)


def schedule(name, value):
    """``value`` as a function of SB3's ``progress_remaining`` (1 at the start of ``learn``, 0 at
    its end): a constant for a number, the callable itself for a schedule."""
    if callable(value):
        return value
    v = _checks.real(name, value)
    return lambda _progress: v


class _Function:
    """A function of ``(locals, globals)`` as a callback (SB3's ``ConvertCallback``): returning
    ``False`` stops training."""

    def __init__(self, fn):
        self.fn = fn

    def init_callback(self, model):
        self.model = model

    def on_training_start(self, locals_, globals_):
        pass

    def on_rollout_start(self):
        pass

    def update_locals(self, locals_):
        self.locals = locals_

    def on_step(self):
        out = self.fn(self.locals, {})
        return out is None or bool(out)

    def on_rollout_end(self):
        pass

    def on_training_end(self):
        pass


def callback_of(callback):
    """SB3's rules for ``learn(callback=…)``: ``None``, a ``BaseCallback``, a list of them (a
    ``CallbackList``) or a function of ``(locals, globals)``."""
    if callback is None:
        return None
    if isinstance(callback, list):
        from stable_baselines3.common.callbacks import CallbackList

        return CallbackList(callback)
    if hasattr(callback, "init_callback") and hasattr(callback, "on_step"):
        return callback
    if callable(callback):
        return _Function(callback)
    raise TypeError(f"callback: expected a BaseCallback, a list of them or a function, got {type(callback).__name__}")


def logger(verbose):
    """An SB3 ``Logger`` printing to stdout when ``verbose`` (what callbacks record into), or
    ``None`` without SB3."""
    try:
        from stable_baselines3.common.logger import HumanOutputFormat, Logger
    except ImportError:
        return None
    import sys

    return Logger(folder=None, output_formats=[HumanOutputFormat(sys.stdout)] if verbose else [])
