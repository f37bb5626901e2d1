"""The per-episode statistics in Python: the columns as Rust declares them, and the
reductions every report of a batch shares.

The schema has one source, ``colav_vec_env::stats::COLUMNS`` (``docs/statistics.md`` is
generated from it); ``COLUMNS`` is that table as the binding gives it
(``_native.stat_columns()``), and it is listed at the end of this docstring. A *batch*
is a dict of ``(N,)`` float64 arrays by column name, one entry per episode.

Coded columns hold their code, as in the Rust row: ``collision`` (names in
``COLLISION_KINDS``), ``situation`` (``SITUATIONS``), ``sampled_kind``
(``ENCOUNTER_KINDS``, −1 for a scenario file). Where a name is given beside a code, its
key is the column's name with ``_name`` appended (``NativeRun.metrics()`` and the bench's
``episodes.csv`` do so).

Two COLREGs violation rates exist and are named apart everywhere:

- the **evaluator violation rate**
  ([`evaluator_violations`][colavgym.stats.evaluator_violations]): among the episodes
  the independent evaluator scored (``colregs_encounters > 0``), the share with a judged
  violation (``colregs_violations > 0``) — the COLREGs figure of the reports;
- the **port-turn violation rate**
  ([`port_turn_violations`][colavgym.stats.port_turn_violations]): the share of episodes
  whose own monitor saw the system turn to port in a give-way or head-on situation
  (``colregs_violation_time > 0``), a cruder, always-on check.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from colavgym import _native


@dataclass(frozen=True)
class Column:
    """One statistics column: its name, unit and meaning (from the Rust table)."""

    name: str
    unit: str
    meaning: str


#: The statistics columns, in the order of the rows.
COLUMNS: tuple[Column, ...] = tuple(Column(**c) for c in _native.stat_columns())
#: Their names (``_native.STAT_NAMES``).
NAMES: tuple[str, ...] = tuple(c.name for c in COLUMNS)
#: Percentiles of the distances in every report.
PERCENTILES = (5, 50, 95)
#: z of a two-sided 95 % interval.
Z95 = 1.959963984540054


def describe() -> str:
    """The columns as an indented list (name [unit]: meaning), for docstrings."""
    return "\n".join(
        f"    ``{c.name}`` [{c.unit}]\n        {c.meaning}" for c in COLUMNS
    )


__doc__ = f"{__doc__}\nColumns\n-------\n{describe()}\n"


# ------------------------------------------------------------------- reductions


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float, float]:
    """Rate k/n and its Wilson score interval (``z`` = 1.96: 95 %)."""
    if n <= 0:
        return math.nan, math.nan, math.nan
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z / den * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # At k = 0 (k = n) the bound is exactly 0 (1); rounding would leave it a hair off.
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return p, lo, hi


def mcnemar_p(b: int, c: int) -> float:
    """Exact two-sided McNemar p-value of ``b`` and ``c`` discordant pairs."""
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(b, c) + 1))
    return min(1.0, 2 * tail / 2**n)


def rate(mask: np.ndarray) -> dict[str, Any]:
    """Count, rate and 95 % Wilson interval of ``mask`` (``None`` when empty)."""
    p, lo, hi = wilson(int(mask.sum()), int(mask.size))
    return {
        "count": int(mask.sum()),
        "rate": p if mask.size else None,
        "ci95": [lo, hi] if mask.size else None,
    }


def mean(x: np.ndarray) -> float | None:
    """Mean of the finite values, ``None`` when there are none."""
    x = x[np.isfinite(x)]
    return float(x.mean()) if x.size else None


def percentiles(x: np.ndarray) -> dict[str, float] | None:
    """The ``PERCENTILES`` of the finite values as ``{"p5": …}``, ``None`` when
    there are none."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if not x.size:
        return None
    return {f"p{q}": float(np.percentile(x, q)) for q in PERCENTILES}


def evaluated(stats: Mapping[str, np.ndarray]) -> np.ndarray:
    """The episodes the independent evaluator scored (``colregs_encounters > 0``)."""
    return np.asarray(stats["colregs_encounters"]) > 0


def evaluator_violations(
    stats: Mapping[str, np.ndarray], sel: np.ndarray | None = None
) -> dict[str, Any]:
    """The evaluator violation rate (module docs) among ``sel`` (all when None): the
    episodes scored, how many had a violation, and the rate (None when none scored)."""
    scored = evaluated(stats)
    if sel is not None:
        scored = scored & sel
    k = int(scored.sum())
    v = int((np.asarray(stats["colregs_violations"])[scored] > 0).sum())
    return {"evaluated": k, "violations": v, "rate": v / k if k else None}


def port_turn_violations(stats: Mapping[str, np.ndarray]) -> np.ndarray:
    """The episodes with a port-turn violation (module docs)."""
    return np.asarray(stats["colregs_violation_time"]) > 0


def sampled_kind_names(codes: np.ndarray) -> list[str]:
    """The ``sampled_kind`` codes as ``_native.ENCOUNTER_KINDS`` names ("" for a fixed
    scenario file, code −1)."""
    kinds = _native.ENCOUNTER_KINDS
    return [kinds[c] if c >= 0 else "" for c in np.asarray(codes).astype(int)]


def sampled_kind_masks(stats: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The episodes of each sampled kind present, in ``ENCOUNTER_KINDS`` order."""
    code = np.asarray(stats["sampled_kind"]).astype(int)
    return {
        name: code == k
        for k, name in enumerate(_native.ENCOUNTER_KINDS)
        if (code == k).any()
    }


# ------------------------------------------------------------------------ CSV


def cells(
    stats: Mapping[str, np.ndarray],
    number: Callable[[float], str],
    *,
    blank: Collection[str] = (),
) -> list[list[str]]:
    """One row of cells per episode, one cell per column of ``NAMES``: numbers by
    ``number``, ``sampled_kind`` by name (empty for a scenario file), the columns of
    ``blank`` empty."""
    kinds = sampled_kind_names(stats["sampled_kind"])
    cols = [
        [""] * len(kinds)
        if name in blank
        else kinds
        if name == "sampled_kind"
        else [number(x) for x in np.asarray(stats[name]).tolist()]
        for name in NAMES
    ]
    return [list(row) for row in zip(*cols, strict=True)]


def write_csv(
    path: str | os.PathLike[str],
    header: Sequence[str],
    rows: Iterable[Sequence[str]],
    *,
    lineterminator: str = "\r\n",
) -> None:
    """A CSV file of ``header`` and ``rows`` (cells already formatted; UTF-8)."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator=lineterminator)
        w.writerow(header)
        w.writerows(rows)


def json_safe(v: Any) -> Any:
    """``v`` with numpy scalars as Python numbers, tuples as lists, keys as strings and
    non-finite floats as ``None``: what strict JSON (``allow_nan=False``) takes."""
    if isinstance(v, (np.floating, np.integer)):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, Mapping):
        return {str(k): json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [json_safe(x) for x in v]
    return v
