"""``colavgym run`` (one scenario file run to its end, its rows streamed to a CSV) and
``colavgym scenarios`` (the built-in scenarios)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from colavgym import _native
from colavgym._interrupt import printable
from colavgym.cli._output import (
    CliError,
    _need_matplotlib,
    _write_rows,
    atomic_path,
    atomic_text,
    check_output,
    check_seed,
    info,
)
from colavgym.cli.plots import Trajectory
from colavgym.policies import PolicyError, load_policy
from colavgym.stats import json_safe


def add_run_arguments(run: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of ``colavgym run``."""
    run.description = (
        "Run one scenario file to its end; write one CSV row per physics step and print "
        "the episode metrics as one JSON line. Limits: a scenario of more than "
        f"{MAX_RUN_ROWS} rows (duration / dt) is refused before it runs; --plot draws "
        f"at most {PLOT_ROWS} of the rows (evenly spaced, and the last)."
    )
    run.add_argument(
        "--scenario",
        required=True,
        metavar="FILE.toml|NAME",
        help="a scenario file, or a built-in scenario such as thesis/05_head_on "
        "(colavgym scenarios lists them)",
    )
    run.add_argument(
        "--policy",
        default="baseline",
        help="baseline (the reference policy, default), random, zero, ppo-direct, "
        "ppo-residual (shipped PPO agents: colavgym.trained), or "
        "MODULE:CALLABLE: a callable taking the (1, D) float32 observation and returning "
        "(1, A) actions (see colavgym.policies for the protocol)",
    )
    run.add_argument(
        "--action-level", default=None, choices=_native.ACTION_LEVELS, metavar="LEVEL"
    )
    run.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    run.add_argument(
        "--config",
        action="append",
        default=[],
        metavar="TOML",
        help="EnvConfig overrides as TOML, e.g. 'decision_interval = 0.5' (repeatable)",
    )
    run.add_argument("--out", required=True, metavar="TRAJ.csv")
    run.add_argument("--plot", metavar="FIG.png", help="also draw the run's figure")
    return run


def add_scenarios_arguments(sc: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of ``colavgym scenarios``."""
    sc.description = (
        "List the scenarios built into the package; any --scenario and the envs' "
        "scenario= take their names."
    )
    sc.add_argument(
        "--show", metavar="NAME", help="print the TOML of the built-in scenario NAME"
    )
    return sc


#: Most rows ``run`` writes (one per physics step, ``duration / dt`` of them): a scenario
#: that could run longer is refused before it starts. 10**6 rows are 27.8 h of simulated
#: time at the default ``dt`` = 0.1 s; the CSV takes about 12 bytes a cell (266 MB for
#: the 22 columns of a formation with one obstacle, more with a cable's node columns),
#: :func:`run_scenario`'s memory 8 bytes a cell.
MAX_RUN_ROWS = 10**6
#: Most rows ``--plot`` keeps for its figure: beyond, every second kept row is dropped
#: (and the stride doubled), so a long run's figure costs bounded memory; the last row is
#: always drawn.
PLOT_ROWS = 20_000


def check_rows(native: Any, what: str = "--scenario") -> int:
    """The most rows a run of ``native`` (a NativeRun) writes, ``duration / dt`` + 1;
    a CliError (code 2) naming the limit when that exceeds :data:`MAX_RUN_ROWS`."""
    dt, duration = float(native.dt), float(native.duration)
    rows = math.ceil(duration / dt) + 1 if dt > 0 else math.inf
    if rows > MAX_RUN_ROWS:
        raise CliError(
            f"{what} {printable(str(native.file))!r}: duration = {duration:g} s at "
            f"dt = {dt:g} s is {rows:.4g} rows, more than a run writes (at most "
            f"MAX_RUN_ROWS = {MAX_RUN_ROWS} rows, {MAX_RUN_ROWS * dt:g} s at this dt; "
            "expected a shorter duration or a larger dt)",
            code=2,
        )
    return int(rows)


class Decimated:
    """The rows kept for the figure: every ``stride``-th physics step, at most
    :data:`PLOT_ROWS` of them (the stride doubles when full), and always the last row."""

    def __init__(self, most: int = PLOT_ROWS) -> None:
        self.most, self.stride, self.seen = most, 1, 0
        self.kept: list[np.ndarray] = []
        self.count = 0
        self.last: np.ndarray | None = None

    def add(self, rows: np.ndarray) -> None:
        """Takes one agent step's rows."""
        if len(rows) == 0:
            return
        idx = np.arange(self.seen, self.seen + len(rows))
        self.seen += len(rows)
        self.last = rows[-1:].copy()
        take = rows[idx % self.stride == 0]
        if len(take):
            self.kept.append(take.copy())
            self.count += len(take)
        while self.count > self.most:
            whole = np.concatenate(self.kept)
            # The kept rows are steps 0, s, 2s, ...: keep 0, 2s, 4s, ...
            self.kept = [whole[::2]]
            self.count = len(self.kept[0])
            self.stride *= 2

    def chunks(self) -> list[np.ndarray]:
        """The kept rows, the last row appended if the stride skipped it."""
        if self.last is None:
            return []
        if (self.seen - 1) % self.stride == 0:
            return self.kept
        return [*self.kept, self.last]


def run_scenario(
    scenario: str | os.PathLike[str],
    policy: str,
    *,
    action_level: str | None = None,
    seed: int = 0,
    config: str | dict[str, Any] | None = None,
) -> tuple[Trajectory, dict[str, Any]]:
    """Runs ``scenario`` to its end with ``policy`` (``baseline``, ``random``, ``zero``
    or ``MODULE:CALLABLE``); returns the trajectory (one row per physics step) and the
    episode metrics. Raises CliError (code 2 for bad input, 1 for a failing policy)."""
    chunks: list[np.ndarray] = []
    native, metrics = _run(
        scenario,
        policy,
        chunks.append,
        action_level=action_level,
        seed=seed,
        config=config,
    )
    return _trajectory(native, chunks), metrics


def _trajectory(native: Any, chunks: list[np.ndarray]) -> Trajectory:
    width = len(native.columns())
    return Trajectory(
        columns=native.columns(),
        rows=np.concatenate(chunks) if chunks else np.zeros((0, width)),
        name=native.name,
        num_vessels=native.num_vessels,
        waypoints=native.waypoints,
        obstacle_radii=native.obstacle_radii,
        d_ca=native.d_ca,
        vessel_radius=native.vessel_radius,
        cable_working_load=native.config().get("cable", {}).get("working_load"),
    )


def _run(
    scenario: str | os.PathLike[str],
    policy: str,
    sink: Callable[[np.ndarray], None],
    *,
    action_level: str | None,
    seed: int,
    config: str | dict[str, Any] | None,
    native: Any = None,
) -> tuple[Any, dict[str, Any]]:
    """Runs the scenario, handing each agent step's rows to ``sink`` as they come (none
    are kept here); returns the NativeRun and the metrics."""
    if native is None:
        native = open_run(scenario, action_level=action_level, seed=seed, config=config)
    check_rows(native)
    reference: list[np.ndarray] = []
    try:
        act = load_policy(
            policy,
            action_dim=native.action_dim,
            seed=seed,
            reference=lambda: reference[0][None, :],
        )
    except PolicyError as e:
        raise CliError(str(e), code=2) from None
    while not native.done:
        obs = native.observe()[None, :]
        # Every agent step, so the mode column is the reference policy's mode.
        reference[:] = [native.reference_action()]
        try:
            action = act(obs)
        except PolicyError as e:
            raise CliError(f"{e} (at t = {native.time:.1f} s)", code=1) from None
        _reward, _term, _trunc, rows = native.step(action[0])
        sink(rows)
    metrics = native.metrics()
    metrics["policy"] = policy
    metrics["file"] = native.file
    return native, metrics


def open_run(
    scenario: str | os.PathLike[str],
    *,
    action_level: str | None = None,
    seed: int = 0,
    config: str | dict[str, Any] | None = None,
) -> Any:
    """The NativeRun of ``scenario``, or a CliError (code 2) naming what is wrong."""
    try:
        return _native.NativeRun(
            scenario, action_level=action_level, seed=seed, config=config
        )
    except _native.ColavError as e:
        # The native messages name the file, or the --config key, at fault.
        raise CliError(str(e), code=2) from None


def metrics_json(metrics: dict[str, Any]) -> str:
    """Metrics as one line of strict JSON (inf and NaN as null)."""
    return json.dumps(json_safe(metrics), allow_nan=False)


def _plot_title(traj: Trajectory, metrics: dict[str, Any]) -> str:
    d = metrics.get("min_barycenter_obstacle")
    dist = (
        f"min. barycenter–obstacle distance {d:.1f} m" if d and math.isfinite(d) else ""
    )
    outcome = (
        "success"
        if metrics.get("success")
        else f"collision: {metrics['collision_name']}"
    )
    if not metrics.get("success") and metrics.get("collision") == 0:
        outcome = "time out"
    return f"{traj.name} — policy {metrics['policy']}, {outcome}; {dist}"


def cmd_run(args: argparse.Namespace) -> int:
    """``colavgym run``."""
    if args.plot:
        _need_matplotlib()
    check_seed(args.seed)
    config = "\n".join(args.config) if args.config else None
    native = open_run(
        args.scenario, action_level=args.action_level, seed=args.seed, config=config
    )
    check_rows(native)
    # Before the run: a bad --out or --plot fails now, not after the whole episode.
    check_output(args.out, "--out")
    if args.plot:
        check_output(args.plot, "--plot")
    t0 = time.perf_counter()
    kept = Decimated()
    count = 0
    # Rows go to disk agent step by agent step (memory stays bounded); the file gets its
    # name only when the run and the write are complete.
    with atomic_text(args.out) as f:
        f.write(",".join(native.columns()) + "\n")

        def sink(rows: np.ndarray) -> None:
            nonlocal count
            count += len(rows)
            _write_rows(f, rows)
            if args.plot:
                kept.add(rows)

        native, metrics = _run(
            args.scenario,
            args.policy,
            sink,
            action_level=args.action_level,
            seed=args.seed,
            config=config,
            native=native,
        )
    info(
        f"colavgym run: {printable(native.name)}: {count} physics steps with policy "
        f"{args.policy} in {time.perf_counter() - t0:.2f} s"
    )
    info(f"wrote {args.out}")
    if args.plot:
        from colavgym.cli.plots import plot_trajectory

        traj = _trajectory(native, kept.chunks())
        with atomic_path(args.plot) as tmp:
            plot_trajectory(traj, tmp, title=_plot_title(traj, metrics))
        info(f"wrote {args.plot}")
    print(metrics_json(metrics), flush=True)
    return 0


def cmd_scenarios(args: argparse.Namespace) -> int:
    """``colavgym scenarios``."""
    if args.show is not None:
        try:
            text = _native.builtin_scenario_text(args.show)
        except _native.ConfigError as e:
            raise CliError(str(e), code=2) from None
        sys.stdout.write(text)
        return 0
    listing = _native.builtin_scenarios()
    width = max(len(name) for name, _ in listing)
    for name, description in listing:
        print(f"{name.ljust(width)}  {description}")
    return 0
