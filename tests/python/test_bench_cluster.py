"""The parts of ``colavgym bench --ray`` that need no Ray (colavgym.bench.cluster):
the blocks cover every encounter once, in order, and without Ray installed ``--ray``
is a one-line error before anything runs. The runs over Ray are in tests/train
(``make test-train``)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from colavgym import bench
from colavgym.bench import cluster, runner


@pytest.mark.parametrize("episodes", [1, 2, 7, 8, 100, 2001])
@pytest.mark.parametrize("cpus", [1, 2, 3, 64])
def test_blocks_cover_every_encounter_once(episodes: int, cpus: int) -> None:
    bl = cluster.blocks(episodes, cpus)
    assert [b[0] for b in bl] == list(range(len(bl)))
    ids = np.concatenate([np.arange(a, b) for _, a, b in bl])
    np.testing.assert_array_equal(ids, np.arange(episodes))
    assert len(bl) <= max(1, cpus * cluster.BLOCKS_PER_CPU)
    assert len(bl) == min(episodes, len(bl))
    assert all(a < b for _, a, b in bl)  # no empty block


def test_blocks_give_the_rows_of_one_run() -> None:
    """The runner's half of the identity: the rows of blocks of encounters, stacked,
    are those of one run of them all (encounter j has seed S + j in any block)."""
    suite = bench.resolve_suite("colregs")
    maker = runner.EnvMaker(
        "colavgym/Formation-v0", suite, 1, {"decision_interval": 4.0}
    )

    def rows(start: int, stop: int) -> np.ndarray:
        cur = runner.Current()
        pol = runner.make_policy("baseline", action_dim=2, seed=5, current=cur)
        out, _ = runner.run_block(
            maker, pol, cur, suite, start, stop, num_envs=3, seed=5, progress=_Null()
        )
        return out

    whole = rows(0, 10)
    assert not np.isnan(whole[:, 0]).any()
    split = np.vstack([rows(a, b) for _, a, b in cluster.blocks(10, 2)])
    np.testing.assert_array_equal(split, whole)


class _Null:
    def update(self, n: int) -> None:
        pass


def test_ray_option_without_ray_installed(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    out = tmp_path / "o"
    argv = ["--policy", "baseline", "--episodes", "4", "--ray", "--out", str(out)]
    assert bench.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines() == [err] and "--ray needs Ray" in err
    assert not out.exists()
