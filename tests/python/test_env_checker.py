"""Gymnasium's env checker passes for every registered id and action level, with every
warning of the passive checker an error (pytest.ini: filterwarnings = error)."""

from __future__ import annotations

import warnings

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env


@pytest.mark.parametrize("action_level", colavgym.ACTION_LEVELS)
def test_check_env(env_id: str, action_level: str) -> None:
    env = gym.make(env_id, action_level=action_level)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def test_registration_gives_the_documented_envs() -> None:
    for env_id, vessels in zip(colavgym.ENV_IDS, (2, 1), strict=True):
        spec = gym.spec(env_id)
        assert isinstance(spec.entry_point, str)
        assert isinstance(spec.vector_entry_point, str)
        env = gym.make(env_id)
        assert isinstance(env.unwrapped, colavgym.ColavEnv)
        assert env.unwrapped.num_vessels == vessels
        assert env.unwrapped.__doc__ and "Observation Space" in env.unwrapped.__doc__
        vec = gym.make_vec(env_id, num_envs=2)
        assert isinstance(vec, gym.vector.VectorEnv)
        assert isinstance(vec.unwrapped, colavgym.ColavVectorEnv)
        assert not isinstance(vec, gym.vector.SyncVectorEnv)
        assert vec.metadata["autoreset_mode"] is gym.vector.AutoresetMode.NEXT_STEP


@pytest.mark.parametrize(
    ("action_level", "dims"),
    [("guidance", (2, 2)), ("vessel", (4, 2)), ("actuator", (4, 2))],
)
def test_spaces(env_id: str, action_level: str, dims: tuple[int, int]) -> None:
    vec = gym.make_vec(
        env_id, num_envs=3, action_level=action_level, observed_obstacles=2
    )
    a = dims[0] if env_id.endswith("Formation-v0") else dims[1]
    assert vec.single_action_space == gym.spaces.Box(-1, 1, (a,), np.float32)
    assert vec.action_space.shape == (3, a)
    assert vec.single_observation_space.shape == (23 + 9 * 2,)
    assert vec.single_observation_space.dtype == np.float32
    assert vec.observation_space.shape == (3, 23 + 9 * 2)
    assert len(vec.unwrapped.observation_names) == 23 + 9 * 2
    obs, info = vec.reset(seed=0)
    assert obs in vec.observation_space and info == {}


def test_config_keywords_reach_the_native_config(env_id: str) -> None:
    env = gym.make(
        env_id,
        dt=0.05,
        reward={"collision": 50.0},
        usv={"autopilot": {"k_f": 0.4}},
        observed_obstacles=3,
        action_level="vessel",
    )
    cfg = env.unwrapped.config
    assert cfg["dt"] == 0.05
    assert cfg["reward"]["collision"] == 50.0
    assert cfg["reward"]["goal"] == colavgym.default_config()["reward"]["goal"]
    assert cfg["usv"]["autopilot"]["k_f"] == 0.4
    assert cfg["observed_obstacles"] == 3
    assert env.unwrapped.action_level == "vessel"


def test_suite_selects_encounter_kinds() -> None:
    for suite in (
        "head_on",
        ["static", "overtaking"],
        {"kinds": ["traffic"], "max_obstacles": 3},
    ):
        vec = gym.make_vec("colavgym/Formation-v0", num_envs=4, suite=suite)
        vec.reset(seed=1)
        counts = [len(vec.unwrapped.episode_state(i)["obstacles"]) for i in range(4)]
        if suite == "head_on" or isinstance(suite, list):
            assert counts == [1, 1, 1, 1]
        else:
            assert all(2 <= c <= 3 for c in counts)
