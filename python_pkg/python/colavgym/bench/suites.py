"""What the encounters of a bench are: sampled encounter kinds or scenario files
(``--suite``, the package docs)."""

from __future__ import annotations

import glob
import os
from dataclasses import dataclass, field
from pathlib import Path

from colavgym import _native
from colavgym.bench.errors import BenchError

#: Sampled encounter kinds of the ``colregs`` suite (one obstacle each): every kind but
#: ``traffic``.
COLREGS_KINDS = tuple(k for k in _native.ENCOUNTER_KINDS if k != "traffic")
#: Named suites besides file globs.
SUITES = ("colregs", "colregs-reactive", "traffic", "traffic-reactive", "thesis")
#: Sampler parameters of the ``-reactive`` suites: every moving obstacle a reactive
#: target ship (behaviour ``colregs``), of which 20 % late and 10 % rogue (the rest
#: compliant), so that a policy meets give-way vessels that give way, that give way late
#: and that never do.
REACTIVE = {
    "reactive_probability": 1.0,
    "late_probability": 0.2,
    "rogue_probability": 0.1,
}


@dataclass
class Suite:
    """What the encounters are: sampled kinds or scenario files."""

    name: str
    kinds: list[str] | None = None
    files: list[str] = field(default_factory=list)
    #: Scenario name of each file.
    names: list[str] = field(default_factory=list)
    #: Vessels of the files (None for the sampler).
    num_vessels: int | None = None
    #: Sampler parameters besides ``kinds`` (the reactive suites').
    sampler: dict[str, float] = field(default_factory=dict)

    @property
    def sampled(self) -> bool:
        return self.kinds is not None

    def sampler_option(self) -> list[str] | dict[str, object]:
        """The ``suite`` option of the env: the kinds, or with other sampler
        parameters a dict of them."""
        assert self.kinds is not None
        return {"kinds": self.kinds, **self.sampler} if self.sampler else self.kinds

    def scenario(self, j: int) -> str:
        """The scenario column of encounter ``j``: the suite's name for sampled
        encounters, else the name of file ``j mod F``."""
        return self.name if self.sampled else self.names[j % len(self.files)]


def resolve_suite(
    spec: str, scenario_dir: str | os.PathLike[str] | None = None
) -> Suite:
    """The suite ``spec`` (package docs); raises BenchError naming what is wrong."""
    if spec == "colregs":
        return Suite(spec, kinds=list(COLREGS_KINDS))
    if spec == "traffic":
        return Suite(spec, kinds=["traffic"])
    if spec == "colregs-reactive":
        return Suite(spec, kinds=list(COLREGS_KINDS), sampler=dict(REACTIVE))
    if spec == "traffic-reactive":
        return Suite(spec, kinds=["traffic"], sampler=dict(REACTIVE))
    parts = [p.strip() for p in spec.split(",")]
    if spec and all(p in _native.ENCOUNTER_KINDS for p in parts):
        return Suite(spec, kinds=parts)
    files = _thesis_files(scenario_dir) if spec == "thesis" else _glob_files(spec)
    return _file_suite(spec, files)


def _thesis_files(scenario_dir: str | os.PathLike[str] | None) -> list[str]:
    """The built-in thesis set by name, or the ``*.toml`` of ``scenario_dir``."""
    if not scenario_dir:
        return [n for n, _ in _native.builtin_scenarios() if n.startswith("thesis/")]
    folder = Path(scenario_dir)
    if not folder.is_dir():
        raise BenchError(
            f"--suite thesis: the scenario folder {str(folder)!r} does not exist "
            "(expected a folder of scenario files; without --scenario-dir the built-in "
            "thesis set runs)"
        )
    files = sorted(str(p) for p in folder.glob("*.toml"))
    if not files:
        raise BenchError(f"--suite thesis: no *.toml file in {str(folder)!r}")
    return files


def _glob_files(spec: str) -> list[str]:
    pattern = os.path.join(spec, "*.toml") if os.path.isdir(spec) else spec
    files = sorted(p for p in glob.glob(pattern, recursive=True) if os.path.isfile(p))
    if not files:
        raise BenchError(
            f"--suite {spec!r}: no scenario file matches (expected one of "
            f"{', '.join(SUITES)}, encounter kinds from "
            f"{', '.join(_native.ENCOUNTER_KINDS)}, or a glob of scenario .toml files)"
        )
    return files


def _file_suite(spec: str, files: list[str]) -> Suite:
    names, vessels = [], {}
    for f in files:
        try:
            scenario = _native.load_scenario(f)
        except _native.ColavError as e:
            msg = str(e)
            raise BenchError(msg if f in msg else f"{f}: {msg}") from None
        names.append(str(scenario.get("name") or Path(f).stem))
        vessels.setdefault(int(scenario.get("num_vessels", 2)), []).append(f)
    if len(vessels) > 1:
        detail = "; ".join(
            f"{n} vessel(s): {', '.join(v)}" for n, v in sorted(vessels.items())
        )
        raise BenchError(
            f"--suite {spec!r} mixes scenarios of different vessel counts ({detail}); "
            "bench one env at a time"
        )
    return Suite(spec, files=files, names=names, num_vessels=next(iter(vessels)))
