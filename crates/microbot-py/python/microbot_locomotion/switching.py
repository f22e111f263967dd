"""A non-stationary environment made from any Gymnasium environment, its change never announced."""

from __future__ import annotations

import gymnasium as gym

from . import _checks


class Switching(gym.Wrapper):
    """Every ``every`` steps of the environment's life (across episodes), set
    ``env.unwrapped.<attribute>`` to the next of ``values`` (cycling), without telling the agent:
    nothing in the observation or ``info`` changes. :attr:`context` is the index of the value in
    force — for an oracle's ``told``, and for measuring detection delays (:attr:`switches` lists
    the steps at which the value changed)."""

    def __init__(self, env, attribute, values, every):
        super().__init__(env)
        if not isinstance(attribute, str) or not hasattr(env.unwrapped, attribute):
            raise ValueError(f"attribute: the environment has no attribute {attribute!r}")
        values = list(values)
        if len(values) < 1:
            raise ValueError("values: at least one value")
        self.attribute, self.values = attribute, values
        self.every = _checks.integer("every", every, 1)
        self.steps, self.context, self.switches = 0, 0, []
        setattr(env.unwrapped, attribute, values[0])

    def step(self, action):
        out = self.env.step(action)
        self.steps += 1
        if self.steps % self.every == 0:
            self.context = (self.context + 1) % len(self.values)
            setattr(self.env.unwrapped, self.attribute, self.values[self.context])
            self.switches.append(self.steps)
        return out
