"""Saved env states: get_state/set_state, pickle, deepcopy — a copy continues exactly as
the original; foreign bytes are refused and change nothing."""

from __future__ import annotations

import copy
import os
import pickle
from typing import Any

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from colavgym.env import FormationEnv, SingleUSVEnv
from colavgym.vector import FormationVectorEnv
from conftest import SHORT
from hypothesis import given, settings
from hypothesis import strategies as st


def _roll(env, steps: int) -> list[tuple[bytes, float, bool, bool]]:
    """``steps`` reference-policy steps of a single env, resetting at the end."""
    out = []
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(
            env.unwrapped.reference_action()
        )
        out.append((obs.tobytes(), reward, terminated, truncated))
        if terminated or truncated:
            env.reset()
    return out


def _roll_vec(envs, steps: int) -> list[tuple[bytes, bytes, bytes, bytes]]:
    out = []
    for _ in range(steps):
        obs, rew, term, trunc, _ = envs.step(envs.reference_action())
        out.append((obs.tobytes(), rew.tobytes(), term.tobytes(), trunc.tobytes()))
    return out


@pytest.mark.parametrize("cls", [FormationEnv, SingleUSVEnv])
def test_set_state_continues_bit_identically(cls):
    a = cls(dt=0.1)
    a.reset(seed=11)
    _roll(a, 40)
    state = a.get_state()
    b = cls(dt=0.1)
    b.reset(seed=12345)
    b.set_state(state)
    assert _roll(a, 200) == _roll(b, 200)


def test_pickle_deepcopy_and_a_wrapped_env_copy_exactly():
    env = gym.make("colavgym/Formation-v0", suite="traffic")
    env.reset(seed=3)
    _roll(env, 25)
    for clone in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        assert _roll(clone, 150) == _roll(copy.deepcopy(env), 150)
    twin = pickle.loads(pickle.dumps(env))
    assert _roll(env, 150) == _roll(twin, 150)


def test_vector_env_pickles_with_its_autoreset_mode_threads_and_render_indices():
    envs = FormationVectorEnv(
        5, num_threads=2, autoreset_mode="same_step", render_indices=[1, 3]
    )
    # The value set after construction is the one a copy keeps.
    envs.render_indices = [4, 0]
    envs.reset(seed=7)
    _roll_vec(envs, 30)
    twin = pickle.loads(pickle.dumps(envs))
    assert twin.num_envs == 5 and twin.num_threads == 2
    assert twin.autoreset_mode == envs.autoreset_mode
    assert twin.render_indices == copy.deepcopy(envs).render_indices == (4, 0)
    assert _roll_vec(envs, 120) == _roll_vec(twin, 120)


def test_foreign_bytes_and_other_set_ups_are_refused_and_change_nothing():
    env = FormationEnv()
    env.reset(seed=1)
    _roll(env, 5)
    before = env.get_state()
    other = FormationEnv(suite="traffic")
    other.reset(seed=1)
    for bad, words in [
        (b"", "not a saved colavgym env state"),
        (b"\x00" * 64, "not a saved colavgym env state"),
        (before[: len(before) // 2], "damaged"),
        (other.get_state(), "another set-up"),
        (FormationVectorEnv(2).get_state(), "another set-up"),
    ]:
        with pytest.raises(colavgym.InvalidInputError, match=words):
            env.set_state(bad)
        assert env.get_state() == before
    with pytest.raises(colavgym.InvalidInputError, match="expected the bytes"):
        env.set_state("a string")  # type: ignore[arg-type]
    # A closed env has no state to give.
    env.close()
    with pytest.raises(colavgym.ColavError, match="after close"):
        env.get_state()


def test_state_is_independent_of_the_thread_count():
    a = FormationVectorEnv(4, num_threads=1)
    b = FormationVectorEnv(4, num_threads=2)
    a.reset(seed=9)
    b.reset(seed=9)
    _roll_vec(a, 20)
    _roll_vec(b, 20)
    assert a.get_state() == b.get_state()
    np.testing.assert_array_equal(a.reference_action(), b.reference_action())


# ---- states that cannot lie (issue 26) ----


def test_the_issue_s_corrupted_state_is_refused_and_the_env_still_steps():
    e = FormationEnv()
    e.reset(seed=1)
    for _ in range(5):
        e.step(e.reference_action())
    before = e.get_state()
    b = bytearray(before)
    b[1937] = 255
    with pytest.raises(colavgym.InvalidInputError, match="damaged: its checksum"):
        e.set_state(bytes(b))
    assert e.get_state() == before
    e.step(np.zeros(2, np.float32))
    # Trailing bytes and a cut are refused by the exact length.
    for bad in (before + b"\x00", before[:-1]):
        with pytest.raises(
            colavgym.InvalidInputError, match="truncated, or with trailing"
        ):
            e.set_state(bad)


_SAVED: dict[str, bytes] = {}


def _saved_formation_state() -> bytes:
    if "f" not in _SAVED:
        e = FormationEnv(suite="traffic")
        e.reset(seed=4)
        _roll(e, 30)
        _SAVED["f"] = e.get_state()
    return _SAVED["f"]


@settings(max_examples=int(os.environ.get("FUZZ_CASES", "60")), deadline=None)
@given(
    flips=st.lists(
        st.tuples(st.integers(0, 10**9), st.integers(1, 255)), min_size=1, max_size=8
    ),
    cut=st.one_of(st.none(), st.integers(0, 10**9)),
    extra=st.binary(max_size=8),
)
def test_random_corruptions_are_refused_or_equal_and_never_panic(flips, cut, extra):
    saved = _saved_formation_state()
    env = FormationEnv(suite="traffic")
    env.reset(seed=5)
    before = env.get_state()
    bad = bytearray(saved)
    for i, x in flips:
        bad[i % len(bad)] ^= x
    if cut is not None:
        bad = bad[: cut % len(bad)]
    bad = bytes(bad) + extra
    try:
        env.set_state(bad)
    except colavgym.InvalidInputError:
        assert env.get_state() == before
    else:  # only the unchanged bytes are a state
        assert env.get_state() == bad == saved
    env.step(env.reference_action())


def _roll_multi(envs, steps: int) -> list[tuple[bytes, ...]]:
    out = []
    for _ in range(steps):
        obs, rew, term, trunc, info = envs.step(envs.reference_actions())
        out.append(
            (obs.tobytes(), rew.tobytes(), term.tobytes(), trunc.tobytes())
            + ((info["agent_returns"].tobytes(),) if "agent_returns" in info else ())
        )
    return out


def test_the_multi_agent_batch_saves_restores_and_pickles_bit_identically():
    from colavgym.multiagent import NativeMultiAgentVecEnv

    a = NativeMultiAgentVecEnv(3, num_threads=2, autoreset_mode="same_step", **SHORT)
    a.reset(seed=2)
    _roll_multi(a, 25)
    state = a.get_state()
    b = NativeMultiAgentVecEnv(3, autoreset_mode="same_step", **SHORT)
    b.reset(seed=77)
    b.set_state(state)
    twin = pickle.loads(pickle.dumps(a))
    deep = copy.deepcopy(a)
    ref = _roll_multi(a, 60)
    # Episodes end within the run: the agents' returns kept across the save agree too.
    assert any(len(r) == 5 for r in ref)
    assert ref == _roll_multi(b, 60) == _roll_multi(twin, 60) == _roll_multi(deep, 60)
    # A single-agent state is not a multi-agent one, and bytes are checked the same way.
    with pytest.raises(colavgym.InvalidInputError, match="another set-up"):
        b.set_state(
            FormationVectorEnv(3, autoreset_mode="same_step", **SHORT).get_state()
        )
    bad = bytearray(b.get_state())
    bad[len(bad) // 2] ^= 1
    before = b.get_state()
    with pytest.raises(colavgym.InvalidInputError, match="checksum"):
        b.set_state(bytes(bad))
    assert b.get_state() == before


def _roll_parallel(env, steps: int) -> list[tuple[Any, ...]]:
    out = []
    for _ in range(steps):
        if not env.agents:
            env.reset()
        obs, rew, term, trunc, _ = env.step(env.reference_action())
        out.append(
            tuple(
                sorted(
                    (a, o.tobytes(), rew[a], term[a], trunc[a]) for a, o in obs.items()
                )
            )
        )
    return out


def test_the_parallel_env_pickles_mid_episode_and_after_its_end():
    from colavgym.multiagent import parallel_env

    env = parallel_env(**SHORT)
    env.reset(seed=8)
    _roll_parallel(env, 10)
    twin = pickle.loads(pickle.dumps(env))
    assert twin.agents == env.agents
    assert _roll_parallel(env, 80) == _roll_parallel(twin, 80)
    # Ended: the copy has no live agents either, and continues with the same reset.
    while env.agents:
        env.step(env.reference_action())
    twin = copy.deepcopy(env)
    assert twin.agents == [] and twin._started
    assert env.reset()[0]["odin"].tobytes() == twin.reset()[0]["odin"].tobytes()


@pytest.mark.parametrize("num_cpus", [1, 2])
def test_supersuit_concat_vec_envs_over_the_parallel_env(num_cpus):
    ss = pytest.importorskip("supersuit")
    from colavgym.multiagent import parallel_env

    def make():
        vec = ss.pettingzoo_env_to_vec_env_v1(parallel_env(**SHORT))
        return ss.concat_vec_envs_v1(vec, 2, num_cpus=num_cpus, base_class="gymnasium")

    runs = []
    for _ in range(2):
        envs = make()
        obs, _ = envs.reset(seed=3)
        assert obs.shape[0] == 4  # 2 copies x 2 agents
        rows = [obs.tobytes()]
        for _ in range(20):
            act = np.zeros((4, 2), np.float32)
            obs, rew, _term, _trunc, _ = envs.step(act)
            rows.append(obs.tobytes() + rew.tobytes())
        envs.close()
        runs.append(rows)
    assert runs[0] == runs[1]
