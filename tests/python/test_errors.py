"""Bad input raises the right exception with a message that says what, where and what was
expected; nothing is stepped, and the env keeps working afterwards."""

from __future__ import annotations

from pathlib import Path

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from colavgym import ColavError, ConfigError, InvalidInputError, _native
from conftest import SINGLE_SCENARIO, THESIS_DIR


def _vec(env_id: str = "colavgym/Formation-v0", n: int = 3) -> gym.vector.VectorEnv:
    vec = gym.make_vec(env_id, num_envs=n)
    vec.reset(seed=0)
    return vec


def _still_works(vec: gym.vector.VectorEnv) -> None:
    obs, *_ = vec.step(np.zeros(vec.action_space.shape, np.float32))
    assert obs.shape == vec.observation_space.shape and np.all(np.isfinite(obs))


def test_hierarchy() -> None:
    assert issubclass(InvalidInputError, ValueError)
    assert issubclass(ConfigError, InvalidInputError)
    assert issubclass(InvalidInputError, ColavError)
    assert not issubclass(ColavError, ValueError)


@pytest.mark.parametrize(
    ("shape", "expected"), [((3, 3), "(3, 2)"), ((2, 2), "(3, 2)"), ((6,), "(3, 2)")]
)
def test_wrong_action_shape(shape: tuple[int, ...], expected: str) -> None:
    vec = _vec()
    with pytest.raises(InvalidInputError, match="shape") as e:
        vec.step(np.zeros(shape, np.float32))
    assert expected in str(e.value) and str(shape) in str(e.value)
    _still_works(vec)


@pytest.mark.parametrize("dtype", [np.int64, np.bool_, np.complex64, object])
def test_wrong_action_dtype(dtype: type) -> None:
    vec = _vec()
    with pytest.raises(InvalidInputError, match="dtype") as e:
        vec.step(np.zeros((3, 2), dtype))
    assert "float32" in str(e.value)
    _still_works(vec)


def test_native_step_takes_only_float32() -> None:
    native = _native.NativeVecEnv(2)
    native.reset(seed=0)
    with pytest.raises(InvalidInputError, match="dtype float64, expected float32"):
        native.step(np.zeros((2, 2)))
    with pytest.raises(
        InvalidInputError, match=r"shape \(2, 2, 1\), expected \(2, 2\)"
    ):
        native.step(np.zeros((2, 2, 1), np.float32))
    with pytest.raises(InvalidInputError, match=r"numpy\.ndarray"):
        native.step([[0.0, 0.0], [0.0, 0.0]])
    # A non-contiguous float32 view is fine.
    native.step(np.zeros((2, 4), np.float32)[:, ::2])


def test_float64_actions_are_converted() -> None:
    vec = _vec()
    a = vec.step(np.zeros((3, 2)))[0]
    b = _vec().step(np.zeros((3, 2), np.float32))[0]
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_actions_step_nothing(bad: float) -> None:
    vec, twin = _vec(), _vec()
    actions = np.full((3, 2), 0.25, np.float32)
    broken = actions.copy()
    broken[1, 0] = bad
    with pytest.raises(InvalidInputError) as e:
        vec.step(broken)
    msg = str(e.value)
    assert "env 1" in msg and "component 0" in msg and "finite" in msg
    # Nothing was stepped: the env continues exactly like its twin.
    for _ in range(3):
        a, b = vec.step(actions), twin.step(actions)
        for x, y in zip(a[:4], b[:4], strict=True):
            np.testing.assert_array_equal(x, y)


def test_single_env_bad_actions() -> None:
    env = gym.make("colavgym/SingleUSV-v0")
    env.reset(seed=0)
    with pytest.raises(InvalidInputError, match=r"shape \(3,\), expected \(2,\)"):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(InvalidInputError, match="NaN"):
        env.step(np.array([np.nan, 0.0], np.float32))
    env.step(np.zeros(2, np.float32))


def test_reset_options_not_a_dict() -> None:
    vec = _vec()
    with pytest.raises(InvalidInputError, match=r"options = \[1\] \(expected a dict"):
        vec.reset(options=[1])  # type: ignore[arg-type]
    _still_works(vec)


@pytest.mark.parametrize(
    ("mask", "match"),
    [
        (np.ones(2, bool), r"shape \(2,\), expected \(3,\)"),
        (np.ones(3, np.int64), "numpy bool array"),
        ([True, True, True], "numpy bool array"),
        (np.zeros(3, bool), "selects no env"),
    ],
)
def test_bad_reset_mask(mask: object, match: str) -> None:
    vec = _vec()
    with pytest.raises(InvalidInputError, match=match):
        vec.reset(options={"reset_mask": mask})
    _still_works(vec)


@pytest.mark.parametrize(
    ("seed", "match"),
    [
        (-1, "out of range"),
        (2**64, "out of range"),
        (1.5, "expected None, an int"),
        ([1, 2], "2 entries"),
    ],
)
def test_bad_seeds(seed: object, match: str) -> None:
    vec = _vec()
    with pytest.raises(InvalidInputError, match=match):
        vec.reset(seed=seed)  # type: ignore[arg-type]
    _still_works(vec)


def test_unknown_keyword() -> None:
    # A keyword that is not an argument is Python's TypeError (test_interop.py); an
    # unknown key inside a known argument's value is a wrong value: ConfigError.
    with pytest.raises(TypeError, match="'colour'") as e:
        gym.make("colavgym/Formation-v0", colour="red")
    assert "action_level" in str(e.value) and "observed_obstacles" in str(e.value)
    with pytest.raises(TypeError, match="'colour'"):
        gym.make_vec("colavgym/SingleUSV-v0", num_envs=2, colour="red")
    with pytest.raises(ConfigError, match="k_fff"):
        gym.make("colavgym/Formation-v0", usv={"autopilot": {"k_fff": 1.0}})
    with pytest.raises(ConfigError, match="reward"):
        gym.make("colavgym/Formation-v0", reward={"speeding": 1.0})
    with pytest.raises(ConfigError, match="num_vessels is fixed"):
        gym.make("colavgym/Formation-v0", num_vessels=1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"action_level": "rudder"}, "'rudder'.*guidance"),
        ({"suite": "pirates"}, "pirates"),
        ({"suite": {"tcpa_range": [100.0, 50.0]}}, "tcpa_range"),
        ({"dt": float("nan")}, "dt"),
        ({"observed_obstacles": 99}, "observed_obstacles"),
        ({"autoreset_mode": "sometimes"}, "autoreset_mode"),
        ({"num_threads": -1}, "num_threads"),  # 0 is "one per core", as in the CLI
        ({"render_mode": "human"}, "render_mode"),
        ({"render_size": (0, 10)}, "render_size"),
    ],
)
def test_bad_arguments(kwargs: dict, match: str) -> None:
    with pytest.raises(InvalidInputError, match=match):
        gym.make_vec("colavgym/Formation-v0", num_envs=2, **kwargs)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda s: s.replace("duration = 60.0\n", ""), "duration"),
        (lambda s: s.replace("radius = 5.0", "radius = 5.0\ncolour = 1"), "colour"),
        (lambda s: s.replace("speed = 2.0", "speed = nan"), r"obstacles\[0\]\.speed"),
        (lambda s: s.replace("[path]", "[path"), "TOML|expected|invalid"),
        (lambda s: s + "[config]\ndtt = 0.1\n", "dtt"),
    ],
)
def test_malformed_scenario_file(tmp_path: Path, edit: object, match: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(edit(SINGLE_SCENARIO))  # type: ignore[operator]
    with pytest.raises(ConfigError, match=match) as e:
        gym.make("colavgym/SingleUSV-v0", scenario=path)
    assert "bad.toml" in str(e.value)
    with pytest.raises(ConfigError, match=r"bad\.toml"):
        colavgym.load_scenario(path)
    good = tmp_path / "good.toml"
    good.write_text(SINGLE_SCENARIO)
    env = gym.make("colavgym/SingleUSV-v0", scenario=good)
    env.reset(seed=0)
    env.step(env.action_space.sample())


def test_scenario_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"missing\.toml"):
        gym.make("colavgym/Formation-v0", scenario=tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match="num_vessels = 2, expected 1"):
        gym.make("colavgym/SingleUSV-v0", scenario=THESIS_DIR / "03_give_way.toml")
    with pytest.raises(ConfigError, match="not both"):
        gym.make(
            "colavgym/Formation-v0",
            scenario=THESIS_DIR / "03_give_way.toml",
            suite="static",
        )
    with pytest.raises(ConfigError, match="empty"):
        gym.make("colavgym/Formation-v0", scenario=[])


def test_vessels_overlapping_at_the_start_are_refused(tmp_path: Path) -> None:
    # Before: a 0-step episode (an inter-vessel collision on the first step) instead of the
    # refusal an obstacle on a hull gets. The formation error cancels the 20 m slot: both
    # hulls start on the barycenter.
    path = tmp_path / "overlap.toml"
    text = (THESIS_DIR / "03_give_way.toml").read_text()
    path.write_text(text + "\n[start]\nformation_error = [0.0, -20.0]\n")
    with pytest.raises(ConfigError, match=r"vessels 0 and 1 overlap at t = 0") as e:
        gym.make("colavgym/Formation-v0", scenario=path)
    message = str(e.value)
    assert "are 0 m apart" in message, message
    assert "expected at least 2 · vessel_radius = 10 m" in message, message
    # Hulls 20 m apart (a 10 m slot) are clear of each other: accepted.
    path.write_text(text + "\n[start]\nformation_error = [0.0, -10.0]\n")
    gym.make("colavgym/Formation-v0", scenario=path).reset(seed=0)


def test_episode_state_index() -> None:
    vec = _vec()
    with pytest.raises(
        InvalidInputError, match=r"env index 3 is out of range \(expected 0..3\)"
    ):
        vec.unwrapped.episode_state(3)


def test_a_rust_panic_is_a_colav_error() -> None:
    with pytest.raises(ColavError, match="internal error in _panic: boom"):
        _native._panic("boom")
    # The interpreter and the envs are fine afterwards.
    _still_works(_vec())
