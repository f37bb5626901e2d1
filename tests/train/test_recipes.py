"""The training recipes of the README and of docs/recipes.md, run as written but with
small budgets; and examples/train_ppo.py's log, steps count and suites.

A recipe is the fenced block after a ``<!-- recipe: NAME -->`` line of README.md or
docs/recipes.md (a name once in both). Its budget is its upper-case constants (``ITERATIONS = 100``), replaced here by
:data:`BUDGETS` (each one must be found, so that a recipe edit cannot silently run the
full budget); a ``sh`` recipe's arguments likewise. Python recipes run in this process
(on the session's local Ray instance where they use Ray), in a scratch folder.
"""

from __future__ import annotations

import math
import re
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from conftest import REPO, example

#: The pages that hold recipes.
PAGES = (REPO / "README.md", REPO / "docs" / "recipes.md")
#: The recipes' small budgets: constant (or argument) → value.
BUDGETS: dict[str, dict[str, str]] = {
    "sb3": {"STEPS": "256"},
    "bench": {"--episodes": "8"},
    "cleanrl": {"N": "8", "T": "32", "ITERATIONS": "2"},
    "rllib": {"ITERATIONS": "1"},
    "rllib-multiagent": {"ITERATIONS": "1"},
    "ray-bench": {"--episodes": "8"},
    "pettingzoo": {},
}
#: Recipes that use Ray in this process.
RAY = ("rllib", "rllib-multiagent")


def _found() -> list[tuple[str, str, str]]:
    """(name, language, code) of every recipe of the pages, in page order."""
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        found += re.findall(
            r"^<!-- recipe: ([\w-]+) -->\n```(\w+)\n(.*?)^```$", text, re.M | re.S
        )
    return found


def recipes() -> dict[str, tuple[str, str]]:
    """NAME → (language, code) of every recipe of the README and docs/recipes.md."""
    return {name: (lang, code) for name, lang, code in _found()}


def test_every_recipe_has_a_budget() -> None:
    names = [name for name, _, _ in _found()]
    assert len(names) == len(set(names)), names
    assert sorted(names) == sorted(BUDGETS)


def _small(name: str, lang: str, code: str) -> str:
    for key, value in BUDGETS[name].items():
        if lang == "python":
            pattern = rf"^{re.escape(key)} = [^#\n]*"
            repl = f"{key} = {value}"
        else:
            pattern, repl = rf"{re.escape(key)} \S+", f"{key} {value}"
        code, n = re.subn(pattern, repl, code, flags=re.M)
        assert n == 1, f"recipe {name!r}: its budget {key!r} is not in its page"
    return code


@pytest.mark.parametrize("name", list(BUDGETS))
def test_recipe_runs(
    name: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    request: Any,
    capsys: pytest.CaptureFixture[str],
) -> None:
    if name in RAY:
        request.getfixturevalue("ray_local")
    lang, code = recipes()[name]
    code = _small(name, lang, code)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out").mkdir()
    if lang == "sh":
        argv = shlex.split(code)
        assert argv[0] == "colavgym"
        exe = Path(sys.executable).with_name("colavgym")
        done = subprocess.run(
            [str(exe), *argv[1:]], capture_output=True, text=True, timeout=600
        )
        assert done.returncode == 0, done.stderr
        out = tmp_path / argv[argv.index("--out") + 1]
        assert (out / "summary.json").is_file()
        rows = (out / "episodes.csv").read_text().splitlines()
        policies = argv.count("--policy")
        assert len(rows) == 1 + policies * int(BUDGETS[name]["--episodes"])
        return
    assert lang == "python"
    ns: dict[str, Any] = {"__name__": f"recipe_{name}"}
    exec(compile(code, f"recipe {name}", "exec"), ns)
    if name == "sb3":
        assert ns["model"].num_timesteps >= 256
        assert (tmp_path / "out" / "sb3_ppo.zip").is_file()
    elif name == "cleanrl":
        assert math.isfinite(ns["pg"].item()) and math.isfinite(ns["vf"].item())
        assert all(math.isfinite(r) for r in ns["returns"])
    elif name in RAY:
        assert ns["result"]["num_env_steps_sampled_lifetime"] > 0
        # One line per iteration, as the page promises.
        assert "iteration 1/1: " in capsys.readouterr().out
    elif name == "pettingzoo":
        assert ns["env"].agents == []


# ---- examples/train_ppo.py: feedback, steps run, suites ----


def _train_ppo() -> Any:
    return example("train_ppo")


#: A tiny run: 8 envs x 64 steps = 512 env steps per rollout.
TINY = [
    "--num-envs", "8", "--n-steps", "64", "--batch-size", "128", "--no-tensorboard",
    "--checkpoint-freq", "0",
]  # fmt: skip


def test_train_ppo_logs_every_rollout_to_its_file_and_counts_the_steps_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mod = _train_ppo()
    out = tmp_path / "ppo"
    # 600 requested: two whole rollouts run, 1024 steps. The progress bar is on (the
    # default) and stdout is not a terminal: the lines must still come.
    argv = ["--steps", "600", *TINY, "--eval-freq", "512", "--eval-episodes", "2"]
    assert mod.main([*argv, "--out", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    logged = (out / "train.log").read_text(encoding="utf-8").splitlines()
    assert logged == printed  # every line on the terminal is in the log, and no other
    assert "training suite 'colregs', evaluation suite 'colregs'" in logged[0]
    rollouts = [ln for ln in logged if "/600 steps" in ln]
    assert [ln.split("/", 1)[0].strip() for ln in rollouts] == ["512", "1024"]
    assert all("steps/s" in ln and "updates" in ln for ln in rollouts)
    assert any("evaluation: mean return" in ln for ln in logged)
    assert logged[-1].startswith("trained 1024 steps (600 requested) (")


def test_train_ppo_timing_divides_the_steps_run_by_the_elapsed_time() -> None:
    text = _train_ppo().timing_text(1024, 2.0, 0.5)
    assert text == "(    2.0 s,    512 steps/s, rollouts  25% / updates  75%)"


def test_train_ppo_trains_and_evaluates_on_the_bench_suites(tmp_path: Path) -> None:
    import json

    from colavgym.bench.suites import resolve_suite

    mod = _train_ppo()
    assert mod.DEFAULT_SUITE == "colregs"
    for name in ("colregs", "traffic", "colregs-reactive", "head_on,overtaking"):
        assert mod.sampler_suite(name) == resolve_suite(name).sampler_option()
    base = ["--steps", "512", *TINY, "--eval-freq", "0"]
    cases = {
        (): ("colregs", "colregs"),
        ("--suite", "traffic"): ("traffic", "traffic"),
        ("--eval-suite", "traffic"): ("colregs", "traffic"),
    }
    for k, (extra, expected) in enumerate(cases.items()):
        out = tmp_path / f"run{k}"
        assert mod.main([*base, *extra, "--out", str(out)]) == 0
        meta = json.loads((out / "policy.json").read_text(encoding="utf-8"))
        assert (meta["suite"], meta["eval_suite"]) == expected


def test_train_ppo_refuses_a_suite_it_cannot_sample_before_writing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mod = _train_ppo()
    for flag, spec, what in (
        ("--suite", "thesis", "scenario files; training samples encounters"),
        ("--eval-suite", "no_such_kind", "no scenario file matches"),
    ):
        out = tmp_path / flag.strip("-")
        assert mod.main(["--steps", "512", *TINY, flag, spec, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert f"train_ppo: {flag}: suite {spec!r}" in err and what in err, err
        assert not out.exists()


def test_train_rllib_samples_a_bench_suite_and_refuses_files(
    capsys: pytest.CaptureFixture[str],
) -> None:
    mod = example("train_rllib")
    for spec, what in (
        ("thesis", "is a set of scenario files; training samples encounters"),
        ("no_such_kind", "no scenario file matches"),
    ):
        assert mod.main(["--suite", spec, "--iterations", "1"]) == 2
        err = capsys.readouterr().err
        assert err.startswith("train_rllib: ") and what in err, err
