"""Shared fixtures of the colavgym Python tests."""

from __future__ import annotations

from pathlib import Path

import colavgym
import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
THESIS_DIR = REPO / "env" / "src" / "scenario" / "thesis"

#: Short, eventful episodes: 4 s agent steps, 240 s episodes, so random actions collide
#: or time out within a few dozen steps and autoresets happen early.
SHORT = {
    "suite": {"duration": 240.0, "tcpa_range": [60.0, 200.0]},
    "decision_interval": 4.0,
}

SINGLE_SCENARIO = """\
name = "tiny"
duration = 60.0
num_vessels = 1
[path]
waypoints = [[0.0, 0.0], [1000.0, 0.0]]
speed = 5.0
[[obstacles]]
position = [400.0, 10.0]
course_deg = 180.0
speed = 2.0
radius = 5.0
behaviour = "random_maneuver"
"""


@pytest.fixture(params=colavgym.ENV_IDS)
def env_id(request: pytest.FixtureRequest) -> str:
    return request.param


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def random_actions(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    return rng.uniform(-1.0, 1.0, shape).astype(np.float32)
