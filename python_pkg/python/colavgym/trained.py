"""The trained policies shipped with the package, and the loading of a trained PPO run.

``--policy ppo-direct`` and ``--policy ppo-residual`` (``colavgym bench`` and ``colavgym
run``) are SB3 PPO agents trained on ``colavgym/Formation-v0`` at the guidance action
level by ``make results`` (``tools/results.py``; ``docs/results.md`` gives their budget,
their figures and how the shipped seed was chosen):

- ``ppo-direct`` learns the action itself;
- ``ppo-residual`` learns a residual on the reference (CAA/NSB) policy,
  ``clip(reference + scale·residual, -1, 1)``, and sees the reference action in its
  observation ([`ResidualPolicy`][colavgym.sb3.ResidualPolicy]).

Each is a file pair in ``colavgym/weights/``: ``NAME.pt`` (the SB3 policy alone,
``ActorCriticPolicy.save``: the actor and critic MLPs of two hidden layers of 128 units,
without the optimiser state of a full model) and ``NAME.json`` (how to apply it:
``mode``, ``scale``, ``observe_reference``, ``env_id``, and the run that made it). Running them needs Stable-Baselines3 and torch: ``pip install 'colavgym[train]'``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

#: The shipped policies' names (``--policy NAME``).
TRAINED = ("ppo-direct", "ppo-residual")
#: Where their files are.
WEIGHTS = Path(__file__).resolve().parent / "weights"
#: What to install when SB3 or torch is missing.
INSTALL_HINT = "pip install 'colavgym[train]'"


class TrainedPolicyError(ValueError):
    """A trained policy that cannot be loaded (missing files or libraries, or an env it
    was not trained for)."""


def files(name: str) -> tuple[Path, Path]:
    """The model and the metadata file of the shipped policy ``name``."""
    if name not in TRAINED:
        raise TrainedPolicyError(
            f"no shipped policy {name!r} (expected one of {', '.join(TRAINED)})"
        )
    return WEIGHTS / f"{name}.pt", WEIGHTS / f"{name}.json"


def load_model(
    model_path: str | os.PathLike[str],
    meta: Mapping[str, Any],
    *,
    name: str = "policy",
) -> Callable[..., np.ndarray]:
    """The SB3 PPO model at ``model_path`` (a saved model ``.zip``, or a policy saved
    alone, ``.pt``) as a bench policy: ``fn(obs, reference)``
    for a residual run, ``fn(obs)`` for a direct one ([`colavgym.policies`][colavgym.policies]),
    applied as its run's ``meta`` says (``mode`` ``direct`` or ``residual``, ``scale``,
    ``observe_reference``: the ``policy.json`` of ``examples/train_ppo.py``).
    Deterministic actions. Raises TrainedPolicyError, naming ``name``, when SB3 is not
    installed or the file is missing."""
    try:
        from stable_baselines3 import PPO
        from stable_baselines3.common.policies import ActorCriticPolicy
    except ImportError as e:
        raise TrainedPolicyError(
            f"policy {name!r} is an SB3 PPO model and needs Stable-Baselines3 and torch, "
            f"which are not installed ({e.msg}): {INSTALL_HINT}"
        ) from None
    path = Path(model_path)
    if not path.is_file():
        raise TrainedPolicyError(f"policy {name!r}: no model file {str(path)!r}")
    model: Any = (
        PPO.load(path, device="cpu")
        if path.suffix == ".zip"
        else ActorCriticPolicy.load(str(path), device="cpu")
    )
    mode = meta.get("mode")
    if mode not in ("direct", "residual"):
        raise TrainedPolicyError(
            f"policy {name!r}: mode {mode!r} in its metadata (expected 'direct' or "
            "'residual')"
        )
    observe_reference = bool(meta.get("observe_reference", False))
    action_dim = int(np.prod(model.action_space.shape))
    obs_dim = int(np.prod(model.observation_space.shape)) - (
        action_dim if observe_reference else 0
    )
    env_id = meta.get("env_id", "its env")

    def check(obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim != 2 or obs.shape[1] != obs_dim:
            raise ValueError(
                f"observations of shape {obs.shape}, but the model was trained on "
                f"{env_id} observations of {obs_dim} entries (expected shape "
                f"(N, {obs_dim}): the same env, action level and observed obstacles)"
            )
        return obs

    if mode == "residual":
        from colavgym.sb3 import ResidualPolicy

        residual = ResidualPolicy(
            model, scale=float(meta["scale"]), observe_reference=observe_reference
        )

        def act_residual(obs: np.ndarray, reference: np.ndarray) -> np.ndarray:
            return residual(check(obs), reference)

        return act_residual

    def act_direct(obs: np.ndarray) -> np.ndarray:
        out, _state = model.predict(check(obs), deterministic=True)
        return np.clip(out, -1.0, 1.0)

    return act_direct


def read_meta(name: str) -> dict[str, Any]:
    """The metadata of the shipped policy ``name``."""
    _model, meta = files(name)
    if not meta.is_file():
        raise TrainedPolicyError(
            f"policy {name!r}: its weights are not in this installation (no "
            f"{str(meta)!r}; `make results` trains and writes them)"
        )
    return dict(json.loads(meta.read_text(encoding="utf-8")))


def load(name: str) -> Callable[..., np.ndarray]:
    """The shipped policy ``name`` (`TRAINED`) as [`load_model`][colavgym.trained.load_model] gives it."""
    model, _meta = files(name)
    return load_model(model, read_meta(name), name=name)
