"""Keyword arguments of the colavgym environments, shared by the Env and the VectorEnv.

Turns ``action_level=..., scenario=..., suite=..., observed_obstacles=..., reward=...``
and any ``EnvConfig`` field given by name into the arguments of
``colavgym._native.NativeVecEnv``, and checks reset seeds and options. A keyword
that is none of these is a ``TypeError`` (Python's "unexpected keyword argument", which
other libraries probe for) listing the accepted ones; a bad value raises
``colavgym.ConfigError`` or ``colavgym.InvalidInputError`` naming the argument
and what is accepted.
"""

from __future__ import annotations

import contextlib
import difflib
import functools
import os
import threading
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np
from gymnasium import logger as gym_logger

from colavgym import _native
from colavgym._native import ColavError, ConfigError, InvalidInputError


def native_threads(num_threads: int | None) -> int:
    """The thread count the native batches step on for ``num_threads``: ``None`` or 0
    (the default of the vector envs and the CLI) is one per core this process may run
    on (its CPU affinity, else ``os.cpu_count()``), at most ``MAX_NUM_THREADS``; any other
    value is returned as given, for the native batch to check. To leave a core to torch
    beside a busy env, pass ``num_threads=native_threads(None) - 1`` and
    ``torch.set_num_threads(1)``."""
    if num_threads is None or (
        not isinstance(num_threads, bool)
        and isinstance(num_threads, int)
        and num_threads == 0
    ):
        try:
            cores = len(os.sched_getaffinity(0))
        except (AttributeError, OSError):
            cores = os.cpu_count() or 1
        return max(1, min(cores, _native.MAX_NUM_THREADS))
    return num_threads


#: A scenario file, or a list of them.
ScenarioFiles = str | os.PathLike[str] | Sequence[str | os.PathLike[str]]


@dataclass(frozen=True)
class EnvOptions:
    """The keyword arguments every colavgym env takes besides the ``EnvConfig`` fields,
    declared once for the single and the vector env (``colavgym.env.FormationEnv``
    documents them)."""

    action_level: str | None = None
    scenario: ScenarioFiles | None = None
    suite: str | Sequence[str] | Mapping[str, Any] | None = None
    observed_obstacles: int | None = None
    reward: Mapping[str, float] | None = None
    render_mode: str | None = None
    render_size: tuple[int, int] = (400, 400)
    render_span: float | None = None
    render_overlay: bool = True


#: The names of ``EnvOptions``.
ENV_ARGUMENTS = tuple(f.name for f in fields(EnvOptions))

#: Largest seed: seeds are unsigned 64-bit integers.
MAX_SEED = 2**64 - 1


@functools.cache
def config_fields(num_vessels: int) -> tuple[str, ...]:
    """Names of the top-level ``EnvConfig`` fields (from the native default config)."""
    return tuple(sorted(_native.default_config(num_vessels)))


def native_arguments(
    num_vessels: int,
    options: EnvOptions,
    config: Mapping[str, Any],
    owner: str,
    arguments: Sequence[str] = (),
) -> dict[str, Any]:
    """The ``NativeVecEnv`` keyword arguments for an env of ``num_vessels`` vessels.

    ``config`` holds the remaining keyword arguments, each an ``EnvConfig`` field (nested
    dicts allowed); ``owner`` names the env in errors, ``arguments`` the env's own
    keywords besides these (listed, and suggested, by the unknown-keyword TypeError).
    Precedence: defaults, then a scenario file's ``[config]``, then these arguments.
    """
    overrides = _config_overrides(num_vessels, config, owner, arguments)
    overrides.update(_option_overrides(num_vessels, options, owner))
    out: dict[str, Any] = {"num_vessels": num_vessels, "config": overrides}
    if options.scenario is not None and options.suite is not None:
        raise ConfigError(
            f"{owner}: give scenario (files) or suite (sampled encounters), not both"
        )
    if options.scenario is not None:
        out["scenarios"] = _scenario_files(options.scenario, owner)
    else:
        sampler = _sampler(options.suite, owner)
        if sampler is not None:
            out["sampler"] = sampler
    return out


def _config_overrides(
    num_vessels: int,
    config: Mapping[str, Any],
    owner: str,
    arguments: Sequence[str] = (),
) -> dict[str, Any]:
    """The ``EnvConfig`` fields given by name (``None`` values dropped)."""
    known = config_fields(num_vessels)
    overrides: dict[str, Any] = {}
    for key, value in config.items():
        if key not in known:
            accepted = (*arguments, *ENV_ARGUMENTS)
            close = difflib.get_close_matches(str(key), (*accepted, *known), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            # TypeError, worded as Python's own: libraries probe constructors this way
            # (TorchRL retries without `frameskip` on "unexpected keyword argument").
            raise TypeError(
                f"{owner}: __init__() got an unexpected keyword argument {key!r} "
                f"(accepted: {', '.join(accepted)}, or an EnvConfig field: "
                f"{', '.join(known)}){hint}"
            )
        if key == "num_vessels":
            raise ConfigError(
                f"{owner}: num_vessels is fixed by the environment id "
                "(colavgym/Formation-v0 has 2 vessels, colavgym/SingleUSV-v0 has 1)"
            )
        if value is not None:
            overrides[key] = value
    return overrides


def _option_overrides(
    num_vessels: int, options: EnvOptions, owner: str
) -> dict[str, Any]:
    """The config overrides of ``action_level``, ``observed_obstacles`` and ``reward``."""
    overrides: dict[str, Any] = {}
    level, observed, reward = (
        options.action_level,
        options.observed_obstacles,
        options.reward,
    )
    if level is not None:
        if level not in _native.ACTION_LEVELS:
            raise ConfigError(
                f"{owner}: action_level = {level!r} is not a level (expected one "
                f"of {', '.join(repr(a) for a in _native.ACTION_LEVELS)})"
            )
        overrides["action_level"] = level
    if observed is not None:
        if isinstance(observed, bool) or not isinstance(observed, (int, np.integer)):
            raise ConfigError(
                f"{owner}: observed_obstacles = {observed!r} (expected an int "
                f"in 0..={_native.MAX_OBSTACLES})"
            )
        overrides["observed_obstacles"] = int(observed)
    if reward is not None:
        if not isinstance(reward, Mapping):
            raise ConfigError(
                f"{owner}: reward = {reward!r} (expected a dict of reward weights, "
                f"e.g. {{'collision': 100.0}}; names: "
                f"{', '.join(sorted(_native.default_config(num_vessels)['reward']))})"
            )
        overrides["reward"] = dict(reward)
    return overrides


def _scenario_files(scenario: Any, owner: str) -> list[str]:
    if isinstance(scenario, (str, os.PathLike)):
        files = [os.fspath(scenario)]
    elif isinstance(scenario, Sequence) and not isinstance(scenario, bytes):
        files = [os.fspath(f) for f in scenario]
    else:
        raise ConfigError(
            f"{owner}: scenario = {scenario!r} (expected a scenario file path or a list "
            "of them)"
        )
    if not files:
        raise ConfigError(
            f"{owner}: scenario is an empty list (expected at least one file)"
        )
    return files


def _sampler(suite: Any, owner: str) -> dict[str, Any] | None:
    if suite is None or suite == "all":
        return None
    if isinstance(suite, Mapping):
        return dict(suite)
    kinds = [suite] if isinstance(suite, str) else suite
    if not isinstance(kinds, Sequence) or not all(isinstance(k, str) for k in kinds):
        raise ConfigError(
            f"{owner}: suite = {suite!r} (expected 'all', an encounter kind, a list of "
            "them, or a dict of sampler parameters)"
        )
    unknown = [k for k in kinds if k not in _native.ENCOUNTER_KINDS]
    if unknown or not kinds:
        raise ConfigError(
            f"{owner}: suite has unknown encounter kind(s) {unknown or kinds!r} (expected "
            f"'all' or kinds from {', '.join(_native.ENCOUNTER_KINDS)})"
        )
    return {"kinds": list(kinds)}


#: Bounds of ``render_size`` (each side, pixels) and ``render_span`` (metres).
RENDER_SIZE_MIN, RENDER_SIZE_MAX = 16, 4096
RENDER_SPAN_MAX = 1.0e6


def render_size(size: Any, owner: str) -> tuple[int, int]:
    """``(width, height)`` in pixels, each in [16, 4096], or a ConfigError."""
    try:
        w, h = (int(v) for v in size)
    except (TypeError, ValueError, OverflowError):
        w = h = 0
    if not (
        RENDER_SIZE_MIN <= w <= RENDER_SIZE_MAX
        and RENDER_SIZE_MIN <= h <= RENDER_SIZE_MAX
    ):
        raise ConfigError(
            f"{owner}: render_size = {size!r} is out of range (expected (width, height), "
            f"each {RENDER_SIZE_MIN} to {RENDER_SIZE_MAX} px)"
        )
    return w, h


def render_span(span: Any, owner: str) -> float | None:
    """``None`` (fit the scene) or the view's width in metres, finite, in (0, 1e6]; else
    a ConfigError (checked at construction, not first at render time)."""
    if span is None:
        return None
    if isinstance(span, bool) or not isinstance(
        span, (int, float, np.integer, np.floating)
    ):
        raise ConfigError(
            f"{owner}: render_span = {span!r} (expected None or a number of metres in "
            f"(0, {RENDER_SPAN_MAX:g}])"
        )
    value = float(span)
    if not (0.0 < value <= RENDER_SPAN_MAX):
        raise ConfigError(
            f"{owner}: render_span = {span!r} is out of range (expected None or a "
            f"finite number of metres in (0, {RENDER_SPAN_MAX:g}])"
        )
    return value


@dataclass(frozen=True)
class RenderOptions:
    """The checked render keywords of an env: ``mode`` (None or one of the env's render
    modes), ``size`` ``(width, height)`` in pixels, ``span`` (metres across the view, None
    fits the scene) and ``overlay`` (draw the text line)."""

    mode: str | None
    size: tuple[int, int]
    span: float | None
    overlay: bool


def split_options(
    kwargs: Mapping[str, Any],
    owner: str,
    render_modes: Sequence[str],
    defaults: Mapping[str, Any] | None = None,
) -> tuple[EnvOptions, dict[str, Any], RenderOptions]:
    """Splits an env's keyword arguments ``kwargs`` into ``EnvOptions`` and the rest
    (``EnvConfig`` fields, checked later by ``native_arguments``), and checks the
    render options against ``render_modes``; ``defaults`` fills ``EnvOptions`` names
    that are absent or None. ``owner`` names the env in errors. The one keyword split of
    the single, vector and multi-agent envs."""
    known = {k: v for k, v in kwargs.items() if k in ENV_ARGUMENTS}
    config = {k: v for k, v in kwargs.items() if k not in ENV_ARGUMENTS}
    for name, value in (defaults or {}).items():
        if known.get(name) is None:
            known[name] = value
    options = EnvOptions(**known)
    if options.render_mode is not None and options.render_mode not in render_modes:
        raise ConfigError(
            f"{owner}: render_mode = {options.render_mode!r} (expected None or "
            f"{', '.join(repr(m) for m in render_modes)})"
        )
    size = render_size(options.render_size, owner)
    span = render_span(options.render_span, owner)
    if not isinstance(options.render_overlay, (bool, np.bool_)):
        raise ConfigError(
            f"{owner}: render_overlay = {options.render_overlay!r} (expected True or False)"
        )
    render = RenderOptions(
        options.render_mode, size, span, bool(options.render_overlay)
    )
    return options, config, render


def check_seed(seed: Any, what: str = "seed") -> int:
    """``seed`` as an int in [0, 2**64), or an InvalidInputError."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise InvalidInputError(f"{what} = {seed!r} (expected an int in [0, 2**64))")
    value = int(seed)
    if not 0 <= value <= MAX_SEED:
        raise InvalidInputError(
            f"{what} = {value} is out of range (expected [0, 2**64))"
        )
    return value


def check_int(name: str, value: Any) -> int:
    """A count argument (``num_envs``, ``num_threads``) as an int: a bool or a non-integer
    is an InvalidInputError naming it (the native batch checks the range, 2**70 included,
    without an OverflowError)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidInputError(f"{name} = {value!r} (expected an int >= 1)")
    return int(value)


def check_reset_mask(mask: Any, num_envs: int, what: str) -> np.ndarray:
    """A reset mask: a numpy bool array of shape ``(num_envs,)`` selecting at least one
    env, or an InvalidInputError naming ``what`` (the argument as the caller wrote it)."""
    if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_:
        raise InvalidInputError(
            f"{what} must be a numpy bool array of shape ({num_envs},), got "
            f"{type(mask).__name__}"
            + (f" of dtype {mask.dtype}" if isinstance(mask, np.ndarray) else "")
        )
    if mask.shape != (num_envs,):
        raise InvalidInputError(
            f"{what} has shape {mask.shape}, expected ({num_envs},)"
        )
    if not mask.any():
        raise InvalidInputError(f"{what} selects no env (expected at least one True)")
    return mask


def reset_options(
    options: Mapping[str, Any] | None,
    accepted: Sequence[str] = (),
    *,
    owner: str = "colavgym env",
    warned: set[str] | None = None,
) -> dict[str, Any]:
    """The ``reset(options=...)`` keys of ``accepted``; ``options`` that is not a dict is
    an InvalidInputError.

    Other keys are ignored with a warning through Gymnasium's logger, once per key and
    env (``warned`` holds the keys already warned about): API checkers of other libraries
    pass options an env does not know, which Gymnasium's own envs ignore too.
    """
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise InvalidInputError(f"options = {options!r} (expected a dict or None)")
    unknown = sorted(repr(k) for k in options if k not in accepted)
    if warned is not None:
        unknown = [k for k in unknown if k not in warned]
        warned.update(unknown)
    if unknown:
        expected = ", ".join(repr(a) for a in accepted) if accepted else "none"
        # As an argument, not the format: a key may hold a '%'.
        gym_logger.warn(
            "%s",
            f"{owner}: reset option(s) {', '.join(unknown)} ignored (accepted: {expected})",
            stacklevel=3,
        )
    return {k: v for k, v in options.items() if k in accepted}


def as_actions(
    actions: Any, shape: tuple[int, ...], what: str = "actions"
) -> np.ndarray:
    """``actions`` as a C-contiguous float32 array of ``shape``.

    Floating inputs of any precision are converted; integer, bool, complex and object
    arrays are an InvalidInputError, as is a wrong shape. NaN and infinity are rejected
    by the native step, which names the env and the component.
    """
    if isinstance(actions, np.ndarray):
        arr = actions
    else:
        try:
            arr = np.asarray(actions)
        except ValueError as e:  # ragged nested lists
            raise InvalidInputError(
                f"{what} is not an array of shape {shape} ({type(actions).__name__} "
                f"that numpy cannot make an array of: {e})"
            ) from None
    if arr.dtype.kind != "f":
        raise InvalidInputError(
            f"{what} has dtype {arr.dtype}, expected float32 (or another floating type) "
            f"of shape {shape}"
        )
    if arr.shape != shape:
        raise InvalidInputError(f"{what} has shape {arr.shape}, expected {shape}")
    if arr.dtype != np.float32:
        # Before the cast, which would turn 1e300 into inf: name the value as given.
        big = np.isfinite(arr) & (np.abs(arr) > np.finfo(np.float32).max)
        if big.any():
            idx = tuple(int(i) for i in np.argwhere(big)[0])
            raise InvalidInputError(
                f"{what}{list(idx)} is {arr[idx].item()!r}, beyond float32 (expected a "
                "finite number in [-1, 1])"
            )
    return np.ascontiguousarray(arr, dtype=np.float32)


class NativeViews:
    """The read-only properties of every env over a native batch (``_native``: a
    ``NativeVecEnv`` or a ``NativeMultiAgentVecEnv``, whose common base has them): the single,
    vector and multi-agent envs."""

    _native: Any

    @property
    def observation_names(self) -> list[str]:
        """Name of each observation entry (of an agent's, in the multi-agent envs)."""
        return self._native.observation_names

    @property
    def action_level(self) -> str:
        """``"guidance"``, ``"vessel"`` or ``"actuator"`` (only the last two in the
        multi-agent envs)."""
        return self._native.action_level

    @property
    def config(self) -> dict[str, Any]:
        """The full ``EnvConfig`` in use, as a nested dict."""
        return self._native.config()


class NativeBacked(NativeViews):
    """The native-backed base of the single and the vector env: both are a
    ``NativeVecEnv`` in ``self._native``, opened by ``_open_native`` from the one
    keyword set (``EnvOptions`` and the ``EnvConfig`` fields); their shared
    read-only properties; and their use of it.

    Thread safety: calls into the native env (``reset``, ``step``, ``reference_action``,
    ``episode_state``, ``render``) are serialized by a per-env lock, so two threads
    using one env take turns instead of failing inside pyo3. After ``close()`` they
    raise ``colavgym.ColavError``.
    """

    #: The constructor's keyword arguments (``type(self)(**_init_kwargs)`` rebuilds it).
    _init_kwargs: dict[str, Any]
    env_id: str
    num_vessels: ClassVar[int]
    metadata: ClassVar[dict[str, Any]]
    _closed: bool = False

    def _open_native(
        self,
        num_envs: int,
        *,
        num_threads: int,
        autoreset_mode: str,
        kwargs: Mapping[str, Any],
        arguments: Sequence[str] = (),
    ) -> None:
        """Checks the keyword arguments ``kwargs`` (names of ``EnvOptions``, the
        rest ``EnvConfig`` fields) and opens the native env of ``num_envs`` envs; sets
        the render options. ``arguments``: the env's own keywords, for the message of an
        unknown one."""
        options, config, render = split_options(
            kwargs, self.env_id, self.metadata["render_modes"]
        )
        args = native_arguments(
            self.num_vessels, options, config, self.env_id, arguments
        )
        self._native = _native.NativeVecEnv(
            num_envs, num_threads=num_threads, autoreset_mode=autoreset_mode, **args
        )
        self._lock = threading.Lock()
        self._closed = False
        self._seeded = False
        self._warned_options: set[str] = set()
        self.render_mode = render.mode
        self.render_size = render.size
        self.render_span = render.span
        self.render_overlay = render.overlay

    @contextlib.contextmanager
    def _use(self, what: str) -> Iterator[Any]:
        """The native env, locked, for the call ``what``; a ColavError once closed."""
        if self._closed:
            raise ColavError(
                f"{self.env_id}: {what}() after close() (the env is closed; make a new one)"
            )
        with self._lock:
            yield self._native

    def get_state(self) -> bytes:
        """The env's whole state as bytes: every episode, its reference policy, the
        episode sequence and the last step's outputs. Versioned, and tied to this env's
        set-up (config, scenarios, autoreset mode, number of envs).

        ``set_state`` on an env made with the same arguments restores it, after which
        the two continue bit-identically; ``pickle``, ``copy.deepcopy`` and ``ray.put``
        work through these two (the env is rebuilt from its constructor arguments, then
        its state restored).
        """
        with self._use("get_state") as native:
            return bytes(native.get_state())

    def set_state(self, state: bytes) -> None:
        """Restores a state from ``get_state`` (see there). Bytes of another set-up,
        of another format version or no state at all raise
        ``colavgym.InvalidInputError`` and leave the env unchanged."""
        state = state_bytes(state, self.env_id)
        with self._use("set_state") as native:
            native.set_state(state)
        # The restored episodes carry their own episode sequence.
        self._seeded = True

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickling: rebuilt from the constructor arguments, then ``set_state``."""
        return (_restore, (type(self), self._init_kwargs, self.get_state()))

    def _close_native(self) -> None:
        """Marks the env closed and releases the native envs and buffers."""
        self._closed = True
        native = getattr(self, "_native", None)
        if native is not None:
            native.close()


def state_bytes(state: Any, owner: str) -> bytes:
    """The bytes of a ``set_state`` argument, or an InvalidInputError naming ``owner``."""
    if not isinstance(state, (bytes, bytearray, memoryview)):
        raise InvalidInputError(
            f"{owner}: set_state({type(state).__name__}) (expected the bytes of get_state())"
        )
    return bytes(state)


def _restore(
    cls: type[Any],
    kwargs: dict[str, Any],
    state: bytes,
    attrs: Mapping[str, Any] | None = None,
) -> Any:
    """Unpickles an env of ``cls``: rebuilt from ``kwargs``, then its saved state, then
    the Python-side attributes ``attrs`` (the multi-agent env's live agents)."""
    env = cls(**kwargs)
    env.set_state(state)
    for name, value in (attrs or {}).items():
        setattr(env, name, value)
    return env
