"""The command line's output files and errors: the error every command reports
(:class:`CliError`), the checks run on output paths before the long work
(:func:`check_output`, :func:`check_output_dir`, :func:`check_seed`) and the atomic
writers (:func:`atomic_path`, :func:`atomic_text`, :func:`write_text`,
:func:`write_csv`): every file goes to a temporary file in its target directory and is
renamed into place only when complete."""

from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from colavgym._interrupt import make_dirs, nearest_existing, register_file
from colavgym.cli.plots import Trajectory

#: Largest seed + 1: seeds are unsigned 64-bit integers.
SEED_LIMIT = 2**64


class CliError(Exception):
    """A failure reported as ``colavgym CMD: error: message`` with exit code ``code``."""

    def __init__(self, message: str, code: int = 1):
        super().__init__(message)
        self.code = code


def info(message: str) -> None:
    """Progress and information: stderr, so stdout stays machine-readable."""
    print(message, file=sys.stderr, flush=True)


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


def _probe(where: Path, path: str | os.PathLike[str], option: str) -> None:
    """A probe file made and removed in ``where``; a CliError (exit code 2) naming
    ``option`` when that fails."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".colavgym.", suffix=".probe", dir=where)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise CliError(
            f"{option} {str(path)!r}: cannot write there ({_os_error(e)})", code=2
        ) from None


def _existing_base(path: Path, option: str) -> Path:
    """The nearest existing folder at or above ``path`` (where its missing folders
    would be made), or a CliError when that is not a folder."""
    base = nearest_existing(path)
    if not base.is_dir():
        raise CliError(
            f"{option} {str(path)!r}: {str(base)!r} is not a directory", code=2
        )
    return base


def check_output(path: str | os.PathLike[str], option: str) -> Path:
    """Checks, before the long work and without creating anything, that the file
    ``path`` can be written: not a directory, its directory writable or creatable in
    the nearest existing folder above it (a probe file is made and removed there; the
    folders are made only when the file is written). Raises CliError (exit code 2)
    naming ``option``."""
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
    _probe(_existing_base(p.parent, option), path, option)
    return p


def check_output_dir(path: str | os.PathLike[str], option: str = "--out") -> Path:
    """Like :func:`check_output` for a folder ``path`` (made when the first file is
    written into it, so that a failure before leaves no empty folder)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise CliError(f"{option} {str(path)!r} exists and is not a directory", code=2)
    _probe(_existing_base(p, option), path, option)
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
    make_dirs(target.parent)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=f".tmp{target.suffix}", dir=target.parent
    )
    os.close(fd)
    # mkstemp makes the file 0600; the output gets the mode open() would give it.
    os.chmod(tmp, 0o666 & ~_umask())
    try:
        yield Path(tmp)
        os.replace(tmp, target)
        register_file(target)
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


def _need_matplotlib() -> None:
    from colavgym.cli.plots import MissingMatplotlib, require_matplotlib

    try:
        require_matplotlib()
    except MissingMatplotlib as e:
        raise CliError(str(e), code=2) from None
