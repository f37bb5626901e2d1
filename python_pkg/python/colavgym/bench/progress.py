"""The bench's progress bar on stderr."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """A plain-text progress bar on ``stream``: redrawn in place on a terminal, a line
    every 10 % otherwise; silent when ``enabled`` is false. ``unit`` names what is
    counted (episodes, avoidability checks)."""

    def __init__(
        self,
        total: int,
        label: str,
        stream: TextIO | None = None,
        enabled: bool = True,
        unit: str = "episodes",
    ):
        self.total, self.label, self.done, self.unit = total, label, 0, unit
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self._last = -1.0
        self._decile = 0

    def update(self, n: int) -> None:
        self.done += n
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.tty:
            if now - self._last >= 0.2 or self.done >= self.total:
                self._last = now
                self.stream.write("\r" + self._line(now))
                self.stream.flush()
        elif (
            self.done * 10 // max(self.total, 1) > self._decile
            or self.done >= self.total
        ):
            self._decile = self.done * 10 // max(self.total, 1)
            self.stream.write(self._line(now) + "\n")
            self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()

    def _line(self, now: float) -> str:
        frac = self.done / max(self.total, 1)
        width = 24
        bar = "#" * int(frac * width) + "." * (width - int(frac * width))
        elapsed = now - self.t0
        eta = f"{elapsed / frac - elapsed:.0f} s" if frac > 0 else "?"
        return (
            f"{self.label} [{bar}] {self.done}/{self.total} {self.unit} "
            f"{100 * frac:3.0f}%  {elapsed:.1f} s, ETA {eta}"
        )
