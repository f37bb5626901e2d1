"""The report of ``colavgym demo``: a batch of sampled encounters of every kind run with
the reference policy, summarised as Markdown.

The encounters run through the bench (:func:`colavgym.bench.run` with the ``baseline``
policy: encounter ``j`` is the first episode of an env seeded ``seed + j``), and the
figures are the bench's (:func:`colavgym.bench.summarize`); this module only lays them
out: one table of the batch, one per situation of the evaluator's first encounter
(``situation``), one per encounter kind the sampler drew (``sampled_kind``), and the
sensitivity table (:mod:`colavgym.bench.sensitivity`). The two per-class tables differ:
a traffic encounter is classified by its first obstacle to come within range, a
being-overtaken one often as something else. Both COLREGs violation rates are shown,
each under its own name (:mod:`colavgym.stats`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from colavgym import _native, bench
from colavgym import stats as st
from colavgym.bench.sensitivity import sensitivity_title

#: Every encounter kind: the demo's suite.
ALL_KINDS = ",".join(_native.ENCOUNTER_KINDS)


def run_encounters(
    episodes: int,
    *,
    seed: int = 0,
    num_vessels: int = 2,
    num_threads: int = 0,
    sensitivity_episodes: int = 0,
) -> bench.BenchResult:
    """``episodes`` sampled encounters of every kind with the reference policy, and
    the sensitivity re-runs of the first ``sensitivity_episodes`` (none when 0), with
    a progress bar on stderr."""
    return bench.run(
        ["baseline"],
        suite=ALL_KINDS,
        episodes=episodes,
        seed=seed,
        env_id="colavgym/SingleUSV-v0" if num_vessels == 1 else "colavgym/Formation-v0",
        num_threads=num_threads,
        sensitivity_episodes=sensitivity_episodes,
        avoidability=False,
    )


def _f(x: float | None, digits: int = 1) -> str:
    return "—" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def _pc(x: float | None) -> str:
    return "—" if x is None or not math.isfinite(x) else f"{100.0 * x:.1f} %"


def _rate(r: Mapping[str, Any] | None) -> str:
    return _pc(r["rate"] if r else None)


def _pcts(p: Mapping[str, float] | None) -> str:
    return " / ".join(_f(p[f"p{q}"] if p else None) for q in st.PERCENTILES)


def _median(p: Mapping[str, float] | None) -> str:
    return _f(p["p50"] if p else None)


def _p95(p: Mapping[str, float] | None) -> str:
    return _f(p["p95"] if p else None)


def _evaluator(v: Mapping[str, Any]) -> str:
    r = v["evaluator_violation"]
    return "—" if not r else f"{_pc(r['rate'])} (n={v['evaluated']})"


def _rate_of(v: Mapping[str, Any]) -> str:
    return "—" if v["rate"] is None else f"{_pc(v['rate'])} (n={v['evaluated']})"


def format_sensitivity(sens: Mapping[str, Any], total: int) -> str:
    """The sensitivity table as Markdown, titled by what it shows and covers."""
    cols = [f"{f:g}" for f in sens["scales"]]
    lines = [
        f"**{sensitivity_title(sens, total)}**",
        "",
        "| sampled kind | " + " | ".join(f"×{c}" for c in cols) + " |",
        "|---|" + "---|" * len(cols),
        "| all | " + " | ".join(_rate_of(sens["all"][c]) for c in cols) + " |",
    ]
    for name, v in sens["by_sampled_kind"].items():
        lines.append(f"| {name} | " + " | ".join(_rate_of(v[c]) for c in cols) + " |")
    return "\n".join(lines) + "\n"


def _batch_table(s: Mapping[str, Any], wall: float | None) -> list[str]:
    pcts = "p" + " / p".join(str(q) for q in st.PERCENTILES)
    lines = [
        "| quantity | value |",
        "|---|---|",
        f"| episodes | {s['episodes']} |",
        f"| success rate (last waypoint, no collision) | {_rate(s['success'])} |",
        f"| collision rate | {_rate(s['collision'])} |",
        "| collisions by kind | "
        + ", ".join(f"{k} {v}" for k, v in s["collision"]["by_kind"].items())
        + " |",
        f"| timeout rate | {_rate(s['timeout'])} |",
        f"| min barycenter–obstacle distance, {pcts} [m] | "
        f"{_pcts(s['min_barycenter_obstacle'])} |",
        f"| min hull–obstacle clearance, {pcts} [m] | {_pcts(s['min_vessel_obstacle'])} |",
        f"| mean cross-track RMS [m] | {_f(s['cross_track_rms'])} |",
        f"| max cross-track, p95 [m] | {_p95(s['cross_track_max'])} |",
        f"| mean formation RMS [m] | {_f(s['formation_rms'], 2)} |",
        "| evaluator violation rate (scored episodes) | "
        f"{_evaluator(s['colregs']['all'])} |",
        "| port-turn violation rate (turn to port in give-way/head-on) | "
        f"{_rate(s['colregs']['port_turn_violation'])} |",
        f"| mean time in collision-avoidance mode [s] | {_f(s['time_in_ca_mode'])} |",
    ]
    if wall is not None:
        speed = s["agent_steps"] / wall if wall > 0 else math.nan
        lines.append(f"| wall time | {wall:.1f} s ({_f(speed, 0)} agent steps/s) |")
    return lines


def _class_tables(s: Mapping[str, Any]) -> list[str]:
    lines = [
        "",
        "| situation (first encounter) | episodes | success | collision | "
        "median min distance [m] | port-turn violation |",
        "|---|---|---|---|---|---|",
    ]
    for name, p in s["colregs"]["by_situation"].items():
        if not p["episodes"]:
            continue
        lines.append(
            f"| {name} | {p['episodes']} | {_pc(p['success_rate'])} | "
            f"{_rate(p['collision'])} | {_median(p['min_distance'])} | "
            f"{_rate(p['port_turn_violation'])} |"
        )
    kinds = s["colregs"]["by_sampled_kind"]
    if kinds:
        lines += [
            "",
            (
                "| sampled kind (the sampler's draw) | episodes | success | collision | "
                "beyond CAA (Assumption 5.1 fails) | median min distance [m] | "
                "port-turn violation | evaluator violation (scored episodes) |"
            ),
            "|---|---|---|---|---|---|---|---|",
        ]
        for name, p in kinds.items():
            lines.append(
                f"| {name} | {p['episodes']} | {_pc(p['success_rate'])} | "
                f"{_rate(p['collision'])} | {p['beyond_caa']} | "
                f"{_median(p['min_distance'])} | {_rate(p['port_turn_violation'])} | "
                f"{_evaluator(p)} |"
            )
    return lines


def format_summary(
    s: Mapping[str, Any],
    *,
    wall: float | None = None,
    sensitivity: Mapping[str, Any] | None = None,
) -> str:
    """The summary (the figures of :func:`colavgym.bench.summarize`) as Markdown: one
    table of the batch, one per situation of the first encounter, one per sampled
    kind, and (given) the sensitivity table."""
    lines = _batch_table(s, wall) + _class_tables(s)
    if sensitivity is not None:
        lines += ["", format_sensitivity(sensitivity, s["episodes"]).rstrip("\n")]
    return "\n".join(lines) + "\n"


def write_stats_csv(path: str, stats: Mapping[str, np.ndarray]) -> None:
    """The batch as CSV (``encounters.csv``): the statistics columns, numbers to 10
    significant digits (∞ as ``inf``), ``sampled_kind`` by name (empty for a scenario
    file), ``\\n`` line ends."""
    st.write_csv(
        path, st.NAMES, st.cells(stats, lambda x: f"{x:.10g}"), lineterminator="\n"
    )
