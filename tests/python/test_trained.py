"""The shipped trained policies (colavgym.trained): ``--policy ppo-direct`` and
``--policy ppo-residual``.

Contracts: the weights are in the package with metadata saying how to apply them; with
Stable-Baselines3 installed each benches from the command line like any built-in
policy, and refuses observations of another env with a message naming the expected
shape; without it, the bench stops before running with exit code 2 and a message naming
``pip install 'colavgym[train]'``. The tests that need SB3 skip without it (``make
test-train`` runs them).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from colavgym import bench, trained
from colavgym.policies import PolicyError, load_policy


@pytest.mark.parametrize("name", trained.TRAINED)
def test_weights_ship_with_their_metadata(name: str) -> None:
    model, meta_path = trained.files(name)
    assert model.is_file() and model.stat().st_size > 0
    meta = json.loads(meta_path.read_text(encoding="utf-8"))
    assert meta["env_id"] == "colavgym/Formation-v0"
    assert meta["mode"] == name.removeprefix("ppo-")
    assert meta["observe_reference"] is (meta["mode"] == "residual")


def test_an_unknown_trained_name_is_refused() -> None:
    with pytest.raises(trained.TrainedPolicyError, match="expected one of ppo-direct"):
        trained.files("ppo-nothing")


@pytest.mark.parametrize("name", trained.TRAINED)
def test_without_sb3_the_error_names_the_extra(
    name: str, monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys
) -> None:
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails
    with pytest.raises(PolicyError, match=r"pip install 'colavgym\[train\]'"):
        load_policy(name, action_dim=2, reference=lambda: np.zeros((1, 2)))
    out = tmp_path / "b"
    argv = ["--policy", name, "--episodes", "2", "--out", str(out), "--quiet"]
    assert bench.main(argv) == 2
    err = capsys.readouterr().err
    assert f"policy {name!r}" in err and "pip install 'colavgym[train]'" in err
    assert not out.exists()


@pytest.mark.parametrize("name", trained.TRAINED)
def test_benches_two_episodes_from_the_command_line(
    name: str, tmp_path: Path, capsys
) -> None:
    pytest.importorskip("stable_baselines3")
    out = tmp_path / "b"
    argv = ["--policy", name, "--policy", "baseline", "--episodes", "2"]
    argv += ["--num-envs", "2", "--num-threads", "1", "--no-sensitivity"]
    argv += ["--no-avoidability", "--no-plots", "--quiet", "--out", str(out)]
    assert bench.main(argv) == 0, capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["policies"][name]["episodes"] == 2
    assert name in capsys.readouterr().out  # the table's row


def test_observations_of_another_env_are_refused() -> None:
    pytest.importorskip("stable_baselines3")
    pol = load_policy("ppo-direct", action_dim=2, reference=None)
    meta = trained.read_meta("ppo-direct")
    with pytest.raises(PolicyError, match=r"expected shape \(N, \d+\)") as e:
        pol(np.zeros((3, 5), np.float32))
    assert meta["env_id"] in str(e.value)


def test_residual_with_the_reference_gives_actions_in_range() -> None:
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym

    env = gym.make_vec("colavgym/Formation-v0", num_envs=3, num_threads=1)
    obs, _ = env.reset(seed=0)
    ref = env.unwrapped.reference_action  # type: ignore[attr-defined]
    pol = load_policy("ppo-residual", action_dim=2, reference=ref)
    act = pol(obs)
    assert act.shape == (3, 2) and np.all(np.abs(act) <= 1.0)
    env.close()
