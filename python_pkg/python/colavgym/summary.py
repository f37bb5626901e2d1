"""A batch of sampled encounters run with the reference policy, and its summary table
(``colavgym demo``).

:func:`run_encounters` steps ``N`` episodes of the native vector env, autoreset disabled,
until every one has ended, so each sampled encounter counts once whatever its length;
:func:`summarize` reduces the statistics rows (``STAT_NAMES`` columns) to the rates,
percentiles and per-situation counts that :func:`format_summary` prints.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from colavgym import _native

#: Percentiles of the closest approach in the summary.
PERCENTILES = (1, 5, 50)


def run_encounters(
    episodes: int,
    *,
    seed: int = 0,
    num_vessels: int = 2,
    num_threads: int = 1,
    sampler: Mapping[str, Any] | None = None,
    log: Callable[[str], None] | None = None,
) -> tuple[dict[str, np.ndarray], float]:
    """Runs ``episodes`` sampled encounters (every encounter kind unless ``sampler`` says
    otherwise) with the reference policy; returns the per-episode statistics (a dict of
    ``(episodes,)`` float64 arrays by ``STAT_NAMES``) and the wall time [s]."""
    t0 = time.perf_counter()
    env = _native.NativeVecEnv(
        episodes,
        num_vessels=num_vessels,
        sampler=dict(sampler) if sampler else None,
        num_threads=num_threads,
        autoreset_mode="disabled",
    )
    env.reset(seed=seed)
    stats = np.full((episodes, len(_native.STAT_NAMES)), np.nan)
    done = np.zeros(episodes, dtype=bool)
    steps = 0
    next_report = 0.1
    while not done.all():
        _obs, _rew, _term, _trunc, has_final, _final, rows = env.step(
            env.reference_actions()
        )
        steps += 1
        if rows is not None:  # one row per env in has_final, in env order
            ended = np.flatnonzero(has_final)
            fresh = ~done[ended]
            stats[ended[fresh]] = rows[fresh]
            done[ended] = True
        if log is not None and done.mean() >= next_report:
            log(f"  {done.sum()}/{episodes} episodes ended ({steps} agent steps)")
            next_report = math.floor(done.mean() * 10 + 1) / 10
    wall = time.perf_counter() - t0
    return {n: stats[:, k] for k, n in enumerate(_native.STAT_NAMES)}, wall


def _rate(mask: np.ndarray) -> float:
    return float(mask.mean()) if mask.size else math.nan


def _pct(values: np.ndarray, q: float) -> float:
    v = values[np.isfinite(values)]
    return float(np.percentile(v, q)) if v.size else math.nan


def summarize(stats: Mapping[str, np.ndarray]) -> dict[str, Any]:
    """Rates, percentiles and per-situation figures of a batch (plain floats and dicts)."""
    n = len(stats["success"])
    collision = stats["collision"].astype(int)
    success = stats["success"] > 0
    situation = stats["situation"].astype(int)
    d_b = stats["min_barycenter_obstacle"]
    d_v = stats["min_vessel_obstacle"]
    out: dict[str, Any] = {
        "episodes": n,
        "success_rate": _rate(success),
        "collision_rate": _rate(collision > 0),
        "collisions": {
            kind: int((collision == code).sum())
            for code, kind in enumerate(_native.COLLISION_KINDS)
            if code > 0
        },
        "timeout_rate": _rate(~success & (collision == 0)),
        "min_distance_percentiles": {q: _pct(d_b, q) for q in PERCENTILES},
        "min_vessel_clearance_percentiles": {q: _pct(d_v, q) for q in PERCENTILES},
        "cross_track_rms_mean": float(np.nanmean(stats["cross_track_rms"])),
        "cross_track_max_p95": _pct(stats["cross_track_max"], 95),
        "formation_rms_mean": float(np.nanmean(stats["formation_rms"])),
        "colregs_violation_rate": _rate(stats["colregs_violation_time"] > 0),
        "time_in_ca_mode_mean": float(np.nanmean(stats["time_in_ca_mode"])),
        "agent_steps": int(np.nansum(stats["length"])),
    }
    per: dict[str, dict[str, float]] = {}
    for code, name in enumerate(_native.SITUATIONS):
        sel = situation == code
        if not sel.any():
            continue
        per[name] = {
            "count": int(sel.sum()),
            "success_rate": _rate(success[sel]),
            "collision_rate": _rate(collision[sel] > 0),
            "min_distance_median": _pct(d_b[sel], 50),
            "colregs_violation_rate": _rate(stats["colregs_violation_time"][sel] > 0),
        }
    out["situations"] = per
    return out


def _f(x: float, digits: int = 1) -> str:
    return "—" if not math.isfinite(x) else f"{x:.{digits}f}"


def _pc(x: float) -> str:
    return "—" if not math.isfinite(x) else f"{100.0 * x:.1f} %"


def format_summary(s: Mapping[str, Any], *, wall: float | None = None) -> str:
    """The summary as Markdown: one table of the batch, one per situation."""
    d = s["min_distance_percentiles"]
    c = s["min_vessel_clearance_percentiles"]
    lines = [
        "| quantity | value |",
        "|---|---|",
        f"| episodes | {s['episodes']} |",
        f"| success rate (last waypoint, no collision) | {_pc(s['success_rate'])} |",
        f"| collision rate | {_pc(s['collision_rate'])} |",
        "| collisions by kind | "
        + ", ".join(f"{k} {v}" for k, v in s["collisions"].items())
        + " |",
        f"| timeout rate | {_pc(s['timeout_rate'])} |",
        "| min barycenter–obstacle distance, p1 / p5 / p50 [m] | "
        + " / ".join(_f(d[q]) for q in PERCENTILES)
        + " |",
        "| min hull–obstacle clearance, p1 / p5 / p50 [m] | "
        + " / ".join(_f(c[q]) for q in PERCENTILES)
        + " |",
        f"| mean cross-track RMS [m] | {_f(s['cross_track_rms_mean'])} |",
        f"| max cross-track, p95 [m] | {_f(s['cross_track_max_p95'])} |",
        f"| mean formation RMS [m] | {_f(s['formation_rms_mean'], 2)} |",
        f"| episodes with a COLREGs port-turn violation | {_pc(s['colregs_violation_rate'])} |",
        f"| mean time in collision-avoidance mode [s] | {_f(s['time_in_ca_mode_mean'])} |",
    ]
    if wall is not None:
        rate = s["agent_steps"] / wall if wall > 0 else math.nan
        lines.append(f"| wall time | {wall:.1f} s ({_f(rate, 0)} agent steps/s) |")
    lines += [
        "",
        "| situation (first encounter) | episodes | success | collision | median min distance [m] | COLREGs violation |",
        "|---|---|---|---|---|---|",
    ]
    for name, p in s["situations"].items():
        lines.append(
            f"| {name} | {p['count']} | {_pc(p['success_rate'])} | "
            f"{_pc(p['collision_rate'])} | {_f(p['min_distance_median'])} | "
            f"{_pc(p['colregs_violation_rate'])} |"
        )
    return "\n".join(lines) + "\n"


def write_stats_csv(path: str, stats: Mapping[str, np.ndarray]) -> None:
    """The per-episode statistics as CSV (``STAT_NAMES`` columns; ∞ written as ``inf``)."""
    names = list(_native.STAT_NAMES)
    table = np.column_stack([stats[n] for n in names])
    np.savetxt(
        path, table, fmt="%.10g", delimiter=",", header=",".join(names), comments=""
    )
