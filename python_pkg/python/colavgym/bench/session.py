"""One bench session: checks the inputs, runs every policy on the same encounters,
checks the collided ones for avoidability, re-runs the sensitivity scales and gathers
the figures into :class:`BenchResult` (the package docs)."""

from __future__ import annotations

import json
import os
import shutil
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from colavgym import _native, _options
from colavgym import stats as st
from colavgym.bench import output
from colavgym.bench.cluster import connect
from colavgym.bench.errors import BenchError
from colavgym.bench.figures import avoidability_figures, paired, summarize
from colavgym.bench.plots import plot
from colavgym.bench.progress import Progress
from colavgym.bench.runner import (
    AVOIDABILITY_ALL,
    AVOIDABILITY_MAX,
    AVOIDABILITY_SEARCH,
    Current,
    EnvMaker,
    PolicyRun,
    avoidability_plan,
    check_avoidability,
    check_search,
    make_policy,
    run_encounters,
)
from colavgym.bench.sensitivity import (
    SENSITIVITY_EPISODES,
    SENSITIVITY_SCALES,
    scale_overrides,
    sensitivity,
)
from colavgym.bench.suites import Suite, resolve_suite
from colavgym.bench.table import format_table
from colavgym.vector import VECTOR_ENVS, ColavVectorEnv

#: A policy: a name, a ``MODULE:CALLABLE`` spec or a callable.
PolicySpec = str | Callable[[np.ndarray], Any]


@dataclass
class BenchResult:
    """What ``run`` returns."""

    #: The episodes of each policy, in the order given.
    runs: list[PolicyRun]
    #: Everything ``summary.json`` holds (the table's figures and the setup).
    summary: dict[str, Any]
    suite: Suite
    num_vessels: int
    #: The sensitivity runs' batches: policy → scale → ``STAT_NAMES`` → ``(K,)``
    #: (scale 1 is the main run, all ``N`` episodes); empty without sensitivity.
    sensitivity_runs: dict[str, dict[float, Mapping[str, np.ndarray]]] = field(
        default_factory=dict
    )

    def table(self) -> str:
        """The comparison table."""
        return format_table(self.summary)

    def write(self, out: str | os.PathLike[str], *, plots: bool = True) -> None:
        """Writes ``episodes.csv``, ``summary.json`` and (``plots``) the figures into
        ``out``, all or nothing: they are staged in a hidden folder inside it and moved
        in when complete."""
        out = Path(out)
        staging = output.staging_dir(out)
        try:
            output.write_csv(
                staging / "episodes.csv",
                self.runs,
                self.suite,
                self.summary["seed"],
                self.num_vessels,
            )
            if plots:
                plot(
                    staging / "distributions.png",
                    staging / "per_class.png",
                    self.runs,
                    self.summary,
                    self.num_vessels,
                )
            with open(staging / "summary.json", "w", encoding="utf-8") as f:
                json.dump(st.json_safe(self.summary), f, indent=1, allow_nan=False)
            output.publish(staging, out)
        finally:
            shutil.rmtree(staging, ignore_errors=True)


def _positive(what: str, v: Any, *, zero: bool = False) -> None:
    """A BenchError unless ``v`` is an int > 0 (>= 0 with ``zero``)."""
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1 - zero:
        expected = "an integer >= 0" if zero else "a positive integer"
        raise BenchError(f"{what} {v!r} (expected {expected})")


def _labels(policies: Sequence[PolicySpec]) -> list[str]:
    """Names of the policies (a callable by its ``__name__``); distinct, or a
    BenchError."""
    if not policies:
        raise BenchError(
            "no policy given (expected --policy P, e.g. --policy baseline)"
        )
    labels = [
        p if isinstance(p, str) else getattr(p, "__name__", f"{type(p).__name__}#{k}")
        for k, p in enumerate(policies)
    ]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise BenchError(f"policy {dup[0]!r} is given more than once")
    return labels


def _env_class(
    env_id: str | None, s: Suite, suite: str
) -> tuple[str, type[ColavVectorEnv]]:
    """The vector env of ``env_id``, by default the one of the suite's vessels."""
    if env_id is None:
        env_id = (
            "colavgym/SingleUSV-v0" if s.num_vessels == 1 else "colavgym/Formation-v0"
        )
    if env_id not in VECTOR_ENVS:
        raise BenchError(f"--env {env_id!r} (expected one of {', '.join(VECTOR_ENVS)})")
    cls = VECTOR_ENVS[env_id]
    if s.num_vessels is not None and s.num_vessels != cls.num_vessels:
        raise BenchError(
            f"--env {env_id} has {cls.num_vessels} vessel(s) but the scenarios of --suite "
            f"{suite!r} have {s.num_vessels}"
        )
    return env_id, cls


#: Most statistics cells a bench holds: (episodes + the sensitivity re-runs) × policies
#: × statistics columns, 8 bytes each (160 MB at the limit); more is refused before
#: anything runs, naming the figure. With the default sensitivity, 2 policies and the
#: statistics' 40-odd columns that is some 200 000 episodes.
MAX_BENCH_CELLS = 2 * 10**7


def _check_counts(
    episodes: int,
    num_envs: int,
    sensitivity_episodes: int | None,
    avoidability_max: int,
    num_threads: int,
    seed: int,
    action_level: str,
    policies: int = 1,
) -> None:
    _positive("--episodes", episodes)
    _positive("--num-envs", num_envs)
    if sensitivity_episodes is not None:
        _positive("--sensitivity-episodes", sensitivity_episodes, zero=True)
    reruns = (len(SENSITIVITY_SCALES) - 1) * min(episodes, sensitivity_episodes or 0)
    cells = (episodes + reruns) * policies * len(st.NAMES)
    if cells > MAX_BENCH_CELLS:
        raise BenchError(
            f"--episodes {episodes}: {episodes + reruns} episodes (with the sensitivity "
            f"re-runs) × {policies} policies × {len(st.NAMES)} statistics columns = "
            f"{cells:.4g} cells, more than a bench holds (at most MAX_BENCH_CELLS = "
            f"{MAX_BENCH_CELLS:.4g}, i.e. {MAX_BENCH_CELLS // (policies * len(st.NAMES))}"
            " episodes in all for this many policies; expected fewer episodes, or "
            "several benches with consecutive --seed)"
        )
    _positive("--avoidability-max", avoidability_max, zero=True)
    if not 0 <= num_threads <= _native.MAX_NUM_THREADS:
        raise BenchError(
            f"--num-threads {num_threads} (expected 0 = one per core, or 1 to "
            f"MAX_NUM_THREADS = {_native.MAX_NUM_THREADS})"
        )
    if not 0 <= seed <= 2**64 - 1 - episodes:
        raise BenchError(f"--seed {seed} (expected 0 <= seed <= 2**64 - 1 - episodes)")
    if action_level not in _native.ACTION_LEVELS:
        raise BenchError(
            f"--action-level {action_level!r} (expected one of "
            f"{', '.join(_native.ACTION_LEVELS)})"
        )


def run(
    policies: Sequence[PolicySpec],
    *,
    suite: str = "colregs",
    episodes: int | None = None,
    num_envs: int = 256,
    seed: int = 0,
    env_id: str | None = None,
    action_level: str = "guidance",
    num_threads: int = 0,
    observed_obstacles: int | None = None,
    config: Mapping[str, Any] | None = None,
    scenario_dir: str | os.PathLike[str] | None = None,
    progress: bool = True,
    stream: TextIO | None = None,
    sensitivity_episodes: int | None = SENSITIVITY_EPISODES,
    avoidability: bool = True,
    avoidability_max: int = AVOIDABILITY_MAX,
    avoidability_search: str = AVOIDABILITY_SEARCH,
    ray: bool | str | None = None,
) -> BenchResult:
    """Runs the bench: every policy on encounters ``0..episodes-1`` of ``suite``
    (package docs). Policies are names, ``MODULE:CALLABLE`` specs or callables;
    ``config``: EnvConfig overrides of every env. The sensitivity runs cover the first
    ``sensitivity_episodes`` encounters (all of them when ``episodes`` is smaller; none
    when 0 or None). ``avoidability``: check the collided episodes (every one of the
    baseline, the first ``avoidability_max`` of the other policies);
    ``avoidability_search``: ``first`` (the default: stop at the first avoiding stage,
    ``best_clearance`` empty where it stopped) or ``full`` (the whole grid: the same
    labels, and every checked episode's ``best_clearance``). ``ray``: run the
    encounters over Ray (``colavgym.bench.cluster``) — ``True`` on a local Ray
    instance (or the one this process is connected to), a string on the cluster at that
    address. Raises BenchError on bad input (before anything runs), PolicyFailure when a
    policy fails while running, RunFailure when the run cannot finish."""
    labels = _labels(policies)
    s = resolve_suite(suite, scenario_dir)
    if episodes is None:
        episodes = 1000 if s.sampled else len(s.files)
    _check_counts(
        episodes,
        num_envs,
        sensitivity_episodes,
        avoidability_max,
        num_threads,
        seed,
        action_level,
        len(labels),
    )
    check_search(avoidability_search)
    sens_k = min(episodes, sensitivity_episodes or 0)
    env_id, cls = _env_class(env_id, s, suite)
    threads = _options.native_threads(num_threads)
    kwargs: dict[str, Any] = {"action_level": action_level, **(config or {})}
    if observed_obstacles is not None:
        kwargs["observed_obstacles"] = observed_obstacles

    factory = EnvMaker(env_id, s, threads, kwargs)
    try:
        probe = factory(1, None if s.sampled else s.files[0])
    except _native.ColavError as e:
        raise BenchError(str(e)) from None
    env_config, action_dim = probe.config, int(probe.single_action_space.shape[0])
    probe.close()
    current = Current()

    def load(k: int) -> Any:
        return make_policy(
            policies[k],
            action_dim=action_dim,
            seed=seed,
            current=current,
            name=labels[k],
        )

    loaded = [load(k) for k in range(len(policies))]
    width = min(max(len(p.name) for p in loaded), 40)

    def go(k: int, pol: Any, n: int, label: str, make: EnvMaker) -> PolicyRun:
        bar = Progress(n, label, stream, enabled=progress)
        try:
            if cluster is None:
                return run_encounters(
                    make, pol, current, s, n, num_envs=num_envs, seed=seed, progress=bar
                )
            return cluster.run_encounters(
                make,
                policies[k],
                pol.name,
                s,
                n,
                num_envs=num_envs,
                seed=seed,
                action_dim=action_dim,
                progress=bar,
            )
        finally:
            bar.close()

    with connect(ray) as cluster:
        runs = [
            go(k, pol, episodes, f"{pol.name:<{width}}", factory)
            for k, pol in enumerate(loaded)
        ]
        t_avoid = time.perf_counter()
        if avoidability:
            checks = len(avoidability_plan(runs, avoidability_max)[1])
            bar = Progress(
                checks,
                f"{'avoidability':<{width}}",
                stream,
                enabled=progress and checks > 0,
                unit="checks",
            )
            try:
                check_avoidability(
                    runs, factory, s, seed, avoidability_max, bar, avoidability_search
                )
            finally:
                bar.close()
        t_avoid = time.perf_counter() - t_avoid
        t_sens = time.perf_counter()
        # The sensitivity re-runs: fresh policies, same encounters, scaled evaluator.
        scaled = {
            f: scale_overrides(env_config, f)
            for f in SENSITIVITY_SCALES
            if sens_k and f != 1.0
        }
        sens_stats: dict[str, dict[float, Mapping[str, np.ndarray]]] = {}
        for k, r in enumerate(runs if sens_k else []):
            sens_stats[r.name] = {1.0: r.stats}
            for f, overrides in scaled.items():
                sens_stats[r.name][f] = go(
                    k,
                    load(k),
                    sens_k,
                    f"{labels[k]:<{width}} ×{f:g}",
                    factory.with_overrides(overrides),
                ).stats
        t_sens = time.perf_counter() - t_sens
        ray_summary = cluster.summary() if cluster is not None else None
    summary: dict[str, Any] = {
        "complete": True,
        "colavgym_version": _native.__version__,
        "env_id": env_id,
        "action_level": action_level,
        "suite": {
            "name": s.name,
            "kinds": s.kinds,
            "sampler": s.sampler or None,
            "files": s.files or None,
        },
        "episodes": episodes,
        "num_envs": min(num_envs, episodes),
        "num_threads": threads,
        "ray": ray_summary,
        "seed": seed,
        "encounter_seed": "encounter j is the first episode of an env seeded seed + j",
        "config": {
            k: env_config[k]
            for k in ("sweep", "sweep_limits", "cable", "evaluator", "colregs")
            if k in env_config
        },
        "stat_columns": [vars(c) for c in st.COLUMNS],
        "avoidability": {
            "enabled": avoidability,
            "all_collisions_of": list(AVOIDABILITY_ALL),
            "max_per_policy": avoidability_max,
            "search": avoidability_search,
            "wall": t_avoid if avoidability else None,
        },
        "sensitivity": {
            "scales": list(SENSITIVITY_SCALES),
            "episodes": sens_k,
            "overrides": {f"{f:g}": o for f, o in scaled.items()},
            "wall": t_sens,
        }
        if sens_k
        else None,
        "policies": {},
        "paired": {},
    }
    for r in runs:
        fig = summarize(
            r.stats, env_config, cls.num_vessels, reference_used=r.reference_used
        )
        steps = float(np.nansum(r.stats["length"]))
        fig["timing"] = {
            "wall": r.wall,
            "batch_steps": r.agent_steps,
            "agent_steps": int(steps),
            "agent_steps_per_s": steps / r.wall if r.wall > 0 else None,
            "episodes_per_s": episodes / r.wall if r.wall > 0 else None,
        }
        fig["avoidability"] = avoidability_figures(r) if avoidability else None
        fig["sensitivity"] = (
            sensitivity(sens_stats[r.name], sens_k) if r.name in sens_stats else None
        )
        summary["policies"][r.name] = fig
    for r in runs[1:]:
        summary["paired"][r.name] = paired(runs[0], r)
    return BenchResult(runs, summary, s, cls.num_vessels, sens_stats)
