"""Rendering: the frames the compiled core draws (``render_mode="rgb_array"``), Gymnasium's
render check and RecordVideo on them, a pygame window (``"human"``) on SDL's dummy video driver,
and the refusals."""

from __future__ import annotations

import os
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import microbot_locomotion as mbl

SAND = [240, 228, 196]   # experiments::plot::SUBSTRATE_SHADE
FLUID = [226, 232, 240]  # experiments::plot::FLUID_SHADE


def frames_of(seed, steps, **kwargs):
    env = mbl.RobotEnv(render_mode="rgb_array", **kwargs)
    env.reset(seed=seed)
    out = [env.render()]
    for t in range(steps):
        env.step(np.array([np.sin(t / 3), np.cos(t / 3)], np.float32))
        out.append(env.render())
    return out


def test_a_frame_is_a_uint8_picture_of_the_medium():
    """A (height, width, 3) uint8 array; the fluid's shade above the robot in the fluid, the sand
    band under it on the substrate (the colours of the figures)."""
    fluid, dry = frames_of(0, 0, medium="viscous")[0], frames_of(0, 0, medium="friction")[0]
    assert fluid.shape == (240, 600, 3) and fluid.dtype == np.uint8
    assert fluid[5, 5].tolist() == FLUID
    assert dry[150, 5].tolist() == SAND and fluid[150, 5].tolist() != SAND
    small = mbl.RobotEnv(render_mode="rgb_array", width=320, height=96)
    small.reset(seed=0)
    assert small.render().shape == (96, 320, 3)


def test_frames_follow_the_robot_and_repeat_with_the_seed():
    """The robot moves, so the frames change; the same seed draws the same frames bit for bit."""
    a, b = frames_of(3, 20, medium="friction"), frames_of(3, 20, medium="friction")
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0], a[-1])


def test_no_render_mode_renders_nothing_and_an_unknown_one_is_refused():
    env = mbl.RobotEnv()
    env.reset(seed=0)
    assert env.render() is None
    with pytest.raises(ValueError, match="render_mode.*'rgb_array', 'human'.*'ansi'"):
        mbl.RobotEnv(render_mode="ansi")
    with pytest.raises(ValueError, match="width"):
        mbl.RobotEnv(render_mode="rgb_array", width=8)
    with pytest.raises(TypeError, match="height"):
        mbl.RobotEnv(render_mode="rgb_array", height=240.0)
    with pytest.raises(ValueError, match="render_mode"):
        mbl.RobotVectorEnv(2, render_mode="human")


def test_gymnasium_check_env_passes_its_render_check(monkeypatch):
    """Gymnasium's checker renders the env and makes it anew in each declared render mode
    (human among them: on SDL's dummy driver; pygame needed). Without pygame, its check of the
    rgb_array frames alone."""
    try:
        import pygame  # noqa: F401
    except ImportError:
        from gymnasium.utils.passive_env_checker import env_render_passive_checker

        env = gym.make("microbot/Robot-v0", render_mode="rgb_array", medium="friction").unwrapped
        env.reset(seed=0)
        env_render_passive_checker(env)
        return
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gym.make("microbot/Robot-v0", render_mode="rgb_array", medium="friction").unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    assert [str(w.message) for w in caught] == []


def test_the_vector_env_renders_one_frame_per_robot():
    venv = gym.make_vec("microbot/Robot-v0", num_envs=3, render_mode="rgb_array", medium="friction")
    venv.reset(seed=1)
    frames = venv.render()
    assert len(frames) == 3 and all(f.shape == (240, 600, 3) for f in frames)
    assert not np.array_equal(frames[0], frames[1]), "three robots, three starts"


def test_record_video_writes_a_video(tmp_path):
    pytest.importorskip("moviepy")
    env = gym.wrappers.RecordVideo(
        gym.make("microbot/Robot-v0", render_mode="rgb_array", medium="friction"),
        str(tmp_path / "videos"), episode_trigger=lambda e: True, disable_logger=True,
    )
    env.reset(seed=0)
    for _ in range(30):
        env.step(env.action_space.sample())
    env.close()
    videos = sorted((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_human_mode_shows_each_step_in_a_window(monkeypatch):
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    env = gym.make("microbot/Robot-v0", render_mode="human", medium="viscous")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    screen = pygame.display.get_surface()
    assert screen.get_size() == (600, 240)
    assert list(screen.get_at((5, 5)))[:3] == FLUID, "the window shows the frame rgb_array would give"
    env.close()
    assert pygame.display.get_surface() is None


def test_human_mode_without_a_display_says_so(monkeypatch):
    pytest.importorskip("pygame")
    if not sys.platform.startswith("linux"):
        pytest.skip("a display is Linux's question")
    for k in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(k, raising=False)
    env = mbl.RobotEnv(render_mode="human")
    with pytest.raises(RuntimeError, match="needs a display.*rgb_array"):
        env.reset(seed=0)


def test_human_mode_without_pygame_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)
    env = mbl.RobotEnv(render_mode="human")
    with pytest.raises(gym.error.DependencyNotInstalled, match=r"microbot-locomotion\[human\]"):
        env.reset(seed=0)
