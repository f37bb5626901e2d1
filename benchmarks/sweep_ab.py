"""Interleaved A/B of the native vector env with the towed cable and with the segment
sweep: agent steps/s at zero actions, in alternating 1 s slices so host disturbances fall
on both alike.

    .venv/bin/python benchmarks/sweep_ab.py [NUM_ENVS=4096] [THREADS=2] [ROUNDS=8]

Prints steps/s per wall second and per CPU-second of each, and the cable/segment ratio
(the towed cable's cost target is a ratio of at least 0.67).
"""

from __future__ import annotations

import sys
import time

import colavgym  # noqa: F401  (registers the envs)
import gymnasium as gym
import numpy as np


def main(n: int = 4096, threads: int = 2, rounds: int = 8) -> None:
    envs = {
        m: gym.make_vec(
            "colavgym/Formation-v0", num_envs=n, sweep=m, num_threads=threads
        )
        for m in ("cable", "segment")
    }
    actions = np.zeros((n, 2), np.float32)
    for e in envs.values():
        e.reset(seed=0)
        for _ in range(20):
            e.step(actions)
    steps = dict.fromkeys(envs, 0)
    wall = dict.fromkeys(envs, 0.0)
    cpu = dict.fromkeys(envs, 0.0)
    for _ in range(rounds):
        for m, e in envs.items():
            c0, t0, k = time.process_time(), time.perf_counter(), 0
            while time.perf_counter() - t0 < 1.0:
                e.step(actions)
                k += 1
            steps[m] += k * n
            wall[m] += time.perf_counter() - t0
            cpu[m] += time.process_time() - c0
    for m in envs:
        print(
            f"{m}: {steps[m] / wall[m]:,.0f} agent steps/s, "
            f"{steps[m] / cpu[m]:,.0f} per CPU-second (CPUs busy {cpu[m] / wall[m]:.2f})"
        )
    ratio = (steps["cable"] / wall["cable"]) / (steps["segment"] / wall["segment"])
    ratio_cpu = (steps["cable"] / cpu["cable"]) / (steps["segment"] / cpu["segment"])
    print(f"cable / segment: {ratio:.3f} (wall), {ratio_cpu:.3f} (per CPU-second)")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:4]))
