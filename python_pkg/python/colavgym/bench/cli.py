"""``colavgym bench`` on the command line: its options (:func:`add_arguments`, part of
the one ``colavgym`` parser) and :func:`main`, which maps every failure to an exit code
and a one-line message."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from colavgym import _native
from colavgym._argparse import namespace
from colavgym._interrupt import command_scope, exit_code, printable
from colavgym.bench.errors import BenchError, PolicyFailure, RunFailure
from colavgym.bench.output import OUTPUT_FILES, check_out
from colavgym.bench.runner import (
    AVOIDABILITY_MAX,
    AVOIDABILITY_SEARCH,
    AVOIDABILITY_SEARCHES,
)
from colavgym.bench.sensitivity import SENSITIVITY_EPISODES
from colavgym.bench.session import MAX_BENCH_CELLS, BenchResult, run
from colavgym.vector import VECTOR_ENVS

#: One line of ``colavgym --help``.
HELP = "compare policies on the same seeded encounters"


def add_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Adds the bench options to ``parser`` (the ``colavgym bench`` subparser)."""
    parser.description = (
        "Run every policy on the same seeded encounters through the native vector env "
        "and print one comparison table (see colavgym.bench)."
    )
    parser.add_argument(
        "--policy",
        action="append",
        required=True,
        metavar="P",
        help="baseline, random, zero, ppo-direct, ppo-residual (shipped PPO agents: "
        "colavgym.trained) or MODULE:CALLABLE (batched (N, D) float32 "
        "observations -> (N, A) actions); repeat to compare",
    )
    parser.add_argument(
        "--suite",
        default="colregs",
        help="colregs (default), colregs-reactive, traffic, traffic-reactive, thesis, "
        "encounter kinds (comma-separated) or a glob of scenario .toml files",
    )
    parser.add_argument(
        "--episodes",
        type=int,
        default=None,
        metavar="N",
        help="encounters per policy (default 1000; one per file for file suites); "
        f"at most {MAX_BENCH_CELLS:.0e} statistics cells are held (episodes and "
        "sensitivity re-runs × policies × columns), more is refused before anything runs",
    )
    parser.add_argument(
        "--num-envs",
        type=int,
        default=256,
        metavar="M",
        help="vector-env slots (default 256)",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="S",
        help="encounter j has seed S + j (default 0)",
    )
    parser.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="folder of episodes.csv, summary.json, plots",
    )
    parser.add_argument(
        "--env",
        default=None,
        choices=tuple(VECTOR_ENVS),
        help="default: from the suite (Formation-v0 for sampled suites)",
    )
    parser.add_argument(
        "--action-level", default="guidance", choices=_native.ACTION_LEVELS
    )
    parser.add_argument(
        "--observed-obstacles",
        type=int,
        default=None,
        metavar="K",
        help="obstacles in the observation (default: the env's)",
    )
    parser.add_argument(
        "--num-threads", type=int, default=0, help="0 (default): one per core"
    )
    parser.add_argument(
        "--scenario-dir",
        default=None,
        metavar="DIR",
        help="folder of scenario files for the thesis suite (default: the built-in set)",
    )
    parser.add_argument(
        "--sensitivity",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="the COLREGs sensitivity tables: re-run encounters with the evaluator's "
        "thresholds scaled ×0.8 and ×1.2 (default on)",
    )
    parser.add_argument(
        "--sensitivity-episodes",
        type=int,
        default=SENSITIVITY_EPISODES,
        metavar="K",
        help=f"encounters re-run per scale: the first K (default {SENSITIVITY_EPISODES})",
    )
    parser.add_argument(
        "--avoidability",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="check whether a manoeuvre grid avoids each collision (default on)",
    )
    parser.add_argument(
        "--avoidability-max",
        type=int,
        default=AVOIDABILITY_MAX,
        metavar="N",
        help="collided episodes checked per policy other than the baseline "
        f"(default {AVOIDABILITY_MAX}; the baseline's are all checked)",
    )
    parser.add_argument(
        "--avoidability-search",
        choices=AVOIDABILITY_SEARCHES,
        default=AVOIDABILITY_SEARCH,
        help="first: stop at the first stage of the grid with an avoiding run (the "
        "avoidable label, best_clearance empty where it stopped); full: every manoeuvre "
        "of the grid, best_clearance the best avoiding one's (the same labels, about 30x "
        f"the cost where an early stage avoids); default {AVOIDABILITY_SEARCH}",
    )
    parser.add_argument(
        "--ray",
        nargs="?",
        const=True,
        default=None,
        metavar="ADDRESS",
        help="run the encounters over Ray: on the cluster at ADDRESS (HOST:PORT, "
        "ray://HOST:PORT or auto), without ADDRESS on a local Ray instance; same "
        "episodes.csv as the local run (colavgym.bench.cluster)",
    )
    parser.add_argument("--no-plots", action="store_true", help="skip the figures")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def _log(message: str) -> None:
    # Names from scenario files or policy specs: their control characters escaped.
    print(printable(message, keep="\n"), file=sys.stderr, flush=True)


def _plots_wanted(args: argparse.Namespace) -> bool:
    if args.no_plots:
        return False
    try:
        import matplotlib  # noqa: F401  (only whether it imports)
    except ImportError:
        _log("colavgym bench: matplotlib is not installed: no figures")
        return False
    return True


def _run(args: argparse.Namespace, out: Path) -> BenchResult:
    """The bench of ``args``, written into ``out``."""
    check_out(out)  # before the long work, not after it
    t0 = time.perf_counter()
    result = run(
        args.policy,
        suite=args.suite,
        episodes=args.episodes,
        num_envs=args.num_envs,
        seed=args.seed,
        env_id=args.env,
        action_level=args.action_level,
        num_threads=args.num_threads,
        observed_obstacles=args.observed_obstacles,
        scenario_dir=args.scenario_dir,
        progress=not args.quiet,
        sensitivity_episodes=args.sensitivity_episodes if args.sensitivity else 0,
        avoidability=args.avoidability,
        avoidability_max=args.avoidability_max,
        avoidability_search=args.avoidability_search,
        ray=args.ray,
    )
    result.summary["wall"] = time.perf_counter() - t0
    result.write(out, plots=_plots_wanted(args))
    return result


def main(args: argparse.Namespace | Sequence[str] | None = None) -> int:
    """``colavgym bench``; returns the exit code (0, 1 policy failure, 2 bad input).

    ``args``: the namespace of a parser set up by ``add_arguments``, or an argument
    list (``None``: ``sys.argv[1:]``).
    """
    args = namespace(args, add_arguments, "colavgym bench")
    out = Path(args.out)
    nothing = f"nothing written to {str(out)!r}"
    t0 = time.perf_counter()
    try:
        with command_scope():
            result = _run(args, out)
    except (BenchError, _native.InvalidInputError) as e:
        _log(f"colavgym bench: error: {e}")
        return 2
    except (PolicyFailure, RunFailure, _native.ColavError) as e:
        _log(f"colavgym bench: error: {e}; {nothing}")
        return 1
    except OSError as e:
        # A full disk or a folder that stopped being writable: one line, no traceback.
        _log(f"colavgym bench: error: {e}; {nothing}")
        return 2
    except KeyboardInterrupt as e:
        # Ctrl-C or SIGTERM (128 + its number: 130, 143); the staging folder is gone.
        _log(f"colavgym bench: interrupted; {nothing}")
        return exit_code(e)
    print(result.table(), flush=True)
    files = ", ".join(n for n in OUTPUT_FILES if (out / n).exists())
    parts = [
        f"{what} {phase['wall']:.1f} s"
        for what, phase in (
            ("avoidability checks", result.summary["avoidability"]),
            ("sensitivity re-runs", result.summary["sensitivity"]),
        )
        if phase and phase.get("wall") is not None
    ]
    of = f" (of which {', '.join(parts)})" if parts else ""
    total = time.perf_counter() - t0
    print(f"\nwrote {out}/{{{files}}}; {total:.1f} s in all{of}", flush=True)
    return 0
