"""Figures of the command line, drawn like the thesis' (chapter 8): matplotlib, imported
only when a figure is drawn (``pip install 'colavgym[plot]'``; ``make install`` has it).

- :func:`plot_trajectory`: one run — the tracks of the vessels, the barycenter and the
  obstacles in the NED plane with time marks (the towed cable, coloured by tension, or the sweep between the vessels drawn at
  each), the barycenter–obstacle distance, the path errors and the formation error over
  time, with the reference policy's collision-avoidance and critical modes shaded;
- :func:`plot_encounters`: a batch of sampled encounters — the distribution of the
  closest approach and the outcome per COLREGs situation.

Figures are drawn on a bare :class:`matplotlib.figure.Figure` (no pyplot, no global state,
no display needed).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from colavgym import _native
from colavgym import stats as st

#: Colours of Odin (vessel 1, columns ``x1``…), Frigg (vessel 2), the barycenter and
#: the obstacles.
COLORS = {"v1": "#1f77b4", "v2": "#ff7f0e", "b": "#222222", "o": "#d62728"}
#: The vessels' names in every figure (the multi-agent env's agents, ``_native.AGENTS``).
VESSEL_NAMES = tuple(a.capitalize() for a in _native.AGENTS)
#: Colours of the outcomes of an episode, in :data:`OUTCOMES` order.
OUTCOME_COLORS = ("#2ca02c", "#d62728", "#7f7f7f")
#: The outcomes every episode has exactly one of: reached the goal, collided, neither
#: (the time limit).
OUTCOMES = ("success", "collision", "timeout")
#: One colour per obstacle, the same in every panel (none of them a vessel's).
OBSTACLE_COLORS = (
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
    "#c49c94",
)


def tension_colour(share: float) -> tuple[float, float, float]:
    """Colour of a cable at ``share`` of its working load: green, yellow at half, red."""
    s = min(max(share, 0.0), 1.0)
    g, y, r = (0.16, 0.78, 0.31), (0.94, 0.82, 0.16), (0.9, 0.16, 0.16)
    a, b, u = (g, y, 2 * s) if s < 0.5 else (y, r, 2 * s - 1)
    return (
        a[0] + (b[0] - a[0]) * u,
        a[1] + (b[1] - a[1]) * u,
        a[2] + (b[2] - a[2]) * u,
    )


def obstacle_color(j: int) -> str:
    """The colour of obstacle ``j`` (from 0)."""
    return OBSTACLE_COLORS[j % len(OBSTACLE_COLORS)]


#: Shading of the policy modes 1 (collision avoidance) and 2 (critical).
MODE_SHADES = {1: ("#2ca02c", "collision avoidance"), 2: ("#d62728", "critical")}


#: The package extra that brings matplotlib (``python_pkg/pyproject.toml``).
PLOT_EXTRA = "plot"


class MissingMatplotlib(RuntimeError):
    """matplotlib is not installed."""


def require_matplotlib() -> None:
    """Raises :class:`MissingMatplotlib` with the fix when matplotlib is missing."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise MissingMatplotlib(
            "figures need matplotlib, which is not installed: "
            f"pip install 'colavgym[{PLOT_EXTRA}]'"
        ) from None


def _figure(size: tuple[float, float], constrained: bool = True) -> Any:
    require_matplotlib()
    from matplotlib.figure import Figure

    return Figure(figsize=size, dpi=110, layout="constrained" if constrained else None)


@dataclass
class Trajectory:
    """One run, one row per physics step (the columns of ``NativeRun.columns()``)."""

    columns: list[str]
    rows: np.ndarray
    name: str
    num_vessels: int
    waypoints: np.ndarray
    obstacle_radii: list[float] = field(default_factory=list)
    #: Collision-avoidance range of the reference policy [m], drawn on the distance plot
    #: and, as the ring d_ca + R_sys around the barycenter, at the closest approach.
    d_ca: float | None = None
    #: Hull radius [m] (``NativeRun.vessel_radius``): with it the tracks show each
    #: obstacle's circle inflated by the system radius R_sys at its closest approach.
    vessel_radius: float | None = None
    #: The towed cable's working load [N] (``config["cable"]["working_load"]``), the
    #: 100 % of its tension colours; None: the largest tension of the run.
    cable_working_load: float | None = None

    def __post_init__(self) -> None:
        self._index = {c: i for i, c in enumerate(self.columns)}

    def col(self, name: str) -> np.ndarray:
        """The column ``name`` (a view)."""
        return self.rows[:, self._index[name]]

    @property
    def num_obstacles(self) -> int:
        return len(self.obstacle_radii)

    @property
    def cable_nodes(self) -> int:
        """Nodes of the towed cable in the rows (``cx1``, ``cy1``, …), 0 without one."""
        return sum(1 for c in self.columns if c.startswith("cx"))

    def system_radius(self) -> np.ndarray | None:
        """R_sys over time [m] (design spec §1): half the Odin–Frigg distance plus the
        hull radius, the hull radius for one vessel; None without ``vessel_radius``."""
        if self.vessel_radius is None:
            return None
        if self.num_vessels != 2:
            return np.full(len(self.rows), float(self.vessel_radius))
        gap = np.hypot(self.col("x1") - self.col("x2"), self.col("y1") - self.col("y2"))
        return 0.5 * gap + float(self.vessel_radius)

    def obstacle_distance(self, j: int) -> np.ndarray:
        """Barycenter to centre of obstacle ``j`` (from 0) over time [m]."""
        return np.hypot(
            self.col(f"ox{j + 1}") - self.col("xb"),
            self.col(f"oy{j + 1}") - self.col("yb"),
        )


def _mark_interval(duration: float, most: int = 8) -> float:
    for step in (5, 10, 20, 25, 50, 100, 150, 200, 250, 500, 1000, 2000, 5000):
        if duration / step <= most:
            return float(step)
    return float(np.ceil(duration / most))


def _mode_spans(t: np.ndarray, mode: np.ndarray) -> list[tuple[float, float, int]]:
    """Intervals ``(start, end, mode)`` of a non-zero mode."""
    spans = []
    change = np.flatnonzero(np.diff(mode) != 0) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [len(mode)]))
    for s, e in zip(starts, ends, strict=True):
        m = int(mode[s])
        if m:
            spans.append((float(t[s]), float(t[min(e, len(t) - 1)]), m))
    return spans


def _shade_modes(ax: Any, spans: list[tuple[float, float, int]]) -> None:
    for s, e, m in spans:
        ax.axvspan(s, e, color=MODE_SHADES.get(m, ("#999999", ""))[0], alpha=0.12, lw=0)


def plot_trajectory(
    traj: Trajectory,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
    subtitle: str | None = None,
) -> None:
    """Writes the figure of one run to ``path`` (PNG, or any format matplotlib knows)."""
    # Fixed margins: a constrained layout would draw the figure twice (10 figures per
    # `reproduce`).
    fig = _figure((13.0, 8.2), constrained=False)
    grid = fig.add_gridspec(
        3,
        2,
        width_ratios=[1.15, 1.0],
        left=0.06,
        right=0.985,
        bottom=0.065,
        top=0.895,
        wspace=0.14,
        hspace=0.28,
    )
    ax_xy = fig.add_subplot(grid[:, 0])
    ax_d = fig.add_subplot(grid[0, 1])
    ax_e = fig.add_subplot(grid[1, 1], sharex=ax_d)
    ax_f = fig.add_subplot(grid[2, 1], sharex=ax_d)
    t = traj.col("t")
    mode = traj.col("mode").astype(int)
    spans = _mode_spans(t, mode)
    marks = _time_marks(t)
    _draw_tracks(ax_xy, traj, marks)
    _draw_distance(ax_d, traj, spans)
    _draw_errors(ax_e, ax_f, traj, spans)
    for ax in (ax_d, ax_e, ax_f):
        for tm in t[marks]:
            ax.axvline(tm, color="#bbbbbb", lw=0.6, ls=":", zorder=0)
    ax_f.set_xlabel("time [s]")
    ax_f.set_xlim(0.0, float(t[-1]) if len(t) else 1.0)
    heading = title or traj.name
    if subtitle:
        heading = f"{heading}\n{subtitle}"
    fig.suptitle(heading, fontsize=11)
    fig.savefig(os.fspath(path))


def _time_marks(t: np.ndarray) -> np.ndarray:
    """Row indices of the time marks (multiples of a round interval, and the end)."""
    if len(t) == 0:
        return np.zeros(0, dtype=int)
    step = _mark_interval(float(t[-1]))
    times = np.arange(0.0, float(t[-1]) + 1e-9, step)
    idx = np.searchsorted(t, times - 1e-6).clip(0, len(t) - 1)
    return np.unique(idx)


def _draw_tracks(ax: Any, traj: Trajectory, marks: np.ndarray) -> None:
    from matplotlib import colormaps
    from matplotlib.patches import Circle

    t = traj.col("t")
    wp = np.asarray(traj.waypoints, dtype=float)
    ax.plot(wp[:, 1], wp[:, 0], ls="--", color="#888888", lw=1.0, label="path")
    ax.plot(wp[:, 1], wp[:, 0], "o", color="#888888", ms=3)
    xb, yb = traj.col("xb"), traj.col("yb")
    two = traj.num_vessels == 2
    ax.plot(
        traj.col("y1"),
        traj.col("x1"),
        color=COLORS["v1"],
        lw=1.0,
        label=VESSEL_NAMES[0],
    )
    if two:
        ax.plot(
            traj.col("y2"),
            traj.col("x2"),
            color=COLORS["v2"],
            lw=1.0,
            label=VESSEL_NAMES[1],
        )
        ax.plot(yb, xb, color=COLORS["b"], lw=0.9, label="barycenter")
    mode = traj.col("mode")
    for m, (color, label) in MODE_SHADES.items():
        sel = mode == m
        if sel.any():
            ax.plot(
                np.where(sel, yb, np.nan),
                np.where(sel, xb, np.nan),
                color=color,
                lw=3.0,
                alpha=0.45,
                label=f"mode {m}: {label}",
            )
    cmap = colormaps["viridis"]
    tmax = max(float(t[-1]), 1e-9) if len(t) else 1.0
    many = traj.num_obstacles > 1
    r_sys = traj.system_radius()
    for j in range(traj.num_obstacles):
        oc = obstacle_color(j)
        ox, oy = traj.col(f"ox{j + 1}"), traj.col(f"oy{j + 1}")
        moving = np.hypot(ox[-1] - ox[0], oy[-1] - oy[0]) > 1.0
        ax.plot(
            oy, ox, color=oc, lw=1.0, label=f"obstacle {j + 1}" if many else "obstacle"
        )
        r = traj.obstacle_radii[j]
        for i in marks if moving else marks[:1]:
            c = cmap(t[i] / tmax) if moving else oc
            ax.add_patch(Circle((oy[i], ox[i]), r, fc=c, ec=oc, lw=0.8, alpha=0.8))
            ax.plot(oy[i], ox[i], "s", color=c, ms=4, mec=oc, mew=0.6)
            if moving:
                ax.annotate(
                    f"{t[i]:.0f}",
                    (oy[i], ox[i]),
                    xytext=(5, 2),
                    textcoords="offset points",
                    fontsize=6.5,
                    color=c,
                )
        _draw_closest(ax, traj, j, r_sys)
    _draw_dca_ring(ax, traj, r_sys)
    nodes = traj.cable_nodes
    if nodes:
        ends = np.fmax(traj.col("tension1"), traj.col("tension2"))
        wll = traj.cable_working_load or float(np.nanmax(ends, initial=1.0))
    for i in marks:
        c = cmap(t[i] / tmax)
        if nodes:
            # The towed cable at the mark, the polyline of its nodes, coloured by the
            # larger end tension's share of the working load: green, yellow at half,
            # red at and above it (the rows hold the end tensions only).
            ax.plot(
                [traj.col(f"cy{k}")[i] for k in range(1, nodes + 1)],
                [traj.col(f"cx{k}")[i] for k in range(1, nodes + 1)],
                color=tension_colour(float(ends[i]) / wll),
                lw=1.4,
                label="cable (colour: end tension / working load)"
                if i == marks[0]
                else None,
            )
            ax.plot(traj.col("y2")[i], traj.col("x2")[i], "o", color=c, ms=3.5)
        elif two:
            ax.plot(
                [traj.col("y1")[i], traj.col("y2")[i]],
                [traj.col("x1")[i], traj.col("x2")[i]],
                color=c,
                lw=1.6,
            )
            ax.plot(traj.col("y2")[i], traj.col("x2")[i], "o", color=c, ms=3.5)
        ax.plot(traj.col("y1")[i], traj.col("x1")[i], "o", color=c, ms=3.5)
        ax.plot(yb[i], xb[i], "x", color=c, ms=5)
        ax.annotate(
            f"{t[i]:.0f} s",
            (yb[i], xb[i]),
            xytext=(-4, 5),
            textcoords="offset points",
            fontsize=7,
            color=c,
            ha="right",
        )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east y [m]")
    ax.set_ylabel("north x [m]")
    ax.set_title(
        "trajectories (time marks: sweep, vessels, barycenter ×, obstacles)", fontsize=9
    )
    ax.grid(True, lw=0.3, alpha=0.6)
    ax.legend(loc="best", fontsize=7, framealpha=0.85)


def _draw_closest(ax: Any, traj: Trajectory, j: int, r_sys: np.ndarray | None) -> None:
    """For obstacle ``j`` if it came near: the closest approach, barycenter to obstacle
    centre (named in the legend), and there the circle the reference policy keeps the
    barycenter out of, the obstacle's radius inflated by R_sys (design spec §6)."""
    from matplotlib.patches import Circle

    many = traj.num_obstacles > 1
    oc = obstacle_color(j)
    t, xb, yb = traj.col("t"), traj.col("xb"), traj.col("yb")
    ox, oy = traj.col(f"ox{j + 1}"), traj.col(f"oy{j + 1}")
    d = traj.obstacle_distance(j)
    k = int(np.argmin(d))
    if d[k] > 3.0 * (traj.d_ca or 250.0):
        return
    ax.plot(
        [yb[k], oy[k]],
        [xb[k], ox[k]],
        color=oc,
        lw=1.0,
        ls=(0, (2, 1.5)),
        label=f"closest approach{f' {j + 1}' if many else ''}: "
        f"{d[k]:.1f} m at {t[k]:.0f} s",
    )
    if r_sys is None:
        return
    r = traj.obstacle_radii[j]
    ax.add_patch(
        Circle(
            (oy[k], ox[k]),
            r + r_sys[k],
            fill=False,
            ec=oc,
            lw=0.9,
            ls="--",
            label=f"obstacle{f' {j + 1}' if many else ''} radius "
            f"{r:g} m + R_sys {r_sys[k]:.1f} m",
        )
    )


def _draw_dca_ring(ax: Any, traj: Trajectory, r_sys: np.ndarray | None) -> None:
    """The ring d_ca + R_sys round the barycenter (where an obstacle triggers the
    reference policy) at the closest approach of all obstacles."""
    from matplotlib.patches import Circle

    if r_sys is None or traj.d_ca is None or not traj.num_obstacles or not len(r_sys):
        return
    near = np.min([traj.obstacle_distance(j) for j in range(traj.num_obstacles)], 0)
    k = int(np.argmin(near))
    ax.add_patch(
        Circle(
            (traj.col("yb")[k], traj.col("xb")[k]),
            traj.d_ca + r_sys[k],
            fill=False,
            ec="#555555",
            lw=0.8,
            ls=":",
            label=f"$d_{{ca}}$ + R_sys round the barycenter at {traj.col('t')[k]:.0f} s",
        )
    )


def _draw_distance(
    ax: Any, traj: Trajectory, spans: list[tuple[float, float, int]]
) -> None:
    t = traj.col("t")
    _shade_modes(ax, spans)
    lowest = np.inf
    for j in range(traj.num_obstacles):
        d = traj.obstacle_distance(j)
        k = int(np.argmin(d))
        lowest = min(lowest, float(d[k]))
        ax.plot(t, d, lw=1.1, color=obstacle_color(j), label=f"obstacle {j + 1}")
        ax.plot(t[k], d[k], "o", color="k", ms=3.5)
        late = t[k] > 0.75 * t[-1]  # label to the left, inside the axes
        ax.annotate(
            f"min {d[k]:.1f} m",
            (t[k], d[k]),
            xytext=(-4 if late else 4, 4),
            textcoords="offset points",
            fontsize=7,
            ha="right" if late else "left",
        )
    if traj.d_ca is not None and traj.num_obstacles:
        ax.axhline(traj.d_ca, color="#555555", ls="--", lw=0.8, label="$d_{ca}$")
    if traj.num_obstacles == 0:
        ax.text(0.5, 0.5, "no obstacles", transform=ax.transAxes, ha="center")
    elif np.isfinite(lowest):
        # The encounter, not the approach from afar: at most a few d_ca.
        top = max(3.0 * (traj.d_ca or 250.0), 2.5 * lowest)
        ax.set_ylim(0.0, top)
    ax.set_ylabel("distance [m]")
    ax.set_title("barycenter–obstacle distance", fontsize=9)
    ax.grid(True, lw=0.3, alpha=0.6)
    handles, labels = ax.get_legend_handles_labels()
    from matplotlib.patches import Patch

    for m, (color, _label) in MODE_SHADES.items():
        if any(s[2] == m for s in spans):
            handles.append(Patch(color=color, alpha=0.25))
            labels.append(f"mode {m}")
    if handles:
        ax.legend(handles, labels, loc="upper right", fontsize=7, framealpha=0.85)
    ax.tick_params(labelbottom=False)


def _draw_errors(
    ax_e: Any, ax_f: Any, traj: Trajectory, spans: list[tuple[float, float, int]]
) -> None:
    t = traj.col("t")
    _shade_modes(ax_e, spans)
    ax_e.plot(t, traj.col("cross_track"), lw=1.1, label="cross-track $y^p_{pb}$")
    ax_e.plot(
        t, traj.col("along_track"), lw=1.0, ls="--", label="along-track $x^p_{pb}$"
    )
    ax_e.axhline(0.0, color="k", lw=0.5)
    ax_e.set_ylabel("error [m]")
    ax_e.set_title("path errors of the barycenter", fontsize=9)
    ax_e.grid(True, lw=0.3, alpha=0.6)
    ax_e.legend(loc="upper right", fontsize=7, framealpha=0.85)
    ax_e.tick_params(labelbottom=False)
    _shade_modes(ax_f, spans)
    if traj.num_vessels == 2:
        fa, fc = traj.col("formation_along"), traj.col("formation_cross")
        ax_f.plot(t, fa, lw=1.0, label="along")
        ax_f.plot(t, fc, lw=1.0, label="cross")
        ax_f.plot(t, np.hypot(fa, fc), lw=1.2, color="k", label="norm")
        ax_f.axhline(0.0, color="k", lw=0.5)
        ax_f.legend(loc="upper right", fontsize=7, framealpha=0.85)
        ax_f.set_ylabel("error [m]")
        ax_f.set_title(r"formation error $\tilde\sigma^p_f$", fontsize=9)
    else:
        # One vessel has no formation: its speed and turn instead.
        ax_f.plot(t, traj.col("u1"), lw=1.1, label="surge u [m/s]")
        ax_f.plot(t, np.degrees(traj.col("r1")), lw=1.0, label="yaw rate r [°/s]")
        ax_f.axhline(0.0, color="k", lw=0.5)
        ax_f.legend(loc="upper right", fontsize=7, framealpha=0.85)
        ax_f.set_title(
            "vessel surge and yaw rate (one vessel: no formation)", fontsize=9
        )
    ax_f.grid(True, lw=0.3, alpha=0.6)


def plot_encounters(
    stats: Mapping[str, np.ndarray],
    situations: Sequence[str],
    path: str | os.PathLike[str],
    *,
    title: str = "sampled encounters",
) -> None:
    """Writes the figure of a batch to ``path``: the closest barycenter–obstacle approach
    per situation (histogram) and the success and collision rates per situation.

    ``stats`` maps ``STAT_NAMES`` to per-episode arrays; ``situations`` names the codes.
    """
    fig = _figure((12.0, 4.6))
    ax_h, ax_r = fig.subplots(1, 2, width_ratios=[1.4, 1.0])
    d = np.asarray(stats["min_barycenter_obstacle"], dtype=float)
    sit = np.asarray(stats["situation"]).astype(int)
    present = [c for c in range(len(situations)) if (sit == c).any()]
    finite = d[np.isfinite(d)]
    top = float(np.percentile(finite, 99)) * 1.05 if finite.size else 1.0
    bins = np.linspace(0.0, max(top, 1.0), 40)
    data = [np.clip(d[(sit == c) & np.isfinite(d)], 0.0, bins[-1]) for c in present]
    ax_h.hist(data, bins=bins, stacked=True, label=[situations[c] for c in present])
    ax_h.set_xlabel("closest barycenter–obstacle centre distance [m]")
    ax_h.set_ylabel("episodes")
    ax_h.set_title("closest approach", fontsize=9)
    ax_h.legend(fontsize=7)
    ax_h.grid(True, lw=0.3, alpha=0.6)
    x = np.arange(len(present))
    shares = outcome_shares(stats, [sit == c for c in present])
    bottom = np.zeros(len(present))
    for k, (name, color) in enumerate(zip(OUTCOMES, OUTCOME_COLORS, strict=True)):
        p, lo, hi = shares[:, k, 0], shares[:, k, 1], shares[:, k, 2]
        ax_r.bar(x, p, 0.6, bottom=bottom, label=name, color=color)
        # The 95 % Wilson interval of each share, drawn at the top of its segment.
        ax_r.errorbar(
            x + (k - 1) * 0.12,
            bottom + p,
            yerr=np.vstack([p - lo, hi - p]),
            fmt="none",
            ecolor="k",
            elinewidth=0.8,
            capsize=2,
        )
        bottom = bottom + p
    ax_r.set_xticks(
        x, [situations[c] for c in present], rotation=30, ha="right", fontsize=8
    )
    ax_r.set_ylim(0.0, 1.0)
    ax_r.set_ylabel("fraction of episodes (95 % Wilson intervals)")
    ax_r.set_title("outcome per situation (independent classifier)", fontsize=9)
    ax_r.legend(fontsize=7)
    ax_r.grid(True, axis="y", lw=0.3, alpha=0.6)
    fig.suptitle(title, fontsize=11)
    fig.savefig(os.fspath(path))


def outcome_shares(
    stats: Mapping[str, np.ndarray], groups: Sequence[np.ndarray]
) -> np.ndarray:
    """``(len(groups), 3, 3)``: per group of episodes (a boolean mask each), per outcome
    of :data:`OUTCOMES` (success, collision, timeout: every episode exactly one, so the
    shares of a group sum to 1), the share and its 95 % Wilson interval
    (:func:`colavgym.stats.wilson`, the bench tables' intervals); NaN for an empty
    group."""
    collision = np.asarray(stats["collision"]) > 0
    success = (np.asarray(stats["success"]) > 0) & ~collision
    timeout = ~success & ~collision
    out = np.full((len(groups), len(OUTCOMES), 3), np.nan)
    for g, sel in enumerate(groups):
        n = int(np.count_nonzero(sel))
        for k, mask in enumerate((success, collision, timeout)):
            out[g, k] = st.wilson(int(np.count_nonzero(mask & sel)), n)
    return out
