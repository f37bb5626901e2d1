"""Saved env states: get_state/set_state, pickle, deepcopy — a copy continues exactly as
the original; foreign bytes are refused and change nothing."""

from __future__ import annotations

import copy
import pickle

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from colavgym.env import FormationEnv, SingleUSVEnv
from colavgym.vector import FormationVectorEnv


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
