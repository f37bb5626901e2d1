"""A CleanRL-style rollout loop on the native vector env with ``autoreset_mode="same_step"``.

With same-step autoreset the observation returned for a finished env is already the first
observation of its next episode; the last observation of the finished episode is in
``infos["final_obs"]`` (masked by ``infos["_final_obs"]``). A value-bootstrapping learner
uses it for truncated episodes, as below. The policy here is the reference (CAA/NSB)
policy; swap in your agent's actions.

    python examples/cleanrl_loop.py --num-envs 64 --steps 200
"""

from __future__ import annotations

import argparse

import colavgym  # noqa: F401  (registers the ids)
import gymnasium as gym
import numpy as np


def rollout(num_envs: int, steps: int, seed: int = 0) -> dict[str, float]:
    """Steps ``num_envs`` envs ``steps`` times; returns the episodes finished and their
    mean return, and the number of truncated steps whose final observation was read."""
    envs = gym.make_vec(
        "colavgym/Formation-v0", num_envs=num_envs, autoreset_mode="same_step"
    )
    obs, _ = envs.reset(seed=seed)
    returns = np.zeros(num_envs)
    finished: list[float] = []
    bootstrapped = 0
    for _ in range(steps):
        actions = envs.unwrapped.reference_action()  # your agent: policy(obs)
        obs, rewards, terminated, truncated, infos = envs.step(actions)  # noqa: RUF059
        returns += rewards
        # The value target of a truncated step bootstraps from the final observation,
        # infos["final_obs"][i], not from `obs` (already the next episode's first
        # observation); here only those steps are counted.
        if "_final_obs" in infos:
            for i in np.flatnonzero(infos["_final_obs"]):
                bootstrapped += int(truncated[i])
        done = terminated | truncated
        finished.extend(returns[done])
        returns[done] = 0.0
    envs.close()
    return {
        "episodes": float(len(finished)),
        "mean_return": float(np.mean(finished)) if finished else float("nan"),
        "bootstrapped": float(bootstrapped),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(rollout(args.num_envs, args.steps, args.seed))


if __name__ == "__main__":
    main()
