"""The documentation site's generated tables (docs/hooks.py) match the Rust schema as
the binding exposes it, and every marker the pages use renders (no mkdocs build)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path
from types import ModuleType

import pytest
from colavgym import _native
from colavgym.cli import build_parser, commands

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def _hooks() -> ModuleType:
    spec = importlib.util.spec_from_file_location("docs_hooks", DOCS / "hooks.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


hooks = _hooks()


def _table_rows(markdown: str, first_header: str) -> list[list[str]]:
    """The body rows of every markdown table whose first header cell is ``first_header``."""
    rows: list[list[str]] = []
    lines = markdown.splitlines()
    for n, line in enumerate(lines):
        if line.startswith(f"| {first_header} |") and lines[n + 1].startswith("|---"):
            for body in lines[n + 2 :]:
                if not body.startswith("|"):
                    break
                cells = re.split(r"(?<!\\)\|", body.strip())[1:-1]
                rows.append([c.strip().replace("\\|", "|") for c in cells])
    return rows


def _page(name: str) -> str:
    return hooks.render((DOCS / name).read_text())


@pytest.mark.parametrize(
    ("page", "num_vessels"), [("envs/formation.md", 2), ("envs/single_usv.md", 1)]
)
def test_env_page_action_rows_are_the_binding_action_tables(
    page: str, num_vessels: int
) -> None:
    rows = _table_rows(_page(page), "index")
    action = [r for r in rows if len(r) == 7]
    expected = [
        f for level in _native.ACTION_LEVELS for f in _native.action_fields(level)
    ]
    assert [r[1] for r in action] == [f"`{f['name']}`" for f in expected]
    assert [r[2] for r in action] == [f["meaning"] for f in expected]
    u_d = _native.default_sampler()["speed"]
    for r, f in zip(
        action,
        [
            f
            for level in _native.ACTION_LEVELS
            for f in _native.action_fields(level, num_vessels, u_d)
        ],
        strict=True,
    ):
        for cell, formula, value in zip(r[3:6], f["range"], f["values"], strict=True):
            assert cell.startswith(formula), (cell, formula)
            if formula not in ("0", "U_d"):
                assert float(cell.rsplit("(", 1)[1].rstrip(")")) == pytest.approx(
                    value, rel=1e-3
                )
        assert r[6] == f["unit"]


@pytest.mark.parametrize(
    ("page", "num_vessels"), [("envs/formation.md", 2), ("envs/single_usv.md", 1)]
)
def test_env_page_observation_rows_are_the_binding_fields(
    page: str, num_vessels: int
) -> None:
    rows = [r for r in _table_rows(_page(page), "index") if len(r) == 5]
    fields = _native.observation_fields()
    assert [r[1] for r in rows] == [f"`{f['name']}`" for f in fields]
    for r, f in zip(rows, fields, strict=True):
        assert int(r[0].split(" ")[0]) == f["offset"]
        assert r[2] == f["meaning"]
        assert r[4] == f"[{f['low']:.4g}, {f['high']:.4g}]"
    # The env's dimension at its default K, as the page states it.
    cfg = _native.default_config(num_vessels)
    dim = _native.NativeVecEnv(1, num_vessels=num_vessels).observation_dim
    assert f"(default {cfg['observed_obstacles']}: {dim} entries" in _page(page)


@pytest.mark.parametrize(
    ("page", "num_vessels"), [("envs/formation.md", 2), ("envs/single_usv.md", 1)]
)
def test_env_page_reward_rows_are_the_binding_reward_table(
    page: str, num_vessels: int
) -> None:
    markdown = _page(page)
    params = _native.reward_params(num_vessels)
    terms = _table_rows(markdown, "weight")
    scales = _table_rows(markdown, "scale")
    assert [r[0] for r in terms] + [r[0] for r in scales] == [
        f"`{p['name']}`"
        for kind in ("term", "scale")
        for p in params
        if (p["when"] == "scale") == (kind == "scale")
    ]
    defaults = _native.default_config(num_vessels)["reward"]
    # Every RewardWeights field is in the table, with the default the config uses.
    assert sorted(p["name"] for p in params) == sorted(defaults)
    by_name = {p["name"]: p for p in params}
    for r in terms:
        p = by_name[r[0].strip("`")]
        assert float(r[3]) == pytest.approx(defaults[p["name"]])
        assert r[1] == ("+" if p["sign"] > 0 else "−") + f" w · {p['formula']}"


def test_cli_page_has_every_command_and_option_of_the_parser() -> None:
    markdown = _page("cli.md")
    subs = hooks._subcommands(build_parser())
    assert list(subs) == list(commands())
    for name, sub in subs.items():
        assert f"## `{name}`" in markdown
        for action in sub._actions:
            for flag in action.option_strings:
                if flag not in ("-h", "--help"):
                    assert f"`{flag}`" in markdown, (name, flag)


def test_every_marker_renders_and_an_unknown_one_is_an_error() -> None:
    for page in DOCS.rglob("*.md"):
        rendered = hooks.render(page.read_text())
        assert "<!-- colavgym:" not in rendered, page
    with pytest.raises(ValueError, match="colavgym:nosuch: unknown; expected one of"):
        hooks.render("<!-- colavgym:nosuch -->")
