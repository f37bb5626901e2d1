"""rl-zoo3 with colavgym (``examples/rl_zoo3``): the README's training command, run as
written but with a small budget, trains and saves a PPO agent that ``rl_zoo3.enjoy``
loads and runs; and the hyperparameter file gives rl-zoo3 the settings of
``examples/train_ppo.py --direct``."""

from __future__ import annotations

import importlib.util
import re
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from conftest import REPO

pytest.importorskip("rl_zoo3")
yaml = pytest.importorskip("yaml")

ZOO = REPO / "examples" / "rl_zoo3"
#: What replaces the README's budget and output folders (rl-zoo3's own options).
SMALL = ["-n", "256", "--eval-freq", "-1", "--seed", "0"]
SMALL_HYPERPARAMETERS = ["n_envs:2", "n_steps:64", "batch_size:64", "n_epochs:1"]


def _readme_train_command() -> list[str]:
    text = (ZOO / "README.md").read_text(encoding="utf-8")
    found = re.search(r"^python -m rl_zoo3\.train .*?(?<!\\)$", text, re.M | re.S)
    assert found, "examples/rl_zoo3/README.md has no `python -m rl_zoo3.train` command"
    return shlex.split(found.group(0).replace("\\\n", " "))


def _replace(argv: list[str], option: str, value: str) -> list[str]:
    assert option in argv, f"the README's command has no {option}"
    k = argv.index(option)
    return [*argv[: k + 1], value, *argv[k + 2 :]]


def _train_ppo() -> Any:
    spec = importlib.util.spec_from_file_location(
        "train_ppo_example", REPO / "examples" / "train_ppo.py"
    )
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("env_id", ["colavgym/Formation-v0", "colavgym/SingleUSV-v0"])
def test_hyperparameter_file_is_train_ppo_direct(env_id: str) -> None:
    conf = yaml.load((ZOO / "ppo.yml").read_text(encoding="utf-8"), yaml.UnsafeLoader)
    hp = dict(conf[env_id])
    expected = _train_ppo().ppo_hyperparameters(direct=True)
    # rl-zoo3 evaluates these two strings itself.
    policy_kwargs = eval(hp.pop("policy_kwargs"))
    assert eval(hp.pop("normalize")) == {"norm_obs": False, "norm_reward": True}
    assert policy_kwargs == expected.pop("policy_kwargs")
    for key in ("n_envs", "n_timesteps", "policy"):
        hp.pop(key)
    assert hp == expected


def test_readme_command_trains_and_enjoy_runs_the_agent(tmp_path: Path) -> None:
    argv = _readme_train_command()
    assert argv[:3] == ["python", "-m", "rl_zoo3.train"]
    argv = _replace(argv, "-f", str(tmp_path / "zoo"))
    argv = _replace(argv, "--tensorboard-log", str(tmp_path / "tb"))
    argv = _replace(
        argv, "--conf-file", str(REPO / argv[argv.index("--conf-file") + 1])
    )
    cmd = [sys.executable, *argv[1:], *SMALL, "--hyperparams", *SMALL_HYPERPARAMETERS]
    done = subprocess.run(
        cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-3000:]
    runs = list((tmp_path / "zoo" / "ppo").glob("colavgym-Formation-v0_*"))
    assert len(runs) == 1, done.stdout[-2000:]
    assert (runs[0] / "colavgym-Formation-v0.zip").is_file()
    assert any((tmp_path / "tb").rglob("events.out.tfevents.*"))
    enjoy = [
        sys.executable, "-m", "rl_zoo3.enjoy", "--algo", "ppo",
        "--env", "colavgym/Formation-v0", "--gym-packages", "colavgym",
        "-f", str(tmp_path / "zoo"), "--no-render", "-n", "1000", "--deterministic",
    ]  # fmt: skip
    done = subprocess.run(
        enjoy, cwd=tmp_path, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-3000:]
    lengths = [int(x) for x in re.findall(r"^Episode Length (\d+)$", done.stdout, re.M)]
    assert lengths, done.stdout[-2000:]
    assert all(0 < n <= 1000 for n in lengths)
