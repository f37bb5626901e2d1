"""The one way a command's ``main`` takes its arguments: a namespace already parsed by
the CLI's argparse tree (``colavgym.cli.commands()``), or an argument list parsed by the
command's own ``add_arguments`` (``python -m``-style use and tests)."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence


def namespace(
    args: argparse.Namespace | Sequence[str] | None,
    add_arguments: Callable[[argparse.ArgumentParser], argparse.ArgumentParser],
    prog: str,
) -> argparse.Namespace:
    """``args`` as a namespace: passed through if it is one, else parsed (``None``:
    ``sys.argv[1:]``) by a parser named ``prog`` set up by ``add_arguments``."""
    if isinstance(args, argparse.Namespace):
        return args
    return add_arguments(argparse.ArgumentParser(prog=prog)).parse_args(args)
