"""The planar robot steering to a target, from Python: Gymnasium's checker, seeding, the reward
as progress, obstacles no sphere enters, and the refusals."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import microbot_locomotion as mbl


@pytest.mark.parametrize("kwargs", [{}, {"medium": "friction"}, {"medium": "friction", "obstacles": 3, "distance": 12.0},
                                    {"pairwise": "rpy", "spheres": 4}, {"flow_speed": 0.07, "kt": 1e-4}])
def test_gymnasium_check_env_passes(kwargs):
    env = mbl.PlanarTargetEnv(**kwargs)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    assert [str(w.message) for w in caught] == [], kwargs


def test_the_reward_is_progress_and_the_seed_repeats_the_course():
    def run(seed):
        env = gym.make("microbot/PlanarTarget-v0", medium="friction", max_steps=60)
        obs, info = env.reset(seed=seed)
        assert obs.shape == (6,) and np.isclose(obs[3], 1.0)
        rng = np.random.default_rng(1)
        trace = [obs]
        for _ in range(60):
            before = np.linalg.norm(info["target"] - info["positions"].mean(axis=0))
            obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
            trace.append(obs)
            if not (term or trunc):
                after = np.linalg.norm(info["target"] - info["positions"].mean(axis=0))
                assert r == pytest.approx(before - after, abs=1e-6)
        assert trunc, "cut at max_steps"
        return np.array(trace)

    assert np.array_equal(run(4), run(4))
    assert not np.array_equal(run(4), run(5))


def test_no_sphere_ends_a_step_inside_an_obstacle():
    env = mbl.PlanarTargetEnv(medium="friction", obstacles=4, obstacle_radius=1.4, distance=12.0, max_steps=300)
    _, info = env.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(300):
        _, _, term, trunc, info = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        gaps = np.linalg.norm(info["positions"][:, None, :] - info["obstacles"][None, :, :], axis=2) - 1.4 - 0.1
        assert gaps.min() >= 0.0
        if term or trunc:
            env.reset()


@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        ({"medium": "honey"}, ValueError, ["medium", "friction"]),
        ({"pairwise": "stokeslet"}, ValueError, ["pairwise", "rpy"]),
        ({"distance": -1.0}, ValueError, ["target.distance"]),
        ({"success_radius": 20.0}, ValueError, ["target.success_radius"]),
        ({"obstacles": 2, "obstacle_radius": 2.5}, ValueError, ["target.obstacle_radius"]),
        ({"spheres": 2}, ValueError, ["spheres"]),
        ({"medium": "viscous", "friction": [1, 1, 1]}, ValueError, ["friction"]),
        ({"friction": [1.0, -1.0, 1.0], "medium": "friction"}, ValueError, ["coefficients"]),
        ({"max_steps": 0}, ValueError, ["max_steps"]),
        ({"medium": "friction", "flow_speed": 0.1}, ValueError, ["flow", "viscous fluid"]),
        ({"kt": -1e-3}, ValueError, ["kt"]),
        ({"flow_speed": float("nan")}, ValueError, ["flow_speed"]),
    ],
)
def test_bad_arguments_are_refused_by_name(kwargs, error, words):
    with pytest.raises(error) as e:
        mbl.PlanarTargetEnv(**kwargs)
    assert all(w in str(e.value) for w in words), str(e.value)


def test_a_shore_course_starts_in_the_fluid_with_the_target_on_the_substrate_beyond():
    """medium="shore": each course its own straight shore across the way, `shore_at` of it
    along; the start on the fluid side, the target beyond; Gymnasium's checker passes; a shore
    only for that medium."""
    env = mbl.PlanarTargetEnv(medium="shore", shore_at=0.4, distance=6.0)
    shores = []
    for seed in (0, 1):
        _, info = env.reset(seed=seed)
        n, c = info["shore"]["normal"], info["shore"]["offset"]
        start = info["positions"].mean(axis=0)
        assert np.all(info["positions"] @ n < c), "the start is in the fluid"
        assert info["target"] @ n > c, "the target is beyond the shore"
        assert (c - start @ n) == pytest.approx(0.4 * 6.0, rel=1e-9)
        shores.append(c)
    assert shores[0] != shores[1]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(mbl.PlanarTargetEnv(medium="shore"), skip_render_check=True)
    assert [str(w.message) for w in caught] == []
    with pytest.raises(ValueError, match="shore_at"):
        mbl.PlanarTargetEnv(medium="friction", shore_at=0.5)
    with pytest.raises(ValueError, match="target.shore"):
        mbl.PlanarTargetEnv(medium="shore", shore_at=1.5)
    assert "shore" not in mbl.PlanarTargetEnv().reset(seed=0)[1]


def test_a_flow_carries_the_robot_and_noise_repeats_with_the_seed():
    """flow_speed: holding its shape, the robot drifts by flow_speed·Δt a step along
    flow_direction; kt: thermal noise, the same for the same seed, not the quiet course."""
    env = mbl.PlanarTargetEnv(flow_speed=0.07, flow_direction=1.0, max_steps=50)
    _, info = env.reset(seed=3)
    start = info["positions"].mean(axis=0)
    for t in range(1, 21):
        _, _, _, _, info = env.step(np.zeros(3, np.float32))
        carried = 0.07 * 0.1 * t * np.array([np.cos(1.0), np.sin(1.0)])
        assert np.allclose(info["positions"].mean(axis=0) - start, carried, atol=1e-9)

    def run(kt, seed):
        env = mbl.PlanarTargetEnv(kt=kt, max_steps=50)
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for t in range(30):
            trace.append(env.step(np.full(3, np.sin(t), np.float32))[0])
        return np.array(trace)

    assert np.array_equal(run(1e-3, 4), run(1e-3, 4))
    assert not np.array_equal(run(1e-3, 4), run(0.0, 4))
