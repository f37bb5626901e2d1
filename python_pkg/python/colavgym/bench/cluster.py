"""The bench over Ray (``colavgym bench --ray [ADDRESS]``): the encounters of a policy
run cut into blocks of consecutive encounters, each block a Ray task that builds its
own native vector env and policy on a worker and returns the block's statistics rows.

Encounter ``j`` has seed ``S + j`` whatever block runs it, so the rows — and
``episodes.csv`` — are those of the local run for any cluster size or block split (for
a Markov policy: ``baseline``, ``zero``, a deterministic ``MODULE:CALLABLE``; not
``random``, whose draws depend on the batch anyway). The workers import colavgym and
the policy's module themselves: a ``MODULE:CALLABLE`` must be importable there (on a
remote cluster, ship it with Ray's ``runtime_env``); a policy given as a Python
callable travels by cloudpickle.

Failures: a block whose worker dies (process killed, node lost) is submitted again, up
to :data:`BLOCK_ATTEMPTS` times in all, and its rows are taken from the one attempt
that finished, so no episode is lost or counted twice; past that the run stops with a
:class:`~colavgym.bench.errors.RunFailure` and nothing is written. A policy error on a
worker stops the run as it does locally. The progress bar counts the episodes the
workers report (an attempt that dies takes its episodes off the bar again).

A Ray address that does not answer is a BenchError before anything runs.
"""

from __future__ import annotations

import contextlib
import math
import os
import socket
import time
import uuid
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlsplit

import numpy as np

from colavgym import stats as st
from colavgym.bench.errors import BenchError, RunFailure
from colavgym.bench.runner import (
    Counter,
    Current,
    EnvMaker,
    PolicyRun,
    make_policy,
    policy_run,
    run_block,
)
from colavgym.bench.suites import Suite

#: Attempts of a block whose worker died before the run stops.
BLOCK_ATTEMPTS = 3
#: Blocks per worker CPU of the cluster: several, so that a retried block costs a
#: fraction of a worker's share and the blocks balance out.
BLOCKS_PER_CPU = 4
#: CPUs (and native env threads) of one block's task.
TASK_CPUS = 1
#: Seconds between two redraws of the progress bar.
POLL_SECONDS = 0.2
#: Seconds a TCP connection to a Ray address may take before it counts as not answering.
CONNECT_TIMEOUT = 5.0
#: Test hook: the path of a marker file; while it does not exist, the first block task
#: to start creates it and kills its worker (``os._exit``), once.
CRASH_ONCE_ENV = "COLAVGYM_BENCH_RAY_CRASH_ONCE"


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise BenchError(
            "--ray needs Ray, which is not installed (pip install 'colavgym[rllib]')"
        ) from None
    return ray


def _check_answers(address: str) -> None:
    """A BenchError unless ``address`` (``HOST:PORT`` or ``ray://HOST:PORT``; ``auto``
    is left to Ray) accepts a TCP connection within :data:`CONNECT_TIMEOUT`."""
    if address == "auto":
        return
    url = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        host, port = url.hostname, url.port
    except ValueError:
        host, port = None, None
    if not host or port is None:
        raise BenchError(
            f"--ray {address!r} (expected HOST:PORT, ray://HOST:PORT or auto)"
        )
    try:
        socket.create_connection((host, port), timeout=CONNECT_TIMEOUT).close()
    except OSError as e:
        raise BenchError(
            f"--ray {address!r}: no Ray cluster answers there ({e})"
        ) from None


@contextlib.contextmanager
def connect(ray_option: bool | str | None) -> Iterator[Cluster | None]:
    """The cluster of ``ray_option`` (None/False: none, the run is local; True: the Ray
    instance this process is connected to, else a new local one; a string: the cluster
    at that address), shut down on exit if this call started or joined it."""
    if ray_option is None or ray_option is False:
        yield None
        return
    ray = _import_ray()
    address = None if ray_option is True else str(ray_option)
    started = False
    if address is not None:
        _check_answers(address)
        if ray.is_initialized():
            raise BenchError(
                f"--ray {address!r}: this process is already connected to a Ray "
                "cluster (ray=True runs on that one)"
            )
    if not ray.is_initialized():
        try:
            ray.init(address=address, logging_level="ERROR", log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as e:
            where = "a local Ray instance" if address is None else f"--ray {address!r}"
            raise BenchError(f"{where}: cannot connect ({e})") from None
        started = True
    try:
        yield Cluster(ray, address or "local")
    finally:
        if started:
            ray.shutdown()


class _Tally:
    """Ray actor: the episodes each block's current attempt reported (the bar)."""

    def __init__(self) -> None:
        self.blocks: dict[int, tuple[str, int]] = {}

    def start(self, block: int, attempt: str) -> None:
        self.blocks[block] = (attempt, 0)

    def add(self, block: int, attempt: str, n: int) -> None:
        key, done = self.blocks.get(block, ("", 0))
        if key == attempt:  # a dead attempt's late reports are dropped
            self.blocks[block] = (key, done + n)

    def done(self) -> int:
        return sum(n for _, n in self.blocks.values())


class _Report:
    """A worker's :class:`~colavgym.bench.runner.Counter`: reports to the tally."""

    def __init__(self, tally: Any, block: int, attempt: str):
        self.tally, self.block, self.attempt = tally, block, attempt

    def update(self, n: int) -> None:
        self.tally.add.remote(self.block, self.attempt, n)


def _crash_once() -> None:
    marker = os.environ.get(CRASH_ONCE_ENV)
    if not marker:
        return
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return
    os.close(fd)
    os._exit(1)


def _block_task(
    maker: EnvMaker,
    spec: Any,
    name: str,
    suite: Suite,
    block: tuple[int, int, int],
    num_envs: int,
    seed: int,
    action_dim: int,
    tally: Any,
    attempt: str,
) -> tuple[np.ndarray, int, bool]:
    """Runs one block on a worker: its rows, batch steps and whether the policy asked
    for the reference policy."""
    import ray

    index, start, stop = block
    ray.get(tally.start.remote(index, attempt))
    _crash_once()
    current = Current()
    policy = make_policy(
        spec, action_dim=action_dim, seed=seed, current=current, name=name
    )
    rows, steps = run_block(
        maker,
        policy,
        current,
        suite,
        start,
        stop,
        num_envs=num_envs,
        seed=seed,
        progress=_Report(tally, index, attempt),
    )
    return rows, steps, current.used


def blocks(episodes: int, cpus: int) -> list[tuple[int, int, int]]:
    """The blocks ``(index, start, stop)`` of encounters ``0..episodes-1``: about
    :data:`BLOCKS_PER_CPU` per CPU, consecutive, covering each encounter once."""
    size = max(1, math.ceil(episodes / max(1, cpus * BLOCKS_PER_CPU)))
    return [
        (k, a, min(a + size, episodes)) for k, a in enumerate(range(0, episodes, size))
    ]


@dataclass
class Cluster:
    """A connected Ray cluster that runs the bench's encounters."""

    ray: Any
    address: str
    #: Blocks submitted again after their worker died, over the session.
    blocks_rerun: int = 0
    blocks_run: int = 0

    def cpus(self) -> int:
        return max(1, int(self.ray.cluster_resources().get("CPU", 1)))

    def summary(self) -> dict[str, Any]:
        return {
            "address": self.address,
            "cpus": self.cpus(),
            "task_cpus": TASK_CPUS,
            "blocks": self.blocks_run,
            "blocks_rerun": self.blocks_rerun,
        }

    def run_encounters(
        self,
        maker: EnvMaker,
        spec: Any,
        name: str,
        suite: Suite,
        episodes: int,
        *,
        num_envs: int,
        seed: int,
        action_dim: int,
        progress: Counter,
    ) -> PolicyRun:
        """Runs encounters ``0..episodes-1`` with the policy ``spec`` (a name,
        ``MODULE:CALLABLE`` or a callable) over the cluster (module docs)."""
        ray = self.ray
        t0 = time.perf_counter()
        worker_maker = EnvMaker(maker.env_id, maker.suite, TASK_CPUS, maker.kwargs)
        hook = os.environ.get(CRASH_ONCE_ENV)
        options: dict[str, Any] = {"num_cpus": TASK_CPUS, "max_retries": 0}
        if hook:
            options["runtime_env"] = {"env_vars": {CRASH_ONCE_ENV: hook}}
        task = ray.remote(_block_task).options(**options)
        tally = ray.remote(_Tally).options(num_cpus=0).remote()
        todo = blocks(episodes, self.cpus())
        self.blocks_run += len(todo)
        pending: dict[Any, tuple[tuple[int, int, int], int]] = {}

        def submit(block: tuple[int, int, int], attempt: int) -> None:
            ref = task.remote(
                worker_maker,
                spec,
                name,
                suite,
                block,
                num_envs,
                seed,
                action_dim,
                tally,
                uuid.uuid4().hex,
            )
            pending[ref] = (block, attempt)

        rows = np.full((episodes, len(st.NAMES)), np.nan)
        steps, used, shown = 0, False, 0
        try:
            for b in todo:
                submit(b, 1)
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1, timeout=POLL_SECONDS)
                for ref in ready:
                    block, attempt = pending.pop(ref)
                    result = _result(ray, ref, block, attempt)
                    if result is None:
                        self.blocks_rerun += 1
                        submit(block, attempt + 1)
                        continue
                    block_rows, block_steps, block_used = result
                    rows[block[1] : block[2]] = block_rows
                    steps += block_steps
                    used = used or block_used
                done = ray.get(tally.done.remote()) if pending else episodes
                progress.update(done - shown)
                shown = done
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)
            ray.kill(tally)
        return policy_run(name, rows, time.perf_counter() - t0, steps, used)


def _result(
    ray: Any, ref: Any, block: tuple[int, int, int], attempt: int
) -> tuple[np.ndarray, int, bool] | None:
    """The block's result; None when its worker died and another attempt is due; the
    worker's own exception when the block failed there; a RunFailure when the attempts
    are used up."""
    try:
        return ray.get(ref)  # type: ignore[no-any-return]
    except ray.exceptions.RayTaskError as e:
        raise e.cause from None
    except ray.exceptions.RayError as e:
        _, start, stop = block
        if attempt >= BLOCK_ATTEMPTS:
            raise RunFailure(
                f"the Ray block of encounters {start}..{stop - 1} failed "
                f"{attempt} times, the last with {type(e).__name__}: "
                f"{str(e).splitlines()[0] if str(e) else ''}"
            ) from None
        return None
