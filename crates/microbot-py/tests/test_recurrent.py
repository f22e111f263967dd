"""microbot_locomotion.RecurrentPPO: the Rust GRU learner on Gymnasium environments the package does not know,
with sb3-contrib's names — memory that a feed-forward policy lacks, the hidden state's
bookkeeping, checkpoints and refusals."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import microbot_locomotion as mbl


class Cue(gym.Env):
    """A cue ±1 is shown at an episode's first step, zeros after; the reward on each of the next
    five steps is −(a − cue)². Only a policy that remembers the cue earns 0 (a memoryless one at
    best −5/6 per step)."""

    observation_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = spaces.Box(-2.0, 2.0, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t, self.cue = 0, float(self.np_random.choice([-1.0, 1.0]))
        return np.array([self.cue], np.float32), {}

    def step(self, action):
        r = 0.0 if self.t == 0 else -float((action[0] - self.cue) ** 2)
        self.t += 1
        return np.zeros(1, np.float32), r, False, self.t == 6, {}


def vec(n, fn=Cue):
    return gym.vector.SyncVectorEnv([fn] * n, autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)


def score(model, episodes=32):
    """Mean reward per step of the deterministic policy, episodes run one at a time."""
    env, total = Cue(), 0.0
    for k in range(episodes):
        obs, _ = env.reset(seed=1000 + k)
        state, start = None, True
        for _ in range(6):
            a, state = model.predict(obs, state=state, episode_start=[start], deterministic=True)
            obs, r, *_ = env.step(a)
            total, start = total + r, False
    return total / (6 * episodes)


def test_it_learns_to_remember_a_cue():
    """In 30 rollouts of 8 × 48 steps the learner ends within 0.1 of the perfect 0 per step,
    above the memoryless optimum −5/6."""
    model = mbl.RecurrentPPO(
        vec(8), n_steps=48, batch_size=64, learning_rate=3e-3, seed=5,
        policy_kwargs=dict(gru_hidden_size=12, net_arch=[16], bptt_len=8),
    )
    before = score(model)
    model.learn(8 * 48 * 30)
    after = score(model)
    assert before < -0.5 and after > -0.1, (before, after)
    assert model.num_timesteps == 8 * 48 * 30


def test_the_same_seed_gives_the_same_run_and_a_saved_learner_predicts_the_same(tmp_path):
    def run():
        m = mbl.RecurrentPPO(vec(2), n_steps=16, batch_size=16, seed=3, policy_kwargs=dict(gru_hidden_size=4))
        return m.learn(64)

    a, b = run(), run()
    obs = np.array([[1.0], [-1.0]], np.float32)
    pa, sa = a.predict(obs, deterministic=True)
    pb, sb = b.predict(obs, deterministic=True)
    assert np.array_equal(pa, pb) and np.array_equal(sa, sb)
    a.save(tmp_path / "m.json")
    c = mbl.RecurrentPPO.load(tmp_path / "m.json", env=vec(2))
    pc, sc = c.predict(obs, deterministic=True)
    assert np.array_equal(pa, pc) and np.array_equal(sa, sc)
    c.learn(32)  # and it goes on learning
    assert c.num_timesteps == a.num_timesteps + 32


def test_the_hidden_state_is_carried_and_an_episode_start_forgets_it():
    model = mbl.RecurrentPPO(Cue(), n_steps=8, batch_size=8, seed=0, policy_kwargs=dict(gru_hidden_size=3))
    obs = np.array([1.0], np.float32)
    a0, s0 = model.predict(obs, deterministic=True)
    assert s0.shape == (1, 6), "actor's 3 units, then the critic's 3"
    a1, s1 = model.predict(obs, state=s0, deterministic=True)
    assert not np.array_equal(s0, s1), "the same observation moves the state on"
    a2, s2 = model.predict(obs, state=s1, episode_start=[True], deterministic=True)
    assert np.array_equal(a2, a0) and np.array_equal(s2, s0), "a start is a fresh memory"
    shared = mbl.RecurrentPPO(Cue(), seed=0, policy_kwargs=dict(gru_hidden_size=3, shared_gru=True))
    assert shared.predict(obs)[1].shape == (1, 3)


def test_actions_are_clipped_to_the_action_space():
    model = mbl.RecurrentPPO(Cue(), seed=0, policy_kwargs=dict(log_std_init=3.0))
    actions = [model.predict(np.array([1.0], np.float32))[0][0] for _ in range(50)]
    assert max(actions) <= 2.0 and min(actions) >= -2.0 and max(map(abs, actions)) == 2.0


def test_bad_arguments_are_refused_by_name():
    for kwargs, name, error in [
        (dict(n_steps=0), "n_steps", ValueError),
        (dict(batch_size=1.5), "batch_size", TypeError),
        (dict(gamma=2.0), "gamma", ValueError),
        (dict(learning_rate="fast"), "learning_rate", TypeError),
        (dict(policy_kwargs=dict(lstm_hidden_size=8)), "lstm_hidden_size", ValueError),
        (dict(policy_kwargs=dict(gru_hidden_size=0)), "gru_hidden_size", ValueError),
    ]:
        with pytest.raises(error, match=name):
            mbl.RecurrentPPO(Cue(), **kwargs)
    with pytest.raises(ValueError, match="SAME_STEP"):
        mbl.RecurrentPPO(gym.vector.SyncVectorEnv([Cue]))
    with pytest.raises(TypeError, match="Box"):
        mbl.RecurrentPPO(gym.make("CartPole-v1"))


def test_an_error_inside_the_environment_is_raised_as_itself():
    class Broken(Cue):
        def step(self, action):
            raise RuntimeError("the motor burnt out")

    model = mbl.RecurrentPPO(Broken(), n_steps=4, batch_size=4)
    with pytest.raises(RuntimeError, match="burnt out"):
        model.learn(4)
