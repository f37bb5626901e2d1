"""Top-view frames of a colavgym episode, drawn with numpy only.

[`render_frame`][colavgym.render.render_frame] turns the dict of ``NativeVecEnv.episode_state(i)`` into an
``(height, width, 3)`` ``uint8`` image centred on the barycenter, north up and east to
the right:

- the waypoint path (grey) with the current path point (yellow) and, while the
  reference policy avoids, its own path point (magenta);
- the towed cable as the polyline of its nodes, each segment coloured by its tension
  (green slack, yellow at half the working load, red at or above it), or without a
  cable the straight sweep span (yellow);
- the vessels, Odin (vessel 0, light blue) and Frigg (vessel 1, white): triangles
  pointing along their heading and the hull circle; the barycenter (cyan);
- the obstacles: red disks of their radius, a ring at the radius inflated by the system
  radius R_sys (the circle the reference policy keeps the barycenter out of, design
  spec §6), a short line along their velocity;
- with a ``d_ca`` (``state["d_ca"]`` or the argument), the ring d_ca + R_sys round the
  barycenter within which an obstacle triggers the reference policy (green);
- the extended vision cone (5.11) of every obstacle that triggered the reference
  policy's current encounter (orange wedge from the barycenter);
- a frame whose colour is the policy's mode: green path following, orange collision
  avoidance, red critical; a faint grid of 100 m (coarser, 200 m, 500 m, 1 km, …, for
  a wide view: at most ``GRID_MAX_LINES`` lines per axis, ``grid_step``);
- with ``overlay`` (the default), a text line at the top: the episode time [s], the
  policy's mode and the current closest barycenter–obstacle centre distance [m]
  ([`overlay_text`][colavgym.render.overlay_text]), in a 3×5 pixel font scaled to the
  frame; a scale bar at the bottom left (``scale_length``: 1, 2 or 5 × 10^k m, at most a
  quarter of the width, labelled); a legend at the bottom right (``legend_entries``).

Every primitive is a vectorised mask over its bounding box clipped to the frame, and
the grid at most ``GRID_MAX_LINES`` lines per axis, so a frame's work is bounded by
its pixels times the primitives (the obstacles are at most ``MAX_OBSTACLES``), whatever
``render_span``. Measured (a script rendering 100 states of thesis scenario 03 with the
cable, ``time.perf_counter`` round each ``render_frame``, on the two shared cores
under a load average of 8): 400×400 median 12.6 ms (10–90 %: 8.6–21.7 ms), 800×800
12.8 ms, ``render_span=1e6, render_size=(16, 4096)`` 12.0 ms, 4096×4096 119 ms. It was
33 ms at 400×400 on the same machine before the background and the text were drawn
without per-pixel Python loops (4096×4096: 760 ms).
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from colavgym import _native

SEA = (14, 40, 70)
GRID = (24, 56, 92)
PATH = (170, 170, 170)
PATH_POINT = (255, 230, 0)
POLICY_POINT = (255, 0, 255)
#: Odin (vessel 0) and Frigg (vessel 1), the multi-agent env's ``_native.AGENTS``.
VESSEL_COLOURS = ((90, 180, 255), (245, 245, 245))
SWEEP = (255, 205, 0)
BARYCENTER = (0, 230, 230)
OBSTACLE = (230, 50, 50)
INFLATED = (150, 60, 70)
DCA = (90, 200, 150)
SCALE_BAR = (250, 250, 250)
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
        # One row, then the rows: a (3,) colour broadcast over a whole image is ~20×
        # slower (4 ms at 400×400).
        row = np.broadcast_to(np.asarray(SEA, dtype=np.uint8), (width, 3)).copy()
        self.img = np.empty((height, width, 3), dtype=np.uint8)
        self.img[:] = row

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
        if thickness > 1:
            lo = -(thickness // 2)
            off = np.arange(lo, lo + thickness)
            rr = (rows[:, None, None] + off[None, :, None]).repeat(thickness, 2)
            cc = (cols[:, None, None] + off[None, None, :]).repeat(thickness, 1)
            rows, cols = rr.ravel(), cc.ravel()
            ok = (rows >= 0) & (rows < self.h) & (cols >= 0) & (cols < self.w)
            rows, cols = rows[ok], cols[ok]
        self.img[rows, cols] = colour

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
        self,
        centre: np.ndarray,
        radius_px: float,
        colour: Any,
        width: float = 1.0,
        alpha: float = 1.0,
    ) -> None:
        row, col = (float(v) for v in self.px(centre[0], centre[1]))
        box = self._box(row, col, radius_px + width)
        if box is None:
            return
        rr, cc = np.ogrid[box[0], box[1]]
        dist = np.sqrt((rr - row) ** 2 + (cc - col) ** 2)
        self._paint(box, np.abs(dist - radius_px) <= width / 2, colour, alpha)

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
    "Y": (5, 5, 2, 2, 2), "Z": (7, 1, 2, 4, 7), "+": (0, 2, 7, 2, 0),
    "/": (1, 1, 2, 4, 4),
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


@functools.lru_cache(maxsize=1)
def _glyph_bits() -> dict[str, np.ndarray]:
    """Each glyph of ``_GLYPHS`` as a ``(5, 4)`` bool array: its 3 columns and a
    blank one (the advance)."""
    out = {}
    for ch, rows in _GLYPHS.items():
        bits = np.zeros((5, 4), dtype=bool)
        for r, b in enumerate(rows):
            bits[r, :3] = [(b >> (2 - c)) & 1 for c in range(3)]
        out[ch] = bits
    return out


def draw_text(img: np.ndarray, text: str, row: int, col: int, scale: int) -> None:
    """``text`` (characters of ``_GLYPHS``; others drawn as spaces) into ``img`` at
    pixel ``(row, col)``, each glyph pixel ``scale`` × ``scale``, on a dark strip;
    clipped to the image. One mask for the whole line (no loop over pixels)."""
    h, w = img.shape[:2]
    advance = 4 * scale
    r1 = min(row + 7 * scale, h)
    c1 = min(col + advance * len(text) + scale, w)
    if row >= r1 or col >= c1 or row < 0 or col < 0:
        return
    img[row:r1, col:c1] = TEXT_BACKGROUND
    if not text:
        return
    glyphs = _glyph_bits()
    blank = glyphs[" "]
    bits = np.concatenate([glyphs.get(ch, blank) for ch in text], axis=1)
    mask = np.repeat(np.repeat(bits, scale, axis=0), scale, axis=1)
    y0, x0 = row + scale, col + scale
    mask = mask[: max(h - y0, 0), : max(w - x0, 0)]
    region = img[y0 : y0 + mask.shape[0], x0 : x0 + mask.shape[1]]
    region[mask] = TEXT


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
    d_ca: float | None = None,
) -> np.ndarray:
    """An ``(height, width, 3)`` uint8 top view of one episode state.

    ``state`` is ``NativeVecEnv.episode_state(i)``; ``span`` is the width of the view in
    metres along the smaller image side (default 800 m), centred on the barycenter;
    ``overlay`` draws the line of [`overlay_text`][colavgym.render.overlay_text] at the top
    left, the scale bar at the bottom left and the legend at the bottom right. ``d_ca``
    [m], the reference policy's collision-avoidance range (``state["d_ca"]`` when the state
    has it), draws the ring ‖p − p_b‖ = d_ca + R_sys the policy reacts within; none
    without it.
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

    d_ca = state.get("d_ca", d_ca)
    if d_ca is not None:
        cv.ring(p_b, (float(d_ca) + r_sys) * px_per_m, DCA, 1.0, 0.6)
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
    for v, colour in zip(vessels, VESSEL_COLOURS, strict=False):
        _vessel(cv, v, hull, px_per_m, colour)
    cv.disk(p_b, 2.5, BARYCENTER)

    cv.border(MODE_COLOURS[min(max(mode, 0), 2)])
    if overlay:
        draw_text(cv.img, overlay_text(state), 5, 5, max(1, min(cv.w, cv.h) // 200))
        small = max(1, min(cv.w, cv.h) // 300)
        draw_scale_bar(cv.img, cv.m_per_px, small)
        entries = legend_entries(
            len(vessels),
            len(np.asarray(state.get("cable", ())).reshape(-1, 2)) >= 2,
            d_ca is not None,
        )
        draw_legend(cv.img, entries, small)
    return cv.img


def scale_length(extent: float) -> float:
    """The scale bar's length [m] for a view ``extent`` metres wide: the largest 1, 2 or
    5 × 10^k metres at most a quarter of it (at least 1 m)."""
    if not math.isfinite(extent) or extent <= 4.0:
        return 1.0
    decade = 10.0 ** math.floor(math.log10(extent / 4.0))
    return max(m * decade for m in (1.0, 2.0, 5.0) if m * decade <= extent / 4.0)


def _metres(length: float) -> str:
    return f"{length / 1000:g} KM" if length >= 1000 else f"{length:g} M"


def draw_scale_bar(img: np.ndarray, m_per_px: float, scale: int) -> None:
    """A bar of ``scale_length`` metres at the bottom left, end ticks up, labelled
    with its length above it, on a dark strip."""
    h, w = img.shape[:2]
    length = scale_length(w * m_per_px)
    px = round(length / m_per_px)
    label = _metres(length)
    left, bottom = 6, h - 6
    top = bottom - 7 * scale - 3 * scale - 2
    if top < 0 or left + px + 2 > w:
        return
    draw_text(img, label, top, left, scale)
    bar = slice(bottom - scale - 1, bottom)
    img[top + 7 * scale : bottom, left : left + px + 2 * scale] = TEXT_BACKGROUND
    img[bar, left + scale : left + scale + px] = SCALE_BAR
    tick = slice(bottom - 3 * scale - 1, bottom)
    img[tick, left + scale : left + 2 * scale] = SCALE_BAR
    img[tick, left + px : left + px + scale] = SCALE_BAR


def legend_entries(
    num_vessels: int, cable: bool, d_ca: bool
) -> tuple[tuple[str, tuple[int, int, int]], ...]:
    """The legend's rows, (label, colour): the vessels by name, the sweep (the cable
    coloured by tension, or the straight span), the obstacles, their inflated circle
    and the d_ca ring when drawn."""
    names = tuple(a.upper() for a in _native.AGENTS)[:num_vessels]
    rows: list[tuple[str, tuple[int, int, int]]] = [
        (n, c) for n, c in zip(names, VESSEL_COLOURS, strict=False)
    ]
    if cable:
        rows.append(("CABLE T/WLL", tuple(int(v) for v in tension_colour(0.5))))
    elif num_vessels == 2:
        rows.append(("SWEEP", SWEEP))
    rows.append(("OBSTACLE R", OBSTACLE))
    rows.append(("R+R_SYS", INFLATED))
    if d_ca:
        rows.append(("D_CA+R_SYS", DCA))
    return tuple(rows)


def draw_legend(
    img: np.ndarray,
    entries: tuple[tuple[str, tuple[int, int, int]], ...],
    scale: int,
) -> None:
    """``entries`` (label, colour) as rows of a colour swatch and its label at the
    bottom right, on a dark box; left out when the frame is too small for it."""
    sprite = _legend_sprite(entries, scale)
    h, w = img.shape[:2]
    sh, sw = sprite.shape[:2]
    if sh + 12 > h or sw + 12 > w // 2:
        return
    img[h - 6 - sh : h - 6, w - 6 - sw : w - 6] = sprite


@functools.lru_cache(maxsize=32)
def _legend_sprite(
    entries: tuple[tuple[str, tuple[int, int, int]], ...], scale: int
) -> np.ndarray:
    row_h = 7 * scale
    longest = max((len(label) for label, _ in entries), default=0)
    width = 5 * scale + 4 * scale * longest + 2 * scale
    out = np.empty((row_h * len(entries) + 2 * scale, width, 3), dtype=np.uint8)
    out[:] = TEXT_BACKGROUND
    for k, (label, colour) in enumerate(entries):
        top = scale + k * row_h
        out[top + scale : top + 6 * scale, 2 * scale : 6 * scale] = colour
        draw_text(out, label, top, 5 * scale, scale)
    out.setflags(write=False)
    return out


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


def _vessel(
    cv: _Canvas, v: np.ndarray, hull: float, px_per_m: float, colour: Any
) -> None:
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
    cv.triangle(pts, colour)
    cv.ring(c, hull * px_per_m, colour)
