"""examples/train_rllib.py: RLlib PPO (new API stack) for a few iterations.

Single agent: every env runner (a remote Ray worker, which imports colavgym itself)
holds the native vector env, not a SyncVectorEnv; the returns are finite and episodes
finish. Multi-agent (odin and frigg, one policy each, through ParallelPettingZooEnv):
the same.
"""

from __future__ import annotations

import importlib.util
import math
from types import ModuleType
from typing import Any

import pytest
from conftest import REPO

#: Short, eventful episodes (4 s agent steps, 240 s long), so that some end within a
#: few hundred env steps.
SHORT = {
    "suite": {"duration": 240.0, "tcpa_range": [60.0, 200.0]},
    "decision_interval": 4.0,
}
SMALL = {"batch": 256, "minibatch": 64, "epochs": 1, "hidden": 32, "env_runners": 1}


def _example() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "train_rllib_example", REPO / "examples" / "train_rllib.py"
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _check(rows: list[dict[str, float]], iterations: int) -> None:
    assert len(rows) == iterations
    assert sum(r["episodes"] for r in rows) > 0, "no episode finished"
    finished = [r for r in rows if r["episodes"] > 0]
    assert all(math.isfinite(r["return"]) and r["length"] >= 1 for r in finished)
    steps = [r["env_steps"] for r in rows]
    assert steps == sorted(steps) and steps[-1] >= iterations * SMALL["batch"]


def test_single_agent_ppo_on_the_native_vector_env(ray_local: Any) -> None:
    ex = _example()
    config = ex.single_agent_config(SHORT, envs_per_runner=8, **SMALL)
    algo = config.build_algo()
    try:
        kinds = algo.env_runner_group.foreach_env_runner(
            lambda r: (type(r.env.unwrapped).__name__, r.env.num_envs),
            local_env_runner=False,
        )
    finally:
        algo.stop()
    assert kinds == [("FormationVectorEnv", 8)]
    _check(ex.train(config, 3, log=False), 3)


def test_multi_agent_ppo_on_the_pettingzoo_env(ray_local: Any) -> None:
    ex = _example()
    config = ex.multi_agent_config(SHORT, envs_per_runner=2, **SMALL)
    _check(ex.train(config, 3, log=False), 3)


def test_the_example_refuses_without_rllib(monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "ray", None)
    assert _example().main(["--iterations", "1"]) == 2
