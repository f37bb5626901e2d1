"""The ``colavgym`` command line (console script ``colavgym = "colavgym.cli:main"``).

Subcommands
-----------
``run --scenario FILE.toml [--policy P] [--action-level L] [--seed S] --out TRAJ.csv [--plot FIG.png]``
    Runs one scenario file to its end (collision, last waypoint or time) and writes one
    CSV row per physics step. The columns are exactly ``t,x1,y1,psi1,u1,v1,r1,x2,y2,psi2,
    u2,v2,r2,xb,yb,mode`` (NED metres north/east, heading ψ [rad], surge/sway [m/s], yaw
    rate [rad/s] of vessel 1 and 2, the barycenter, and the reference policy's mode: 0 path
    following, 1 collision avoidance, 2 critical), then ``ox{j},oy{j}`` per obstacle j =
    1..n, then ``along_track,cross_track,formation_along,formation_cross`` [m]. Vessel-2
    and formation columns are empty for a single-USV scenario. The reference policy runs
    beside any policy, so ``mode`` is always its mode. The episode metrics are printed as
    one JSON line on stdout (non-finite numbers as ``null``); everything else goes to
    stderr. ``P`` is ``baseline`` (default), ``random``, ``zero`` or ``MODULE:CALLABLE`` (see
    :mod:`colavgym.policies` for the protocol). ``--plot`` draws the thesis-style figure. The
    metrics follow the statistics' convention (:mod:`colavgym.stats`): ``collision`` and
    ``situation`` are codes, ``collision_name`` and ``situation_name`` their names.
``scenarios [--show NAME]``
    Lists the scenarios built into the package (the thesis reproduction set
    ``thesis/...`` and examples ``examples/...``) with their descriptions; ``--show``
    prints one's TOML, a starting point for a scenario file of your own. Every
    ``--scenario`` (and the envs' ``scenario=``) takes these names as well as file paths.
``reproduce --out DIR [--scenarios DIR]``
    Runs the thesis reproduction set (built in; ``--scenarios`` runs a folder of
    scenario files instead), writes ``DIR/reproduction.md`` (the document of
    docs/reproduction.md) and, per scenario, ``DIR/<name>.png`` and ``DIR/<name>.csv``.
``demo [--out DIR] [--episodes N] [--no-sensitivity] [--sensitivity-episodes K]``
    ``reproduce`` into ``DIR``, then ``N`` (default 1000) sampled encounters of every kind
    with the reference policy through the native vector env; prints a summary table and
    writes ``DIR/summary.md``, ``DIR/encounters.csv`` and ``DIR/encounters.png``. The
    summary has one per-class table by the evaluator's situation of the first encounter
    and one by the kind the sampler drew, and the sensitivity table (evaluator violation
    rate per sampled kind at threshold scales ×0.8 / ×1 / ×1.2, the first ``K`` encounters
    re-run; see :mod:`colavgym.cli.summary`).
``throughput [--num-envs N [N ...]] ...``
    Steps per second of the native vector env against the alternatives
    (:mod:`colavgym.cli.throughput`).
``bench --policy P [--policy Q ...] --out DIR ...``
    Policies compared on the same seeded encounters (:mod:`colavgym.bench`).

One parser holds every subcommand: each command's ``add_arguments(parser)`` fills its
subparser, so ``colavgym COMMAND --help`` lists its options and an unknown option is a
usage error (exit code 2) for every command.

Outputs: every file is written to a temporary file in its target directory and renamed
into place only when complete, so an interrupted run, a policy failure or a full disk
never leaves a file that looks finished. ``run`` streams its rows to that file agent
step by agent step (bounded memory; ``--plot`` keeps at most ``PLOT_ROWS`` = 20 000
evenly spaced rows and the last for the figure) and refuses, before it starts, a
scenario of more than ``MAX_RUN_ROWS`` = 10**6 rows (``duration / dt``).
``bench`` refuses more than ``MAX_BENCH_CELLS`` statistics cells (episodes × policies ×
columns held; :mod:`colavgym.bench`). SIGTERM is answered as Ctrl-C: exit code 143
(130 for Ctrl-C), ``interrupted; nothing written``, the temporary files and the
outputs already written removed; a folder made for ``--out`` is removed again when the
command fails before writing into it. Names and messages are printed with their
control characters escaped (as ``repr`` escapes them). The output
paths are checked before the long work starts (the directory can be written, ``--out``
is not a directory); any I/O error is one line ``colavgym CMD: error: ...`` with exit
code 2. ``reproduce`` names its files after the scenarios' ``name``: a name that is not
a plain file stem (letters, digits, ``_``, ``-``, ``.``; not starting with ``.``; at most
100 characters) or that two scenarios share is rejected before anything is written.

Modules: :mod:`colavgym.cli._commands` (the parser and :func:`main`),
:mod:`colavgym.cli._output` (errors, output checks, atomic writers),
:mod:`colavgym.cli._run` (``run``, ``scenarios``), :mod:`colavgym.cli._reproduce`
(``reproduce``, ``demo``); every public name is importable from ``colavgym.cli``.

Exit codes: 0 success, 1 a failure while running (e.g. a policy returning NaN), 2 bad
input (usage, scenario file, policy spec, seed, output path, an I/O error, a missing
optional dependency, a run beyond a stated limit), 130 Ctrl-C (SIGINT), 143 SIGTERM.
"""

from __future__ import annotations

from colavgym.cli._commands import Command, build_parser, commands, main
from colavgym.cli._output import (
    SEED_LIMIT,
    CliError,
    atomic_path,
    atomic_text,
    check_output,
    check_output_dir,
    check_seed,
    info,
    write_csv,
    write_text,
)
from colavgym.cli._reproduce import (
    SAFE_STEM,
    add_demo_arguments,
    add_reproduce_arguments,
    check_names,
    cmd_demo,
    cmd_reproduce,
    reproduce,
)
from colavgym.cli._run import (
    MAX_RUN_ROWS,
    PLOT_ROWS,
    add_run_arguments,
    add_scenarios_arguments,
    cmd_run,
    cmd_scenarios,
    metrics_json,
    open_run,
    run_scenario,
)

__all__ = [
    "MAX_RUN_ROWS",
    "PLOT_ROWS",
    "SAFE_STEM",
    "SEED_LIMIT",
    "CliError",
    "Command",
    "add_demo_arguments",
    "add_reproduce_arguments",
    "add_run_arguments",
    "add_scenarios_arguments",
    "atomic_path",
    "atomic_text",
    "build_parser",
    "check_names",
    "check_output",
    "check_output_dir",
    "check_seed",
    "cmd_demo",
    "cmd_reproduce",
    "cmd_run",
    "cmd_scenarios",
    "commands",
    "info",
    "main",
    "metrics_json",
    "open_run",
    "reproduce",
    "run_scenario",
    "write_csv",
    "write_text",
]
