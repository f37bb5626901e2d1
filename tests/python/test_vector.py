"""The native VectorEnv: align with N single envs (and with Gymnasium's SyncVectorEnv,
infos included) across autoresets, determinism, per-env seeds, reset masks."""

from __future__ import annotations

import os
from typing import Any

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from conftest import SHORT, THESIS_DIR, random_actions
from gymnasium.vector import AutoresetMode


def assert_same(a: Any, b: Any, path: str = "") -> None:
    """Exact equality of nested infos (dicts, arrays, object arrays)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), (
            f"{path}: {a.keys()} != {b.keys()}"
        )
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert isinstance(b, np.ndarray) and a.shape == b.shape, path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{path}[{i}]")
    elif a is None:
        assert b is None, path
    else:
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=path)


def test_align_with_single_envs_across_autoresets(
    env_id: str, rng: np.random.Generator
) -> None:
    n, seed = 3, 7
    vec = gym.make_vec(env_id, num_envs=n, **SHORT)
    singles = [gym.make(env_id, **SHORT) for _ in range(n)]
    obs, _ = vec.reset(seed=seed)
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(obs[i], env.reset(seed=seed + i)[0])
    pending = [False] * n
    ended = 0
    for _ in range(130):
        actions = random_actions(rng, vec.action_space.shape)
        obs, rew, term, trunc, info = vec.step(actions)
        for i, env in enumerate(singles):
            if pending[i]:
                o, r, te, tr, inf = *env.reset()[:1], 0.0, False, False, {}
                pending[i] = False
            else:
                o, r, te, tr, inf = env.step(actions[i])
            np.testing.assert_array_equal(obs[i], o)
            assert rew[i] == np.float32(r) and term[i] == te and trunc[i] == tr
            assert bool(info.get("_metrics", np.zeros(n, bool))[i]) == (
                "metrics" in inf
            )
            if te or tr:
                pending[i] = True
                ended += 1
                for name, value in inf["metrics"].items():
                    assert info["metrics"][name][i] == value, name
    assert ended >= 2 * n, "the rollout should cross several autoresets"


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_align_with_sync_vector_env_infos_included(
    env_id: str, mode: AutoresetMode, rng: np.random.Generator
) -> None:
    n = 3
    native = gym.make_vec(env_id, num_envs=n, autoreset_mode=mode, **SHORT)
    sync = gym.make_vec(
        env_id,
        num_envs=n,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": mode},
        **SHORT,
    )
    assert native.metadata["autoreset_mode"] is mode
    o1, i1 = native.reset(seed=11)
    o2, i2 = sync.reset(seed=11)
    np.testing.assert_array_equal(o1, o2)
    assert_same(i1, i2)
    finals = 0
    for _ in range(80):
        actions = random_actions(rng, native.action_space.shape)
        out1 = native.step(actions)
        out2 = sync.step(actions)
        for k, (a, b) in enumerate(zip(out1[:4], out2[:4], strict=True)):
            np.testing.assert_array_equal(a, b, err_msg=f"output {k}")
        assert_same(out1[4], out2[4])
        finals += int(out1[4].get("_final_obs", np.zeros(n, bool)).sum())
    if mode is AutoresetMode.SAME_STEP:
        assert finals >= n


def test_same_seed_same_rollout_for_any_thread_count(rng: np.random.Generator) -> None:
    n = 20  # above the native serial threshold, so two threads really split the batch
    envs = [
        gym.make_vec("colavgym/Formation-v0", num_envs=n, num_threads=t, **SHORT)
        for t in (1, 2, 1)
    ]
    assert [e.unwrapped.num_threads for e in envs] == [1, 2, 1]
    outs = [e.reset(seed=3)[0] for e in envs]
    for _ in range(40):
        actions = random_actions(rng, envs[0].action_space.shape)
        steps = [e.step(actions) for e in envs]
        for s in steps[1:]:
            for a, b in zip(s[:4], steps[0][:4], strict=True):
                np.testing.assert_array_equal(a, b)
        outs = [s[0] for s in steps]
    np.testing.assert_array_equal(outs[0], outs[1])


def test_different_seeds_give_different_episodes() -> None:
    vec = gym.make_vec("colavgym/Formation-v0", num_envs=2)
    a, _ = vec.reset(seed=1)
    b, _ = vec.reset(seed=2)
    assert not np.array_equal(a, b)
    assert not np.array_equal(a[0], a[1])
    np.testing.assert_array_equal(a[1], b[0])  # env 1 of seed 1 is env 0 of seed 2


def test_per_env_seed_list_is_honoured(env_id: str) -> None:
    seeds = [5, 9, 2]
    vec = gym.make_vec(env_id, num_envs=3)
    obs, _ = vec.reset(seed=seeds)
    assert vec.unwrapped._native.seeds == seeds
    np.testing.assert_array_equal(vec.reset(seed=np.array(seeds))[0], obs)
    for i, s in enumerate(seeds):
        single = gym.make(env_id)
        np.testing.assert_array_equal(obs[i], single.reset(seed=s)[0])


def test_unseeded_resets_continue_each_sequence() -> None:
    vec = gym.make_vec("colavgym/Formation-v0", num_envs=2)
    single = gym.make("colavgym/Formation-v0")
    vec.reset(seed=4)
    single.reset(seed=4)
    np.testing.assert_array_equal(vec.reset()[0][0], single.reset()[0])


def test_reset_mask_resets_only_the_selected_envs(rng: np.random.Generator) -> None:
    vec = gym.make_vec("colavgym/Formation-v0", num_envs=3, autoreset_mode="disabled")
    assert vec.metadata["autoreset_mode"] is AutoresetMode.DISABLED
    twin = gym.make("colavgym/Formation-v0")
    vec.reset(seed=0)
    twin.reset(seed=0)
    for _ in range(3):
        actions = random_actions(rng, vec.action_space.shape)
        before, *_ = vec.step(actions)
        twin.step(actions[0])
    mask = np.array([True, False, True])
    obs, info = vec.reset(options={"reset_mask": mask})
    assert info == {}
    np.testing.assert_array_equal(obs[1], before[1])
    np.testing.assert_array_equal(obs[0], twin.reset()[0])
    assert not np.array_equal(obs[2], before[2])


def test_reference_action_is_batched_and_drives_the_baseline() -> None:
    scenario = THESIS_DIR / "03_give_way.toml"
    vec = gym.make_vec("colavgym/Formation-v0", num_envs=2, scenario=scenario)
    single = gym.make("colavgym/Formation-v0", scenario=str(scenario))
    vec.reset(seed=0)
    single.reset(seed=0)
    modes = set()
    for _ in range(200):
        a = vec.unwrapped.reference_action()
        assert a.shape == (2, 2) and a.dtype == np.float32
        s = single.unwrapped.reference_action()
        np.testing.assert_array_equal(a[0], s)
        vec.step(a)
        single.step(s)
        modes.add(vec.unwrapped.episode_state(0)["mode"])
    # The give-way encounter puts the baseline into collision avoidance and back.
    assert modes == {0, 1}


def test_episode_metrics_come_with_masks(rng: np.random.Generator) -> None:
    vec = gym.make_vec("colavgym/SingleUSV-v0", num_envs=4, **SHORT)
    vec.reset(seed=0)
    for _ in range(100):
        *_, info = vec.step(random_actions(rng, vec.action_space.shape))
        if "metrics" in info:
            mask = info["_metrics"]
            assert mask.dtype == np.bool_ and mask.shape == (4,)
            assert set(colavgym.STAT_NAMES) <= set(info["metrics"])
            for name in colavgym.STAT_NAMES:
                np.testing.assert_array_equal(info["metrics"][f"_{name}"], mask)
                assert np.all(info["metrics"][name][~mask] == 0.0)
            assert np.all(info["metrics"]["length"][mask] >= 1)
            return
    pytest.fail("no episode ended")


def test_native_step_copies_only_the_rows_of_ended_envs(
    rng: np.random.Generator,
) -> None:
    vec = gym.make_vec(
        "colavgym/SingleUSV-v0",
        num_envs=6,
        autoreset_mode=AutoresetMode.SAME_STEP,
        **SHORT,
    )
    vec.reset(seed=3)
    native = vec.unwrapped._native
    ended_total = 0
    for _ in range(150):
        obs, _r, term, trunc, has_final, final_obs, stats = native.step(
            random_actions(rng, vec.action_space.shape)
        )
        if not has_final.any():
            assert final_obs is None and stats is None
            continue
        m = int(has_final.sum())
        ended_total += m
        assert stats.shape == (m, len(colavgym.STAT_NAMES))
        assert final_obs.shape == (m, obs.shape[1])
        # Same-step mode: the ended envs' rows are their final observations, the
        # observations returned are already the reset ones.
        np.testing.assert_array_equal(has_final, term | trunc)
        assert np.all(stats[:, colavgym.STAT_NAMES.index("length")] >= 1)
    assert ended_total >= 6, "the rollout should end several episodes"


def test_scenario_policy_table_tunes_the_reference_policy(tmp_path) -> None:
    """08_experiment_crossing sets d_ca = 240 m, suggestion 1, no circles in [policy]: with
    the time-to-CPA trigger off in both (it would enter this fast crossing before either
    d_ca), the reference policy must enter collision avoidance later than with the
    defaults (d_ca = 300 m)."""
    src_text = (THESIS_DIR / "08_experiment_crossing.toml").read_text()
    untuned = tmp_path / "untuned.toml"
    untuned.write_text(src_text.split("[policy]")[0] + "[policy]\nca_time = 0.0\n")
    tuned = tmp_path / "tuned.toml"
    tuned.write_text(src_text.replace("[policy]\n", "[policy]\nca_time = 0.0\n", 1))

    def entry_time(path) -> float:
        env = gym.make("colavgym/Formation-v0", scenario=path)
        env.reset(seed=0)
        for _ in range(300):
            env.step(env.unwrapped.reference_action())
            state = env.unwrapped.episode_state()
            if state["mode"] != 0:
                return state["time"]
        pytest.fail(f"{path}: the baseline never avoided")

    assert entry_time(untuned) < entry_time(tuned)


def test_the_vector_envs_default_to_one_thread_per_core() -> None:
    from colavgym.multiagent import NativeMultiAgentVecEnv

    cores = len(os.sched_getaffinity(0))
    expected = max(1, min(cores, colavgym._native.MAX_NUM_THREADS))
    env = gym.make_vec("colavgym/Formation-v0", num_envs=2, **SHORT)
    assert env.unwrapped.num_threads == expected
    assert NativeMultiAgentVecEnv(2)._native.num_threads == expected
    # An explicit count is kept, and 0 means one per core as in the CLI.
    assert (
        gym.make_vec("colavgym/Formation-v0", num_envs=2, num_threads=1).num_threads
        == 1
    )
    assert (
        gym.make_vec("colavgym/Formation-v0", num_envs=2, num_threads=0).num_threads
        == expected
    )
