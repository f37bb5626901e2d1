"""rgb_array rendering: shape, dtype and content (its cost is measured by ``make bench``)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from colavgym.render import MODE_COLOURS, OBSTACLE, tension_colour
from conftest import THESIS_DIR


def test_single_env_render(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array", render_size=(320, 240))
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    env.step(env.action_space.sample())
    assert env.render().shape == (240, 320, 3)


def test_vector_env_render() -> None:
    vec = gym.make_vec(
        "colavgym/SingleUSV-v0",
        num_envs=3,
        render_mode="rgb_array",
        render_indices=range(3),
    )
    vec.reset(seed=0)
    frames = vec.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    assert all(f.shape == (400, 400, 3) and f.dtype == np.uint8 for f in frames)


def test_frame_shows_sweep_obstacle_cone_and_mode() -> None:
    # The thesis' file sets its straight sweep span; here the env tows the cable.
    env = gym.make(
        "colavgym/Formation-v0",
        scenario=THESIS_DIR / "03_give_way.toml",
        render_mode="rgb_array",
        sweep="cable",
    )
    env.reset(seed=0)
    state = env.unwrapped.episode_state()
    while state["mode"] == 0 and state["time"] < 300:
        env.step(env.unwrapped.reference_action())
        state = env.unwrapped.episode_state()
    assert state["mode"] == 1 and state["vision_cones"][0, 4] == 1.0
    frame = env.render()
    colours = {tuple(c) for c in frame.reshape(-1, 3)}
    # The towed cable, each segment in the colour of its tension's share of the load.
    wll = state["cable_working_load"]
    cable = {tuple(tension_colour(t / wll)) for t in state["cable_tensions"]}
    assert len(state["cable"]) == 9 and cable & colours and OBSTACLE in colours
    assert tuple(frame[0, 0]) == MODE_COLOURS[1]
    assert len(colours) > 8


def test_drawn_cones_are_the_policys_with_delta() -> None:
    """Thesis scenario 07 sets ``delta``: the cone drawn is the one the policy built, with
    its δ-tuned α₀ (5.31), not one recomputed with the default α₀ = π/8."""
    env = gym.make(
        "colavgym/Formation-v0", scenario=THESIS_DIR / "07_give_way_delta_150.toml"
    )
    env.reset(seed=0)
    state = env.unwrapped.episode_state()
    assert not state["vision_cones"].any()  # no decision yet
    while state["mode"] == 0 and state["time"] < 300:
        env.step(env.unwrapped.reference_action())
        state = env.unwrapped.episode_state()
    assert state["mode"] == 1
    _bearing, half_width, distance, in_range, active = state["vision_cones"][0]
    assert in_range == 1.0 and active == 1.0
    inflated = state["obstacles"][0, 4] + state["system_radius"]
    alpha0 = half_width - math.asin(min(1.0, inflated / distance))
    assert 0.0 < alpha0 < math.pi / 2
    assert abs(alpha0 - math.pi / 8) > 0.02, alpha0


def test_render_without_mode_warns_and_returns_none() -> None:
    import pytest

    env = gym.make("colavgym/Formation-v0")
    env.reset(seed=0)
    with pytest.warns(UserWarning):
        assert env.render() is None
