"""What the command line leaves behind when it is stopped or fails: SIGTERM handled as
SIGINT (:func:`command_scope`: both raise :class:`Interrupted`, exit code 128 + the
signal's number, 130 or 143), the output files and folders a command made (every
writer registers them: :func:`register_file`, :func:`make_dirs`), removed when it is
interrupted, and the folders it made removed when they are still empty after a failure.

Shared by ``colavgym`` (:mod:`colavgym.cli`) and ``colavgym bench``
(:mod:`colavgym.bench`), which is why it sits beside them and imports neither.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import unicodedata
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType
from typing import Any

#: The signals a command answers as an interrupt.
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """SIGINT (Ctrl-C) or SIGTERM during a command: exit code 128 + ``signum``."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


def exit_code(e: KeyboardInterrupt) -> int:
    """The exit code of an interrupt: 128 + the signal's number (130 for a plain
    KeyboardInterrupt, i.e. SIGINT)."""
    return 128 + getattr(e, "signum", int(signal.SIGINT))


@dataclass
class _Outputs:
    """What the running command wrote (files renamed into place) and made (folders)."""

    files: list[Path] = field(default_factory=list)
    dirs: list[Path] = field(default_factory=list)

    def remove_files(self) -> None:
        for f in reversed(self.files):
            with contextlib.suppress(OSError):
                f.unlink()
        self.files.clear()

    def remove_empty_dirs(self) -> None:
        for d in reversed(self.dirs):
            with contextlib.suppress(OSError):
                d.rmdir()  # only when empty
        self.dirs.clear()


_scopes: list[_Outputs] = []


def register_file(path: str | os.PathLike[str]) -> None:
    """Records ``path`` (just renamed into place) as an output of the running command:
    removed if the command is interrupted."""
    if _scopes:
        _scopes[-1].files.append(Path(path))


def make_dirs(path: str | os.PathLike[str]) -> Path:
    """``path`` and its missing parents created (``mkdir -p``); the running command
    records the ones it made, so that a failure leaves no empty folder of its own."""
    p = Path(path)
    missing = []
    q = p
    while not q.exists() and q != q.parent:
        missing.append(q)
        q = q.parent
    p.mkdir(parents=True, exist_ok=True)
    if _scopes:
        _scopes[-1].dirs.extend(reversed(missing))
    return p


def nearest_existing(path: str | os.PathLike[str]) -> Path:
    """``path``, or its nearest existing ancestor (where a new folder would be made)."""
    base = Path(path).absolute()
    while not base.exists() and base != base.parent:
        base = base.parent
    return base


def _handler(signum: int, _frame: FrameType | None) -> None:
    # Only the first signal interrupts: a second one, during the clean-up, is ignored.
    for s in SIGNALS:
        with contextlib.suppress(ValueError, OSError):
            if signal.getsignal(s) is _handler:
                signal.signal(s, signal.SIG_IGN)
    raise Interrupted(signum)


@contextlib.contextmanager
def command_scope() -> Iterator[_Outputs]:
    """The scope of one command: SIGINT and SIGTERM raise :class:`Interrupted` in the
    main thread (a signal the parent process ignores stays ignored); on an interrupt the
    files the command wrote are removed, and on any failure the folders it made, when
    empty. Handlers are restored on the way out (nested scopes are fine)."""
    scope = _Outputs()
    old: dict[int, Any] = {}
    if threading.current_thread() is threading.main_thread():
        for s in SIGNALS:
            h = signal.getsignal(s)
            if h is not signal.SIG_IGN:
                old[s] = h
                signal.signal(s, _handler)
    _scopes.append(scope)
    try:
        yield scope
    except BaseException as e:
        if isinstance(e, KeyboardInterrupt):
            scope.remove_files()
        scope.remove_empty_dirs()
        raise
    finally:
        _scopes.remove(scope)
        if _scopes:  # what an inner scope made belongs to the outer one too
            _scopes[-1].files.extend(scope.files)
            _scopes[-1].dirs.extend(scope.dirs)
        for s, h in old.items():
            signal.signal(s, h)


def printable(text: str, keep: str = "") -> str:
    """``text`` with its control and other non-printing characters (but those of
    ``keep``) escaped as :func:`repr` escapes them (``\\x1b``, ``\\u202e``, ``\\n``), so
    that a name or message from a file cannot move the cursor, clear the terminal or
    hide what follows."""
    return "".join(
        repr(c)[1:-1]
        if unicodedata.category(c)[0] in "CZ" and c != " " and c not in keep
        else c
        for c in text
    )
