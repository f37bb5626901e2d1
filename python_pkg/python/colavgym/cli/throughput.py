"""``colavgym throughput``: steps per second of the native vector env against the
alternatives, in one run on one machine.

Usage::

    colavgym throughput [--num-envs 256 4096] [--seconds 3] [--num-threads 0] [--json FILE]

Measured, each for about ``--seconds`` after a warm-up, with the same fixed bank of
random actions (autoreset on, so resets are part of the cost):

- **native**: :class:`colavgym.vector.ColavVectorEnv` (Rust, rayon over ``--num-threads``
  threads, the GIL released) at ``N`` = 256 and 4096 (``--num-envs``);
- **SyncVectorEnv**: ``gymnasium.vector.SyncVectorEnv`` over ``gymnasium.make`` of the
  single env, ``N`` = 256 (``--sync-envs``) — the usual way to batch a Gymnasium env;
- **numpy**: the batched numpy plant and autopilot of :mod:`colavgym._numpy_plant` —
  what a Python user would write — stepping ``N`` = 4096 (``--numpy-envs``) envs' vessels (two
  per formation) with autopilot commands;
- **Rust plant**: the same plant and autopilot in Rust on one thread
  (``colavgym._native.plant_rollout``), the numpy row's like-for-like counterpart.

*Agent steps* are env steps (one action per env); *physics steps* are env-steps of the
``dt`` integrator: ``decision_interval / dt`` (10 by default) per agent step. An env's
physics step does much more than the plant (NSB guidance, obstacles, collision and COLREGs
bookkeeping, observation), so comparing the native env's physics steps with the numpy
plant's is conservative for the native env. Ratios: native / SyncVectorEnv in agent steps
at the SyncVectorEnv's ``N``; native / numpy in physics steps at the numpy ``N``. Also
printed: the cost of the Python layer, the median ``ColavVectorEnv.step`` over the same
step timed inside Rust at the largest native ``N``. Below each ratio the report says where
the time goes: a SyncVectorEnv env step split into the single env's Rust step (timed
inside Rust) and the Python around it; and the numpy ratio an env could reach if it ran
nothing but the Rust plant on every thread. The report holds figures and ratios only, no
verdicts.

The numpy implementation is the package's :mod:`colavgym._numpy_plant` (a reference
written as a user would, the one ``tests/python/test_numpy_align.py`` checks against the
Rust plant); ``--numpy-plant PATH`` times another module of the same interface instead.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from colavgym import _native, _numpy_plant, _options
from colavgym._argparse import namespace
from colavgym.cli._output import CliError, check_output, write_text
from colavgym.vector import VECTOR_ENVS

#: One line of ``colavgym --help``.
HELP = "steps per second of the vector env against the alternatives"


#: Longest ``--seconds`` [s] per measurement (each row is measured ``--repeat`` times).
MAX_SECONDS = 3600.0


#: Most envs of the SyncVectorEnv row (each a Python env of its own).
MAX_SYNC_ENVS = 4096


class ThroughputError(ValueError):
    """Bad input (exit code 2)."""


@dataclass
class Measurement:
    """One row of the table."""

    name: str
    num_envs: int
    threads: int
    #: Env steps per second, or None where the row has no agent step (the plants).
    agent_steps_per_s: float | None
    physics_steps_per_s: float
    steps: int
    seconds: float


def _timed(
    step: Callable[[int], None], seconds: float, warmup: int = 3
) -> tuple[int, float]:
    """Calls ``step(k)`` for ``k = 0, 1, …`` until ``seconds`` have passed (after
    ``warmup`` untimed calls); returns (calls, elapsed)."""
    for k in range(warmup):
        step(k)
    k, t0 = 0, time.perf_counter()
    while True:
        step(k)
        k += 1
        elapsed = time.perf_counter() - t0
        if elapsed >= seconds and k >= 3:
            return k, elapsed


def _action_bank(n: int, dim: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1.0, 1.0, (n, dim)).astype(np.float32) for _ in range(8)]


def measure_native(env_id: str, n: int, threads: int, seconds: float) -> Measurement:
    """Agent and physics steps/s of the native vector env with ``n`` envs."""
    env = VECTOR_ENVS[env_id](n, num_threads=threads)
    env.reset(seed=0)
    bank = _action_bank(n, env.single_action_space.shape[0])
    k, t = _timed(lambda k: env.step(bank[k % len(bank)]), seconds)
    sub = _native.config_substeps(env.config)
    env.close()
    return Measurement(
        f"native ColavVectorEnv ({env_id.split('/')[1]})",
        n,
        threads,
        n * k / t,
        n * k * sub / t,
        k,
        t,
    )


def measure_sync(env_id: str, n: int, seconds: float) -> Measurement:
    """Agent and physics steps/s of gymnasium's SyncVectorEnv over ``gymnasium.make``."""
    import gymnasium as gym

    env = gym.vector.SyncVectorEnv([lambda: gym.make(env_id) for _ in range(n)])
    env.reset(seed=0)
    bank = _action_bank(n, env.single_action_space.shape[0])
    k, t = _timed(lambda k: env.step(bank[k % len(bank)]), seconds)
    sub = _native.config_substeps(env.envs[0].unwrapped.config)
    env.close()
    return Measurement(
        "gymnasium SyncVectorEnv over gymnasium.make",
        n,
        1,
        n * k / t,
        n * k * sub / t,
        k,
        t,
    )


def measure_python_overhead(env_id: str, n: int, threads: int, seconds: float) -> float:
    """Relative cost of the Python layer [fraction]: median time of
    :meth:`ColavVectorEnv.step` over the median of the same native step timed inside Rust
    (``_time_rust_steps``), in alternating blocks of 5 steps so both see the same host."""
    env = VECTOR_ENVS[env_id](n, num_threads=threads)
    env.reset(seed=0)
    acts = _action_bank(n, env.single_action_space.shape[0])[0]
    for _ in range(3):
        env.step(acts)
    py: list[float] = []
    rust: list[float] = []
    t_end = time.perf_counter() + seconds
    while time.perf_counter() < t_end or len(py) < 5:
        t0 = time.perf_counter()
        for _ in range(5):
            env.step(acts)
        py.append(time.perf_counter() - t0)
        rust.append(env._native._time_rust_steps(acts, 5))
    env.close()
    return float(np.median(py) / np.median(rust) - 1.0)


def measure_single_rust_us(env_id: str, seconds: float) -> float:
    """Microseconds of Rust per step of one env: a native vector env of one env on one
    thread (the single env's episode code, with autoreset so it never idles), timed
    inside Rust without any Python around it."""
    env = VECTOR_ENVS[env_id](1, num_threads=1)
    env.reset(seed=0)
    action = _action_bank(1, env.single_action_space.shape[0])[0]
    steps, spent = 0, 0.0
    while spent < seconds or steps < 1000:
        spent += env._native._time_rust_steps(action, 500)
        steps += 500
    env.close()
    return 1e6 * spent / steps


def find_numpy_plant(path: str | os.PathLike[str] | None = None) -> Path | None:
    """The file of ``--numpy-plant PATH``, or None for the package's own module."""
    if path is None:
        return None
    p = Path(path)
    if not p.is_file():
        raise ThroughputError(f"--numpy-plant {str(p)!r}: no such file")
    return p


def load_numpy_plant(path: Path) -> ModuleType:
    """Imports the numpy plant module from ``path``."""
    spec = importlib.util.spec_from_file_location("colavgym_numpy_plant", path)
    if spec is None or spec.loader is None:
        raise ThroughputError(f"--numpy-plant {str(path)!r}: not a Python module")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, module)
    spec.loader.exec_module(module)
    return module


def _cruise(vessels: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Initial rows ``x, y, psi, u, v, r`` and autopilot commands ``[surge, heading]``
    for ``vessels`` USVs: cruising at 3–7 m/s, each asked for a new speed and heading."""
    rng = np.random.default_rng(seed)
    rows = np.zeros((vessels, 6))
    rows[:, 2] = rng.uniform(-np.pi, np.pi, vessels)
    rows[:, 3] = rng.uniform(3.0, 7.0, vessels)
    cmds = np.column_stack(
        [rng.uniform(2.0, 8.0, vessels), rng.uniform(-np.pi, np.pi, vessels)]
    )
    return rows, cmds


def measure_numpy(
    module: ModuleType,
    env_id: str,
    n: int,
    dt: float,
    seconds: float,
    name: str = "colavgym._numpy_plant",
) -> Measurement:
    """Physics steps/s of the numpy plant + autopilot for ``n`` envs' vessels
    (``name``: the module's, for the row)."""
    vessels = n * VECTOR_ENVS[env_id].num_vessels
    params = module.UsvParams.from_config(_native.default_config(1)["usv"])
    rows, cmds = _cruise(vessels)
    plant = module.NumpyPlant.trimmed(params, rows)
    surge, heading = cmds[:, 0].copy(), cmds[:, 1].copy()
    k, t = _timed(lambda k: plant.step_autopilot(surge, heading, dt), seconds)
    return Measurement(f"numpy plant + autopilot ({name})", n, 1, None, n * k / t, k, t)


def measure_rust_plant(env_id: str, n: int, dt: float, seconds: float) -> Measurement:
    """Physics steps/s of the Rust plant + autopilot (one thread) for ``n`` envs' vessels."""
    vessels = n * VECTOR_ENVS[env_id].num_vessels
    rows, cmds = _cruise(vessels)
    state = np.column_stack([rows, np.full(vessels, 1000.0), np.zeros(vessels)])
    chunk = 50
    holder = [state]

    def step(_k: int) -> None:
        holder[0] = _native.plant_rollout(
            holder[0],
            cmds,
            mode="autopilot",
            steps=chunk,
            record=False,
            config={"dt": dt},
        )

    k, t = _timed(step, seconds, warmup=1)
    return Measurement(
        "Rust plant + autopilot (plant_rollout, 1 thread)",
        n,
        1,
        None,
        n * k * chunk / t,
        k * chunk,
        t,
    )


def _best(measure: Callable[[], Measurement], repeat: int) -> Measurement:
    """The fastest of ``repeat`` measurements: on a shared machine the least disturbed."""
    return max(
        (measure() for _ in range(max(repeat, 1))), key=lambda m: m.physics_steps_per_s
    )


def _check(
    env_id: str,
    native_envs: Sequence[int],
    sync_envs: int,
    numpy_envs: int,
    num_threads: int,
    seconds: float,
) -> None:
    """A ThroughputError naming the first argument of :func:`run` out of range."""
    for n in native_envs:
        if not 1 <= n <= _native.MAX_NUM_ENVS:
            raise ThroughputError(
                f"--num-envs {n} (expected positive counts of envs, each 1 to "
                f"MAX_NUM_ENVS = {_native.MAX_NUM_ENVS})"
            )
    for what, v, most in (
        ("--sync-envs", sync_envs, MAX_SYNC_ENVS),
        ("--numpy-envs", numpy_envs, _native.MAX_NUM_ENVS),
    ):
        if not 0 <= v <= most:
            raise ThroughputError(
                f"{what} {v} (expected a positive count of at most {most}, or 0 to skip)"
            )
    if not 0 < seconds <= MAX_SECONDS:  # also refuses NaN, which compares false
        raise ThroughputError(
            f"--seconds {seconds} (expected a finite duration in (0, {MAX_SECONDS:g}] s)"
        )
    if not 0 <= num_threads <= _native.MAX_NUM_THREADS:
        raise ThroughputError(
            f"--num-threads {num_threads} (expected 0 = one per core, or 1 to "
            f"MAX_NUM_THREADS = {_native.MAX_NUM_THREADS})"
        )
    if env_id not in VECTOR_ENVS:
        raise ThroughputError(
            f"--env {env_id!r} (expected one of {', '.join(VECTOR_ENVS)})"
        )


def run(
    *,
    env_id: str = "colavgym/Formation-v0",
    native_envs: Sequence[int] = (256, 4096),
    sync_envs: int = 256,
    numpy_envs: int = 4096,
    num_threads: int = 0,
    seconds: float = 2.0,
    numpy_plant: str | os.PathLike[str] | None = None,
    repeat: int = 1,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Measures every row; returns ``{"rows": [...], "ratios": {...}, ...}``."""
    _check(env_id, native_envs, sync_envs, numpy_envs, num_threads, seconds)
    threads = _options.native_threads(num_threads)
    say = log or (lambda _m: None)
    path = find_numpy_plant(numpy_plant) if numpy_envs else None
    dt = float(_native.default_config(VECTOR_ENVS[env_id].num_vessels)["dt"])
    rows: list[Measurement] = []
    native: dict[int, Measurement] = {}
    for n in sorted((set(native_envs) | {sync_envs, numpy_envs}) - {0}):
        say(f"measuring the native vector env, N = {n} …")
        native[n] = _best(
            lambda n=n: measure_native(env_id, n, threads, seconds), repeat
        )
        rows.append(native[n])
    sync = numpy = rust = None
    single_rust_us = None
    overhead_n = max(native_envs, default=0)
    overhead = None
    if overhead_n:
        say(f"timing the Python layer over the Rust step, N = {overhead_n} …")
        overhead = measure_python_overhead(env_id, overhead_n, threads, seconds)
    if sync_envs:
        say(f"measuring SyncVectorEnv, N = {sync_envs} …")
        sync = _best(lambda: measure_sync(env_id, sync_envs, seconds), repeat)
        rows.append(sync)
        say("timing the Rust part of one single-env step …")
        single_rust_us = min(
            measure_single_rust_us(env_id, seconds / 2) for _ in range(max(repeat, 1))
        )
    if numpy_envs:
        say(f"measuring the numpy plant, N = {numpy_envs} …")
        module, name = (
            (_numpy_plant, "colavgym._numpy_plant")
            if path is None
            else (load_numpy_plant(path), str(path))
        )
        numpy = measure_numpy(module, env_id, numpy_envs, dt, seconds, name)
        rows.append(numpy)
        say(f"measuring the Rust plant, N = {numpy_envs} …")
        rust = _best(
            lambda: measure_rust_plant(env_id, numpy_envs, dt, seconds), repeat
        )
        rows.append(rust)
    ratios: dict[str, Any] = {}
    if overhead is not None:
        ratios["python_overhead"] = {
            "num_envs": overhead_n,
            "ratio": overhead,
        }
    if sync is not None:
        nat = native[sync_envs].agent_steps_per_s or 0.0
        sync_us = 1e6 / (sync.agent_steps_per_s or 1.0)
        native_us = 1e6 / nat if nat else float("inf")
        ratios["native_vs_sync"] = {
            "num_envs": sync_envs,
            "ratio": nat / (sync.agent_steps_per_s or 1.0),
            # Where a SyncVectorEnv env step's time goes [µs].
            "sync_us_per_env_step": sync_us,
            "single_env_rust_us": single_rust_us,
            "python_us_per_env_step": sync_us - (single_rust_us or 0.0),
            "native_us_per_env_step": native_us,
        }
    if numpy is not None and rust is not None:
        ratios["native_vs_numpy"] = {
            "num_envs": numpy_envs,
            "ratio": native[numpy_envs].physics_steps_per_s / numpy.physics_steps_per_s,
        }
        ratios["native_vs_numpy"]["plant_only_ceiling"] = (
            threads * rust.physics_steps_per_s / numpy.physics_steps_per_s
        )
        ratios["rust_plant_vs_numpy"] = {
            "num_envs": numpy_envs,
            "ratio": rust.physics_steps_per_s / numpy.physics_steps_per_s,
        }
    return {
        "env_id": env_id,
        "num_threads": threads,
        "cpu_count": os.cpu_count(),
        "seconds": seconds,
        "repeat": repeat,
        "rows": [asdict(r) for r in rows],
        "ratios": ratios,
        "numpy_plant": str(path) if path else "colavgym._numpy_plant",
    }


def _si(x: float | None) -> str:
    return "—" if x is None else f"{x:,.0f}"


def format_table(result: dict[str, Any]) -> str:
    """The measurements and ratios as aligned text."""
    head = ("implementation", "N", "threads", "agent steps/s", "physics steps/s")
    body = [
        (
            r["name"],
            str(r["num_envs"]),
            str(r["threads"]),
            _si(r["agent_steps_per_s"]),
            _si(r["physics_steps_per_s"]),
        )
        for r in result["rows"]
    ]
    widths = [max(len(h), *(len(b[k]) for b in body)) for k, h in enumerate(head)]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(
            c.ljust(w) if k == 0 else c.rjust(w)
            for k, (c, w) in enumerate(zip(cells, widths, strict=True))
        )

    out = [
        (
            f"colavgym throughput: {result['env_id']}, {result['cpu_count']} cores, "
            f"native on {result['num_threads']} thread(s), best of {result['repeat']} × "
            f"{result['seconds']:g} s per row"
        ),
        "",
        line(head),
        line(["-" * w for w in widths]),
        *(line(b) for b in body),
        "",
    ]
    labels = {
        "native_vs_sync": "native / SyncVectorEnv (agent steps/s)",
        "native_vs_numpy": "native env / numpy plant (physics steps/s)",
        "rust_plant_vs_numpy": "Rust plant / numpy plant (physics steps/s)",
    }
    for key, r in result["ratios"].items():
        if key == "python_overhead":
            out.append(
                f"Python VectorEnv.step over the Rust step at N = {r['num_envs']}: "
                f"{100 * r['ratio']:+.1f} %"
            )
            continue
        out.append(f"{labels[key]} at N = {r['num_envs']}: {r['ratio']:.1f}×")
        if key == "native_vs_sync" and r.get("single_env_rust_us") is not None:
            out.append(
                f"  a SyncVectorEnv env step: {r['sync_us_per_env_step']:.1f} µs = "
                f"{r['single_env_rust_us']:.1f} µs of Rust (the single env's native "
                f"step) + {r['python_us_per_env_step']:.1f} µs of Python; the native "
                f"env: {r['native_us_per_env_step']:.2f} µs per env step."
            )
        if key == "native_vs_numpy" and "plant_only_ceiling" in r:
            out.append(
                f"  ceiling: the Rust plant alone on {result['num_threads']} perfectly "
                f"parallel thread(s) would give {r['plant_only_ceiling']:.1f}×; an env "
                "step also runs guidance, obstacles, metrics and the observation."
            )
    return "\n".join(out)


def add_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Adds the throughput options to ``parser`` (the ``colavgym throughput`` subparser)."""
    parser.description = (
        "Steps per second of the native vector env, gymnasium's SyncVectorEnv and a "
        "batched numpy plant, in one run (see colavgym.cli.throughput)."
    )
    parser.add_argument(
        "--env", default="colavgym/Formation-v0", choices=tuple(VECTOR_ENVS)
    )
    parser.add_argument(
        "--num-envs",
        type=int,
        nargs="+",
        default=[256, 4096],
        metavar="N",
        help="native vector env sizes (default 256 4096; each 1 to "
        f"{_native.MAX_NUM_ENVS})",
    )
    parser.add_argument(
        "--sync-envs",
        type=int,
        default=256,
        metavar="N",
        help=f"SyncVectorEnv size (default 256; 0 skips; at most {MAX_SYNC_ENVS})",
    )
    parser.add_argument(
        "--numpy-envs",
        type=int,
        default=4096,
        metavar="N",
        help="numpy plant size in envs (default 4096; 0 skips)",
    )
    parser.add_argument(
        "--num-threads",
        type=int,
        default=0,
        help="native env threads; 0 (default): one per core",
    )
    parser.add_argument(
        "--seconds",
        type=float,
        default=2.0,
        help=f"time per measurement [s] (default 2; at most {MAX_SECONDS:g})",
    )
    parser.add_argument(
        "--repeat",
        type=int,
        default=3,
        help="best of R measurements per row (default 3)",
    )
    parser.add_argument(
        "--numpy-plant",
        default=None,
        metavar="PATH",
        help="the numpy implementation (default: the package's colavgym._numpy_plant)",
    )
    parser.add_argument(
        "--json", default=None, metavar="FILE", help="also write the figures as JSON"
    )
    return parser


def main(args: argparse.Namespace | Sequence[str] | None = None) -> int:
    """``colavgym throughput``; returns the exit code (0, or 2 for bad input).

    ``args``: the namespace of a parser set up by :func:`add_arguments`, or an argument
    list (``None``: ``sys.argv[1:]``).
    """
    args = namespace(args, add_arguments, "colavgym throughput")
    if args.json:
        try:  # before the measurement, not after it
            check_output(args.json, "--json")
        except CliError as e:
            print(f"colavgym throughput: error: {e}", file=sys.stderr)
            return 2
    try:
        result = run(
            env_id=args.env,
            native_envs=args.num_envs,
            sync_envs=args.sync_envs,
            numpy_envs=args.numpy_envs,
            num_threads=args.num_threads,
            seconds=args.seconds,
            numpy_plant=args.numpy_plant,
            repeat=args.repeat,
            log=lambda m: print(m, file=sys.stderr, flush=True),
        )
    except (ThroughputError, _native.InvalidInputError) as e:
        print(f"colavgym throughput: error: {e}", file=sys.stderr)
        return 2
    print(format_table(result), flush=True)
    if args.json:
        try:  # atomically: a full disk leaves no truncated file
            write_text(args.json, json.dumps(result, indent=1))
        except OSError as e:
            print(f"colavgym throughput: error: {e}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
