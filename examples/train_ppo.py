"""Train Stable-Baselines3 PPO on a colavgym env through the native vector env, then
compare it with the reference policy in ``colavgym bench``.

Needs the ``train`` extra (``pip install 'colavgym[train]'``: stable-baselines3 with
torch, tensorboard, and tqdm + rich for the progress bar; see the README for the CPU or
CUDA torch build).

Train (from the repository root)::

    python examples/train_ppo.py --steps 1000000 --num-envs 64 --out out/ppo
    tensorboard --logdir out/ppo/tb

Evaluate on the same seeded encounters as the baselines (``COLAVGYM_PPO`` names the run
folder, default ``out/ppo``)::

    COLAVGYM_PPO=out/ppo colavgym bench --policy baseline --policy random \\
        --policy examples.train_ppo:policy --suite colregs --episodes 2000 --out out/bench_ppo

By default the agent learns a *residual* on the reference (CAA/NSB) policy,
``action = clip(reference + scale·residual, -1, 1)``, and sees the reference action in its
observation (``colavgym.sb3.ResidualVectorEnv``); ``--direct`` learns the action
itself. Episodes of ``--env-id`` (``colavgym/Formation-v0`` or
``colavgym/SingleUSV-v0``) are stepped by ``colavgym.sb3.SB3VecEnv`` with
same-step autoreset on ``--num-threads`` threads; rewards are normalised for training only
(SB3's ``VecNormalize``), so the saved policy needs no statistics.

Suites: training samples the encounters of ``--suite`` and ``EvalCallback`` those of
``--eval-suite``, named as ``colavgym bench --suite`` names them (``colregs``, the
default, ``traffic``, ``colregs-reactive``, ``traffic-reactive``, or encounter kinds,
comma-separated; ``colavgym.bench.suites.resolve_suite``). ``--eval-suite`` defaults to
``--suite``, and the bench command above evaluates on ``colregs`` too, so training,
evaluation and the bench see the same kinds of encounter (on other seeds); bench the
held-out suite (``--suite traffic``) separately. Both suites are in ``policy.json``.

Speed: the steps/s of a run depend mostly on PPO's update (10 epochs over each rollout),
not on the env, and on what else the cores run. A 1.31 M-step run (default settings) on 2
cores shared with other work ran at 0.7 k steps/s, PPO's update taking 78 % of the loop
and the env 7 %; the short run below ran at 1.3 k steps/s on the same 2 shared cores
(65 536 steps in 51 s, updates 76 % of the wall time; the process got about half a
core). Each rollout's line and the last line give the split of the wall time between
collecting rollouts (env steps and the policy's forward passes; evaluations run inside
rollouts and count there) and PPO's updates; measure your machine with::

    python examples/train_ppo.py --steps 65536 --no-tensorboard --eval-freq 0 \\
        --checkpoint-freq 0 --no-progress-bar --out out/ppo-speed

Threads: torch runs on ``--torch-threads`` (default 1). PPO's minibatches are small, so
more torch threads mostly contend with the env's threads; 1 is the default for that.

Feedback: after every rollout one line — env steps done of those requested, episodes,
the mean return, length, collision and success rate of the last 200 episodes, steps/s,
the rollout/update split — and one line per evaluation go to the terminal *and* to
``OUT/train.log`` (flushed per line, so ``tail -f`` follows a run whose output goes to a
file). SB3's progress bar (``--progress-bar``, default on) is drawn only when stdout is a
terminal; the lines print above it.

Writes into ``--out``: ``train.log`` (the lines above), ``model.zip`` (the final SB3
model), ``policy.json`` (how to apply it: mode, scale, observe_reference, env id, the
training and evaluation suites), ``learning_curve.csv`` (one row per finished training
episode — ``timesteps`` (total env steps when it ended), ``episode``, ``return``,
``length``, ``collision``, ``success``), ``tb/`` (TensorBoard: SB3's ``rollout/`` and
``train/`` scalars and ``eval/``), ``eval/`` and ``best/`` (``EvalCallback`` every
``--eval-freq`` steps: ``--eval-episodes`` episodes of ``--eval-suite`` on a separate
native vector env with its own seeds, deterministic actions; the best model so far as
``best/best_model.zip``), ``checkpoints/`` (every ``--checkpoint-freq`` steps).
``--no-progress-bar``, ``--no-tensorboard``, ``--eval-freq 0`` and
``--checkpoint-freq 0`` turn those off. The last line counts the env steps run
(``model.num_timesteps``: whole rollouts, so at least ``--steps``).

rl-zoo3 trains the same envs with its own script: ``examples/rl_zoo3/README.md``.
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import os
import sys
import time
import warnings
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np

#: Where :func:`policy` looks for the trained run unless ``COLAVGYM_PPO`` says otherwise.
DEFAULT_RUN = Path("out") / "ppo"


#: Discount factor of PPO and of the reward normalisation.
GAMMA = 0.99


def ppo_hyperparameters(
    direct: bool, n_steps: int = 256, batch_size: int = 1024
) -> dict[str, Any]:
    """PPO's keyword arguments (besides policy, env, seed and logging): the settings
    examples/rl_zoo3/ppo.yml gives rl-zoo3 with ``direct=True`` (a test keeps them equal).
    A residual policy starts with a smaller action noise (``log_std_init`` −1: std 0.37 of
    the [−1, 1] action range) so that it starts near the reference policy."""
    return {
        "n_steps": n_steps,
        "batch_size": batch_size,
        "n_epochs": 10,
        "learning_rate": 3e-4,
        "gamma": GAMMA,
        "gae_lambda": 0.95,
        "clip_range": 0.2,
        "ent_coef": 0.0,
        "policy_kwargs": {
            "net_arch": [128, 128],
            "log_std_init": 0.0 if direct else -1.0,
        },
    }


#: The suite training samples unless ``--suite`` says otherwise: the one
#: ``colavgym bench`` evaluates on by default.
DEFAULT_SUITE = "colregs"


def sampler_suite(spec: str) -> Any:
    """The env's ``suite`` keyword for the bench suite ``spec`` (``colregs``,
    ``traffic``, ``colregs-reactive``, ``traffic-reactive`` or encounter kinds,
    comma-separated): the same encounter kinds and sampler as ``colavgym bench --suite
    spec``. Raises ``ValueError`` for a suite of scenario files, which training does not
    sample."""
    from colavgym.bench.errors import BenchError
    from colavgym.bench.suites import resolve_suite

    try:
        suite = resolve_suite(spec)
    except BenchError as e:
        detail = str(e).removeprefix(f"--suite {spec!r}: ")
        raise ValueError(f"suite {spec!r}: {detail}") from None
    if not suite.sampled:
        raise ValueError(
            f"suite {spec!r} is a set of scenario files; training samples encounters "
            "(expected colregs, traffic, colregs-reactive, traffic-reactive or "
            "encounter kinds, comma-separated)"
        )
    return suite.sampler_option()


def make_env(
    num_envs: int,
    *,
    direct: bool,
    scale: float,
    suite: str = DEFAULT_SUITE,
    seed: int,
    env_id: str = "colavgym/Formation-v0",
    num_threads: int = 1,
) -> Any:
    """The SB3 VecEnv over the native vector env of ``env_id`` (residual unless
    ``direct``) sampling the encounters of the bench suite ``suite``, stepped on
    ``num_threads`` threads."""
    from colavgym.sb3 import SB3VecEnv

    # --8<-- [start:make_env]
    env = SB3VecEnv.make(
        env_id,
        num_envs,
        residual=not direct,
        scale=scale,
        observe_reference=not direct,
        num_threads=num_threads,
        suite=sampler_suite(suite),
    )
    # --8<-- [end:make_env]
    env.seed(seed)
    return env


def timing_text(steps: int, elapsed_s: float, rollout_s: float) -> str:
    """``(elapsed s, steps/s, rollouts % / updates %)`` of ``steps`` env steps run in
    ``elapsed_s`` seconds of which ``rollout_s`` collecting rollouts."""
    elapsed = max(elapsed_s, 1e-9)
    share = min(max(rollout_s / elapsed, 0.0), 1.0)
    return (
        f"({elapsed_s:7.1f} s, {steps / elapsed:6,.0f} steps/s, "
        f"rollouts {100 * share:3.0f}% / updates {100 * (1 - share):3.0f}%)"
    )


class Log:
    """Prints each line to the terminal and appends it to a log file, flushing both, so
    that a run's progress can be followed whatever stdout is."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.file = open(path, "w", encoding="utf-8")  # noqa: SIM115

    def __call__(self, line: str) -> None:
        print(line, flush=True)
        self.file.write(line + "\n")
        self.file.flush()

    def close(self) -> None:
        self.file.close()


def _curve_callback(path: Path, log: Log, total_steps: int, log_every: int = 1) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class LearningCurve(BaseCallback):
        """Writes one CSV row per finished episode; logs a summary per rollout with
        the progress and the wall time split between rollouts and PPO's updates."""

        def __init__(self) -> None:
            super().__init__()
            self.recent: deque[tuple[float, float, float, float]] = deque(maxlen=200)
            self.episodes = 0
            self.t0 = time.perf_counter()
            #: Wall time spent collecting rollouts (env steps and the policy's
            #: forward passes) [s]; the rest of the run is PPO's updates.
            self.rollout_s = 0.0
            self._rollout_t0 = self.t0
            self.file = open(path, "w", newline="", encoding="utf-8")  # noqa: SIM115
            self.csv = csv.writer(self.file)
            self.csv.writerow(
                ["timesteps", "episode", "return", "length", "collision", "success"]
            )
            self.rollouts = 0

        def _on_rollout_start(self) -> None:
            self._rollout_t0 = time.perf_counter()

        def _on_step(self) -> bool:
            for info in self.locals["infos"]:
                m = info.get("metrics")
                if m is None:
                    continue
                self.episodes += 1
                row = (
                    float(m["return"]),
                    float(m["length"]),
                    float(m["collision"] > 0),
                    float(m["success"] > 0),
                )
                self.recent.append(row)
                self.csv.writerow([self.num_timesteps, self.episodes, *row])
            return True

        def _on_rollout_end(self) -> None:
            now = time.perf_counter()
            self.rollout_s += now - self._rollout_t0
            self.rollouts += 1
            self.file.flush()
            if self.rollouts % log_every:
                return
            n = self.num_timesteps
            line = (
                f"{n:>9}/{total_steps} steps ({100 * n / total_steps:3.0f}%)  "
                f"{self.episodes:>6} episodes"
            )
            if self.recent:
                r = np.array(self.recent)
                line += (
                    f"  return {r[:, 0].mean():8.1f}  length {r[:, 1].mean():6.0f}  "
                    f"collision {100 * r[:, 2].mean():5.1f}%  "
                    f"success {100 * r[:, 3].mean():5.1f}%"
                )
            log(f"{line}  {self.timing(now)}")

        def timing(self, now: float) -> str:
            """Elapsed time, steps/s and the share of collecting rollouts so far."""
            return timing_text(self.num_timesteps, now - self.t0, self.rollout_s)

        def _on_training_end(self) -> None:
            self.file.close()

    return LearningCurve()


def _eval_logger(log: Log) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class EvalLine(BaseCallback):
        """Logs the result of each ``EvalCallback`` evaluation (its parent)."""

        def _on_step(self) -> bool:
            parent = self.parent
            if parent is not None:
                log(
                    f"{self.num_timesteps:>9} steps  evaluation: mean return "
                    f"{parent.last_mean_reward:8.1f} over {parent.n_eval_episodes} "
                    f"episodes (best {parent.best_mean_reward:8.1f})"
                )
            return True

    return EvalLine()


def _callbacks(args: argparse.Namespace, out: Path, log: Log) -> list[Any]:
    """The learning curve, ``EvalCallback`` on its own native vector env and
    ``CheckpointCallback``, as ``args`` asks; frequencies in env steps."""
    from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    callbacks = [_curve_callback(out / "learning_curve.csv", log, args.steps)]
    # SB3 counts callback frequencies in vector-env steps: num_envs env steps each.
    per_call = args.num_envs
    if args.eval_freq > 0:
        eval_envs = min(args.eval_episodes, args.num_envs)
        eval_env = make_env(
            eval_envs,
            direct=args.direct,
            scale=args.scale,
            suite=args.eval_suite or args.suite,
            seed=args.seed + 1_000_003,  # other encounters than the training ones
            env_id=args.env_id,
            num_threads=args.num_threads,
        )
        # The same wrappers as training (VecNormalize only scales rewards, and not here),
        # so EvalCallback's statistics sync finds its counterpart.
        eval_env = VecNormalize(
            VecMonitor(eval_env), training=False, norm_obs=False, norm_reward=False
        )
        callbacks.append(
            EvalCallback(
                eval_env,
                n_eval_episodes=args.eval_episodes,
                eval_freq=max(1, args.eval_freq // per_call),
                log_path=str(out / "eval"),
                best_model_save_path=str(out / "best"),
                deterministic=True,
                verbose=0,
                callback_after_eval=_eval_logger(log),
            )
        )
    if args.checkpoint_freq > 0:
        callbacks.append(
            CheckpointCallback(
                save_freq=max(1, args.checkpoint_freq // per_call),
                save_path=str(out / "checkpoints"),
                name_prefix="ppo",
            )
        )
    return callbacks


def train(args: argparse.Namespace) -> int:
    try:
        import torch
        from stable_baselines3 import PPO
        from stable_baselines3.common.vec_env import VecMonitor, VecNormalize
    except ImportError:
        print(
            "train_ppo: stable-baselines3 is not installed (pip install "
            "'colavgym[train]')",
            file=sys.stderr,
        )
        return 2
    missing = [
        (flag, mod)
        for flag, mod, wanted in (
            ("--tensorboard", "tensorboard", args.tensorboard),
            ("--progress-bar", "tqdm", args.progress_bar),
            ("--progress-bar", "rich", args.progress_bar),
        )
        if wanted and importlib.util.find_spec(mod) is None
    ]
    if missing:
        flag, mod = missing[0]
        print(
            f"train_ppo: {flag} needs {mod}, which is not installed (pip install "
            f"'colavgym[train]', or pass --no-{flag[2:]})",
            file=sys.stderr,
        )
        return 2
    for flag, spec in (("--suite", args.suite), ("--eval-suite", args.eval_suite)):
        try:  # a bad suite fails before anything is written
            if spec is not None:
                sampler_suite(spec)
        except ValueError as e:
            print(f"train_ppo: {flag}: {e}", file=sys.stderr)
            return 2
    eval_suite = args.eval_suite or args.suite
    torch.set_num_threads(args.torch_threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    log = Log(out / "train.log")
    # --8<-- [start:model]
    venv = make_env(
        args.num_envs,
        direct=args.direct,
        scale=args.scale,
        suite=args.suite,
        seed=args.seed,
        env_id=args.env_id,
        num_threads=args.num_threads,
    )
    # SB3VecEnv already reports `episode` infos; VecMonitor keeps EvalCallback's check
    # for a Monitor quiet and matches the eval env's wrappers.
    env = VecNormalize(VecMonitor(venv), norm_obs=False, norm_reward=True, gamma=GAMMA)
    model = PPO(
        "MlpPolicy",
        env,
        **ppo_hyperparameters(
            direct=args.direct, n_steps=args.n_steps, batch_size=args.batch_size
        ),
        seed=args.seed,
        device="cpu",
        tensorboard_log=str(out / "tb") if args.tensorboard else None,
        verbose=0,
    )
    # --8<-- [end:model]
    meta = {
        "env_id": args.env_id,
        "mode": "direct" if args.direct else "residual",
        "scale": args.scale,
        "observe_reference": not args.direct,
        "steps": args.steps,
        "num_envs": args.num_envs,
        "suite": args.suite,
        "eval_suite": eval_suite,
        "seed": args.seed,
    }
    (out / "policy.json").write_text(json.dumps(meta, indent=1), encoding="utf-8")
    log(
        f"train_ppo: {meta['mode']} PPO on {args.env_id}, {args.steps} steps on "
        f"{args.num_envs} envs; training suite {args.suite!r}, evaluation suite "
        f"{eval_suite!r}"
        + (
            f" every {args.eval_freq} steps"
            if args.eval_freq > 0
            else " (no evaluation)"
        )
        + f"; log {out / 'train.log'}"
    )
    callbacks = _callbacks(args, out, log)
    # The bar only where it can be drawn: rich draws nothing into a file until the end.
    progress_bar = args.progress_bar and sys.stdout.isatty()
    with warnings.catch_warnings():
        # SB3's progress bar is tqdm's rich front end, which warns that it is
        # experimental on every start; that says nothing about this run.
        warnings.filterwarnings("ignore", message="rich is experimental")
        try:
            model.learn(
                total_timesteps=args.steps,
                callback=callbacks,
                tb_log_name="ppo",
                progress_bar=progress_bar,
            )
        finally:
            # The learning curve's file, also when training stops early.
            callbacks[0].file.close()
    model.save(out / "model.zip")
    curve = callbacks[0]
    log(
        f"trained {model.num_timesteps} steps ({args.steps} requested) "
        f"{curve.timing(time.perf_counter())}; wrote {out / 'model.zip'}, "
        f"{out / 'policy.json'}, {out / 'learning_curve.csv'}"
    )
    log.close()
    env.close()
    return 0


# --------------------------------------------------------------------- inference

_loaded: dict[str, Any] = {}


def load(run: str | os.PathLike[str] | None = None) -> Any:
    """The trained policy of the run folder ``run`` (default ``$COLAVGYM_PPO`` or
    ``out/ppo``) as a bench policy (``colavgym.trained.load_model``)."""
    folder = Path(run or os.environ.get("COLAVGYM_PPO") or DEFAULT_RUN)
    key = str(folder.resolve())
    if key not in _loaded:
        from colavgym.trained import load_model

        meta_path = folder / "policy.json"
        if not meta_path.is_file():
            raise FileNotFoundError(
                f"no trained run in {str(folder)!r} (expected policy.json and "
                "model.zip: run examples/train_ppo.py --out DIR, set COLAVGYM_PPO=DIR)"
            )
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
        _loaded[key] = load_model(folder / "model.zip", meta, name=str(folder))
    return _loaded[key]


def policy(obs: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """``colavgym bench --policy examples.train_ppo:policy``: batched observations and
    the reference actions → actions of the trained agent."""
    from colavgym.policies import takes_reference

    fn = load()
    return fn(obs, reference) if takes_reference(fn) else fn(obs)


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} (expected at least 1)")
    return value


def _non_negative(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} (expected 0 or more)")
    return value


def main(argv: list[str] | None = None) -> int:
    from colavgym import ENV_IDS

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env-id", default="colavgym/Formation-v0", choices=ENV_IDS)
    p.add_argument("--steps", type=_positive, default=1_000_000, help="env steps")
    p.add_argument("--num-envs", type=_positive, default=64)
    p.add_argument(
        "--num-threads",
        type=_positive,
        default=1,
        help="threads stepping the native vector env (default 1)",
    )
    p.add_argument(
        "--torch-threads",
        type=_positive,
        default=1,
        help="torch.set_num_threads (default 1: faster for PPO's small minibatches)",
    )
    p.add_argument(
        "--tensorboard",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="log to OUT/tb (default on)",
    )
    p.add_argument(
        "--progress-bar",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="SB3's progress bar when stdout is a terminal (default on); a line per "
        "rollout is printed and logged to OUT/train.log either way",
    )
    p.add_argument(
        "--eval-freq",
        type=_non_negative,
        default=100_000,
        metavar="STEPS",
        help="evaluate every STEPS env steps (default 100000; 0: never)",
    )
    p.add_argument("--eval-episodes", type=_positive, default=64)
    p.add_argument(
        "--checkpoint-freq",
        type=_non_negative,
        default=250_000,
        metavar="STEPS",
        help="save OUT/checkpoints/ every STEPS env steps (default 250000; 0: never)",
    )
    p.add_argument(
        "--n-steps", type=int, default=256, help="PPO rollout length per env"
    )
    p.add_argument("--batch-size", type=int, default=1024)
    p.add_argument(
        "--scale", type=float, default=0.5, help="residual scale (default 0.5)"
    )
    p.add_argument(
        "--direct", action="store_true", help="learn the action, not a residual"
    )
    p.add_argument(
        "--suite",
        default=DEFAULT_SUITE,
        help="training encounters, as colavgym bench --suite names them: colregs "
        "(default), traffic, colregs-reactive, traffic-reactive or encounter kinds, "
        "comma-separated",
    )
    p.add_argument(
        "--eval-suite",
        default=None,
        help="evaluation encounters, named as --suite (default: the training suite)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=str(DEFAULT_RUN), metavar="DIR")
    return train(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
