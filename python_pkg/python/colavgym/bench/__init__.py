"""``colavgym bench``: policies compared on the same seeded encounters.

Usage::

    colavgym bench --policy baseline --policy random --policy mypolicy:act \\
        --suite colregs --episodes 10000 --num-envs 256 --seed 0 --out bench/

Every policy runs the same ``N`` encounters through the native vector env
([`colavgym.vector.ColavVectorEnv`][colavgym.vector.ColavVectorEnv], autoreset disabled), and one comparison table is
printed on stdout; a progress bar goes to stderr. ``DIR`` receives ``episodes.csv`` (one
row per episode per policy: identity columns, the statistics columns of
``docs/statistics.md`` and the derived ones),
``summary.json`` (everything in the table, with intervals and the paired comparison) and,
with matplotlib installed, ``distributions.png`` and ``per_class.png``.

Encounters
----------
Encounter ``j`` (``0 ≤ j < N``) is the first episode of an env seeded ``S + j`` (``S`` =
``--seed``): ``gymnasium.make(env_id, suite=...).reset(seed=S + j)`` replays it. The
``--num-envs`` slots of the vector env take encounters from a queue, each slot reset
(masked) with its next encounter's seed as soon as its episode ends, so exactly the
encounters ``0..N-1`` run — the same ones for every policy and for any ``--num-envs`` or
``--num-threads``; no episode beyond them is started, so none is counted.

Suites: ``colregs`` — sampled single-obstacle encounters of the kinds ``static``,
``head_on``, ``crossing_give_way``, ``crossing_stand_on``, ``overtaking``,
``being_overtaken``; ``traffic`` — sampled multi-obstacle traffic; ``colregs-reactive``
and ``traffic-reactive`` — the same sampling (a seed draws the same encounter kind, and
for one-obstacle kinds the same geometry) with every moving obstacle a reactive target ship that keeps the COLREGs by its own logic
(behaviour ``colregs``: 70 % compliant, 20 % late, 10 % rogue, ``suites.REACTIVE``); a
comma-separated list of encounter kinds; ``thesis`` — the built-in reproduction scenarios (``--scenario-dir``
runs a folder of files instead); anything else is a glob of scenario ``.toml`` files (a folder
means its ``*.toml``). For files, encounter ``j`` runs file ``j mod F`` (sorted by path), so
``--episodes`` defaults to one episode per file.

Policies (``--policy``, repeatable; see [`colavgym.policies`][colavgym.policies] for the protocol)
----------------------------------------------------------------------------------
- ``baseline``: the CAA/NSB reference policy (``reference_action()``);
- ``random``: uniform actions in [-1, 1], seeded with ``--seed`` (not paired per
  encounter: the draws depend on the batch);
- ``zero``: the nominal action (at the guidance level: the path's LOS course at the
  desired speed, no avoidance);
- ``MODULE:CALLABLE``: a callable taking the batched observations ``(M, D)`` float32 —
  one row per vector-env slot, including slots whose episode has ended and waits for the
  next encounter — and returning actions ``(M, A)``, finite, in [-1, 1] (clipped). A
  callable with a parameter named ``reference`` also gets the reference policy's actions
  ``(M, A)`` for the same state, as ``fn(obs, reference=R)``: a residual policy
  ([`colavgym.sb3.ResidualPolicy`][colavgym.sb3.ResidualPolicy]). Called once per agent step; it gets no reset
  signal, so it should be Markov in the observation.

A policy returning a wrong shape, a non-numeric dtype or a non-finite value stops the
bench with an error naming it; nothing is written then.

The table
---------
Rates are over episodes, with 95 % Wilson score intervals for the collision, near-miss
and success rates. A *near miss* is an evaluated encounter whose closest centre distance
fell below the evaluator's ``r_near_miss`` (collisions included: ``near_miss``). *Clearance* is the closest surface-to-surface distance between the system (the
hulls and, for the formation, the sweep span between them) and any obstacle. *Sweep-limit
violations*: the fraction of episodes whose barycenter track turned tighter than
``sweep_limits.min_turn_radius``, and of those whose inter-vessel distance left
[``sweep_limits.min_distance``, ``sweep_limits.max_distance``]. COLREGs figures come from the
independent evaluator (``colav_env::evaluation``): per episode the mean encounter score
``colregs_score`` and a violation when ``colregs_violations > 0`` — the *evaluator
violation rate*, over the scored episodes; the *port-turn violation rate* beside it is
the episode's own monitor (``colregs_violation_time > 0``, a turn to port in a give-way
or head-on situation), over all episodes ([`colavgym.stats`][colavgym.stats] names the two). The per-class figures
come twice, in two titled blocks: by the evaluator's situation of the episode's first
encounter (``situation``), and by the encounter kind the sampler drew (``sampled_kind``),
which also gives the collision rate per kind — a traffic encounter is classified by the
first of its obstacles, so its collisions would otherwise show under another class.
With reactive traffic a third and fourth block follow: by the compliance of the
episode's reactive targets (``non_reactive``, ``compliant``, ``late``, ``rogue``,
``mixed``: ``figures.TRAFFIC_CLASSES``) and per sampled kind again, each with the
near-miss rate and how often *both* the own ship (a readily apparent manoeuvre, by the
evaluator: ``own_manoeuvred``) and a target (it gave way or acted in extremis:
``targets_manoeuvred``) manoeuvred.
*Beyond CAA* counts episodes where the reference policy met an obstacle for which the
thesis' Assumption 5.1 fails (``beyond_caa``). *Time to goal* is over successful episodes. For every policy
after the first, the paired collision comparison counts the encounters only it, or only
the first policy, collided in, with the exact two-sided McNemar p-value.

Avoidability (``--avoidability``, default on): every collided episode of the baseline,
and the first ``--avoidability-max N`` (default 200) collided episodes of every other
policy, are checked by ``NativeVecEnv.avoidability`` — whether a simple grid of
manoeuvres (held course offsets and speeds, then the reference policy) avoids the
collision of that encounter (env seed ``S + j``, same suite and config). An encounter is
checked once whatever the number of policies that collided in it. The table gives the
*avoidable collisions* beside the collision rate (count and share of those checked);
``episodes.csv`` gets ``avoidable`` (1/0) and ``best_clearance`` [m] (the best
manoeuvre's), empty where not checked; ``--no-avoidability`` shows ``n/a``. A progress
bar counts the checks. The search (``--avoidability-search``) is ``first`` by default: the
label is all the tables need, so the grid runs in stages (the reference run with one
manoeuvre, then one stage per start and hold time,
``colavgym.bench.runner.label_stages``) and stops at the first with an avoiding run;
``best_clearance`` is empty where it stopped, the full grid's where no stage avoids.
``full`` runs every manoeuvre of every check (the same labels, and every checked
episode's ``best_clearance``). Measured on 10 000 colregs encounters of the baseline and
the random policy (200 checks, 1 thread): the whole bench 870 CPU-s with ``full``
against 246 with ``first``, the checks about 3.1 CPU-s each against under 0.1, the
labels and every other column identical (the Benchmarking page). Where nothing avoids,
``first`` costs the full grid and one run more a stage (7 stages).

Sensitivity (``--sensitivity``, default on): below the table, per policy, the evaluator's
violation rate overall and per sampled kind with its judgement thresholds scaled by each
of ``colavgym.bench.sensitivity.SENSITIVITY_SCALES`` (×0.8 / ×1 / ×1.2;
``_native.scaled_evaluator_config`` says which fields). ×1 is the main run; the other
scales re-run the same seeded encounters with a fresh policy and the scaled config (the
evaluator only scores, so the trajectories are the same), on the first
``--sensitivity-episodes K`` encounters (default
``colavgym.bench.sensitivity.SENSITIVITY_EPISODES``, so that ``--episodes 10000`` stays within
two minutes); the title says which.

Ray (``--ray [ADDRESS]``): the encounters run as blocks of Ray tasks, on a local Ray
instance or the cluster at ``ADDRESS``, with the same ``episodes.csv`` as the local run;
a block whose worker dies is run again (``colavgym.bench.cluster``).

Bounds and signals: a bench holds at most ``colavgym.bench.session.MAX_BENCH_CELLS``
statistics cells (episodes and sensitivity re-runs × policies × columns, 8 bytes each);
more is refused before anything runs, with the figure. Ctrl-C is answered within a
second, also inside a long native call (a step, an avoidability check: the command line
page, "Limits and signals"). SIGTERM is answered as Ctrl-C: exit code 143 (130),
``interrupted; nothing written``, the staging folder removed.

Exit codes: 0 done, 1 a policy failed while running or the run could not finish (a Ray
block whose workers kept dying), 2 bad input (policy spec, suite, counts, output folder,
a Ray address that does not answer, more cells than it holds), 130 Ctrl-C, 143 SIGTERM.

The package, one concern per module: ``colavgym.bench.suites`` (what the encounters
are), ``colavgym.bench.runner`` (running them, avoidability),
``colavgym.bench.cluster`` (running them over Ray),
``colavgym.bench.progress``, ``colavgym.bench.figures`` (the figures of a batch,
shared with ``colavgym demo``), ``colavgym.bench.sensitivity``,
``colavgym.bench.table`` (the printed table), ``colavgym.bench.output`` (the
files), ``colavgym.bench.plots``, ``colavgym.bench.session`` (one run of it all:
[`run`][colavgym.bench.run]) and ``colavgym.bench.cli`` (the command line).
"""

from colavgym.bench.cli import add_arguments, main
from colavgym.bench.errors import BenchError, PolicyFailure, RunFailure
from colavgym.bench.figures import clearance, summarize
from colavgym.bench.output import OUTPUT_FILES
from colavgym.bench.progress import Progress
from colavgym.bench.runner import (
    AVOIDABILITY_ALL,
    AVOIDABILITY_COLUMNS,
    AVOIDABILITY_MAX,
    PolicyRun,
)
from colavgym.bench.sensitivity import SENSITIVITY_EPISODES, SENSITIVITY_SCALES
from colavgym.bench.session import MAX_BENCH_CELLS, BenchResult, run
from colavgym.bench.suites import COLREGS_KINDS, SUITES, Suite, resolve_suite
from colavgym.stats import Z95, mcnemar_p, wilson

__all__ = [
    "AVOIDABILITY_ALL",
    "AVOIDABILITY_COLUMNS",
    "AVOIDABILITY_MAX",
    "COLREGS_KINDS",
    "MAX_BENCH_CELLS",
    "OUTPUT_FILES",
    "SENSITIVITY_EPISODES",
    "SENSITIVITY_SCALES",
    "SUITES",
    "Z95",
    "BenchError",
    "BenchResult",
    "PolicyFailure",
    "PolicyRun",
    "Progress",
    "RunFailure",
    "Suite",
    "add_arguments",
    "clearance",
    "main",
    "mcnemar_p",
    "resolve_suite",
    "run",
    "summarize",
    "wilson",
]
