"""The towed cable (``colav_env::plant::cable``) against MoorDyn-C v2 (the ``moordyn``
package, a test dependency of ``make test``).

The same line in both: the default ``CableParams`` (80 m, 9 nodes, d = 12 mm, 0.5 kg/m,
EA = 1 MN, ζ = 0.8, C_dn = 1.2, C_dt = 0.008, C_an = 1, C_at = 0), as a MoorDyn line type
with ``BA = −ζ`` (MoorDyn's damping-ratio form, the same c = ζ·l·√(EA·μ)), its two ends
coupled points driven along the same tracks. MoorDyn is 3-D: the line lies at z = −5 m
in 100 m of water with gravity off (option ``g = 0``), so nothing acts out of the plane
and no node touches the seabed. The sweep body is a free MoorDyn point (mass, drag area
C_dA, no volume) joining two half-lines at the middle node.

MoorDyn integrates explicitly (RK2, dtM = 1 ms, sub-stepped inside each 0.1 s coupling
step with the ends moving linearly between the track's samples); the Rust cable takes
linearly implicit Euler steps of 0.1 s. Compared after the transient: node positions
(largest distance, over the cable length) and end-segment tensions (relative error).
``docs/design/cable.md`` ("Validation against MoorDyn") has the numbers and explains
the tolerances (and the two defects of the Rust step this comparison found and that
are fixed: the body node's drag about the chord tangent, the prescribed end moved by
h·v_end instead of its true displacement).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import moordyn
import numpy as np
import numpy.typing as npt
import pytest
from colavgym import InvalidInputError, _native

Array = npt.NDArray[np.float64]

#: Coupling step of both [s] (the env's step).
DT = 0.1
#: MoorDyn's internal (explicit) time step [s] and time scheme.
DTM = 1e-3
SCHEME = "RK2"
#: Depth of the line in MoorDyn [m].
Z = -5.0
SPEED = 5.0
HALF_SPAN = 20.0
TURN_RADIUS = 125.0

LINE: dict[str, Any] = {"body_mass": 0.0, "body_drag_area": 0.0}
WITH_BODY: dict[str, Any] = {}


def _params(overrides: dict[str, Any]) -> dict[str, Any]:
    """The default CableParams (the binding's default config) with `overrides`."""
    p = dict(_native.default_config()["cable"])
    p.update(overrides)
    return p


def _has_body(p: dict[str, Any]) -> bool:
    return p["body_mass"] > 0.0 or p["body_drag_area"] > 0.0


def _moordyn_input(p: dict[str, Any], a0: Array, b0: Array, mid: Array) -> str:
    """A MoorDyn v2 input file of the cable from a0 to b0 (the body point at mid)."""
    segments = p["nodes"] - 1
    points = [
        f"1 Coupled {a0[0]!r} {a0[1]!r} {Z} 0 0 0 0",
        f"2 Coupled {b0[0]!r} {b0[1]!r} {Z} 0 0 0 0",
    ]
    if _has_body(p):
        assert segments % 2 == 0, "the body point needs an odd node count"
        points.append(
            f"3 Free {mid[0]!r} {mid[1]!r} {Z} {p['body_mass']} 0 {p['body_drag_area']} 0"
        )
        half = p["length"] / 2
        lines = [
            f"1 sweep 1 3 {half} {segments // 2} -",
            f"2 sweep 3 2 {half} {segments // 2} -",
        ]
    else:
        lines = [f"1 sweep 1 2 {p['length']} {segments} -"]
    return "\n".join(
        [
            "--------------------- MoorDyn Input File ---------------------------",
            "colavgym towed cable cross-check (tests/python/test_cable_moordyn.py)",
            "---------------------- LINE TYPES ----------------------------------",
            "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
            "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)",
            f"sweep {p['diameter']} {p['mass_per_length']} {p['ea']} {-p['damping_ratio']}"
            f" 0 {p['cdn']} {p['can']} {p['cdt']} {p['cat']}",
            "---------------------- POINTS --------------------------------------",
            "ID Attachment X Y Z Mass Volume CdA Ca",
            "(#) (word) (m) (m) (m) (kg) (m^3) (m^2) (-)",
            *points,
            "---------------------- LINES ---------------------------------------",
            "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs",
            "(#) (name) (ID) (ID) (m) (-) (-)",
            *lines,
            "---------------------- OPTIONS -------------------------------------",
            "0 writeLog",
            f"{DTM} dtM",
            f"{SCHEME} tScheme",
            "0.0 g",
            "1025.0 rho",
            "100.0 WtrDpth",
            "0 TmaxIC",
            "1 disableOutput",
            "1 disableOutTime",
            "------------------------- need this line ---------------------------",
            "",
        ]
    )


def _moordyn_rollout(
    p: dict[str, Any], a: Array, b: Array, tmp: Path
) -> tuple[Array, Array]:
    """MoorDyn along the tracks a, b ((T, 4) rows x, y, vx, vy at k·DT): node positions
    (T, N, 2) and end-segment tensions (T, 2), row k at k·DT. Each coupling step moves
    the ends linearly from row k to row k + 1 (MoorDyn extrapolates the given velocity
    over the step), so the ends are on the track at every row."""
    # The body point starts where the Rust cable lays its middle node (the lines start
    # straight on either side of it; the transient is not compared).
    laid = _native.cable_rollout(a[:1], b[:1], DT, p)["positions"][0]
    path = tmp / "cable.txt"
    path.write_text(_moordyn_input(p, a[0], b[0], laid[(p["nodes"] - 1) // 2]))
    system = moordyn.Create(str(path))

    def coupled(k: int, v: tuple[Array, Array]) -> tuple[list[float], list[float]]:
        x = [a[k, 0], a[k, 1], Z, b[k, 0], b[k, 1], Z]
        return x, [v[0][0], v[0][1], 0.0, v[1][0], v[1][1], 0.0]

    assert moordyn.Init(system, *coupled(0, (a[0, 2:], b[0, 2:]))) == 0
    lines = [moordyn.GetLine(system, i + 1) for i in range(2 if _has_body(p) else 1)]
    segs = [moordyn.GetLineN(line) for line in lines]
    steps = len(a)
    positions = np.zeros((steps, p["nodes"], 2))
    tensions = np.zeros((steps, 2))

    def record(k: int) -> None:
        nodes = [moordyn.GetLineNodePos(lines[0], i)[:2] for i in range(segs[0] + 1)]
        if len(lines) == 2:
            nodes += [
                moordyn.GetLineNodePos(lines[1], i)[:2] for i in range(1, segs[1] + 1)
            ]
        positions[k] = nodes
        tensions[k] = [
            np.linalg.norm(moordyn.GetLineNodeTen(lines[0], 0)),
            np.linalg.norm(moordyn.GetLineNodeTen(lines[-1], segs[-1])),
        ]

    record(0)
    for k in range(steps - 1):
        chord = ((a[k + 1, :2] - a[k, :2]) / DT, (b[k + 1, :2] - b[k, :2]) / DT)
        moordyn.Step(system, *coupled(k, chord), k * DT, DT)
        record(k + 1)
    assert moordyn.Close(system) == 0
    return positions, tensions


def _rows(duration: float) -> Array:
    return np.arange(round(duration / DT) + 1) * DT


def _straight(duration: float) -> tuple[Array, Array]:
    """Both ends at SPEED along x, 2·HALF_SPAN apart abreast (the formation)."""
    t = _rows(duration)
    one, zero = np.ones_like(t), np.zeros_like(t)
    track = [
        np.stack([SPEED * t, s * HALF_SPAN * one, SPEED * one, zero], 1)
        for s in (-1, 1)
    ]
    return track[0], track[1]


def _turn(duration: float) -> tuple[Array, Array]:
    """Both ends on circles about (0, TURN_RADIUS) at one rate, the barycentre at SPEED on
    TURN_RADIUS (a turn to starboard from the straight tow's start): A outside, B inside."""
    t = _rows(duration)
    w = SPEED / TURN_RADIUS
    th = w * t

    def circle(r: float) -> Array:
        return np.stack(
            [
                r * np.sin(th),
                TURN_RADIUS - r * np.cos(th),
                r * w * np.cos(th),
                r * w * np.sin(th),
            ],
            1,
        )

    return circle(TURN_RADIUS + HALF_SPAN), circle(TURN_RADIUS - HALF_SPAN)


def _stop(t_stop: float, duration: float) -> tuple[Array, Array]:
    """The straight tow until t_stop, then both ends at rest where they are. A row's
    velocity is the one it arrived with (SPEED at t_stop, zero after)."""
    t = _rows(duration)
    a, b = _straight(duration)
    for e in (a, b):
        e[:, 0] = SPEED * np.minimum(t, t_stop)
        e[t > t_stop + 1e-9, 2] = 0.0
    return a, b


def _differences(
    rust: dict[str, Array], md: tuple[Array, Array], rows: slice, length: float
) -> tuple[float, float]:
    """Largest node distance over the cable length, and largest end-tension error over
    the larger of the two tensions, in `rows`."""
    dist = np.linalg.norm(rust["positions"][rows] - md[0][rows], axis=2).max()
    ref = np.maximum(md[1][rows].max(axis=1, keepdims=True), 1.0)
    rel = (np.abs(rust["tensions"][rows] - md[1][rows]) / ref).max()
    return float(dist / length), float(rel)


def _cross_check(
    tmp: Path, overrides: dict[str, Any], tracks: tuple[Array, Array]
) -> tuple[dict[str, Array], tuple[Array, Array], dict[str, Any]]:
    p = _params(overrides)
    md = _moordyn_rollout(p, *tracks, tmp)
    rust = _native.cable_rollout(*tracks, DT, p)
    assert rust["sound"].all()
    return rust, md, p


@pytest.mark.parametrize(
    "overrides",
    [LINE, WITH_BODY],
    ids=["line", "body"],
)
def test_straight_tow_matches_moordyn(
    tmp_path: Path, overrides: dict[str, Any]
) -> None:
    """(a) 300 s broadside at 5 m/s, ends 40 m apart: from 100 s on, the steady tow is the
    same force balance in both (drag of every node against the segment tensions), so
    they agree to the convergence of the transient: 1e-4 of L and of the tension."""
    tracks = _straight(300.0)
    rust, md, p = _cross_check(tmp_path, overrides, tracks)
    dist, rel = _differences(rust, md, slice(1000, None), p["length"])
    assert dist < 1e-4 and rel < 1e-4, (dist, rel)
    # Steady: the last row is the window's.
    assert np.abs(md[1][-1] - md[1][1000]).max() < 1e-6 * md[1][-1].max()


@pytest.mark.parametrize(
    "overrides",
    [
        LINE,
        WITH_BODY,
    ],
    ids=["line", "body"],
)
def test_steady_turn_matches_moordyn(tmp_path: Path, overrides: dict[str, Any]) -> None:
    """(b) The steady turn on R = 125 m at 5 m/s (ends on 145 m and 105 m), 120 s, from
    60 s on: positions within 1e-3 of L, tensions within 1.5 %. What remains once the
    end displacement is right (+0.7-0.9 % at the outer end) is the implicit step's O(h)
    error (0.1 % at h = 0.02 s), half of it the drag split about the tangent of the
    step's start, ω·h = 0.004 rad behind the turning line; and MoorDyn's coupling step
    moving the ends along the chord, 0.3 mm inside the circle (+0.15 %)."""
    tracks = _turn(120.0)
    rust, md, p = _cross_check(tmp_path, overrides, tracks)
    dist, rel = _differences(rust, md, slice(600, None), p["length"])
    assert dist < 1e-3 and rel < 0.015, (dist, rel)


@pytest.mark.parametrize(
    "overrides",
    [LINE, WITH_BODY],
    ids=["line", "body"],
)
def test_sudden_stop_matches_moordyn(tmp_path: Path, overrides: dict[str, Any]) -> None:
    """(c) The straight tow for 60 s, then the ends stop dead and stay, to 180 s.
    Compared: the steady tow just before the stop (as in a); the collapse of the end
    tensions (below the 50 N slack threshold within 0.5 s in both); the final state:
    slack (< 1 N) and all but at rest (nodes < 2 cm/s) in both, the nodes within 6 % of L.
    Not compared: the glide of the slack line in between, which differs by design:
    MoorDyn's internal damping also resists the shortening of a slack segment (its
    T_d = BA·ε̇ has no taut condition) and arrests the line within ~0.3 s, while the Rust
    line takes no compression and glides on under drag alone (1.5 m further by 180 s)."""
    tracks = _stop(60.0, 180.0)
    rust, md, p = _cross_check(tmp_path, overrides, tracks)
    stop = 600
    dist, rel = _differences(rust, md, slice(stop - 10, stop + 1), p["length"])
    assert dist < 1e-4 and rel < 1e-4, (dist, rel)
    for tensions in (rust["tensions"], md[1]):
        slack = tensions[stop + 1 :].max(axis=1) < 50.0
        assert slack[:5].any(), tensions[stop : stop + 6]
    final = float(np.linalg.norm(rust["positions"][-1] - md[0][-1], axis=1).max())
    assert final < 0.06 * p["length"], final
    for positions, tensions in ((rust["positions"], rust["tensions"]), md):
        assert tensions[-1].max() < 1.0
        assert np.linalg.norm(positions[-1] - positions[-2], axis=1).max() / DT < 0.02


def test_cable_rollout_checks_its_arguments() -> None:
    """Shapes, finite values, the step, the params (named field) and the laying side."""
    a, b = _straight(1.0)
    with pytest.raises(InvalidInputError, match=r"ends_a has shape \[11, 3\]"):
        _native.cable_rollout(a[:, :3].copy(), b, DT)
    with pytest.raises(InvalidInputError, match="ends_b has 5 rows, ends_a 11"):
        _native.cable_rollout(a, b[:5].copy(), DT)
    bad = a.copy()
    bad[3, 2] = np.nan
    with pytest.raises(InvalidInputError, match=r"ends_a\[3, 2\] \(vx\) = NaN"):
        _native.cable_rollout(bad, b, DT)
    with pytest.raises(InvalidInputError, match="float64"):
        _native.cable_rollout(a.astype(np.float32), b, DT)
    with pytest.raises(InvalidInputError, match="dt = 0"):
        _native.cable_rollout(a, b, 0.0)
    with pytest.raises(ValueError, match=r"cable\.ea"):
        _native.cable_rollout(a, b, DT, {"ea": -1.0})
    with pytest.raises(ValueError, match=r"cable\.nodes"):
        _native.cable_rollout(a, b, DT, {"nodes": 2})
    with pytest.raises(ValueError, match="unknown field `eaa`"):
        _native.cable_rollout(a, b, DT, {"eaa": 1.0})
    rest_a, rest_b = (np.tile(e[0] * [1, 1, 0, 0], (len(e), 1)) for e in (a, b))
    with pytest.raises(InvalidInputError, match="astern"):
        _native.cable_rollout(rest_a, rest_b, DT)
    with pytest.raises(InvalidInputError, match="astern"):
        _native.cable_rollout(a, b, DT, astern=[0.0, 0.0])
    out = _native.cable_rollout(rest_a, rest_b, DT, {"nodes": 5}, astern=[-1.0, 0.0])
    assert out["positions"].shape == (11, 5, 2) and out["tensions"].shape == (11, 2)
    assert out["end_forces"].shape == (11, 2, 2) and out["sound"].dtype == np.bool_
    # Laid astern (negative x), at rest: it stays where it was laid.
    assert out["positions"][0, 2, 0] < -10.0
    assert np.allclose(out["positions"][-1], out["positions"][0])


def _table() -> None:
    """Prints the differences of every motion (the table of docs/design/cable.md)."""
    import tempfile

    cases = {
        "straight tow": (_straight(300.0), slice(1000, None)),
        "steady turn": (_turn(120.0), slice(600, None)),
        "sudden stop, before": (_stop(60.0, 180.0), slice(590, 601)),
        "sudden stop, final": (_stop(60.0, 180.0), slice(-1, None)),
    }
    for name, (tracks, rows) in cases.items():
        for variant, overrides in (("line", LINE), ("body", WITH_BODY)):
            with tempfile.TemporaryDirectory() as tmp:
                start = time.perf_counter()
                rust, md, p = _cross_check(Path(tmp), overrides, tracks)
                wall = time.perf_counter() - start
            dist, rel = _differences(rust, md, rows, p["length"])
            t_md = md[1][rows].mean(axis=0)
            t_rs = rust["tensions"][rows].mean(axis=0)
            signed = (t_rs - t_md) / np.maximum(t_md, 1.0)
            print(
                f"{name:20s} {variant:5s} dist {dist * p['length']:.4f} m ({dist:.1e} L)"
                f"  tension A, B: MoorDyn {t_md[0]:.1f}, {t_md[1]:.1f}"
                f"  Rust {t_rs[0]:.1f}, {t_rs[1]:.1f}"
                f"  ({signed[0]:+.2%}, {signed[1]:+.2%}; max {rel:.1e})  [{wall:.1f} s]"
            )


if __name__ == "__main__":
    _table()
