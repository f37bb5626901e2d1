"""The formation as two agents (issue 15): PettingZoo's own API and seed tests, the
batched env against N single ParallelEnvs, the spaces from the Rust schema, and bad
input named."""

from __future__ import annotations

import numpy as np
import pytest
from colavgym import _native
from colavgym import multiagent as ma
from colavgym._native import ColavError, ConfigError, InvalidInputError
from colavgym.render import TEXT
from pettingzoo.test import parallel_api_test, parallel_seed_test

SHORT = {
    "suite": {
        "path_length": 400.0,
        "duration": 90.0,
        "tcpa_range": [20.0, 60.0],
        "min_start_distance": 100.0,
    }
}


def test_pettingzoo_parallel_api_test_passes() -> None:
    parallel_api_test(ma.parallel_env(**SHORT), num_cycles=200)
    parallel_api_test(ma.parallel_env(action_level="actuator", **SHORT), num_cycles=50)


def test_pettingzoo_parallel_seed_test_passes() -> None:
    parallel_seed_test(lambda: ma.parallel_env(**SHORT), num_cycles=100)


def test_spaces_come_from_the_rust_schema() -> None:
    env = ma.parallel_env(observed_obstacles=3)
    assert env.possible_agents == ["odin", "frigg"] == list(_native.AGENTS)
    fields = _native.agent_observation_fields()
    header = sum(1 for f in fields if f["group"] != "obstacle")
    per_obstacle = sum(1 for f in fields if f["group"] == "obstacle")
    space = env.observation_space("odin")
    assert space is env.observation_space("frigg")
    assert space.shape == (header + 3 * per_obstacle,)
    for f in fields:
        blocks = 3 if f["group"] == "obstacle" else 1
        for b in range(blocks):
            i = f["offset"] + b * f["stride"]
            assert env.observation_names[i] == f["name"].replace("{k}", str(b))
            assert space.low[i] == np.float32(f["low"])
            assert space.high[i] == np.float32(f["high"])
    assert env.action_space("odin").shape == (2,)
    assert env.action_space("odin") is not env.action_space("frigg")
    obs, _ = env.reset(seed=1)
    assert env.state().shape == env.state_space.shape
    assert all(space.contains(o) for o in obs.values())


def test_reference_actions_are_the_single_envs_at_the_vessel_level() -> None:
    import gymnasium as gym

    single = gym.make("colavgym/Formation-v0", action_level="vessel", **SHORT)
    multi = ma.parallel_env(**SHORT)
    single.reset(seed=4)
    multi.reset(seed=4)
    for _ in range(40):
        joint = single.unwrapped.reference_action()
        per = multi.reference_action()
        np.testing.assert_array_equal(
            np.concatenate([per["odin"], per["frigg"]]), joint
        )
        state, _, term, trunc, _ = single.step(joint)
        multi.step(per)
        # The same episode: the formation's state is the single env's observation.
        np.testing.assert_array_equal(multi.state(), state)
        if term or trunc:
            break


def rollout_single(seed: int, actions: np.ndarray) -> list[tuple]:
    """The per-step (obs, rewards, terminated, truncated) of one ParallelEnv seeded
    ``seed`` under ``actions`` (T, 2, 2), until its episode ends."""
    env = ma.parallel_env(**SHORT)
    obs, _ = env.reset(seed=seed)
    out = [(np.stack([obs[a] for a in ma.AGENTS]), None, None, None)]
    for act in actions:
        o, r, te, tr, _ = env.step({a: act[i] for i, a in enumerate(ma.AGENTS)})
        out.append(
            (
                np.stack([o[a] for a in ma.AGENTS]),
                np.array([r[a] for a in ma.AGENTS], dtype=np.float32),
                np.array([te[a] for a in ma.AGENTS]),
                np.array([tr[a] for a in ma.AGENTS]),
            )
        )
        if not env.agents:
            break
    return out


@pytest.mark.parametrize("num_threads", [1, 2])
def test_the_batch_is_n_single_parallel_envs_with_the_same_seeds(
    num_threads: int,
) -> None:
    n, seed, steps = 6, 20, 120
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, (steps, n, 2, 2)).astype(np.float32)
    batch = ma.NativeMultiAgentVecEnv(n, num_threads=num_threads, **SHORT)
    obs = batch.reset(seed=seed)
    assert obs.shape == (n, 2, batch.agent_observation_dim)
    rows = [[(obs[i], None, None, None)] for i in range(n)]
    for t in range(steps):
        o, r, te, tr, info = batch.step(actions[t])
        assert r.shape == te.shape == tr.shape == (n, 2)
        assert info["has_final"].shape == (n,)
        for i in range(n):
            rows[i].append((o[i], r[i], te[i], tr[i]))
    for i in range(n):
        single = rollout_single(seed + i, actions[:, i])
        # Up to the single env's first episode end (the batch then autoresets).
        for t, (s, b) in enumerate(zip(single, rows[i], strict=False)):
            for k in range(4):
                if s[k] is not None:
                    np.testing.assert_array_equal(
                        s[k], b[k], err_msg=f"env {i} step {t}"
                    )


def test_the_episode_ends_for_both_agents_with_their_returns() -> None:
    env = ma.parallel_env(**SHORT)
    env.reset(seed=2)
    returns = dict.fromkeys(ma.AGENTS, 0.0)
    infos: dict = {}
    while env.agents:
        _, r, term, trunc, infos = env.step(env.reference_action())
        for a in r:
            returns[a] += r[a]
        assert len(set(term.values())) == 1 and len(set(trunc.values())) == 1
    for a in ma.AGENTS:
        assert infos[a]["agent_return"] == pytest.approx(returns[a], rel=1e-5, abs=1e-4)
        assert set(infos[a]["metrics"]) == set(_native.STAT_NAMES)


def test_bad_actions_are_named() -> None:
    env = ma.parallel_env(**SHORT)
    zero = np.zeros(2, np.float32)
    with pytest.raises(InvalidInputError, match="before reset"):
        env.step({"odin": zero, "frigg": zero})
    env.reset(seed=0)
    with pytest.raises(InvalidInputError, match="unknown agent 'thor'"):
        env.step({"odin": zero, "frigg": zero, "thor": zero})
    with pytest.raises(InvalidInputError, match=r"no action for live agent.*'frigg'"):
        env.step({"odin": zero})
    with pytest.raises(InvalidInputError, match=r"agent 'odin'.*shape"):
        env.step({"odin": np.zeros(3, np.float32), "frigg": zero})
    with pytest.raises(InvalidInputError, match="agent 'frigg' component 1 is nan"):
        env.step({"odin": zero, "frigg": np.array([0.0, np.nan], np.float32)})
    with pytest.raises(InvalidInputError, match="expected a dict"):
        env.step([zero, zero])
    with pytest.raises(InvalidInputError, match="unknown agent 'loki'"):
        env.observation_space("loki")
    while env.agents:
        env.step(env.reference_action())
    with pytest.raises(InvalidInputError, match="agent 'odin', which has finished"):
        env.step({"odin": zero, "frigg": zero})
    with pytest.raises(InvalidInputError, match="episode ended"):
        env.step({})


def test_bad_construction_is_named() -> None:
    with pytest.raises(
        ConfigError, match="action_level = 'guidance' has no per-vessel form"
    ):
        ma.parallel_env(action_level="guidance")
    with pytest.raises(TypeError, match=r"unexpected keyword argument .num_agents."):
        ma.parallel_env(num_agents=3)
    with pytest.raises(ConfigError, match="num_vessels is fixed"):
        ma.NativeMultiAgentVecEnv(2, num_vessels=1)
    batch = ma.NativeMultiAgentVecEnv(3)
    batch.reset(seed=0)
    bad = np.zeros((3, 2, 2), np.float32)
    bad[2, 1, 0] = np.inf
    with pytest.raises(
        InvalidInputError, match='formation 2 agent "frigg" component 0'
    ):
        batch.step(bad)
    with pytest.raises(
        InvalidInputError, match=r"shape \(3, 4\), expected \(3, 2, 2\)"
    ):
        batch.step(np.zeros((3, 4), np.float32))


def test_render_delegates_to_the_renderer() -> None:
    env = ma.parallel_env(render_mode="rgb_array", render_size=(64, 48))
    env.reset(seed=0)
    frame = env.render()
    assert frame is not None and frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    assert frame.std() > 0


def test_render_overlay_is_checked_and_drawn_as_in_the_single_env() -> None:
    with pytest.raises(ConfigError, match="render_overlay = 'yes'"):
        ma.parallel_env(render_overlay="yes")
    with pytest.raises(ConfigError, match="render_overlay = 'yes'"):
        ma.NativeMultiAgentVecEnv(1, render_overlay="yes")
    frames = {}
    for overlay in (False, True):
        env = ma.parallel_env(render_mode="rgb_array", render_overlay=overlay)
        assert env.render_overlay is overlay
        env.reset(seed=0)
        frames[overlay] = env.render()
    differs = np.any(frames[True] != frames[False], axis=2)
    rows, cols = np.nonzero(differs)
    # The text strip at the top left differs, in the renderer's text colour, and the
    # scale bar and legend at the bottom; nothing in between.
    assert rows.size > 0
    top = rows < frames[True].shape[0] // 2
    assert rows[top].min() >= 5 and rows[top].max() < 5 + 14 and cols[top].min() >= 5
    assert (rows[~top] >= 0.75 * frames[True].shape[0]).all()
    assert (frames[True][differs] == TEXT).all(axis=1).any()


def test_the_readme_recipe_runs() -> None:
    import re
    from pathlib import Path

    readme = Path(__file__).resolve().parents[2] / "README.md"
    blocks = re.findall(r"```python\n(.*?)```", readme.read_text(), re.S)
    recipe = [b for b in blocks if "NativeMultiAgentVecEnv" in b]
    assert len(recipe) == 1
    scope: dict = {}
    exec(recipe[0], scope)
    assert scope["obs"].shape == (4096, 2, scope["batch"].agent_observation_dim)
    assert set(scope["rewards"].shape) == {4096, 2}


def test_closed_envs_refuse_calls() -> None:
    env = ma.parallel_env()
    env.close()
    with pytest.raises(ColavError, match=r"reset\(\) after close"):
        env.reset(seed=0)
    batch = ma.NativeMultiAgentVecEnv(2)
    batch.close()
    with pytest.raises(ColavError, match=r"step\(\) after close"):
        batch.step(np.zeros((2, 2, 2), np.float32))


def test_the_old_name_of_the_native_batch_class_warns_and_is_the_class() -> None:
    # Renamed NativeMultiVecEnv -> NativeMultiAgentVecEnv (the Python class's name); the
    # old name resolves, deprecated, through the module's __getattr__.
    with pytest.warns(DeprecationWarning, match="use NativeMultiAgentVecEnv"):
        old = _native.NativeMultiVecEnv  # type: ignore[attr-defined]
    assert old is _native.NativeMultiAgentVecEnv
    assert "NativeMultiVecEnv" not in _native.__all__
    native = old(1, config={"action_level": "vessel"})
    assert repr(native).startswith("NativeMultiAgentVecEnv(num_envs=1, action_level=")
    with pytest.raises(AttributeError, match="has no attribute 'NoSuchClass'"):
        _native.NoSuchClass  # type: ignore[attr-defined]  # noqa: B018
