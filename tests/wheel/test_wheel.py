"""The wheel of ``make wheel`` as a user gets it: installed with its ``plot`` extra into a
fresh virtualenv outside the repository, then run with the source tree it was built from
hidden (an empty tmpfs mounted over the repository in a private mount namespace, so
nothing the build left behind can be read). ``make test-wheel`` builds the wheel and
runs this; it takes a few minutes (the virtualenv installs numpy, gymnasium and
matplotlib), so it is not part of ``make test``.

The wheel is ``$COLAVGYM_WHEEL``, else the one ``colavgym-*.whl`` of ``dist/``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tarfile
import zipfile
from collections.abc import Sequence
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DIST = REPO / "dist"
THESIS = sorted(p.stem for p in (REPO / "env/src/scenario/thesis").glob("*.toml"))
EXAMPLES = sorted(p.stem for p in (REPO / "env/src/scenario/examples").glob("*.toml"))


def _one(pattern: str) -> Path:
    found = sorted(DIST.glob(pattern))
    assert len(found) == 1, (
        f"expected one {pattern} in {DIST} (run `make wheel`): {found}"
    )
    return found[0]


@pytest.fixture(scope="module")
def wheel() -> Path:
    env = os.environ.get("COLAVGYM_WHEEL")
    return Path(env) if env else _one("colavgym-*.whl")


@pytest.fixture(scope="module")
def venv(wheel: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh virtualenv (no system site-packages) with the wheel and its plot extra."""
    root = tmp_path_factory.mktemp("user")
    assert REPO not in root.parents, "the user's folder must be outside the repository"
    local = root / wheel.name
    shutil.copy(wheel, local)
    subprocess.run([sys.executable, "-m", "venv", str(root / "venv")], check=True)
    py = root / "venv" / "bin" / "python"
    subprocess.run(
        [str(py), "-m", "pip", "install", "--quiet", f"{local}[plot]"], check=True
    )
    return root


def _hidden(root: Path, argv: Sequence[str]) -> subprocess.CompletedProcess[str]:
    """``argv`` run in ``root`` with the repository covered by an empty tmpfs."""
    script = 'mount -t tmpfs tmpfs "$0" && cd "$1" && shift 2 && exec "$@"'
    userns = [] if os.geteuid() == 0 else ["--map-root-user"]
    cmd = [
        "unshare",
        "--mount",
        "--propagation",
        "private",
        *userns,
        "sh",
        "-c",
        script,
        str(REPO),
        str(root),
        "--",
        *argv,
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=900)


def _ok(root: Path, *argv: str) -> str:
    r = _hidden(root, argv)
    assert r.returncode == 0, f"{argv}: exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    return r.stdout


def test_wheel_is_abi3_manylinux2014_with_complete_metadata(wheel: Path) -> None:
    assert "-cp310-abi3-" in wheel.name, wheel.name
    assert "manylinux_2_17_x86_64" in wheel.name or "manylinux2014" in wheel.name
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        meta_name = next(n for n in names if n.endswith(".dist-info/METADATA"))
        meta = z.read(meta_name).decode()
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names), names
    for name in ("ppo-direct", "ppo-residual"):  # --policy ppo-direct without training
        assert {f"colavgym/weights/{name}.{e}" for e in ("pt", "json")} <= set(names)
    assert "License-Expression: MIT" in meta
    assert "License-File: LICENSE" in meta
    assert "Keywords:" in meta and "colregs" in meta
    assert "Project-URL: Repository," in meta
    assert "Classifier: Programming Language :: Rust" in meta
    assert "Description-Content-Type: text/markdown" in meta
    extras = {
        ln.split(":", 1)[1].strip()
        for ln in meta.splitlines()
        if ln.startswith("Provides-Extra:")
    }
    assert {"plot", "video", "train", "rllib", "all"} <= extras, extras
    assert "Requires-Dist: matplotlib>=3.7 ; extra == 'plot'" in meta


def test_sdist_holds_the_license_readme_and_the_builtin_scenarios() -> None:
    sdist = _one("colavgym-*.tar.gz")
    with tarfile.open(sdist) as t:
        names = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    for f in ("LICENSE", "README.md", "pyproject.toml"):
        assert f in names or f"python_pkg/{f}" in names, f
    for stem in THESIS:
        assert f"env/src/scenario/thesis/{stem}.toml" in names, stem
    for stem in EXAMPLES:
        assert f"env/src/scenario/examples/{stem}.toml" in names, stem


def test_the_source_tree_is_hidden(venv: Path) -> None:
    out = _ok(venv, "sh", "-c", f'ls -A "{REPO}" | wc -l')
    assert out.strip() == "0"
    out = _ok(
        venv, "venv/bin/python", "-c", "import colavgym; print(colavgym.__file__)"
    )
    assert out.startswith(str(venv / "venv")), out


def test_scenarios_lists_every_builtin(venv: Path) -> None:
    out = _ok(venv, "venv/bin/colavgym", "scenarios")
    listed = [line.split()[0] for line in out.splitlines()]
    assert listed == [f"thesis/{s}" for s in THESIS] + [
        f"examples/{s}" for s in EXAMPLES
    ]
    r = _hidden(venv, ["venv/bin/colavgym", "scenarios", "--show", "thesis/99"])
    assert r.returncode == 2 and "thesis/05_head_on" in r.stderr, r.stderr


def test_show_prints_the_file_text(venv: Path) -> None:
    text = (REPO / "env/src/scenario/thesis/05_head_on.toml").read_text()
    assert (
        _ok(venv, "venv/bin/colavgym", "scenarios", "--show", "thesis/05_head_on")
        == text
    )


def test_reproduce_from_the_wheel_gives_the_documented_table(venv: Path) -> None:
    out = venv / "rep"
    _ok(venv, "venv/bin/colavgym", "reproduce", "--out", str(out))
    documented = (REPO / "docs/reproduction.md").read_text()
    assert (out / "reproduction.md").read_text() == documented
    assert sorted(p.name for p in out.glob("*.png")) == sorted(
        f"{s.split('_', 1)[1]}.png" for s in THESIS
    )


def test_demo_and_run_from_the_wheel(venv: Path) -> None:
    out = venv / "demo"
    _ok(
        venv, "venv/bin/colavgym", "demo", "--out", str(out), "--episodes", "16",
        "--no-sensitivity", "--num-threads", "1",
    )  # fmt: skip
    assert (out / "summary.md").is_file() and (out / "encounters.png").is_file()
    assert len(list((out / "reproduce").glob("*.png"))) == len(THESIS)
    for name in (f"examples/{s}" for s in EXAMPLES):
        line = _ok(
            venv, "venv/bin/colavgym", "run", "--scenario", name, "--out", "t.csv"
        )
        assert '"file": "' + name + '"' in line, line


def test_env_takes_builtin_names_and_lists_them_for_an_unknown_one(venv: Path) -> None:
    code = (
        "import gymnasium as gym, colavgym\n"
        "env = gym.make('colavgym/Formation-v0', scenario='thesis/05_head_on')\n"
        "obs, _ = env.reset(seed=0)\n"
        "env.step(env.unwrapped.reference_action())\n"
        "try:\n"
        "    gym.make('colavgym/Formation-v0', scenario='thesis/05_head_of')\n"
        "except colavgym.ConfigError as e:\n"
        "    print(e)\n"
    )
    out = _ok(venv, "venv/bin/python", "-c", code)
    assert "'thesis/05_head_of'" in out or '"thesis/05_head_of"' in out, out
    assert all(f"thesis/{s}" in out for s in THESIS), out
