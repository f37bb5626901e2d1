"""Policies of the command line: ``baseline``, ``random``, ``zero``, the shipped trained
policies ``ppo-direct`` and ``ppo-residual``, and ``MODULE:CALLABLE``.

The policy protocol
-------------------
A policy is a callable that takes the **batched** observations, a float32 array of shape
``(N, D)`` (``N = 1`` for ``colavgym run``; ``D`` the env's ``observation_dim``), and
returns the actions, an array-like of shape ``(N, A)`` (``A`` the action dimension of the
chosen ``--action-level``), finite, each component in [-1, 1] (the env clips). It is
called once per agent step and may keep state between calls (use an object with
``__call__``). A wrong shape, a non-numeric dtype, a NaN or an infinity, or an exception
raised by the policy is a [`PolicyError`][colavgym.policies.PolicyError] that names the
policy.

A callable with a parameter named ``reference`` is called as ``fn(obs, reference=R)``,
``R`` the reference policy's actions ``(N, A)`` float32 for the same state (a residual
policy, [`colavgym.sb3.ResidualPolicy`][colavgym.sb3.ResidualPolicy]). This one protocol
holds for both ``colavgym run`` and ``colavgym bench``: both load policies with
[`load_policy`][colavgym.policies.load_policy].

``--policy`` accepts (in ``run`` and ``bench`` alike)

- ``baseline``: the CAA/NSB reference policy of the env (``reference_action()``);
- ``random``: uniform actions in [-1, 1] from ``numpy.random.default_rng(seed)``;
- ``zero``: the nominal action, all zeros (at the guidance level: the path's LOS course
  at the desired speed, no avoidance);
- ``ppo-direct``, ``ppo-residual``: the SB3 PPO agents shipped with the package
  (``colavgym.trained``; trained on ``colavgym/Formation-v0`` at the guidance level;
  they need ``pip install 'colavgym[train]'``);
- ``MODULE:CALLABLE``: ``CALLABLE`` (a dotted attribute path, e.g. ``agent.act``) of the
  module ``MODULE``, imported by name (the current directory is searched first, as with
  ``python -m``, for this import only: ``sys.path`` is restored afterwards, so a file of
  the working directory never shadows a module imported later) or, if ``MODULE`` ends in
  ``.py``, loaded from that file.

Example ``mypolicy.py``, run with ``colavgym run --policy mypolicy:act ...``::

    import numpy as np

    def act(obs: np.ndarray) -> np.ndarray:
        return np.zeros((obs.shape[0], 2), dtype=np.float32)  # follow the path
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import os
import sys
from collections.abc import Callable
from typing import Any

import numpy as np

from colavgym import trained

#: The built-in policy names.
BUILTIN = ("baseline", "random", "zero", *trained.TRAINED)


class PolicyError(ValueError):
    """A policy that cannot be loaded, or that returned unusable actions."""


class Policy:
    """A loaded policy: ``policy(obs)`` returns checked float32 actions ``(N, A)``."""

    def __init__(self, name: str, fn: Callable[[np.ndarray], Any], action_dim: int):
        #: What ``--policy`` said (``baseline``, ``random`` or ``MODULE:CALLABLE``).
        self.name = name
        #: Action components per row.
        self.action_dim = action_dim
        self._fn = fn

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        try:
            out = self._fn(obs)
        except Exception as e:
            raise PolicyError(
                f"policy {self.name!r} raised {type(e).__name__}: {e}"
            ) from e
        return check_actions(out, (obs.shape[0], self.action_dim), self.name)

    def __repr__(self) -> str:
        return f"Policy({self.name!r}, action_dim={self.action_dim})"


def check_actions(actions: Any, shape: tuple[int, int], name: str) -> np.ndarray:
    """``actions`` as a C-contiguous float32 array of ``shape``, or a PolicyError naming
    the policy ``name``, the shape or dtype it returned, or its first non-finite entry."""
    try:
        arr = np.asarray(actions)
    except Exception as e:  # ragged lists and the like
        raise PolicyError(
            f"policy {name!r} returned {type(actions).__name__} that is not an array "
            f"({e}); expected an array of shape {shape}"
        ) from e
    if arr.dtype.kind not in "fiu":
        raise PolicyError(
            f"policy {name!r} returned actions of dtype {arr.dtype} "
            f"({type(actions).__name__}), expected floats of shape {shape}"
        )
    if arr.shape != shape:
        raise PolicyError(
            f"policy {name!r} returned actions of shape {arr.shape}, expected {shape} "
            f"(one row per observation row, {shape[1]} action components)"
        )
    # Checked before the float32 cast, which would turn 1e300 into inf: the message
    # gives the value the policy returned, exactly.
    wide = arr.astype(np.float64)
    bad = ~np.isfinite(wide) | (np.abs(wide) > np.finfo(np.float32).max)
    if bad.any():
        row, col = (int(i) for i in np.argwhere(bad)[0])
        what = (
            "a non-finite"
            if not np.isfinite(wide[row, col])
            else "a float32-overflowing"
        )
        raise PolicyError(
            f"policy {name!r} returned {what} action: row {row}, component {col} "
            f"is {arr[row, col].item()!r} (expected finite numbers in [-1, 1])"
        )
    return np.ascontiguousarray(arr, dtype=np.float32)


def load_policy(
    spec: str,
    *,
    action_dim: int,
    seed: int = 0,
    reference: Callable[[], np.ndarray] | None = None,
) -> Policy:
    """The policy ``spec`` (one of ``BUILTIN`` or ``MODULE:CALLABLE``) for actions of
    ``action_dim`` components.

    ``reference()`` returns the env's reference actions ``(N, A)`` for the current state
    (required by ``baseline``); ``seed`` seeds ``random``. Raises PolicyError when the
    spec is malformed or its module or callable cannot be found.
    """
    if spec == "baseline":
        if reference is None:
            raise PolicyError(
                "policy 'baseline' needs the env's reference actions (none given)"
            )
        ref = reference
        return Policy(spec, lambda obs: ref(), action_dim)
    if spec == "zero":
        return Policy(
            spec,
            lambda obs: np.zeros((obs.shape[0], action_dim), dtype=np.float32),
            action_dim,
        )
    if spec == "random":
        rng = np.random.default_rng(seed)
        return Policy(
            spec,
            lambda obs: rng.uniform(-1.0, 1.0, (obs.shape[0], action_dim)).astype(
                np.float32
            ),
            action_dim,
        )
    if spec in trained.TRAINED:
        try:
            fn = trained.load(spec)
        except trained.TrainedPolicyError as e:
            raise PolicyError(str(e)) from None
        return wrap_callable(spec, fn, action_dim, reference)
    return wrap_callable(spec, _import_callable(spec), action_dim, reference)


def takes_reference(fn: Callable[..., Any]) -> bool:
    """Whether ``fn`` has a parameter named ``reference`` (a residual policy)."""
    try:
        return "reference" in inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False


def wrap_callable(
    name: str,
    fn: Callable[..., Any],
    action_dim: int,
    reference: Callable[[], np.ndarray] | None,
) -> Policy:
    """``fn`` as a [`Policy`][colavgym.policies.Policy] under the protocol of the module
    docs: called as ``fn(obs, reference=reference())`` when it has a ``reference``
    parameter."""
    if not takes_reference(fn):
        return Policy(name, fn, action_dim)
    if reference is None:
        raise PolicyError(
            f"policy {name!r} takes the reference actions (a 'reference' parameter), "
            "but none are available here"
        )
    ref = reference
    return Policy(name, lambda obs: fn(obs, reference=ref()), action_dim)


def _import_callable(spec: str) -> Callable[[np.ndarray], Any]:
    module_name, sep, attr = spec.rpartition(":")
    if not sep or not module_name or not attr:
        raise PolicyError(
            f"policy {spec!r} is not a policy (expected one of "
            f"{', '.join(map(repr, BUILTIN))} or MODULE:CALLABLE, e.g. mypolicy:act)"
        )
    module = _import_module(module_name, spec)
    obj: Any = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise PolicyError(
                f"policy {spec!r}: module {module_name!r} has no attribute {attr!r}"
            ) from None
    if not callable(obj):
        raise PolicyError(
            f"policy {spec!r}: {attr!r} is a {type(obj).__name__}, not callable "
            "(expected a function of the batched observations)"
        )
    return obj


def _import_module(name: str, spec: str) -> Any:
    if name.endswith(".py"):
        path = os.path.abspath(name)
        if not os.path.isfile(path):
            raise PolicyError(f"policy {spec!r}: no such file {name!r}")
        mod_name = f"_colavgym_policy_{abs(hash(path))}"
        loader_spec = importlib.util.spec_from_file_location(mod_name, path)
        if loader_spec is None or loader_spec.loader is None:
            raise PolicyError(f"policy {spec!r}: cannot load {name!r} as a module")
        module = importlib.util.module_from_spec(loader_spec)
        sys.modules[mod_name] = module
        try:
            loader_spec.loader.exec_module(module)
        except Exception as e:
            del sys.modules[mod_name]
            raise PolicyError(
                f"policy {spec!r}: importing {name!r} raised {type(e).__name__}: {e}"
            ) from e
        return module
    # A console script's sys.path starts at its bin folder, not at the working directory.
    # Insert it for this import only: left on sys.path, a calendar.py in the working
    # directory would be run by a later `import calendar` of the standard library.
    saved = list(sys.path)
    cwd = os.getcwd()
    if "" not in sys.path and cwd not in sys.path:
        sys.path.insert(0, cwd)
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as e:
        if e.name is not None and name.startswith(e.name):
            raise PolicyError(
                f"policy {spec!r}: no module named {name!r} (searched the current "
                "directory and sys.path)"
            ) from None
        raise PolicyError(
            f"policy {spec!r}: importing {name!r} raised ModuleNotFoundError: {e}"
        ) from e
    except Exception as e:
        raise PolicyError(
            f"policy {spec!r}: importing {name!r} raised {type(e).__name__}: {e}"
        ) from e
    finally:
        sys.path[:] = saved
