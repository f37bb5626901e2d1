"""The native colavgym vector environments (``gymnasium.vector.VectorEnv``).

All ``num_envs`` episodes live in one ``colavgym._native.NativeVecEnv`` and are
stepped in Rust on ``num_threads`` threads with the GIL released. Env ``i`` reset with
``seed`` uses ``seed + i`` and is bit-identical to a single env reset with that seed.

Infos follow Gymnasium 1.x: a dict of arrays with ``_key`` masks. On the step an episode
ends, ``info["metrics"]`` is a dict of ``(num_envs,)`` float64 arrays, one per
statistics column ([`colavgym.stats`][colavgym.stats], ``docs/statistics.md``; coded
columns such as ``collision`` hold their code), each with its ``_name`` mask, and
``info["_metrics"]`` marks the envs whose episode ended. In same-step autoreset mode
they are under ``info["final_info"]`` instead, beside ``info["final_obs"]`` (an object
array of the final observations) with their ``_final_info`` and ``_final_obs`` masks —
exactly what ``SyncVectorEnv`` gives for the same single envs.
"""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from colavgym import _native, _options
from colavgym.render import render_frame

#: gymnasium's modes by their native names (``_native.AUTORESET_MODES``: ``NEXT_STEP`` is
#: ``next_step``, …).
_MODE_NAMES = {
    m: m.name.lower()
    for m in AutoresetMode
    if m.name.lower() in _native.AUTORESET_MODES
}


def _autoreset_mode(mode: Any, owner: str) -> AutoresetMode:
    if isinstance(mode, AutoresetMode):
        return mode
    by_name = {name: m for m, name in _MODE_NAMES.items()}
    if isinstance(mode, str):
        if mode in by_name:
            return by_name[mode]
        try:
            return AutoresetMode(mode)
        except ValueError:
            pass
    raise _native.ConfigError(
        f"{owner}: autoreset_mode = {mode!r} (expected a gymnasium.vector.AutoresetMode or "
        f"one of {', '.join(map(repr, _native.AUTORESET_MODES))})"
    )


class ColavVectorEnv(_options.NativeBacked, gym.vector.VectorEnv):
    """Base class of the native vector envs; use
    [`FormationVectorEnv`][colavgym.vector.FormationVectorEnv] or
    [`SingleUSVVectorEnv`][colavgym.vector.SingleUSVVectorEnv]
    (``gymnasium.make_vec("colavgym/Formation-v0", N)``).

    Takes the keyword arguments of the single env (see
    [`colavgym.env.FormationEnv`][colavgym.env.FormationEnv]) plus ``num_envs`` (1 to
    ``colavgym._native.MAX_NUM_ENVS`` = 2**20), ``num_threads`` (default ``None``: one per
    core, as the CLI; at most ``MAX_NUM_THREADS`` = 256; to leave a core to a learner
    beside the env, pass ``os.cpu_count() - 1`` and set ``torch.set_num_threads(1)``),
    ``autoreset_mode`` (default ``AutoresetMode.NEXT_STEP``) and ``render_indices`` (the
    envs [`render`][colavgym.vector.ColavVectorEnv.render] draws, default ``(0,)``); a
    value out of range is an InvalidInputError raised before
    anything is allocated.

    One env may be used from several threads: its calls are serialized by a lock (they
    take turns; nothing runs in parallel). After ``close()``, ``reset``, ``step`` and the
    rest raise ``colavgym.ColavError``.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 10,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    num_vessels: ClassVar[int] = 2
    env_id: ClassVar[str] = "colavgym env"

    def __init__(
        self,
        num_envs: int = 1,
        *,
        num_threads: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_indices: Sequence[int] = (0,),
        **kwargs: Any,
    ) -> None:
        mode = _autoreset_mode(autoreset_mode, self.env_id)
        num_envs = _options.check_int("num_envs", num_envs)
        num_threads = _options.check_int(
            "num_threads", _options.native_threads(num_threads)
        )
        self._init_kwargs = {
            "num_envs": int(num_envs),
            "num_threads": int(num_threads),
            "autoreset_mode": mode,
            **kwargs,
        }
        self._open_native(
            int(num_envs),
            num_threads=int(num_threads),
            autoreset_mode=_MODE_NAMES[mode],
            kwargs=kwargs,
            arguments=VECTOR_ARGUMENTS,
        )
        self.num_envs = self._native.num_envs
        self.autoreset_mode = mode
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self.single_observation_space = spaces.Box(
            self._native.observation_low,
            self._native.observation_high,
            dtype=np.float32,
        )
        self.single_action_space = spaces.Box(
            -1.0, 1.0, (self._native.action_dim,), dtype=np.float32
        )
        self.observation_space = batch_space(
            self.single_observation_space, self.num_envs
        )
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_indices = render_indices

    @property
    def render_indices(self) -> tuple[int, ...]:
        """The envs [`render`][colavgym.vector.ColavVectorEnv.render] draws, in order
        (default ``(0,)``: env 0 only)."""
        return self._render_indices

    @render_indices.setter
    def render_indices(self, indices: Sequence[int]) -> None:
        if isinstance(indices, (str, bytes)) or not isinstance(
            indices, (Sequence, np.ndarray)
        ):
            raise _native.ConfigError(
                f"{self.env_id}: render_indices = {indices!r} (expected a list of env "
                f"indices in 0..{self.num_envs - 1})"
            )
        out = []
        for i in indices:
            if (
                isinstance(i, bool)
                or not isinstance(i, (int, np.integer))
                or not 0 <= i < self.num_envs
            ):
                raise _native.ConfigError(
                    f"{self.env_id}: render_indices has {i!r} (expected env indices "
                    f"in 0..{self.num_envs - 1})"
                )
            out.append(int(i))
        if not out:
            raise _native.ConfigError(
                f"{self.env_id}: render_indices is empty (expected at least one env index)"
            )
        self._render_indices = tuple(out)
        # Pickling and deepcopy rebuild the env from _init_kwargs: keep the current value.
        self._init_kwargs["render_indices"] = self._render_indices

    @property
    def num_threads(self) -> int:
        """Threads stepping the envs."""
        return self._native.num_threads

    def reset(
        self,
        *,
        seed: int | Sequence[int] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Resets every env, or those of ``options["reset_mask"]`` (a bool array).

        ``seed``: an int (env ``i`` gets ``seed + i``), a list of one seed per env, or
        ``None`` (each env continues its own episode sequence; the first unseeded reset
        draws a base seed from ``np_random``). Other option keys are ignored with one
        warning per key through Gymnasium's logger.
        """
        opts = _options.reset_options(
            options,
            accepted=("reset_mask",),
            owner=self.env_id,
            warned=self._warned_options,
        )
        mask = opts.get("reset_mask")
        if mask is not None:
            _options.check_reset_mask(mask, self.num_envs, "options['reset_mask']")
        base: int | None = None
        seeds: list[int] | None = None
        if seed is None:
            if not self._seeded:
                base = int(self.np_random.integers(0, 2**63))
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            base = _options.check_seed(seed)
            super().reset(seed=base)
        elif isinstance(seed, (Sequence, np.ndarray)) and not isinstance(seed, str):
            if len(seed) != self.num_envs:
                raise _native.InvalidInputError(
                    f"seed list has {len(seed)} entries, expected {self.num_envs} (one per env)"
                )
            seeds = [_options.check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
        else:
            raise _native.InvalidInputError(
                f"seed = {seed!r} (expected None, an int, or a list of {self.num_envs} ints)"
            )
        with self._use("reset") as native:
            obs = native.reset(seed=base, seeds=seeds, mask=mask)
        if mask is None or mask.all():
            self._seeded = True
        return obs, {}

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One agent step of every env; ``actions`` of shape ``(num_envs, A)``, floating.

        Returns observations ``(num_envs, D)`` float32, rewards float32, terminations and
        truncations (bool), and the infos (module docs). Checked before anything steps:
        a wrong shape or dtype or a non-finite action raises InvalidInputError.

        A long step (many envs, a long ``decision_interval``) answers Ctrl-C within
        about 0.1 s: it runs in env ranges and raises ``KeyboardInterrupt`` between two.
        Some envs have then stepped and the others not, so every later step raises
        ColavError ("the batch was interrupted during step") until ``reset()`` (without a
        mask) or ``set_state()``. The ranges change nothing: the step is the same, bit for
        bit, however it is cut.
        """
        acts = _options.as_actions(actions, self.action_space.shape)
        with self._use("step") as native:
            obs, rew, term, trunc, has_final, final_obs, stats = native.step(acts)
        infos: dict[str, Any] = {}
        if stats is not None:
            ended = np.flatnonzero(has_final)
            metrics = _metrics(stats, ended, has_final)
            if self.autoreset_mode == AutoresetMode.SAME_STEP:
                finals = np.full(self.num_envs, None, dtype=object)
                for k, i in enumerate(ended):
                    finals[i] = final_obs[k]
                infos["final_obs"] = finals
                infos["_final_obs"] = has_final.copy()
                infos["final_info"] = {"metrics": metrics, "_metrics": has_final.copy()}
                infos["_final_info"] = has_final.copy()
            else:
                infos["metrics"] = metrics
                infos["_metrics"] = has_final
        return obs, rew, term, trunc, infos

    def reference_action(self) -> np.ndarray:
        """The CAA/NSB reference policy's actions, ``(num_envs, A)`` float32 (zeros for
        envs about to be reset in next-step mode, whose action is ignored)."""
        with self._use("reference_action") as native:
            return native.reference_actions()

    def episode_state(self, index: int) -> dict[str, Any]:
        """Positions, obstacles, path and policy mode of env ``index`` (for plots)."""
        with self._use("episode_state") as native:
            return native.episode_state(index)

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One ``(H, W, 3)`` uint8 top view per env of
        [`render_indices`][colavgym.vector.ColavVectorEnv.render_indices] (default env 0
        only, so that video wrappers calling it every step cost one frame, not
        ``num_envs``) in ``rgb_array`` mode."""
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode (expected 'rgb_array')"
            )
            return None
        w, h = self.render_size
        with self._use("render") as native:
            states = [native.episode_state(i) for i in self._render_indices]
        return tuple(
            render_frame(s, w, h, self.render_span, self.render_overlay) for s in states
        )

    def close_extras(self, **kwargs: Any) -> None:
        """Closes the envs: ``reset``, ``step`` and the rest raise ColavError afterwards."""
        self._close_native()


def _metrics(
    stats: np.ndarray, ended: np.ndarray, mask: np.ndarray
) -> dict[str, np.ndarray]:
    """Per-column arrays over all envs (0 where no episode ended), with ``_name`` masks,
    from the ``stats`` rows of the ``ended`` envs (one row each, in that order)."""
    vals = np.zeros((len(_native.STAT_NAMES), mask.shape[0]))
    vals[:, ended] = stats.T
    out: dict[str, np.ndarray] = {}
    for k, name in enumerate(_native.STAT_NAMES):
        out[name] = vals[k]
        out[f"_{name}"] = mask.copy()
    return out


#: The vector env's keywords besides the single env's (``num_envs``, ``num_threads``,
#: ``autoreset_mode``, ``render_indices``: its constructor's), listed and suggested for a
#: typo by the unknown-keyword TypeError.
VECTOR_ARGUMENTS = tuple(
    name
    for name, p in inspect.signature(ColavVectorEnv.__init__).parameters.items()
    if name != "self" and p.kind is not inspect.Parameter.VAR_KEYWORD
)


class FormationVectorEnv(ColavVectorEnv):
    """``num_envs`` native copies of ``colavgym/Formation-v0`` (see
    [`colavgym.env.FormationEnv`][colavgym.env.FormationEnv] for the spaces, rewards and
    arguments)."""

    num_vessels = 2
    env_id = "colavgym/Formation-v0"


class SingleUSVVectorEnv(ColavVectorEnv):
    """``num_envs`` native copies of ``colavgym/SingleUSV-v0`` (see
    [`colavgym.env.SingleUSVEnv`][colavgym.env.SingleUSVEnv] for the spaces, rewards and
    arguments)."""

    num_vessels = 1
    env_id = "colavgym/SingleUSV-v0"


#: The vector env of each registered id.
VECTOR_ENVS: dict[str, type[ColavVectorEnv]] = {
    FormationVectorEnv.env_id: FormationVectorEnv,
    SingleUSVVectorEnv.env_id: SingleUSVVectorEnv,
}
