"""Ctrl-C in long native calls (issue 26): a batched step, reset, construction or
avoidability check that runs for seconds answers a SIGINT with ``KeyboardInterrupt``
(the binding works in pieces and checks for a pending signal between them); a step or
reset stopped midway leaves the batch refusing to step until ``reset()`` or
``set_state()``; and the pieces change nothing: a batch stepped one env a piece is the
batch stepped at once, bit for bit.

The bounds asserted on the answer are hang bounds; the latency itself is measured by
the command-line cases of ``test_hostile.py`` (``make hostile``), which print it.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import colavgym
import numpy as np
import pytest
from colavgym import _native

#: 10 000 physics steps an agent step (the most a config allows): one step of a few
#: hundred envs runs for seconds.
LONG_STEP = {"decision_interval": 1000.0}
#: Seconds a call may take to answer the signal before the test calls it a hang.
HANG = 5.0


@contextmanager
def sigint_after(delay: float) -> Iterator[list[float]]:
    """Sends SIGINT to this process ``delay`` s into the block (from a timer thread);
    yields a list that gets the time it was sent. Waits for the timer on the way out,
    so a block that ends early still sees its signal inside."""
    sent: list[float] = []

    def fire() -> None:
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(delay, fire)
    timer.start()
    try:
        yield sent
    finally:
        timer.join()


def _interrupted(call: Callable[[], object], delay: float = 0.3) -> float:
    """Runs ``call`` with a SIGINT ``delay`` s in; returns the seconds from the signal
    to the KeyboardInterrupt. The call must not end before the signal."""
    ended = []
    with pytest.raises(KeyboardInterrupt), sigint_after(delay) as sent:
        call()
        ended.append(time.monotonic())
        time.sleep(HANG)  # the signal lands here, not in the native call
    assert not ended, "the call ended before the signal"
    return time.monotonic() - sent[0]


@pytest.mark.parametrize("kind", ["single", "multi"])
def test_a_signal_during_a_long_step_interrupts_it_and_poisons_the_batch(kind: str):
    n = 512
    if kind == "single":
        env = _native.NativeVecEnv(n, config=LONG_STEP, num_threads=2)
        actions = np.zeros((n, env.action_dim), np.float32)
    else:
        env = _native.NativeMultiAgentVecEnv(
            n, config={**LONG_STEP, "action_level": "vessel"}, num_threads=2
        )
        actions = np.zeros((n, 4), np.float32)
    env.reset(seed=3)
    state = env.get_state()
    answered = _interrupted(lambda: env.step(actions))
    assert answered < HANG
    # Some envs stepped, the others not: every step is refused, naming the way out.
    for _ in range(2):
        with pytest.raises(
            colavgym.ColavError, match=r"interrupted during step.*call reset\(\)"
        ):
            env.step(actions)
    mask = np.zeros(n, bool)
    mask[0] = True
    env.reset(mask=mask)  # a masked reset is not enough
    with pytest.raises(colavgym.ColavError, match="interrupted during step"):
        env.step(actions)
    env.set_state(state)  # a saved state is: the next step runs (and is interrupted)
    _interrupted(lambda: env.step(actions))
    env.reset(seed=3)  # so is a full reset
    _interrupted(lambda: env.step(actions))
    env.close()


def test_a_signal_during_a_long_reset_interrupts_it_and_poisons_the_batch():
    # About 150 µs a restart: a reset of 2**13 envs runs for about a second, here in
    # pieces of 16 envs, so the signal lands inside it, not after it.
    env = _native.NativeVecEnv(2**13, num_threads=2)
    env._set_piece_envs(16)
    actions = np.zeros((env.num_envs, env.action_dim), np.float32)
    answered = _interrupted(lambda: env.reset(seed=7), 0.2)
    assert answered < HANG
    with pytest.raises(colavgym.ColavError, match="interrupted during reset"):
        env.step(actions)
    env.reset(seed=1)
    env.step(actions)
    env.close()


def test_a_signal_while_a_large_batch_is_built_interrupts_the_constructor():
    # About 150 µs an env: 2**18 envs take tens of seconds to build.
    answered = _interrupted(lambda: _native.NativeVecEnv(2**18, num_threads=2), 0.5)
    assert answered < HANG


def test_a_signal_during_the_avoidability_check_interrupts_it():
    env = _native.NativeVecEnv(2, num_threads=2)
    answered = _interrupted(lambda: env.avoidability(list(range(16))), 0.5)
    assert answered < HANG
    # The check does not touch the envs: the batch steps on.
    env.step(np.zeros((2, env.action_dim), np.float32))
    env.close()


def test_a_signal_during_a_long_plant_rollout_interrupts_it():
    n = 2**20
    states = np.zeros((n, 8))
    states[:, 3] = 5.0
    commands = np.column_stack([np.full(n, 5.0), np.zeros(n)])
    answered = _interrupted(
        lambda: _native.plant_rollout(
            states, commands, mode="autopilot", steps=10**4, record=False
        )
    )
    assert answered < HANG


def _outputs(env: _native.NativeVecEnv, actions: np.ndarray) -> list[np.ndarray]:
    obs, rew, term, trunc, has_final, final_obs, stats = env.step(actions)
    out = [obs, rew, term, trunc, has_final]
    out += [x for x in (final_obs, stats) if x is not None]
    return out


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_a_batch_stepped_one_env_a_piece_is_the_batch_stepped_at_once(mode: str):
    # Pieces of 1 and 7 envs (reset and step), against one piece, on 1 and 2 threads:
    # every output, bit for bit, through autoresets.
    n = 37
    short = {"tcpa_range": [20.0, 60.0], "min_start_distance": 100.0,
             "path_length": 400.0, "duration": 90.0}  # fmt: skip

    def make(threads: int) -> _native.NativeVecEnv:
        return _native.NativeVecEnv(
            n, num_threads=threads, autoreset_mode=mode, sampler=short
        )

    whole, ones, sevens = make(1), make(2), make(2)
    whole._set_piece_envs(n)
    ones._set_piece_envs(1)
    sevens._set_piece_envs(7)
    envs = (whole, ones, sevens)
    first = [e.reset(seed=77) for e in envs]
    assert all(np.array_equal(first[0], f) for f in first[1:])
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(120):
        a = rng.uniform(-1, 1, (n, whole.action_dim)).astype(np.float32)
        base, *rest = [_outputs(e, a) for e in envs]
        for other in rest:
            assert len(other) == len(base)
            for x, y in zip(base, other, strict=True):
                assert x.dtype == y.dtype and x.tobytes() == y.tobytes()
        ref = [e.reference_actions() for e in envs]
        assert all(r.tobytes() == ref[0].tobytes() for r in ref[1:])
        ended += int(base[4].sum())
    assert ended >= n  # autoresets ran
    assert whole.get_state() == ones.get_state() == sevens.get_state()


def test_the_piece_size_knob_refuses_zero():
    env = _native.NativeVecEnv(2)
    with pytest.raises(colavgym.InvalidInputError, match="envs = 0"):
        env._set_piece_envs(0)
