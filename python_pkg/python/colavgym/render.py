"""Top-view frames of a colavgym episode, drawn with numpy only.

[`render_frame`][colavgym.render.render_frame] turns the dict of ``NativeVecEnv.episode_state(i)`` into an
``(height, width, 3)`` ``uint8`` image centred on the barycenter, north up and east to
the right:

- the waypoint path (grey) with the current path point (yellow) and, while the
  reference policy avoids, its own path point (magenta);
- the towed cable as a polyline coloured by each segment's tension (green slack, yellow
  at half the working load, red at or above it);
- the vessels (white triangles pointing along their heading, hull circle), the sweep
  span between them (yellow) and the barycenter (cyan);
- the obstacles (red disks of their radius, a faint ring at the radius inflated by the
  system radius, a short line along their velocity);
- the extended vision cone (5.11) of every obstacle that triggered the reference
  policy's current encounter (orange wedge from the barycenter);
- a frame whose colour is the policy's mode: green path following, orange collision
  avoidance, red critical; a faint grid of 100 m (coarser, 200 m, 500 m, 1 km, …, for
  a wide view: at most ``GRID_MAX_LINES`` lines per axis, ``grid_step``);
- with ``overlay`` (the default), a text line at the top: the episode time [s], the
  policy's mode and the current closest barycenter–obstacle centre distance [m]
  ([`overlay_text`][colavgym.render.overlay_text]), in a 3×5 pixel font scaled to the frame.

Every primitive is a vectorised mask over its bounding box clipped to the frame, and
the grid at most ``GRID_MAX_LINES`` lines per axis, so a frame's work is bounded by
its pixels times the primitives (the obstacles are at most ``MAX_OBSTACLES``), whatever
``render_span``. Measured on two shared cores: a 400×400 frame 17–20 ms, 4096×4096
about 0.5–0.9 s; ``render_span=1e6, render_size=(16, 4096)`` 14–31 ms (it was
65–108 s, a Python loop over 2.6 million grid lines).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

SEA = (14, 40, 70)
GRID = (24, 56, 92)
PATH = (170, 170, 170)
PATH_POINT = (255, 230, 0)
POLICY_POINT = (255, 0, 255)
VESSEL = (245, 245, 245)
SWEEP = (255, 205, 0)
BARYCENTER = (0, 230, 230)
OBSTACLE = (230, 50, 50)
INFLATED = (150, 60, 70)
CONE = (255, 140, 0)
MODE_COLOURS = ((40, 180, 70), (255, 140, 0), (230, 40, 40))

#: Default width of the view [m] (the smaller image side).
DEFAULT_SPAN = 800.0
#: Grid spacing [m], the finest: coarser (×2, ×5, ×10, …) when the view would hold more
#: than ``GRID_MAX_LINES`` lines along its longer side (``grid_step``).
GRID_STEP = 100.0
#: Most grid lines per axis of a frame.
GRID_MAX_LINES = 64


def grid_step(
    extent: float, finest: float = GRID_STEP, most: int = GRID_MAX_LINES
) -> float:
    """The grid spacing [m] for a view ``extent`` metres long: ``finest`` × 1, 2, 5, 10,
    20, … , the first that gives at most ``most`` lines (so that a frame's grid costs
    at most ``most`` lines per axis, whatever ``render_span`` and ``render_size``)."""
    if not math.isfinite(extent) or extent <= 0:
        return finest
    decade = 1.0
    while True:
        for m in (1.0, 2.0, 5.0):
            step = finest * m * decade
            if extent / step <= most:
                return step
        decade *= 10.0


class _Canvas:
    """An image with a NED → pixel transform (north up, east right)."""

    def __init__(
        self, width: int, height: int, centre: np.ndarray, span: float
    ) -> None:
        self.w, self.h = width, height
        self.cx, self.cy = float(centre[0]), float(centre[1])
        self.m_per_px = span / min(width, height)
        self.img = np.empty((height, width, 3), dtype=np.uint8)
        self.img[:] = SEA

    def px(self, north: Any, east: Any) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) as floats for NED coordinates."""
        row = self.h / 2 - (np.asarray(north, dtype=float) - self.cx) / self.m_per_px
        col = self.w / 2 + (np.asarray(east, dtype=float) - self.cy) / self.m_per_px
        return row, col

    def _box(self, row: float, col: float, r: float) -> tuple[slice, slice] | None:
        r0, r1 = max(int(np.floor(row - r)), 0), min(int(np.ceil(row + r)) + 1, self.h)
        c0, c1 = max(int(np.floor(col - r)), 0), min(int(np.ceil(col + r)) + 1, self.w)
        if r0 >= r1 or c0 >= c1:
            return None
        return slice(r0, r1), slice(c0, c1)

    def _paint(
        self, box: tuple[slice, slice], mask: np.ndarray, colour: Any, alpha: float
    ) -> None:
        region = self.img[box]
        if alpha >= 1.0:
            region[mask] = colour
        else:
            sel = region[mask].astype(np.float32)
            region[mask] = (
                sel * (1 - alpha) + np.asarray(colour, np.float32) * alpha
            ).astype(np.uint8)

    def grid(self, step: float) -> None:
        """Grid lines every ``step`` metres (north and east), all of one axis drawn at
        once: the lines of the view are at most ``GRID_MAX_LINES`` per axis."""
        half_n = self.h / 2 * self.m_per_px
        half_e = self.w / 2 * self.m_per_px
        ks = np.arange(
            np.ceil((self.cx - half_n) / step), (self.cx + half_n) / step + 1
        )
        rows = np.rint(self.px(ks * step, self.cy)[0]).astype(np.intp)
        self.img[rows[(rows >= 0) & (rows < self.h)], :] = GRID
        ks = np.arange(
            np.ceil((self.cy - half_e) / step), (self.cy + half_e) / step + 1
        )
        cols = np.rint(self.px(self.cx, ks * step)[1]).astype(np.intp)
        self.img[:, cols[(cols >= 0) & (cols < self.w)]] = GRID

    def line(
        self, a: np.ndarray, b: np.ndarray, colour: Any, thickness: int = 1
    ) -> None:
        """The segment a–b (NED metres), clipped to the view."""
        (r0, r1), (c0, c1) = self.px([a[0], b[0]], [a[1], b[1]])
        clipped = _clip(r0, c0, r1, c1, self.h - 1, self.w - 1)
        if clipped is None:
            return
        r0, c0, r1, c1 = clipped
        n = int(max(abs(r1 - r0), abs(c1 - c0))) + 2
        t = np.linspace(0.0, 1.0, n)
        rows = np.rint(r0 + (r1 - r0) * t).astype(np.intp)
        cols = np.rint(c0 + (c1 - c0) * t).astype(np.intp)
        lo = -(thickness // 2)
        for dr in range(lo, lo + thickness):
            for dc in range(lo, lo + thickness):
                rr, cc = rows + dr, cols + dc
                ok = (rr >= 0) & (rr < self.h) & (cc >= 0) & (cc < self.w)
                self.img[rr[ok], cc[ok]] = colour

    def disk(
        self, centre: np.ndarray, radius_px: float, colour: Any, alpha: float = 1.0
    ) -> None:
        row, col = (float(v) for v in self.px(centre[0], centre[1]))
        box = self._box(row, col, radius_px)
        if box is None:
            return
        rr, cc = np.ogrid[box[0], box[1]]
        mask = (rr - row) ** 2 + (cc - col) ** 2 <= radius_px**2
        self._paint(box, mask, colour, alpha)

    def ring(
        self, centre: np.ndarray, radius_px: float, colour: Any, width: float = 1.0
    ) -> None:
        row, col = (float(v) for v in self.px(centre[0], centre[1]))
        box = self._box(row, col, radius_px + width)
        if box is None:
            return
        rr, cc = np.ogrid[box[0], box[1]]
        dist = np.sqrt((rr - row) ** 2 + (cc - col) ** 2)
        self._paint(box, np.abs(dist - radius_px) <= width / 2, colour, 1.0)

    def triangle(self, pts: np.ndarray, colour: Any) -> None:
        """A filled triangle of three NED points."""
        rows, cols = self.px(pts[:, 0], pts[:, 1])
        r0, r1 = (
            max(int(np.floor(rows.min())), 0),
            min(int(np.ceil(rows.max())) + 1, self.h),
        )
        c0, c1 = (
            max(int(np.floor(cols.min())), 0),
            min(int(np.ceil(cols.max())) + 1, self.w),
        )
        if r0 >= r1 or c0 >= c1:
            return
        rr, cc = np.ogrid[r0:r1, c0:c1]
        signs = []
        for k in range(3):
            ar, ac = rows[k], cols[k]
            br, bc = rows[(k + 1) % 3], cols[(k + 1) % 3]
            signs.append((br - ar) * (cc - ac) - (bc - ac) * (rr - ar))
        inside = ((signs[0] >= 0) & (signs[1] >= 0) & (signs[2] >= 0)) | (
            (signs[0] <= 0) & (signs[1] <= 0) & (signs[2] <= 0)
        )
        self.img[r0:r1, c0:c1][inside] = colour

    def wedge(
        self,
        apex: np.ndarray,
        bearing: float,
        half_width: float,
        radius_m: float,
        colour: Any,
        alpha: float,
    ) -> None:
        """The sector of NED bearings ``bearing ± half_width`` out to ``radius_m``."""
        row, col = (float(v) for v in self.px(apex[0], apex[1]))
        r_px = radius_m / self.m_per_px
        box = self._box(row, col, r_px)
        if box is None:
            return
        rr, cc = np.ogrid[box[0], box[1]]
        north, east = row - rr, cc - col
        ang = np.arctan2(east, north)
        off = np.abs((ang - bearing + np.pi) % (2 * np.pi) - np.pi)
        mask = (off <= half_width) & (north**2 + east**2 <= r_px**2)
        self._paint(box, mask, colour, alpha)

    def border(self, colour: Any, width: int = 3) -> None:
        self.img[:width, :] = colour
        self.img[-width:, :] = colour
        self.img[:, :width] = colour
        self.img[:, -width:] = colour


def _clip(
    r0: float, c0: float, r1: float, c1: float, rmax: float, cmax: float
) -> tuple[float, float, float, float] | None:
    """Liang–Barsky clipping of a segment to [0, rmax] × [0, cmax]."""
    dr, dc = r1 - r0, c1 - c0
    t0, t1 = 0.0, 1.0
    for p, q in ((-dr, r0), (dr, rmax - r0), (-dc, c0), (dc, cmax - c0)):
        if p == 0:
            if q < 0:
                return None
            continue
        t = q / p
        if p < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t0 > t1:
            return None
    return r0 + t0 * dr, c0 + t0 * dc, r0 + t1 * dr, c0 + t1 * dc


#: The overlay's glyphs: 5 rows of 3 pixels each, a row's bits left to right.
_GLYPHS: dict[str, tuple[int, ...]] = {
    " ": (0, 0, 0, 0, 0),
    "0": (7, 5, 5, 5, 7), "1": (2, 6, 2, 2, 7), "2": (7, 1, 7, 4, 7),
    "3": (7, 1, 3, 1, 7), "4": (5, 5, 7, 1, 1), "5": (7, 4, 7, 1, 7),
    "6": (7, 4, 7, 5, 7), "7": (7, 1, 1, 2, 2), "8": (7, 5, 7, 5, 7),
    "9": (7, 5, 7, 1, 7), ".": (0, 0, 0, 0, 2), "-": (0, 0, 7, 0, 0),
    "=": (0, 7, 0, 7, 0), "_": (0, 0, 0, 0, 7), ":": (0, 2, 0, 2, 0),
    "A": (2, 5, 7, 5, 5), "B": (6, 5, 6, 5, 6), "C": (7, 4, 4, 4, 7),
    "D": (6, 5, 5, 5, 6), "E": (7, 4, 6, 4, 7), "F": (7, 4, 6, 4, 4),
    "G": (7, 4, 5, 5, 7), "H": (5, 5, 7, 5, 5), "I": (7, 2, 2, 2, 7),
    "J": (1, 1, 1, 5, 7), "K": (5, 5, 6, 5, 5), "L": (4, 4, 4, 4, 7),
    "M": (5, 7, 7, 5, 5), "N": (6, 5, 5, 5, 5), "O": (7, 5, 5, 5, 7),
    "P": (7, 5, 7, 4, 4), "Q": (7, 5, 5, 7, 1), "R": (6, 5, 6, 5, 5),
    "S": (7, 4, 7, 1, 7), "T": (7, 2, 2, 2, 2), "U": (5, 5, 5, 5, 7),
    "V": (5, 5, 5, 5, 2), "W": (5, 5, 7, 7, 5), "X": (5, 5, 2, 5, 5),
    "Y": (5, 5, 2, 2, 2), "Z": (7, 1, 2, 4, 7),
}  # fmt: skip
TEXT = (250, 250, 250)
TEXT_BACKGROUND = (0, 0, 0)


def closest_distance(state: Mapping[str, Any]) -> float:
    """The current closest barycenter–obstacle centre distance [m] (as the thesis reports
    distances); ``inf`` without obstacles."""
    p_b = np.asarray(state["barycenter"], dtype=float)
    obstacles = np.asarray(state["obstacles"], dtype=float).reshape(-1, 5)
    if len(obstacles) == 0:
        return math.inf
    return float(np.min(np.hypot(*(obstacles[:, :2] - p_b).T)))


def overlay_text(state: Mapping[str, Any]) -> str:
    """The overlay line of ``state``: ``T 12.0 S  PATH FOLLOWING  D_MIN 123.4 M``."""
    d = closest_distance(state)
    dist = f"{d:.1f} M" if math.isfinite(d) else "-"
    mode = str(state["mode_name"]).upper().replace("_", " ")
    return f"T {float(state['time']):.1f} S  {mode}  D_MIN {dist}"


def draw_text(img: np.ndarray, text: str, row: int, col: int, scale: int) -> None:
    """``text`` (characters of ``_GLYPHS``; others drawn as spaces) into ``img`` at
    pixel ``(row, col)``, each glyph pixel ``scale`` × ``scale``, on a dark strip;
    clipped to the image."""
    h, w = img.shape[:2]
    advance = 4 * scale
    r1 = min(row + 7 * scale, h)
    c1 = min(col + advance * len(text) + scale, w)
    if row >= r1 or col >= c1:
        return
    img[row:r1, col:c1] = TEXT_BACKGROUND
    for k, ch in enumerate(text):
        glyph = _GLYPHS.get(ch, _GLYPHS[" "])
        for gr, bits in enumerate(glyph):
            for gc in range(3):
                if bits >> (2 - gc) & 1:
                    y0 = row + scale * (1 + gr)
                    x0 = col + scale + k * advance + gc * scale
                    img[y0 : min(y0 + scale, h), x0 : min(x0 + scale, w)] = TEXT


def tension_colour(share: float) -> np.ndarray:
    """The colour of a cable segment at ``share`` of the working load: green when slack,
    through yellow at half the load, to red at and above it."""
    s = min(max(share, 0.0), 1.0)
    green = np.array([40, 200, 80], dtype=float)
    yellow = np.array([240, 210, 40], dtype=float)
    red = np.array([230, 40, 40], dtype=float)
    c = (
        green + (yellow - green) * (2 * s)
        if s < 0.5
        else yellow + (red - yellow) * (2 * s - 1)
    )
    return c.astype(np.uint8)


def render_frame(
    state: Mapping[str, Any],
    width: int = 400,
    height: int = 400,
    span: float | None = None,
    overlay: bool = True,
) -> np.ndarray:
    """An ``(height, width, 3)`` uint8 top view of one episode state.

    ``state`` is ``NativeVecEnv.episode_state(i)``; ``span`` is the width of the view in
    metres along the smaller image side (default 800 m), centred on the barycenter;
    ``overlay`` draws the line of [`overlay_text`][colavgym.render.overlay_text] at the top left.
    """
    span = DEFAULT_SPAN if span is None else float(span)
    p_b = np.asarray(state["barycenter"], dtype=float)
    cv = _Canvas(int(width), int(height), p_b, span)
    px_per_m = 1.0 / cv.m_per_px
    cv.grid(grid_step(max(cv.w, cv.h) * cv.m_per_px))

    mode = int(state["mode"])
    r_sys = float(state["system_radius"])
    obstacles = np.asarray(state["obstacles"], dtype=float).reshape(-1, 5)
    cones = np.asarray(state["vision_cones"], dtype=float).reshape(-1, 5)
    for (bearing, half_width, distance, _in_range, active), o in zip(
        cones, obstacles, strict=True
    ):
        if active:
            reach = distance + o[4] + r_sys
            cv.wedge(p_b, bearing, min(half_width, np.pi), reach, CONE, 0.28)

    wps = np.asarray(state["waypoints"], dtype=float).reshape(-1, 2)
    for a, b in itertools.pairwise(wps):
        cv.line(a, b, PATH, 1)
    for w in wps:
        cv.disk(w, 2.0, PATH)

    for o in obstacles:
        x, y, psi, u, radius = o
        centre = np.array([x, y])
        cv.ring(centre, (radius + r_sys) * px_per_m, INFLATED)
        cv.disk(centre, max(radius * px_per_m, 2.0), OBSTACLE)
        if u > 0.05:
            tip = centre + 30.0 * u * np.array([np.cos(psi), np.sin(psi)])
            cv.line(centre, tip, OBSTACLE, 1)

    pp = np.asarray(state["path_point"], dtype=float)
    cv.disk(pp[:2], 2.5, PATH_POINT)
    if state.get("avoiding", False):
        cv.disk(
            np.asarray(state["policy_path_point"], dtype=float)[:2], 2.5, POLICY_POINT
        )

    vessels = np.asarray(state["vessels"], dtype=float).reshape(-1, 6)
    _sweep(cv, state, vessels)
    hull = float(state["vessel_radius"])
    for v in vessels:
        _vessel(cv, v, hull, px_per_m)
    cv.disk(p_b, 2.5, BARYCENTER)

    cv.border(MODE_COLOURS[min(max(mode, 0), 2)])
    if overlay:
        draw_text(cv.img, overlay_text(state), 5, 5, max(1, min(cv.w, cv.h) // 200))
    return cv.img


def _sweep(cv: _Canvas, state: Mapping[str, Any], vessels: np.ndarray) -> None:
    """The towed cable, each segment coloured by its tension, or the straight span."""
    cable = np.asarray(state.get("cable", ()), dtype=float).reshape(-1, 2)
    if len(cable) >= 2:
        wll = float(state.get("cable_working_load", 1.0))
        for (a, b), t in zip(
            itertools.pairwise(cable), state["cable_tensions"], strict=True
        ):
            cv.line(a, b, tension_colour(float(t) / wll), 2)
    elif len(vessels) == 2:
        cv.line(vessels[0, :2], vessels[1, :2], SWEEP, 2)


def _vessel(cv: _Canvas, v: np.ndarray, hull: float, px_per_m: float) -> None:
    """A triangle along the heading, at least 10 px long, and the hull circle."""
    x, y, psi = v[:3]
    length = max(2.4 * hull, 10.0 / px_per_m)
    fwd = np.array([np.cos(psi), np.sin(psi)])
    side = np.array([-np.sin(psi), np.cos(psi)])
    c = np.array([x, y])
    pts = np.stack(
        [
            c + fwd * length * 0.6,
            c - fwd * length * 0.4 + side * length * 0.3,
            c - fwd * length * 0.4 - side * length * 0.3,
        ]
    )
    cv.triangle(pts, VESSEL)
    cv.ring(c, hull * px_per_m, VESSEL)
