"""Timing check of ``colavgym bench --ray`` (``make bench``; needs Ray, which
``make test-train`` installs): on a local 2-CPU Ray instance the bench's encounters/s
must reach :data:`RAY_SHARE` of the local run's on the same encounters, measured side by
side (the engine's overhead: tasks, result transfer, block tails). Ray's own start-up
(``ray.init``, a few seconds) is outside the run's rate and printed apart."""

from __future__ import annotations

import time

import pytest
from colavgym import bench

#: The Ray run's encounters/s over the local run's, at least.
RAY_SHARE = 0.70
#: The measured run: the brief's reference bench of the reference policy.
RUN = {"suite": "colregs", "episodes": 2000, "num_envs": 256}


def _rate(**kw: object) -> float:
    res = bench.run(
        ["baseline"],
        progress=False,
        sensitivity_episodes=0,
        avoidability=False,
        **RUN,  # type: ignore[arg-type]
        **kw,  # type: ignore[arg-type]
    )
    return float(res.summary["policies"]["baseline"]["timing"]["episodes_per_s"])


def test_ray_bench_keeps_most_of_the_local_rate() -> None:
    ray = pytest.importorskip("ray")
    t0 = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    start = time.perf_counter() - t0
    try:
        local, remote = [], []
        for _ in range(2):  # interleaved, so that a load change hits both
            local.append(_rate(num_threads=2))
            remote.append(_rate(ray=True))
    finally:
        ray.shutdown()
    share = max(remote) / max(local)
    print(
        f"bench {RUN['episodes']} colregs encounters: local (2 threads) "
        f"{max(local):.0f} encounters/s, Ray (2 CPUs, 1-thread tasks) "
        f"{max(remote):.0f} encounters/s = {100 * share:.0f} % "
        f"(ray.init {start:.1f} s apart)"
    )
    assert share >= RAY_SHARE
