"""Train RLlib PPO (the new API stack: env runners, RLModules, learners) on colavgym.

Needs the ``rllib`` extra (``pip install 'colavgym[rllib]'``: Ray/RLlib, torch,
PettingZoo).

Single agent — the formation as one agent, through the **native vector env** on every
env runner (one Rust batch of ``--envs-per-runner`` episodes per runner, stepped by
``--env-threads`` threads; not gymnasium's SyncVectorEnv of single envs)::

    python examples/train_rllib.py --iterations 100 --env-runners 2 --envs-per-runner 64

Multi-agent — ``odin`` and ``frigg`` as two agents with a policy each, on the PettingZoo
env ``colavgym.multiagent.parallel_env`` wrapped by RLlib's ``ParallelPettingZooEnv``::

    python examples/train_rllib.py --multi-agent --iterations 100

Registration, so that the env runners — Ray worker processes that never ran the driver's
``import colavgym`` — import colavgym themselves:

- single agent: the env id ``"colavgym:colavgym/Formation-v0"`` (gymnasium's
  ``module:id`` form: ``gymnasium.make_vec`` imports the module ``colavgym``, which
  registers the ids, before it looks the id up) with
  ``gym_env_vectorize_mode="vector_entry_point"``, so that ``gymnasium.make_vec`` builds
  the id's registered vector env, the native one; the plain id
  ``"colavgym/Formation-v0"`` fails on the workers (not registered there);
- multi-agent: ``ray.tune.register_env`` with a creator (:func:`make_multiagent`) that
  imports ``colavgym.multiagent`` when a runner calls it.

``env_config`` holds the keyword arguments of ``gymnasium.make("colavgym/Formation-v0",
...)`` (``action_level``, ``suite``, ``reward``, any EnvConfig field), passed to every
runner's env; ``--suite`` (default ``colregs``, the suite ``colavgym bench`` evaluates on)
takes the bench's suite names. One line per training iteration: env steps so far,
episodes finished, mean return and length, elapsed time.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Any

#: The single-agent env: the module ``colavgym`` is imported by gymnasium on each runner.
ENV_ID = "colavgym:colavgym/Formation-v0"
#: The name the multi-agent creator is registered under (``ray.tune.register_env``).
MULTIAGENT_ENV = "colavgym-formation-multiagent"


def make_multiagent(env_config: dict[str, Any]) -> Any:
    """The RLlib env of one formation as two agents, built on the runner that calls
    it (the PettingZoo env of ``colavgym.multiagent``; ``env_config``: its keyword
    arguments)."""
    import colavgym.multiagent
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

    return ParallelPettingZooEnv(colavgym.multiagent.parallel_env(**dict(env_config)))


def _ppo(
    *,
    env_runners: int,
    envs_per_runner: int,
    batch: int,
    minibatch: int,
    epochs: int,
    hidden: int,
    seed: int,
) -> Any:
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    return (
        PPOConfig()
        .framework("torch")
        .env_runners(
            num_env_runners=env_runners,
            num_envs_per_env_runner=envs_per_runner,
            num_cpus_per_env_runner=1,
        )
        .learners(num_learners=0)
        .training(
            train_batch_size_per_learner=batch,
            minibatch_size=minibatch,
            num_epochs=epochs,
            lr=3e-4,
            gamma=0.99,
            lambda_=0.95,
            clip_param=0.2,
        )
        .rl_module(
            model_config=DefaultModelConfig(
                fcnet_hiddens=[hidden, hidden], fcnet_activation="tanh"
            )
        )
        .debugging(seed=seed)
    )


def single_agent_config(
    env_config: dict[str, Any] | None = None,
    *,
    env_runners: int = 2,
    envs_per_runner: int = 64,
    env_threads: int = 1,
    batch: int = 8192,
    minibatch: int = 1024,
    epochs: int = 10,
    hidden: int = 128,
    seed: int = 0,
) -> Any:
    """PPO on ``colavgym/Formation-v0``: the native vector env of ``envs_per_runner``
    episodes on each of ``env_runners`` runners (0: the driver samples itself)."""
    # --8<-- [start:single]
    return (
        _ppo(
            env_runners=env_runners,
            envs_per_runner=envs_per_runner,
            batch=batch,
            minibatch=minibatch,
            epochs=epochs,
            hidden=hidden,
            seed=seed,
        )
        .environment(
            ENV_ID, env_config={"num_threads": env_threads, **(env_config or {})}
        )
        .env_runners(gym_env_vectorize_mode="vector_entry_point")
    )
    # --8<-- [end:single]


def multi_agent_config(
    env_config: dict[str, Any] | None = None,
    *,
    env_runners: int = 2,
    envs_per_runner: int = 8,
    batch: int = 8192,
    minibatch: int = 1024,
    epochs: int = 10,
    hidden: int = 128,
    seed: int = 0,
) -> Any:
    """Multi-agent PPO on the formation, one policy per vessel (``odin``,
    ``frigg``, ``colavgym.multiagent.AGENTS``)."""
    from colavgym.multiagent import AGENTS
    from ray.tune.registry import register_env

    register_env(MULTIAGENT_ENV, make_multiagent)
    return (
        _ppo(
            env_runners=env_runners,
            envs_per_runner=envs_per_runner,
            batch=batch,
            minibatch=minibatch,
            epochs=epochs,
            hidden=hidden,
            seed=seed,
        )
        .environment(MULTIAGENT_ENV, env_config=dict(env_config or {}))
        .multi_agent(
            policies=set(AGENTS),
            policy_mapping_fn=lambda agent_id, episode, **kw: agent_id,
        )
    )


def train(config: Any, iterations: int, *, log: bool = True) -> list[dict[str, float]]:
    """Builds the algorithm of ``config`` and trains it ``iterations`` times; per
    iteration: ``episodes`` finished (in that iteration), their mean ``return`` and
    ``length`` (NaN while none has finished) and the ``env_steps`` sampled so far."""
    from ray.rllib.utils.metrics import (
        ENV_RUNNER_RESULTS,
        EPISODE_LEN_MEAN,
        EPISODE_RETURN_MEAN,
        NUM_ENV_STEPS_SAMPLED_LIFETIME,
        NUM_EPISODES,
    )

    algo = config.build_algo()
    rows = []
    t0 = time.perf_counter()
    try:
        for it in range(iterations):
            res = algo.train()[ENV_RUNNER_RESULTS]
            row = {
                "episodes": float(res.get(NUM_EPISODES, 0)),
                "return": float(res.get(EPISODE_RETURN_MEAN, math.nan)),
                "length": float(res.get(EPISODE_LEN_MEAN, math.nan)),
                "env_steps": float(res.get(NUM_ENV_STEPS_SAMPLED_LIFETIME, 0)),
            }
            rows.append(row)
            if log:
                print(
                    f"iteration {it + 1:>4}  {row['env_steps']:>9.0f} env steps  "
                    f"{row['episodes']:>5.0f} episodes  return {row['return']:9.2f}  "
                    f"length {row['length']:6.1f}  "
                    f"({time.perf_counter() - t0:6.0f} s)",
                    flush=True,
                )
    finally:
        algo.stop()
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--multi-agent", action="store_true", help="odin and frigg apart")
    p.add_argument("--iterations", type=int, default=100)
    p.add_argument("--env-runners", type=int, default=2)
    p.add_argument(
        "--envs-per-runner",
        type=int,
        default=None,
        help="episodes per runner (default 64; multi-agent: 8 PettingZoo envs)",
    )
    p.add_argument(
        "--env-threads", type=int, default=1, help="native env threads per runner"
    )
    p.add_argument("--batch", type=int, default=8192, help="env steps per iteration")
    p.add_argument("--minibatch", type=int, default=1024)
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument(
        "--suite",
        default="colregs",
        help="training encounters, as colavgym bench --suite names them: colregs "
        "(default, what the bench evaluates on), traffic, colregs-reactive, "
        "traffic-reactive or encounter kinds, comma-separated",
    )
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    from colavgym.bench.errors import BenchError
    from colavgym.bench.suites import resolve_suite

    try:
        suite = resolve_suite(args.suite)
    except BenchError as e:
        print(f"train_rllib: {e}", file=sys.stderr)
        return 2
    if not suite.sampled:
        print(
            f"train_rllib: --suite {args.suite!r} is a set of scenario files; training "
            "samples encounters (expected a sampled suite or encounter kinds)",
            file=sys.stderr,
        )
        return 2
    try:
        import ray  # noqa: F401
        from ray.rllib.algorithms.ppo import PPOConfig  # noqa: F401
    except ImportError:
        print(
            "train_rllib: Ray/RLlib is not installed (pip install 'colavgym[rllib]')",
            file=sys.stderr,
        )
        return 2
    env_config: dict[str, Any] = {"suite": suite.sampler_option()}
    common = {
        "env_runners": args.env_runners,
        "batch": args.batch,
        "minibatch": args.minibatch,
        "epochs": args.epochs,
        "seed": args.seed,
    }
    if args.multi_agent:
        config = multi_agent_config(
            env_config, envs_per_runner=args.envs_per_runner or 8, **common
        )
    else:
        config = single_agent_config(
            env_config,
            envs_per_runner=args.envs_per_runner or 64,
            env_threads=args.env_threads,
            **common,
        )
    train(config, args.iterations)
    return 0


if __name__ == "__main__":
    sys.exit(main())
