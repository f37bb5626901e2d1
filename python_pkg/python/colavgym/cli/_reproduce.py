"""``colavgym reproduce`` (the thesis reproduction set: its table, and per scenario the
trajectory and figure of the run the table reports) and ``colavgym demo``."""

from __future__ import annotations

import argparse
import os
import re
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from colavgym import _native, _options, bench
from colavgym.cli import summary
from colavgym.cli._output import (
    CliError,
    _need_matplotlib,
    atomic_path,
    check_output_dir,
    check_seed,
    info,
    write_csv,
    write_text,
)
from colavgym.cli._run import check_rows, open_run
from colavgym.cli.plots import Trajectory

#: What ``reproduce`` accepts as a scenario ``name`` (it becomes a file stem).
SAFE_STEM = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]{0,99}")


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


def reproduce(out: str | os.PathLike[str], scenarios: str | None = None) -> list[Path]:
    """Runs the reproduction set into ``out`` (each scenario once: the table row, the
    trajectory file and the figure come from one run); returns the figure paths."""
    _need_matplotlib()
    from colavgym.cli.plots import plot_trajectory

    out_dir = check_output_dir(out)
    if scenarios is not None:
        _check_lengths(scenarios)
    t0 = time.perf_counter()
    try:
        doc, results = _native.reproduction(scenarios)
    except _native.ColavError as e:
        raise CliError(str(e), code=2) from None
    check_names(results)
    write_text(out_dir / "reproduction.md", doc)
    info(
        f"ran {len(results)} reproduction scenarios in {time.perf_counter() - t0:.2f} s; "
        "writing their trajectories and figures"
    )
    figures = []
    for r in results:
        # The trajectory of the very run the table row reports.
        traj = Trajectory(**r["trajectory"])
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


def _check_lengths(scenarios: str | os.PathLike[str]) -> None:
    """Every scenario file of the folder ``scenarios`` within ``run``'s bound on rows
    (:data:`~colavgym.cli._run.MAX_RUN_ROWS`: the reproduction keeps each run's rows in
    memory), checked before any runs; a file that does not load is left to the
    reproduction's own error."""
    for f in sorted(Path(scenarios).glob("*.toml")):
        try:
            native = open_run(f)
        except CliError:
            continue
        check_rows(native, "--scenarios")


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


def cmd_demo(args: argparse.Namespace) -> int:
    """``colavgym demo``."""
    from colavgym.cli.plots import plot_encounters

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
    threads = _options.native_threads(args.num_threads)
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
