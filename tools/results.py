"""``make results``: learned against analytic collision avoidance, published.

Trains SB3 PPO on ``colavgym/Formation-v0`` in both variants of
``examples/train_ppo.py`` (``direct``: the action; ``residual``: a residual on the
reference policy), each with several training seeds, with the project's PPO settings
(``train_ppo.ppo_hyperparameters``, run through that script's command line), on the
colregs suite's encounter kinds; benches every trained seed against the reference
(``baseline``), ``zero`` and ``random`` policies on the same seeded encounters
(:func:`colavgym.bench.run`) on the colregs suite (the training suite) and on the traffic
suite (held out); aggregates the trained seeds with rliable (interquartile mean and
stratified-bootstrap 95 % intervals, the encounter kinds as tasks); plots the learning
curves; copies the best seed of each variant into the package
(``colavgym/weights/ppo-{direct,residual}.{zip,json}``, ``--policy ppo-direct``); and
writes ``docs/results.md`` with its figures in ``docs/results-figures/``.

Run from the repository root, in the virtualenv with the training extra
(``pip install 'colavgym[train]'``; ``make results`` does all of it)::

    python tools/results.py --steps 100000 --seeds 1,2,3 --episodes 500

Everything but the page, the figures and the shipped weights goes to ``--out``
(default ``out/results``): ``runs/VARIANT-seedS/`` (the training runs: model, learning
curve, progress log, evaluations), ``bench-SUITE/`` (the bench's ``episodes.csv`` and
``summary.json``), ``results.json`` (every figure of the page). ``--no-ship`` leaves the
package's weights alone; ``--docs`` names another folder for the page (tests).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
TRAIN_SCRIPT = REPO / "examples" / "train_ppo.py"
WEIGHTS = REPO / "python_pkg" / "python" / "colavgym" / "weights"
VARIANTS = ("direct", "residual")
#: The suites benched: the training suite first, then the held-out one.
SUITES = ("colregs", "traffic")
#: Encounter j of a bench has seed BENCH_SEED + j: far from the training envs' seeds
#: (training seed s: envs s..s+15; EvalCallback: s + 1 000 003 onwards).
BENCH_SEED = 10**7
#: The reference policies benched beside the trained ones.
REFERENCES = ("baseline", "zero", "random")
#: Bins of the learning curves (each a whole number of rollouts).
CURVE_BINS = 12
#: Stratified-bootstrap resamples of rliable's intervals.
BOOTSTRAP_REPS = 2000
#: The earlier, longer runs (issue 25: 1.31 M env steps, 64 envs, one training seed,
#: trained on every encounter kind; benched on 2 000 colregs encounters), in percent
#: and metres.
EARLIER = {
    "steps": 1_310_720,
    "episodes": 2000,
    "rows": [
        ("baseline", "0.0", "6.7", "61.5", "127.5"),
        ("ppo-direct", "7.2", "26.1", "0.1", "30.9"),
        ("ppo-residual", "2.2", "17.3", "12.1", "72.3"),
    ],
}


# ------------------------------------------------------------------ training


def train_argv(
    variant: str, seed: int, args: argparse.Namespace, out: Path
) -> list[str]:
    """The ``examples/train_ppo.py`` command line of one training run."""
    from colavgym.bench import COLREGS_KINDS

    argv = [
        sys.executable,
        str(TRAIN_SCRIPT),
        "--steps",
        str(args.steps),
        "--num-envs",
        str(args.num_envs),
        "--num-threads",
        "1",
        "--torch-threads",
        "1",
        "--suite",
        ",".join(COLREGS_KINDS),
        "--seed",
        str(seed),
        "--eval-freq",
        str(max(args.steps // args.evals, 1)),
        "--eval-episodes",
        str(args.eval_episodes),
        "--checkpoint-freq",
        "0",
        "--no-tensorboard",
        "--no-progress-bar",
        "--out",
        str(out),
    ]
    return [*argv, "--direct"] if variant == "direct" else argv


def train_all(args: argparse.Namespace, runs: Path) -> dict[tuple[str, int], Path]:
    """Trains every (variant, seed), ``args.jobs`` runs at a time, each in its own
    process with its output in ``RUN/output.log`` (its own progress lines also go to
    ``RUN/train.log``); returns the run folders."""
    todo = [(v, s) for v in VARIANTS for s in args.seeds]
    folders = {(v, s): runs / f"{v}-seed{s}" for v, s in todo}
    running: list[tuple[tuple[str, int], subprocess.Popen[bytes], Any]] = []
    t0 = time.perf_counter()
    while todo or running:
        while todo and len(running) < args.jobs:
            key = todo.pop(0)
            folder = folders[key]
            if (folder / "model.zip").is_file() and args.reuse:
                log(f"train {key[0]} seed {key[1]}: reusing {folder}")
                continue
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir(parents=True)
            f = open(folder / "output.log", "wb")  # noqa: SIM115
            env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
            cmd = train_argv(*key, args, folder)
            running.append((key, subprocess.Popen(cmd, stdout=f, stderr=f, env=env), f))
            log(f"train {key[0]} seed {key[1]}: started ({folder}/output.log)")
        time.sleep(2.0)
        for item in list(running):
            key, proc, f = item
            if proc.poll() is None:
                continue
            f.close()
            running.remove(item)
            text = (folders[key] / "output.log").read_text(errors="replace").strip()
            if proc.returncode != 0:
                for _k, p, g in running:
                    p.kill()
                    g.close()
                raise SystemExit(
                    f"results: training {key[0]} seed {key[1]} failed (exit "
                    f"{proc.returncode}); its output:\n{text[-2000:]}"
                )
            last = text.splitlines()[-1] if text else ""
            log(
                f"train {key[0]} seed {key[1]}: {last} [{time.perf_counter() - t0:.0f} s]"
            )
    return folders


def learning_curve(folder: Path, bin_steps: int) -> dict[str, np.ndarray]:
    """The run's training episodes (``learning_curve.csv``) binned by the env steps at
    which they ended: bin end [steps], collision and success rates per bin."""
    data = np.genfromtxt(folder / "learning_curve.csv", delimiter=",", names=True)
    data = np.atleast_1d(data)
    b = (data["timesteps"] // bin_steps).astype(int)
    ids = np.unique(b)
    return {
        "steps": (ids + 1) * bin_steps,
        "collision": np.array([data["collision"][b == i].mean() for i in ids]),
        "success": np.array([data["success"][b == i].mean() for i in ids]),
        "episodes": np.array([(b == i).sum() for i in ids]),
    }


def evaluations(folder: Path) -> dict[str, np.ndarray] | None:
    """SB3's EvalCallback log of the run (``eval/evaluations.npz``): steps and the
    mean return of each evaluation; None when it never evaluated."""
    path = folder / "eval" / "evaluations.npz"
    if not path.is_file():
        return None
    with np.load(path) as z:
        return {"steps": z["timesteps"], "return": z["results"].mean(axis=1)}


def steps_run(folder: Path) -> int:
    """The env steps the run took (the last row of its learning curve is at most a
    rollout short; the final line of ``train.log`` says it exactly)."""
    for line in reversed((folder / "train.log").read_text().splitlines()):
        if line.startswith("trained "):
            return int(line.split()[1])
    raise SystemExit(f"results: {folder}/train.log has no 'trained N steps' line")


# --------------------------------------------------------------------- bench


def trained_policy(folder: Path, label: str) -> Callable[..., np.ndarray]:
    """The run's final model as a bench policy named ``label``."""
    from colavgym.trained import load_model

    meta = json.loads((folder / "policy.json").read_text(encoding="utf-8"))
    fn = load_model(folder / "model.zip", meta, name=label)
    fn.__name__ = label
    return fn


def bench_suite(
    suite: str,
    folders: Mapping[tuple[str, int], Path],
    args: argparse.Namespace,
    out: Path,
) -> Any:
    """Every reference policy and every trained run on ``args.episodes`` encounters of
    ``suite`` (the same ones for all); the bench's files into ``out``."""
    from colavgym import bench

    policies: list[Any] = list(REFERENCES)
    policies += [
        trained_policy(folder, f"ppo-{v}/seed{s}") for (v, s), folder in folders.items()
    ]
    result = bench.run(
        policies,
        suite=suite,
        episodes=args.episodes,
        seed=BENCH_SEED,
        num_envs=args.bench_envs,
        num_threads=0,
        progress=not args.quiet,
        sensitivity_episodes=0,
        avoidability=False,
    )
    result.write(out, plots=False)
    return result


# ------------------------------------------------------------------- figures

#: The page's columns: key, heading, whether lower is better.
METRICS = (
    ("success", "success", False),
    ("collision", "collision", True),
    ("evaluator_violation", "evaluator violation", True),
    ("over_working_load", "tension over working load", True),
    ("band_violation", "outside the distance band", True),
    ("cross_track_rms", "cross-track RMS [m]", True),
)


def figures(
    stats: Mapping[str, np.ndarray], config: Mapping[str, Any]
) -> dict[str, Any]:
    """The page's figures of a batch of episodes, each ``{"value", "ci95"}`` (rates as
    fractions with Wilson intervals from the bench's :func:`summarize`; the cross-track
    RMS [m] a mean with its bootstrap interval), ``None`` when the batch has
    none (no scored encounter, no episode)."""
    from colavgym import stats as st
    from colavgym.bench import summarize

    if len(stats["collision"]) == 0:
        return {k: None for k, _h, _l in METRICS}
    fig = summarize(stats, config, 2)

    def rate(r: Mapping[str, Any] | None) -> dict[str, Any] | None:
        if r is None or r.get("rate") is None:
            return None
        return {"value": r["rate"], "ci95": r["ci95"], "count": r["count"]}

    ev = fig["colregs"]["all"]["evaluator_violation"]
    xt = np.asarray(stats["cross_track_rms"], dtype=float)
    xt = xt[np.isfinite(xt)]
    # A percentile bootstrap of the mean (the per-episode RMS is skewed: a normal
    # interval would reach below 0 m), seeded: the same page for the same episodes.
    means = xt[np.random.default_rng(0).integers(0, xt.size, (1000, xt.size))].mean(1)
    return {
        "success": rate(fig["success"]),
        "collision": rate(fig["collision"]),
        "evaluator_violation": rate(ev),
        "over_working_load": rate(st.rate(stats["tension_over_limit_time"] > 0)),
        "band_violation": rate(fig["distance_band_violation"]),
        "cross_track_rms": {
            "value": float(xt.mean()),
            "ci95": [
                float(np.percentile(means, 2.5)),
                float(np.percentile(means, 97.5)),
            ],
        }
        if xt.size
        else None,
    }


def subset(stats: Mapping[str, np.ndarray], sel: np.ndarray) -> dict[str, np.ndarray]:
    return {k: np.asarray(v)[sel] for k, v in stats.items()}


def kind_scores(
    runs: Sequence[Mapping[str, np.ndarray]], config: Mapping[str, Any]
) -> tuple[list[str], dict[str, np.ndarray]]:
    """The sampled encounter kinds of the runs' episodes (the same encounters for every
    run) and, per metric, the ``(runs, kinds)`` matrix of each run's figure on each kind
    (rliable's runs × tasks); a kind where some run has no value (no scored encounter)
    is left out of that metric."""
    from colavgym import stats as st

    masks = [st.sampled_kind_masks(r) for r in runs]
    kinds = [k for k in masks[0] if all(k in m for m in masks)]
    per = [
        [figures(subset(r, m[k]), config) for k in kinds]
        for r, m in zip(runs, masks, strict=True)
    ]
    out = {}
    for name, _h, _l in METRICS:
        cols = [j for j in range(len(kinds)) if all(p[j][name] for p in per)]
        values = [[p[j][name]["value"] for j in cols] for p in per]
        out[name] = np.array(values, float).reshape(len(runs), len(cols))
    return kinds, out


def iqm(scores: Mapping[str, np.ndarray]) -> dict[str, dict[str, Any] | None]:
    """rliable's interquartile mean over all (seed, kind) scores of each metric, with its
    stratified-bootstrap 95 % interval (seeds resampled within each kind)."""
    from rliable import library as rly
    from rliable import metrics

    out: dict[str, dict[str, Any] | None] = {}
    for m, x in scores.items():
        if x.size == 0:
            out[m] = None
            continue
        with warnings.catch_warnings():
            # arch's notice that its RandomState argument will change name: the
            # resamples are seeded all the same.
            warnings.filterwarnings(
                "ignore", "random_state is deprecated", FutureWarning
            )
            point, interval = rly.get_interval_estimates(
                {m: x},
                lambda s: np.array([metrics.aggregate_iqm(s)]),
                reps=BOOTSTRAP_REPS,
                random_state=np.random.RandomState(0),
            )
        out[m] = {
            "value": float(point[m][0]),
            "ci95": [float(interval[m][0, 0]), float(interval[m][1, 0])],
            "tasks": int(x.shape[1]),
        }
    return out


# --------------------------------------------------------------------- plots


def plot_learning_curves(
    curves: Mapping[tuple[str, int], dict[str, np.ndarray]],
    evals: Mapping[tuple[str, int], dict[str, np.ndarray] | None],
    path: Path,
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    colours = {"direct": "tab:red", "residual": "tab:blue"}
    for (v, s), c in curves.items():
        kw = {"color": colours[v], "alpha": 0.8, "lw": 1.2}
        label = f"ppo-{v}" if s == min(k[1] for k in curves if k[0] == v) else None
        axes[0].plot(c["steps"] / 1e3, 100 * c["collision"], label=label, **kw)
        axes[1].plot(c["steps"] / 1e3, 100 * c["success"], **kw)
        e = evals.get((v, s))
        if e is not None:
            axes[2].plot(e["steps"] / 1e3, e["return"], marker="o", ms=3, **kw)
    for ax in axes[:2]:
        ax.set_ylim(-2, 102)
    axes[0].set_ylabel("collision [% of training episodes]")
    axes[1].set_ylabel("success [% of training episodes]")
    axes[2].set_ylabel("evaluation mean return")
    for ax in axes:
        ax.set_xlabel("env steps [thousands]")
        ax.grid(alpha=0.3)
    axes[0].legend(title="one line per training seed")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_outcomes(
    table: Mapping[str, Mapping[str, Any]], suite: str, path: Path
) -> None:
    """Success, collision and evaluator violation per policy with their intervals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(table)
    shown = METRICS[:3]
    fig, ax = plt.subplots(figsize=(11, 3.8), constrained_layout=True)
    w = 0.8 / len(shown)
    for k, (m, head, _l) in enumerate(shown):
        vals = [table[n][m] for n in names]
        x = np.arange(len(names)) + (k - (len(shown) - 1) / 2) * w
        y = np.array([100 * v["value"] if v else np.nan for v in vals])
        lo = np.array([100 * v["ci95"][0] if v else np.nan for v in vals])
        hi = np.array([100 * v["ci95"][1] if v else np.nan for v in vals])
        ax.bar(x, y, w, label=head, yerr=[y - lo, hi - y], capsize=2)
    ax.set_xticks(np.arange(len(names)), names, rotation=20, ha="right")
    ax.set_ylabel("% of episodes (95 % interval)")
    ax.set_title(f"{suite} suite: rows of the table (learned: IQM over training seeds)")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------- page


def cell(m: str, v: Mapping[str, Any] | None) -> str:
    if v is None:
        return "n/a"
    lo, hi = v["ci95"]
    if m == "cross_track_rms":
        return f"{v['value']:.1f} [{lo:.1f}, {hi:.1f}]"
    return f"{100 * v['value']:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]"


def table_md(rows: Mapping[str, Mapping[str, Any]], *, lead: str = "policy") -> str:
    head = f"| {lead} | " + " | ".join(h for _m, h, _l in METRICS) + " |"
    rule = "|---|" + "---|" * len(METRICS)
    body = [
        f"| {name} | " + " | ".join(cell(m, r[m]) for m, _h, _l in METRICS) + " |"
        for name, r in rows.items()
    ]
    return "\n".join([head, rule, *body])


def write_page(res: Mapping[str, Any], docs: Path, fig_dir: Path) -> Path:
    rel = os.path.relpath(fig_dir, docs)
    a = res["args"]
    steps = res["steps_run"]
    lines = [
        "# Learned vs analytic: PPO against the reference policy",
        "",
        "<!-- Written by `make results` (tools/results.py); edits are overwritten. -->",
        "",
        "Generated by one command, `make results` "
        f"(here: `{res['command']}`), which took **{res['wall'] / 60:.1f} min** of wall "
        f"time on this machine ({res['cpus']} cores, shared with whatever else ran; "
        f"training {res['wall_train'] / 60:.1f} min, benches "
        f"{res['wall_bench'] / 60:.1f} min).",
        "",
        "## Setup",
        "",
        f"- **Training**: SB3 PPO with the project's settings "
        "(`examples/train_ppo.py`'s `ppo_hyperparameters`: `n_steps` 256, `batch_size` "
        "1024, 10 epochs, learning rate 3e-4, γ 0.99, λ 0.95, clip 0.2, MLP 128×128 per "
        f"head, rewards normalised) on `colavgym/Formation-v0` with {a['num_envs']} envs, "
        f"guidance action level, on the **colregs** suite's encounter kinds "
        f"({', '.join(res['colregs_kinds'])}). Two variants: **ppo-direct** learns the "
        "action; **ppo-residual** learns `clip(reference + 0.5·residual, -1, 1)` and "
        "sees the reference action. "
        f"{len(a['seeds'])} training seeds each ({', '.join(map(str, a['seeds']))}).",
        f"- **Budget: {a['steps']:,} env steps per run** asked "
        f"({min(steps.values()):,}–{max(steps.values()):,} run: PPO finishes its last "
        f"rollout of {a['num_envs']}×256 steps). That is small: the earlier runs of "
        f"issue 25 took {EARLIER['steps']:,} steps (31 min each here); their figures are "
        "below for comparison. These results say what this budget gives, not what PPO "
        "can reach.",
        f"- **Evaluation**: `colavgym.bench.run` on the same {a['episodes']} seeded "
        f"encounters for every policy (encounter j has seed {BENCH_SEED:,} + j, far from "
        "the training and EvalCallback seeds), deterministic actions, final models: the "
        "**colregs** suite (the training suite) and the **traffic** suite (multi-obstacle "
        "traffic, held out: never seen in training). Avoidability checks and the "
        "sensitivity re-runs are off (`colavgym bench` has them).",
        "- **Reference policies**: `baseline` (the CAA/NSB reference policy), `zero` "
        "(the path's LOS course at the desired speed, no avoidance) and `random` "
        "(uniform actions).",
        "- **Intervals** (95 %): for a single policy over episodes, Wilson score "
        "intervals for rates and a percentile-bootstrap interval (1000 resamples of the "
        "episodes) for the mean cross-track RMS. For the learned variants across training seeds, rliable's "
        "interquartile mean (IQM) over all (seed, encounter kind) scores, with "
        f"stratified-bootstrap intervals ({BOOTSTRAP_REPS} resamples of the seeds within "
        "each kind); the traffic suite has one kind, so there the IQM of "
        f"{len(a['seeds'])} seeds is their mean.",
        "- **Columns**: success (reached the goal without collision), collision, "
        "evaluator violation (share of the episodes the independent COLREGs evaluator "
        "scored with a judged violation), tension over working load (episodes whose "
        "cable tension exceeded `cable.working_load`), outside the distance band "
        "(episodes whose inter-vessel distance left [`sweep_limits.min_distance`, "
        "`sweep_limits.max_distance`]), cross-track RMS [m] of the barycenter (path "
        "following; lower is better). The statistics are those of "
        "[Episode statistics](statistics.md).",
        "",
    ]
    for suite in SUITES:
        r = res["suites"][suite]
        held = " (training suite)" if suite == "colregs" else " (held out)"
        lines += [
            f"## {suite} suite{held}",
            "",
            f"{a['episodes']} encounters per policy. Learned rows: IQM over "
            f"{len(a['seeds'])} training seeds (tasks: {r['tasks']}).",
            "",
            table_md(r["table"]),
            "",
            f"![{suite} outcomes]({rel}/outcomes_{suite}.png)",
            "",
            "Each training seed on its own (Wilson intervals over episodes):",
            "",
            table_md(r["per_seed"], lead="run"),
            "",
        ]
    lines += [
        "## Learning curves",
        "",
        f"Training episodes binned per {res['bin_steps']:,} env steps (collision and "
        "success shares of the episodes that ended in each bin), and the mean return of "
        f"SB3's EvalCallback ({a['eval_episodes']} episodes on other seeds, "
        "deterministic) — one line per training seed. The training shares are of the "
        "episodes that *ended* in a bin, with exploration noise: a collision ends an "
        "episode early, so collided episodes are over-represented (a policy that "
        "collides in a third of its encounters can show 90 % here), and a residual "
        "policy's long episodes make few per bin. The bench tables above are the "
        "measure; these curves show the trend.",
        "",
        f"![learning curves]({rel}/learning_curves.png)",
        "",
        "## The shipped policies",
        "",
        "`colavgym bench --policy ppo-direct --policy ppo-residual --policy baseline "
        "--out DIR` runs the policies below from an installed wheel, no training "
        "(they need `pip install 'colavgym[train]'` for SB3 and torch). Each is the "
        "training seed with the highest mean return at its last EvalCallback evaluation "
        "(not chosen on the bench encounters above); its files are in "
        "`colavgym/weights/`:",
        "",
        "| policy | training seed | env steps | model file | size [bytes] |",
        "|---|---|---|---|---|",
    ]
    for v, s in res["shipped"].items():
        lines.append(
            f"| ppo-{v} | {s['seed']} | {s['steps']:,} | `{s['file']}` | {s['bytes']:,} |"
        )
    lines += [
        "",
        "Each file is the SB3 policy alone (`ActorCriticPolicy.save`: the actor and "
        "critic MLPs, two hidden layers of 128 units each, float32, without the "
        "optimiser state that a full SB3 model zip adds); its metadata beside it "
        "(`ppo-*.json`) says how it is applied.",
        "",
        "## The earlier, longer runs",
        "",
        f"Issue 25's runs: {EARLIER['steps']:,} env steps of SB3 PPO (64 envs, one "
        "training seed, trained on every encounter kind, traffic included; 31 min each "
        f"on this machine), benched on {EARLIER['episodes']:,} colregs encounters. In "
        "training, direct PPO went from 100 % to 7 % collisions.",
        "",
        "| policy | collision | evaluator violation | outside the distance band | "
        "cross-track RMS [m] |",
        "|---|---|---|---|---|",
        *(
            f"| {p} | {c} % | {e} % | {b} % | {x} |"
            for p, c, e, b, x in EARLIER["rows"]
        ),
        "",
        "## Reproduce",
        "",
        "```",
        "make install",
        "make .venv/.train-installed",
        f"make results RESULTS_STEPS={a['steps']} RESULTS_SEEDS={','.join(map(str, a['seeds']))} "
        f"RESULTS_EPISODES={a['episodes']}",
        "```",
        "",
        "Everything behind this page (training runs, bench episodes, `results.json`) is "
        f"written to `{a['out']}/`.",
        "",
    ]
    path = docs / "results.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


# ---------------------------------------------------------------------- main


def log(message: str) -> None:
    print(f"results: {message}", file=sys.stderr, flush=True)


def ship(variant: str, seed: int, folder: Path, steps: int) -> dict[str, Any]:
    """Writes the run's policy (without the optimiser state) and its metadata into the
    package's weights as ``ppo-VARIANT``."""
    from stable_baselines3 import PPO

    WEIGHTS.mkdir(exist_ok=True)
    name = f"ppo-{variant}"
    meta = json.loads((folder / "policy.json").read_text(encoding="utf-8"))
    meta.update(
        steps_run=steps,
        selected_by="highest mean return at the last EvalCallback evaluation",
        made_by="make results (tools/results.py); docs/results.md",
    )
    PPO.load(folder / "model.zip", device="cpu").policy.save(
        str(WEIGHTS / f"{name}.pt")
    )
    (WEIGHTS / f"{name}.json").write_text(json.dumps(meta, indent=1) + "\n", "utf-8")
    return {
        "seed": seed,
        "steps": steps,
        "file": f"colavgym/weights/{name}.pt",
        "bytes": (WEIGHTS / f"{name}.pt").stat().st_size,
    }


def parse(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=200_000, help="env steps per run")
    p.add_argument("--seeds", default="1,2,3", help="training seeds, comma-separated")
    p.add_argument(
        "--episodes", type=int, default=500, help="bench encounters per suite"
    )
    p.add_argument(
        "--num-envs", type=int, default=16, help="training envs (default 16)"
    )
    p.add_argument(
        "--evals", type=int, default=5, help="EvalCallback evaluations per run"
    )
    p.add_argument("--eval-episodes", type=int, default=32)
    p.add_argument("--bench-envs", type=int, default=256)
    p.add_argument("--jobs", type=int, default=2, help="training runs at a time")
    p.add_argument("--out", default="out/results", metavar="DIR")
    p.add_argument("--docs", default=str(REPO / "docs"), metavar="DIR")
    p.add_argument("--no-ship", dest="ship", action="store_false")
    p.add_argument("--reuse", action="store_true", help="keep finished training runs")
    p.add_argument("--quiet", action="store_true", help="no bench progress bar")
    args = p.parse_args(argv)
    try:
        args.seeds = [int(s) for s in args.seeds.split(",")]
    except ValueError:
        p.error(f"--seeds {args.seeds!r} (expected integers separated by commas)")
    for what in ("steps", "episodes", "num_envs", "evals", "eval_episodes", "jobs"):
        if getattr(args, what) < 1:
            p.error(f"--{what.replace('_', '-')} {getattr(args, what)} (expected >= 1)")
    if len(set(args.seeds)) < len(args.seeds) or not args.seeds:
        p.error(f"--seeds {args.seeds} (expected distinct seeds)")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse(argv)
    for mod in ("stable_baselines3", "rliable", "matplotlib"):
        try:
            __import__(mod)
        except ImportError:
            log(f"{mod} is not installed (pip install 'colavgym[train,plot]')")
            return 2
    import torch

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    out, docs = Path(args.out), Path(args.docs)
    fig_dir = docs / "results-figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    folders = train_all(args, out / "runs")
    t_train = time.perf_counter() - t0
    steps = {k: steps_run(f) for k, f in folders.items()}
    # About CURVE_BINS bins of whole rollouts (num_envs × n_steps 256 env steps).
    rollout = args.num_envs * 256
    bin_steps = rollout * max(1, round(args.steps / (rollout * CURVE_BINS)))
    curves = {k: learning_curve(f, bin_steps) for k, f in folders.items()}
    evals = {k: evaluations(f) for k, f in folders.items()}
    plot_learning_curves(curves, evals, fig_dir / "learning_curves.png")

    t1 = time.perf_counter()
    suites: dict[str, Any] = {}
    for suite in SUITES:
        log(
            f"bench {suite}: {args.episodes} encounters × {len(REFERENCES) + len(folders)} policies"
        )
        result = bench_suite(suite, folders, args, out / f"bench-{suite}")
        config = result.summary["config"]
        by_name = {r.name: r.stats for r in result.runs}
        table = {n: figures(by_name[n], config) for n in REFERENCES}
        kinds: list[str] = []
        for v in VARIANTS:
            runs = [by_name[f"ppo-{v}/seed{s}"] for s in args.seeds]
            kinds, scores = kind_scores(runs, config)
            table[f"ppo-{v} (IQM)"] = iqm(scores)
        tasks = ", ".join(kinds)
        per_seed = {
            f"ppo-{v}/seed{s}": figures(by_name[f"ppo-{v}/seed{s}"], config)
            for v in VARIANTS
            for s in args.seeds
        }
        suites[suite] = {"table": table, "per_seed": per_seed, "tasks": tasks}
        plot_outcomes(table, suite, fig_dir / f"outcomes_{suite}.png")
    t_bench = time.perf_counter() - t1

    shipped = {}
    for v in VARIANTS:
        last = {
            s: (evals[(v, s)]["return"][-1] if evals[(v, s)] is not None else -np.inf)
            for s in args.seeds
        }
        best = max(args.seeds, key=lambda s: last[s])
        if args.ship:
            shipped[v] = ship(v, best, folders[(v, best)], steps[(v, best)])
        else:
            size = (folders[(v, best)] / "model.zip").stat().st_size
            shipped[v] = {
                "seed": best,
                "steps": steps[(v, best)],
                "file": "(not shipped)",
                "bytes": size,
            }
    from colavgym.bench import COLREGS_KINDS

    res = {
        "args": {**vars(args), "out": str(args.out)},
        "command": "python tools/results.py "
        + " ".join(sys.argv[1:] if argv is None else argv),
        "cpus": os.cpu_count(),
        "colregs_kinds": list(COLREGS_KINDS),
        "steps_run": {f"{v}-seed{s}": n for (v, s), n in steps.items()},
        "bin_steps": bin_steps,
        "suites": suites,
        "shipped": shipped,
        "wall_train": t_train,
        "wall_bench": t_bench,
    }
    res["wall"] = time.perf_counter() - t0
    page = write_page(res, docs, fig_dir)
    from colavgym import stats as st

    (out / "results.json").write_text(
        json.dumps(st.json_safe(res), indent=1, allow_nan=False), encoding="utf-8"
    )
    log(f"wrote {page} and {fig_dir}/ in {res['wall'] / 60:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
