#!/usr/bin/env python3
"""How fast the Python door steps, against what a Python user would write instead.

    python crates/microbot-py/bench/speed.py [--seconds S]

Side by side in one process, one thread:

* the reference: the same robot in pure numpy, as a Python user would write it — the viscous
  step by RK4 on the Oseen mobility (G_ii = 1/(6πR), G_ij = 1/(4π|x_i − x_j|), force-free:
  v = −1ᵀG⁻¹b / 1ᵀG⁻¹1), four RK4 substeps of Δt/4 per step, the same rate clipping, reward the
  centroid displacement; its agreement with microbot's step is printed (RK4 truncation error);
* `microbot_locomotion.RobotEnv` in the viscous fluid (Gymnasium API, one step per call);
* `microbot_locomotion.RobotVectorEnv` with 64 robots, random actions drawn by numpy each step.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import microbot_locomotion as mbl

R, LMIN, LMAX, DT = 0.1, 0.6, 1.0, 0.1


class NumpyRobot:
    """The three-sphere swimmer in the 1D Oseen fluid, in numpy."""

    def __init__(self, seed=0):
        self.rng = np.random.default_rng(seed)

    def reset(self):
        self.x = np.cumsum(np.concatenate([[0.0], self.rng.uniform(LMIN, LMAX, 2)]))
        self.t = 0
        return np.diff(self.x).astype(np.float32)

    @staticmethod
    def velocity(x, b):
        d = np.abs(x[:, None] - x[None, :])
        np.fill_diagonal(d, 1.0)
        g = 1.0 / (4 * np.pi * d)
        np.fill_diagonal(g, 1.0 / (6 * np.pi * R))
        k1 = np.linalg.solve(g, np.ones(3))
        kb = np.linalg.solve(g, b)
        return -kb.sum() / k1.sum()

    def step(self, action):
        L = np.diff(self.x)
        a = np.clip(np.asarray(action, dtype=np.float64), -1, 1)
        a = (np.clip(L + a * DT, LMIN, LMAX) - L) / DT
        b = np.concatenate([[0.0], np.cumsum(a)])
        x1, h = self.x[0], DT / 4
        for k in range(4):
            t0 = k * h

            def f(t, x1):
                return self.velocity(x1 + np.concatenate([[0.0], np.cumsum(L + a * t)]), b)

            k1 = f(t0, x1)
            k2 = f(t0 + h / 2, x1 + h / 2 * k1)
            k3 = f(t0 + h / 2, x1 + h / 2 * k2)
            k4 = f(t0 + h, x1 + h * k3)
            x1 = x1 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        new = x1 + np.concatenate([[0.0], np.cumsum(L + a * DT)])
        reward = new.mean() - self.x.mean()
        self.x = new
        self.t += 1
        return np.diff(self.x).astype(np.float32), reward, False, self.t >= 100, {}


def rate(fn, seconds):
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        fn()
        n += 1
    return n / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (4096, 2)).astype(np.float32)

    # Agreement: the same start and rates in both.
    env = mbl.RobotEnv(medium="viscous")
    env.reset(seed=0)
    ref = NumpyRobot()
    ref.reset()
    ref.x = np.cumsum(np.concatenate([[0.0], env.unwrapped._core.arm_lengths()[0]]))
    err = 0.0
    for a in actions[:100]:
        r1 = env.step(a)[1]
        r2 = ref.step(a)[1]
        err = max(err, abs(r1 - r2))

    def stepper(e, reset):
        state = {"i": 0}

        def step():
            i = state["i"] = (state["i"] + 1) % len(actions)
            if e.step(actions[i])[3]:
                reset()

        return step

    ref.reset()
    numpy_rate = rate(stepper(ref, ref.reset), args.seconds)
    env.reset(seed=1)
    single_rate = rate(stepper(env, env.reset), args.seconds)

    venv = mbl.RobotVectorEnv(num_envs=64, medium="viscous")
    venv.reset(seed=2)

    def vstep():
        venv.step(rng.uniform(-1, 1, (64, 2)).astype(np.float32))

    vector_rate = 64 * rate(vstep, args.seconds)
    print(f"numpy reference (RK4, 4 substeps): {numpy_rate:12.0f} steps/s   (max |Δ reward| vs microbot over 100 steps: {err:.1e})")
    print(f"mbl.RobotEnv:                 {single_rate:12.0f} steps/s   ({single_rate / numpy_rate:.1f}× numpy)")
    print(f"mbl.RobotVectorEnv, 64 envs:  {vector_rate:12.0f} env-steps/s")


if __name__ == "__main__":
    main()
