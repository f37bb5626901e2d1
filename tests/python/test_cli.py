"""The ``colavgym`` command line and the native single-episode runner behind it.

Contracts: ``run`` writes exactly the documented leading columns, one row per physics
step, empty vessel-2 cells for one vessel, and one JSON line (the metrics) on stdout;
every bad input — scenario, policy spec, a policy's shape, dtype or NaN — exits non-zero
with a message naming the culprit; ``reproduce`` writes the table and every figure; each
scenario of the reproduction table runs once, and its trajectory and metrics are those
of that run (and of ``run`` with the baseline).
"""

from __future__ import annotations

import ast
import csv
import json
import subprocess
import sys
import types
from pathlib import Path

import colavgym
import numpy as np
import pytest
from colavgym import _native, cli
from colavgym.cli.plots import Trajectory
from colavgym.policies import PolicyError, load_policy
from conftest import SINGLE_SCENARIO, THESIS_DIR

LEADING = [
    "t",
    "x1",
    "y1",
    "psi1",
    "u1",
    "v1",
    "r1",
    "x2",
    "y2",
    "psi2",
    "u2",
    "v2",
    "r2",
    "xb",
    "yb",
    "mode",
]
GIVE_WAY = THESIS_DIR / "03_give_way.toml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


@pytest.fixture
def single(tmp_path: Path) -> Path:
    p = tmp_path / "single.toml"
    p.write_text(SINGLE_SCENARIO)
    return p


def _policy_module(tmp_path: Path, name: str, body: str) -> str:
    """A policy module in ``tmp_path``, loaded by file path; returns ``FILE:act``."""
    p = tmp_path / f"{name}.py"
    p.write_text("import numpy as np\n\n" + body)
    return f"{p}:act"


# --------------------------------------------------------------------------- run


def test_run_writes_the_documented_columns_one_row_per_physics_step(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sub" / "traj.csv"
    code, stdout, err = _run(
        capsys, "run", "--scenario", str(GIVE_WAY), "--out", str(out)
    )
    assert code == 0, err
    header, rows = _read_csv(out)
    assert header[:16] == LEADING
    assert header[16:18] == ["ox1", "oy1"]
    assert tuple(header[:16]) == _native.TRAJECTORY_COLUMNS
    # One JSON line, nothing else, on stdout.
    lines = stdout.splitlines()
    assert len(lines) == 1
    metrics = json.loads(lines[0])
    assert metrics["scenario"] == "give_way" and metrics["policy"] == "baseline"
    assert metrics["collision"] == 0 and metrics["collision_name"] == "none"
    assert metrics["success"] is True
    dt = 0.1
    assert len(rows) == round(metrics["time"] / dt)
    t = np.array([float(r[0]) for r in rows])
    np.testing.assert_allclose(t, dt * np.arange(1, len(rows) + 1), atol=1e-6)
    assert all(len(r) == len(header) for r in rows)
    mode = {int(r[15]) for r in rows}
    assert mode == {0, 1}  # path following, then the give-way avoidance
    # The minimum distance of the metrics is the minimum over the rows.
    data = np.array(rows, dtype=float)
    d = np.hypot(data[:, 16] - data[:, 13], data[:, 17] - data[:, 14])
    assert d.min() == pytest.approx(metrics["min_barycenter_obstacle"], abs=1e-6)


def test_run_single_usv_leaves_the_vessel_2_columns_empty(
    single: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "single.csv"
    code, stdout, err = _run(
        capsys, "run", "--scenario", str(single), "--out", str(out), "--seed", "3"
    )
    assert code == 0, err
    header, rows = _read_csv(out)
    assert header[:16] == LEADING and header[16:18] == ["ox1", "oy1"]
    v2 = [header.index(c) for c in ("x2", "y2", "psi2", "u2", "v2", "r2")]
    f = [header.index(c) for c in ("formation_along", "formation_cross")]
    assert len(rows) == 600  # 60 s of 0.1 s steps: truncated, nothing hit
    for r in rows:
        assert all(r[i] == "" for i in v2 + f)
        assert r[header.index("x1")] != "" and r[header.index("xb")] != ""
    m = json.loads(stdout)
    assert m["num_vessels"] == 1 and m["formation_max"] is None
    # Vessel 1 is the barycenter.
    data = np.array([[float(r[i]) for i in (1, 2, 13, 14)] for r in rows])
    np.testing.assert_allclose(data[:, :2], data[:, 2:])


def test_run_console_script_keeps_stdout_to_the_json_line(tmp_path: Path) -> None:
    out = tmp_path / "t.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "colavgym.cli", "run", "--scenario", str(GIVE_WAY),
         "--policy", "random", "--seed", "7", "--out", str(out)],
        capture_output=True, text=True, check=False, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert len(proc.stdout.splitlines()) == 1
    m = json.loads(proc.stdout)
    assert m["policy"] == "random" and m["seed"] == 7
    assert "wrote" in proc.stderr


def test_same_seed_same_trajectory_and_the_seed_matters(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    paths = [tmp_path / f"{i}.csv" for i in range(3)]
    for p, seed in zip(paths, ("5", "5", "6"), strict=True):
        code, _, err = _run(
            capsys, "run", "--scenario", str(GIVE_WAY), "--policy", "random",
            "--seed", seed, "--out", str(p),
        )  # fmt: skip
        assert code == 0, err
    assert paths[0].read_text() == paths[1].read_text()
    assert paths[0].read_text() != paths[2].read_text()


def test_run_with_a_module_policy_gets_the_batched_observation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    mod = types.ModuleType("colav_test_policy")
    seen: list[tuple[tuple[int, ...], np.dtype]] = []

    def act(obs: np.ndarray) -> np.ndarray:
        seen.append((obs.shape, obs.dtype))
        return np.zeros((1, 4))  # float64 is accepted and converted

    mod.act = act  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "colav_test_policy", mod)
    out = tmp_path / "m.csv"
    code, stdout, err = _run(
        capsys, "run", "--scenario", str(GIVE_WAY), "--policy", "colav_test_policy:act",
        "--action-level", "vessel", "--out", str(out),
    )  # fmt: skip
    assert code == 0, err
    d = _native.NativeRun(GIVE_WAY, action_level="vessel").observation_dim
    assert seen and all(s == ((1, d), np.float32) for s in seen)
    m = json.loads(stdout)
    assert m["action_level"] == "vessel" and m["agent_steps"] == len(seen)


def test_run_plot_writes_a_png(
    single: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    fig = tmp_path / "figs" / "run.png"
    code, _, err = _run(
        capsys, "run", "--scenario", str(single), "--out", str(tmp_path / "t.csv"),
        "--plot", str(fig),
    )  # fmt: skip
    assert code == 0, err
    assert fig.read_bytes()[:8] == PNG_MAGIC


# ---------------------------------------------------------------- bad input: run


def test_a_missing_scenario_file_is_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "nowhere.toml"
    code, out, err = _run(
        capsys, "run", "--scenario", str(missing), "--out", str(tmp_path / "t.csv")
    )
    assert code == 2 and out == ""
    assert "nowhere.toml" in err and "error" in err
    assert not (tmp_path / "t.csv").exists()


def test_a_malformed_scenario_names_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(SINGLE_SCENARIO.replace("speed = 2.0", "speed = -2.0"))
    code, out, err = _run(
        capsys, "run", "--scenario", str(bad), "--out", str(tmp_path / "t.csv")
    )
    assert code == 2 and out == ""
    assert "bad.toml" in err and "obstacles[0].speed" in err


@pytest.mark.parametrize(
    ("spec", "culprit"),
    [
        ("no_such_policy_module:act", "no module named 'no_such_policy_module'"),
        ("colavgym.policies:no_such_thing", "no attribute 'no_such_thing'"),
        ("colavgym.policies:BUILTIN", "not callable"),
        (
            "greedy",
            "expected one of 'baseline', 'random', 'zero', 'ppo-direct', "
            "'ppo-residual' or MODULE:CALLABLE",
        ),
        ("nowhere/at/all.py:act", "no such file"),
    ],
)
def test_a_bad_policy_spec_is_named(
    spec: str, culprit: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = _run(
        capsys, "run", "--scenario", str(GIVE_WAY), "--policy", spec,
        "--out", str(tmp_path / "t.csv"),
    )  # fmt: skip
    assert code == 2 and out == ""
    assert spec in err and culprit in err


@pytest.mark.parametrize(
    ("body", "culprit"),
    [
        ("def act(obs):\n    return np.zeros(2)\n", "shape (2,), expected (1, 2)"),
        (
            "def act(obs):\n    return np.zeros((1, 3))\n",
            "shape (1, 3), expected (1, 2)",
        ),
        (
            "def act(obs):\n    return np.array([[0.0, np.nan]])\n",
            "non-finite action: row 0, component 1 is nan",
        ),
        (
            "def act(obs):\n    return np.array([[np.inf, 0.0]], dtype=np.float32)\n",
            "non-finite action: row 0, component 0 is inf",
        ),
        ("def act(obs):\n    return np.array([['a', 'b']])\n", "dtype <U1"),
        ("def act(obs):\n    return None\n", "dtype object"),
        (
            "def act(obs):\n    raise RuntimeError('boom')\n",
            "raised RuntimeError: boom",
        ),
    ],
)
def test_a_policy_returning_bad_actions_is_named(
    body: str, culprit: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = _policy_module(tmp_path, "badpolicy", body)
    code, out, err = _run(
        capsys, "run", "--scenario", str(GIVE_WAY), "--policy", spec,
        "--out", str(tmp_path / "t.csv"),
    )  # fmt: skip
    assert code == 1 and out == ""
    assert spec in err and culprit in err and "t = 0.0 s" in err


def test_a_policy_that_fails_to_import_is_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = _policy_module(tmp_path, "broken", "import no_such_dependency_xyz\n")
    code, _, err = _run(
        capsys, "run", "--scenario", str(GIVE_WAY), "--policy", spec,
        "--out", str(tmp_path / "t.csv"),
    )  # fmt: skip
    assert code == 2 and "no_such_dependency_xyz" in err and "broken.py" in err


def test_unknown_subcommand_and_argument_are_usage_errors() -> None:
    with pytest.raises(SystemExit) as e:
        cli.main(["fly"])
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        cli.main(["run", "--scenario", "s.toml", "--out", "t.csv", "--fast"])
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        cli.main(
            ["run", "--scenario", "s.toml", "--out", "t.csv", "--action-level", "x"]
        )
    assert e.value.code == 2


def test_load_policy_random_is_seeded_and_baseline_needs_the_reference() -> None:
    obs = np.zeros((3, 19), np.float32)
    a = load_policy("random", action_dim=2, seed=4)(obs)
    b = load_policy("random", action_dim=2, seed=4)(obs)
    assert a.shape == (3, 2) and a.dtype == np.float32
    np.testing.assert_array_equal(a, b)
    assert np.all(np.abs(a) <= 1.0)
    with pytest.raises(PolicyError, match="baseline"):
        load_policy("baseline", action_dim=2)
    ref = np.ones((3, 2), np.float32)
    np.testing.assert_array_equal(
        load_policy("baseline", action_dim=2, reference=lambda: ref)(obs), ref
    )


# ------------------------------------------------------------ the one parser


def test_every_command_help_lists_its_options(
    capsys: pytest.CaptureFixture[str],
) -> None:
    for command, option in [
        ("bench", "--policy"),
        ("bench", "--sensitivity-episodes"),
        ("throughput", "--num-envs"),
        ("throughput", "--numpy-plant"),
        ("run", "--scenario"),
        ("demo", "--num-vessels"),
    ]:
        with pytest.raises(SystemExit) as e:
            cli.main([command, "--help"])
        assert e.value.code == 0
        assert option in capsys.readouterr().out, (command, option)


def test_throughput_takes_a_list_of_sizes_and_refuses_unknown_options() -> None:
    args = cli.build_parser().parse_args(["throughput", "--num-envs", "256", "4096"])
    assert args.command == "throughput" and args.num_envs == [256, 4096]
    for command in ("throughput", "bench"):
        with pytest.raises(SystemExit) as e:
            cli.main([command, "--steps", "3"])
        assert e.value.code == 2


# ------------------------------------------------------------------- NativeRun


def test_native_run_rejects_bad_actions_and_keeps_working() -> None:
    run = _native.NativeRun(GIVE_WAY)
    good = run.reference_action()
    assert good.shape == (2,) and good.dtype == np.float32
    with pytest.raises(
        colavgym.InvalidInputError, match=r"shape \(3,\), expected \(2,\)"
    ):
        run.step(np.zeros(3, np.float32))
    with pytest.raises(
        colavgym.InvalidInputError, match="dtype float64, expected float32"
    ):
        run.step(np.zeros(2))
    with pytest.raises(colavgym.InvalidInputError, match="component 1 is NaN"):
        run.step(np.array([0.0, np.nan], np.float32))
    with pytest.raises(colavgym.InvalidInputError, match=r"numpy\.ndarray"):
        run.step([0.0, 0.0])
    assert run.time == 0.0
    reward, term, trunc, rows = run.step(good)
    assert rows.shape == (run.substeps, len(run.columns()))
    assert rows.dtype == np.float64 and not (term or trunc)
    assert isinstance(reward, float)


def test_native_run_after_the_end_is_an_error() -> None:
    run = _native.NativeRun(THESIS_DIR / "02_ros_static.toml")
    while not run.done:
        run.step(run.reference_action())
    assert run.metrics()["success"]
    with pytest.raises(colavgym.InvalidInputError, match="has ended"):
        run.step(np.zeros(2, np.float32))


def test_native_run_rejects_bad_arguments(single: Path) -> None:
    with pytest.raises(colavgym.ConfigError, match="action_level"):
        _native.NativeRun(single, action_level="rudder")
    with pytest.raises(colavgym.ConfigError, match="no_such_field"):
        _native.NativeRun(single, config={"no_such_field": 1})
    run = _native.NativeRun(single, config="decision_interval = 0.5", seed=2)
    assert run.substeps == 5 and run.seed == 2 and run.num_vessels == 1


def test_native_run_is_the_first_episode_of_the_vector_env() -> None:
    """The same file and seed give the same episode in NativeRun and NativeVecEnv."""
    run = _native.NativeRun(GIVE_WAY, seed=11)
    vec = _native.NativeVecEnv(1, scenarios=[str(GIVE_WAY)], autoreset_mode="disabled")
    obs = vec.reset(seed=11)
    for _ in range(50):
        np.testing.assert_array_equal(run.observe(), obs[0])
        a = run.reference_action()
        np.testing.assert_array_equal(a, vec.reference_actions()[0])
        r, *_ = run.step(a)
        obs, rew, *_ = vec.step(a[None, :])
        assert np.float32(r) == rew[0]


# ------------------------------------------------------------ reproduce, demo


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """``colavgym reproduce`` once for the module (10 short scenarios, a few seconds)."""
    pytest.importorskip("matplotlib")
    out = tmp_path_factory.mktemp("reproduce")
    proc = subprocess.run(
        [sys.executable, "-m", "colavgym.cli", "reproduce", "--out", str(out)],
        capture_output=True, text=True, check=False, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return out, proc.stdout + proc.stderr


def test_reproduce_writes_the_table_and_every_figure(
    reproduced: tuple[Path, str],
) -> None:
    out, log = reproduced
    names = [
        line.split("|")[1].strip()
        for line in (out / "reproduction.md").read_text().splitlines()
        if line.startswith("| ") and not line.startswith("| scenario")
    ]
    files = sorted(THESIS_DIR.glob("*.toml"))
    assert len(names) == len(files) == 10
    for name in names:
        assert (out / f"{name}.png").read_bytes()[:8] == PNG_MAGIC
        header = (out / f"{name}.csv").read_text().splitlines()[0].split(",")
        assert header[:16] == LEADING
    assert (out / "reproduction.md").read_text() == _native.reproduction()[0]
    assert "figures (10)" in log


def test_reproduction_records_the_run_its_table_reports() -> None:
    # Each scenario runs once: the trajectory and metrics of a result are those of the
    # run its table row reports, and the very run `colavgym run` records.
    _doc, results = _native.reproduction()
    for r in results:
        traj = Trajectory(**r["trajectory"])
        closest = min(
            traj.obstacle_distance(j).min() for j in range(traj.num_obstacles)
        )
        assert closest == pytest.approx(r["min_distance"], rel=1e-12), r["name"]
        assert traj.col("t")[-1] == r["time"]
        assert traj.col("mode").max() == r["max_mode"]
        assert r["metrics"]["min_barycenter_obstacle"] == r["min_distance"]
        assert r["metrics"]["agent_steps"] == len(r["samples"]["t"])
        run, metrics = cli.run_scenario(r["file"], "baseline")
        np.testing.assert_array_equal(run.rows, traj.rows)
        assert run.columns == traj.columns and run.name == traj.name == r["name"]
        del metrics["policy"], metrics["file"]
        assert metrics == r["metrics"]


def _md_table(text: str, header_start: str) -> list[list[str]]:
    """The body rows (cells) of the Markdown table whose header starts so."""
    lines = text.splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith(header_start))
    rows = []
    for line in lines[k + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def test_demo_runs_a_small_batch(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    proc = subprocess.run(
        [sys.executable, "-m", "colavgym.cli", "demo", "--out", str(tmp_path),
         "--episodes", "50", "--num-threads", "2", "--seed", "3"],
        capture_output=True, text=True, check=False, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "| episodes | 50 |" in proc.stdout
    assert "collision rate" in proc.stdout and "situation" in proc.stdout
    assert (tmp_path / "encounters.png").read_bytes()[:8] == PNG_MAGIC
    assert (tmp_path / "reproduce" / "reproduction.md").exists()
    with open(tmp_path / "encounters.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 50 and list(rows[0]) == list(_native.STAT_NAMES)
    # The sampled_kind column (by name) is the sampler's draw for env seed 3 + j.
    kinds = [r["sampled_kind"] for r in rows]
    assert kinds == [_native._sample_kind(3 + j) for j in range(50)]
    assert {r["beyond_caa"] for r in rows} <= {"0", "1"}
    md = (tmp_path / "summary.md").read_text()
    # stdout prints the same tables as summary.md (below its title line).
    assert md.split("\n", 2)[2] in proc.stdout
    situations = _md_table(md, "| situation (first encounter)")
    assert {r[0] for r in situations} <= set(_native.SITUATIONS)
    assert sum(int(r[1]) for r in situations) == 50
    by_kind = _md_table(md, "| sampled kind (the sampler's draw)")
    assert [r[0] for r in by_kind] == [k for k in _native.ENCOUNTER_KINDS if k in kinds]
    assert [int(r[1]) for r in by_kind] == [kinds.count(r[0]) for r in by_kind]
    assert [int(r[4]) for r in by_kind] == [
        sum(r["beyond_caa"] == "1" for r in rows if r["sampled_kind"] == k[0])
        for k in by_kind
    ]
    # The sensitivity table covers all 50 encounters; its ×1 column is the main run's.
    assert "evaluator thresholds ×0.8 / ×1 / ×1.2; all 50 encounters" in md
    sens = _md_table(md, "| sampled kind | ×0.8 | ×1 | ×1.2 |")
    assert [r[0] for r in sens] == ["all"] + [r[0] for r in by_kind]
    assert [r[2] for r in sens[1:]] == [r[7] for r in by_kind]


def test_demo_without_sensitivity_has_no_sensitivity_table(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    proc = subprocess.run(
        [sys.executable, "-m", "colavgym.cli", "demo", "--out", str(tmp_path),
         "--episodes", "8", "--no-sensitivity"],
        capture_output=True, text=True, check=False, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    md = (tmp_path / "summary.md").read_text()
    assert "| sampled kind (the sampler's draw)" in md and "×1.2" not in md


def test_the_stub_lists_every_member_of_native_run() -> None:
    stub = Path(colavgym.__file__).with_name("_native.pyi")
    (cls,) = [
        n
        for n in ast.parse(stub.read_text()).body
        if isinstance(n, ast.ClassDef) and n.name == "NativeRun"
    ]
    stubbed = {n.name for n in cls.body if isinstance(n, ast.FunctionDef)}
    native = {n for n in dir(_native.NativeRun) if not n.startswith("_")}
    assert native == stubbed - {"__new__"}


def test_outcome_shares_include_timeouts_and_sum_to_one() -> None:
    from colavgym.cli.plots import OUTCOMES, outcome_shares

    stats = {
        "success": np.array([1.0, 0, 0, 0, 1, 0]),
        "collision": np.array([0.0, 2, 0, 1, 0, 0]),
    }
    groups = [np.ones(6, bool), np.array([0, 0, 1, 1, 1, 1], bool), np.zeros(6, bool)]
    shares = outcome_shares(stats, groups)
    assert OUTCOMES == ("success", "collision", "timeout")
    # All six: 2 successes, 2 collisions, 2 timeouts; the last four: 1, 1, 2.
    assert np.allclose(shares[0, :, 0], [1 / 3, 1 / 3, 1 / 3])
    assert np.allclose(shares[1, :, 0], [0.25, 0.25, 0.5])
    assert np.allclose(shares[:2, :, 0].sum(axis=1), 1.0)
    # Each share inside its Wilson interval; an empty group has none.
    assert (shares[:2, :, 1] <= shares[:2, :, 0]).all()
    assert (shares[:2, :, 0] <= shares[:2, :, 2]).all()
    assert np.isnan(shares[2]).all()
