"""``make results`` (tools/results.py) end to end at a tiny budget: two training seeds
per variant of one PPO rollout each, benched on a few encounters of both suites; the page
names the budget, has a row per policy and per training seed, and links figures that
exist; the package's shipped weights are left alone (``--no-ship``)."""

from __future__ import annotations

import json
import re
import subprocess
import sys

from conftest import REPO


def test_results_page_at_a_tiny_budget(tmp_path) -> None:
    docs, out = tmp_path / "docs", tmp_path / "out"
    argv = ["--steps", "4096", "--seeds", "1,2", "--episodes", "4", "--evals", "1"]
    argv += ["--eval-episodes", "2", "--bench-envs", "4", "--quiet", "--no-ship"]
    argv += ["--out", str(out), "--docs", str(docs)]
    weights = sorted((REPO / "python_pkg/python/colavgym/weights").glob("*"))
    before = [p.read_bytes() for p in weights]
    proc = subprocess.run(
        [sys.executable, str(REPO / "tools" / "results.py"), *argv],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    page = (docs / "results.md").read_text(encoding="utf-8")
    assert "4,096 env steps per run" in page
    colregs = page.split("## colregs suite")[1].split("## traffic suite")[0]
    traffic = page.split("## traffic suite")[1].split("## Learning curves")[0]
    rows = ("baseline", "zero", "random", "ppo-direct (IQM)", "ppo-residual (IQM)")
    for row in (*rows, "ppo-direct/seed1", "ppo-residual/seed2"):
        assert f"| {row} |" in colregs and f"| {row} |" in traffic, row
    for link in re.findall(r"\]\((results-figures/[^)]+)\)", page):
        assert (docs / link).is_file(), link
    res = json.loads((out / "results.json").read_text(encoding="utf-8"))
    iqm = res["suites"]["colregs"]["table"]["ppo-direct (IQM)"]["collision"]
    lo, hi = iqm["ci95"]
    assert 0.0 <= lo <= iqm["value"] <= hi <= 1.0
    assert [p.read_bytes() for p in weights] == before
