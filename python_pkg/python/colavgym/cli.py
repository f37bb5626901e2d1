"""The ``colavgym`` command line (console script ``colavgym = "colavgym.cli:main"``).

Subcommands
-----------
``run --scenario FILE.toml [--policy P] [--action-level L] [--seed S] --out TRAJ.csv [--plot FIG.png]``
    Runs one scenario file to its end (collision, last waypoint or time) and writes one
    CSV row per physics step. The columns are exactly ``t,x1,y1,psi1,u1,v1,r1,x2,y2,psi2,
    u2,v2,r2,xb,yb,mode`` (NED metres north/east, heading ψ [rad], surge/sway [m/s], yaw
    rate [rad/s] of vessel 1 and 2, the barycenter, and the reference policy's mode: 0 path
    following, 1 collision avoidance, 2 critical), then ``ox{j},oy{j}`` per obstacle j =
    1..n, then ``along_track,cross_track,formation_along,formation_cross`` [m]. Vessel-2
    and formation columns are empty for a single-USV scenario. The reference policy runs
    beside any policy, so ``mode`` is always its mode. The episode metrics are printed as
    one JSON line on stdout (non-finite numbers as ``null``); everything else goes to
    stderr. ``P`` is ``baseline`` (default), ``random``, ``zero`` or ``MODULE:CALLABLE`` (see
    :mod:`colavgym.policies` for the protocol). ``--plot`` draws the thesis-style figure. The
    metrics follow the statistics' convention (:mod:`colavgym.stats`): ``collision`` and
    ``situation`` are codes, ``collision_name`` and ``situation_name`` their names.
``scenarios [--show NAME]``
    Lists the scenarios built into the package (the thesis reproduction set
    ``thesis/...`` and examples ``examples/...``) with their descriptions; ``--show``
    prints one's TOML, a starting point for a scenario file of your own. Every
    ``--scenario`` (and the envs' ``scenario=``) takes these names as well as file paths.
``reproduce --out DIR [--scenarios DIR]``
    Runs the thesis reproduction set (built in; ``--scenarios`` runs a folder of
    scenario files instead), writes ``DIR/reproduction.md`` (the document of
    docs/reproduction.md) and, per scenario, ``DIR/<name>.png`` and ``DIR/<name>.csv``.
``demo [--out DIR] [--episodes N] [--no-sensitivity] [--sensitivity-episodes K]``
    ``reproduce`` into ``DIR``, then ``N`` (default 1000) sampled encounters of every kind
    with the reference policy through the native vector env; prints a summary table and
    writes ``DIR/summary.md``, ``DIR/encounters.csv`` and ``DIR/encounters.png``. The
    summary has one per-class table by the evaluator's situation of the first encounter
    and one by the kind the sampler drew, and the sensitivity table (evaluator violation
    rate per sampled kind at threshold scales ×0.8 / ×1 / ×1.2, the first ``K`` encounters
    re-run; see :mod:`colavgym.summary`).
``throughput [--num-envs N [N ...]] ...``
    Steps per second of the native vector env against the alternatives
    (:mod:`colavgym.throughput`).
``bench --policy P [--policy Q ...] --out DIR ...``
    Policies compared on the same seeded encounters (:mod:`colavgym.bench`).

One parser holds every subcommand: each command's ``add_arguments(parser)`` fills its
subparser, so ``colavgym COMMAND --help`` lists its options and an unknown option is a
usage error (exit code 2) for every command.

Outputs: every file is written to a temporary file in its target directory and renamed
into place only when complete, so an interrupted run, a policy failure or a full disk
never leaves a file that looks finished. ``run`` streams its rows to that file agent
step by agent step (bounded memory; ``--plot`` keeps the rows for the figure). The output
paths are checked before the long work starts (the directory can be written, ``--out``
is not a directory); any I/O error is one line ``colavgym CMD: error: ...`` with exit
code 2. ``reproduce`` names its files after the scenarios' ``name``: a name that is not
a plain file stem (letters, digits, ``_``, ``-``, ``.``; not starting with ``.``; at most
100 characters) or that two scenarios share is rejected before anything is written.

Exit codes: 0 success, 1 a failure while running (e.g. a policy returning NaN), 2 bad
input (usage, scenario file, policy spec, seed, output path, an I/O error, a missing
optional dependency).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import re
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from colavgym import _native, bench, summary, throughput
from colavgym.bench import cli as bench_cli
from colavgym.plots import Trajectory
from colavgym.policies import PolicyError, load_policy
from colavgym.stats import json_safe

#: Largest seed + 1: seeds are unsigned 64-bit integers.
SEED_LIMIT = 2**64

#: What ``reproduce`` accepts as a scenario ``name`` (it becomes a file stem).
SAFE_STEM = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]{0,99}")


class CliError(Exception):
    """A failure reported as ``colavgym CMD: error: message`` with exit code ``code``."""

    def __init__(self, message: str, code: int = 1):
        super().__init__(message)
        self.code = code


def info(message: str) -> None:
    """Progress and information: stderr, so stdout stays machine-readable."""
    print(message, file=sys.stderr, flush=True)


def add_run_arguments(run: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of ``colavgym run``."""
    run.description = (
        "Run one scenario file to its end; write one CSV row per physics step and print "
        "the episode metrics as one JSON line."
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
        help="baseline (the reference policy, default), random, zero, or "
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


def add_reproduce_arguments(rep: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of ``colavgym reproduce``."""
    rep.description = (
        "Run the thesis reproduction set; write its table and one figure per scenario."
    )
    rep.add_argument("--out", required=True, metavar="DIR")
    rep.add_argument(
        "--scenarios",
        metavar="DIR",
        help="folder of scenario files (default: the built-in thesis set)",
    )
    return rep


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


def add_demo_arguments(demo: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of ``colavgym demo``."""
    demo.description = (
        "Run `reproduce`, then a batch of sampled encounters of every kind with the "
        "reference policy, and print a summary table."
    )
    demo.add_argument("--out", default="out", metavar="DIR", help="default: out")
    demo.add_argument("--episodes", type=int, default=1000, metavar="N")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--num-vessels", type=int, default=2, choices=(1, 2))
    demo.add_argument(
        "--num-threads", type=int, default=0, help="0 (default): one per core"
    )
    demo.add_argument(
        "--sensitivity",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="the COLREGs sensitivity table: re-run encounters with the evaluator's "
        "thresholds scaled (default on)",
    )
    demo.add_argument(
        "--sensitivity-episodes",
        type=int,
        default=None,
        metavar="K",
        help="encounters re-run per threshold scale: the first K (default "
        "min(N, colavgym.bench.SENSITIVITY_EPISODES))",
    )
    return demo


@dataclass(frozen=True)
class Command:
    """A subcommand: its one-line help, the function adding its options to its
    subparser and the one running it on the parsed namespace (returns the exit code)."""

    help: str
    add_arguments: Callable[[argparse.ArgumentParser], argparse.ArgumentParser]
    main: Callable[[argparse.Namespace], int]


def commands() -> dict[str, Command]:
    """Every subcommand, in the order of ``colavgym --help``."""
    return {
        "run": Command(
            "run one scenario and write its trajectory", add_run_arguments, cmd_run
        ),
        "scenarios": Command(
            "list the built-in scenarios", add_scenarios_arguments, cmd_scenarios
        ),
        "reproduce": Command(
            "run the thesis reproduction set", add_reproduce_arguments, cmd_reproduce
        ),
        "demo": Command(
            "reproduce the thesis, then a batch of sampled encounters",
            add_demo_arguments,
            cmd_demo,
        ),
        "throughput": Command(
            throughput.HELP, throughput.add_arguments, throughput.main
        ),
        "bench": Command(bench_cli.HELP, bench_cli.add_arguments, bench_cli.main),
    }


def build_parser() -> argparse.ArgumentParser:
    """The one argument parser: a subparser per command, each filled by the command's
    own ``add_arguments``."""
    parser = argparse.ArgumentParser(
        prog="colavgym",
        description="Collision avoidance for water-jet USVs: run scenarios, reproduce the "
        "thesis, benchmark policies, measure throughput.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, command in commands().items():
        command.add_arguments(sub.add_parser(name, help=command.help))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the process exit code."""
    args = build_parser().parse_args(argv)
    try:
        return int(commands()[args.command].main(args) or 0)
    except CliError as e:
        info(f"colavgym {args.command}: error: {e}")
        return e.code
    except _native.InvalidInputError as e:
        # A bad value (e.g. --num-threads beyond MAX_NUM_THREADS): bad input, exit 2.
        info(f"colavgym {args.command}: error: {e}")
        return 2
    except _native.ColavError as e:
        info(f"colavgym {args.command}: error: {e}")
        return 1
    except BrokenPipeError:
        # stdout closed early (`colavgym run ... | head`): not an error of ours.
        sys.stderr.close()
        return 0
    except OSError as e:
        # A directory as --out, a read-only folder, a full disk: one line, not a trace.
        info(f"colavgym {args.command}: error: {_os_error(e)}")
        return 2
    except KeyboardInterrupt:
        info(f"colavgym {args.command}: interrupted")
        return 130


# ------------------------------------------------------------------------ outputs


def _os_error(e: OSError) -> str:
    """An OSError as one line: what failed and on which path."""
    what = e.strerror or str(e) or type(e).__name__
    if e.filename is not None:
        return f"{os.fsdecode(e.filename)}: {what}"
    return what


def check_seed(seed: int, option: str = "--seed") -> int:
    """``seed`` if in [0, 2**64), else a CliError with exit code 2."""
    if not 0 <= seed < SEED_LIMIT:
        raise CliError(
            f"{option} {seed} is out of range (expected 0 <= seed < 2**64)", code=2
        )
    return seed


def check_output(path: str | os.PathLike[str], option: str) -> Path:
    """Checks, before the long work, that the file ``path`` can be written: not a
    directory, its directory creatable and writable (a probe file is made and removed).
    Raises CliError (exit code 2) naming ``option``."""
    p = Path(path)
    if p.is_dir():
        raise CliError(
            f"{option} {str(path)!r} is a directory (expected a file path)", code=2
        )
    if p.exists() and not p.is_file():
        # A device or a pipe: the rename at the end would replace it.
        raise CliError(
            f"{option} {str(path)!r} is not a regular file (expected a file path)",
            code=2,
        )
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(
            prefix=f".{p.name}.", suffix=".probe", dir=p.parent
        )
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise CliError(
            f"{option} {str(path)!r}: cannot write there ({_os_error(e)})", code=2
        ) from None
    return p


def check_output_dir(path: str | os.PathLike[str], option: str = "--out") -> Path:
    """Like :func:`check_output` for a folder ``path`` (created when missing)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise CliError(f"{option} {str(path)!r} exists and is not a directory", code=2)
    try:
        p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".colavgym.", suffix=".probe", dir=p)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise CliError(
            f"{option} {str(path)!r}: cannot write there ({_os_error(e)})", code=2
        ) from None
    return p


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path in ``path``'s directory (same suffix, so writers that go by the
    extension still work), renamed to ``path`` when the block ends without an error and
    removed when it raises. The final name only ever appears complete."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=f".tmp{target.suffix}", dir=target.parent
    )
    os.close(fd)
    # mkstemp makes the file 0600; the output gets the mode open() would give it.
    os.chmod(tmp, 0o666 & ~_umask())
    try:
        yield Path(tmp)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_text(path: str | os.PathLike[str]) -> Iterator[io.TextIOBase]:
    """A text file (UTF-8, no newline translation) written to a temporary file beside
    ``path``, flushed to disk and renamed to ``path`` when the block ends."""
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as f:
        yield f
        f.flush()
        os.fsync(f.fileno())


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """``text`` into ``path``, atomically (:func:`atomic_text`)."""
    with atomic_text(path) as f:
        f.write(text)


# ---------------------------------------------------------------------------- run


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


def _csv_rows(rows: np.ndarray) -> str:
    """Rows as CSV lines (``%.10g``), NaN as an empty cell."""
    buf = io.StringIO()
    np.savetxt(buf, rows, fmt="%.10g", delimiter=",")
    # Only NaN prints as "nan" under %g: the not-applicable cells become empty.
    return buf.getvalue().replace("nan", "")


def _write_rows(f: io.TextIOBase, rows: np.ndarray) -> None:
    """Appends one agent step's rows to the open CSV ``f``."""
    f.write(_csv_rows(rows))


def write_csv(path: str | os.PathLike[str], traj: Trajectory) -> None:
    """The trajectory as CSV: a header, one row per physics step, NaN as an empty cell
    (written atomically, :func:`atomic_text`)."""
    with atomic_text(path) as f:
        f.write(",".join(traj.columns) + "\n")
        _write_rows(f, traj.rows)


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
    # Before the run: a bad --out or --plot fails now, not after the whole episode.
    check_output(args.out, "--out")
    if args.plot:
        check_output(args.plot, "--plot")
    t0 = time.perf_counter()
    kept: list[np.ndarray] = []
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
                kept.append(rows)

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
        f"colavgym run: {native.name}: {count} physics steps with policy "
        f"{args.policy} in {time.perf_counter() - t0:.2f} s"
    )
    info(f"wrote {args.out}")
    if args.plot:
        from colavgym.plots import plot_trajectory

        traj = _trajectory(native, kept)
        with atomic_path(args.plot) as tmp:
            plot_trajectory(traj, tmp, title=_plot_title(traj, metrics))
        info(f"wrote {args.plot}")
    print(metrics_json(metrics), flush=True)
    return 0


def _need_matplotlib() -> None:
    from colavgym.plots import MissingMatplotlib, require_matplotlib

    try:
        require_matplotlib()
    except MissingMatplotlib as e:
        raise CliError(str(e), code=2) from None


# ---------------------------------------------------------------------- scenarios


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


# ---------------------------------------------------------------------- reproduce


def reproduce(out: str | os.PathLike[str], scenarios: str | None = None) -> list[Path]:
    """Runs the reproduction set into ``out``; returns the figure paths."""
    _need_matplotlib()
    from colavgym.plots import plot_trajectory

    out_dir = check_output_dir(out)
    t0 = time.perf_counter()
    try:
        doc, results = _native.reproduction(scenarios)
    except _native.ColavError as e:
        raise CliError(str(e), code=2) from None
    check_names(results)
    write_text(out_dir / "reproduction.md", doc)
    info(
        f"ran {len(results)} reproduction scenarios in {time.perf_counter() - t0:.2f} s; "
        "recording and drawing them"
    )
    figures = []
    for r in results:
        traj, metrics = run_scenario(r["file"], "baseline")
        # The table's run and this recorded run are the same episode: say so if not.
        d = metrics["min_barycenter_obstacle"]
        if not math.isclose(d, r["min_distance"], rel_tol=1e-9, abs_tol=1e-9):
            info(
                f"warning: {r['name']}: the recorded run's minimum distance {d:.3f} m "
                f"differs from the table's {r['min_distance']:.3f} m"
            )
        write_csv(out_dir / f"{r['name']}.csv", traj)
        fig = out_dir / f"{r['name']}.png"
        thesis = r["thesis"]
        if thesis.startswith("(") and thesis.endswith(")"):
            thesis = thesis[1:-1]
        with atomic_path(fig) as tmp:
            plot_trajectory(
                traj,
                tmp,
                title=f"{r['name']}: min. barycenter–obstacle distance "
                f"{r['min_distance']:.1f} m (thesis: {thesis})",
                subtitle=f"{r['class']}, turn {r['turn']}, max mode {r['max_mode']}, "
                f"collision {r['collision_name']}",
            )
        figures.append(fig)
        info(f"  {r['name']}: {r['min_distance']:.1f} m → {fig}")
    return figures


def check_names(results: Sequence[dict[str, Any]]) -> None:
    """Every scenario ``name`` a safe file stem (:data:`SAFE_STEM`), no two alike: the
    names become ``DIR/<name>.csv`` and ``.png``. Raises CliError (code 2) naming the
    scenario file."""
    seen: dict[str, str] = {}
    for r in results:
        name, file = r["name"], r["file"]
        if not SAFE_STEM.fullmatch(name) or name in (".", ".."):
            raise CliError(
                f"{file}: name = {name!r} cannot name an output file (expected 1 to 100 "
                "letters, digits, '_', '-' or '.', not starting with '.'); nothing written",
                code=2,
            )
        key = name.casefold()  # one file on a case-insensitive file system
        if key in seen:
            raise CliError(
                f"{file}: name = {name!r} is also the name of {seen[key]} (expected "
                "distinct scenario names: each names its output files); nothing written",
                code=2,
            )
        seen[key] = file


def _table_of(doc: str) -> str:
    return "\n".join(line for line in doc.splitlines() if line.startswith("|"))


def cmd_reproduce(args: argparse.Namespace) -> int:
    """``colavgym reproduce``."""
    figures = reproduce(args.out, args.scenarios)
    out_dir = Path(args.out)
    print(_table_of((out_dir / "reproduction.md").read_text(encoding="utf-8")))
    print(f"\ntable: {out_dir / 'reproduction.md'}")
    print(
        f"figures ({len(figures)}): {out_dir}/<scenario>.png, trajectories: {out_dir}/<scenario>.csv"
    )
    return 0


# --------------------------------------------------------------------------- demo


def cmd_demo(args: argparse.Namespace) -> int:
    """``colavgym demo``."""
    from colavgym.plots import plot_encounters

    if args.episodes < 1:
        raise CliError(f"--episodes {args.episodes} (expected at least 1)", code=2)
    check_seed(args.seed)
    if args.num_threads < 0:
        raise CliError(f"--num-threads {args.num_threads} (expected 0 or more)", code=2)
    sens_k = min(args.episodes, args.sensitivity_episodes or bench.SENSITIVITY_EPISODES)
    if sens_k < 1:
        raise CliError(
            f"--sensitivity-episodes {args.sensitivity_episodes} (expected at least 1)",
            code=2,
        )
    out_dir = check_output_dir(args.out)
    t0 = time.perf_counter()
    figures = reproduce(out_dir / "reproduce")
    t_rep = time.perf_counter() - t0
    threads = args.num_threads or os.cpu_count() or 1
    info(
        f"running {args.episodes} sampled encounters ({args.num_vessels} vessel(s), every "
        f"kind, reference policy, {threads} thread(s))"
        + (
            f", then the first {sens_k} again per threshold scale"
            if args.sensitivity
            else ""
        )
    )
    try:
        result = summary.run_encounters(
            args.episodes,
            seed=args.seed,
            num_vessels=args.num_vessels,
            num_threads=threads,
            sensitivity_episodes=sens_k if args.sensitivity else 0,
        )
    except bench.BenchError as e:
        raise CliError(str(e), code=2) from None
    (run,) = result.runs
    figs = result.summary["policies"][run.name]
    table = summary.format_summary(figs, wall=run.wall, sensitivity=figs["sensitivity"])
    write_text(
        out_dir / "summary.md",
        f"# {args.episodes} sampled encounters, reference policy (seed {args.seed})\n\n"
        + table,
    )
    with atomic_path(out_dir / "encounters.csv") as tmp:
        summary.write_stats_csv(str(tmp), run.stats)
    with atomic_path(out_dir / "encounters.png") as tmp:
        plot_encounters(
            run.stats,
            _native.SITUATIONS,
            tmp,
            title=f"{args.episodes} sampled encounters with the reference policy",
        )
    print(f"\n{args.episodes} sampled encounters with the reference policy:\n")
    print(table)
    print(
        f"reproduction ({t_rep:.1f} s): table {out_dir / 'reproduce' / 'reproduction.md'}"
    )
    print(f"  figures ({len(figures)}): {out_dir / 'reproduce'}/<scenario>.png")
    print(
        f"encounters ({run.wall:.1f} s): {out_dir / 'summary.md'}, "
        f"{out_dir / 'encounters.csv'}"
    )
    print(f"  figure: {out_dir / 'encounters.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
