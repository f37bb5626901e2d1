"""The single colavgym environments (``gymnasium.Env``).

Each is a one-env ``colavgym._native.NativeVecEnv`` with autoreset disabled, so the
single env and the vector env run exactly the same Rust code.
"""

from __future__ import annotations

from typing import Any, ClassVar, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from colavgym import _docs, _native, _options
from colavgym.render import render_frame


class ColavEnv(_options.NativeBacked, gym.Env[np.ndarray, np.ndarray]):
    """Base class of the colavgym single environments; use
    [`FormationEnv`][colavgym.env.FormationEnv] or
    [`SingleUSVEnv`][colavgym.env.SingleUSVEnv] (``gymnasium.make("colavgym/Formation-v0")``
    etc.)."""

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 10,
    }
    #: Number of vessels, fixed by the environment id.
    num_vessels: ClassVar[int] = 2
    #: The registered id (for error messages).
    env_id: ClassVar[str] = "colavgym env"

    def __init__(self, **kwargs: Any) -> None:
        """Keyword arguments: those of ``colavgym._options.EnvOptions`` and any
        ``EnvConfig`` field by name (the class docs)."""
        self._init_kwargs = dict(kwargs)
        self._open_native(1, num_threads=1, autoreset_mode="disabled", kwargs=kwargs)
        self.observation_space = spaces.Box(
            self._native.observation_low,
            self._native.observation_high,
            dtype=np.float32,
        )
        self.action_space = spaces.Box(
            -1.0, 1.0, (self._native.action_dim,), dtype=np.float32
        )

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts a new episode; ``seed`` restarts the episode sequence from that seed.

        Without a seed the env continues its own sequence (the first unseeded reset draws
        a seed from ``np_random``). No reset options are used: any key is ignored with
        one warning per key through Gymnasium's logger.
        """
        _options.reset_options(options, owner=self.env_id, warned=self._warned_options)
        if seed is not None:
            seed = _options.check_seed(seed)
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63))
        with self._use("reset") as native:
            obs = native.reset(seed=seed)
        self._seeded = True
        return obs[0], {}

    def step(
        self, action: Any
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """One agent step (``decision_interval``, default 1 s of physics steps).

        ``action``: shape ``(A,)``, floating, each component in [-1, 1] (clipped), finite.
        ``info["metrics"]`` holds the episode statistics on the step an episode ends: a
        dict of floats by column name ([`colavgym.stats`][colavgym.stats],
        ``docs/statistics.md``; coded columns such as ``collision`` hold their code).
        """
        actions = _options.as_actions(action, self.action_space.shape, "action")
        with self._use("step") as native:
            obs, rew, term, trunc, _has_final, _final_obs, stats = native.step(
                actions.reshape(1, -1)
            )
        info: dict[str, Any] = {}
        if stats is not None:  # one env: its row is row 0
            info["metrics"] = dict(
                zip(_native.STAT_NAMES, stats[0].tolist(), strict=True)
            )
        return obs[0], float(rew[0]), bool(term[0]), bool(trunc[0]), info

    def reference_action(self) -> np.ndarray:
        """The CAA/NSB reference policy's action for the current state, ``(A,)`` float32."""
        with self._use("reference_action") as native:
            return native.reference_actions()[0]

    def episode_state(self) -> dict[str, Any]:
        """Positions, obstacles, path and policy mode of the episode (for plots)."""
        with self._use("episode_state") as native:
            return native.episode_state(0)

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """An ``(H, W, 3)`` uint8 top view in ``rgb_array`` mode (see
        [`colavgym.render`][colavgym.render])."""
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                f'You can specify the render_mode at initialization, e.g. gymnasium.make("{self.env_id}", '
                'render_mode="rgb_array")'
            )
            return None
        w, h = self.render_size
        with self._use("render") as native:
            state = native.episode_state(0)
        return render_frame(state, w, h, self.render_span, self.render_overlay)

    def close(self) -> None:
        """Closes the env: ``reset``, ``step`` and the rest raise ColavError afterwards
        (closing twice is fine)."""
        self._close_native()
        super().close()


class FormationEnv(ColavEnv):
    num_vessels = 2
    env_id = "colavgym/Formation-v0"


class SingleUSVEnv(ColavEnv):
    num_vessels = 1
    env_id = "colavgym/SingleUSV-v0"


FormationEnv.__doc__ = _docs.env_doc(
    2,
    FormationEnv.env_id,
    "FormationVectorEnv",
    """Two water-jet USVs in formation towing a mine sweep avoid collisions.

    Description
        Odin and Frigg, two 3-DOF water-jet USVs (the FFI boats of the thesis), keep a
        formation 40 m apart across the path while their barycenter follows a waypoint
        path, towing an 80 m sweep cable between their tow points: a lumped-mass line
        whose tension acts on both hulls, which must stay clear of every obstacle and
        within its working load (``sweep="segment"`` gives the thesis' straight span
        without dynamics, ``sweep="none"`` no sweep). The NSB
        (null-space-based) guidance combines inter-vessel collision avoidance, formation
        keeping and barycenter path following; the agent acts on the barycenter velocity
        reference (default), on the vessels' autopilots or on the water jets. Obstacles
        are moving or static circles, some of which manoeuvre at random.""",
)

SingleUSVEnv.__doc__ = _docs.env_doc(
    1,
    SingleUSVEnv.env_id,
    "SingleUSVVectorEnv",
    """One water-jet USV follows a waypoint path and avoids collisions under COLREGs.

    Description
        A single 3-DOF water-jet USV (Odin, the FFI boat of the thesis) follows a
        waypoint path by LOS guidance and must avoid static and moving obstacles in a
        COLREGs-compliant way (give way to starboard in head-on and crossing situations,
        keep out of the way when overtaking). The agent acts on the velocity reference
        (default), on the autopilot or on the water jets. COLREGs compliance is judged by
        a classifier independent of the reference policy.""",
)
