"""The comparison table the bench prints: one column per policy, one row per figure of
:func:`colavgym.bench.figures.summarize`, then the sensitivity tables."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

from colavgym import _native
from colavgym import stats as st
from colavgym.bench.sensitivity import sensitivity_title

Row = tuple[str, list[str]]


def _pct_s(x: float | None, digits: int = 1) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{100 * x:.{digits}f}%"


def _num(x: float | None, fmt: str = ".1f") -> str:
    return "n/a" if x is None or not math.isfinite(x) else format(x, fmt)


def _rate_ci(r: Mapping[str, Any] | None) -> str:
    if not r or r["rate"] is None:
        return "n/a"
    lo, hi = r["ci95"]
    return f"{_pct_s(r['rate'])} [{_pct_s(lo)}, {_pct_s(hi)}]"


def _rate_only(r: Mapping[str, Any] | None) -> str:
    return "n/a" if not r or r["rate"] is None else _pct_s(r["rate"])


def _avoidable(s: Mapping[str, Any]) -> str:
    a = s.get("avoidability")
    if not a:
        return "n/a"
    if not a["checked"]:
        return "-"
    of = f"{a['checked']} checked" if a["checked"] < a["collisions"] else a["checked"]
    return f"{a['avoidable']} of {of} ({_pct_s(a['share'])})"


def table_rows(summary: Mapping[str, Any]) -> list[Row]:
    """Rows ``(label, one cell per policy)`` of the comparison table."""
    pols = summary["policies"]
    names = list(pols)
    rows = _outcome_rows(summary) + _class_rows(pols)
    if len(names) > 1:
        rows.append(
            (
                f"collisions only here / only {names[0]}",
                ["-"]
                + [
                    "{} / {} (p={:.2g})".format(
                        pr["collisions_only_this"],
                        pr["collisions_only_first"],
                        pr["mcnemar_p"],
                    )
                    for pr in (summary["paired"][p] for p in names[1:])
                ],
            )
        )
    rows.append(
        (
            "wall time [s] (agent steps/s)",
            [
                f"{t['wall']:.1f} ({t['agent_steps_per_s']:.0f})"
                for t in (pols[p]["timing"] for p in names)
            ],
        )
    )
    return rows


def _outcome_rows(summary: Mapping[str, Any]) -> list[Row]:
    """The rows of the whole batch: collisions, clearance, path, sweep, COLREGs."""
    pols = summary["policies"]
    cfg = summary["config"]
    sweep = cfg.get("sweep_limits", {})

    def row(label: str, cell: Callable[[dict[str, Any]], str]) -> Row:
        return label, [cell(s) for s in pols.values()]

    r_near = _num(cfg.get("evaluator", {}).get("r_near_miss"), "g")
    rows = [
        row("episodes", lambda s: str(s["episodes"])),
        row("collision rate [95% CI]", lambda s: _rate_ci(s["collision"])),
        row("  avoidable collisions (manoeuvre grid)", _avoidable),
        row(
            "  collisions: hull / sweep / inter-vessel",
            lambda s: " / ".join(
                str(s["collision"]["by_kind"].get(k, 0))
                for k in ("hull", "sweep", "inter_vessel")
            ),
        ),
        row(f"near-miss rate, r_min < {r_near} m", lambda s: _rate_ci(s["near_miss"])),
        row(
            "sweep intact (cable) [95% CI]",
            lambda s: _rate_ci(s["sweep_intact"]) if s.get("sweep_intact") else "n/a",
        ),
        row(
            "cable: max tension p50 / p95 [kN]",
            lambda s: (
                f"{s['tension_max']['p50'] / 1000:.1f} / {s['tension_max']['p95'] / 1000:.1f}"
                if s.get("tension_max")
                else "n/a"
            ),
        ),
        row(
            "beyond CAA (Assumption 5.1 fails)",
            lambda s: _rate_only(s.get("beyond_caa")),
        ),
    ]
    rows += [
        row(
            f"clearance p{q} [m]",
            lambda s, q=q: _num(s["clearance"][f"p{q}"]) if s["clearance"] else "n/a",
        )
        for q in st.PERCENTILES
    ]
    rows += [
        row("success rate [95% CI]", lambda s: _rate_ci(s["success"])),
        row(
            "time to goal, mean [s]",
            lambda s: _num(s["time_to_goal"]["mean"]) if s["time_to_goal"] else "n/a",
        ),
        row("cross-track RMS, mean [m]", lambda s: _num(s["cross_track_rms"], ".2f")),
        row("formation RMS error, mean [m]", lambda s: _num(s["formation_rms"], ".2f")),
        row(
            f"turn radius < {_num(sweep.get('min_turn_radius'))} m",
            lambda s: _rate_only(s["turn_radius_violation"]),
        ),
        row(
            f"distance outside [{_num(sweep.get('min_distance'), 'g')}, "
            f"{_num(sweep.get('max_distance'), 'g')}] m",
            lambda s: _rate_only(s["distance_band_violation"]),
        ),
        row(
            "COLREGs score (evaluated episodes)",
            lambda s: _num(s["colregs"]["all"]["score"], ".3f"),
        ),
        row(
            "evaluator violation rate (scored episodes)",
            lambda s: _rate_only(s["colregs"]["all"]["evaluator_violation"]),
        ),
        row(
            "port-turn violation rate (all episodes)",
            lambda s: _rate_only(s["colregs"]["port_turn_violation"]),
        ),
    ]
    return rows


def _present(pols: Mapping[str, Any], key: str, order: list[str]) -> list[str]:
    """The classes of ``key`` some policy has scored episodes of, in ``order``."""
    found = {
        c
        for s in pols.values()
        for c, v in s["colregs"][key].items()
        if c != "none" and v["evaluated" if key == "by_situation" else "episodes"]
    }
    return [c for c in order if c in found]


def _class_rows(pols: Mapping[str, Any]) -> list[Row]:
    """The per-class blocks: by the evaluator's situation, by the sampled kind."""
    blank = [""] * len(pols)
    rows: list[Row] = []
    situations = _present(pols, "by_situation", list(_native.SITUATIONS))
    if situations:
        rows.append((" by the evaluator's situation of the first encounter", blank))
    for c in situations:

        def cell(s: dict[str, Any], c: str = c) -> str:
            v = s["colregs"]["by_situation"].get(c)
            if not v or not v["evaluated"]:
                return "-"
            return (
                f"n={v['evaluated']} S={_num(v['score'], '.2f')} "
                f"V={_rate_only(v['evaluator_violation'])}"
            )

        rows.append((f"  {c}: n, score, violations", [cell(s) for s in pols.values()]))
    none = [s["colregs"]["by_situation"]["none"]["episodes"] for s in pols.values()]
    if any(none):
        rows.append(("  never within evaluation range", [str(k) for k in none]))
    kinds = _present(pols, "by_sampled_kind", list(_native.ENCOUNTER_KINDS))
    if kinds:
        rows.append((" by the encounter kind the sampler drew", blank))
    for c in kinds:

        def kind_cell(s: dict[str, Any], c: str = c) -> str:
            v = s["colregs"]["by_sampled_kind"].get(c)
            if not v:
                return "-"
            return (
                f"n={v['episodes']} C={_rate_only(v['collision'])} "
                f"S={_num(v['score'], '.2f')} V={_rate_only(v['evaluator_violation'])}"
            )

        rows.append(
            (
                f"  {c}: n, collisions, score, violations",
                [kind_cell(s) for s in pols.values()],
            )
        )
    return rows + _traffic_rows(pols, kinds)


def _manoeuvre_cell(v: Mapping[str, Any] | None) -> str:
    if not v or not v["episodes"]:
        return "-"
    return (
        f"n={v['episodes']} C={_rate_only(v['collision'])} "
        f"NM={_pct_s(v['near_miss_rate'])} S={_num(v['score'], '.2f')} "
        f"both={_pct_s(v['both_manoeuvred'])}"
    )


def _traffic_rows(pols: Mapping[str, Any], kinds: list[str]) -> list[Row]:
    """With reactive traffic only: the blocks by the reactive targets' compliance and,
    per sampled kind, near misses and how often both the own ship and a target
    manoeuvred."""
    classes = [
        c
        for c in ("non_reactive", "compliant", "late", "rogue", "mixed")
        if any(c in s["colregs"].get("by_traffic", {}) for s in pols.values())
    ]
    if classes in ([], ["non_reactive"]):
        return []
    blank = [""] * len(pols)
    label = "n, collisions, near misses, score, both manoeuvred"
    rows: list[Row] = [(" by the reactive targets' compliance", blank)]
    for c in classes:
        rows.append(
            (
                f"  {c}: {label}",
                [
                    _manoeuvre_cell(s["colregs"]["by_traffic"].get(c))
                    for s in pols.values()
                ],
            )
        )
    if kinds:
        rows.append(
            (" by the encounter kind the sampler drew, with reactive traffic", blank)
        )
    for c in kinds:
        rows.append(
            (
                f"  {c}: {label}",
                [
                    _manoeuvre_cell(s["colregs"]["by_sampled_kind"].get(c))
                    for s in pols.values()
                ],
            )
        )
    return rows


def format_table(summary: Mapping[str, Any]) -> str:
    """The comparison table as aligned plain text, then the sensitivity tables."""
    names = list(summary["policies"])
    rows = table_rows(summary)
    lw = max(len(r[0]) for r in rows)
    widths = [max(len(n), *(len(r[1][k]) for r in rows)) for k, n in enumerate(names)]
    head = (
        f"colavgym bench: suite {summary['suite']['name']}, {summary['env_id']}, "
        f"action level {summary['action_level']}, seed {summary['seed']} "
        f"(encounter j = seed {summary['seed']} + j)"
    )
    lines = [head, ""]
    lines.append(
        "  ".join([" " * lw] + [n.rjust(w) for n, w in zip(names, widths, strict=True)])
    )
    lines.append("  ".join(["-" * lw] + ["-" * w for w in widths]))
    for label, cells in rows:
        lines.append(
            "  ".join(
                [label.ljust(lw)]
                + [c.rjust(w) for c, w in zip(cells, widths, strict=True)]
            )
        )
    lines += format_sensitivity(summary)
    return "\n".join(lines)


def format_sensitivity(summary: Mapping[str, Any]) -> list[str]:
    """The sensitivity tables (:mod:`colavgym.bench.sensitivity`), one per policy, as
    plain-text lines (none when the bench ran without them)."""
    pols = {
        p: s["sensitivity"]
        for p, s in summary["policies"].items()
        if s.get("sensitivity")
    }
    if not pols:
        return []
    first = next(iter(pols.values()))
    cols = [f"{f:g}" for f in first["scales"]]
    lines = ["", f"sensitivity: {sensitivity_title(first, summary['episodes'])}"]
    for name, sens in pols.items():
        body = [("all", sens["all"]), *sens["by_sampled_kind"].items()]
        label = [f"policy {name}"] + [f"  {k}" for k, _ in body]
        lw = max(len(x) for x in label)
        table = [
            [str(v[cols[0]]["evaluated"])] + [_rate_only(v[c]) for c in cols]
            for _, v in body
        ]
        heads = ["n"] + [f"×{c}" for c in cols]
        widths = [max(len(h), *(len(r[k]) for r in table)) for k, h in enumerate(heads)]
        lines.append("")
        lines.append(
            "  ".join(
                [label[0].ljust(lw)]
                + [h.rjust(w) for h, w in zip(heads, widths, strict=True)]
            )
        )
        for lab, r in zip(label[1:], table, strict=True):
            lines.append(
                "  ".join(
                    [lab.ljust(lw)]
                    + [x.rjust(w) for x, w in zip(r, widths, strict=True)]
                )
            )
    return lines
