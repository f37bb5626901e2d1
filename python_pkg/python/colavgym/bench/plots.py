"""The bench's figures: ``distributions.png`` (empirical distributions per policy) and
``per_class.png`` (figures per situation and per sampled kind); matplotlib, bare
Figures."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from colavgym import _native
from colavgym import stats as st
from colavgym.bench.figures import class_masks, clearance
from colavgym.bench.runner import PolicyRun


def plot(
    path_dist: Path,
    path_class: Path,
    runs: Sequence[PolicyRun],
    summary: Mapping[str, Any],
    num_vessels: int,
) -> None:
    """``distributions.png`` and ``per_class.png``."""
    _distributions(path_dist, runs, summary, num_vessels)
    _per_class(path_class, runs, summary)


def _distributions(
    path: Path, runs: Sequence[PolicyRun], summary: Mapping[str, Any], num_vessels: int
) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 7.5), dpi=110, layout="constrained")
    axs = fig.subplots(2, 2)
    panels: list[tuple[str, Callable[[PolicyRun], np.ndarray]]] = [
        (
            "clearance [m] (system surface to obstacle surface)",
            lambda r: clearance(r.stats, num_vessels),
        ),
        ("cross-track RMS [m]", lambda r: r.stats["cross_track_rms"]),
        (
            "time to goal [s] (successful episodes)",
            lambda r: r.stats["time_to_goal"][r.stats["success"] > 0],
        ),
        (
            "COLREGs score (evaluated episodes)",
            lambda r: r.stats["colregs_score"][st.evaluated(r.stats)],
        ),
    ]
    for ax, (label, get) in zip(axs.flat, panels, strict=True):
        for run in runs:
            x = np.sort(np.asarray(get(run), dtype=float))
            x = x[np.isfinite(x)]
            if x.size:
                ax.step(
                    x, np.arange(1, x.size + 1) / x.size, where="post", label=run.name
                )
        ax.set_xlabel(label)
        ax.set_ylabel("fraction of episodes ≤ x")
        ax.grid(alpha=0.3)
    axs.flat[0].legend(fontsize=8)
    fig.suptitle(
        f"{summary['suite']['name']}: empirical distributions per policy", fontsize=10
    )
    fig.savefig(path)


def _rate_of(v: Mapping[str, Any] | None) -> tuple[float | None, Any]:
    return (v["rate"], v["ci95"]) if v else (None, None)


#: The panels of ``per_class.png``: label and the figure of a class with its 95 %
#: interval (the tables' Wilson interval, ``None`` for a mean).
CLASS_METRICS: tuple[
    tuple[str, Callable[[Mapping[str, Any]], tuple[Any, Any]]], ...
] = (
    ("collision rate", lambda v: _rate_of(v["collision"])),
    ("COLREGs score", lambda v: (v["score"], None)),
    ("evaluator violation rate", lambda v: _rate_of(v["evaluator_violation"])),
)


def _per_class(
    path: Path, runs: Sequence[PolicyRun], summary: Mapping[str, Any]
) -> None:
    from matplotlib.figure import Figure

    groupings = [
        ("by_situation", _native.SITUATIONS[1:], "situation of the first encounter"),
        ("by_sampled_kind", _native.ENCOUNTER_KINDS, "encounter kind the sampler drew"),
    ]
    pols = summary["policies"]
    present = [
        (
            key,
            [
                c
                for c in order
                if any(
                    s["colregs"][key].get(c, {}).get("episodes") for s in pols.values()
                )
            ],
            title,
        )
        for key, order, title in groupings
    ]
    present = [g for g in present if g[1]]
    fig = Figure(
        figsize=(15.0, 4.2 * max(len(present), 1)), dpi=110, layout="constrained"
    )
    grid = fig.subplots(max(len(present), 1), 4, squeeze=False)
    width = 0.8 / max(len(runs), 1)
    by_name = {r.name: r for r in runs}
    for axs, (key, classes, title) in zip(grid, present, strict=False):
        xs = np.arange(len(classes))
        for ax, (label, get) in zip(axs, CLASS_METRICS, strict=False):
            for k, (name, s) in enumerate(pols.items()):
                vals, lo, hi = [], [], []
                for c in classes:
                    v = s["colregs"][key].get(c)
                    y, ci = get(v) if v and v["episodes"] else (None, None)
                    vals.append(np.nan if y is None else y)
                    lo.append(np.nan if ci is None else y - ci[0])
                    hi.append(np.nan if ci is None else ci[1] - y)
                at = xs + (k - (len(runs) - 1) / 2) * width
                ax.bar(at, vals, width, label=name)
                if not np.isnan(lo).all():
                    ax.errorbar(
                        at,
                        vals,
                        yerr=[lo, hi],
                        fmt="none",
                        ecolor="k",
                        elinewidth=0.7,
                        capsize=1.5,
                    )
            ax.set_xticks(xs, [c.replace("_", "\n") for c in classes], fontsize=7)
            ax.set_title(f"{label} (95 % interval)\nby {title}", fontsize=9)
            ax.set_ylim(0, 1.05)
            ax.grid(axis="y", alpha=0.3)
        _outcomes(axs[-1], key, classes, title, by_name, width)
    grid[0][0].legend(fontsize=8)
    fig.suptitle(
        "per class: situation of the first encounter (evaluator) and sampled kind",
        fontsize=10,
    )
    fig.savefig(path)


def _outcomes(
    ax: Any,
    key: str,
    classes: Sequence[str],
    title: str,
    runs: Mapping[str, PolicyRun],
    width: float,
) -> None:
    """Per class and policy, the shares of success, collision and timeout (stacked, so
    they sum to 1) with their 95 % Wilson intervals; a policy's bars edged in its
    colour."""
    from colavgym.cli.plots import OUTCOME_COLORS, OUTCOMES, outcome_shares

    xs = np.arange(len(classes))
    for k, run in enumerate(runs.values()):
        masks = class_masks(run.stats, key)
        groups = [
            masks.get(c, np.zeros(len(run.stats["collision"]), bool)) for c in classes
        ]
        shares = outcome_shares(run.stats, groups)
        at = xs + (k - (len(runs) - 1) / 2) * width
        bottom = np.zeros(len(classes))
        for j, (name, colour) in enumerate(zip(OUTCOMES, OUTCOME_COLORS, strict=True)):
            p, lo, hi = shares[:, j, 0], shares[:, j, 1], shares[:, j, 2]
            ax.bar(
                at,
                p,
                width,
                bottom=bottom,
                color=colour,
                edgecolor=f"C{k}",
                linewidth=1.2,
                label=name if k == 0 else None,
            )
            ax.errorbar(
                at + (j - 1) * width / 4,
                bottom + p,
                yerr=[p - lo, hi - p],
                fmt="none",
                ecolor="k",
                elinewidth=0.6,
                capsize=1,
            )
            bottom = bottom + np.nan_to_num(p)
    ax.set_xticks(xs, [c.replace("_", "\n") for c in classes], fontsize=7)
    ax.set_title(f"outcome (95 % interval; edge: policy)\nby {title}", fontsize=9)
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(axis="y", alpha=0.3)
