"""How colavgym answers other libraries' probing: built-in scenarios by name, unknown
constructor keywords as Python's ``TypeError``, unknown reset options ignored with one
warning, the vector env drawing only ``render_indices``, the frame overlay, and
TorchRL's ``GymEnv`` + ``check_env_specs`` (where torchrl is installed)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from colavgym import _native, cli
from colavgym.render import TEXT, closest_distance, overlay_text, render_frame
from colavgym.vector import FormationVectorEnv
from conftest import THESIS_DIR

THESIS = sorted(p.stem for p in THESIS_DIR.glob("*.toml"))

# ------------------------------------------------------------ built-in scenarios


def test_builtin_names_are_the_thesis_files_and_run_like_them() -> None:
    names = [n for n, _ in _native.builtin_scenarios()]
    assert [n for n in names if n.startswith("thesis/")] == [
        f"thesis/{s}" for s in THESIS
    ]
    assert any(n.startswith("examples/") for n in names)
    by_name = gym.make("colavgym/Formation-v0", scenario="thesis/05_head_on")
    by_file = gym.make("colavgym/Formation-v0", scenario=THESIS_DIR / "05_head_on.toml")
    a, _ = by_name.reset(seed=3)
    b, _ = by_file.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    for _ in range(5):
        sa = by_name.step(by_name.unwrapped.reference_action())
        sb = by_file.step(by_file.unwrapped.reference_action())
        np.testing.assert_array_equal(sa[0], sb[0])
        assert sa[1] == sb[1]


def test_every_example_scenario_makes_its_env() -> None:
    for name, description in _native.builtin_scenarios():
        assert description, name
        spec = _native.load_scenario(name)
        env_id = ("colavgym/SingleUSV-v0", "colavgym/Formation-v0")[
            spec["num_vessels"] - 1
        ]
        env = gym.make(env_id, scenario=name)
        env.reset(seed=0)
        env.step(env.unwrapped.reference_action())


def test_an_unknown_name_lists_the_builtin_ones() -> None:
    with pytest.raises(_native.ConfigError) as e:
        gym.make("colavgym/Formation-v0", scenario="thesis/05_head_of")
    msg = str(e.value)
    assert '"thesis/05_head_of"' in msg
    assert all(n in msg for n, _ in _native.builtin_scenarios())
    with pytest.raises(_native.ConfigError, match="thesis/01_ideal_static"):
        _native.builtin_scenario_text("nowhere")


def test_scenarios_command_lists_and_shows(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [ln.split()[0] for ln in lines] == [
        n for n, _ in _native.builtin_scenarios()
    ]
    assert cli.main(["scenarios", "--show", "thesis/05_head_on"]) == 0
    shown = capsys.readouterr().out
    assert shown == (THESIS_DIR / "05_head_on.toml").read_text(encoding="utf-8")
    assert cli.main(["scenarios", "--show", "thesis/5"]) == 2
    assert "thesis/05_head_on" in capsys.readouterr().err


# ------------------------------------------------------------ keyword probing


@pytest.mark.parametrize("make", ["single", "vector", "class"])
def test_unknown_keyword_is_a_type_error_naming_it_and_the_accepted(make: str) -> None:
    with pytest.raises(TypeError) as e:
        if make == "single":
            gym.make("colavgym/Formation-v0", frameskip=4)
        elif make == "vector":
            gym.make_vec("colavgym/Formation-v0", num_envs=2, frameskip=4)
        else:
            FormationVectorEnv(2, frameskip=4)
    msg = str(e.value)
    # TorchRL's GymEnv retries without frameskip on exactly this wording.
    assert "unexpected keyword argument 'frameskip'" in msg
    assert "render_mode" in msg and "decision_interval" in msg
    assert not isinstance(e.value, _native.ColavError)


def test_a_wrong_value_of_a_known_keyword_stays_a_config_error() -> None:
    with pytest.raises(_native.ConfigError, match="action_level"):
        gym.make("colavgym/Formation-v0", action_level="rudder")
    with pytest.raises(_native.ConfigError, match="render_overlay"):
        gym.make("colavgym/Formation-v0", render_overlay="yes")


# ------------------------------------------------------------ reset options


def test_unknown_reset_options_are_ignored_with_one_warning_per_key() -> None:
    env = gym.make("colavgym/Formation-v0").unwrapped
    twin = gym.make("colavgym/Formation-v0").unwrapped
    with pytest.warns(UserWarning, match=r"'junk'.*ignored") as w:
        a, _ = env.reset(seed=1, options={"junk": 1})
    assert len(w) == 1
    b, _ = twin.reset(seed=1)
    np.testing.assert_array_equal(a, b)
    # The same key again: no second warning; a new key (with a '%'): one.
    with pytest.warns(UserWarning, match=r"'a%d'") as w:
        env.reset(seed=1, options={"junk": 2, "a%d": 0})
    assert len(w) == 1


def test_vector_reset_keeps_reset_mask_and_ignores_the_rest() -> None:
    vec = gym.make_vec("colavgym/SingleUSV-v0", num_envs=3)
    twin = gym.make_vec("colavgym/SingleUSV-v0", num_envs=3)
    vec.reset(seed=4)
    twin.reset(seed=4)
    mask = np.array([False, True, False])
    with pytest.warns(UserWarning, match=r"'seeds'.*accepted: 'reset_mask'"):
        a, _ = vec.reset(options={"seeds": [1, 2, 3], "reset_mask": mask})
    b, _ = twin.reset(options={"reset_mask": mask})
    np.testing.assert_array_equal(a, b)
    with pytest.raises(_native.InvalidInputError, match="reset_mask"):
        vec.reset(options={"reset_mask": np.ones(2, bool)})


# ------------------------------------------------------------ rendering


def test_vector_render_draws_render_indices_only() -> None:
    kw = {"render_mode": "rgb_array", "render_size": (64, 48)}
    vec = gym.make_vec("colavgym/SingleUSV-v0", num_envs=4, **kw)
    vec.reset(seed=0)
    frames = vec.render()
    assert isinstance(frames, tuple) and len(frames) == 1
    vec.unwrapped.render_indices = [3, 1]
    three, one = vec.render()
    single = gym.make("colavgym/SingleUSV-v0", **kw)
    single.reset(seed=3)  # env 3 of the vector env seeded 0 is the single env seeded 3
    np.testing.assert_array_equal(three, single.render())
    assert not np.array_equal(three, one)
    for bad in ([4], [], [True], "0"):
        with pytest.raises(_native.ConfigError, match="render_indices"):
            vec.unwrapped.render_indices = bad
    with pytest.raises(_native.ConfigError, match="render_indices"):
        FormationVectorEnv(2, render_indices=[2])


def test_overlay_states_time_mode_and_closest_distance() -> None:
    env = gym.make("colavgym/Formation-v0", scenario="thesis/05_head_on")
    env.reset(seed=0)
    for _ in range(3):
        env.step(env.unwrapped.reference_action())
    state = env.unwrapped.episode_state()
    d = float(np.hypot(*(state["obstacles"][0, :2] - state["barycenter"])))
    assert closest_distance(state) == d
    assert overlay_text(state) == (
        f"T {state['time']:.1f} S  PATH FOLLOWING  D_MIN {d:.1f} M"
    )
    with_text = render_frame(state, 400, 400)
    plain = render_frame(state, 400, 400, overlay=False)
    differs = np.any(with_text != plain, axis=2)
    rows, cols = np.nonzero(differs)
    # The text sits in a strip at the top left, inside the mode border, 2 px per glyph
    # pixel; the scale bar and the legend at the bottom; nothing in between.
    top = rows < 200
    assert rows[top].min() >= 5 and rows[top].max() < 5 + 14 and cols[top].min() >= 5
    assert (rows[~top] >= 300).all()
    assert (with_text[differs] == TEXT).all(axis=1).any()
    no_obstacles = {**state, "obstacles": np.zeros((0, 5))}
    assert overlay_text(no_obstacles).endswith("D_MIN -")


# ------------------------------------------------------------ TorchRL


def test_torchrl_gym_env_passes_check_env_specs() -> None:
    pytest.importorskip("torchrl")
    from torchrl.envs import GymEnv
    from torchrl.envs.utils import check_env_specs

    env = GymEnv("colavgym/Formation-v0")
    check_env_specs(env, seed=0)
    rollout = env.rollout(5)
    assert rollout["next", "reward"].shape[0] == 5
    env.close()
