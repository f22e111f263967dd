"""The Python door: Gymnasium's checks, seeding, the same physics as `microbot simulate`, the
vector API, the detector on numpy streams, and a trained agent loaded from a run folder.

Run from the checkout after `pip install crates/microbot-py` (or `maturin develop`):
`pytest crates/microbot-py/tests`. MICROBOT_BIN names the `microbot` program (default
target/release/microbot, else target/debug/microbot) for the tests that compare with it.
"""

from __future__ import annotations

import pickle
import subprocess
import warnings
from pathlib import Path

import gymnasium as gym
from gymnasium.utils.env_checker import check_env
import numpy as np
import pytest

import microbot_locomotion as mbl
from conftest import microbot_bin

ROOT = Path(__file__).resolve().parents[3]


def test_gymnasium_check_env_passes_without_warnings():
    """Gymnasium's own checker finds nothing to say about the spaces, reset or determinism."""
    for kwargs in [{}, {"medium": "friction"}, {"schedule": [("viscous", 30), ("friction", 30)]}, {"kt": 1e-5}]:
        env = mbl.RobotEnv(**kwargs)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            gym.utils.env_checker.check_env(env, skip_render_check=True)
        assert [str(w.message) for w in caught] == [], kwargs


def test_registered_and_made_by_id():
    env = gym.make("microbot/Robot-v0", medium="friction")
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs.shape == (2,)
    assert info["medium"] in ("viscous", "friction")


def rollout(env, seed, steps=250):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        out.append(np.append(obs, [r, info["x"]]))
        if trunc:
            obs, _ = env.reset()
            out.append(obs)
    return np.concatenate(out)


def test_reset_seed_reseeds_every_stream():
    """The same seed gives the same episodes bit for bit — initial arm lengths and, with kt > 0,
    the Brownian noise; another seed gives others."""
    for kwargs in [{"medium": "friction"}, {"medium": "viscous", "kt": 1e-4}]:
        a, b = mbl.RobotEnv(**kwargs), mbl.RobotEnv(**kwargs)
        assert np.array_equal(rollout(a, 5), rollout(b, 5))
        assert not np.array_equal(rollout(a, 5), rollout(a, 6))


def test_noise_is_reseeded_not_only_the_start():
    """With kt > 0 two resets with the same seed give the same noisy trajectory from the same
    start, and a different seed a different one even from the same arm lengths."""
    env = mbl.RobotEnv(medium="viscous", kt=1e-3)
    xs = []
    for seed in (1, 1, 2):
        env.reset(seed=seed)
        xs.append([env.step(np.zeros(2, np.float32))[4]["x"] for _ in range(20)])
    assert xs[0] == xs[1] and xs[0] != xs[2]


def test_reset_mid_episode_starts_a_new_episode():
    """reset() without a seed in the middle of an episode starts a fresh one (a full 100 steps
    follow), and the sequence of resets after a seeded one is deterministic."""
    a, b = mbl.RobotEnv(medium="friction"), mbl.RobotEnv(medium="friction")
    for env in (a, b):
        env.reset(seed=9)
        for _ in range(30):
            env.step(np.ones(2, np.float32))
    oa, ob = a.reset()[0], b.reset()[0]
    assert np.array_equal(oa, ob)
    flags = [a.step(np.zeros(2, np.float32))[3] for _ in range(100)]
    assert flags == [False] * 99 + [True]


def test_observations_do_not_share_memory():
    env = mbl.RobotEnv(medium="friction")
    o0, _ = env.reset(seed=0)
    keep = o0.copy()
    o1 = env.step(np.ones(2, np.float32))[0]
    assert np.array_equal(o0, keep) and not np.shares_memory(o0, o1)
    o0[:] = 0
    assert not np.array_equal(env.step(np.ones(2, np.float32))[0], o0)


def test_episode_ends_by_time_limit():
    env = mbl.RobotEnv(medium="friction")
    env.reset(seed=0)
    flags = [env.step(np.zeros(2, np.float32))[3] for _ in range(100)]
    assert flags == [False] * 99 + [True]


def test_bad_arguments_raise_value_error_naming_them():
    cases = [
        ({"medium": "honey"}, "viscous"),  # lists the known media
        ({"kt": -1.0}, "kt"),
        ({"schedule": [("viscous", 0)]}, "schedule"),
        ({"schedule": []}, "schedule"),
        ({"medium": "viscous", "schedule": [("viscous", 5)]}, "medium, schedule"),
        ({"config": "/no/such.toml"}, "config"),
        ({"spheres": 1}, "spheres"),
    ]
    for kwargs, word in cases:
        with pytest.raises(ValueError, match=word):
            mbl.RobotEnv(**kwargs)
    env = mbl.RobotEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(np.zeros(3, np.float32))


def test_a_step_is_microbot_simulate_bit_for_bit():
    """One set of Rust code: from the same arm lengths and rates, the environment's reward and
    arm lengths equal `microbot simulate`'s, printed to round-trip precision."""
    for medium in ["viscous", "friction"]:
        env = mbl.RobotEnv(medium=medium)
        env.reset(seed=11)
        init = env.unwrapped._core.arm_lengths()[0]
        rng = np.random.default_rng(1)
        rates = rng.uniform(-1, 1, (60, 2)).astype(np.float32)
        got = []
        for a in rates:
            _, r, _, _, _ = env.step(a)
            got.append((r, *env.unwrapped._core.arm_lengths()[0]))
        text = "a1,a2\n" + "".join(f"{float(a[0])!r},{float(a[1])!r}\n" for a in rates)
        init_arg = ",".join(repr(v) for v in init)
        out = subprocess.run(
            [microbot_bin(), "simulate", "--medium", medium, "--init", init_arg, "--actions", "-"],
            input=text, capture_output=True, text=True, check=True,
        ).stdout.splitlines()
        header = out[0].split(",")
        rows = [dict(zip(header, map(float, line.split(",")))) for line in out[2:]]
        want = [(row["reward"], row["L1"], row["L2"]) for row in rows]
        assert got == want, medium


def test_vector_env_steps_all_robots_in_one_call():
    """gymnasium.make_vec with the vector entry point: same-step autoreset, the final
    observation in info, float32 batches, and the same robots as the single environment."""
    venv = gym.make_vec("microbot/Robot-v0", num_envs=8, vectorization_mode="vector_entry_point", medium="friction")
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    obs, _ = venv.reset(seed=4)
    assert obs.shape == (8, 2) and obs.dtype == np.float32
    for t in range(100):
        obs, rew, term, trunc, info = venv.step(np.full((8, 2), 0.5, np.float32))
        assert rew.shape == (8,) and not term.any()
    assert trunc.all() and info["_final_obs"].all()
    assert info["final_obs"].shape == (8,) and info["final_obs"].dtype == object
    assert all(o.shape == (2,) and o.dtype == np.float32 for o in info["final_obs"])
    assert ((obs >= 0.6) & (obs <= 1.0)).all()
    # Every robot's info, Gymnasium's vector form: an array per key and its mask; the ended
    # step's info again under final_info.
    assert list(info["medium"]) == ["friction"] * 8 and info["_medium"].all()
    assert info["x"].shape == (8,) and info["model_input"].shape == (8, 4)
    assert info["_final_info"].all() and np.array_equal(info["final_info"]["x"], info["x"])
    _, _, _, trunc, info = venv.step(np.full((8, 2), 0.5, np.float32))
    assert not trunc.any() and "final_info" not in info and info["_x"].all()


def test_a_seed_per_robot_makes_each_robot_the_single_env_of_its_seed():
    """reset(seed=[s_0, …]): robot i, with Brownian noise and across an episode's end, is the
    robot RobotEnv().reset(seed=s_i) gives, bit for bit; a wrong count of seeds is refused."""
    seeds = [11, 5, 11]
    kw = dict(schedule=[("viscous", 60), ("friction", 60)], kt=1e-4)
    venv = mbl.RobotVectorEnv(3, **kw)
    obs, _ = venv.reset(seed=seeds)
    singles = [mbl.RobotEnv(**kw) for _ in seeds]
    first = [e.reset(seed=s)[0] for e, s in zip(singles, seeds)]
    assert np.array_equal(obs, np.stack(first))
    rng = np.random.default_rng(0)
    for t in range(100):
        a = rng.uniform(-1, 1, (3, 2)).astype(np.float32)
        obs, rew, _, trunc, info = venv.step(a)
        for i, e in enumerate(singles):
            o, r, _, tr, inf = e.step(a[i])
            assert r == rew[i] and inf["x"] == info["x"][i] and tr == trunc[i] == (t == 99)
            assert np.array_equal(o, info["final_obs"][i] if tr else obs[i])
    # At the episode's end both cores began the next episode from their own streams.
    assert all(np.array_equal(e._obs, obs[i]) for i, e in enumerate(singles))
    assert np.array_equal(obs[0], obs[2]) and not np.array_equal(obs[0], obs[1]), "equal seeds, equal robots"
    with pytest.raises(ValueError, match="2 seeds for 3 robots"):
        venv.reset(seed=[1, 2])
    with pytest.raises(TypeError, match=r"seed\[1\]"):
        venv.reset(seed=[1, 2.5, 3])
    drawn, _ = venv.reset(seed=[None, 5, None])
    assert np.array_equal(drawn[1], first[1])


def test_detector_finds_recurring_levels_in_a_numpy_stream():
    rng = np.random.default_rng(0)
    y = np.concatenate([rng.normal(level, 0.3, 40) for level in [0, 2, 0, 2]])
    det = mbl.Detector()
    contexts, events = det.run(None, y)
    assert det.n_contexts == 2
    assert set(events) <= set(mbl.EVENTS), "run names its events as observe does"
    changes = np.flatnonzero(events != "none")
    assert len(changes) == 3 and all(abs(c - t) <= 6 for c, t in zip(changes, [40, 80, 120]))
    assert list(contexts[changes]) == [1, 0, 1]
    # One transition at a time, x None as for run: the same contexts.
    one = mbl.Detector()
    assert [one.observe(None, [v]) and one.context for v in y] == list(contexts)


def test_detector_with_inputs_and_named_parameters():
    rng = np.random.default_rng(1)
    x = rng.uniform(-1, 1, (600, 1))
    y = np.where(np.arange(600)[:, None] < 300, 2 * x, 1 - x) + rng.normal(0, 0.01, (600, 1))
    det = mbl.Detector(inputs=1, outputs=1, degree=1, min_samples=50, threshold=20.0)
    assert det.params["min_samples"] == 50 and det.params["standardise"] is True
    _, events = det.run(x, y)
    found = np.flatnonzero(events != "none")
    assert list(found) and 300 <= found[0] < 306
    with pytest.raises(ValueError, match="kappa"):
        mbl.Detector(kappa=-1.0)
    with pytest.raises(ValueError, match="threshhold"):
        mbl.Detector(threshhold=3.0)
    with pytest.raises(ValueError):
        det.observe([0.0], [float("nan")])


def test_detector_pickles_its_whole_state():
    rng = np.random.default_rng(2)
    y = np.concatenate([rng.normal(level, 0.3, 30) for level in [0, 3, 0, 3, 0]])
    det = mbl.Detector()
    det.run(None, y[:70])
    back = pickle.loads(pickle.dumps(det))
    assert back.context == det.context
    assert np.array_equal(det.run(None, y[70:])[0], back.run(None, y[70:])[0])


def test_load_agent_acts_and_detects(tiny_run):
    """A trained agent acts deterministically within the action bounds, and its detector
    follows transitions fed from Python."""
    agent = mbl.load_agent(tiny_run, "cd-s0")
    a1 = agent.act([0.8, 0.8])
    assert a1.dtype == np.float32 and np.array_equal(a1, agent.act([0.8, 0.8]))
    env = mbl.RobotEnv(config=ROOT / "crates/experiments/tests/data/tiny.toml", medium="viscous")
    obs, _ = env.reset(seed=0)
    for t in range(50):
        a, state = agent.predict(obs)
        assert state is None and np.array_equal(a, np.clip(agent.act(obs), -1, 1)), "predict is act, clipped"
        nxt, r, _, trunc, info = env.step(a)
        if t % 2:
            event, context, _ = agent.observe(obs, a, r, nxt, info)  # ContextualPPO.observe's call
        else:
            event, context, _ = agent.observe(obs, a, r, info)  # the older call, info fourth, still reads
        assert event in mbl.EVENTS
        obs = env.reset()[0] if trunc else nxt
    with pytest.raises(ValueError, match="deterministic"):
        agent.predict(obs, deterministic=False)
    assert agent.context < agent.n_contexts
    with pytest.raises(ValueError, match="info"):
        agent.observe(obs, a, 0.0, {})
    with pytest.raises(ValueError, match="info: its model_input is of another step"):
        agent.observe(obs + 0.01, a, 0.0, info)
    with pytest.raises(ValueError, match="job"):
        mbl.load_agent(tiny_run, "nobody-s0")
    with pytest.raises(ValueError, match="run_dir"):
        mbl.load_agent(tiny_run / "missing", "cd-s0")


def _evaluated(run, job, test):
    """``microbot evaluate --transitions`` of ``job`` through ``test``: its header and its rows."""
    out = subprocess.run(
        [microbot_bin(), "evaluate", "--run", str(run), "--job", job, "--test", test, "--transitions"],
        check=True, capture_output=True, text=True,
    ).stdout.splitlines()
    return out[0].split(","), [line.split(",") for line in out[1:]]


def _as_evaluate_prints(rows):
    """The rows of ``microbot evaluate --transitions`` as :func:`_driven_from_python` records them."""
    return [(row[1], row[3], row[4], *(repr(float(v)) for v in row[5:])) for row in rows]


def _driven_from_python(run, job, test, steps, until_new=False):
    """``job`` driven through ``test`` from Python for ``steps`` steps (or to the first context it
    opens): per step the medium, the context acting, the event, what the detector saw, the reward."""
    agent = mbl.load_agent(run, job)
    env = mbl.RobotEnv(config=run / "config.toml", test=test)
    obs, _ = env.reset()
    seen = []
    for _ in range(steps):
        context = agent.context
        a = agent.act(obs)
        nxt, r, term, trunc, info = env.step(a)
        assert not (term or trunc), "a test's episode never ends"
        event, _, _ = agent.observe(obs, a, r, info)
        seen.append((info["medium"], str(context), event, *(repr(float(v)) for v in info["model_input"]), repr(r)))
        obs = nxt
        if until_new and event == "new":
            break
    return seen


def test_an_agent_driven_from_python_detects_as_microbot_evaluate(tiny_run):
    """A trained agent driven through a test from Python — ``RobotEnv(test=…)``, ``agent.act``,
    ``env.step``, ``agent.observe(…, info)`` — meets the same states, acts with the same contexts
    and raises the same detection events, step for step and bit for bit, as ``microbot evaluate``
    (whose ``--transitions`` columns are what the detector saw)."""
    header, rows = _evaluated(tiny_run, "cd-s0", "fig4b")
    assert header == ["step", "medium", "displacement", "context", "event", "L1", "L2", "a1", "a2", "reward"]
    seen = _driven_from_python(tiny_run, "cd-s0", "fig4b", len(rows))
    expected = _as_evaluate_prints(rows)
    assert seen == expected
    events = [e for e in expected if e[2] != "none"]
    assert events, "the test's switches are detected (or the comparison would prove little)"


def test_a_recurrent_agent_driven_from_python_moves_as_microbot_evaluate(tmp_path):
    """The `recurrent` kind (a GRU policy, `[training.recurrent]`) loads by name and, driven
    through a test from Python with ``agent.observe`` after every step, takes the steps
    ``microbot evaluate`` takes, bit for bit — its hidden state and its window of one step carried
    as there."""
    run = tmp_path / "recurrent"
    config = tmp_path / "tiny-recurrent.toml"
    tiny = (ROOT / "crates/experiments/tests/data/tiny.toml").read_text()
    config.write_text(tiny + "\n[training.recurrent]\ngru_hidden = 8\nbptt_len = 5\n")
    subprocess.run(
        [microbot_bin(), "train", "--config", str(config), "--kind", "recurrent", "--seed", "0", "--out", str(run)],
        check=True, capture_output=True,
    )
    _, rows = _evaluated(run, "recurrent-s0", "fig4b")
    assert _driven_from_python(run, "recurrent-s0", "fig4b", len(rows)) == _as_evaluate_prints(rows)
    assert mbl.load_agent(run, "recurrent-s0").n_contexts == 1


def test_the_policy_with_memory_remembers_what_python_feeds_it(tmp_path):
    """The baseline `history` reads its last steps: driven from Python with ``agent.observe``
    after every step (what fills its window), it takes the steps ``microbot evaluate`` takes,
    bit for bit; without them its window stays empty and it acts otherwise."""
    tiny_run = tmp_path / "history"
    config = ROOT / "crates/experiments/tests/data/tiny.toml"
    subprocess.run(
        [microbot_bin(), "train", "--config", str(config), "--kind", "history", "--seed", "0", "--out", str(tiny_run)],
        check=True, capture_output=True,
    )
    _, rows = _evaluated(tiny_run, "history-s0", "fig4b")
    expected = [(*(repr(float(v)) for v in row[5:9]), repr(float(row[9]))) for row in rows]

    def drive(remember):
        agent = mbl.load_agent(tiny_run, "history-s0")
        env = mbl.RobotEnv(config=tiny_run / "config.toml", test="fig4b")
        obs, _ = env.reset()
        seen = []
        for _ in rows:
            a = agent.act(obs)
            nxt, r, _, _, info = env.step(a)
            if remember:
                agent.observe(obs, a, r, info)
            seen.append((*(repr(float(v)) for v in info["model_input"]), repr(r)))
            obs = nxt
        return seen

    assert drive(True) == expected
    assert drive(False) != expected


def test_the_adaptive_kind_loads_and_detects_as_microbot_evaluate(tmp_path):
    """The project's own kind, ``adaptive`` (a run with ``[detection.adaptive]``), is loaded by
    ``load_agent`` and driven from Python as ``microbot evaluate`` drives it, bit for bit, up to
    the first context it opens: from there ``evaluate`` follows the kind's rule and learns in the
    opened context (sampled actions), while an agent driven from Python never learns."""
    config = tmp_path / "adaptive.toml"
    config.write_text(
        (ROOT / "crates/experiments/tests/data/tiny.toml").read_text() + "\n[detection.adaptive]\nprobe_steps = 20\n"
    )
    run = tmp_path / "run"
    subprocess.run(
        [microbot_bin(), "train", "--config", str(config), "--kind", "adaptive", "--seed", "0", "--out", str(run)],
        check=True, capture_output=True,
    )
    _, rows = _evaluated(run, "adaptive-s0", "fig4b")
    seen = _driven_from_python(run, "adaptive-s0", "fig4b", len(rows), until_new=True)
    expected = _as_evaluate_prints(rows[: len(seen)])
    assert seen == expected
    assert any(e[2] != "none" for e in expected), "the test's switches are detected"
    with pytest.raises(ValueError, match="adaptive"):
        mbl.load_agent(run, "nobody-s0")


def test_a_viscoelastic_medium_in_a_flow_from_a_dict():
    """A dict medium is a further [[media]] entry: the robot swims in it, the info carries the
    polymer stresses and what the flow carried it, and the observation is the arms only."""
    mucus = {"kind": "viscoelastic", "beta": 0.3, "relaxation_time": 0.5,
             "flow": {"kind": "constant", "speed": 0.02}}
    env = mbl.RobotEnv(medium=mucus)
    obs, info = env.reset(seed=3)
    assert obs.shape == (2,) and info["stress"].size == 0
    obs, reward, _, _, info = env.step(np.array([-1.0, 0.0], dtype=np.float32))
    assert info["medium"] == "custom"
    assert info["stress"].shape == (3,) and np.any(info["stress"] != 0.0)
    assert info["advection"] == pytest.approx(0.002, abs=1e-15)
    # The same stroke in the same medium without the flow: the reward less the advection.
    still = mbl.RobotEnv(medium={"name": "still", "kind": "viscoelastic", "beta": 0.3, "relaxation_time": 0.5})
    still.reset(seed=3)
    _, r0, _, _, i0 = still.step(np.array([-1.0, 0.0], dtype=np.float32))
    assert reward - info["advection"] == pytest.approx(r0, abs=1e-12)
    assert np.array_equal(i0["stress"], info["stress"])


def test_the_version_is_the_workspaces_in_one_place():
    """``microbot_locomotion.__version__`` is compiled in from the Rust workspace's version, which
    pyproject.toml declares dynamic; the package is typed (``py.typed``)."""
    import importlib.metadata
    import re

    cargo = (ROOT / "Cargo.toml").read_text()
    (version,) = re.findall(r'\[workspace\.package\]\nversion = "([^"]+)"', cargo)
    assert mbl.__version__ == version
    assert 'dynamic = ["version"]' in (ROOT / "crates/microbot-py/pyproject.toml").read_text()
    assert importlib.metadata.version("microbot-locomotion") == version
    assert (Path(mbl.__file__).parent / "py.typed").is_file()


def test_the_core_stub_names_everything_the_core_has():
    """``_core.pyi`` declares exactly the compiled core's classes, their public methods and
    properties, and its functions: a method added in Rust without its stub fails here."""
    import ast

    from microbot_locomotion import _core

    stub = ast.parse((Path(mbl.__file__).parent / "_core.pyi").read_text())
    declared = {}
    for node in stub.body:
        if isinstance(node, ast.ClassDef):
            declared[node.name] = {f.name for f in node.body if isinstance(f, ast.FunctionDef)} - {"__init__"}
        elif isinstance(node, ast.FunctionDef):
            declared[node.name] = None
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert set(declared) == public, set(declared) ^ public
    for name, methods in declared.items():
        if methods is not None:
            have = {m for m in dir(getattr(_core, name)) if not m.startswith("_")}
            assert methods == have, (name, methods ^ have)
