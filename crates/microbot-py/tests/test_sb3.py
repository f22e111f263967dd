"""Stable-Baselines3 on the robot: SB3's own environment checker, and SB3's PPO training on the
vector environment `microbot_locomotion.sb3.RobotVecEnv` (same-step autoreset, terminal observations).

Needs `pip install "crates/microbot-py[sb3]"` (torch); crates/microbot-py/test.sh installs it.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.env_checker import check_env as sb3_check_env  # noqa: E402
from stable_baselines3.common.vec_env import VecMonitor  # noqa: E402

import microbot_locomotion as mbl  # noqa: E402
from microbot_locomotion.sb3 import RobotVecEnv  # noqa: E402


@pytest.mark.parametrize("medium", ["viscous", "friction"])
def test_sb3_check_env_passes_without_warnings(medium):
    """SB3's checker (spaces, dtypes, reset/step contract, determinism of reset(seed)) finds
    nothing to warn about in the robot's environment, made directly or by its registered id."""
    import gymnasium as gym

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(mbl.RobotEnv(medium=medium), warn=True)
        sb3_check_env(gym.make("microbot/Robot-v0", medium=medium), warn=True)
        sb3_check_env(mbl.RobotEnv(medium=medium, render_mode="rgb_array"), warn=True, skip_render_check=False)


def test_vec_env_follows_sb3_conventions():
    """Same-step autoreset: at the step an episode ends, `dones` is set, the returned observation
    is the next episode's first, and the ended episode's last one is in `terminal_observation`,
    marked as a time-limit truncation."""
    venv = RobotVecEnv(4, medium="friction")
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (4, 2) and obs.dtype == np.float32
    for t in range(100):
        venv.step_async(np.full((4, 2), 0.7, np.float32))
        obs, rew, dones, infos = venv.step_wait()
        assert rew.dtype == np.float32 and rew.shape == (4,)
        assert dones.all() == (t == 99)
    for info in infos:
        term = info["terminal_observation"]
        assert term.shape == (2,) and term.dtype == np.float32 and info["TimeLimit.truncated"] is True
        assert ((term >= 0.6) & (term <= 1.0)).all()
    # The new episodes start from fresh arm lengths, not from the terminal ones.
    assert not np.array_equal(obs, np.stack([i["terminal_observation"] for i in infos]))


def test_sb3_ppo_trains_on_the_vector_env():
    """SB3's PPO runs a few thousand steps on 8 robots stepped in one call; the monitor records
    whole 100-step episodes, and the same seed gives the same episode returns (determinism
    across runs, with torch on one thread)."""
    import torch

    torch.set_num_threads(1)

    def run():
        venv = VecMonitor(RobotVecEnv(8, medium="friction"))
        model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, n_epochs=2, seed=5, device="cpu")
        model.learn(total_timesteps=4096)
        return [ep["r"] for ep in model.ep_info_buffer], [ep["l"] for ep in model.ep_info_buffer]

    returns, lengths = run()
    assert len(returns) == 4096 // 100 // 8 * 8  # 40 whole episodes
    assert set(lengths) == {100}
    assert all(np.isfinite(returns))
    assert run()[0] == returns


def test_the_vec_env_gives_each_robot_its_info_and_shares_its_attributes():
    """SB3's VecEnv: each robot's info holds its medium and centroid, a VecMonitor counts its
    episodes, env_method and set_attr reach the robots' one core."""
    venv = VecMonitor(RobotVecEnv(3, medium="friction"))
    venv.seed(4)
    obs = venv.reset()
    for _ in range(100):
        obs, rewards, dones, infos = venv.step(np.zeros((3, obs.shape[1]), np.float32))
    assert [i["medium"] for i in infos] == ["friction"] * 3 and all(np.isfinite(i["x"]) for i in infos)
    assert dones.all() and all("episode" in i for i in infos), "the episodes of 100 steps end; VecMonitor saw them"
    answers = venv.env_method("reset", seed=1)  # one call of the core; its answer for each robot
    assert len(answers) == 3 and answers[0][0].shape == (3, obs.shape[1])
    with pytest.raises(AttributeError, match="no attribute"):
        venv.set_attr("no_such_attribute", 1)
    with pytest.raises(ValueError, match="all of them"):
        venv.venv.set_attr("metadata", {}, indices=[0])


def test_the_sb3_vec_env_gives_its_frames_to_sb3s_render():
    """`get_images` gives each robot's frame; SB3's `render()` tiles them."""
    venv = RobotVecEnv(2, medium="friction", render_mode="rgb_array")
    venv.reset()
    assert venv.render_mode == "rgb_array"
    images = venv.get_images()
    assert len(images) == 2 and all(i.shape == (240, 600, 3) and i.dtype == np.uint8 for i in images)
    tiled = venv.render()
    assert tiled.shape == (480, 600, 3)
    assert RobotVecEnv(2).get_images() == [None, None]


@pytest.mark.parametrize("kwargs", [{}, {"medium": "friction", "obstacles": 2, "distance": 12.0}])
def test_sb3_check_env_passes_on_the_planar_env(kwargs):
    """SB3's checker finds nothing to warn about in the planar target environment."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(mbl.PlanarTargetEnv(**kwargs), warn=True)
