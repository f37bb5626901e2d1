"""The colavgym plant and autopilot in batched numpy — what a Python user would write.

N independent water-jet USVs (Odin/Frigg of the thesis) stepped together, one numpy
array per state variable, ported line by line from the Rust crate colav-env:

- hull: the 3-DOF model (3.8)–(3.9) with the Appendix A coefficients, integrated by the
  thesis' semi-implicit Euler scheme (3.10) (``env/src/plant/vessel.rs``);
- water jets: range limits (3.11), (3.15), rate limits (3.12), (3.16) with erratum E3,
  the thrust model (3.13)–(3.14) with this project's calibration, the generalised force
  (3.17)–(3.18) with the nozzle sign of erratum E4, and the allocation (4.16)–(4.17)
  (``env/src/plant/waterjet.rs``);
- autopilot: the heading reference model (4.15) with its rate limit, the saturated
  heading controller (4.6)–(4.7) (erratum E15), the surge and yaw-rate reference models
  (4.9)–(4.14) and the feedback-linearising controllers (4.1), (4.4)
  (``env/src/control/*.rs``); the chain of one physics step is ``Usv::step`` of
  ``env/src/plant/usv.rs``.

Two uses: ``tests/python/test_numpy_align.py`` checks it against the Rust plant
(``colavgym._native.plant_rollout``) to 1e-9 relative over 1 000 steps, and
``colavgym throughput`` times it against the native vector env. It needs numpy only.

State layout (``STATE_NAMES``, the columns of ``plant_rollout``): pose and body velocity
``x, y, psi, u, v, r`` [m, rad, m/s, rad/s], jets ``rpm, nozzle`` [RPM, rad], autopilot
references ``psi_d, psi_d_dot, u_d, u_d_dot, r_d, r_d_dot`` and integrators ``int_u,
int_r``. NED: x north, y east, angles clockwise from north.

Floating-point operations are written in the order of the Rust code so that the two agree
to rounding; ``np.fmax``/``np.fmin`` stand for Rust's NaN-ignoring ``f64::max``/``min``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

#: Metres per second in one knot.
KNOT = 1852.0 / 3600.0
PI = math.pi
TAU = 2.0 * math.pi

#: Columns of a state row.
STATE_NAMES = (
    "x",
    "y",
    "psi",
    "u",
    "v",
    "r",
    "rpm",
    "nozzle",
    "psi_d",
    "psi_d_dot",
    "u_d",
    "u_d_dot",
    "r_d",
    "r_d_dot",
    "int_u",
    "int_r",
)


@dataclass(frozen=True)
class UsvParams:
    """Hull (Appendix A), jets and autopilot tuning: the defaults of colav-env.

    Units as in ``EnvConfig.usv``: masses kg, inertia kg m², damping in Fossen's sign
    convention, angles rad, rates per second, speeds m/s.
    """

    # Hull, Appendix A (vessel.rs).
    m: float = 4900.14
    iz: float = 20928.0
    x_u: float = -50.0
    x_uu: float = -143.0
    x_uuu: float = 0.0
    y_v: float = -2000.0
    y_vv: float = -4000.0
    y_vvv: float = 0.0
    y_r: float = 0.0
    n_v: float = 0.0
    n_r: float = 1281.0
    n_rr: float = -100000.44
    n_rrr: float = 0.0
    # Water jets (waterjet.rs).
    rpm_min: float = 400.0
    rpm_max: float = 2000.0
    rpm_rate_max: float = 300.0
    nozzle_max: float = math.radians(27.0)
    nozzle_rate_max: float = math.radians(20.0)
    a: tuple[float, float, float] = (1.0, -0.01, 0.0)
    b: tuple[float, float, float] = (
        0.0,
        200.0 * 0.003161641345465531,
        0.003161641345465531,
    )
    l_x: float = -3.82
    # Autopilot (autopilot.rs).
    k_pu: float = 0.5
    k_pr: float = 1.5
    k_iu: float = 0.0
    k_ir: float = 0.0
    k_f: float = 0.3
    r_fp: float = 0.1
    heading_omega: float = 0.4
    heading_zeta: float = 1.0
    heading_rate_max: float = 0.038
    surge_omega: float = 0.3
    surge_zeta: float = 1.0
    yaw_rate_omega: float = 1.5
    yaw_rate_zeta: float = 1.0
    u_min: float = 0.5
    u_max: float = 9.0

    @classmethod
    def from_config(cls, usv: Mapping[str, Any]) -> UsvParams:
        """From the ``usv`` table of an ``EnvConfig`` dict (``colavgym.default_config()
        ["usv"]`` or ``env.config["usv"]``)."""
        flat: dict[str, Any] = {}
        flat.update(usv.get("vessel", {}))
        jet = dict(usv.get("waterjet", {}))
        jet.pop("l_y", None)  # cancels out of (3.18)
        for k in ("a", "b"):
            if k in jet:
                jet[k] = tuple(float(x) for x in jet[k])
        flat.update(jet)
        ap = dict(usv.get("autopilot", {}))
        for ch in ("heading", "surge", "yaw_rate"):
            ref = ap.pop(f"{ch}_ref", None)
            if ref is not None:
                flat[f"{ch}_omega"] = ref["omega"]
                flat[f"{ch}_zeta"] = ref["zeta"]
        flat.update(ap)
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(flat) - known)
        if unknown:
            raise ValueError(f"UsvParams.from_config: unknown field(s) {unknown}")
        return cls(**flat)


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """``a`` wrapped to (−π, π] (geometry.rs ``wrap_angle``; erratum E7)."""
    w = a - TAU * np.floor((a + PI) / TAU)
    w = np.where(w <= -PI, w + TAU, w)
    return np.where((a > -PI) & (a <= PI), a, w)


# --- hull (3.9)–(3.10) -------------------------------------------------------------


def f_u(p: UsvParams, u: np.ndarray, v: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Surge terms F_u of (3.9a) [m/s²]."""
    return v * r + (p.x_u * u + p.x_uu * np.abs(u) * u + p.x_uuu * u * u * u) / p.m


def f_v(p: UsvParams, u: np.ndarray, v: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Sway terms F_v of (3.9b) [m/s²]."""
    return (
        -u * r
        + (p.y_r * r + p.y_v * v + p.y_vv * np.abs(v) * v + p.y_vvv * v * v * v) / p.m
    )


def f_r(p: UsvParams, v: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Yaw terms F_r of (3.9c) [rad/s²]."""
    return (p.n_v * v + p.n_r * r + p.n_rr * np.abs(r) * r + p.n_rrr * r * r * r) / p.iz


# --- water jets (3.11)–(3.18), (4.16)–(4.17) ----------------------------------------


def speed_factor(p: UsvParams, u: np.ndarray) -> np.ndarray:
    """a₀ + a₁u + a₂u² of (3.13), u in knots."""
    kn = u / KNOT
    return p.a[0] + p.a[1] * kn + p.a[2] * kn * kn


def thrust(p: UsvParams, rpm: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Thrust of one jet T [N], (3.13)–(3.14)."""
    alpha = p.b[0] + p.b[1] * rpm + p.b[2] * rpm * rpm
    return 0.5 * alpha * speed_factor(p, u)


def rpm_for_thrust(p: UsvParams, t: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The shaft speed giving thrust ``t`` per jet at surge ``u``, (4.17)."""
    alpha = 2.0 * t / np.fmax(speed_factor(p, u), 1e-6)
    b0, b1, b2 = p.b
    disc = np.fmax(b1 * b1 - 4.0 * b2 * (b0 - alpha), 0.0)
    return (-b1 + np.sqrt(disc)) / (2.0 * b2)


def allocate(
    p: UsvParams, tau_u: np.ndarray, tau_r: np.ndarray, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Jet demand ``(rpm, nozzle, saturated)`` for surge force τ_u [N] and yaw moment
    τ_r [N m], (4.16) with the sign of erratum E4 and least-squares thrust at the nozzle limit."""
    tau_v = tau_r / p.l_x
    raw = np.arctan2(np.abs(tau_v), tau_u)
    saturated = raw > p.nozzle_max
    mag = np.fmin(raw, p.nozzle_max)
    nozzle = np.where(tau_v == 0.0, 0.0, np.copysign(mag, tau_v))
    held = 0.5 * np.fmax(tau_u * np.cos(nozzle) + tau_v * np.sin(nozzle), 0.0)
    t = np.where(saturated, held, 0.5 * np.hypot(tau_u, tau_v))
    rpm_raw = rpm_for_thrust(p, t, u)
    rpm = np.clip(rpm_raw, p.rpm_min, p.rpm_max)
    saturated = saturated | (rpm != rpm_raw)
    finite = np.isfinite(rpm) & np.isfinite(nozzle)
    return (
        np.where(finite, rpm, p.rpm_min),
        np.where(finite, nozzle, 0.0),
        saturated | ~finite,
    )


# --- reference models (4.9)–(4.15) ----------------------------------------------------


def ref_step(
    omega: float,
    zeta: float,
    x: np.ndarray,
    x_dot: np.ndarray,
    error: np.ndarray,
    h: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One forward-Euler step (4.14) of ẍ = ω²e − 2ζωẋ; returns the new (x, ẋ)."""
    x_ddot = omega * omega * error - 2.0 * zeta * omega * x_dot
    return x + h * x_dot, x_dot + h * x_ddot


class NumpyPlant:
    """``n`` USVs: ``state`` is a ``(16, n)`` float64 array, one row per ``STATE_NAMES``
    entry; :meth:`step_jets` and :meth:`step_autopilot` advance it by one physics step."""

    def __init__(self, params: UsvParams, state: np.ndarray) -> None:
        """``state``: ``(n, 8)`` (pose, velocity, jets; the autopilot starts settled on the
        vessel state) or ``(n, 16)`` rows, as ``plant_rollout`` takes them."""
        s = np.asarray(state, dtype=np.float64)
        if s.ndim != 2 or s.shape[1] not in (8, 16):
            raise ValueError(f"state has shape {s.shape}, expected (n, 8) or (n, 16)")
        self.p = params
        self.state = np.zeros((16, s.shape[0]))
        self.state[: s.shape[1]] = s.T
        if s.shape[1] == 8:
            # AutopilotState::settled: references at the current heading, surge, yaw rate.
            self.state[8] = s[:, 2]
            self.state[10] = s[:, 3]
            self.state[12] = s[:, 5]

    @classmethod
    def trimmed(cls, params: UsvParams, vessels: np.ndarray) -> NumpyPlant:
        """USVs in ``vessels`` (``(n, 6)`` rows ``x, y, psi, u, v, r``) with the jets trimmed
        for a straight course (thrust = drag, nozzle centred): ``Usv::trimmed``."""
        v = np.asarray(vessels, dtype=np.float64)
        u = v[:, 3]
        drag = -params.m * f_u(params, u, np.zeros_like(u), np.zeros_like(u))
        rpm = np.clip(
            rpm_for_thrust(params, 0.5 * np.fmax(drag, 0.0), u),
            params.rpm_min,
            params.rpm_max,
        )
        return cls(params, np.column_stack([v, rpm, np.zeros_like(u)]))

    @property
    def rows(self) -> np.ndarray:
        """The state as ``(n, 16)`` rows (a copy), ``plant_rollout``'s layout."""
        return self.state.T.copy()

    def step_jets(self, rpm_d: np.ndarray, nozzle_d: np.ndarray, dt: float) -> None:
        """One physics step with jet demands [RPM], [rad]; the autopilot is bypassed."""
        self._actuate_and_move(
            np.asarray(rpm_d, dtype=np.float64),
            np.asarray(nozzle_d, dtype=np.float64),
            dt,
        )

    def step_autopilot(self, surge: np.ndarray, heading: np.ndarray, dt: float) -> None:
        """One physics step with autopilot references: surge [m/s], heading [rad]."""
        p, s = self.p, self.state
        psi, u, v, r = s[2], s[3], s[4], s[5]
        # (4.1): feedback-linearising surge and yaw-rate control on the current references.
        u_err = u - s[10]
        r_err = r - s[12]
        tau_u = p.m * (s[11] - f_u(p, u, v, r) - p.k_pu * u_err - p.k_iu * s[14])
        tau_r = p.iz * (s[13] - f_r(p, v, r) - p.k_pr * r_err - p.k_ir * s[15])
        rpm_d, nozzle_d, saturated = allocate(p, tau_u, tau_r, u)
        # (4.4): conditional integration, frozen while the allocation saturates.
        free = ~saturated
        s[14] = np.where(free, s[14] + dt * (u - s[10]), s[14])
        s[15] = np.where(free, s[15] + dt * (r - s[12]), s[15])
        surge = np.asarray(surge, dtype=np.float64)
        heading = np.asarray(heading, dtype=np.float64)
        u_ref = np.where(np.isfinite(surge), np.clip(surge, p.u_min, p.u_max), s[10])
        psi_ref = np.where(np.isfinite(heading), heading, s[8])
        # (4.15): heading reference, wrapped error (erratum E7), then its rate limit.
        psi_d, psi_d_dot = ref_step(
            p.heading_omega, p.heading_zeta, s[8], s[9], wrap_angle(psi_ref - s[8]), dt
        )
        s[8] = wrap_angle(psi_d)
        s[9] = np.clip(psi_d_dot, -p.heading_rate_max, p.heading_rate_max)
        # (4.6)–(4.7) with the sign of erratum E15.
        r_ref = s[9] - np.clip(p.k_f * wrap_angle(psi - s[8]), -p.r_fp, p.r_fp)
        s[10], s[11] = ref_step(
            p.surge_omega, p.surge_zeta, s[10], s[11], u_ref - s[10], dt
        )
        s[12], s[13] = ref_step(
            p.yaw_rate_omega, p.yaw_rate_zeta, s[12], s[13], r_ref - s[12], dt
        )
        self._actuate_and_move(rpm_d, nozzle_d, dt)

    def _actuate_and_move(
        self, rpm_d: np.ndarray, nozzle_d: np.ndarray, dt: float
    ) -> None:
        p, s = self.p, self.state
        # (3.11)–(3.12), (3.15)–(3.16), erratum E3: range, then ±rate·dt towards the demand; a
        # non-finite demand holds the actuator.
        rpm_d = np.clip(rpm_d, p.rpm_min, p.rpm_max)
        noz_d = np.clip(nozzle_d, -p.nozzle_max, p.nozzle_max)
        drpm = p.rpm_rate_max * dt
        dnoz = p.nozzle_rate_max * dt
        rpm = np.clip(s[6] + np.clip(rpm_d - s[6], -drpm, drpm), p.rpm_min, p.rpm_max)
        noz = np.clip(
            s[7] + np.clip(noz_d - s[7], -dnoz, dnoz), -p.nozzle_max, p.nozzle_max
        )
        s[6] = np.where(np.isfinite(rpm_d), rpm, s[6])
        s[7] = np.where(np.isfinite(noz_d), noz, s[7])
        # (3.17)–(3.18): τ = [2T cos δ, 2T sin δ, l_x·2T sin δ].
        u, v, r = s[3], s[4], s[5]
        t2 = 2.0 * thrust(p, s[6], u)
        tau_v = t2 * np.sin(s[7])
        tau_u = t2 * np.cos(s[7])
        tau_r = p.l_x * tau_v
        # (3.10): ν first from the forces at ν[n], then η with ν[n+1] and the old ψ[n].
        du = f_u(p, u, v, r) + tau_u / p.m
        dv = f_v(p, u, v, r) + tau_v / p.m
        dr = f_r(p, v, r) + tau_r / p.iz
        u_new = u + dt * du
        v_new = v + dt * dv
        r_new = r + dt * dr
        sin, cos = np.sin(s[2]), np.cos(s[2])
        s[0] = s[0] + dt * (u_new * cos - v_new * sin)
        s[1] = s[1] + dt * (u_new * sin + v_new * cos)
        s[2] = wrap_angle(s[2] + dt * r_new)
        s[3], s[4], s[5] = u_new, v_new, r_new


def rollout(
    params: UsvParams,
    state: np.ndarray,
    commands: np.ndarray,
    *,
    mode: str = "jets",
    dt: float = 0.1,
) -> np.ndarray:
    """``plant_rollout`` in numpy: ``commands`` ``(T, n, 2)``; returns ``(T + 1, n, 16)``."""
    plant = NumpyPlant(params, state)
    cmds = np.asarray(commands, dtype=np.float64)
    out = np.empty((cmds.shape[0] + 1, plant.state.shape[1], 16))
    out[0] = plant.rows
    step = plant.step_jets if mode == "jets" else plant.step_autopilot
    if mode not in ("jets", "autopilot"):
        raise ValueError(f"mode = {mode!r} (expected 'jets' or 'autopilot')")
    for k, c in enumerate(cmds):
        step(c[:, 0], c[:, 1], dt)
        out[k + 1] = plant.rows
    return out
