"""Running the encounters: policies on the vector env's slots fed from a queue of
encounters, and the avoidability check of the collided ones (the package docs).
Policies load as for ``colavgym run`` (:func:`colavgym.policies.load_policy`)."""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np

from colavgym import _native
from colavgym import stats as st
from colavgym.bench.errors import BenchError, PolicyFailure
from colavgym.bench.suites import Suite
from colavgym.policies import (
    Policy,
    PolicyError,
    load_policy,
    wrap_callable,
)
from colavgym.vector import VECTOR_ENVS, ColavVectorEnv

#: Collided episodes checked for avoidability per policy but the baseline (default).
AVOIDABILITY_MAX = 200
#: Policies whose every collided episode is checked.
AVOIDABILITY_ALL = ("baseline",)
#: Per-episode columns of the avoidability check (``episodes.csv``), from its results.
AVOIDABILITY_COLUMNS = ("avoidable", "best_clearance")

#: Makes a vector env of ``m`` slots on scenario file ``file`` (None: the suite's
#: sampler), with optional EnvConfig overrides.
EnvFactory = Callable[..., ColavVectorEnv]


@dataclass(frozen=True)
class EnvMaker:
    """The bench's :data:`EnvFactory`: vector envs of ``env_id`` (autoreset disabled)
    on the suite's sampler or one of its files, with the EnvConfig keywords ``kwargs``.
    A plain value, so that it travels to a Ray worker and builds the same envs
    there."""

    env_id: str
    suite: Suite
    threads: int
    kwargs: Mapping[str, Any] = field(default_factory=dict)

    def __call__(
        self, m: int, file: str | None, overrides: Mapping[str, Any] | None = None
    ) -> ColavVectorEnv:
        where = (
            {"suite": self.suite.sampler_option()}
            if file is None
            else {"scenario": file}
        )
        return VECTOR_ENVS[self.env_id](
            m,
            num_threads=self.threads,
            autoreset_mode="disabled",
            **where,
            **{**self.kwargs, **(overrides or {})},
        )

    def with_overrides(self, overrides: Mapping[str, Any]) -> EnvMaker:
        """The same maker with ``overrides`` on top of its keywords."""
        return replace(self, kwargs={**self.kwargs, **overrides})


class Counter(Protocol):
    """What counts the finished episodes: the progress bar, or a Ray worker's report
    to it."""

    def update(self, n: int) -> None: ...


class Current:
    """The env the policies act on right now (the reference policy reads it)."""

    env: ColavVectorEnv | None = None
    #: Whether the reference policy was asked since the last run started (only then
    #: does its ``beyond_caa`` statistic describe the episode).
    used: bool = False

    def reference(self) -> np.ndarray:
        assert self.env is not None
        self.used = True
        return self.env.reference_action()


def make_policy(
    spec: str | Callable[..., Any],
    *,
    action_dim: int,
    seed: int,
    current: Current,
    name: str | None = None,
) -> Policy:
    """A checked policy for ``spec`` (a name, ``MODULE:CALLABLE`` or a callable), under
    the one protocol of :mod:`colavgym.policies` (:func:`load_policy`, as ``colavgym
    run``): a callable with a parameter named ``reference`` is called as ``fn(obs,
    reference=R)``, ``R`` the reference policy's actions ``(N, A)`` for the same state.
    """
    try:
        if isinstance(spec, str):
            return load_policy(
                spec, action_dim=action_dim, seed=seed, reference=current.reference
            )
        label = name or getattr(spec, "__name__", "callable")
        return wrap_callable(label, spec, action_dim, current.reference)
    except PolicyError as e:
        raise BenchError(str(e)) from None


@dataclass
class PolicyRun:
    """The episodes of one policy, in encounter order."""

    name: str
    #: A batch (:mod:`colavgym.stats`): ``STAT_NAMES`` → ``(N,)`` float64.
    stats: dict[str, np.ndarray]
    wall: float
    agent_steps: int
    #: Whether the policy asked for the reference policy's actions (else the reference
    #: policy never ran and ``beyond_caa`` is 0 by construction).
    reference_used: bool = True
    #: Avoidability results of the checked collided encounters, by encounter index.
    avoidability: dict[int, dict[str, Any]] = field(default_factory=dict)


def _groups(suite: Suite, ids: np.ndarray) -> list[tuple[str | None, np.ndarray]]:
    """The encounters ``ids`` by the env that runs them: all on the sampler, or
    encounter ``j`` on file ``j mod F``."""
    if suite.sampled:
        return [(None, ids)]
    f = len(suite.files)
    return [(file, ids[ids % f == k]) for k, file in enumerate(suite.files)]


def run_encounters(
    env_factory: EnvFactory,
    policy: Policy,
    current: Current,
    suite: Suite,
    episodes: int,
    *,
    num_envs: int,
    seed: int,
    progress: Counter,
) -> PolicyRun:
    """Runs encounters ``0..episodes-1`` of ``suite`` with ``policy`` (package docs)."""
    t0 = time.perf_counter()
    rows, steps = run_block(
        env_factory,
        policy,
        current,
        suite,
        0,
        episodes,
        num_envs=num_envs,
        seed=seed,
        progress=progress,
    )
    return policy_run(policy.name, rows, time.perf_counter() - t0, steps, current.used)


def policy_run(
    name: str, rows: np.ndarray, wall: float, steps: int, reference_used: bool
) -> PolicyRun:
    """The :class:`PolicyRun` of the statistics ``rows`` (one per encounter, the
    columns of :data:`colavgym.stats.NAMES`)."""
    return PolicyRun(
        name,
        {n: rows[:, k] for k, n in enumerate(st.NAMES)},
        wall,
        steps,
        reference_used,
    )


def run_block(
    env_factory: EnvFactory,
    policy: Policy,
    current: Current,
    suite: Suite,
    start: int,
    stop: int,
    *,
    num_envs: int,
    seed: int,
    progress: Counter,
) -> tuple[np.ndarray, int]:
    """Runs the block of encounters ``start..stop-1`` of ``suite`` with ``policy``: the
    statistics rows ``(stop - start, len(STAT_NAMES))`` in encounter order and the
    batch steps taken. Encounter ``j`` has seed ``seed + j`` whatever the block, so a
    split into blocks gives the same rows as one block (the policy being Markov)."""
    rows = np.full((stop - start, len(st.NAMES)), np.nan)
    steps = 0
    current.used = False
    for file, ids in _groups(suite, np.arange(start, stop)):
        if ids.size == 0:
            continue
        steps += _run_group(
            env_factory(min(num_envs, ids.size), file),
            policy,
            current,
            ids,
            seed,
            rows,
            start,
            progress,
        )
    return rows, steps


def _run_group(
    env: ColavVectorEnv,
    policy: Policy,
    current: Current,
    ids: np.ndarray,
    seed: int,
    rows: np.ndarray,
    offset: int,
    progress: Counter,
) -> int:
    """Runs the encounters ``ids`` on ``env``'s slots from a queue; fills row
    ``j - offset`` of ``rows`` for encounter ``j``."""
    m = env.num_envs
    current.env = env
    slot = ids[:m].copy()  # encounter of each slot, -1 when idle
    seeds = [seed + int(j) for j in slot]
    queued = m
    obs, _ = env.reset(seed=seeds)
    steps = 0
    try:
        while True:
            try:
                actions = policy(obs)
            except PolicyError as e:
                running = slot[slot >= 0]
                raise PolicyFailure(
                    f"{e} (agent step {steps} of a batch running encounters "
                    f"{_ranges(running)}; encounter j has seed {seed} + j)"
                ) from None
            obs, _rew, _term, _trunc, info = env.step(actions)
            steps += 1
            if "_metrics" not in info:
                continue
            ended = np.flatnonzero(info["_metrics"])
            enc = slot[ended]
            mine = enc >= 0
            if mine.any():
                metrics = info["metrics"]
                rows[enc[mine] - offset] = np.column_stack(
                    [metrics[n][ended[mine]] for n in st.NAMES]
                )
                progress.update(int(mine.sum()))
            slot[ended] = -1
            take = min(ended.size, ids.size - queued)
            if take > 0:
                new = ended[:take]
                slot[new] = ids[queued : queued + take]
                queued += take
                seeds = [seed + int(j) if j >= 0 else 0 for j in slot]
                mask = np.zeros(m, dtype=bool)
                mask[new] = True
                obs, _ = env.reset(seed=seeds, options={"reset_mask": mask})
            if (slot < 0).all():
                return steps
    finally:
        current.env = None
        env.close()


def _ranges(ids: np.ndarray) -> str:
    if ids.size == 0:
        return "none"
    ids = np.sort(ids)
    if ids.size > 6:
        return f"{ids[0]}..{ids[-1]} ({ids.size} of them)"
    return ", ".join(str(int(i)) for i in ids)


def avoidability_plan(
    runs: Sequence[PolicyRun], most: int
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The collided encounters to check per policy (every one of the baseline, the
    first ``most`` of any other) and all of them, each once, sorted."""
    chosen = {}
    for r in runs:
        hit = np.flatnonzero(r.stats["collision"] > 0)
        chosen[r.name] = hit if r.name in AVOIDABILITY_ALL else hit[:most]
    todo = np.unique(
        np.concatenate(
            [np.asarray(v, dtype=np.int64) for v in chosen.values()]
            or [np.zeros(0, np.int64)]
        )
    )
    return chosen, todo


class _Silent:
    def update(self, n: int) -> None:
        pass


#: How the avoidability check searches the manoeuvre grid: ``full`` runs the whole grid
#: (``best_clearance`` is the best avoiding manoeuvre's), ``first`` stops at the first
#: stage with an avoiding run (:func:`label_stages`; same ``avoidable`` labels,
#: ``best_clearance`` NaN where it stopped early).
AVOIDABILITY_SEARCHES = ("full", "first")
#: The bench's default search: the label is what the tables report, and ``first`` gives
#: it for a fraction of the full grid's cost (docs/bench.md has the measurement).
AVOIDABILITY_SEARCH = "first"


def label_stages(grid: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The grid ``grid`` (``_native.default_avoidability_grid()`` form) cut into stages
    for a search that needs only the label: first the reference run with one manoeuvre
    (a grid is never empty), then one stage per start and hold time (all speeds and
    course offsets), in grid order. Together the stages run every manoeuvre of the
    grid (the first twice), so an encounter no stage avoids is one the whole grid does
    not avoid."""
    first = {
        **grid,
        "starts": grid["starts"][:1],
        "hold_times_s": grid["hold_times_s"][:1],
        "speed_factors": grid["speed_factors"][:1],
        "course_offsets_deg": grid["course_offsets_deg"][:1],
    }
    return [first] + [
        {**grid, "starts": [start], "hold_times_s": [hold]}
        for start in grid["starts"]
        for hold in grid["hold_times_s"]
    ]


def search_first(
    env: ColavVectorEnv,
    seeds: Sequence[int],
    bar: Counter,
    grid: Mapping[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """The avoidability of each of ``seeds`` by :func:`label_stages` of ``grid``
    (default ``_native.default_avoidability_grid()``), stopping at the first avoiding
    stage: ``avoidable``, ``reference_*`` and ``dca_entry_time`` as the full check's;
    ``best_clearance`` the full check's where no stage avoids (the largest clearance of
    any run), NaN where the search stopped; ``tried`` the manoeuvre runs made (the
    full check's and one when no stage avoids), ``search`` = ``"first"``."""
    grid = {**_native.default_avoidability_grid(), **(grid or {})}
    stages = label_stages(grid)
    threads = max(env.num_threads, 1)
    per_check = 1 + len(list(_manoeuvres(grid)))
    out: dict[int, dict[str, Any]] = {}
    stage_of = dict.fromkeys(seeds, 0)
    while stage_of:
        k = min(stage_of.values())
        stage = stages[k]
        # About one full check's work per thread per native call (as the full search),
        # so that the progress bar moves about once a second (the native call itself
        # answers Ctrl-C between manoeuvres).
        chunk = threads * max(per_check // (1 + len(list(_manoeuvres(stage)))), 1)
        part = [j for j, at in stage_of.items() if at == k][:chunk]
        for j, r in zip(part, env._native.avoidability(part, stage), strict=True):
            done = _merge(out, j, r, k)
            # The d_ca-entry runs of an encounter that starts within d_ca are the
            # encounter-start runs again: the full check skips them too.
            nxt = k + 1
            while (
                not done
                and nxt < len(stages)
                and stages[nxt]["starts"] == ["dca_entry"]
                and out[j]["dca_entry_time"] == 0.0
                and "encounter_start" in grid["starts"]
            ):
                nxt += 1
            if done or nxt == len(stages):
                del stage_of[j]
                bar.update(1)
            else:
                stage_of[j] = nxt
    return [out[j] for j in seeds]


def _manoeuvres(grid: Mapping[str, Any]) -> Iterator[tuple[Any, ...]]:
    return itertools.product(
        grid["starts"],
        grid["hold_times_s"],
        grid["speed_factors"],
        grid["course_offsets_deg"],
    )


def _merge(out: dict[int, dict[str, Any]], j: int, r: dict[str, Any], k: int) -> bool:
    """Folds stage ``k``'s result ``r`` of encounter ``j`` into ``out[j]``; whether it
    decided the label (the reference run or a manoeuvre of the stage avoids)."""
    if k == 0:
        out[j] = {**r, "search": "first"}
    else:
        acc = out[j]
        acc["tried"] += r["tried"]
        acc["avoided"] += r["avoided"]
        acc["best_clearance"] = max(acc["best_clearance"], r["best_clearance"])
        acc["best"] = r["best"]
    if r["avoidable"]:
        out[j]["avoidable"] = True
        out[j]["best_clearance"] = math.nan
        return True
    return False


def check_search(search: str) -> None:
    """A BenchError unless ``search`` is one of :data:`AVOIDABILITY_SEARCHES`."""
    if search not in AVOIDABILITY_SEARCHES:
        raise BenchError(
            f"avoidability search {search!r} (expected one of "
            f"{', '.join(AVOIDABILITY_SEARCHES)})"
        )


def check_avoidability(
    runs: Sequence[PolicyRun],
    factory: EnvFactory,
    suite: Suite,
    seed: int,
    most: int,
    progress: Counter | None = None,
    search: str = "full",
) -> None:
    """Fills ``run.avoidability`` of every run (package docs): every collided encounter
    of the baseline, the first ``most`` of any other policy (:func:`avoidability_plan`);
    each encounter checked once, ``progress`` counting the checks as they finish;
    ``search`` one of :data:`AVOIDABILITY_SEARCHES`."""
    check_search(search)
    chosen, todo = avoidability_plan(runs, most)
    bar = progress or _Silent()
    results: dict[int, dict[str, Any]] = {}
    for file, ids in _groups(suite, todo) if todo.size else []:
        if not ids.size:
            continue
        env = factory(1, file)
        try:
            if search == "first":
                found = search_first(env, [seed + int(j) for j in ids], bar)
                results.update(zip((int(j) for j in ids), found, strict=True))
                continue
            # One encounter per thread per native call (about 1 CPU s each), so that the
            # progress bar moves about once a second (the native call itself answers
            # Ctrl-C between manoeuvres).
            chunk = max(env.num_threads, 1)
            for lo in range(0, ids.size, chunk):
                part = ids[lo : lo + chunk]
                found = env._native.avoidability([seed + int(j) for j in part])
                results.update(zip((int(j) for j in part), found, strict=True))
                bar.update(len(part))
        finally:
            env.close()
    for r in runs:
        r.avoidability = {int(j): results[int(j)] for j in chosen[r.name]}
