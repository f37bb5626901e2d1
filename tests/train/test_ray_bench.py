"""``colavgym bench --ray``: the encounters over a local 2-CPU Ray instance.

Contracts: the per-episode CSV of a Ray run is byte-identical to the local run's
(encounter j has seed S + j whatever the block); a block whose worker dies is run again
and its episodes counted once; a run whose blocks keep dying writes nothing; an address
that does not answer is a one-line error naming it; the progress bar is fed from the
workers.
"""

from __future__ import annotations

import io
import socket
from pathlib import Path
from typing import Any

import pytest
from colavgym import bench
from colavgym.bench import cluster

#: Small runs: sampled COLREGs encounters and the thesis' scenario files (grouped by
#: file), the sensitivity re-runs included (they go over Ray too).
RUNS = {
    "colregs": {"suite": "colregs", "episodes": 24, "num_envs": 4},
    "thesis": {"suite": "thesis", "episodes": 10, "num_envs": 2},
}


def _bench(out: Path, *, ray: Any = None, **kw: Any) -> bench.BenchResult:
    res = bench.run(
        ["baseline", "zero"],
        progress=False,
        num_threads=1,
        sensitivity_episodes=6,
        avoidability=False,
        ray=ray,
        **kw,
    )
    res.write(out, plots=False)
    return res


@pytest.mark.parametrize("name", RUNS)
def test_ray_csv_is_the_local_csv(ray_local: Any, tmp_path: Path, name: str) -> None:
    local = _bench(tmp_path / "local", **RUNS[name])
    remote = _bench(tmp_path / "ray", ray=True, **RUNS[name])
    csv = (tmp_path / "local" / "episodes.csv").read_bytes()
    assert csv.count(b"\n") == 1 + 2 * RUNS[name]["episodes"]
    assert (tmp_path / "ray" / "episodes.csv").read_bytes() == csv
    ray_summary = remote.summary["ray"]
    assert local.summary["ray"] is None
    assert ray_summary["cpus"] == 2 and ray_summary["blocks_rerun"] == 0
    # main run and two sensitivity scales per policy, each cut into blocks
    assert ray_summary["blocks"] >= 2 * 3 * 2
    for p in ("baseline", "zero"):
        assert (
            remote.summary["policies"][p]["sensitivity"]
            == (local.summary["policies"][p]["sensitivity"])
        )


def test_dead_worker_block_is_rerun_once(
    ray_local: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    kw = {"suite": "colregs", "episodes": 16, "num_envs": 4}
    _bench(tmp_path / "local", **kw)
    marker = tmp_path / "crashed"
    monkeypatch.setenv(cluster.CRASH_ONCE_ENV, str(marker))
    res = _bench(tmp_path / "ray", ray=True, **kw)
    assert marker.exists(), "the test hook did not kill a worker"
    assert res.summary["ray"]["blocks_rerun"] == 1
    csv = (tmp_path / "ray" / "episodes.csv").read_bytes()
    assert csv == (tmp_path / "local" / "episodes.csv").read_bytes()
    for r in res.runs:  # every encounter once: no row left empty
        assert not any(v != v for v in r.stats["length"])


def test_blocks_that_keep_dying_write_nothing(
    ray_local: Any,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setenv(cluster.CRASH_ONCE_ENV, str(tmp_path / "crashed"))
    monkeypatch.setattr(cluster, "BLOCK_ATTEMPTS", 1)
    out = tmp_path / "out"
    argv = ["--policy", "baseline", "--episodes", "8", "--num-envs", "4"]
    code = bench.main([*argv, "--no-sensitivity", "--ray", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 1
    assert "failed 1 times" in err and "nothing written" in err
    assert not (out / "summary.json").exists() and not (out / "episodes.csv").exists()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.parametrize(
    ("address", "says"),
    [
        (f"127.0.0.1:{_free_port()}", "no Ray cluster answers there"),
        ("not-an-address", "expected HOST:PORT"),
    ],
)
def test_ray_address_that_does_not_answer(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], address: str, says: str
) -> None:
    argv = ["--policy", "baseline", "--episodes", "4", "--out", str(tmp_path / "o")]
    assert bench.main([*argv, "--ray", address]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert repr(address) in err and says in err
    assert not (tmp_path / "o").exists()


def test_progress_bar_fed_from_the_workers(ray_local: Any) -> None:
    stream = io.StringIO()
    bench.run(
        ["baseline"],
        suite="colregs",
        episodes=20,
        num_envs=4,
        num_threads=1,
        sensitivity_episodes=0,
        avoidability=False,
        stream=stream,
        ray=True,
    )
    lines = stream.getvalue().splitlines()
    assert lines and "20/20 episodes 100%" in lines[-1]
    counts = [int(ln.split("] ")[1].split("/")[0]) for ln in lines]
    assert counts == sorted(counts) and len(set(counts)) >= 2
