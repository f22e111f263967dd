"""Every public call of the package refuses bad input by name, as the ``microbot`` program does
(its ``hostile`` suite): a ``TypeError`` for a value of the wrong kind, a ``ValueError`` for one
out of range, of the wrong shape or not finite, and the message names the argument and says what
was expected. Nothing is accepted silently: a NaN action used to step the robot as if nothing
had happened (reward 0), so a diverged learner would go unnoticed."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

import microbot_locomotion as mbl

ROOT = Path(__file__).resolve().parents[3]
NAN, INF = float("nan"), float("inf")


def env():
    e = mbl.RobotEnv()
    e.reset(seed=0)
    return e


def venv():
    v = mbl.RobotVectorEnv(3)
    v.reset(seed=0)
    return v


def detector(**kw):
    return mbl.Detector(**kw)


def corrupt_pickle():
    text = pickle.dumps(mbl.Detector())
    # The saved state is JSON inside the pickle: misspell one of its keys (same length, so the
    # pickle itself stays well-formed).
    assert b'"spec"' in text
    return pickle.loads(text.replace(b'"spec"', b'"spek"'))


# (what is called, the exception, words the message must hold)
CASES = [
    # RobotEnv / RobotVectorEnv construction
    (lambda: mbl.RobotEnv(medium="honey"), ValueError, ["medium", "viscous"]),
    (lambda: mbl.RobotEnv(medium=3), TypeError, ["medium", "str"]),
    (lambda: mbl.RobotEnv(kt=NAN), ValueError, ["kt", "finite"]),
    (lambda: mbl.RobotEnv(kt=-1.0), ValueError, ["kt"]),
    (lambda: mbl.RobotEnv(kt="hot"), TypeError, ["kt", "number"]),
    (lambda: mbl.RobotEnv(spheres=-1), ValueError, ["spheres", "-1"]),
    (lambda: mbl.RobotEnv(spheres=2.5), TypeError, ["spheres", "integer"]),
    (lambda: mbl.RobotEnv(spheres=1), ValueError, ["spheres"]),
    (lambda: mbl.RobotEnv(schedule=[("viscous", -5)]), ValueError, ["schedule", "viscous", "-5"]),
    (lambda: mbl.RobotEnv(schedule=[("viscous", 0)]), ValueError, ["schedule"]),
    (lambda: mbl.RobotEnv(schedule=[("viscous",)]), TypeError, ["schedule", "segment 0"]),
    (lambda: mbl.RobotEnv(schedule="viscous"), TypeError, ["schedule", "pairs"]),
    (lambda: mbl.RobotEnv(schedule=[]), ValueError, ["schedule"]),
    (lambda: mbl.RobotEnv(medium="viscous", schedule=[("viscous", 5)]), ValueError, ["medium, schedule"]),
    (lambda: mbl.RobotEnv(test="fig9"), ValueError, ["test", "fig4a"]),
    (lambda: mbl.RobotEnv(test="fig4a", medium="viscous"), ValueError, ["test"]),
    (lambda: mbl.RobotEnv(config="/no/such.toml"), ValueError, ["config", "/no/such.toml"]),
    (lambda: mbl.RobotEnv(config=7), TypeError, ["config", "path"]),
    (lambda: mbl.RobotVectorEnv(-2), ValueError, ["num_envs", "-2"]),
    (lambda: mbl.RobotVectorEnv(0), ValueError, ["num_envs"]),
    (lambda: mbl.RobotVectorEnv(2**64), ValueError, ["num_envs"]),
    (lambda: mbl.RobotVectorEnv("4"), TypeError, ["num_envs", "integer"]),
    # reset and step
    (lambda: env().reset(seed=-1), ValueError, ["seed", "-1"]),
    (lambda: env().reset(seed=2**64), ValueError, ["seed"]),
    (lambda: env().reset(seed=1.5), TypeError, ["seed", "integer"]),
    (lambda: venv().reset(seed=-3), ValueError, ["seed"]),
    (lambda: env().step([NAN, 0.0]), ValueError, ["action", "finite"]),
    (lambda: env().step([INF, 0.0]), ValueError, ["action", "finite"]),
    (lambda: env().step([0.0, 0.0, 0.0]), ValueError, ["action", "shape (2,)", "(3,)"]),
    (lambda: env().step("left"), TypeError, ["action", "numbers"]),
    (lambda: venv().step(np.full((3, 2), NAN)), ValueError, ["actions", "finite", "6 of 6"]),
    (lambda: venv().step(np.zeros((2, 2))), ValueError, ["actions", "shape (3, 2)", "(2, 2)"]),
    # Detector
    (lambda: detector(kappa=NAN), ValueError, ["kappa", "finite"]),
    (lambda: detector(threshold=INF), ValueError, ["threshold", "finite"]),
    (lambda: detector(kappa=-1.0), ValueError, ["kappa"]),
    (lambda: detector(threshhold=3.0), ValueError, ["threshhold"]),
    (lambda: detector(kappa="two"), TypeError, ["kappa", "number"]),
    (lambda: detector(min_samples=-5), ValueError, ["min_samples", "-5"]),
    (lambda: detector(min_samples=2.5), TypeError, ["min_samples", "integer"]),
    (lambda: detector(standardise="yes"), TypeError, ["standardise", "True or False"]),
    (lambda: detector(likelihood_on=[-1]), ValueError, ["likelihood_on[0]", "-1"]),
    (lambda: detector(inputs=-1), ValueError, ["inputs", "-1"]),
    (lambda: detector(outputs=0), ValueError, ["outputs"]),
    (lambda: detector(inputs=2, degree=9), ValueError, ["degree", "9"]),
    (lambda: detector(inputs=2, degree=1.5), TypeError, ["degree", "integer"]),
    (lambda: detector(likelihood_on=object()), TypeError, ["likelihood_on", "list"]),
    (lambda: detector().run(np.zeros((10, 2)), np.zeros(10)), ValueError, ["X", "inputs=0", "X=None"]),
    (lambda: detector(inputs=2).run(np.zeros((10, 3)), np.zeros(10)), ValueError, ["X", "(n, 2)", "(10, 3)"]),
    (lambda: detector(inputs=2).run(np.zeros((9, 2)), np.zeros(10)), ValueError, ["X", "9 rows", "10"]),
    (lambda: detector(inputs=2).run(None, np.zeros(10)), ValueError, ["X", "None"]),
    (lambda: detector().run(None, np.zeros((10, 2))), ValueError, ["Y", "(n, 1)", "(10, 2)"]),
    (lambda: detector().run(None, [0.0, NAN]), ValueError, ["Y", "finite"]),
    (lambda: detector().run(None, ["a", "b"]), TypeError, ["Y", "numbers"]),
    (lambda: detector().observe([1.0], [0.0]), ValueError, ["x", "inputs=0"]),
    (lambda: detector(inputs=1).observe(None, [0.0]), ValueError, ["x", "shape (1,)", "None"]),
    (lambda: detector(inputs=1).observe([1.0], [NAN]), ValueError, ["y", "finite"]),
    (lambda: detector(inputs=1).observe([1.0, 2.0], [0.0]), ValueError, ["x", "shape (1,)", "(2,)"]),
    (lambda: mbl.Detector._restore("{not json"), ValueError, ["state", "not a saved detector"]),
    (lambda: mbl.Detector._restore(b"{}"), TypeError, ["state"]),
    (corrupt_pickle, ValueError, ["state"]),
    # Trained agents
    (lambda: mbl.load_agent(ROOT / "no/such/run", "cd-s0"), ValueError, ["run_dir"]),
    (lambda: mbl.load_agent(3, "cd-s0"), TypeError, ["run_dir", "path"]),
    (lambda: mbl.load_agent(ROOT, 0), TypeError, ["job", "cd-s0"]),
]


@pytest.mark.parametrize("call,error,words", CASES, ids=[f"case{i}" for i in range(len(CASES))])
def test_a_bad_call_is_refused_by_name(call, error, words):
    with pytest.raises(error) as caught:
        call()
    message = str(caught.value)
    for word in words:
        assert word in message, f"{message!r} lacks {word!r}"


def test_the_table_is_large_enough():
    assert len(CASES) >= 40


def test_an_agent_refuses_non_finite_and_misshapen_input(tiny_run):
    agent = mbl.load_agent(tiny_run, "cd-s0")
    e = mbl.RobotEnv(config=tiny_run / "config.toml")
    obs, _ = e.reset(seed=0)
    a = agent.act(obs)
    _, r, _, _, info = e.step(a)
    for call, error, words in [
        (lambda: agent.act([NAN, 0.8]), ValueError, ["obs", "finite"]),
        (lambda: agent.act([0.8, 0.8, 0.8]), ValueError, ["obs", "2"]),
        (lambda: agent.act("long"), TypeError, ["obs", "numbers"]),
        (lambda: agent.observe(obs, [NAN, 0.0], r, info), ValueError, ["action", "finite"]),
        (lambda: agent.observe(obs, a, NAN, info), ValueError, ["reward", "finite"]),
        (lambda: agent.observe(obs, a, r, None), ValueError, ["info"]),
        (lambda: agent.observe(obs, a, r, {"model_input": [NAN] * 4}), ValueError, ["model_input", "finite"]),
        (lambda: mbl.load_agent(tiny_run, "cd-s9"), ValueError, ["job"]),
    ]:
        with pytest.raises(error) as caught:
            call()
        assert all(w in str(caught.value) for w in words), (str(caught.value), words)


@pytest.mark.parametrize(
    "medium, error, named",
    [
        ({"kind": "viscoelastic", "beta": 1.5, "relaxation_time": 1.0}, ValueError, "beta"),
        ({"kind": "viscoelastic", "beta": 0.5, "relaxation_time": -1.0}, ValueError, "relaxation_time"),
        ({"kind": "viscoelastic", "beta": float("nan"), "relaxation_time": 1.0}, ValueError, "beta"),
        ({"kind": "viscoelastic", "beta": 0.5}, ValueError, "relaxation_time"),
        ({"kind": "friction", "flow": {"kind": "constant", "speed": 0.1}}, ValueError, "flow"),
        ({"kind": "viscous", "flow": {"kind": "constant", "speed": float("inf")}}, ValueError, "speed"),
        ({"kind": "viscous", "flow": {"kind": "eddy"}}, ValueError, "eddy"),
        ({"name": "viscous", "kind": "viscous"}, ValueError, "already has a medium named"),
        ({"kind": "viscous", 3: 4}, TypeError, "keys must be str"),
        ({"kind": "viscous", "name": 7}, TypeError, "name must be a str"),
        ({"kind": "viscous", "coefficients": object()}, TypeError, "medium"),
    ],
)
def test_bad_media_are_refused_by_name(medium, error, named):
    with pytest.raises(error, match=named):
        mbl.RobotEnv(medium=medium)
