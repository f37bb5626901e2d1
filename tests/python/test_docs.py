"""The documentation site's generated tables (docs/hooks.py) match the Rust schema as
the binding exposes it, and every marker the pages use renders (no mkdocs build).

The citation checks at the end scan files only: every "design spec §N" and "erratum EN"
in the tracked sources and docs names a heading anchor of docs/design/spec.md or
docs/design/errata.md. They need no built extension:
``python -m pytest --noconftest tests/python/test_docs.py -k "citation or layering"``.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

try:
    from colavgym import _native
    from colavgym.cli import build_parser, commands
except ImportError:  # only the file-scanning tests below can run
    _native = None

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"

#: The tests that read the binding's tables.
needs_native = pytest.mark.skipif(
    _native is None, reason="colavgym._native is not built"
)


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


@needs_native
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


@needs_native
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


@needs_native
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


@needs_native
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


@needs_native
def test_every_marker_renders_and_an_unknown_one_is_an_error() -> None:
    for page in DOCS.rglob("*.md"):
        rendered = hooks.render(page.read_text())
        assert "<!-- colavgym:" not in rendered, page
    with pytest.raises(ValueError, match="colavgym:nosuch: unknown; expected one of"):
        hooks.render("<!-- colavgym:nosuch -->")


# ---- citations of the design pages ----

SPEC_PAGE = DOCS / "design" / "spec.md"
ERRATA_PAGE = DOCS / "design" / "errata.md"
#: A citation of a section of the design specification: "design spec §7.1".
SPEC_CITATION = re.compile(r"\bdesign spec §(\d+(?:\.\d+)*)", re.IGNORECASE)
#: A citation of an erratum: "erratum E7".
ERRATUM_CITATION = re.compile(r"\berratum (E\d+)\b", re.IGNORECASE)
#: A markdown link into one of the two pages: "spec.md#spec-7-1", "errata.md#e7".
PAGE_LINK = re.compile(r"\b(spec|errata)\.md#([\w-]+)")
#: The retired forms: the internal document's upper-case name with a section number
#: (also in parentheses), or its file name.
OLD_FORM = re.compile(r"\bSPEC\s*\(?§?\s*\d|\bSPEC\.md\b")
#: An erratum id without "erratum" before it (allowed only on the errata page itself).
BARE_ERRATUM = re.compile(r"(?<![Ee]rratum )\bE\d{1,2}\b")
#: A heading with an explicit anchor: "## 7.1 Action levels {#spec-7-1}".
HEADING_ANCHOR = re.compile(r"^#{1,6} .*\{#([\w-]+)\}\s*$", re.MULTILINE)
#: Tracked files that can hold a citation.
TEXT_SUFFIXES = {
    ".rs",
    ".py",
    ".pyi",
    ".md",
    ".toml",
    ".txt",
    ".yml",
    ".yaml",
    ".ini",
    ".cfg",
}
TEXT_NAMES = {"Makefile", "run"}
#: Folders a walk of an untracked tree skips (build output, environments).
SKIP_DIRS = {
    ".git",
    "target",
    ".venv",
    "site",
    "dist",
    "build",
    "__pycache__",
    "node_modules",
}


def _source_files() -> list[Path]:
    """The repository's tracked text files (``git ls-files``), or, outside a git checkout,
    every text file under the root but build output and environments."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True
        ).stdout.decode()
        paths = [ROOT / p for p in out.split("\0") if p]
    except (OSError, subprocess.CalledProcessError):
        paths = []
        for dirpath, dirnames, filenames in os.walk(ROOT):
            dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS]
            paths += [Path(dirpath) / f for f in filenames]
    return sorted(
        p
        for p in paths
        if (p.suffix in TEXT_SUFFIXES or p.name in TEXT_NAMES) and p.is_file()
    )


def _anchors(page: Path) -> set[str]:
    return set(HEADING_ANCHOR.findall(page.read_text(encoding="utf-8")))


def _spec_anchor(section: str) -> str:
    return "spec-" + section.replace(".", "-")


def _line_problems(line: str, anchors: dict[str, set[str]], bare_ok: bool) -> list[str]:
    """What is wrong with the citations of one line (``anchors``: the heading anchors of
    spec.md and errata.md; ``bare_ok``: the line is on the errata page itself)."""
    spec, errata = anchors["spec"], anchors["errata"]
    out = [
        f"'{m.group(0)}' has no heading {{#{_spec_anchor(m.group(1))}}} in "
        "docs/design/spec.md"
        for m in SPEC_CITATION.finditer(line)
        if _spec_anchor(m.group(1)) not in spec
    ]
    out += [
        f"'{m.group(0)}' has no heading {{#{m.group(1).lower()}}} in docs/design/errata.md"
        for m in ERRATUM_CITATION.finditer(line)
        if m.group(1).lower() not in errata
    ]
    out += [
        f"link '{m.group(0)}' has no such heading anchor"
        for m in PAGE_LINK.finditer(line)
        if m.group(2) not in anchors[m.group(1)]
    ]
    out += [
        f"'{m.group(0)}…' is the retired citation form: write 'design spec §N' "
        "(docs/design/spec.md)"
        for m in OLD_FORM.finditer(line)
    ]
    if not bare_ok:
        out += [
            f"bare '{m.group(0)}': write 'erratum {m.group(0)}' (docs/design/errata.md)"
            for m in BARE_ERRATUM.finditer(line)
        ]
    return out


def _citation_problems(files: list[Path]) -> list[str]:
    """One line per citation without a target heading, per retired-form citation and per
    bare erratum id: ``file:line: what``."""
    anchors = {"spec": _anchors(SPEC_PAGE), "errata": _anchors(ERRATA_PAGE)}
    problems: list[str] = []
    for path in files:
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        rel = path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else path
        for n, line in enumerate(text.splitlines(), 1):
            for what in _line_problems(line, anchors, bare_ok=path == ERRATA_PAGE):
                problems.append(f"{rel}:{n}: {what}")
    return problems


def test_every_citation_of_the_design_pages_resolves() -> None:
    files = _source_files()
    assert SPEC_PAGE in files and ERRATA_PAGE in files
    problems = _citation_problems(files)
    assert not problems, "dangling citations:\n" + "\n".join(problems)


def test_citation_check_names_file_and_line_of_a_dangling_citation(
    tmp_path: Path,
) -> None:
    # The checker itself, on a file with two good and five bad citations.
    bad = tmp_path / "page.md"
    # The sample is assembled from pieces so that this file itself carries none of it.
    old, cite, e = "S" + "PEC", "design spec §", "E"
    bad.write_text(
        f"{cite}7.1 and erratum {e}7 resolve.\n"
        f"{cite}99.9 does not.\n"
        f"Nor does erratum {e}99, nor errata.md#{e.lower()}98.\n"
        f"The old form ({old} 7.1) and a bare {e}7 are refused.\n",
        encoding="utf-8",
    )
    problems = _citation_problems([bad])
    assert [p.split(": ", 1)[0] for p in problems] == [
        f"{bad}:2",
        f"{bad}:3",
        f"{bad}:3",
        f"{bad}:4",
        f"{bad}:4",
    ], problems
    assert "{#spec-99-9}" in problems[0] and "{#e99}" in problems[1]


def test_every_section_and_erratum_has_a_stable_anchor() -> None:
    """Each numbered section of spec.md and each erratum heading of errata.md carries the
    explicit anchor the citations resolve to."""
    spec = SPEC_PAGE.read_text(encoding="utf-8")
    for m in re.finditer(r"^#{2,3} (\d+(?:\.\d+)*) .*$", spec, re.MULTILINE):
        assert m.group(0).endswith(f"{{#{_spec_anchor(m.group(1))}}}"), m.group(0)
    errata = ERRATA_PAGE.read_text(encoding="utf-8")
    ids = re.findall(r"^## (E\d+) .*\{#(e\d+)\}$", errata, re.MULTILINE)
    assert ids and all(i.lower() == a for i, a in ids), ids
    assert len(ids) == len(re.findall(r"^## E\d+ ", errata, re.MULTILINE))


def test_layering_no_module_cycle_in_any_crate() -> None:
    """The in-crate layering rule of docs/design/architecture.md, in all four crates."""
    crates = ["env", "baselines", "vec_env", "python_pkg"]
    res = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "module_cycles.py"), *crates],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stdout + res.stderr


# ---- the README (also the package's long description) ----

README = ROOT / "README.md"
PYPROJECT = ROOT / "python_pkg" / "pyproject.toml"


def _requirement_name(req: str) -> str:
    """``ray[rllib]>=2.40`` → ``ray[rllib]``; ``colavgym[train]`` → ``train``."""
    name = re.split(r"[<>=!~; ]", req, maxsplit=1)[0]
    m = re.fullmatch(r"colavgym\[([\w,-]+)\]", name)
    return m.group(1) if m else name


def test_readme_extras_table_is_pyprojects_optional_dependencies() -> None:
    import tomllib

    extras = tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))["project"][
        "optional-dependencies"
    ]
    text = README.read_text(encoding="utf-8")
    table = text.split("<!-- extras -->\n", 1)[1]
    rows = _table_rows(table.split("\n\n", 1)[0], "extra")
    assert [r[0].strip("`") for r in rows] == list(extras)
    for (_, adds, _), (extra, reqs) in zip(rows, extras.items(), strict=True):
        for req in reqs:
            for name in _requirement_name(req).split(","):
                assert name.lower() in adds.lower(), (extra, name, adds)
    # The package's long description is this file.
    assert (ROOT / "python_pkg" / "README.md").resolve() == README.resolve()
    assert 'readme = "README.md"' in PYPROJECT.read_text(encoding="utf-8")


def test_readme_keeps_the_two_commands_and_links_only_absolute_urls() -> None:
    text = README.read_text(encoding="utf-8")
    sh = "\n".join(re.findall(r"```sh\n(.*?)```", text, re.S))
    assert re.search(r"^make demo\b", sh, re.M) and re.search(r"^make test\b", sh, re.M)
    # A link or picture relative to the repository breaks in the long description.
    targets = re.findall(r"\]\(([^)\s]+)\)", text)
    assert targets, "the README links nothing"
    relative = [t for t in targets if not t.startswith(("https://", "#"))]
    assert not relative, relative
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(pictures) == 1 and pictures[0].startswith(
        "https://raw.githubusercontent.com/colavgym/colavgym/main/"
    )
    local = ROOT / pictures[0].split("/main/", 1)[1]
    assert local.is_file(), f"the README's picture {local} is not in the repository"


def test_links_into_the_repository_name_files_that_exist() -> None:
    """The README's and the docs' absolute links to files of the repository
    (``.../blob/main/PATH``) name files of this tree."""
    blob = re.compile(r"https://github\.com/colavgym/colavgym/blob/main/([^)#\s]+)")
    pages = [README, *DOCS.rglob("*.md")]
    found = [(page, m) for page in pages for m in blob.findall(page.read_text())]
    assert len(found) >= 10
    missing = [
        f"{page.name}: {path}" for page, path in found if not (ROOT / path).is_file()
    ]
    assert not missing, missing


def test_every_python_block_of_the_readme_and_docs_compiles() -> None:
    pages = [README, *sorted(p for p in DOCS.rglob("*.md") if "design" not in p.parts)]
    for page in pages:
        text = page.read_text(encoding="utf-8")
        for n, code in enumerate(
            re.findall(r"^```python\n(.*?)^```$", text, re.M | re.S)
        ):
            compile(code, f"{page.relative_to(ROOT)} python block {n}", "exec")


# ---- the site: cross-references that render, offline ----

#: mkdocstrings' directive of an API page: ``::: colavgym.env``.
DIRECTIVE = re.compile(r"^::: ([\w.]+)$", re.M)
PACKAGE = ROOT / "python_pkg" / "python"


def _documented_modules() -> list[str]:
    return sorted(
        {
            m
            for p in (DOCS / "api").glob("*.md")
            for m in DIRECTIVE.findall(p.read_text())
        }
    )


def _module_file(module: str) -> Path:
    base = PACKAGE.joinpath(*module.split("."))
    return base / "__init__.py" if base.is_dir() else base.with_suffix(".py")


def _source_docstrings(path: Path) -> list[tuple[int, str]]:
    """(line, text) of every docstring of a file: module, classes, functions, and the
    attribute docstrings griffe reads (a string right after an assignment)."""
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = []
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if not isinstance(body, list):
            continue
        for stmt in body:
            if (
                isinstance(stmt, ast.Expr)
                and isinstance(stmt.value, ast.Constant)
                and isinstance(stmt.value.value, str)
            ):
                out.append((stmt.lineno, stmt.value.value))
    return out


def _runtime_role_problems(modules: list[str]) -> list[str]:
    """The roles in the docstrings mkdocstrings renders, read from the imported objects:
    each module's, its public members' defined there, and their public members' (or
    ``__init__``) defined in the class itself (inherited ones are not rendered)."""
    import importlib
    import inspect

    problems = []
    for module in modules:
        mod = importlib.import_module(module)
        objs: list[tuple[str, Any]] = [(module, mod)]
        for name, o in vars(mod).items():
            if name.startswith("_") or getattr(o, "__module__", None) != module:
                continue
            objs.append((f"{module}.{name}", o))
            if inspect.isclass(o):
                objs += [
                    (f"{module}.{name}.{k}", v)
                    for k, v in vars(o).items()
                    if not k.startswith("_") or k == "__init__"
                ]
        for where, o in objs:
            doc = getattr(o, "__doc__", None)
            if isinstance(o, property | staticmethod | classmethod):
                doc = getattr(o, "__func__", o).__doc__
            if isinstance(doc, str):
                problems += [
                    f"{where}: {m.group(0)}" for m in hooks.SPHINX_ROLE.finditer(doc)
                ]
    return problems


def test_no_api_docstring_holds_a_literal_sphinx_role() -> None:
    """mkdocstrings renders markdown: ``:class:`X``` would show as typed. The docstrings
    of every module an API page renders, read from the source and (where the package
    imports) from the objects themselves, use ``[`X`][colavgym.X]`` or backticks."""
    modules = _documented_modules()
    assert "colavgym.env" in modules and "colavgym.bench" in modules
    problems = []
    for module in modules:
        path = _module_file(module)
        for line, doc in _source_docstrings(path):
            problems += [
                f"{path.relative_to(ROOT)}:{line}: {m.group(0)}"
                for m in hooks.SPHINX_ROLE.finditer(doc)
            ]
    if _native is not None:
        problems += _runtime_role_problems(modules)
    assert not problems, "literal Sphinx roles:\n" + "\n".join(sorted(set(problems)))


def test_the_page_check_finds_roles_unresolved_refs_and_remote_scripts() -> None:
    fine = (
        '<script src="../javascripts/mathjax/tex-svg-full.js"></script>'
        '<a class="autorefs" href="env.html#colavgym.env"><code>colavgym.env</code></a>'
    )
    html = (
        "<p>See :class:<code>colavgym.X</code> and [<code>Y</code>][colavgym.Y].</p>"
        '<script src="https://cdn.example.org/mathjax.js"></script>'
        '<link rel="stylesheet" href="https://fonts.example.org/css">' + fine
    )
    problems = hooks.page_problems(html)
    assert len(problems) == 4, problems
    assert problems[0].startswith("literal Sphinx role ':class:<code>'")
    assert problems[1].startswith("unresolved cross-reference")
    assert "cdn.example.org" in problems[2] and "fonts.example.org" in problems[3]
    # A local script and a resolved cross-reference are fine.
    assert hooks.page_problems(fine) == []
    # A source docstring role is caught as written, too.
    assert hooks.SPHINX_ROLE.search("see :py:func:`colavgym.stats.names`")


def test_mkdocs_config_is_offline_and_browsable_from_the_file_system() -> None:
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    assert re.search(r"^use_directory_urls: false$", text, re.M)
    block = re.search(r"^extra_javascript:\n((?:  - .*\n)+)", text, re.M)
    assert block, "mkdocs.yml has no extra_javascript list"
    scripts = re.findall(r"^  - (.*)$", block.group(1), re.M)
    remote = [s for s in scripts if re.match(r"(https?:)?//", s.strip("'\""))]
    assert not remote, f"mkdocs.yml loads scripts from a CDN: {remote}"
    assert hooks.MATHJAX_SCRIPT in scripts
    # Nor anything else from another host (fonts, CSS): the theme's fonts are off.
    assert not re.search(r"^(extra_css|  font):.*https?://", text, re.M)
    assert re.search(r"^  font: false$", text, re.M)


def test_pages_show_sections_of_the_examples_and_link_the_whole_file() -> None:
    """A recipe shows the important lines (a named section, ``--8<-- "f.py:name"``),
    not a whole script, and links the full file."""
    include = re.compile(r'^--8<-- "([^":]+)(?::([\w-]+))?"$', re.M)
    found = 0
    for page in DOCS.rglob("*.md"):
        text = page.read_text(encoding="utf-8")
        for m in include.finditer(text):
            path, section = m.group(1), m.group(2)
            if not path.startswith("examples/"):
                continue
            found += 1
            assert section, f"{page.name} includes the whole of {path}"
            source = (ROOT / path).read_text(encoding="utf-8")
            assert f"# --8<-- [start:{section}]" in source, (path, section)
            assert f"/blob/main/{path}" in text, f"{page.name} does not link {path}"
    assert found >= 3


@needs_native
def test_the_bench_page_explains_the_rows_the_bench_prints() -> None:
    """docs/bench.md explains the avoidability row and the collision-kind row by the
    labels ``colavgym bench`` prints (bench/table.py), so a renamed row shows here."""
    from colavgym import bench
    from colavgym.bench.table import table_rows

    res = bench.run(
        ["baseline"], suite="head_on", episodes=1, num_envs=1, progress=False
    )
    labels = [label.strip() for label, _ in table_rows(res.summary)]
    page = (DOCS / "bench.md").read_text(encoding="utf-8")
    for label in (
        "avoidable collisions (manoeuvre grid)",
        "collisions: hull / sweep / inter-vessel",
    ):
        assert label in labels, labels
        assert f"`{label}`" in page, label
    assert "**inter-vessel**" in page
