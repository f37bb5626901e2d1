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


# ------------------------------------------------ legend, scale bar, d_ca ring


def _state(**extra: object) -> dict[str, object]:
    """The episode state of the formation after a few steps of thesis scenario 03, without
    the policy's ``d_ca`` (so without the ring) unless ``extra`` gives one."""
    env = gym.make(
        "colavgym/Formation-v0", scenario=THESIS_DIR / "03_give_way.toml", sweep="cable"
    )
    env.reset(seed=0)
    for _ in range(5):
        env.step(env.unwrapped.reference_action())
    state = dict(env.unwrapped.episode_state())
    env.close()
    state.pop("d_ca")
    state.update(extra)
    return state


def test_frame_has_the_legend_naming_odin_and_frigg() -> None:
    from colavgym import render

    state = _state()
    frame = render.render_frame(state, 400, 400)
    entries = render.legend_entries(2, True, False)
    labels = [label for label, _ in entries]
    assert labels[:2] == ["ODIN", "FRIGG"] and "R+R_SYS" in labels
    sprite = render._legend_sprite(entries, 1)
    h, w = sprite.shape[:2]
    # The legend box is at the bottom right, as drawn, with each entry's swatch.
    assert (frame[400 - 6 - h : 400 - 6, 400 - 6 - w : 400 - 6] == sprite).all()
    for _, colour in entries:
        assert (sprite == colour).all(axis=2).any(), colour
    # The vessels in their own colours, which the legend names.
    colours = {tuple(c) for c in frame.reshape(-1, 3)}
    assert set(render.VESSEL_COLOURS) <= colours
    # Without the overlay, no legend.
    bare = render.render_frame(state, 400, 400, overlay=False)
    assert not (bare[400 - 6 - h : 400 - 6, 400 - 6 - w : 400 - 6] == sprite).all()


def test_frame_has_a_scale_bar_of_its_length() -> None:
    from colavgym import render

    state = _state()
    for span, size, length in ((800.0, 400, 200.0), (5000.0, 500, 1000.0)):
        assert render.scale_length(span) == length
        frame = render.render_frame(state, size, size, span)
        bar = (frame == render.SCALE_BAR).all(axis=2)
        # The bar's row, bottom left: `length` metres in pixels, at this span.
        row = size - 7
        run = np.flatnonzero(bar[row, : size // 2])
        assert run.size == round(length * size / span), (span, run.size)
        assert (np.diff(run) == 1).all()


def test_scale_length_is_a_round_quarter_of_the_view() -> None:
    from colavgym.render import scale_length

    assert [scale_length(x) for x in (800.0, 1000.0, 90.0, 1e6)] == [
        200.0,
        200.0,
        20.0,
        200000.0,
    ]
    assert scale_length(math.inf) == scale_length(-1.0) == 1.0


def test_d_ca_ring_is_drawn_at_d_ca_plus_the_system_radius() -> None:
    from colavgym import render

    plain = _state()
    ringed = _state(d_ca=300.0)
    a = render.render_frame(plain, 400, 400, overlay=False)
    b = render.render_frame(ringed, 400, 400, overlay=False)
    rows, cols = np.nonzero((a != b).any(axis=2))
    assert rows.size > 100
    m_per_px = render.DEFAULT_SPAN / 400
    radius_px = (300.0 + float(plain["system_radius"])) / m_per_px
    # Every changed pixel is on the ring round the barycenter (the frame's centre).
    dist = np.hypot(rows - 200.0, cols - 200.0)
    assert np.abs(dist - radius_px).max() <= 1.5
    assert render.legend_entries(2, True, True)[-1] == ("D_CA+R_SYS", render.DCA)


def test_obstacle_drawn_with_its_radius_and_inflated_circle() -> None:
    from colavgym import render

    state = _state(obstacles=np.array([[100.0, 0.0, 0.0, 0.0, 40.0]]))
    state["vision_cones"] = np.zeros((1, 5))
    p_b = np.asarray(state["barycenter"])
    state["obstacles"][0, :2] += p_b
    frame = render.render_frame(state, 400, 400, overlay=False)
    m_per_px = render.DEFAULT_SPAN / 400
    row = 200 - 100.0 / m_per_px  # north of the barycenter
    red = np.nonzero((frame == render.OBSTACLE).all(axis=2))
    dist = np.hypot(red[0] - row, red[1] - 200.0)
    assert abs(dist.max() - 40.0 / m_per_px) <= 1.0
    inflated = np.nonzero((frame == render.INFLATED).all(axis=2))
    d = np.hypot(inflated[0] - row, inflated[1] - 200.0)
    want = (40.0 + float(state["system_radius"])) / m_per_px
    assert d.size > 50 and np.median(np.abs(d - want)) <= 0.6


def test_env_frames_carry_the_policys_d_ca() -> None:
    import gymnasium as gym

    env = gym.make("colavgym/Formation-v0", render_mode="rgb_array")
    env.reset(seed=0)
    state = env.unwrapped.episode_state()
    # The reference policy's default, the thesis' 300 m: the ring the frames draw.
    assert state["d_ca"] == 300.0
