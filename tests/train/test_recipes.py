"""The README's training recipes, run as written but with small budgets.

A recipe is the fenced block after a ``<!-- recipe: NAME -->`` line of README.md. Its
budget is its upper-case constants (``ITERATIONS = 100``), replaced here by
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
from conftest import REPO

README = REPO / "README.md"
#: The recipes' small budgets: constant (or argument) → value.
BUDGETS: dict[str, dict[str, str]] = {
    "sb3": {"STEPS": "256"},
    "cleanrl": {"N": "8", "T": "32", "ITERATIONS": "2"},
    "rllib": {"ITERATIONS": "1"},
    "rllib-multiagent": {"ITERATIONS": "1"},
    "ray-bench": {"--episodes": "8"},
    "pettingzoo": {},
}
#: Recipes that use Ray in this process.
RAY = ("rllib", "rllib-multiagent")


def recipes() -> dict[str, tuple[str, str]]:
    """NAME → (language, code) of every recipe of the README."""
    text = README.read_text(encoding="utf-8")
    found = re.findall(
        r"^<!-- recipe: ([\w-]+) -->\n```(\w+)\n(.*?)^```$", text, re.M | re.S
    )
    return {name: (lang, code) for name, lang, code in found}


def test_every_recipe_has_a_budget() -> None:
    assert sorted(recipes()) == sorted(BUDGETS)


def _small(name: str, lang: str, code: str) -> str:
    for key, value in BUDGETS[name].items():
        if lang == "python":
            pattern = rf"^{re.escape(key)} = [^#\n]*"
            repl = f"{key} = {value}"
        else:
            pattern, repl = rf"{re.escape(key)} \S+", f"{key} {value}"
        code, n = re.subn(pattern, repl, code, flags=re.M)
        assert n == 1, f"recipe {name!r}: its budget {key!r} is not in the README"
    return code


@pytest.mark.parametrize("name", list(BUDGETS))
def test_recipe_runs(
    name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, request: Any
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
        assert len(rows) == 1 + 2 * int(BUDGETS[name]["--episodes"])
        return
    assert lang == "python"
    ns: dict[str, Any] = {"__name__": f"recipe_{name}"}
    exec(compile(code, f"README.md recipe {name}", "exec"), ns)
    if name == "sb3":
        assert ns["model"].num_timesteps >= 256
        assert (tmp_path / "out" / "sb3_ppo.zip").is_file()
    elif name == "cleanrl":
        assert math.isfinite(ns["pg"].item()) and math.isfinite(ns["vf"].item())
        assert all(math.isfinite(r) for r in ns["returns"])
    elif name in RAY:
        assert ns["result"]["num_env_steps_sampled_lifetime"] > 0
    elif name == "pettingzoo":
        assert ns["env"].agents == []
