"""Align test: the batched numpy plant of colavgym._numpy_plant equals the Rust plant.

Contract: driven with the same actuator inputs (jet demands) — and with the same
autopilot commands — from the same states, the numpy implementation and
``colavgym._native.plant_rollout`` (``Usv::step`` of colav-env) agree to 1e-9 relative
over 1 000 physics steps, every state variable at every step. "Relative" is to the
variable's largest magnitude over the run, so quantities that pass through zero (sway,
yaw rate, nozzle angle) are judged on their own scale.
"""

from __future__ import annotations

import dataclasses
import math

import colavgym
import numpy as np
import pytest
from colavgym import _native
from colavgym import _numpy_plant as npl

STEPS = 1000
N = 64
RTOL = 1e-9


def assert_aligned(got: np.ndarray, want: np.ndarray, rtol: float = RTOL) -> None:
    """``got`` and ``want`` ``(T + 1, N, 16)`` agree to ``rtol`` (module docs)."""
    assert got.shape == want.shape
    assert np.isfinite(want).all()
    scale = np.abs(want).max(axis=(0, 1))
    scale = np.where(scale > 0, scale, 1.0)
    err = np.abs(got - want) / scale
    t, i, col = np.unravel_index(int(np.argmax(err)), err.shape)
    assert err.max() <= rtol, (
        f"{npl.STATE_NAMES[col]} of vessel {i} at step {t}: numpy {got[t, i, col]!r}, "
        f"Rust {want[t, i, col]!r} (relative error {err.max():.3g})"
    )


def random_states(rng: np.random.Generator, n: int) -> np.ndarray:
    """Pose, velocity and jets spread over the operating envelope."""
    return np.column_stack(
        [
            rng.uniform(-500.0, 500.0, n),
            rng.uniform(-500.0, 500.0, n),
            rng.uniform(-math.pi, math.pi, n),
            rng.uniform(0.5, 9.0, n),
            rng.uniform(-0.5, 0.5, n),
            rng.uniform(-0.3, 0.3, n),
            rng.uniform(400.0, 2000.0, n),
            rng.uniform(-0.45, 0.45, n),
        ]
    )


def piecewise(
    rng: np.random.Generator, lo: float, hi: float, hold: int = 40
) -> np.ndarray:
    """``(STEPS, N)`` values drawn in [lo, hi] and held for ``hold`` steps."""
    levels = rng.uniform(lo, hi, (STEPS // hold + 1, N))
    return np.repeat(levels, hold, axis=0)[:STEPS]


def test_params_from_the_native_config_are_the_defaults() -> None:
    assert (
        npl.UsvParams.from_config(colavgym.default_config(1)["usv"]) == npl.UsvParams()
    )


def test_jet_demands_match_the_rust_plant_over_1000_steps(
    rng: np.random.Generator,
) -> None:
    # Demands beyond the ranges (RPM 0–3000, nozzle ±1 rad) exercise the range limits,
    # steps between held levels the rate limits, NaN and ±∞ the hold-on-non-finite rule.
    cmds = np.stack([piecewise(rng, 0.0, 3000.0), piecewise(rng, -1.0, 1.0)], axis=-1)
    cmds[100:105, :8, 0] = np.nan
    cmds[200:203, 8:16, 1] = np.inf
    cmds[300:302, 16:24, 0] = -np.inf
    states = random_states(rng, N)
    want = _native.plant_rollout(states, cmds, mode="jets")
    got = npl.rollout(npl.UsvParams(), states, cmds, mode="jets")
    assert want.shape == (STEPS + 1, N, 16)
    assert_aligned(got, want)


def test_autopilot_commands_match_the_rust_plant_over_1000_steps(
    rng: np.random.Generator,
) -> None:
    # Surge references beyond [u_min, u_max], headings beyond ±π (wrapped), and the
    # integral terms switched on (conditional integration while saturated).
    cmds = np.stack([piecewise(rng, -2.0, 12.0), piecewise(rng, -8.0, 8.0)], axis=-1)
    cmds[500:510, :8, 1] = np.nan
    overrides = {"usv": {"autopilot": {"k_iu": 0.05, "k_ir": 0.2}}}
    params = dataclasses.replace(npl.UsvParams(), k_iu=0.05, k_ir=0.2)
    states = random_states(rng, N)
    want = _native.plant_rollout(states, cmds, mode="autopilot", config=overrides)
    got = npl.rollout(params, states, cmds, mode="autopilot")
    assert_aligned(got, want)
    # The integrators ran, and froze for some vessel-steps (saturation).
    assert np.abs(want[-1, :, 14]).max() > 0 and np.abs(want[-1, :, 15]).max() > 0


def test_full_state_rows_carry_the_autopilot_state(rng: np.random.Generator) -> None:
    start = _native.plant_rollout(
        random_states(rng, N),
        np.tile([5.0, 1.0], (N, 1)),
        mode="autopilot",
        steps=37,
        record=False,
    )
    assert start.shape == (N, 16)
    cmds = np.stack([piecewise(rng, 1.0, 8.0), piecewise(rng, -3.0, 3.0)], axis=-1)
    want = _native.plant_rollout(start, cmds, mode="autopilot")
    got = npl.rollout(npl.UsvParams(), start, cmds, mode="autopilot")
    assert_aligned(got, want)
    np.testing.assert_array_equal(want[0], start)


def test_held_commands_equal_repeated_commands(rng: np.random.Generator) -> None:
    states = random_states(rng, 8)
    cmd = np.column_stack([rng.uniform(3, 7, 8), rng.uniform(-3, 3, 8)])
    held = _native.plant_rollout(states, cmd, mode="autopilot", steps=50)
    repeated = _native.plant_rollout(
        states, np.repeat(cmd[None], 50, axis=0), mode="autopilot"
    )
    np.testing.assert_array_equal(held, repeated)
    final = _native.plant_rollout(states, cmd, mode="autopilot", steps=50, record=False)
    np.testing.assert_array_equal(final, held[-1])


def test_trimmed_jets_hold_ten_knots_at_1096_rpm() -> None:
    # The calibration of the withheld jet coefficients (waterjet.rs): at 10 kn, 1096 RPM
    # gives each jet half the Appendix A drag, so the trimmed state is that and holds.
    u = 10.0 * npl.KNOT
    p = npl.UsvParams()
    plant = npl.NumpyPlant.trimmed(p, np.array([[0.0, 0.0, 0.0, u, 0.0, 0.0]]))
    assert plant.state[6, 0] == pytest.approx(1096.0, abs=1e-6)
    for _ in range(200):
        plant.step_jets(plant.state[6].copy(), np.zeros(1), 0.1)
    assert plant.state[3, 0] == pytest.approx(u, rel=1e-9)
    assert plant.state[1, 0] == 0.0 and plant.state[0, 0] == pytest.approx(
        200 * 0.1 * u
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"states": np.zeros((4, 7))}, "states has shape"),
        ({"states": np.zeros((4, 8), np.float32)}, "float64"),
        ({"commands": np.zeros((10, 3, 2))}, "commands has shape"),
        ({"commands": np.zeros((4, 2))}, "steps"),
        ({"mode": "rudder"}, "rudder"),
        ({"config": {"dt": 0.0}}, "dt"),
        ({"config": {"usv": {"autopilot": {"k_pu": -1.0}}}}, "k_pu"),
    ],
)
def test_plant_rollout_names_bad_input(kwargs: dict, message: str) -> None:
    args = {
        "states": np.zeros((4, 8)),
        "commands": np.zeros((10, 4, 2)),
        **kwargs,
    }
    states, commands = args.pop("states"), args.pop("commands")
    with pytest.raises(colavgym.InvalidInputError, match=message):
        _native.plant_rollout(states, commands, **args)


@pytest.mark.parametrize("dt", [0.0, 5e-4, 2.0])
def test_plant_rollout_takes_the_env_config_rule_for_dt(dt: float) -> None:
    """The plant's dt is the config's: out of EnvConfig's range it is the env's error."""
    states, commands = np.zeros((2, 8)), np.zeros((3, 2, 2))
    with pytest.raises(colavgym.ConfigError) as plant:
        _native.plant_rollout(states, commands, config={"dt": dt})
    with pytest.raises(colavgym.ConfigError) as env:
        colavgym.SingleUSVEnv(dt=dt)
    assert str(plant.value) == str(env.value)


def test_config_substeps_is_the_configs() -> None:
    assert _native.config_substeps(_native.default_config(2)) == 10
    assert _native.config_substeps({"dt": 0.05}) == 20
    env = colavgym.FormationEnv(decision_interval=0.5)
    assert _native.config_substeps(env.config) == 5
    with pytest.raises(colavgym.ConfigError, match="dt"):
        _native.config_substeps({"dt": -1.0})
