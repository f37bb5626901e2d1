"""The one argparse tree of the ``colavgym`` command line: every subcommand
(:func:`commands`), the parser (:func:`build_parser`) and the entry point (:func:`main`),
which turns every failure into one line ``colavgym CMD: error: ...`` and an exit code."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from colavgym import _native
from colavgym._interrupt import command_scope, exit_code, printable
from colavgym.bench import cli as bench_cli
from colavgym.cli import throughput
from colavgym.cli._output import CliError, _os_error, info
from colavgym.cli._reproduce import (
    add_demo_arguments,
    add_reproduce_arguments,
    cmd_demo,
    cmd_reproduce,
)
from colavgym.cli._run import (
    add_run_arguments,
    add_scenarios_arguments,
    cmd_run,
    cmd_scenarios,
)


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
    """Entry point; returns the process exit code.

    SIGTERM is answered as SIGINT (Ctrl-C): the command stops, its temporary files and
    the outputs it already wrote are removed, and it exits with 128 + the signal's
    number (130, 143) after one line ``colavgym CMD: interrupted; nothing written``.
    Error lines have their control characters escaped (:func:`printable`)."""
    args = build_parser().parse_args(argv)

    def error(e: BaseException | str) -> None:
        info(f"colavgym {args.command}: error: {printable(str(e), keep=chr(10))}")

    try:
        with command_scope():
            return int(commands()[args.command].main(args) or 0)
    except CliError as e:
        error(e)
        return e.code
    except _native.InvalidInputError as e:
        # A bad value (e.g. --num-threads beyond MAX_NUM_THREADS): bad input, exit 2.
        error(e)
        return 2
    except _native.ColavError as e:
        error(e)
        return 1
    except BrokenPipeError:
        # stdout closed early (`colavgym run ... | head`): not an error of ours.
        sys.stderr.close()
        return 0
    except OSError as e:
        # A directory as --out, a read-only folder, a full disk: one line, not a trace.
        error(_os_error(e))
        return 2
    except KeyboardInterrupt as e:
        info(f"colavgym {args.command}: interrupted; nothing written")
        return exit_code(e)
