"""The hostile cases of issue 26 on the command line and the Python layer: bounded
outputs, SIGTERM answered as Ctrl-C, short native calls, ``throughput``'s arguments,
bounded render work and the small ones (escaped names, no empty ``--out``, keyword
suggestions, the matplotlib hint).

The cases marked ``slow`` run real processes with a timeout each (``make hostile``,
part of ``make soak``; not ``make test``): each is classified as passed, a panic, an
abort or a hang, and the module reports the totals.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import colavgym
import numpy as np
import pytest
import tomllib
from colavgym import _interrupt, bench, cli, render
from colavgym.bench import output, runner
from colavgym.cli import _run, plots
from conftest import REPO, SINGLE_SCENARIO, THESIS_DIR

IDEAL = THESIS_DIR / "01_ideal_static.toml"


def _cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _scenario(tmp_path: Path, text: str = SINGLE_SCENARIO, **fields: str) -> Path:
    for key, value in fields.items():
        head = next(line for line in text.splitlines() if line.startswith(f"{key} ="))
        text = text.replace(head, f"{key} = {value}")
    p = tmp_path / "s.toml"
    p.write_text(text)
    return p


def _signalling_policy(tmp_path: Path, signum: int, at: int = 3) -> str:
    """A policy that sends ``signum`` to its own process on its ``at``-th call."""
    mod = tmp_path / "sig.py"
    mod.write_text(
        "import os, time\nimport numpy as np\nn = 0\n"
        "def act(obs):\n"
        "    global n\n"
        "    n += 1\n"
        f"    if n == {at}:\n"
        f"        os.kill(os.getpid(), {int(signum)})\n"
        "        time.sleep(0.5)\n"
        "    return np.zeros((obs.shape[0], 2), dtype=np.float32)\n"
    )
    return f"{mod}:act"


# ---------------------------------------------------------------- 3. bounds


def test_run_refuses_a_scenario_beyond_its_row_limit_before_it_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scen = _scenario(tmp_path, duration="1e7")
    out = tmp_path / "new" / "t.csv"
    code, stdout, err = _cli(capsys, "run", "--scenario", str(scen), "--out", str(out))
    assert code == 2 and stdout == "", err
    assert "MAX_RUN_ROWS = 1000000" in err and "duration = 1e+07 s" in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "new").exists()


def test_reproduce_refuses_a_scenario_beyond_the_row_limit_before_it_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    scenarios = tmp_path / "scenarios"
    scenarios.mkdir()
    (scenarios / "long.toml").write_text(
        IDEAL.read_text().replace("duration = ", "duration = 1e7 #", 1)
    )
    out = tmp_path / "out"
    code, _, err = _cli(
        capsys, "reproduce", "--out", str(out), "--scenarios", str(scenarios)
    )
    assert code == 2 and "MAX_RUN_ROWS" in err and "long.toml" in err, err
    assert not out.exists()


def test_run_states_its_limits_in_its_help() -> None:
    text = cli.build_parser()._subparsers._group_actions[0].choices["run"].format_help()
    assert str(_run.MAX_RUN_ROWS) in text and str(_run.PLOT_ROWS) in text


def test_the_plot_keeps_at_most_plot_rows_evenly_spaced_and_the_last() -> None:
    kept = _run.Decimated(most=100)
    for lo in range(0, 10_007, 10):  # agent steps of 10 rows; the last one of 7
        t = np.arange(lo, min(lo + 10, 10_007), dtype=float)
        kept.add(np.column_stack([t, -t]))
    rows = np.concatenate(kept.chunks())
    assert len(rows) <= 101
    steps = np.diff(rows[:-1, 0])
    assert rows[0, 0] == 0 and rows[-1, 0] == 10_006
    assert (steps == steps[0]).all() and steps[0] == kept.stride


@pytest.mark.parametrize("episodes", [10**8, 10**12])
def test_bench_refuses_more_cells_than_it_holds_before_anything_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], episodes: int
) -> None:
    out = tmp_path / "out"
    argv = ["--policy", "zero", "--episodes", str(episodes), "--out", str(out)]
    assert bench.main([*argv, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "MAX_BENCH_CELLS" in err and f"--episodes {episodes}" in err, err
    assert "Traceback" not in err and "Unable to allocate" not in err
    assert not out.exists()


def test_bench_refuses_a_thread_count_beyond_the_limit_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["--policy", "zero", "--episodes", "2", "--num-threads", str(2**70)]
    assert bench.main([*argv, "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "MAX_NUM_THREADS" in err and "OverflowError" not in err, err


def test_bench_csv_is_streamed_in_blocks(tmp_path: Path) -> None:
    """episodes.csv is formatted CSV_BLOCK episodes at a time (a generator), not as one
    list of every row's strings."""
    n = output.CSV_BLOCK + 3
    stats = {name: np.zeros(n) for name in colavgym._native.STAT_NAMES}
    run = runner.PolicyRun("zero", stats, 1.0, 1)
    suite = bench.resolve_suite("colregs")
    rows = output._csv_rows([run], suite, 0, 2)
    assert not isinstance(rows, list)
    assert sum(1 for _ in rows) == n


# ---------------------------------------------------------------- 4. signals


@pytest.mark.parametrize(
    ("signum", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)]
)
def test_a_signal_during_run_exits_128_plus_it_and_leaves_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], signum: int, code: int
) -> None:
    out = tmp_path / "traj" / "t.csv"
    policy = _signalling_policy(tmp_path, signum)
    rc, stdout, err = _cli(
        capsys, "run", "--scenario", str(IDEAL), "--policy", policy, "--out", str(out)
    )
    assert rc == code and stdout == "", err
    assert "colavgym run: interrupted; nothing written" in err
    assert not (tmp_path / "traj").exists()  # neither the hidden .t.csv nor the folder
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # restored


def test_sigterm_in_the_bench_output_phase_removes_the_staging_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "out"
    seen = []

    def term(path: Path, *_args: object) -> None:
        seen.append(path.parent)
        path.write_text("partial")
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.5)

    monkeypatch.setattr(output, "write_csv", term)
    argv = ["--policy", "zero", "--episodes", "2", "--num-envs", "2", "--out", str(out)]
    rc = bench.main(
        [*argv, "--quiet", "--no-sensitivity", "--no-plots", "--no-avoidability"]
    )
    err = capsys.readouterr().err
    assert rc == 143, err
    assert "interrupted; nothing written" in err
    assert seen and seen[0].name.startswith(".incomplete-")
    assert not out.exists()  # the staging folder and the --out the bench made


def test_the_avoidability_check_calls_native_one_encounter_per_thread() -> None:
    """Each avoidability call gets at most one encounter per thread (about 1 CPU s
    each), not all of them at once: the progress bar moves about once a second."""
    calls: list[int] = []

    class Native:
        def __init__(self, inner: object) -> None:
            self.inner = inner

        def __getattr__(self, name: str) -> object:
            return getattr(self.inner, name)

        def avoidability(self, seeds: list[int]) -> list[dict[str, object]]:
            calls.append(len(seeds))
            return [{"avoidable": 1, "best_clearance": 1.0} for _ in seeds]

    suite = bench.resolve_suite("colregs")
    maker = runner.EnvMaker("colavgym/Formation-v0", suite, 2)

    def factory(m: int, file: str | None) -> colavgym.vector.ColavVectorEnv:
        env = maker(m, file)
        env._native = Native(env._native)
        return env

    collided = np.zeros(9)
    collided[[0, 2, 3, 5, 8]] = 1
    run = runner.PolicyRun("baseline", {"collision": collided}, 1.0, 1)
    runner.check_avoidability([run], factory, suite, 0, 200)
    assert calls == [2, 2, 1]
    assert sorted(run.avoidability) == [0, 2, 3, 5, 8]


# ------------------------------------------------------------- 5. throughput


@pytest.mark.parametrize(
    ("argv", "culprit"),
    [
        (["--seconds", "nan"], "--seconds nan"),
        (["--seconds", "inf"], "--seconds inf"),
        (["--seconds", "-1"], "--seconds -1"),
        (["--num-envs", "0"], "--num-envs 0"),
        (["--num-envs", "256", "-3"], "--num-envs -3"),
        (["--num-envs", str(2**70)], f"--num-envs {2**70}"),
        (["--numpy-envs", str(2**70)], f"--numpy-envs {2**70}"),
        (["--num-threads", str(2**70)], f"--num-threads {2**70}"),
    ],
)
def test_throughput_refuses_bad_arguments_in_one_line(
    capsys: pytest.CaptureFixture[str], argv: list[str], culprit: str
) -> None:
    code, stdout, err = _cli(capsys, "throughput", *argv)
    assert code == 2 and stdout == "", err
    assert culprit in err and "expected" in err and "Traceback" not in err
    assert err.count("\n") == 1


# ------------------------------------------------------------------ 6. render


def test_render_draws_at_most_grid_max_lines_per_axis() -> None:
    env = colavgym.FormationEnv()
    env.reset(seed=1)
    state = env.episode_state()
    img = render.render_frame(state, 16, 4096, span=1e6, overlay=False)
    grid_rows = (img[3:-3, 3:-3] == render.GRID).all(axis=(1, 2))
    assert 0 < grid_rows.sum() <= render.GRID_MAX_LINES
    assert render.grid_step(800.0) == render.GRID_STEP  # the default view: 100 m
    # 2.56e8 m (4096 px at 62 500 m/px): 5e6 m gives 51 lines, 2e6 m would give 128.
    assert render.grid_step(2.56e8) == 5e6


# ---------------------------------------------------------------- 7. small items


def test_control_characters_of_a_scenario_name_are_printed_escaped(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scen = _scenario(tmp_path, name='"evil\\u001b[2J\\u0007"', duration="5.0")
    code, _, err = _cli(
        capsys, "run", "--scenario", str(scen), "--out", str(tmp_path / "t.csv")
    )
    assert code == 0, err
    assert "\x1b" not in err and "\x07" not in err
    assert "evil\\x1b[2J\\x07" in err
    assert _interrupt.printable("a\u202eb\nc", keep="\n") == "a\\u202eb\nc"


def test_a_failing_run_leaves_no_out_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mod = tmp_path / "nan.py"
    mod.write_text(
        "import numpy as np\ndef act(obs):\n    return np.full((1, 2), np.nan)\n"
    )
    out = tmp_path / "a" / "b" / "t.csv"
    code, _, err = _cli(
        capsys, "run", "--scenario", str(IDEAL), "--policy", f"{mod}:act",
        "--out", str(out),
    )  # fmt: skip
    assert code == 1, err
    assert not (tmp_path / "a").exists()


def test_a_vector_env_keyword_typo_gets_a_suggestion() -> None:
    with pytest.raises(TypeError) as e:
        colavgym.vector.FormationVectorEnv(2, num_thread=2)
    msg = str(e.value)
    assert "did you mean 'num_threads'?" in msg
    for name in ("num_envs", "num_threads", "autoreset_mode", "render_indices"):
        assert name in msg


def test_the_missing_matplotlib_hint_names_the_package_extra(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(plots.MissingMatplotlib) as e:
        plots.require_matplotlib()
    assert "pip install 'colavgym[plot]'" in str(e.value)
    assert "make install" not in str(e.value)
    extras = tomllib.loads((REPO / "python_pkg" / "pyproject.toml").read_text())
    deps = extras["project"]["optional-dependencies"][plots.PLOT_EXTRA]
    assert any(d.startswith("matplotlib") for d in deps)


# ------------------------------------------------- the hostile suite (processes)

#: Outcome counts of the slow cases, reported at the end of the module.
TALLY = {"cases": 0, "panics": 0, "aborts": 0, "hangs": 0}
#: Seconds each case may take before it counts as a hang.
CASE_TIMEOUT = 120.0


@pytest.fixture(scope="module", autouse=True)
def _report(request: pytest.FixtureRequest) -> Iterator[None]:
    yield
    if TALLY["cases"]:
        reporter = request.config.pluginmanager.get_plugin("terminalreporter")
        line = (
            f"hostile suite: {TALLY['cases']} cases, {TALLY['panics']} panics, "
            f"{TALLY['aborts']} aborts, {TALLY['hangs']} hangs"
        )
        if reporter is not None:
            reporter.write_line(line)


def _process(
    argv: list[str],
    cwd: Path,
    ready: Callable[[str], bool] | None = None,
    signum: int = signal.SIGTERM,
) -> tuple[int, str, float]:
    """Runs ``colavgym argv`` in a fresh interpreter with a timeout; with ``ready``,
    sends ``signum`` once ``ready(stderr so far)`` holds. Returns (exit code, stderr,
    seconds from the signal to the exit), counting panics, aborts and hangs."""
    TALLY["cases"] += 1
    log = cwd / ".stderr.txt"
    with open(log, "w") as err_file:
        proc = subprocess.Popen(
            [sys.executable, "-m", "colavgym.cli", *argv],
            cwd=cwd,
            stdout=subprocess.DEVNULL,
            stderr=err_file,
        )
    answered = 0.0
    try:
        if ready is not None:
            deadline = time.monotonic() + CASE_TIMEOUT
            while not ready(log.read_text()) and proc.poll() is None:
                if time.monotonic() > deadline:
                    raise subprocess.TimeoutExpired(argv, CASE_TIMEOUT)
                time.sleep(0.05)
            t0 = time.monotonic()
            proc.send_signal(signum)
            proc.wait(timeout=CASE_TIMEOUT)
            answered = time.monotonic() - t0
        else:
            proc.wait(timeout=CASE_TIMEOUT)
    except subprocess.TimeoutExpired:
        TALLY["hangs"] += 1
        proc.kill()
        proc.wait()
        pytest.fail(f"hang: colavgym {' '.join(argv)} ran over {CASE_TIMEOUT} s")
    err = log.read_text()
    log.unlink()
    if "panicked" in err or "PanicException" in err:
        TALLY["panics"] += 1
    if proc.returncode < 0 or proc.returncode == 134:
        TALLY["aborts"] += 1
    return proc.returncode, err, answered


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_hostile_a_signal_from_outside_during_run(tmp_path: Path, signum: int) -> None:
    # A 90 000 s run (900 001 rows) along a 1000 km path, the obstacle far off it.
    text = SINGLE_SCENARIO.replace("[1000.0, 0.0]", "[1000000.0, 0.0]")
    scen = _scenario(tmp_path, text.replace("[400.0, 10.0]", "[400.0, 9000.0]"))
    scen = _scenario(tmp_path, scen.read_text(), duration="90000.0")
    argv = ["run", "--scenario", str(scen), "--policy", "zero", "--out", "t.csv"]

    def streaming(_err: str) -> bool:  # the hidden file is there and growing
        tmp = [p for p in tmp_path.iterdir() if p.name.startswith(".t.csv.")]
        return bool(tmp) and tmp[0].stat().st_size > 100_000

    code, err, answered = _process(argv, tmp_path, streaming, signum)
    assert code == 128 + signum, err
    assert "interrupted; nothing written" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]
    assert answered < 5.0, answered  # a hang bound; the measured figure is printed
    print(f"run: signal {signum} answered in {answered:.2f} s")


@pytest.mark.slow
def test_hostile_sigterm_during_bench_avoidability(tmp_path: Path) -> None:
    out = tmp_path / "out"
    argv = ["bench", "--policy", "random", "--episodes", "64", "--num-envs", "64",
            "--no-sensitivity", "--no-plots", "--out", str(out)]  # fmt: skip
    code, err, answered = _process(argv, tmp_path, lambda e: "64/64 episodes" in e)
    assert code == 143, err
    assert "interrupted; nothing written" in err and not out.exists()
    assert answered < 5.0, answered
    print(f"bench: SIGTERM in the avoidability phase answered in {answered:.2f} s")


def _after(seconds: float) -> Callable[[str], bool]:
    """A ``ready`` of :func:`_process` that holds ``seconds`` after it is first asked:
    for a phase that prints nothing as it starts (the process starts at once)."""
    t0: list[float] = []

    def ready(_err: str) -> bool:
        t0.append(time.monotonic())
        return t0[-1] - t0[0] >= seconds

    return ready


#: A run along a 1000 km path, the obstacle far off it: 90 000 s, 900 001 rows.
LONG_SCENARIO = (
    SINGLE_SCENARIO.replace("[1000.0, 0.0]", "[1000000.0, 0.0]")
    .replace("[400.0, 10.0]", "[400.0, 9000.0]")
    .replace("duration = 60.0", "duration = 90000.0")
)

#: Ctrl-C in each command's longest native phase, in its worst case: (argv, what says
#: the phase has begun). ``run`` streams its rows from short native steps (its case is
#: ``test_hostile_a_signal_from_outside_during_run``); ``scenarios`` makes no long call.
CTRL_C_CASES: dict[str, tuple[list[str], Callable[[str], bool]]] = {
    # One step = 10 000 physics steps: each native step call is one env's agent step.
    "run_decision_interval_1000": (
        [
            "run",
            "--scenario",
            "s.toml",
            "--policy",
            "zero",
            "--out",
            "t.csv",
            "--config",
            "decision_interval = 1000.0",
        ],
        _after(4.0),
    ),
    # One scenario of 900 001 rows, run three ways (about a minute).
    "reproduce_one_long_scenario": (
        ["reproduce", "--scenarios", ".", "--out", "out"],
        _after(4.0),
    ),
    # The sampled encounters after the reproduction set.
    "demo_encounters": (
        ["demo", "--out", "out", "--episodes", "256", "--no-sensitivity"],
        lambda err: "sampled encounters" in err,
    ),
    # Building 2**18 envs (about 30 s), then stepping them.
    "throughput_2_18_envs": (
        [
            "throughput",
            "--num-envs",
            str(2**18),
            "--sync-envs",
            "0",
            "--numpy-envs",
            "0",
            "--seconds",
            "1",
            "--repeat",
            "1",
        ],
        _after(4.0),
    ),
    # The avoidability check: about 1 CPU s an encounter, one per thread a call.
    "bench_avoidability": (
        [
            "bench",
            "--policy",
            "random",
            "--episodes",
            "64",
            "--num-envs",
            "64",
            "--no-sensitivity",
            "--no-plots",
            "--out",
            "out",
        ],
        lambda err: "64/64 episodes" in err,
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CTRL_C_CASES))
def test_hostile_ctrl_c_in_each_command_exits_130_and_leaves_nothing(
    tmp_path: Path, case: str
) -> None:
    (tmp_path / "s.toml").write_text(LONG_SCENARIO)
    argv, ready = CTRL_C_CASES[case]
    code, err, answered = _process(argv, tmp_path, ready, signal.SIGINT)
    assert code == 130, err
    assert "interrupted; nothing written" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]
    assert answered < 5.0, answered  # a hang bound; the measured figure is printed
    print(f"{case}: SIGINT answered in {answered:.2f} s")


#: Issue 26 items 1 and 2, the binding's part: a corrupted saved state (refused), and
#: the documented maximum num_envs under a 3 GB address-space limit (a MemoryError).
BINDING_CASES = {
    "corrupted_state": (
        "import numpy as np, colavgym\n"
        "e = colavgym.FormationEnv(); e.reset(seed=1)\n"
        "[e.step(e.reference_action()) for _ in range(5)]\n"
        "b = bytearray(e.get_state()); b[1937] = 255\n"
        "try:\n"
        "    e.set_state(bytes(b))\n"
        "except colavgym.InvalidInputError:\n"
        "    raise SystemExit(0)\n"
        "e.step(np.zeros(2, np.float32))\n"
    ),
    "num_envs_2_20_in_3_GB": (
        "import resource, gymnasium as gym, colavgym\n"
        "resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))\n"
        "try:\n"
        "    gym.make_vec('colavgym/Formation-v0', num_envs=2**20)\n"
        "except (MemoryError, ValueError, colavgym.ColavError):\n"
        "    pass\n"
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(BINDING_CASES))
def test_hostile_binding_cases_neither_panic_nor_abort(case: str) -> None:
    TALLY["cases"] += 1
    try:
        proc = subprocess.run(
            [sys.executable, "-c", BINDING_CASES[case]],
            capture_output=True,
            text=True,
            timeout=CASE_TIMEOUT,
        )
    except subprocess.TimeoutExpired:
        TALLY["hangs"] += 1
        raise
    panic = "panicked" in proc.stderr or "PanicException" in proc.stderr
    abort = proc.returncode < 0 or proc.returncode == 134
    TALLY["panics"] += panic
    TALLY["aborts"] += abort
    assert not panic and not abort and proc.returncode == 0, proc.stderr[-2000:]


@pytest.mark.slow
@pytest.mark.parametrize(
    "argv",
    [
        ["bench", "--policy", "zero", "--episodes", str(10**12), "--out", "o"],
        ["bench", "--policy", "zero", "--episodes", str(10**8), "--out", "o"],
        ["throughput", "--seconds", "nan"],
        ["throughput", "--seconds", "inf"],
        ["throughput", "--num-envs", "0"],
        ["run", "--scenario", "LONG", "--out", "o/t.csv"],
        ["run", "--scenario", "LONG", "--out", "o/t.csv", "--plot", "o/t.png"],
    ],
)
def test_hostile_bad_input_is_one_line_and_exit_2(
    tmp_path: Path, argv: list[str]
) -> None:
    scen = _scenario(tmp_path, duration="1e7")
    argv = [str(scen) if a == "LONG" else a for a in argv]
    code, err, _ = _process(argv, tmp_path)
    assert code == 2, err
    assert "Traceback" not in err and err.strip().count("\n") == 0, err
    assert not (tmp_path / "o").exists()
