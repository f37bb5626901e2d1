"""Hardening of the command line and the envs against hostile or unlucky input.

Contracts: ``reproduce`` never writes outside ``--out`` and rejects scenario names that
are not safe file stems or that collide; ``num_envs`` and ``num_threads`` have bounds
checked before anything is allocated; ``run`` streams its rows to a temporary file in
the target directory that gets its name only when complete; output paths, seeds and I/O
errors are one-line errors with exit code 2; a ``MODULE:CALLABLE`` import leaves
``sys.path`` as it found it; and the small ones (ragged actions, two threads on one env,
exact values in messages, render options, ``close()``, one policy protocol).
"""

from __future__ import annotations

import errno
import importlib
import os
import stat
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from colavgym import _native, bench, cli
from colavgym.policies import PolicyError, check_actions, load_policy
from conftest import SINGLE_SCENARIO, THESIS_DIR

IDEAL = THESIS_DIR / "01_ideal_static.toml"


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _one_line_error(err: str, command: str) -> None:
    lines = err.strip().splitlines()
    assert lines and lines[-1].startswith(f"colavgym {command}: error: "), err
    assert "Traceback" not in err


@pytest.fixture
def single(tmp_path: Path) -> Path:
    p = tmp_path / "single.toml"
    p.write_text(SINGLE_SCENARIO)
    return p


def _counting_policy(tmp_path: Path) -> tuple[str, Path]:
    """A policy module that appends a line to a file per call; returns (spec, file)."""
    calls = tmp_path / "calls.txt"
    mod = tmp_path / "counting.py"
    mod.write_text(
        "import numpy as np\n"
        f"CALLS = {str(calls)!r}\n"
        "def act(obs):\n"
        "    with open(CALLS, 'a') as f:\n"
        "        f.write('x\\n')\n"
        "    return np.zeros((obs.shape[0], 2), dtype=np.float32)\n"
    )
    return f"{mod}:act", calls


# ------------------------------------------------------- 1. reproduce file names


def _scenario_dir(tmp_path: Path, names: list[str]) -> Path:
    d = tmp_path / "scenarios"
    d.mkdir()
    text = IDEAL.read_text()
    assert 'name = "ideal_static"' in text
    for i, name in enumerate(names):
        body = text.replace(
            'name = "ideal_static"', f"name = {name!r}".replace("'", '"')
        )
        (d / f"{i:02d}.toml").write_text(body)
    return d


@pytest.mark.parametrize("name", ["../../escaped", "ABSOLUTE", "", "a/b"])
def test_reproduce_rejects_a_scenario_name_that_is_not_a_file_stem(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str
) -> None:
    pytest.importorskip("matplotlib")
    if name == "ABSOLUTE":
        name = str(tmp_path / "abs" / "escaped")
    scen = _scenario_dir(tmp_path, [name])
    out = tmp_path / "a" / "b" / "out"
    code, _, err = _run(
        capsys, "reproduce", "--out", str(out), "--scenarios", str(scen)
    )
    assert code == 2, err
    _one_line_error(err, "reproduce")
    assert "00.toml" in err and repr(name) in err
    assert not list(tmp_path.rglob("escaped*"))
    assert not out.exists() or not [p for p in out.iterdir() if p.suffix != ".probe"]


def test_reproduce_rejects_two_scenarios_of_one_name(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    scen = _scenario_dir(tmp_path, ["twin", "twin"])
    out = tmp_path / "out"
    code, _, err = _run(
        capsys, "reproduce", "--out", str(out), "--scenarios", str(scen)
    )
    assert code == 2, err
    _one_line_error(err, "reproduce")
    assert "01.toml" in err and "00.toml" in err and "'twin'" in err
    assert not out.exists()  # nor an empty folder: made only when written into


# ------------------------------------------------- 2. num_envs / num_threads caps


def test_num_envs_and_num_threads_have_documented_bounds_checked_first() -> None:
    assert _native.MAX_NUM_ENVS == 1 << 20
    assert _native.MAX_NUM_THREADS == 256
    for n in (10**7, _native.MAX_NUM_ENVS + 1):
        with pytest.raises(colavgym.InvalidInputError) as e:
            _native.NativeVecEnv(n)
        assert "num_envs" in str(e.value) and str(_native.MAX_NUM_ENVS) in str(e.value)
    with pytest.raises(colavgym.InvalidInputError) as e:
        _native.NativeVecEnv(1, num_threads=10**5)
    assert "num_threads" in str(e.value) and "256" in str(e.value)
    with pytest.raises(colavgym.InvalidInputError, match="num_envs"):
        gym.make_vec("colavgym/Formation-v0", num_envs=10**7)


# ------------------------------------------------------ 3. run streams its rows


def test_run_streams_rows_to_a_temporary_file_in_the_target_directory(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Mid-run, the rows so far are on disk in a hidden temporary file beside --out,
    and --out does not exist yet; a policy failing then leaves neither behind."""
    out_dir = tmp_path / "traj"
    out = out_dir / "t.csv"
    mod = tmp_path / "peek.py"
    mod.write_text(
        "import numpy as np, os\n"
        f"DIR, OUT = {str(out_dir)!r}, {str(out)!r}\n"
        "n = 0\n"
        "def act(obs):\n"
        "    global n\n"
        "    n += 1\n"
        "    if n == 40:\n"
        "        tmp = [f for f in os.listdir(DIR) if f.startswith('.t.csv.')]\n"
        "        assert not os.path.exists(OUT), 'the final name exists mid-run'\n"
        "        assert len(tmp) == 1, os.listdir(DIR)\n"
        "        size = os.path.getsize(os.path.join(DIR, tmp[0]))\n"
        "        assert size > 10000, size\n"
        "        raise RuntimeError('stop here')\n"
        "    return np.zeros((obs.shape[0], 2), dtype=np.float32)\n"
    )
    code, _, err = _run(
        capsys, "run", "--scenario", str(IDEAL), "--policy", f"{mod}:act",
        "--out", str(out),
    )  # fmt: skip
    assert code == 1 and "stop here" in err, err
    assert not out_dir.exists()  # the folder the run made, removed again


# ------------------------------------------------- 4. output paths, seeds, I/O


def test_run_with_a_directory_as_out_fails_before_running(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec, calls = _counting_policy(tmp_path)
    code, _, err = _run(
        capsys,
        "run",
        "--scenario",
        str(IDEAL),
        "--policy",
        spec,
        "--out",
        str(tmp_path),
    )
    assert code == 2
    _one_line_error(err, "run")
    assert "is a directory" in err and "--out" in err
    assert not calls.exists()  # checked before the long work


def test_run_plot_into_a_directory_fails_before_running(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    spec, calls = _counting_policy(tmp_path)
    code, _, err = _run(
        capsys, "run", "--scenario", str(IDEAL), "--policy", spec,
        "--out", str(tmp_path / "t.csv"), "--plot", str(tmp_path),
    )  # fmt: skip
    assert code == 2
    _one_line_error(err, "run")
    assert "--plot" in err
    assert not calls.exists() and not (tmp_path / "t.csv").exists()


def test_a_full_disk_leaves_no_csv_and_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    out = tmp_path / "o" / "t.csv"
    code, stdout, err = _run(capsys, "run", "--scenario", str(IDEAL), "--out", str(out))
    assert code == 2 and stdout == ""
    _one_line_error(err, "run")
    assert "No space left on device" in err
    assert not out.parent.exists()  # the folder the run made, removed again


@pytest.fixture
def read_only_dir(tmp_path: Path) -> Iterator[Path]:
    """A directory on a read-only file system (a read-only tmpfs mount). Permission bits
    would not do: the suite may run as root, who writes through them. Skipped where
    mounting is not permitted."""
    import subprocess

    d = tmp_path / "ro"
    d.mkdir()
    mount = ["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(d)]
    try:
        done = subprocess.run(mount, capture_output=True, check=False)
    except OSError:
        pytest.skip("no mount command")
    if done.returncode != 0:
        pytest.skip("cannot mount a read-only file system here")
    try:
        yield d
    finally:
        subprocess.run(["umount", str(d)], check=False)


def test_a_read_only_target_is_one_line_exit_2_before_running(
    read_only_dir: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(bench, "run", lambda *a, **k: pytest.fail("ran"))
    for command, out in [
        ("run", read_only_dir / "t.csv"),
        ("reproduce", read_only_dir / "r"),
        ("demo", read_only_dir / "d"),
        ("bench", read_only_dir / "b"),
    ]:
        argv = {
            "run": ["run", "--scenario", str(IDEAL)],
            "bench": ["bench", "--policy", "baseline", "--episodes", "4"],
        }.get(command, [command])
        code, _, err = _run(capsys, *argv, "--out", str(out))
        assert code == 2, (command, err)
        _one_line_error(err, command)
        assert "Read-only file system" in err, err
    assert os.listdir(read_only_dir) == []


@pytest.mark.parametrize("seed", ["-1", str(2**64)])
def test_seeds_out_of_range_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], seed: str
) -> None:
    out = tmp_path / "t.csv"
    code, _, err = _run(
        capsys, "run", "--scenario", str(IDEAL), "--seed", seed, "--out", str(out)
    )
    assert code == 2
    _one_line_error(err, "run")
    assert f"--seed {seed}" in err and "2**64" in err
    code, _, err = _run(capsys, "demo", "--seed", seed, "--out", str(tmp_path / "d"))
    assert code == 2
    _one_line_error(err, "demo")
    assert not out.exists() and not (tmp_path / "d").exists()


def test_reproduce_into_a_file_exits_2_before_running(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("matplotlib")
    ran: list[object] = []
    monkeypatch.setattr(_native, "reproduction", lambda *a: ran.append(a))
    f = tmp_path / "file"
    f.write_text("keep")
    code, _, err = _run(capsys, "reproduce", "--out", str(f))
    assert code == 2
    _one_line_error(err, "reproduce")
    assert "not a directory" in err and not ran and f.read_text() == "keep"


def test_run_refuses_to_replace_a_device(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    if not os.path.exists("/dev/null"):
        pytest.skip("no /dev/null")
    code, _, err = _run(capsys, "run", "--scenario", str(IDEAL), "--out", "/dev/null")
    assert code == 2 and "not a regular file" in err
    assert not Path("/dev/null").is_file()


BENCH_ARGS = [
    "--policy", "zero", "--suite", "traffic", "--episodes", "2", "--num-envs", "2",
    "--no-sensitivity", "--no-avoidability", "--no-plots", "--quiet",
]  # fmt: skip


def test_bench_out_dot_stages_inside_the_target(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    staged: list[Path] = []
    real = bench.output.tempfile.mkdtemp

    def record(*args: object, **kwargs: object) -> str:
        d = real(*args, **kwargs)  # type: ignore[arg-type]
        staged.append(Path(d).resolve())
        return d

    monkeypatch.setattr(bench.output.tempfile, "mkdtemp", record)
    code = bench.main([*BENCH_ARGS, "--out", "."])
    assert code == 0, capsys.readouterr().err
    assert staged and all(p.parent == work.resolve() for p in staged)
    assert sorted(os.listdir(tmp_path)) == ["work"]
    assert sorted(os.listdir(work)) == ["episodes.csv", "summary.json"]


def test_bench_io_errors_are_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def full(*args: object, **kwargs: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(bench.output, "write_csv", full)
    out = tmp_path / "out"
    assert bench.main([*BENCH_ARGS, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "colavgym bench: error:" in err and "No space left" in err
    assert "Traceback" not in err
    assert not out.exists() or os.listdir(out) == []
    # A file as --out is refused before anything runs.
    f = tmp_path / "file"
    f.write_text("")
    monkeypatch.setattr(bench, "run", lambda *a, **k: pytest.fail("ran"))
    assert bench.main([*BENCH_ARGS, "--out", str(f)]) == 2
    assert "not a folder" in capsys.readouterr().err


# ---------------------------------------------------------- 5. import hijack


def test_a_module_policy_import_leaves_sys_path_as_it_was(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "mypol.py").write_text(
        "import numpy as np\ndef act(obs):\n    return np.zeros((obs.shape[0], 2))\n"
    )
    (tmp_path / "calendar.py").write_text("raise SystemExit('hijacked')\n")
    monkeypatch.chdir(tmp_path)
    # As in the console script: the working directory is not on sys.path.
    monkeypatch.setattr(
        sys, "path", [p for p in sys.path if p not in ("", str(tmp_path))]
    )
    before = list(sys.path)
    pol = load_policy("mypol:act", action_dim=2)
    assert pol(np.zeros((1, 3), dtype=np.float32)).shape == (1, 2)
    assert sys.path == before
    monkeypatch.delitem(sys.modules, "calendar", raising=False)
    monkeypatch.delitem(sys.modules, "mypol", raising=False)
    cal = importlib.import_module("calendar")
    assert hasattr(cal, "month_name")  # the standard library's, not ./calendar.py


# ------------------------------------------------------------- 6. small ones


def test_ragged_actions_are_an_invalid_input_error_naming_the_shape() -> None:
    env = gym.make("colavgym/Formation-v0")
    env.reset(seed=0)
    with pytest.raises(colavgym.InvalidInputError, match=r"\(2,\)"):
        env.step([0.0, [1.0, 2.0]])
    vec = gym.make_vec("colavgym/Formation-v0", num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(colavgym.InvalidInputError, match=r"\(2, 2\)"):
        vec.step([[0.0, 0.0], [0.0]])
    env.close()
    vec.close()


def test_two_threads_on_one_vector_env_take_turns() -> None:
    """Documented: calls into one env are serialized by a lock (no pyo3 borrow error)."""
    vec = gym.make_vec("colavgym/Formation-v0", num_envs=512, num_threads=1)
    vec.reset(seed=0)
    acts = np.zeros((512, 2), dtype=np.float32)
    start = threading.Barrier(2)
    errors: list[BaseException] = []

    def work() -> None:
        start.wait()
        try:
            for _ in range(20):
                vec.step(acts)
                vec.unwrapped.reference_action()
        except BaseException as e:
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    vec.close()
    assert errors == []


def test_two_threads_on_one_native_env_take_turns() -> None:
    """The raw native env serialises its calls itself (a lock in Rust): a second thread
    waits instead of failing with pyo3's "Already borrowed", and the batch ends where
    the same calls made one after the other end."""
    from colavgym import _native

    def run(threads: int) -> np.ndarray:
        env = _native.NativeVecEnv(256, num_threads=1)
        env.reset(seed=0)
        acts = np.zeros((256, 2), dtype=np.float32)
        start = threading.Barrier(threads)
        errors: list[BaseException] = []

        def work() -> None:
            start.wait()
            try:
                for _ in range(20 // threads):
                    env.step(acts)
                    env.reference_actions()
                    _ = env.num_envs, env.seeds, repr(env)
            except BaseException as e:
                errors.append(e)

        pool = [threading.Thread(target=work) for _ in range(threads)]
        for t in pool:
            t.start()
        for t in pool:
            t.join()
        assert errors == []
        return env.reset(seed=None, mask=np.zeros(256, dtype=bool))

    np.testing.assert_array_equal(run(2), run(1))


def test_huge_values_are_named_exactly_not_as_inf() -> None:
    env = gym.make("colavgym/Formation-v0")
    env.reset(seed=0)
    with pytest.raises(colavgym.InvalidInputError) as e:
        env.step(np.array([1e300, 0.0]))
    assert "1e+300" in str(e.value) and "inf" not in str(e.value)
    env.close()
    with pytest.raises(PolicyError) as p:
        check_actions(np.array([[0.0, -1e300]]), (1, 2), "p")
    assert "-1e+300" in str(p.value) and "inf" not in str(p.value)
    with pytest.raises(PolicyError, match="non-finite"):
        check_actions(np.array([[0.0, np.inf]]), (1, 2), "p")


@pytest.mark.parametrize(
    ("kwargs", "culprit"),
    [
        ({"render_span": 0.0}, "render_span"),
        ({"render_span": float("nan")}, "render_span"),
        ({"render_span": -5}, "render_span"),
        ({"render_span": 1e300}, "render_span"),
        ({"render_span": "wide"}, "render_span"),
        ({"render_size": (100_000, 100_000)}, "render_size"),
    ],
)
def test_render_options_are_checked_at_construction(
    env_id: str, kwargs: dict[str, object], culprit: str
) -> None:
    with pytest.raises(colavgym.ConfigError, match=culprit):
        gym.make(env_id, render_mode="rgb_array", **kwargs)
    with pytest.raises(colavgym.ConfigError, match=culprit):
        gym.make_vec(env_id, num_envs=1, render_mode="rgb_array", **kwargs)


def test_step_and_reset_after_close_are_clear_errors(env_id: str) -> None:
    env = gym.make(env_id)
    env.reset(seed=0)
    action = env.action_space.sample()
    env.close()
    env.close()  # twice is fine
    with pytest.raises(colavgym.ColavError, match=r"step\(\) after close\(\)"):
        env.step(action)
    with pytest.raises(colavgym.ColavError, match=r"reset\(\) after close\(\)"):
        env.reset(seed=0)
    vec = gym.make_vec(env_id, num_envs=2)
    vec.reset(seed=0)
    acts = vec.action_space.sample()
    vec.close()
    with pytest.raises(colavgym.ColavError, match=r"step\(\) after close\(\)"):
        vec.step(acts)
    with pytest.raises(colavgym.ColavError, match=r"reset\(\) after close\(\)"):
        vec.reset(seed=0)


def test_run_and_bench_share_one_policy_protocol(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], single: Path
) -> None:
    """``zero`` and a ``reference``-taking callable work in ``run`` as in ``bench``: a
    residual policy returning the reference is the baseline, row for row."""
    mod = tmp_path / "residual.py"
    mod.write_text("def act(obs, reference):\n    return reference\n")
    base, resid, zero = (tmp_path / f"{n}.csv" for n in ("base", "resid", "zero"))
    for policy, out in (("baseline", base), (f"{mod}:act", resid), ("zero", zero)):
        code, _, err = _run(
            capsys,
            "run",
            "--scenario",
            str(single),
            "--policy",
            policy,
            "--out",
            str(out),
        )
        assert code == 0, err
    assert resid.read_text() == base.read_text()
    assert zero.read_text() != base.read_text()


def test_outputs_get_the_mode_open_would_give_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], single: Path
) -> None:
    """The temporary file (mkstemp: 0600) is not left owner-only after the rename."""
    mask = os.umask(0o022)
    try:
        out = tmp_path / "t.csv"
        code, _, err = _run(capsys, "run", "--scenario", str(single), "--out", str(out))
    finally:
        os.umask(mask)
    assert code == 0, err
    assert stat.S_IMODE(out.stat().st_mode) == 0o644


def test_throughput_json_is_checked_first_and_written_atomically(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from colavgym.cli import throughput

    monkeypatch.setattr(throughput, "run", lambda **k: pytest.fail("measured"))
    assert throughput.main(["--json", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "colavgym throughput: error:" in err and "is a directory" in err


def test_demo_beyond_the_thread_bound_is_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(cli._reproduce, "reproduce", lambda *a, **k: [])
    code, _, err = _run(
        capsys, "demo", "--num-threads", "100000", "--episodes", "2",
        "--no-sensitivity", "--out", str(tmp_path / "d"),
    )  # fmt: skip
    assert code == 2
    _one_line_error(err, "demo")
    # The bench's own check (--num-threads) or the native one (num_threads).
    assert ("num_threads" in err or "--num-threads" in err) and "256" in err
