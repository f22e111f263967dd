"""microbot_locomotion.ContextualPPO: the Rust PPO learner with the Rust detector on a Gymnasium environment
the package does not know — a small non-stationary task whose switch is never announced."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import microbot_locomotion as mbl

NAN = float("nan")


class Sign(gym.Env):
    """One-dimensional target tracking: the observation ``s`` is drawn uniformly in [-1, 1] at
    every step, the reward is ``−(a − c s)²``, episodes last 50 steps. ``c`` (±1) is the hidden
    context: :class:`microbot_locomotion.Switching` flips it. ``r`` is a quadratic in ``(s, a)``, so a
    degree-2 polynomial model of each context is exact."""

    def __init__(self):
        self.observation_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.c, self.t = 1.0, 0

    def _draw(self):
        self.s = np.float32(self.np_random.uniform(-1, 1))
        return np.array([self.s], np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return self._draw(), {}

    def step(self, action):
        r = -float((action[0] - self.c * self.s) ** 2)
        self.t += 1
        return self._draw(), r, False, self.t >= 50, {}


def sign_env(every=1500):
    return mbl.Switching(Sign(), "c", [1.0, -1.0], every=every)


FAST = dict(sees="reward", model="polynomial", n_steps=256, batch_size=64, n_epochs=4, learning_rate=3e-3,
            policy_kwargs=dict(net_arch=[16]), detector=dict(min_samples=200))


def test_the_hidden_switch_is_detected_within_a_few_steps_and_each_context_learns():
    env = sign_env()
    agent = mbl.ContextualPPO(env, seed=3, **FAST)
    agent.learn(4500)
    # Switches at 1500 and 3000: a new context at the first, a return to context 0 at the second.
    assert env.switches == [1500, 3000, 4500]
    first = [d for d in agent.detections if d["step"] >= 1500][:2]
    assert [(d["event"], d["context"]) for d in first] == [("new", 1), ("switch", 0)], agent.detections
    assert 1500 <= first[0]["step"] < 1510 and 3000 <= first[1]["step"] < 3010, first
    assert all(d["step"] >= 1500 for d in agent.detections), "no false alarm before the first switch"
    assert agent.n_contexts == 2 and agent.context == 0
    # Both learners updated, each on its own context's transitions.
    assert all(u > 0 for u in agent.updates), agent.updates
    # Context 1's policy acts as c = −1 asks (a ≈ −s), context 0's as c = +1 (measured on the
    # deployment below, where the detector names the context).
    test = sign_env(every=500)
    dep = agent.deploy(test, 1000, seed=11)
    assert [(d["event"], d["context"]) for d in dep.detections][:1] == [("switch", 1)], dep.detections
    before, after = dep.rewards[:500].mean(), dep.rewards[510:].mean()
    assert before > -0.5 and after > -0.5, (before, after)  # a blind a = 0 earns −1/3 per step


def test_the_same_seed_gives_the_same_run_bit_for_bit():
    runs = []
    for _ in range(2):
        agent = mbl.ContextualPPO(sign_env(), seed=5, **FAST)
        agent.learn(2000)
        runs.append((agent.episode_returns, agent.detections, agent.predict(np.array([0.3]), deterministic=True)[0]))
    assert runs[0][0] == runs[1][0] and runs[0][1] == runs[1][1]
    np.testing.assert_array_equal(runs[0][2], runs[1][2])
    other = mbl.ContextualPPO(sign_env(), seed=6, **FAST).learn(2000)
    assert other.episode_returns != runs[0][0], "another seed, another run"


def test_a_saved_agent_acts_and_detects_as_the_original(tmp_path):
    agent = mbl.ContextualPPO(sign_env(), seed=1, **FAST).learn(2000)
    path = tmp_path / "agent.json"
    agent.save(path)
    back = mbl.ContextualPPO.load(path, sign_env())
    assert (back.n_contexts, back.context, back.num_timesteps) == (agent.n_contexts, agent.context, 2000)
    obs = np.linspace(-1, 1, 7, dtype=np.float32).reshape(7, 1)
    np.testing.assert_array_equal(back.predict(obs, deterministic=True)[0], agent.predict(obs, deterministic=True)[0])
    a, b = agent.deploy(sign_env(700), 1400, seed=2), back.deploy(sign_env(700), 1400, seed=2)
    np.testing.assert_array_equal(a.rewards, b.rewards)
    assert a.detections == b.detections and len(a.detections) >= 1


def test_the_oracle_is_told_and_runs_no_detector():
    env = sign_env()
    agent = mbl.ContextualPPO(env, seed=2, told=lambda: env.context, contexts=2, **{**FAST, "detector": None})
    agent.learn(3000)
    assert agent.detections == [] and agent.n_contexts == 2
    assert all(u > 0 for u in agent.updates)
    # Told before each step: the last step (2999) was in context 1; the next is in context 0.
    assert (agent.context, env.context) == (1, 0)
    agent.learn(1)
    assert agent.context == 0


def test_a_vector_env_of_one_and_a_custom_view_of_the_transition():
    venv = gym.vector.SyncVectorEnv([sign_env])
    seen = []

    def sees(obs, action, reward, next_obs):
        seen.append(1)
        return np.concatenate([obs, action]), [reward]

    agent = mbl.ContextualPPO(venv, seed=4, **{**FAST, "sees": sees})
    agent.learn(1700)
    assert len(seen) == 1 + 1700  # once on zeros at construction, then every step
    assert agent.n_contexts == 2, agent.detections
    action, state = agent.predict(np.zeros((3, 1), np.float32))
    assert action.shape == (3, 1) and state is None and np.all(np.abs(action) <= 1)


def test_the_learned_ensemble_detects_the_switch_too():
    env = sign_env(1000)
    # MBCD's ensemble (the default model, its default size) must learn r = −(a − c s)² from the
    # 1000 transitions before the switch; it then names the change within a hundred steps.
    agent = mbl.ContextualPPO(env, seed=0, **{**FAST, "model": "ensemble"})
    agent.learn(1200)
    created = [d for d in agent.detections if d["event"] == "new"]
    assert created and 1000 <= created[0]["step"] < 1100, agent.detections
    assert created[0]["change_at"] == 1000, "the change-point estimate is the switch itself"


def test_observe_feeds_the_detector_of_a_loop_you_run_yourself():
    agent = mbl.ContextualPPO(sign_env(), seed=3, **FAST).learn(1200)
    env = sign_env(10**9)
    env.unwrapped.c = -1.0
    obs, _ = env.reset(seed=0)
    events = []
    for _ in range(50):
        action, _ = agent.predict(obs, deterministic=True)
        nxt, r, _, _, _ = env.step(action)
        events.append(agent.observe(obs, action, r, nxt)[0])
        obs = nxt
    assert "new" in events and agent.n_contexts == 2


def make():
    return mbl.ContextualPPO(sign_env(), seed=0, **FAST)


CASES = [
    (lambda: mbl.ContextualPPO(sign_env(), gamma=NAN), ValueError, ["gamma", "finite"]),
    (lambda: mbl.ContextualPPO(sign_env(), gamma=1.5), ValueError, ["gamma"]),
    (lambda: mbl.ContextualPPO(sign_env(), gama=0.9), TypeError, ["gama", "gamma"]),
    (lambda: mbl.ContextualPPO(sign_env(), n_epochs=-1), ValueError, ["n_epochs", "-1"]),
    (lambda: mbl.ContextualPPO(sign_env(), policy_kwargs=dict(activation_fn="sigmoid")), ValueError,
     ["activation_fn", "Tanh"]),
    (lambda: mbl.ContextualPPO(sign_env(), policy_kwargs=dict(net_arch=[0])), ValueError, ["net_arch"]),
    (lambda: mbl.ContextualPPO(sign_env(), n_steps=1), ValueError, ["n_steps"]),
    (lambda: mbl.ContextualPPO(sign_env(), epochs=4), TypeError, ["epochs", "n_epochs"]),
    (lambda: mbl.ContextualPPO(sign_env(), update_every=256), TypeError, ["update_every", "n_steps"]),
    (lambda: mbl.ContextualPPO(sign_env(), actor_hidden=[8]), TypeError, ["actor_hidden", "net_arch"]),
    (lambda: mbl.ContextualPPO("CnnPolicy", sign_env()), ValueError, ["MlpPolicy"]),
    (lambda: mbl.ContextualPPO(sign_env(), clip_range=lambda p: 0.2), TypeError, ["clip_range"]),
    (lambda: mbl.ContextualPPO(sign_env(), seed=-1), ValueError, ["seed"]),
    (lambda: mbl.ContextualPPO(sign_env(), model="forest"), ValueError, ["model", "ensemble"]),
    (lambda: mbl.ContextualPPO(sign_env(), sees="everything"), ValueError, ["sees"]),
    (lambda: mbl.ContextualPPO(sign_env(), sees=lambda *a: 3), TypeError, ["sees", "pair"]),
    (lambda: mbl.ContextualPPO(sign_env(), sees=lambda *a: ([NAN], [0])), ValueError, ["sees", "finite"]),
    (lambda: mbl.ContextualPPO(sign_env(), detector={"threshold": NAN}), ValueError, ["threshold", "finite"]),
    (lambda: mbl.ContextualPPO(sign_env(), detector={"threshold": -1.0}), ValueError, ["threshold"]),
    (lambda: mbl.ContextualPPO(sign_env(), detector={"treshold": 1.0}), TypeError, ["treshold", "threshold"]),
    (lambda: mbl.ContextualPPO(sign_env(), ensemble={"members": 0}), ValueError, ["members"]),
    (lambda: mbl.ContextualPPO(sign_env(), model="polynomial", ensemble={"members": 2}), ValueError, ["ensemble"]),
    (lambda: mbl.ContextualPPO(sign_env(), model="polynomial", degree=9), ValueError, ["degree"]),
    (lambda: mbl.ContextualPPO(sign_env(), told=3), TypeError, ["told", "callable"]),
    (lambda: mbl.ContextualPPO(sign_env(), new_context="clone"), ValueError, ["new_context"]),
    (lambda: mbl.ContextualPPO("Pendulum-v1"), TypeError, ["env", "gymnasium"]),
    (lambda: mbl.ContextualPPO(gym.make("CartPole-v1")), TypeError, ["env", "action", "Box"]),
    (lambda: mbl.ContextualPPO(gym.vector.SyncVectorEnv([sign_env, sign_env])), ValueError, ["num_envs=2"]),
    (lambda: make().learn(0), ValueError, ["total_timesteps"]),
    (lambda: make().learn(10.5), TypeError, ["total_timesteps", "integer"]),
    (lambda: make().predict([NAN]), ValueError, ["observation", "finite"]),
    (lambda: make().predict("up"), TypeError, ["observation", "numbers"]),
    (lambda: make().observe([0.1], [NAN], 0.0, [0.2]), ValueError, ["action", "finite"]),
    (lambda: make().observe([0.1], [0.1], NAN, [0.2]), ValueError, ["reward", "finite"]),
    (lambda: make().observe([0.1, 0.2], [0.1], 0.0, [0.2]), ValueError, ["obs", "1"]),
    (lambda: make().deploy(sign_env(), -3), ValueError, ["steps"]),
    (lambda: make().save(3), TypeError, ["path"]),
    (lambda: mbl.ContextualPPO.load("/nonexistent/agent.json", sign_env()), ValueError, ["path"]),
]


@pytest.mark.parametrize("call, error, words", CASES, ids=[str(i) for i in range(len(CASES))])
def test_bad_input_is_refused_by_name(call, error, words):
    with pytest.raises(error) as caught:
        call()
    for word in words:
        assert word in str(caught.value), f"{caught.value!s} lacks {word!r}"


def test_a_corrupt_or_foreign_file_is_refused(tmp_path):
    agent = make()
    p = tmp_path / "a.json"
    agent.save(p)
    text = p.read_text()
    p.write_text(text[: len(text) // 2])
    with pytest.raises(ValueError, match="path: not a saved ContextualPPO"):
        mbl.ContextualPPO.load(p, sign_env())
    p.write_text(text.replace('"obs_dim": 1', '"obs_dim": 2').replace('"obs_dim":1', '"obs_dim":2'))
    with pytest.raises(ValueError, match="path|env"):
        mbl.ContextualPPO.load(p, sign_env())
    p.write_text('{"format": "something else"}')
    with pytest.raises(ValueError, match="format"):
        mbl.ContextualPPO.load(p, sign_env())
    agent.save(p)
    with pytest.raises(ValueError, match="spaces"):
        mbl.ContextualPPO.load(p, gym.make("Pendulum-v1"))


def test_the_readme_example_runs_as_written(tmp_path, monkeypatch, capsys):
    """The README's example of the contextual agent, run as it stands (in a scratch folder): it
    finds the one switch of its 10 000 steps and saves an agent that loads."""
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[3] / "README.md").read_text()
    start, end = text.index("<!-- example: contextual -->"), text.index("<!-- /example -->")
    (code,) = re.findall(r"```python\n(.*?)```", text[start:end], re.S)
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(code, "README.md", "exec"), scope)
    agent, env = scope["agent"], scope["env"]
    assert env.switches[:1] == [5000]
    created = [d for d in agent.detections if d["event"] == "new"]
    assert created and 5000 <= created[0]["step"] < 5100, agent.detections
    printed = capsys.readouterr().out.strip()
    (promised,) = [line.split("# ", 1)[1] for line in code.splitlines() if line.startswith("print(")]
    assert printed == promised, "the README's comment is what the example prints"
    back = mbl.ContextualPPO.load(tmp_path / "pendulum-agent.json", env)
    assert back.n_contexts == agent.n_contexts


def test_progress_and_callback_report_the_run(capsys):
    seen = []
    env = sign_env(200)
    agent = mbl.ContextualPPO(env, seed=3, **FAST)
    agent.learn(600, progress_bar=True, callback=lambda loc, _: loc["detection"] and seen.append((loc["self"].num_timesteps, loc["detection"]["event"])))
    err = capsys.readouterr().err
    assert "100.0% 600/600 steps" in err and "contexts" in err, err
    assert seen == [(d["step"], d["event"]) for d in agent.detections] and seen, agent.detections


def test_a_deployment_leaves_the_training_episode_as_it_was():
    plain = mbl.ContextualPPO(sign_env(), seed=8, **FAST).learn(50)
    paused = mbl.ContextualPPO(sign_env(), seed=8, **FAST).learn(30)
    paused.deploy(sign_env(), 70, seed=1)  # mid-episode: 30 of its 50 steps done
    paused.learn(20)
    assert paused.episode_returns == plain.episode_returns and len(plain.episode_returns) == 1
