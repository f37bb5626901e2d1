"""Timing checks, run by ``make bench`` and never by ``make test``.

Each one measures a cost on this machine and fails when it misses its budget. They are
kept out of the test suite because a shared or loaded machine can miss a budget without
anything being wrong with the code; the contracts of the same functions (what they draw,
which rows and ratios they report) are tested in ``tests/python``.
"""

from __future__ import annotations

import time

import gymnasium as gym
from colavgym.cli import throughput
from colavgym.render import render_frame

#: Budget of one rendered frame [s]: a 20 fps video of an episode must not be throttled by
#: drawing.
RENDER_BUDGET_S = 0.05


def test_render_is_fast() -> None:
    env = gym.make("colavgym/Formation-v0", render_mode="rgb_array")
    env.reset(seed=0)
    state = env.unwrapped.episode_state()
    t0 = time.perf_counter()
    for _ in range(20):
        render_frame(state)
    per_frame = (time.perf_counter() - t0) / 20
    print(f"render_frame: {1e3 * per_frame:.1f} ms per frame")
    assert per_frame < RENDER_BUDGET_S


def test_throughput_ratios_are_consistent() -> None:
    result = throughput.run(
        native_envs=[8], sync_envs=4, numpy_envs=8, seconds=0.05, num_threads=1
    )
    ratios = result["ratios"]
    # The Python layer cannot make a step faster than the Rust step it wraps, beyond
    # timer noise on a tiny batch.
    assert ratios["python_overhead"]["ratio"] > -0.5
    # The Rust step of one env is part of a SyncVectorEnv env step, not more than it.
    sync = ratios["native_vs_sync"]
    assert 0.0 < sync["single_env_rust_us"] < sync["sync_us_per_env_step"]
    print(throughput.format_table(result))
