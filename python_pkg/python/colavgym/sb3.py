"""Stable-Baselines3 adapters of the colavgym vector envs.

- [`SB3VecEnv`][colavgym.sb3.SB3VecEnv]: an SB3 ``VecEnv`` over a Gymnasium vector env
  in same-step autoreset mode — the native
  [`colavgym.vector.ColavVectorEnv`][colavgym.vector.ColavVectorEnv] by default
  ([`SB3VecEnv.make`][colavgym.sb3.SB3VecEnv.make]). An episode that ends is reset
  inside that same native step (no per-env Python reset): ``step_wait`` returns the
  reset observation, ``dones`` true, and in that env's info ``terminal_observation``
  (the final observation, which SB3 bootstraps truncated episodes from),
  ``TimeLimit.truncated``, ``episode`` (``r`` return, ``l`` length, ``t`` seconds since
  the adapter was made — what SB3's ``Monitor`` adds, so ``rollout/ep_rew_mean`` is
  logged without a ``VecMonitor``) and ``metrics`` (the episode statistics by
  ``STAT_NAMES``).
- [`ResidualVectorEnv`][colavgym.sb3.ResidualVectorEnv]: a Gymnasium vector-env wrapper
  whose action is a residual on the reference (CAA/NSB) policy,
  ``action = clip(reference + scale·residual, -1, 1)``; with ``observe_reference`` the
  observation also carries the reference action the residual will be added to. It works
  over any vector env whose envs have ``reference_action()`` (the native one, or
  ``SyncVectorEnv`` of the single envs).
- [`ResidualPolicy`][colavgym.sb3.ResidualPolicy]: the same residual at inference, as a
  ``colavgym bench`` ``MODULE:CALLABLE`` policy ``policy(obs, reference)``.

SB3 is imported only if installed: without it [`SB3VecEnv`][colavgym.sb3.SB3VecEnv] is
still a complete VecEnv (the protocol, not SB3's class), for tests and for other
SB3-style learners. ``pip install 'colavgym[train]'`` installs SB3.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorWrapper
from gymnasium.vector.utils import batch_space

try:  # SB3 is optional: the adapter subclasses its VecEnv only where it is installed.
    from stable_baselines3.common.vec_env import VecEnv as _VecEnvBase

    HAVE_SB3 = True
except ImportError:  # pragma: no cover - exercised where SB3 is missing
    _VecEnvBase = object  # type: ignore[assignment,misc]
    HAVE_SB3 = False

__all__ = [
    "HAVE_SB3",
    "ResidualPolicy",
    "ResidualVectorEnv",
    "SB3VecEnv",
    "residual_action",
]


def residual_action(
    reference: np.ndarray, residual: np.ndarray, scale: float = 1.0
) -> np.ndarray:
    """``clip(reference + scale·residual, -1, 1)`` as float32."""
    act = np.asarray(reference, dtype=np.float32) + np.float32(scale) * np.asarray(
        residual, dtype=np.float32
    )
    return np.clip(act, -1.0, 1.0)


def _reference_of(env: Any) -> Callable[[], np.ndarray]:
    """The batched ``reference_action()`` of ``env`` or of what it wraps."""
    e = env
    while e is not None:
        fn = getattr(e, "reference_action", None)
        if callable(fn):
            return lambda: np.asarray(fn(), dtype=np.float32)
        call = getattr(e, "call", None)
        if callable(call):
            return lambda: np.stack(call("reference_action")).astype(np.float32)
        e = getattr(e, "env", None)
    raise TypeError(
        f"{type(env).__name__} has no reference_action(): expected a colavgym vector "
        "env, a wrapper of one, or a SyncVectorEnv/AsyncVectorEnv of colavgym envs"
    )


class ResidualVectorEnv(VectorWrapper):
    """Residual actions on the reference policy (module docs).

    ``scale``: how far the residual may move the action (1: anywhere in [-1, 1]);
    ``observe_reference``: append the reference action (``A`` entries in [-1, 1]) to the
    observation. The reference is computed once per step, for the state the returned
    observation shows, and is the one the next action is added to. A final observation
    (``info["final_obs"]``, same-step autoreset) gets zeros for its reference part: no
    reference is computed for a state that is not stepped from.
    """

    def __init__(
        self,
        env: gym.vector.VectorEnv,
        scale: float = 1.0,
        observe_reference: bool = False,
    ):
        super().__init__(env)
        if not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"scale = {scale!r} (expected a positive number)")
        self.scale = float(scale)
        self.observe_reference = bool(observe_reference)
        self._reference_fn = _reference_of(env)
        self._reference: np.ndarray | None = None
        act = env.single_action_space
        if self.observe_reference:
            obs = env.single_observation_space
            if not isinstance(obs, spaces.Box) or len(obs.shape) != 1:
                raise TypeError("observe_reference needs a flat Box observation space")
            a = int(np.prod(act.shape))
            self.single_observation_space = spaces.Box(
                np.concatenate([obs.low, -np.ones(a, np.float32)]),
                np.concatenate([obs.high, np.ones(a, np.float32)]),
                dtype=np.float32,
            )
            self.observation_space = batch_space(
                self.single_observation_space, self.num_envs
            )

    @property
    def reference(self) -> np.ndarray:
        """The reference actions the next step's residual is added to, ``(N, A)``."""
        if self._reference is None:
            raise RuntimeError("call reset() before step()")
        return self._reference

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        self._reference = self._reference_fn()
        if not self.observe_reference:
            return obs
        return np.concatenate([obs, self._reference], axis=1).astype(np.float32)

    def reset(
        self, *, seed: Any = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        return self._observe(obs), info

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        act = residual_action(self.reference, actions, self.scale)
        obs, rew, term, trunc, info = self.env.step(act)
        if self.observe_reference and "final_obs" in info:
            a = self._reference.shape[1] if self._reference is not None else 0
            finals = info["final_obs"].copy()
            for i in np.flatnonzero(info["_final_obs"]):
                finals[i] = np.concatenate([finals[i], np.zeros(a, np.float32)])
            info = {**info, "final_obs": finals}
        return self._observe(obs), rew, term, trunc, info


def _unbatch(info: Mapping[str, Any], i: int) -> dict[str, Any]:
    """Env ``i``'s entries of a Gymnasium vector info dict (``_key`` masks honoured)."""
    out: dict[str, Any] = {}
    for k, v in info.items():
        if k.startswith("_"):
            continue
        mask = info.get(f"_{k}")
        if mask is not None and not mask[i]:
            continue
        if isinstance(v, Mapping):
            out[k] = _unbatch(v, i)
        elif isinstance(v, np.ndarray) and v.ndim >= 1:
            x = v[i]
            out[k] = x.item() if isinstance(x, np.generic) else x
        else:
            out[k] = v
    return out


class SB3VecEnv(_VecEnvBase):  # type: ignore[misc,valid-type]
    """An SB3 ``VecEnv`` over a Gymnasium vector env in same-step autoreset mode (module
    docs). Build it with [`make`][colavgym.sb3.SB3VecEnv.make] for the native env, or
    pass any such vector env."""

    def __init__(self, env: gym.vector.VectorEnv):
        mode = getattr(env, "metadata", {}).get("autoreset_mode")
        if mode not in (AutoresetMode.SAME_STEP, "same_step"):
            raise ValueError(
                f"SB3VecEnv needs a vector env with autoreset_mode=SAME_STEP (SB3 expects "
                f"the reset observation on the ending step), got {mode!r}: make it with "
                "autoreset_mode='same_step' or use SB3VecEnv.make(...)"
            )
        self.env = env
        self._actions: np.ndarray | None = None
        self._t0 = time.perf_counter()
        n = env.num_envs
        if HAVE_SB3:
            super().__init__(n, env.single_observation_space, env.single_action_space)
        else:
            self.num_envs = n
            self.observation_space = env.single_observation_space
            self.action_space = env.single_action_space
            self.reset_infos: list[dict[str, Any]] = [{} for _ in range(n)]
            self._seeds: list[int | None] = [None] * n
            self._options: list[dict[str, Any]] = [{} for _ in range(n)]
            self.render_mode = getattr(env, "render_mode", None)
            self.metadata = {"render_modes": ["rgb_array"] if self.render_mode else []}

    @classmethod
    def make(
        cls,
        env_id: str = "colavgym/Formation-v0",
        num_envs: int = 64,
        *,
        residual: bool = False,
        scale: float = 1.0,
        observe_reference: bool = False,
        **kwargs: Any,
    ) -> SB3VecEnv:
        """The native vector env of ``env_id`` (keyword arguments as for
        ``gymnasium.make_vec``), in same-step mode, optionally residual."""
        env = gym.make_vec(
            env_id, num_envs=num_envs, autoreset_mode="same_step", **kwargs
        )
        if residual:
            env = ResidualVectorEnv(
                env, scale=scale, observe_reference=observe_reference
            )
        return cls(env)

    # -- the VecEnv protocol --------------------------------------------------------

    def reset(self) -> np.ndarray:
        seeds, options = self._seeds, self._options
        seed: Any = None
        if all(s is not None for s in seeds):
            base = seeds[0]
            seed = (
                base if all(s == base + i for i, s in enumerate(seeds)) else list(seeds)
            )
        opts = options[0] if options and options[0] else None
        obs, info = self.env.reset(seed=seed, options=opts)
        self.reset_infos = [_unbatch(info, i) for i in range(self.num_envs)]
        self._seeds = [None] * self.num_envs
        self._options = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(
        self,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        actions, self._actions = self._actions, None
        obs, rew, term, trunc, info = self.env.step(actions)
        dones = np.logical_or(term, trunc)
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        rest = {
            k: v
            for k, v in info.items()
            if k not in ("final_obs", "_final_obs", "final_info", "_final_info")
        }
        if rest:
            infos = [_unbatch(rest, i) for i in range(self.num_envs)]
        if "final_obs" in info:
            final_info = info.get("final_info", {})
            now = round(time.perf_counter() - self._t0, 6)
            for i in np.flatnonzero(info["_final_obs"]):
                d = infos[i]
                d.update(_unbatch(final_info, int(i)))
                d["terminal_observation"] = info["final_obs"][i]
                d["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
                m = d.get("metrics")
                if isinstance(m, Mapping) and "return" in m:
                    d["episode"] = {
                        "r": float(m["return"]),
                        "l": int(m["length"]),
                        "t": now,
                    }
        return obs, np.asarray(rew, dtype=np.float32), dones, infos

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        self.step_async(actions)
        return self.step_wait()

    def close(self) -> None:
        self.env.close()

    def _indices(self, indices: int | Iterable[int] | None) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return [int(i) for i in indices]

    def get_attr(
        self, attr_name: str, indices: int | Iterable[int] | None = None
    ) -> list[Any]:
        """The vector env's attribute, once per requested env."""
        value = getattr(self.env, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(
        self, attr_name: str, value: Any, indices: int | Iterable[int] | None = None
    ) -> None:
        """Sets the vector env's attribute (shared by all envs)."""
        setattr(self.env, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: int | Iterable[int] | None = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        """Calls the vector env's method once; a batched result ``(num_envs, ...)`` is
        split per env, anything else repeated."""
        result = getattr(self.env, method_name)(*method_args, **method_kwargs)
        idx = self._indices(indices)
        if (
            isinstance(result, (np.ndarray, tuple, list))
            and len(result) == self.num_envs
        ):
            return [result[i] for i in idx]
        return [result for _ in idx]

    def env_is_wrapped(
        self, wrapper_class: type, indices: int | Iterable[int] | None = None
    ) -> list[bool]:
        """No env is wrapped by a Gymnasium (single-env) wrapper."""
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = (
            self.env.render()
            if getattr(self.env, "render_mode", None) == "rgb_array"
            else None
        )
        return list(frames) if frames is not None else [None] * self.num_envs

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seeds for the next reset: env ``i`` gets ``seed + i`` (SB3's convention, and
        the native env's)."""
        if seed is None:
            seed = int(np.random.default_rng().integers(0, 2**32 - 1))
        self._seeds = [seed + i for i in range(self.num_envs)]
        return self._seeds

    def set_options(
        self, options: list[dict[str, Any]] | dict[str, Any] | None = None
    ) -> None:
        """Reset options for the next reset (one dict for all envs: a vector env takes one)."""
        if isinstance(options, list):
            options = options[0] if options else {}
        self._options = [dict(options or {}) for _ in range(self.num_envs)]


class ResidualPolicy:
    """A learned residual at inference, as a bench policy ``policy(obs, reference)``:
    ``clip(reference + scale·model(obs'), -1, 1)``, ``obs'`` = ``obs`` with the reference
    appended when ``observe_reference``. ``model`` is an SB3 model (``predict``) or any
    callable from batched observations to batched residuals."""

    def __init__(self, model: Any, scale: float = 1.0, observe_reference: bool = False):
        self.model = model
        self.scale = float(scale)
        self.observe_reference = bool(observe_reference)

    def residual(self, obs: np.ndarray) -> np.ndarray:
        predict = getattr(self.model, "predict", None)
        if callable(predict):
            out, _state = predict(obs, deterministic=True)
            return np.asarray(out)
        return np.asarray(self.model(obs))

    def __call__(self, obs: np.ndarray, reference: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)
        if self.observe_reference:
            x = np.concatenate([x, np.asarray(reference, dtype=np.float32)], axis=1)
        return residual_action(reference, self.residual(x), self.scale)
