"""The bench's files: ``episodes.csv`` (one row per episode per policy) and their all
or nothing publication into ``--out`` (``summary.json`` last, as the mark of a complete
run)."""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from colavgym import _native
from colavgym import stats as st
from colavgym._interrupt import make_dirs, register_file
from colavgym.bench.errors import BenchError
from colavgym.bench.figures import clearance
from colavgym.bench.runner import AVOIDABILITY_COLUMNS, PolicyRun
from colavgym.bench.suites import Suite

OUTPUT_FILES = ("episodes.csv", "summary.json", "distributions.png", "per_class.png")
#: The columns of ``episodes.csv`` before the statistics columns.
IDENTITY_COLUMNS = ("policy", "encounter", "seed", "scenario", "situation_name")
#: The columns after them: derived from the statistics, then the avoidability check's.
DERIVED_COLUMNS = ("clearance", *AVOIDABILITY_COLUMNS)


def cell(x: float) -> str:
    """A number of ``episodes.csv``: integers exactly, others to 9 significant digits,
    ``inf``/``-inf``, NaN empty."""
    if not math.isfinite(x):
        return "inf" if x > 0 else ("-inf" if x < 0 else "")
    return repr(int(x)) if float(x).is_integer() and abs(x) < 2**53 else f"{x:.9g}"


#: Episodes formatted at a time by :func:`write_csv` (its memory: one block of strings).
CSV_BLOCK = 4096


def write_csv(
    path: Path, runs: Sequence[PolicyRun], suite: Suite, seed: int, num_vessels: int
) -> None:
    """One row per episode per policy: the identity columns, the statistics columns
    (:func:`colavgym.stats.cells`: ``sampled_kind`` by name, empty for scenario files;
    ``beyond_caa`` empty for a policy that never asked for the reference policy), the
    derived ones. Streamed: formatted :data:`CSV_BLOCK` episodes at a time."""
    st.write_csv(
        path,
        [*IDENTITY_COLUMNS, *st.NAMES, *DERIVED_COLUMNS],
        _csv_rows(runs, suite, seed, num_vessels),
    )


def _csv_rows(
    runs: Sequence[PolicyRun], suite: Suite, seed: int, num_vessels: int
) -> Iterator[list[str]]:
    for run in runs:
        blank = () if run.reference_used else ("beyond_caa",)
        clear = clearance(run.stats, num_vessels)
        sit = run.stats["situation"].astype(int)
        for lo in range(0, len(sit), CSV_BLOCK):
            block = {
                n: np.asarray(v)[lo : lo + CSV_BLOCK] for n, v in run.stats.items()
            }
            for k, stat_row in enumerate(st.cells(block, cell, blank=blank)):
                j = lo + k
                checked = run.avoidability.get(j)
                yield (
                    [run.name, str(j), str(seed + j), suite.scenario(j)]
                    + [_native.SITUATIONS[sit[j]], *stat_row, cell(clear[j])]
                    + [
                        ""
                        if checked is None or checked[c] is None
                        else cell(float(checked[c]))
                        for c in AVOIDABILITY_COLUMNS
                    ]
                )


def check_out(out: Path) -> None:
    """Checks, before anything runs and without creating anything, that ``out`` is a
    folder that can be written, or can be made in the nearest existing folder above it;
    a BenchError otherwise."""
    if out.exists() and not out.is_dir():
        raise BenchError(f"--out {str(out)!r} exists and is not a folder")
    base = out.absolute()
    while not base.exists():
        base = base.parent
    if not base.is_dir():
        raise BenchError(f"--out {str(out)!r}: {str(base)!r} is not a folder")
    try:
        tempfile.TemporaryFile(dir=base).close()
    except OSError as e:
        raise BenchError(f"--out {str(out)!r}: cannot write there ({e})") from None


def staging_dir(out: Path) -> Path:
    """A fresh hidden folder inside ``out`` for the outputs until they are complete
    (inside, not beside: ``--out .`` must not write to ``..``)."""
    check_out(out)
    try:
        make_dirs(out)  # removed again, if empty, when the bench fails
        return Path(tempfile.mkdtemp(prefix=".incomplete-", dir=out))
    except OSError as e:
        raise BenchError(f"--out {str(out)!r}: cannot write there ({e})") from None


def publish(staging: Path, out: Path) -> None:
    """Moves the finished outputs from ``staging`` (inside ``out``) into ``out``;
    summary.json last, as the mark of a complete run (stale files of an earlier run that
    this one does not write are removed)."""
    for name in OUTPUT_FILES:
        (out / name).unlink(missing_ok=True)
    for name in sorted(os.listdir(staging), key=lambda n: n == "summary.json"):
        os.replace(staging / name, out / name)
        register_file(out / name)
    staging.rmdir()
