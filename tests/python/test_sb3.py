"""The SB3 adapter and the residual wrapper (colavgym.sb3).

Contracts: :class:`SB3VecEnv` follows SB3's VecEnv protocol with same-step autoreset —
the ending step returns the next episode's first observation, ``dones`` true and the
final observation in ``infos[i]["terminal_observation"]`` — without any per-env Python
reset (the one native batch reset at the start is the only reset call); each env is the
single env with seed ``seed + i`` continuing its episode sequence. The residual wrapper
with a zero residual is the reference policy, over the native env and over
``SyncVectorEnv`` alike. Tests that need Stable-Baselines3 itself skip without it.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from colavgym import bench
from colavgym.sb3 import ResidualPolicy, ResidualVectorEnv, SB3VecEnv, residual_action
from colavgym.vector import ColavVectorEnv
from conftest import SHORT, random_actions

REPO = Path(__file__).resolve().parents[2]


def make(num_envs: int = 4, **kwargs) -> SB3VecEnv:
    return SB3VecEnv.make("colavgym/Formation-v0", num_envs, **SHORT, **kwargs)


def test_same_step_autoreset_matches_single_envs(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    resets = []
    original = ColavVectorEnv.reset

    def counting(self, **kw):
        resets.append(kw)
        return original(self, **kw)

    monkeypatch.setattr(ColavVectorEnv, "reset", counting)
    n = 4
    venv = make(n)
    venv.seed(11)
    obs = venv.reset()
    singles = [gym.make("colavgym/Formation-v0", **SHORT) for _ in range(n)]
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=11 + i)
        np.testing.assert_array_equal(obs[i], o)
    ended = 0
    for _ in range(200):
        act = random_actions(rng, (n, 2))
        obs, rew, dones, infos = venv.step(act)
        assert obs.dtype == np.float32 and rew.dtype == np.float32
        assert isinstance(infos, list) and len(infos) == n
        for i, e in enumerate(singles):
            o, r, term, trunc, info = e.step(act[i])
            assert rew[i] == pytest.approx(r, rel=1e-6, abs=1e-6)
            assert dones[i] == (term or trunc)
            if term or trunc:
                ended += 1
                d = infos[i]
                np.testing.assert_array_equal(d["terminal_observation"], o)
                assert d["TimeLimit.truncated"] == (trunc and not term)
                assert d["episode"]["l"] == info["metrics"]["length"]
                assert d["episode"]["r"] == pytest.approx(info["metrics"]["return"])
                assert d["metrics"]["collision"] == info["metrics"]["collision"]
                o, _ = e.reset()  # the single env's next episode of its sequence
            else:
                assert "terminal_observation" not in infos[i]
            np.testing.assert_array_equal(obs[i], o)
    assert ended >= 2, "the test needs episodes that end"
    assert len(resets) == 1, "only the initial batch reset, no per-env Python reset"
    venv.close()


def test_vecenv_protocol_without_sb3() -> None:
    venv = make(3)
    assert venv.num_envs == 3
    assert venv.observation_space.shape == (
        colavgym.default_config(2)["observed_obstacles"] * 9 + 23,
    )
    assert venv.get_attr("action_level") == ["guidance"] * 3
    assert venv.get_attr("num_envs", indices=[0, 2]) == [3, 3]
    assert venv.env_is_wrapped(gym.Wrapper) == [False] * 3
    ref = venv.env_method("reference_action", indices=[1])
    assert len(ref) == 1 and ref[0].shape == (2,)
    assert venv.seed(5) == [5, 6, 7]
    obs = venv.reset()
    np.testing.assert_array_equal(obs, make(3).env.reset(seed=5)[0])
    with pytest.raises(AttributeError):
        venv.get_attr("no_such_attribute")
    venv.close()


def test_next_step_envs_are_refused() -> None:
    with pytest.raises(ValueError, match="same_step"):
        SB3VecEnv(gym.make_vec("colavgym/Formation-v0", num_envs=2))


def test_residual_action_clips() -> None:
    ref = np.array([[0.9, -0.2]], np.float32)
    out = residual_action(ref, np.array([[0.5, 0.1]]), scale=0.5)
    np.testing.assert_allclose(out, [[1.0, -0.15]], rtol=1e-6)
    assert out.dtype == np.float32


def reference_rollout(env: gym.vector.VectorEnv, steps: int) -> np.ndarray:
    obs, _ = env.reset(seed=3)
    out = [obs]
    for _ in range(steps):
        obs, *_ = env.step(env.reference_action())
        out.append(obs)
    return np.stack(out)


def residual_rollout(env: ResidualVectorEnv, steps: int) -> np.ndarray:
    obs, _ = env.reset(seed=3)
    out = [obs]
    zero = np.zeros((env.num_envs, 2), np.float32)
    for _ in range(steps):
        obs, *_ = env.step(zero)
        out.append(obs)
    return np.stack(out)


def test_zero_residual_is_the_reference_policy() -> None:
    steps = 80
    want = reference_rollout(
        gym.make_vec("colavgym/Formation-v0", num_envs=3, **SHORT), steps
    )
    native = ResidualVectorEnv(
        gym.make_vec("colavgym/Formation-v0", num_envs=3, **SHORT)
    )
    np.testing.assert_array_equal(residual_rollout(native, steps), want)
    sync = ResidualVectorEnv(
        gym.vector.SyncVectorEnv(
            [lambda: gym.make("colavgym/Formation-v0", **SHORT) for _ in range(3)]
        )
    )
    np.testing.assert_array_equal(residual_rollout(sync, steps), want)


def test_observe_reference_appends_the_reference_it_will_use() -> None:
    env = ResidualVectorEnv(
        gym.make_vec(
            "colavgym/Formation-v0", num_envs=2, autoreset_mode="same_step", **SHORT
        ),
        scale=0.5,
        observe_reference=True,
    )
    d = env.env.single_observation_space.shape[0]
    assert env.single_observation_space.shape == (d + 2,)
    assert env.observation_space.shape == (2, d + 2)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs[:, d:], env.reference)
    assert env.observation_space.contains(obs)
    for _ in range(100):
        obs, _r, _t, _tr, info = env.step(np.zeros((2, 2), np.float32))
        np.testing.assert_array_equal(obs[:, d:], env.reference)
        for i in np.flatnonzero(info.get("_final_obs", np.zeros(2, bool))):
            assert info["final_obs"][i].shape == (d + 2,)


def test_residual_policy_in_the_bench_with_a_zero_model_is_the_baseline() -> None:
    zero = ResidualPolicy(lambda obs: np.zeros((obs.shape[0], 2)), scale=0.5)
    res = bench.run(
        ["baseline", zero],
        suite="colregs",
        episodes=6,
        num_envs=3,
        progress=False,
        num_threads=1,
    )
    a, b = res.runs[0].stats, res.runs[1].stats
    assert all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)


# ---------------------------------------------------------- with SB3 installed


def test_sb3_ppo_learns_through_the_adapter() -> None:
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

    venv = make(4, residual=True, scale=0.5, observe_reference=True)
    assert isinstance(venv, VecEnv)
    env = VecNormalize(VecMonitor(venv), norm_obs=False)
    model = PPO(
        "MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu"
    )
    model.learn(256)
    assert model.num_timesteps >= 256
    pol = ResidualPolicy(model, scale=0.5, observe_reference=True)
    res = bench.run([pol], suite="traffic", episodes=2, num_envs=2, progress=False)
    assert res.summary["episodes"] == 2


def test_train_ppo_example_trains_saves_and_benches(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    spec = importlib.util.spec_from_file_location(
        "train_ppo_example", REPO / "examples" / "train_ppo.py"
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "ppo"
    argv = ["--steps", "512", "--num-envs", "8", "--n-steps", "64"]
    assert mod.main([*argv, "--batch-size", "128", "--out", str(out)]) == 0
    assert (out / "model.zip").is_file() and (out / "policy.json").is_file()
    header = (out / "learning_curve.csv").read_text().splitlines()[0]
    assert header == "timesteps,episode,return,length,collision,success"
    policy = mod.load(out)
    res = bench.run(
        ["baseline", policy], suite="head_on", episodes=2, num_envs=2, progress=False
    )
    assert len(res.runs) == 2


def test_importable_and_usable_without_sb3(monkeypatch: pytest.MonkeyPatch) -> None:
    import colavgym.sb3

    for name in ("stable_baselines3", "stable_baselines3.common.vec_env"):
        monkeypatch.setitem(sys.modules, name, None)  # `import` raises ImportError
    spec = importlib.util.spec_from_file_location(
        "colavgym_sb3_without_sb3", colavgym.sb3.__file__
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert not mod.HAVE_SB3
    venv = mod.SB3VecEnv.make("colavgym/Formation-v0", 2, **SHORT)
    venv.seed(0)
    obs = venv.reset()
    obs2, rew, dones, infos = venv.step(np.zeros((2, 2), np.float32))
    assert obs.shape == obs2.shape == (2, venv.observation_space.shape[0])
    assert rew.shape == dones.shape == (2,) and infos == [{}, {}]
    assert venv.render_mode is None and venv.reset_infos == [{}, {}]
