"""Train Stable-Baselines3 PPO on ``colavgym/Formation-v0`` through the native vector env,
then compare it with the reference policy in ``colavgym bench``.

Needs the ``train`` extra (``pip install 'colavgym[train]'``: stable-baselines3, torch).

Train (from the repository root)::

    python examples/train_ppo.py --steps 1000000 --num-envs 64 --out out/ppo

Evaluate on the same seeded encounters as the baselines (``COLAVGYM_PPO`` names the run
folder, default ``out/ppo``)::

    COLAVGYM_PPO=out/ppo colavgym bench --policy baseline --policy random \\
        --policy examples.train_ppo:policy --suite colregs --episodes 2000 --out out/bench_ppo

By default the agent learns a *residual* on the reference (CAA/NSB) policy,
``action = clip(reference + scale·residual, -1, 1)``, and sees the reference action in its
observation (:class:`colavgym.sb3.ResidualVectorEnv`); ``--direct`` learns the action
itself. Episodes are sampled encounters of every kind (``--suite`` to change), stepped by
:class:`colavgym.sb3.SB3VecEnv` with same-step autoreset; rewards are normalised for
training only (SB3's ``VecNormalize``), so the saved policy needs no statistics.

Writes into ``--out``: ``model.zip`` (the SB3 model), ``policy.json`` (how to apply it:
mode, scale, observe_reference, env id) and ``learning_curve.csv``: one row per finished
training episode — ``timesteps`` (total env steps when it ended), ``episode``,
``return``, ``length``, ``collision``, ``success`` — summarised on stdout after every
rollout (mean of the last 200 episodes).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np

#: Where :func:`policy` looks for the trained run unless ``COLAVGYM_PPO`` says otherwise.
DEFAULT_RUN = Path("out") / "ppo"


def make_env(
    num_envs: int, *, direct: bool, scale: float, suite: str | None, seed: int
) -> Any:
    """The SB3 VecEnv over the native vector env (residual unless ``direct``)."""
    from colavgym.sb3 import SB3VecEnv

    kwargs: dict[str, Any] = {"num_threads": min(2, os.cpu_count() or 1)}
    if suite:
        kwargs["suite"] = suite.split(",")
    env = SB3VecEnv.make(
        "colavgym/Formation-v0",
        num_envs,
        residual=not direct,
        scale=scale,
        observe_reference=not direct,
        **kwargs,
    )
    env.seed(seed)
    return env


def _curve_callback(path: Path, log_every: int) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class LearningCurve(BaseCallback):
        """Writes one CSV row per finished episode; prints a summary per rollout."""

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
                print(
                    f"{self.num_timesteps:>9} steps  {self.episodes:>6} episodes  "
                    f"return {r[:, 0].mean():8.1f}  length {r[:, 1].mean():6.0f}  "
                    f"collision {100 * r[:, 2].mean():5.1f}%  "
                    f"success {100 * r[:, 3].mean():5.1f}%  "
                    f"({time.perf_counter() - self.t0:6.0f} s)",
                    flush=True,
                )

        def _on_training_end(self) -> None:
            self.file.close()

    return LearningCurve()


def train(args: argparse.Namespace) -> int:
    try:
        import torch
        from stable_baselines3 import PPO
        from stable_baselines3.common.vec_env import VecNormalize
    except ImportError:
        print(
            "train_ppo: stable-baselines3 is not installed (pip install "
            "'colavgym[train]')",
            file=sys.stderr,
        )
        return 2
    torch.set_num_threads(min(2, os.cpu_count() or 1))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    venv = make_env(
        args.num_envs,
        direct=args.direct,
        scale=args.scale,
        suite=args.suite,
        seed=args.seed,
    )
    env = VecNormalize(venv, norm_obs=False, norm_reward=True, gamma=0.99)
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=args.n_steps,
        batch_size=args.batch_size,
        n_epochs=10,
        learning_rate=3e-4,
        gamma=0.99,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.0,
        policy_kwargs={
            "net_arch": [128, 128],
            "log_std_init": -1.0 if not args.direct else 0.0,
        },
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    meta = {
        "env_id": "colavgym/Formation-v0",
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
    model.learn(
        total_timesteps=args.steps,
        callback=_curve_callback(out / "learning_curve.csv", 1),
    )
    model.save(out / "model.zip")
    print(
        f"trained {args.steps} steps in {time.perf_counter() - t0:.0f} s; wrote "
        f"{out / 'model.zip'}, {out / 'policy.json'}, {out / 'learning_curve.csv'}",
        flush=True,
    )
    env.close()
    return 0


# --------------------------------------------------------------------- inference

_loaded: dict[str, Any] = {}


def load(run: str | os.PathLike[str] | None = None) -> Any:
    """The trained policy of the run folder ``run`` (default ``$COLAVGYM_PPO`` or
    ``out/ppo``) as a bench policy ``fn(obs, reference)``."""
    folder = Path(run or os.environ.get("COLAVGYM_PPO") or DEFAULT_RUN)
    key = str(folder.resolve())
    if key not in _loaded:
        from colavgym.sb3 import ResidualPolicy
        from stable_baselines3 import PPO

        meta_path = folder / "policy.json"
        if not meta_path.is_file():
            raise FileNotFoundError(
                f"no trained run in {str(folder)!r} (expected policy.json and "
                "model.zip: run examples/train_ppo.py --out DIR, set COLAVGYM_PPO=DIR)"
            )
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
        model = PPO.load(folder / "model.zip", device="cpu")
        if meta["mode"] == "residual":
            _loaded[key] = ResidualPolicy(
                model, scale=meta["scale"], observe_reference=meta["observe_reference"]
            )
        else:
            _loaded[key] = lambda obs, reference: np.clip(
                model.predict(obs, deterministic=True)[0], -1.0, 1.0
            )
    return _loaded[key]


def policy(obs: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """``colavgym bench --policy examples.train_ppo:policy``: batched observations and
    the reference actions → actions of the trained agent."""
    return load()(obs, reference)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=1_000_000, help="env steps")
    p.add_argument("--num-envs", type=int, default=64)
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
