"""``colavgym bench`` and ``colavgym throughput``.

Contracts: every policy runs the same encounters — encounter j is the first episode of
an env seeded S + j, whatever ``--num-envs`` and ``--num-threads`` — and exactly N of
them; bad input is an error naming the culprit with nothing written; the statistics
(Wilson interval, McNemar test) are the textbook ones.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from typing import Any

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from colavgym import _native, bench, stats
from colavgym.cli import throughput
from conftest import THESIS_DIR

EPISODES = 24


@pytest.fixture(scope="module")
def small() -> bench.BenchResult:
    # Sensitivity on every encounter, so its ×1 column is the main table's.
    return bench.run(
        ["baseline", "zero", "random"],
        suite="colregs",
        episodes=EPISODES,
        num_envs=6,
        seed=7,
        num_threads=1,
        progress=False,
        avoidability=False,
        sensitivity_episodes=EPISODES,
    )


#: Every encounter kind, traffic included.
ALL_KINDS = ",".join(_native.ENCOUNTER_KINDS)


@pytest.fixture(scope="module")
def every_kind() -> bench.BenchResult:
    """The baseline on encounters of every kind (enough that each is drawn)."""
    return bench.run(
        ["baseline", "zero"],
        suite=ALL_KINDS,
        episodes=60,
        num_envs=30,
        seed=100,
        num_threads=2,
        progress=False,
        avoidability=False,
        sensitivity_episodes=20,
    )


def stats_equal(a: dict, b: dict) -> bool:
    return all(np.array_equal(a[n], b[n], equal_nan=True) for n in _native.STAT_NAMES)


def test_exactly_n_episodes_per_policy(small: bench.BenchResult) -> None:
    for run in small.runs:
        assert all(len(v) == EPISODES for v in run.stats.values())
        assert np.isfinite(run.stats["length"]).all()
        assert (run.stats["length"] > 0).all()


def test_encounter_j_is_the_single_env_reset_with_seed_s_plus_j(
    small: bench.BenchResult,
) -> None:
    baseline = small.runs[0].stats
    for j in (0, 5, 23):
        env = gym.make("colavgym/Formation-v0", suite=list(bench.COLREGS_KINDS))
        env.reset(seed=7 + j)
        done, info = False, {}
        while not done:
            _obs, _r, term, trunc, info = env.step(env.unwrapped.reference_action())
            done = term or trunc
        for name, value in info["metrics"].items():
            assert baseline[name][j] == value or (
                math.isnan(value) and math.isnan(baseline[name][j])
            ), name
        env.close()


def test_results_do_not_depend_on_num_envs_or_threads(
    small: bench.BenchResult,
) -> None:
    other = bench.run(
        ["baseline", "zero"],
        suite="colregs",
        episodes=EPISODES,
        num_envs=EPISODES + 5,
        seed=7,
        num_threads=2,
        progress=False,
        avoidability=False,
    )
    assert stats_equal(small.runs[0].stats, other.runs[0].stats)
    assert stats_equal(small.runs[1].stats, other.runs[1].stats)


def test_a_reference_taking_policy_with_zero_residual_is_the_baseline(
    small: bench.BenchResult,
) -> None:
    def residual(obs: np.ndarray, reference: np.ndarray) -> np.ndarray:
        return reference

    res = bench.run(
        [residual],
        suite="colregs",
        episodes=EPISODES,
        num_envs=6,
        seed=7,
        num_threads=1,
        progress=False,
        avoidability=False,
    )
    assert res.runs[0].name == "residual"
    assert stats_equal(small.runs[0].stats, res.runs[0].stats)


def test_summary_figures_follow_the_episodes(small: bench.BenchResult) -> None:
    s = small.summary
    assert s["complete"] and s["episodes"] == EPISODES
    for run in small.runs:
        fig = s["policies"][run.name]
        hits = int((run.stats["collision"] > 0).sum())
        assert fig["collision"]["count"] == hits
        assert fig["collision"]["rate"] == pytest.approx(hits / EPISODES)
        lo, hi = fig["collision"]["ci95"]
        assert lo <= fig["collision"]["rate"] <= hi
        classes = fig["colregs"]["by_situation"]
        assert sum(v["episodes"] for v in classes.values()) <= EPISODES
    assert set(s["paired"]) == {"zero", "random"}
    table = small.table()
    for label in (
        "collision rate [95% CI]",
        "clearance p50 [m]",
        "success rate",
        "cross-track RMS",
        "formation RMS error",
        "turn radius <",
        "distance outside [30, 50] m",
        "COLREGs score",
        "time to goal",
    ):
        assert label in table
    assert table.splitlines()[2].split() == ["baseline", "zero", "random"]


# ------------------------------------------------ sampled kind, grouping, sensitivity


def test_sampled_kind_is_the_kind_a_sampler_only_draw_gives(
    small: bench.BenchResult, every_kind: bench.BenchResult
) -> None:
    for res, seed, kinds in (
        (small, 7, list(bench.COLREGS_KINDS)),
        (every_kind, 100, list(_native.ENCOUNTER_KINDS)),
    ):
        for run in res.runs:
            codes = run.stats["sampled_kind"].astype(int)
            drawn = [
                _native._sample_kind(seed + j, sampler={"kinds": kinds})
                for j in range(len(codes))
            ]
            assert [_native.ENCOUNTER_KINDS[c] for c in codes] == drawn


@pytest.mark.parametrize("kind", _native.ENCOUNTER_KINDS)
def test_a_one_kind_suite_has_that_sampled_kind_in_every_episode(kind: str) -> None:
    res = bench.run(
        ["zero"],
        suite=kind,
        episodes=3,
        num_envs=3,
        seed=11,
        progress=False,
        avoidability=False,
        sensitivity_episodes=0,
    )
    codes = res.runs[0].stats["sampled_kind"]
    assert (codes == _native.ENCOUNTER_KINDS.index(kind)).all()
    fig = res.summary["policies"]["zero"]
    assert list(fig["colregs"]["by_sampled_kind"]) == [kind]
    assert fig["colregs"]["by_sampled_kind"][kind]["episodes"] == 3
    assert res.summary["sensitivity"] is None and fig["sensitivity"] is None


def test_scenario_files_have_no_sampled_kind() -> None:
    res = bench.run(
        ["baseline"],
        suite="thesis",
        scenario_dir=THESIS_DIR,
        progress=False,
        avoidability=False,
    )
    assert (res.runs[0].stats["sampled_kind"] == -1).all()
    assert res.summary["policies"]["baseline"]["colregs"]["by_sampled_kind"] == {}
    assert "sampler drew" not in res.table()


def test_the_per_class_tables_hold_every_sampled_kind(
    every_kind: bench.BenchResult,
) -> None:
    table = every_kind.table()
    assert " by the evaluator's situation of the first encounter" in table
    assert " by the encounter kind the sampler drew" in table
    lines = table.splitlines()
    start = next(k for k, line in enumerate(lines) if "the sampler drew" in line)
    for run in every_kind.runs:
        codes = run.stats["sampled_kind"].astype(int)
        assert set(codes) == set(range(len(_native.ENCOUNTER_KINDS)))
        groups = every_kind.summary["policies"][run.name]["colregs"]["by_sampled_kind"]
        assert list(groups) == list(_native.ENCOUNTER_KINDS)
        for code, kind in enumerate(_native.ENCOUNTER_KINDS):
            sel = codes == code
            g = groups[kind]
            assert g["episodes"] == sel.sum()
            assert g["collision"]["count"] == (run.stats["collision"][sel] > 0).sum()
            scored = sel & (run.stats["colregs_encounters"] > 0)
            assert g["evaluated"] == scored.sum()
            if g["evaluator_violation"] is not None:
                assert (
                    g["evaluator_violation"]["count"]
                    == (run.stats["colregs_violations"][scored] > 0).sum()
                )
        assert sum(g["episodes"] for g in groups.values()) == len(codes)
    for k, kind in enumerate(_native.ENCOUNTER_KINDS):
        assert lines[start + 1 + k].startswith(f"  {kind}: n, collisions")


def test_beyond_caa_is_counted_for_the_reference_policy_only(
    every_kind: bench.BenchResult,
) -> None:
    base, zero = every_kind.runs
    assert set(np.unique(base.stats["beyond_caa"])) <= {0.0, 1.0}
    assert base.stats["beyond_caa"].any()
    fig = every_kind.summary["policies"]
    assert fig["baseline"]["beyond_caa"]["count"] == base.stats["beyond_caa"].sum()
    # The zero policy never asks the reference policy, which then never runs.
    assert not zero.reference_used and fig["zero"]["beyond_caa"] is None
    row = next(
        line
        for line in every_kind.table().splitlines()
        if line.startswith("beyond CAA")
    )
    assert row.split()[-1] == "n/a"


def test_the_sensitivity_x1_column_is_the_main_tables_violation_rate(
    small: bench.BenchResult,
) -> None:
    assert small.summary["sensitivity"]["episodes"] == EPISODES
    for name, fig in small.summary["policies"].items():
        sens = fig["sensitivity"]
        assert sens["scales"] == list(bench.SENSITIVITY_SCALES)
        main = fig["colregs"]
        assert sens["all"]["1"]["rate"] == main["all"]["evaluator_violation"]["rate"]
        assert list(sens["by_sampled_kind"]) == list(main["by_sampled_kind"])
        for kind, cells in sens["by_sampled_kind"].items():
            v = main["by_sampled_kind"][kind]["evaluator_violation"]
            assert cells["1"]["rate"] == (v["rate"] if v else None), (name, kind)
            assert cells["1"]["evaluated"] == main["by_sampled_kind"][kind]["evaluated"]
    assert "sensitivity: " in small.table() and f"all {EPISODES} encounters" in (
        small.table()
    )


@pytest.mark.parametrize("policy", ["baseline", "zero", "random"])
def test_the_sensitivity_reruns_are_the_same_encounters_scored_differently(
    small: bench.BenchResult, policy: str
) -> None:
    runs = small.sensitivity_runs[policy]
    assert sorted(runs) == sorted(bench.SENSITIVITY_SCALES)
    main = runs[1.0]
    for factor, st in runs.items():
        assert len(st["collision"]) == EPISODES
        # The evaluator only scores: the episodes themselves are the main run's.
        for n in ("collision", "length", "min_barycenter_obstacle", "return"):
            assert np.array_equal(st[n], main[n]), (factor, n)
    if policy == "baseline":  # it manoeuvres, so the thresholds change its scores
        assert any(
            not np.array_equal(runs[f]["colregs_score"], main["colregs_score"])
            for f in runs
            if f != 1.0
        )


def test_the_sensitivity_runs_only_the_first_k_encounters(
    every_kind: bench.BenchResult,
) -> None:
    title = next(
        line
        for line in every_kind.table().splitlines()
        if line.startswith("sensitivity")
    )
    assert "the first 20 of 60 encounters (0..19)" in title
    for runs in every_kind.sensitivity_runs.values():
        assert {f: len(st["length"]) for f, st in runs.items() if f != 1.0} == {
            0.8: 20,
            1.2: 20,
        }


def test_scaled_evaluator_config_scales_the_evaluator_only() -> None:
    config = colavgym.default_config(2)
    assert _native.scaled_evaluator_config(config, 1.0) == config
    scaled = _native.scaled_evaluator_config(config, 0.5)
    assert scaled["evaluator"]["r_safe"] == config["evaluator"]["r_safe"] / 2
    changed = {k for k in config if scaled[k] != config[k]}
    assert changed == {"evaluator"}
    assert bench.sensitivity.scale_overrides(config, 0.5) == {
        "evaluator": scaled["evaluator"]
    }
    # Overrides of the input are kept.
    over = _native.scaled_evaluator_config({"evaluator": {"r_safe": 200.0}}, 1.2)
    assert over["evaluator"]["r_safe"] == pytest.approx(240.0)
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(_native.InvalidInputError, match="factor"):
            _native.scaled_evaluator_config(config, bad)
    with pytest.raises(_native.ConfigError, match="r_nowhere"):
        _native.scaled_evaluator_config({"evaluator": {"r_nowhere": 1.0}}, 1.0)


# ------------------------------------------------------------------ avoidability


def _csv_rows(path: Path) -> list[dict[str, str]]:
    import csv

    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_collided_episodes_are_checked_for_avoidability(tmp_path: Path) -> None:
    res = bench.run(
        ["zero", "baseline"],
        suite="head_on",
        episodes=6,
        num_envs=6,
        seed=3,
        progress=False,
        sensitivity_episodes=0,
        avoidability_max=2,
        avoidability_search="full",
    )
    zero, base = res.runs
    hits = np.flatnonzero(zero.stats["collision"] > 0)
    assert hits.size > 2
    # Capped for a policy other than the baseline: its first collided encounters.
    assert sorted(zero.avoidability) == list(hits[:2])
    assert sorted(base.avoidability) == list(
        np.flatnonzero(base.stats["collision"] > 0)
    )
    for j, r in zero.avoidability.items():
        assert r["seed"] == 3 + j
        assert set(bench.AVOIDABILITY_COLUMNS) <= set(r)
    fig = res.summary["policies"]["zero"]["avoidability"]
    assert fig["collisions"] == hits.size and fig["checked"] == 2
    assert fig["avoidable"] == sum(
        bool(r["avoidable"]) for r in zero.avoidability.values()
    )
    row = next(x for x in res.table().splitlines() if "avoidable collisions" in x)
    assert f"{fig['avoidable']} of 2 checked" in row
    res.write(tmp_path / "a", plots=False)
    for r in _csv_rows(tmp_path / "a" / "episodes.csv"):
        j = int(r["encounter"])
        checked = j in res.runs[["zero", "baseline"].index(r["policy"])].avoidability
        assert (r["avoidable"] != "") == checked
        assert (r["best_clearance"] != "") == checked
        if checked:
            assert r["avoidable"] in ("0", "1")


def _zero_head_on(episodes: int, **kw: Any) -> bench.BenchResult:
    """The zero policy (it collides) on ``episodes`` head-on encounters from seed 3."""
    return bench.run(
        ["zero"],
        suite="head_on",
        episodes=episodes,
        num_envs=episodes,
        seed=3,
        sensitivity_episodes=0,
        **kw,
    )


def test_progress_counts_every_avoidability_check() -> None:
    """The avoidability phase reports as it goes: an update per native call (one check
    per thread), together every check once."""
    from colavgym.bench import runner

    res = _zero_head_on(4, progress=False, avoidability=False)
    hits = np.flatnonzero(res.runs[0].stats["collision"] > 0)
    assert hits.size >= 2
    calls: list[int] = []

    class Count:
        def update(self, n: int) -> None:
            calls.append(n)

    one_thread = runner.EnvMaker("colavgym/Formation-v0", res.suite, 1, {})
    runner.check_avoidability(res.runs, one_thread, res.suite, 3, 200, Count())
    # One thread: one check per call, each counted when its call returned.
    assert calls == [1] * hits.size
    assert sorted(res.runs[0].avoidability) == list(hits)


def test_first_avoiding_stage_search_agrees_with_the_full_grid() -> None:
    """The label-only search (stages of the grid, stopping at the first avoiding one)
    gives the full check's labels; where no stage avoids it ran the whole grid, so its
    best clearance and runs are the full check's (one more: the first stage's)."""
    from colavgym.bench import runner, suites

    small = {
        "course_offsets_deg": [-60.0, 30.0],
        "speed_factors": [0.7],
        "hold_times_s": [60.0, 120.0],
    }
    suite = suites.resolve_suite("head_on", None)
    env = runner.EnvMaker("colavgym/Formation-v0", suite, 2, {})(1, None)
    seeds = [3, 4, 5, 6]
    calls: list[int] = []

    class Count:
        def update(self, n: int) -> None:
            calls.append(n)

    try:
        for min_clearance in (0.0, 1e4):  # 1e4 m: no run avoids, every stage runs
            grid = {**small, "min_clearance_m": min_clearance}
            full = env._native.avoidability(seeds, grid)
            calls.clear()
            first = runner.search_first(env, seeds, Count(), grid)
            assert len(calls) == len(seeds)
            for a, b in zip(full, first, strict=True):
                assert a["avoidable"] == b["avoidable"] and b["search"] == "first"
                assert a["reference_collided"] == b["reference_collided"]
                if not b["avoidable"]:
                    assert b["best_clearance"] == a["best_clearance"]
                    assert b["tried"] == a["tried"] + 1
                else:
                    assert math.isnan(b["best_clearance"]) and b["tried"] <= a["tried"]
            assert any(r["avoidable"] for r in full) != (min_clearance > 0)
    finally:
        env.close()


def test_the_default_search_labels_as_the_full_grid_does() -> None:
    """``bench`` stops at the first avoiding stage by default (the label is what its
    tables report); the labels are those of the full grid on the same encounters."""
    kw: dict[str, Any] = dict(
        suite="head_on",
        episodes=4,
        num_envs=4,
        seed=3,
        progress=False,
        sensitivity_episodes=0,
        avoidability_max=2,
    )
    default = bench.run(["zero"], **kw)
    full = bench.run(["zero"], avoidability_search="full", **kw)
    assert default.summary["avoidability"]["search"] == "first"
    assert full.summary["avoidability"]["search"] == "full"
    (d,), (f,) = default.runs, full.runs
    assert d.avoidability and sorted(d.avoidability) == sorted(f.avoidability)
    for j, r in d.avoidability.items():
        assert r["avoidable"] == f.avoidability[j]["avoidable"]
        assert r["search"] == "first" and r["tried"] <= f.avoidability[j]["tried"]


def test_an_unknown_avoidability_search_is_refused_before_running() -> None:
    with pytest.raises(bench.BenchError, match=r"'fast' \(expected one of full, first"):
        bench.run(["zero"], suite="head_on", episodes=1, avoidability_search="fast")


def test_the_avoidability_bar_is_printed(tmp_path: Path) -> None:
    import io

    buf = io.StringIO()
    res = _zero_head_on(3, stream=buf, avoidability_max=2)
    checked = len(res.runs[0].avoidability)
    assert checked == 2
    last = [x for x in buf.getvalue().splitlines() if x.startswith("avoidability")][-1]
    assert f"{checked}/{checked} checks 100%" in last


def test_without_the_check_avoidability_is_not_available(tmp_path: Path) -> None:
    res = bench.run(
        ["zero"],
        suite="head_on",
        episodes=3,
        num_envs=3,
        progress=False,
        sensitivity_episodes=0,
        avoidability=False,
    )
    assert res.summary["policies"]["zero"]["avoidability"] is None
    row = next(x for x in res.table().splitlines() if "avoidable collisions" in x)
    assert row.split()[-1] == "n/a"
    res.write(tmp_path / "n", plots=False)
    rows = _csv_rows(tmp_path / "n" / "episodes.csv")
    assert {r["avoidable"] for r in rows} == {r["best_clearance"] for r in rows} == {""}


def test_the_two_colregs_violation_rates_are_named_apart(
    small: bench.BenchResult,
) -> None:
    for run in small.runs:
        fig = small.summary["policies"][run.name]["colregs"]
        scored = run.stats["colregs_encounters"] > 0
        evaluator = fig["all"]["evaluator_violation"]
        assert evaluator["count"] == (run.stats["colregs_violations"][scored] > 0).sum()
        port_turn = fig["port_turn_violation"]
        assert port_turn["count"] == (run.stats["colregs_violation_time"] > 0).sum()
    table = small.table()
    assert "evaluator violation rate (scored episodes)" in table
    assert "port-turn violation rate (all episodes)" in table


def test_stat_columns_are_the_rows_columns_with_units() -> None:
    cols = _native.stat_columns()
    assert tuple(c["name"] for c in cols) == _native.STAT_NAMES
    assert all(c["unit"] and c["meaning"] for c in cols)
    assert stats.NAMES == _native.STAT_NAMES
    assert [c.unit for c in stats.COLUMNS] == [c["unit"] for c in cols]
    doc = (Path(__file__).resolve().parents[2] / "docs" / "statistics.md").read_text()
    assert all(f"| `{c['name']}` | {c['unit']} |" in doc for c in cols)


def test_wilson_interval_closed_form() -> None:
    z = bench.Z95
    p, lo, hi = bench.wilson(0, 10)
    assert (p, lo) == (0.0, 0.0)
    assert hi == pytest.approx(z * z / (10 + z * z))
    p, lo, hi = bench.wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(1 - lo)
    assert math.isnan(bench.wilson(0, 0)[0])


def test_mcnemar_exact_p() -> None:
    assert bench.mcnemar_p(0, 0) == 1.0
    assert bench.mcnemar_p(3, 3) == 1.0
    assert bench.mcnemar_p(0, 5) == pytest.approx(2 / 32)
    assert bench.mcnemar_p(1, 9) == pytest.approx(2 * 11 / 1024)


# ------------------------------------------------------------------ the command


def test_command_writes_the_table_csv_json_and_plots(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "bench"
    code = bench.main(
        [
            "--policy",
            "baseline",
            "--policy",
            "zero",
            "--suite",
            "traffic",
            "--episodes",
            "6",
            "--num-envs",
            "4",
            "--avoidability-max",
            "1",
            "--out",
            str(out),
        ]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "collision rate [95% CI]" in captured.out
    assert "episodes" in captured.err  # the progress bar
    assert sorted(os.listdir(out)) == sorted(bench.OUTPUT_FILES)
    lines = (out / "episodes.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[:5] == ["policy", "encounter", "seed", "scenario", "situation_name"]
    assert set(_native.STAT_NAMES) <= set(header)
    assert len(lines) == 1 + 2 * 6
    assert lines[1].startswith("baseline,0,0,traffic,")
    rows = [dict(zip(header, line.split(","), strict=True)) for line in lines[1:]]
    assert {r["sampled_kind"] for r in rows} == {"traffic"}
    # The zero policy never runs the reference policy: no beyond_caa for it.
    assert {r["beyond_caa"] for r in rows if r["policy"] == "baseline"} <= {"0", "1"}
    assert {r["beyond_caa"] for r in rows if r["policy"] == "zero"} == {""}
    assert "sensitivity: " in captured.out
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and list(summary["policies"]) == ["baseline", "zero"]
    assert not [p for p in tmp_path.iterdir() if "incomplete" in p.name]


def test_thesis_suite_runs_every_file_once(tmp_path: Path) -> None:
    res = bench.run(
        ["baseline"],
        suite="thesis",
        scenario_dir=THESIS_DIR,
        progress=False,
        avoidability=False,
    )
    files = sorted(THESIS_DIR.glob("*.toml"))
    assert res.summary["episodes"] == len(files) == len(res.suite.files)
    assert res.suite.names[0] == "ideal_static"
    res.write(tmp_path / "t", plots=False)
    rows = (tmp_path / "t" / "episodes.csv").read_text().splitlines()[1:]
    assert [r.split(",")[3] for r in rows] == res.suite.names


def test_file_glob_suite(tmp_path: Path) -> None:
    res = bench.run(
        ["zero"],
        suite=str(THESIS_DIR / "0[23]_*.toml"),
        episodes=4,
        progress=False,
        avoidability=False,
    )
    assert [Path(f).name for f in res.suite.files] == [
        "02_ros_static.toml",
        "03_give_way.toml",
    ]
    # Encounter j runs file j mod 2: the deterministic files repeat exactly.
    st = res.runs[0].stats
    assert st["min_barycenter_obstacle"][0] == st["min_barycenter_obstacle"][2]
    assert st["min_barycenter_obstacle"][1] == st["min_barycenter_obstacle"][3]


def write_module(tmp_path: Path, name: str, body: str) -> str:
    (tmp_path / f"{name}.py").write_text("import numpy as np\n\n" + body)
    return str(tmp_path / f"{name}.py")


@pytest.mark.parametrize(
    ("argv", "culprit"),
    [
        (["--policy", "no_such_module_xyz:act"], "no_such_module_xyz"),
        (["--policy", "bogus"], "bogus"),
        (["--policy", "baseline", "--policy", "baseline"], "more than once"),
        (["--policy", "zero", "--suite", "nowhere/*.toml"], "nowhere/*.toml"),
        (["--policy", "zero", "--episodes", "0"], "--episodes 0"),
        (["--policy", "zero", "--episodes", "-3"], "--episodes -3"),
        (["--policy", "zero", "--num-envs", "0"], "--num-envs 0"),
        (
            ["--policy", "zero", "--env", "colavgym/SingleUSV-v0", "--suite", "thesis"],
            "vessel",
        ),
    ],
)
def test_bad_input_names_the_culprit_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], culprit: str
) -> None:
    out = tmp_path / "out"
    assert bench.main([*argv, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert culprit in err and "error" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("body", "culprit"),
    [
        ("def act(obs):\n    return np.zeros((obs.shape[0], 3))\n", "shape"),
        (
            "def act(obs):\n    a = np.zeros((obs.shape[0], 2))\n"
            + "    a[1, 1] = np.nan\n    return a\n",
            "non-finite",
        ),
        ("def act(obs):\n    raise RuntimeError('boom')\n", "boom"),
    ],
)
def test_a_failing_policy_leaves_earlier_output_untouched(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body: str, culprit: str
) -> None:
    path = write_module(tmp_path, "badpolicy", body)
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text('{"earlier": true}')
    argv = ["--policy", "zero", "--policy", f"{path}:act", "--episodes", "4"]
    assert bench.main([*argv, "--num-envs", "2", "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert culprit in err and "badpolicy.py:act" in err and "nothing written" in err
    assert os.listdir(out) == ["summary.json"]
    assert json.loads((out / "summary.json").read_text()) == {"earlier": True}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["badpolicy.py", "out"]


def test_progress_bar_is_plain_text() -> None:
    import io

    buf = io.StringIO()
    bar = bench.Progress(20, "baseline", buf)
    for _ in range(20):
        bar.update(1)
    bar.close()
    lines = buf.getvalue().splitlines()
    assert len(lines) == 10 and lines[-1].startswith("baseline [")
    assert "20/20 episodes 100%" in lines[-1]


# ----------------------------------------------------------------- throughput


def test_throughput_measures_every_row_and_the_ratios() -> None:
    result = throughput.run(
        native_envs=[8], sync_envs=4, numpy_envs=8, seconds=0.05, num_threads=1
    )
    names = [r["name"] for r in result["rows"]]
    assert any(n.startswith("native") for n in names)
    assert any("SyncVectorEnv" in n for n in names)
    assert any(n.startswith("numpy") for n in names)
    assert any(n.startswith("Rust plant") for n in names)
    assert set(result["ratios"]) == {
        "native_vs_sync",
        "native_vs_numpy",
        "rust_plant_vs_numpy",
        "python_overhead",
    }
    assert all(r["physics_steps_per_s"] > 0 for r in result["rows"])
    # How the measured ratios compare is a timing question: benchmarks/, `make bench`.
    table = throughput.format_table(result)
    # Figures and ratios only: no verdict against a target of the project's own.
    assert "native / SyncVectorEnv (agent steps/s) at N = 4:" in table
    assert "Python VectorEnv.step over the Rust step at N = 8:" in table
    for word in ("target", "MISSED", "met"):
        assert not re.search(rf"\b{word}\b", table), word
    assert all("target" not in r for r in result["ratios"].values())


def test_throughput_rejects_bad_sizes(capsys: pytest.CaptureFixture[str]) -> None:
    assert throughput.main(["--sync-envs", "-1"]) == 2
    assert "--sync-envs -1" in capsys.readouterr().err
    assert throughput.main(["--numpy-plant", "/no/such/file.py"]) == 2
    assert "/no/such/file.py" in capsys.readouterr().err
