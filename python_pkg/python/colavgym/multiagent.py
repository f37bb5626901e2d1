"""The formation as two agents: a PettingZoo ``ParallelEnv`` and a native batched form.

- [`parallel_env`][colavgym.multiagent.parallel_env] (PettingZoo's convention) makes a
  [`FormationParallelEnv`][colavgym.multiagent.FormationParallelEnv]: agents ``"odin"``
  (vessel 0) and ``"frigg"`` (vessel 1), each acting on its own vessel and observing its
  own per-vessel observation; the same keyword arguments as
  ``gymnasium.make("colavgym/Formation-v0", ...)``.
- [`NativeMultiAgentVecEnv`][colavgym.multiagent.NativeMultiAgentVecEnv]: N formations ×
  2 agents stepped in one Rust call (the vector env's rayon pool and determinism
  contract), for MAPPO-style training.

Both run the same Rust code (``colav_vec_env::multi``): the per-vessel observation is
declared once in ``colav_env::episode::agents`` (``docs/observation.md``, last section)
and the per-vessel rewards are computed there from the single agent's reward weights.
``docs/multiagent.md`` has the shapes, the reward split and the determinism contract.

Actions: ``action_level`` ``"vessel"`` (default here: ``[surge, heading]`` per agent) or
``"actuator"`` (``[throttle, nozzle]``), each component in [-1, 1]; the guidance level is
one action for the whole formation and is refused.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import logger, spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from colavgym import _native, _options
from colavgym._native import ColavError, ConfigError, InvalidInputError
from colavgym.render import render_frame

__all__ = [
    "AGENTS",
    "ENV_NAME",
    "FormationParallelEnv",
    "NativeMultiAgentVecEnv",
    "parallel_env",
]

#: The agents, in vessel order: agent i acts on vessel i.
AGENTS: tuple[str, ...] = tuple(_native.AGENTS)
#: Agent → its index on the agent axis (its vessel).
_AGENT_INDEX: dict[str, int] = {a: i for i, a in enumerate(AGENTS)}
#: The name of the env in errors and ``metadata["name"]``.
ENV_NAME = "colavgym multi-agent formation"
#: Action components per agent.
AGENT_ACTION_DIM = 2
#: The action levels with a per-vessel form.
AGENT_ACTION_LEVELS = ("vessel", "actuator")


#: The render modes of ``FormationParallelEnv`` (``metadata["render_modes"]``).
RENDER_MODES = ("rgb_array",)


def _open(
    num_envs: int, num_threads: int, autoreset_mode: str, kwargs: Mapping[str, Any]
) -> tuple[_native.NativeMultiAgentVecEnv, _options.RenderOptions]:
    """The native batch for the keyword arguments of ``colavgym/Formation-v0``
    (``colavgym._options.EnvOptions`` and the ``EnvConfig`` fields), at the vessel
    level unless ``action_level`` says otherwise; and the checked render options."""
    options, config, render = _options.split_options(
        kwargs, ENV_NAME, RENDER_MODES, defaults={"action_level": "vessel"}
    )
    level = options.action_level
    if level not in AGENT_ACTION_LEVELS:
        raise ConfigError(
            f"{ENV_NAME}: action_level = {level!r} has no per-vessel form (expected "
            f"{' or '.join(repr(a) for a in AGENT_ACTION_LEVELS)}; 'guidance' is one action "
            "for the whole formation: use colavgym/Formation-v0 for it)"
        )
    args = _options.native_arguments(2, options, config, ENV_NAME)
    del args["num_vessels"]
    native = _native.NativeMultiAgentVecEnv(
        num_envs, num_threads=num_threads, autoreset_mode=autoreset_mode, **args
    )
    return native, render


def _stats_dict(row: np.ndarray) -> dict[str, float]:
    return dict(zip(_native.STAT_NAMES, row.tolist(), strict=True))


class NativeMultiAgentVecEnv(_options.NativeViews):
    """``num_envs`` formations × 2 agents stepped in one Rust call.

    Keyword arguments: those of ``gymnasium.make("colavgym/Formation-v0", ...)``
    (``action_level`` "vessel" by default, or "actuator"; ``scenario``, ``suite``,
    ``observed_obstacles``, ``reward`` and any ``EnvConfig`` field), plus
    ``num_threads`` (default ``None``: one per core) and ``autoreset_mode``
    ("next_step", "same_step", "disabled") as in the native vector env.

    Shapes (N = ``num_envs``, D = ``agent_observation_dim``, agent axis in
    ``AGENTS`` order): observations ``(N, 2, D)`` float32, actions ``(N, 2, 2)``,
    rewards ``(N, 2)`` float32, terminated/truncated ``(N, 2)`` bool (a formation ends
    as one: both flags of a row are equal),
    [`state`][colavgym.multiagent.NativeMultiAgentVecEnv.state] ``(N, S)`` (the
    single-agent observation, a centralised critic's global state). Formation ``i`` of a
    batch reset with ``seed=s`` runs the episodes of a
    [`FormationParallelEnv`][colavgym.multiagent.FormationParallelEnv] reset with
    ``seed=s + i``, bit-identically for any ``num_threads``.
    """

    #: The agents, in the order of the agent axis.
    agents: tuple[str, ...] = AGENTS
    possible_agents: tuple[str, ...] = AGENTS

    def __init__(
        self,
        num_envs: int,
        *,
        num_threads: int | None = None,
        autoreset_mode: str = "next_step",
        **kwargs: Any,
    ) -> None:
        num_envs = _options.check_int("num_envs", num_envs)
        num_threads = _options.check_int(
            "num_threads", _options.native_threads(num_threads)
        )
        self._init_kwargs = {
            "num_envs": num_envs,
            "num_threads": num_threads,
            "autoreset_mode": autoreset_mode,
            **kwargs,
        }
        self._native, _ = _open(num_envs, num_threads, autoreset_mode, kwargs)
        self._closed = False
        self.num_envs: int = self._native.num_envs
        #: One agent's observation space, ``Box`` of shape ``(D,)`` (both agents').
        self.agent_observation_space = spaces.Box(
            self._native.observation_low,
            self._native.observation_high,
            dtype=np.float32,
        )
        #: One agent's action space, ``Box(-1, 1, (2,))``.
        self.agent_action_space = spaces.Box(
            -1.0, 1.0, (AGENT_ACTION_DIM,), dtype=np.float32
        )
        #: The space of one formation's ``state`` row.
        self.state_space = spaces.Box(
            self._native.state_low, self._native.state_high, dtype=np.float32
        )

    @property
    def agent_observation_dim(self) -> int:
        """Entries of one agent's observation (D)."""
        return self._native.agent_observation_dim

    @property
    def state_names(self) -> list[str]:
        """Name of each entry of a state row (the single-agent observation's names)."""
        return self._native.state_names

    @property
    def autoreset_mode(self) -> str:
        """``"next_step"``, ``"same_step"`` or ``"disabled"``."""
        return self._native.autoreset_mode

    def reset(
        self,
        *,
        seed: int | None = None,
        seeds: list[int] | None = None,
        mask: np.ndarray | None = None,
    ) -> np.ndarray:
        """Resets the formations selected by ``mask`` (all when None): formation ``i``
        gets ``seeds[i]``, or ``seed + i``, or continues its own episode sequence.
        Returns the observations ``(N, 2, D)``."""
        if seed is not None:
            seed = _options.check_seed(seed)
        if seeds is not None:
            seeds = [_options.check_seed(s, f"seeds[{i}]") for i, s in enumerate(seeds)]
        if mask is not None:
            _options.check_reset_mask(mask, self.num_envs, "mask")
        return self._use("reset").reset(seed=seed, seeds=seeds, mask=mask)

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One agent step of every formation; ``actions`` ``(N, 2, 2)`` floating, each
        component in [-1, 1] (clipped), finite.

        Returns ``(obs (N, 2, D), rewards (N, 2), terminated (N, 2), truncated (N, 2),
        info)``. ``info["has_final"]`` ``(N,)`` marks the formations whose episode ended
        in this step; for those rows (ascending), ``info["metrics"]`` ``(m, len(STAT_NAMES))``
        holds the statistics rows (``colavgym.STAT_NAMES``), ``info["agent_returns"]``
        ``(m, 2)`` each agent's episode return and, in same-step mode,
        ``info["final_obs"]`` ``(m, 2, D)`` the final observations.
        """
        arr = _options.as_actions(actions, (self.num_envs, 2, AGENT_ACTION_DIM))
        native = self._use("step")
        obs, rew, term, trunc, has_final, final_obs, stats, returns = native.step(
            arr.reshape(self.num_envs, 2 * AGENT_ACTION_DIM)
        )
        info: dict[str, Any] = {"has_final": has_final}
        if stats is not None:
            info["metrics"] = stats
            info["agent_returns"] = returns
            info["final_obs"] = final_obs
        return obs, rew, term, trunc, info

    def reference_actions(self) -> np.ndarray:
        """The CAA/NSB reference policy's per-agent actions, ``(N, 2, 2)`` float32
        (formations waiting for a next-step reset get zeros)."""
        return self._use("reference_actions").reference_actions()

    def state(self) -> np.ndarray:
        """The global state of every formation, ``(N, S)`` float32: the single-agent
        observation (``docs/observation.md``), computed on call."""
        return self._use("state").states()

    def episode_state(self, index: int) -> dict[str, Any]:
        """Positions, obstacles, path and policy mode of formation ``index`` (plots)."""
        return self._use("episode_state").episode_state(index)

    def get_state(self) -> bytes:
        """The batch's whole state as bytes (every formation's episode, reference policy,
        episode sequence, each agent's return so far and the last step's outputs):
        versioned, checksummed and tied to this batch's set-up. ``set_state`` on a
        batch made with the same arguments restores it, after which the two continue
        bit-identically; ``pickle`` and ``copy.deepcopy`` work through these two."""
        return bytes(self._use("get_state").get_state())

    def set_state(self, state: bytes) -> None:
        """Restores a state from ``get_state``. Bytes of another set-up or format, no
        state at all, or a damaged one raise ``colavgym.InvalidInputError`` naming
        what is wrong and leave the batch unchanged."""
        self._use("set_state").set_state(_options.state_bytes(state, ENV_NAME))

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickling: rebuilt from the constructor arguments, then ``set_state``."""
        return (_options._restore, (type(self), self._init_kwargs, self.get_state()))

    def close(self) -> None:
        """Closes the batch and releases its native envs and buffers: ``reset``,
        ``step`` and the rest raise ColavError afterwards (closing twice is fine)."""
        self._closed = True
        self._native.close()

    def _use(self, what: str) -> _native.NativeMultiAgentVecEnv:
        if self._closed:
            raise ColavError(
                f"{ENV_NAME}: {what}() after close() (the batch is closed; make a new one)"
            )
        return self._native


class FormationParallelEnv(
    _options.NativeViews, ParallelEnv[str, np.ndarray, np.ndarray]
):
    """The formation of ``colavgym/Formation-v0`` as a PettingZoo ``ParallelEnv`` of two
    agents, ``"odin"`` and ``"frigg"``; make it with
    [`parallel_env`][colavgym.multiagent.parallel_env].

    Each agent observes its own per-vessel observation (``observation_space(agent)``:
    own state, the partner in the own body frame, the path errors of the own lane, the K
    obstacles nearest to the own hull in the own body frame) and acts on its own vessel
    (``action_space(agent)``: ``Box(-1, 1, (2,))``). Rewards are per vessel (own
    collision, own cross-track, halves of the formation and sweep terms, shared
    progress; ``docs/multiagent.md``). Both agents end in the same step; ``agents`` is
    then empty until ``reset``.
    [`state`][colavgym.multiagent.FormationParallelEnv.state] is the single-agent
    observation of the formation. A one-formation
    [`NativeMultiAgentVecEnv`][colavgym.multiagent.NativeMultiAgentVecEnv] with
    autoreset disabled runs underneath, so this env and the batch run the same Rust
    code.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012 (PettingZoo's attribute)
        "name": "colavgym_formation_v0",
        "render_modes": list(RENDER_MODES),
        "render_fps": 10,
        "is_parallelizable": True,
    }

    def __init__(self, **kwargs: Any) -> None:
        """Keyword arguments: those of ``gymnasium.make("colavgym/Formation-v0", ...)``
        (``action_level`` "vessel" by default, or "actuator")."""
        self._init_kwargs = dict(kwargs)
        native, render = _open(1, 1, "disabled", kwargs)
        self.render_mode = render.mode
        self.render_size = render.size
        self.render_span = render.span
        self.render_overlay = render.overlay
        self._native = native
        self.possible_agents: list[str] = list(AGENTS)
        self.agents: list[str] = []
        self._obs_space = spaces.Box(
            native.observation_low, native.observation_high, dtype=np.float32
        )
        self.state_space = spaces.Box(
            native.state_low, native.state_high, dtype=np.float32
        )
        self._action_spaces = {
            a: spaces.Box(-1.0, 1.0, (AGENT_ACTION_DIM,), dtype=np.float32)
            for a in AGENTS
        }
        self._closed = False
        self._started = False
        self._np_random: np.random.Generator | None = None

    def _agent(self, agent: Any) -> str:
        if agent not in AGENTS:
            raise InvalidInputError(
                f"{ENV_NAME}: unknown agent {agent!r} (expected one of "
                f"{', '.join(repr(a) for a in AGENTS)})"
            )
        return str(agent)

    def observation_space(self, agent: str) -> spaces.Box:
        """The agent's observation space (the same ``Box`` object for both agents)."""
        self._agent(agent)
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Box:
        """The agent's action space, ``Box(-1, 1, (2,))`` (one object per agent, so
        seeding it seeds that agent's samples)."""
        return self._action_spaces[self._agent(agent)]

    def _check_open(self, what: str) -> None:
        if self._closed:
            raise ColavError(
                f"{ENV_NAME}: {what}() after close() (the env is closed; make a new one)"
            )

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Starts a new episode; ``seed`` restarts the episode sequence from that seed
        (without one, the env continues its own sequence; the first unseeded reset draws
        a seed). The env has no reset options: ``options`` must be a dict or None and is
        not read (PettingZoo's API test passes one)."""
        self._check_open("reset")
        if options is not None and not isinstance(options, Mapping):
            raise InvalidInputError(
                f"{ENV_NAME}: options = {options!r} (expected a dict or None)"
            )
        if seed is not None:
            seed = _options.check_seed(seed)
            self._np_random, _ = seeding.np_random(seed)
        elif not self._started:
            if self._np_random is None:
                self._np_random, _ = seeding.np_random()
            seed = int(self._np_random.integers(0, 2**63))
        obs = self._native.reset(seed=seed)
        self._started = True
        self.agents = list(AGENTS)
        return (
            {a: obs[0, i] for i, a in enumerate(AGENTS)},
            {a: {} for a in AGENTS},
        )

    def _actions(self, actions: Any) -> np.ndarray:
        """The joint ``(1, 4)`` action of a per-agent dict, checked: every live agent
        once, no other name."""
        if not self._started:
            raise InvalidInputError(f"{ENV_NAME}: step() before reset()")
        if not isinstance(actions, Mapping):
            raise InvalidInputError(
                f"{ENV_NAME}: actions = {type(actions).__name__} (expected a dict "
                f"{{agent: action}} for the live agents {self.agents})"
            )
        for name in actions:
            if name not in AGENTS:
                raise InvalidInputError(
                    f"{ENV_NAME}: action for unknown agent {name!r} (expected the "
                    f"agents {', '.join(repr(a) for a in AGENTS)})"
                )
            if name not in self.agents:
                raise InvalidInputError(
                    f"{ENV_NAME}: action for agent {name!r}, which has finished (its "
                    "episode ended: call reset() to start a new one)"
                )
        if not self.agents:
            raise InvalidInputError(
                f"{ENV_NAME}: step() after the episode ended (no live agents; call "
                "reset() to start a new one)"
            )
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise InvalidInputError(
                f"{ENV_NAME}: no action for live agent(s) "
                f"{', '.join(repr(a) for a in missing)} (expected one action per live "
                f"agent: {self.agents})"
            )
        joint = np.zeros((1, 2 * AGENT_ACTION_DIM), dtype=np.float32)
        for i, name in enumerate(AGENTS):
            a = _options.as_actions(
                actions[name], (AGENT_ACTION_DIM,), f"action of agent {name!r}"
            )
            if not np.isfinite(a).all():
                k = int(np.flatnonzero(~np.isfinite(a))[0])
                raise InvalidInputError(
                    f"{ENV_NAME}: action of agent {name!r} component {k} is "
                    f"{a[k].item()!r} (expected a finite number in [-1, 1])"
                )
            joint[0, i * AGENT_ACTION_DIM : (i + 1) * AGENT_ACTION_DIM] = a
        return joint

    def step(
        self, actions: dict[str, Any]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """One agent step (``decision_interval``, default 1 s) of both vessels.

        ``actions``: ``{agent: action}`` for every live agent, each shape ``(2,)``
        floating in [-1, 1] (clipped), finite. A name that is not an agent, a live agent
        without an action and an action for a finished agent are an InvalidInputError
        naming it. On the step the episode ends, both agents' ``infos`` hold
        ``"metrics"`` (the episode statistics by column name, ``colavgym.STAT_NAMES``)
        and ``"agent_return"`` (the agent's episode return).
        """
        self._check_open("step")
        joint = self._actions(actions)
        obs, rew, term, trunc, _has_final, _final_obs, stats, returns = (
            self._native.step(joint)
        )
        live = list(self.agents)
        infos: dict[str, dict[str, Any]] = {a: {} for a in live}
        if stats is not None and returns is not None:
            metrics = _stats_dict(stats[0])
            for i, a in enumerate(AGENTS):
                if a in infos:
                    infos[a] = {
                        "metrics": dict(metrics),
                        "agent_return": float(returns[0, i]),
                    }
        out = (
            {a: obs[0, _AGENT_INDEX[a]] for a in live},
            {a: float(rew[0, _AGENT_INDEX[a]]) for a in live},
            {a: bool(term[0, _AGENT_INDEX[a]]) for a in live},
            {a: bool(trunc[0, _AGENT_INDEX[a]]) for a in live},
            infos,
        )
        self.agents = [a for a in live if not (out[2][a] or out[3][a])]
        return out

    def reference_action(self) -> dict[str, np.ndarray]:
        """The CAA/NSB reference policy's per-agent actions for the current state,
        ``{agent: (2,) float32}`` (zeros once the episode has ended)."""
        self._check_open("reference_action")
        ref = self._native.reference_actions()
        return {a: ref[0, i] for i, a in enumerate(AGENTS)}

    def state(self) -> np.ndarray:
        """The formation's global state: the single-agent observation of
        ``colavgym/Formation-v0`` (``docs/observation.md``), ``state_space``."""
        self._check_open("state")
        return self._native.states()[0]

    def episode_state(self) -> dict[str, Any]:
        """Positions, obstacles, path and policy mode of the episode (for plots)."""
        self._check_open("episode_state")
        return self._native.episode_state(0)

    def render(self) -> np.ndarray | None:
        """An ``(H, W, 3)`` uint8 top view in ``rgb_array`` mode (the single env's
        renderer, [`colavgym.render`][colavgym.render])."""
        self._check_open("render")
        if self.render_mode is None:
            logger.warn(
                "You are calling render method without specifying any render mode. "
                "You can specify the render_mode at initialization, e.g. "
                'colavgym.multiagent.parallel_env(render_mode="rgb_array")'
            )
            return None
        w, h = self.render_size
        return render_frame(
            self._native.episode_state(0), w, h, self.render_span, self.render_overlay
        )

    def get_state(self) -> bytes:
        """The env's whole state as bytes (the episode, its reference policy, the episode
        sequence, each agent's return so far): versioned, checksummed and tied to this
        env's set-up. ``set_state`` on an env made with the same arguments restores
        it, after which the two continue bit-identically; ``pickle`` (SuperSuit's
        process-based vector envs) and ``copy.deepcopy`` work through these two and keep
        the live agents."""
        self._check_open("get_state")
        return bytes(self._native.get_state())

    def set_state(self, state: bytes) -> None:
        """Restores a state from ``get_state`` (the episode; ``agents`` is set from
        it: both live unless it has ended). Bytes of another set-up or format, no state
        at all, or a damaged one raise ``colavgym.InvalidInputError`` naming what is
        wrong and leave the env unchanged."""
        self._check_open("set_state")
        self._native.set_state(_options.state_bytes(state, ENV_NAME))
        ep = self._native.episode_state(0)
        self._started = True
        self.agents = [] if ep["terminated"] or ep["truncated"] else list(AGENTS)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickling: rebuilt from the constructor arguments, then ``set_state``, then
        whether it was started and its live agents."""
        attrs = {"_started": self._started, "agents": list(self.agents)}
        return (
            _options._restore,
            (type(self), self._init_kwargs, self.get_state(), attrs),
        )

    def close(self) -> None:
        """Closes the env and releases its native env and buffers: ``reset``, ``step``
        and the rest raise ColavError afterwards (closing twice is fine)."""
        self._closed = True
        self._native.close()


def parallel_env(**kwargs: Any) -> FormationParallelEnv:
    """The formation as a PettingZoo ``ParallelEnv`` of agents ``"odin"`` and
    ``"frigg"`` ([`FormationParallelEnv`][colavgym.multiagent.FormationParallelEnv]),
    with the keyword arguments of ``gymnasium.make("colavgym/Formation-v0", ...)``;
    ``action_level`` is ``"vessel"`` by default (or ``"actuator"``)."""
    return FormationParallelEnv(**kwargs)
