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
observation (:class:`colavgym.sb3.ResidualVectorEnv`); ``--direct`` learns the action
itself. Episodes are sampled encounters of every kind (``--suite`` to change) of
``--env-id`` (``colavgym/Formation-v0`` or ``colavgym/SingleUSV-v0``), stepped by
:class:`colavgym.sb3.SB3VecEnv` with same-step autoreset on ``--num-threads`` threads;
rewards are normalised for training only (SB3's ``VecNormalize``), so the saved policy
needs no statistics.

Threads: torch runs on ``--torch-threads`` (default 1). PPO's minibatches are small, so
more torch threads mostly contend with the env's threads: on a loaded 2-core machine PPO
ran at 470–1 500 steps/s with 2 torch threads against 13–15 k steps/s with 1.

Writes into ``--out``: ``model.zip`` (the final SB3 model), ``policy.json`` (how to apply
it: mode, scale, observe_reference, env id), ``learning_curve.csv`` (one row per finished
training episode — ``timesteps`` (total env steps when it ended), ``episode``,
``return``, ``length``, ``collision``, ``success`` — summarised after every rollout,
mean of the last 200 episodes, in ``progress.log`` and, unless the progress bar is on,
on stdout), ``tb/``
(TensorBoard: SB3's ``rollout/`` and ``train/`` scalars and ``eval/``), ``eval/`` and
``best/`` (``EvalCallback`` every ``--eval-freq`` steps: ``--eval-episodes`` episodes on
a separate native vector env with its own seeds, deterministic actions; the best model
so far as ``best/best_model.zip``), ``checkpoints/`` (every ``--checkpoint-freq`` steps).
``--no-progress-bar``, ``--no-tensorboard``, ``--eval-freq 0`` and
``--checkpoint-freq 0`` turn those off.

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


def make_env(
    num_envs: int,
    *,
    direct: bool,
    scale: float,
    suite: str | None,
    seed: int,
    env_id: str = "colavgym/Formation-v0",
    num_threads: int = 1,
) -> Any:
    """The SB3 VecEnv over the native vector env of ``env_id`` (residual unless
    ``direct``), stepped on ``num_threads`` threads."""
    from colavgym.sb3 import SB3VecEnv

    kwargs: dict[str, Any] = {"num_threads": num_threads}
    if suite:
        kwargs["suite"] = suite.split(",")
    env = SB3VecEnv.make(
        env_id,
        num_envs,
        residual=not direct,
        scale=scale,
        observe_reference=not direct,
        **kwargs,
    )
    env.seed(seed)
    return env


def _curve_callback(
    path: Path, log_every: int, quiet: bool = False, log: Path | None = None
) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class LearningCurve(BaseCallback):
        """Writes one CSV row per finished episode; a summary per rollout goes to
        ``log`` (always) and to stdout (unless ``quiet``)."""

        def __init__(self) -> None:
            super().__init__()
            self.recent: deque[tuple[float, float, float, float]] = deque(maxlen=200)
            self.episodes = 0
            self.t0 = time.perf_counter()
            self.file = open(path, "w", newline="", encoding="utf-8")  # noqa: SIM115
            self.csv = csv.writer(self.file)
            self.csv.writerow(
                ["timesteps", "episode", "return", "length", "collision", "success"]
            )
            self.rollouts = 0
            self.log = open(log, "w", encoding="utf-8") if log else None  # noqa: SIM115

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
            self.rollouts += 1
            self.file.flush()
            if self.recent and self.rollouts % log_every == 0:
                r = np.array(self.recent)
                line = (
                    f"{self.num_timesteps:>9} steps  {self.episodes:>6} episodes  "
                    f"return {r[:, 0].mean():8.1f}  length {r[:, 1].mean():6.0f}  "
                    f"collision {100 * r[:, 2].mean():5.1f}%  "
                    f"success {100 * r[:, 3].mean():5.1f}%  "
                    f"({time.perf_counter() - self.t0:6.0f} s)"
                )
                if not quiet:
                    print(line, flush=True)
                if self.log is not None:
                    print(line, file=self.log, flush=True)

        def _on_training_end(self) -> None:
            self.close()

        def close(self) -> None:
            self.file.close()
            if self.log is not None:
                self.log.close()

    return LearningCurve()


def _callbacks(args: argparse.Namespace, out: Path) -> list[Any]:
    """The learning curve, ``EvalCallback`` on its own native vector env and
    ``CheckpointCallback``, as ``args`` asks; frequencies in env steps."""
    from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    callbacks = [
        _curve_callback(
            out / "learning_curve.csv",
            1,
            quiet=args.progress_bar,
            log=out / "progress.log",
        )
    ]
    # SB3 counts callback frequencies in vector-env steps: num_envs env steps each.
    per_call = args.num_envs
    if args.eval_freq > 0:
        eval_envs = min(args.eval_episodes, args.num_envs)
        eval_env = make_env(
            eval_envs,
            direct=args.direct,
            scale=args.scale,
            suite=args.suite,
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
    torch.set_num_threads(args.torch_threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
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
    meta = {
        "env_id": args.env_id,
        "mode": "direct" if args.direct else "residual",
        "scale": args.scale,
        "observe_reference": not args.direct,
        "steps": args.steps,
        "num_envs": args.num_envs,
        "suite": args.suite,
        "seed": args.seed,
    }
    (out / "policy.json").write_text(json.dumps(meta, indent=1), encoding="utf-8")
    t0 = time.perf_counter()
    callbacks = _callbacks(args, out)
    with warnings.catch_warnings():
        # SB3's progress bar is tqdm's rich front end, which warns that it is
        # experimental on every start; that says nothing about this run.
        warnings.filterwarnings("ignore", message="rich is experimental")
        try:
            model.learn(
                total_timesteps=args.steps,
                callback=callbacks,
                tb_log_name="ppo",
                progress_bar=args.progress_bar,
            )
        finally:
            # The learning curve's files, also when training stops early.
            callbacks[0].close()
    model.save(out / "model.zip")
    # PPO runs whole rollouts (num_envs × n_steps env steps each): the steps run, not
    # the steps asked for.
    wall = time.perf_counter() - t0
    print(
        f"trained {model.num_timesteps} steps ({args.steps} asked) in {wall:.0f} s "
        f"({model.num_timesteps / wall:,.0f} steps/s); wrote "
        f"{out / 'model.zip'}, {out / 'policy.json'}, {out / 'learning_curve.csv'}",
        flush=True,
    )
    env.close()
    return 0


# --------------------------------------------------------------------- inference

_loaded: dict[str, Any] = {}


def load(run: str | os.PathLike[str] | None = None) -> Any:
    """The trained policy of the run folder ``run`` (default ``$COLAVGYM_PPO`` or
    ``out/ppo``) as a bench policy (:func:`colavgym.trained.load_model`)."""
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
        help="SB3's progress bar (default on; off prints a line per rollout)",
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
        "--suite", default=None, help="encounter kinds, comma-separated (default: all)"
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=str(DEFAULT_RUN), metavar="DIR")
    return train(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
