"""An SB3 user's script on ContextualPPO: SB3's names, SB3's callbacks (EvalCallback,
CheckpointCallback, a callback that stops training, a CallbackList), a learning-rate schedule, a
seed left to chance, and a saved agent loaded without an environment."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")

from stable_baselines3.common.callbacks import (  # noqa: E402
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
)
from stable_baselines3.common.monitor import Monitor  # noqa: E402

import microbot_locomotion as mbl  # noqa: E402
from test_contextual import FAST, sign_env  # noqa: E402


class StopAt(BaseCallback):
    """Stops training at step ``n`` (``_on_step`` returns False) and counts the detections the
    callback's ``locals`` carried."""

    def __init__(self, n):
        super().__init__()
        self.n, self.detections, self.rollouts = n, 0, 0

    def _on_step(self):
        self.detections += self.locals["detection"] is not None
        return self.num_timesteps < self.n

    def _on_rollout_end(self):
        self.rollouts += 1


def test_an_sb3_users_script_runs(tmp_path):
    env = Monitor(sign_env(300))
    agent = mbl.ContextualPPO("MlpPolicy", env, seed=4, **FAST)
    evaluate = EvalCallback(Monitor(sign_env(300)), eval_freq=400, n_eval_episodes=2, log_path=str(tmp_path / "eval"))
    checkpoint = CheckpointCallback(save_freq=500, save_path=str(tmp_path / "ckpt"), name_prefix="contextual")
    stop = StopAt(1200)
    agent.learn(5000, callback=CallbackList([evaluate, checkpoint, stop]))
    assert agent.num_timesteps == 1200, "the callback stopped training where it said"
    assert stop.detections == len(agent.detections) > 0
    assert stop.rollouts == 1200 // FAST["n_steps"] + 1, "a rollout per n_steps steps, and the last one cut short"
    assert len(evaluate.evaluations_timesteps) == 3 and np.isfinite(evaluate.last_mean_reward)
    saved = sorted(p.name for p in (tmp_path / "ckpt").iterdir())
    assert saved == ["contextual_1000_steps.zip", "contextual_500_steps.zip"], saved
    # A checkpoint loads without an environment and predicts as the agent did then.
    back = mbl.ContextualPPO.load(tmp_path / "ckpt" / "contextual_1000_steps")
    obs = np.array([[0.5], [-0.25]], np.float32)
    assert back.predict(obs, deterministic=True)[0].shape == (2, 1)
    with pytest.raises(ValueError, match="set_env"):
        back.learn(10)
    back.set_env(sign_env())
    back.learn(10)


def test_a_learning_rate_schedule_is_followed_and_a_seed_left_to_chance_is_kept():
    seen = []

    def schedule(progress_remaining):
        seen.append(progress_remaining)
        return 3e-3 * progress_remaining + 1e-5

    a = mbl.ContextualPPO(sign_env(), **{**FAST, "learning_rate": schedule})
    b = mbl.ContextualPPO(sign_env(), **{**FAST, "learning_rate": schedule})
    assert a.seed != b.seed, "seed=None draws a seed"
    a.learn(600)
    assert seen[0] == 1.0 and seen[-1] == pytest.approx(1 / 600), "progress_remaining runs from 1 towards 0"
    again = mbl.ContextualPPO(sign_env(), **{**FAST, "seed": a.seed, "learning_rate": schedule}).learn(600)
    assert again.episode_returns == a.episode_returns, "the kept seed repeats the run"
    constant = mbl.ContextualPPO(sign_env(), **{**FAST, "seed": a.seed}).learn(600)
    assert constant.episode_returns != a.episode_returns, "the schedule changed the updates"
    with pytest.raises(ValueError, match="learning_rate"):
        mbl.ContextualPPO(sign_env(), **{**FAST, "learning_rate": lambda p: -1.0}).learn(10)


# SB3 warns that the training env (a DummyVecEnv of the filmed env) and the judged one differ in
# type, which is what is meant here.
@pytest.mark.filterwarnings("ignore:Training and eval env are not of the same type")
def test_an_sb3_users_script_on_the_robot_records_its_video(tmp_path):
    """The robot as an SB3 user meets it: ContextualPPO with SB3's names on the registered
    environment, filmed by Gymnasium's RecordVideo (where moviepy is installed), judged by an
    EvalCallback on the SB3 vector env under VecMonitor."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import VecMonitor

    from microbot_locomotion.sb3 import RobotVecEnv

    env = gym.make("microbot/Robot-v0", render_mode="rgb_array", schedule=[("viscous", 100), ("friction", 100)])
    filmed = importlib.util.find_spec("moviepy") is not None   # RecordVideo's dependency
    if filmed:
        env = gym.wrappers.RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda e: e == 0,
                                       disable_logger=True)
    agent = mbl.ContextualPPO("MlpPolicy", env, n_steps=100, batch_size=50, n_epochs=2, seed=7,
                              policy_kwargs=dict(net_arch=[16, 16]))
    evaluate = EvalCallback(VecMonitor(RobotVecEnv(2, medium="friction")), eval_freq=200, n_eval_episodes=2,
                            log_path=str(tmp_path / "eval"))
    agent.learn(400, callback=evaluate)
    env.close()
    assert agent.num_timesteps == 400 and evaluate.evaluations_timesteps == [200, 400]
    assert np.isfinite(evaluate.last_mean_reward)
    if filmed:
        videos = sorted((tmp_path / "videos").glob("*.mp4"))
        assert len(videos) == 1 and videos[0].stat().st_size > 1000
