"""colavgym: collision avoidance for water-jet USVs in formation and under COLREGs.

Gymnasium environments backed by Rust (pyo3): importing the package registers

- ``colavgym/Formation-v0``: two USVs in formation towing a mine sweep;
- ``colavgym/SingleUSV-v0``: one USV following a path under COLREGs.

``gymnasium.make(id, **kwargs)`` gives a ``gymnasium.Env``;
``gymnasium.make_vec(id, num_envs=N, **kwargs)`` gives the native
``gymnasium.vector.VectorEnv``. See
[`colavgym.env.FormationEnv`][colavgym.env.FormationEnv] for the spaces, rewards and
keyword arguments.
"""

from __future__ import annotations

import gymnasium

from colavgym._native import (
    ACTION_LEVELS,
    ENCOUNTER_KINDS,
    MAX_OBSTACLES,
    STAT_NAMES,
    ColavError,
    ConfigError,
    InvalidInputError,
    NativeVecEnv,
    __version__,
    default_config,
    default_sampler,
    load_scenario,
)
from colavgym.env import ColavEnv, FormationEnv, SingleUSVEnv
from colavgym.vector import ColavVectorEnv, FormationVectorEnv, SingleUSVVectorEnv

__all__ = [
    "ACTION_LEVELS",
    "ENCOUNTER_KINDS",
    "ENV_IDS",
    "MAX_OBSTACLES",
    "STAT_NAMES",
    "ColavEnv",
    "ColavError",
    "ColavVectorEnv",
    "ConfigError",
    "FormationEnv",
    "FormationVectorEnv",
    "InvalidInputError",
    "NativeVecEnv",
    "SingleUSVEnv",
    "SingleUSVVectorEnv",
    "__version__",
    "default_config",
    "default_sampler",
    "load_scenario",
]

#: The registered environment ids.
ENV_IDS = ("colavgym/Formation-v0", "colavgym/SingleUSV-v0")


def _register() -> None:
    for env_id, name in zip(ENV_IDS, ("Formation", "SingleUSV"), strict=True):
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point=f"colavgym.env:{name}Env",
            vector_entry_point=f"colavgym.vector:{name}VectorEnv",
        )


_register()
