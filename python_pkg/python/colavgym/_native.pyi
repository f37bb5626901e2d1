"""Type stub of the private native module ``colavgym._native`` (pyo3, python_pkg/src).

Checked against the module by tests/python/test_stub.py: every public name here exists
there and vice versa.
"""

import os
from collections.abc import Sequence
from typing import Any, Final, Self, final

import numpy as np
import numpy.typing as npt
from typing_extensions import disjoint_base

__version__: Final[str]
#: Column names of the statistics rows returned by ``NativeVecEnv.step`` (the names of
#: ``stat_columns()``).
STAT_NAMES: Final[tuple[str, ...]]
#: ``("guidance", "vessel", "actuator")``.
ACTION_LEVELS: Final[tuple[str, ...]]
#: ``("next_step", "same_step", "disabled")``: the ``autoreset_mode`` names.
AUTORESET_MODES: Final[tuple[str, ...]]
#: Encounter kinds of the sampler (``static``, ``head_on``, …, ``traffic``), by code (the
#: ``sampled_kind`` statistic; −1 there means a fixed scenario file).
ENCOUNTER_KINDS: Final[tuple[str, ...]]
#: Most obstacles in an episode.
MAX_OBSTACLES: Final[int]
#: Largest num_envs of a NativeVecEnv (2**20).
MAX_NUM_ENVS: Final[int]
#: Largest num_threads of a NativeVecEnv (256).
MAX_NUM_THREADS: Final[int]
#: Keys of each dict ``NativeVecEnv.avoidability`` returns, in order: ``seed``,
#: ``avoidable``, ``best_clearance`` [m], ``best``, ``tried``, ``avoided``,
#: ``reference_collided``, ``reference_clearance`` [m], ``dca_entry_time`` [s].
AVOIDABILITY_KEYS: Final[tuple[str, ...]]
#: COLREGs situations (``none``, ``static``, ``head_on``, …), by code (the ``situation``
#: statistic); the sampler's single kinds are these situations but ``none``.
SITUATIONS: Final[tuple[str, ...]]
#: Collision kinds by code (the ``collision`` statistic): ``none``, ``hull``, ``sweep``,
#: ``inter_vessel``.
COLLISION_KINDS: Final[tuple[str, ...]]
#: The leading columns of a trajectory row (``NativeRun.columns()``), before the obstacles.
TRAJECTORY_COLUMNS: Final[tuple[str, ...]]
#: The agents of the multi-agent env, in vessel order: ``("odin", "frigg")``.
AGENTS: Final[tuple[str, ...]]

class ColavError(Exception):
    """Base class of every error colavgym raises."""

class InvalidInputError(ColavError, ValueError):
    """An invalid value passed at run time (actions, seeds, reset mask, arguments)."""

class ConfigError(InvalidInputError):
    """An invalid configuration, scenario file or sampler parameter."""

@disjoint_base
class _NativeBatch:
    """The base of ``NativeVecEnv`` and ``NativeMultiAgentVecEnv`` (no constructor of its
    own): what both have. Shapes of a ``NativeMultiAgentVecEnv`` have an agent axis of 2
    after the env axis."""

    def reset(
        self,
        seed: int | None = None,
        seeds: list[int] | None = None,
        mask: npt.NDArray[np.bool_] | None = None,
    ) -> npt.NDArray[np.float32]: ...
    def reference_actions(self) -> npt.NDArray[np.float32]: ...
    # Tests only: steps and resets in pieces of `envs` envs (None: paced by the work).
    def _set_piece_envs(self, envs: int | None) -> None: ...
    def episode_state(self, index: int) -> dict[str, Any]: ...
    def config(self) -> dict[str, Any]: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def action_level(self) -> str: ...
    @property
    def num_threads(self) -> int: ...
    @property
    def autoreset_mode(self) -> str: ...
    @property
    def observation_low(self) -> npt.NDArray[np.float32]: ...
    @property
    def observation_high(self) -> npt.NDArray[np.float32]: ...
    @property
    def observation_names(self) -> list[str]: ...
    @property
    def seeds(self) -> list[int]: ...
    def get_state(self) -> bytes: ...
    def set_state(self, state: bytes) -> None: ...
    def close(self) -> None: ...
    @property
    def closed(self) -> bool: ...

@final
class NativeVecEnv(_NativeBatch):
    """``num_envs`` episodes stepped in parallel in Rust, with the reference policy."""

    def __new__(
        cls,
        num_envs: int,
        *,
        num_vessels: int = 2,
        config: str | dict[str, Any] | None = None,
        sampler: str | dict[str, Any] | None = None,
        scenarios: list[str | os.PathLike[str]] | None = None,
        num_threads: int | None = None,
        autoreset_mode: str = "next_step",
    ) -> Self: ...
    def step(
        self, actions: npt.NDArray[np.float32]
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float32],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.float32] | None,
        npt.NDArray[np.float64] | None,
    ]: ...
    def _time_rust_steps(
        self, actions: npt.NDArray[np.float32], steps: int
    ) -> float: ...
    # Avoidability of the encounters of `seeds` (first episode of an env seeded so): the
    # reference run and every manoeuvre of `grid` (dict or TOML text over
    # default_avoidability_grid()) through the real episode, on the env's threads, GIL
    # released. One dict per seed (AVOIDABILITY_KEYS); `best` is None or a dict `start`
    # ("encounter_start"/"dca_entry"), `course_offset_deg` [deg], `speed_factor` [· U_d],
    # `hold_s` [s]. ConfigError naming avoidability.<field> for a bad grid,
    # InvalidInputError for bad seeds.
    def avoidability(
        self,
        seeds: Sequence[int],
        grid: str | dict[str, Any] | None = None,
    ) -> list[dict[str, Any]]: ...
    def config_toml(self) -> str: ...
    @property
    def observation_dim(self) -> int: ...
    @property
    def action_dim(self) -> int: ...
    @property
    def num_vessels(self) -> int: ...
    @property
    def stat_names(self) -> list[str]: ...

@final
class NativeMultiAgentVecEnv(_NativeBatch):
    """``num_envs`` formations × 2 agents stepped in parallel in Rust (multi-agent)."""

    def __new__(
        cls,
        num_envs: int,
        *,
        config: str | dict[str, Any] | None = None,
        sampler: str | dict[str, Any] | None = None,
        scenarios: list[str | os.PathLike[str]] | None = None,
        num_threads: int | None = None,
        autoreset_mode: str = "next_step",
    ) -> Self: ...
    def step(
        self, actions: npt.NDArray[np.float32]
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float32],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.float32] | None,
        npt.NDArray[np.float64] | None,
        npt.NDArray[np.float64] | None,
    ]: ...
    def states(self) -> npt.NDArray[np.float32]: ...
    @property
    def agent_observation_dim(self) -> int: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def agent_action_dim(self) -> int: ...
    @property
    def state_low(self) -> npt.NDArray[np.float32]: ...
    @property
    def state_high(self) -> npt.NDArray[np.float32]: ...
    @property
    def state_names(self) -> list[str]: ...

@final
class NativeRun:
    """One scenario file run step by step, recording every physics step (the CLI's ``run``;
    :func:`reproduction` records its runs with the same recorder and row schema).

    The reference policy's mode machine advances only in :meth:`reference_action`: call it
    once per agent step, whichever policy acts, for the ``mode`` column to be its mode.
    """

    def __new__(
        cls,
        scenario: str | os.PathLike[str],
        *,
        action_level: str | None = None,
        seed: int = 0,
        config: str | dict[str, Any] | None = None,
    ) -> Self: ...
    def observe(self) -> npt.NDArray[np.float32]: ...
    def reference_action(self) -> npt.NDArray[np.float32]: ...
    def step(
        self, action: npt.NDArray[np.float32]
    ) -> tuple[float, bool, bool, npt.NDArray[np.float64]]: ...
    def metrics(self) -> dict[str, Any]: ...
    def columns(self) -> list[str]: ...
    def config(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def waypoints(self) -> npt.NDArray[np.float64]: ...
    @property
    def obstacle_radii(self) -> list[float]: ...
    @property
    def d_ca(self) -> float: ...
    @property
    def vessel_radius(self) -> float: ...
    @property
    def num_vessels(self) -> int: ...
    @property
    def num_obstacles(self) -> int: ...
    @property
    def observation_dim(self) -> int: ...
    @property
    def action_dim(self) -> int: ...
    @property
    def action_level(self) -> str: ...
    @property
    def dt(self) -> float: ...
    @property
    def substeps(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def mode(self) -> int: ...
    @property
    def mode_name(self) -> str: ...
    @property
    def done(self) -> bool: ...

def reproduction(
    scenario_dir: str | os.PathLike[str] | None = None,
) -> tuple[str, list[dict[str, Any]]]:
    """The thesis reproduction set (or the scenario files of ``scenario_dir``), each
    scenario run once per rule set: ``(document, results)``, the Markdown of
    docs/reproduction.md and one dict per scenario with the table's columns, the
    per-decision ``samples``, and of the run with our reference policy its
    ``trajectory`` (the fields of :class:`colavgym.cli.plots.Trajectory`, one row per physics
    step as :meth:`NativeRun.step` returns them) and its ``metrics`` (as
    :meth:`NativeRun.metrics`)."""

def builtin_scenarios() -> list[tuple[str, str]]: ...
def builtin_scenario_text(name: str) -> str: ...
def default_config(num_vessels: int = 2) -> dict[str, Any]: ...
def default_sampler() -> dict[str, Any]: ...

# The columns of the statistics rows, in order: dicts `name`, `unit`, `meaning` (the one
# table of colav_vec_env::stats; docs/statistics.md is generated from it).
def stat_columns() -> list[dict[str, str]]: ...

# The default grid: course_offsets_deg [deg], speed_factors [· U_d], hold_times_s [s],
# starts, min_clearance_m [m] (colav_baselines::avoidability documents it).
def default_avoidability_grid() -> dict[str, Any]: ...
def load_scenario(path: str | os.PathLike[str]) -> dict[str, Any]: ...

# `config` (overrides or a whole config, over the defaults) with the COLREGs evaluator's
# judgement thresholds (ranges, times, angles, speeds: EvaluatorParams::scaled) scaled by
# `factor` > 0; the whole config as a nested dict.
def scaled_evaluator_config(
    config: str | dict[str, Any] | None, factor: float
) -> dict[str, Any]: ...

# The encounter kind the sampler draws for episode `episode` of an env seeded `seed`.
def _sample_kind(
    seed: int,
    episode: int = 0,
    sampler: str | dict[str, Any] | None = None,
    num_vessels: int = 2,
) -> str: ...

# Steps N USVs (hull, jets, and in mode="autopilot" the autopilot) from `states`, (N, 8)
# or (N, 16): x, y, psi, u, v, r, rpm, nozzle, then psi_d, psi_d_dot, u_d, u_d_dot, r_d,
# r_d_dot, int_u, int_r; with `commands`, (T, N, 2) or (N, 2) held for `steps`: jet
# demands [rpm, nozzle] or autopilot references [surge, heading]. Returns (T + 1, N, 16),
# or the final (N, 16) when not `record`. The step dt and the plant are those of
# `config` (EnvConfig overrides, validated as an env's). Single-threaded (the numpy align test).
def plant_rollout(
    states: npt.NDArray[np.float64],
    commands: npt.NDArray[np.float64],
    *,
    mode: str = "jets",
    steps: int | None = None,
    record: bool = True,
    config: str | dict[str, Any] | None = None,
) -> npt.NDArray[np.float64]: ...

# Physics steps per agent step (decision_interval / dt) of a config: a full config dict
# (an env's `config`) or overrides of the defaults, validated as an env's.
def config_substeps(config: str | dict[str, Any]) -> int: ...

# Steps the towed cable with its ends on the tracks `ends_a` (node 0) and `ends_b` (node
# N-1), (T, 4) float64 rows x, y, vx, vy at times k*dt; laid at row 0 on an arc bulging
# towards `astern` (default: against the ends' mean initial velocity). `params`:
# CableParams fields over the defaults. Returns positions, velocities (T, N, 2), tensions
# (T, 2), end_forces (T, 2, 2), max_tension (T,), sound (T,) (the MoorDyn cross-check).
def cable_rollout(
    ends_a: npt.NDArray[np.float64],
    ends_b: npt.NDArray[np.float64],
    dt: float = 0.1,
    params: str | dict[str, Any] | None = None,
    *,
    astern: Sequence[float] | None = None,
) -> dict[str, npt.NDArray[Any]]: ...
def _panic(message: str) -> None: ...

# The observation's field table, one dict per field: group ("header", "vessel",
# "obstacle"), name (with "{i}"/"{k}" for the block index), unit, scale, low, high,
# meaning, offset (index in block 0), stride (entries per block; 0 for the header).
def observation_fields() -> list[dict[str, Any]]: ...

# The per-vessel (multi-agent) observation's field table, the same keys; group "own",
# "partner" or "obstacle".
def agent_observation_fields() -> list[dict[str, Any]]: ...

# The action's component table of an action level, one dict per component: name (with
# "{i}" for the vessel index), meaning, unit, range (physical value at -1, 0, +1 in terms
# of the config keys), values (those under the default config and desired speed u_d),
# offset (index in block 0), stride (components per vessel block; 0 for guidance).
def action_fields(
    level: str, num_vessels: int = 2, u_d: float = 5.0
) -> list[dict[str, Any]]: ...

# The reward table, one dict per RewardWeights field in field order: name, when
# ("physics_step", "terminal", "scale"), sign (+1, -1, 0), formula, unit, meaning, default.
def reward_params(num_vessels: int = 2) -> list[dict[str, Any]]: ...
