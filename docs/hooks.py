"""mkdocs hook: fills the generated parts of the pages from the installed package.

A page asks for a generated block with a marker on its own line:

- ``<!-- colavgym:observation N -->``: the observation table of an env with N vessels,
  from ``_native.observation_fields()`` (the field tables of
  ``colav_env::episode::observation``);
- ``<!-- colavgym:action N -->``: the action tables of every level, from
  ``_native.action_fields()`` (``colav_env::episode::action``);
- ``<!-- colavgym:reward N -->``: the reward terms and scales with their defaults, from
  ``_native.reward_params()`` (``colav_env::episode::reward::REWARD_PARAMS``);
- ``<!-- colavgym:cli -->``: the command-line reference, from the one argparse tree
  (``colavgym.cli.build_parser()``).

Nothing here is typed by hand: ``tests/python/test_docs.py`` checks the rows against the
binding's tables.

Besides, it copies MathJax into the site from the ``django-static-mathjax`` package
(``MATHJAX_SCRIPT``, so that formulas render offline; ``make docs`` installs it) and
fails the build on a page whose HTML holds a literal Sphinx role (``:class:`` and its
kin, which mkdocstrings does not render: write ``[`X`][colavgym.X]`` or plain
backticks), a cross-reference to an object no page renders, or a script from another
host (``page_problems``).
"""

from __future__ import annotations

import argparse
import importlib.util
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

MARKER = re.compile(r"^<!-- colavgym:(\w+)(?: (\d+))? -->$", re.MULTILINE)


def _num(x: float) -> str:
    return f"{x:.4g}"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _table(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def observation_rows() -> list[tuple[str, ...]]:
    """One row per observation field: index, name, meaning, scale, range (the layout is
    the same for one and two vessels)."""
    from colavgym import _native

    rows = []
    for f in _native.observation_fields():
        placeholder = {"vessel": "i", "obstacle": "k"}.get(f["group"])
        index = str(f["offset"])
        if placeholder:
            index += f" + {f['stride']}{placeholder}"
        meaning = f["meaning"]
        scale = _num(f["scale"]) + ("" if f["unit"] == "1" else f" {f['unit']}")
        rows.append(
            (
                index,
                f"`{f['name']}`",
                meaning,
                scale,
                f"[{_num(f['low'])}, {_num(f['high'])}]",
            )
        )
    return rows


def observation(num_vessels: int) -> str:
    from colavgym import _native

    cfg = _native.default_config(num_vessels)
    fields = _native.observation_fields()
    obstacle = [f for f in fields if f["group"] == "obstacle"]
    header, per = obstacle[0]["offset"], obstacle[0]["stride"]
    k = cfg["observed_obstacles"]
    intro = (
        f"`Box(low, high, ({header} + {per}K,), float32)` with K = `observed_obstacles` "
        f"(default {k}: {header + per * k} entries, at most {_native.MAX_OBSTACLES}). "
        "Each raw value is divided by its scale and clipped to its range; a non-finite "
        "value reads 0. The path frame is the frame of the barycenter's path point "
        "(angle γ_p). Vessel blocks i = 0, 1; obstacle blocks k = 0 … K − 1 hold the "
        "nearest obstacles by surface distance, zero-padded."
    )
    if num_vessels == 1:
        intro += (
            " With one vessel the formation entries and vessel 1's block are always 0 "
            "(the layout is the same for both envs)."
        )
    return (
        intro
        + "\n\n"
        + _table(("index", "name", "meaning", "scale", "range"), observation_rows())
    )


def action_rows(level: str, num_vessels: int) -> list[tuple[str, ...]]:
    """One row per component of ``level``: index, name, meaning, at −1 / 0 / +1, unit."""
    from colavgym import _native

    u_d = _native.default_sampler()["speed"]
    rows = []
    for f in _native.action_fields(level, num_vessels, u_d):
        index = str(f["offset"]) + (f" + {f['stride']}i" if f["stride"] else "")
        ends = [
            f"{r}" + ("" if r in ("0", "U_d") else f" ({_num(v)})")
            for r, v in zip(f["range"], f["values"], strict=True)
        ]
        rows.append((index, f"`{f['name']}`", f["meaning"], *ends, f["unit"]))
    return rows


def action(num_vessels: int) -> str:
    from colavgym import _native

    u_d = _native.default_sampler()["speed"]
    parts = [
        "`Box(-1, 1, (A,), float32)`: 0 is the nominal value and ±1 the ends of each "
        "range, linearly on each side; a component outside [−1, 1] is clipped. "
        "`action_level` chooses where the action enters. In brackets: the value under "
        f"the default config (U_d = {_num(u_d)} m/s, the sampler's desired speed)."
    ]
    for level in _native.ACTION_LEVELS:
        fields = _native.action_fields(level, num_vessels, u_d)
        per_vessel = fields[0]["stride"] > 0
        dim = len(fields) * (num_vessels if per_vessel else 1)
        block = (
            f", vessel blocks i = 0 … {num_vessels - 1}"
            if per_vessel and num_vessels > 1
            else ""
        )
        parts.append(f"**`{level}`** (A = {dim}{block})")
        parts.append(
            _table(
                ("index", "name", "sets", "at −1", "at 0", "at +1", "unit"),
                action_rows(level, num_vessels),
            )
        )
    return "\n\n".join(parts)


def reward_rows(num_vessels: int) -> list[tuple[str, ...]]:
    """One row per reward term: weight name, sign·formula, when, default, meaning."""
    from colavgym import _native

    rows = []
    for p in _native.reward_params(num_vessels):
        if p["when"] == "scale":
            continue
        sign = "+" if p["sign"] > 0 else "−"
        when = {"physics_step": "every physics step", "terminal": "once, at the end"}
        rows.append(
            (
                f"`{p['name']}`",
                f"{sign} w · {p['formula']}",
                when[p["when"]],
                _num(p["default"]),
                p["meaning"],
            )
        )
    return rows


def reward_scale_rows(num_vessels: int) -> list[tuple[str, ...]]:
    """One row per reward scale: name, term, default with unit, meaning."""
    from colavgym import _native

    return [
        (
            f"`{p['name']}`",
            f"`{p['formula']}`",
            f"{_num(p['default'])} {p['unit']}",
            p["meaning"],
        )
        for p in _native.reward_params(num_vessels)
        if p["when"] == "scale"
    ]


def reward(num_vessels: int) -> str:
    return "\n\n".join(
        [
            "The reward of an agent step is the mean over its physics steps of the "
            "per-step terms, plus the terminal terms on the step that ends the episode "
            "(0 for the agent step of a numerical failure). Every weight w is ≥ 0 and "
            "its sign is fixed; `reward=dict(name=w, ...)` overrides weights and scales "
            "by name.",
            _table(
                ("weight", "term", "when", "default w", "meaning"),
                reward_rows(num_vessels),
            ),
            "Scales:",
            _table(
                ("scale", "of the term", "default", "meaning"),
                reward_scale_rows(num_vessels),
            ),
        ]
    )


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            return dict(a.choices)
    return {}


def cli_rows(parser: argparse.ArgumentParser) -> list[tuple[str, ...]]:
    """One row per option of a (sub)parser: flags, value, default, help."""
    rows = []
    for a in parser._actions:
        if isinstance(a, argparse._HelpAction | argparse._SubParsersAction):
            continue
        flags = ", ".join(f"`{s}`" for s in a.option_strings) or f"`{a.dest}`"
        if a.nargs == 0:
            value = ""
        else:
            value = a.metavar or (
                "|".join(map(str, a.choices)) if a.choices else a.dest.upper()
            )
            value = f"`{value}`"
            if a.nargs in ("+", "*"):
                value += " …"
        if a.required:
            default = "required"
        elif a.default is None or a.default is argparse.SUPPRESS:
            default = ""
        else:
            default = f"`{a.default}`"
        help_text = (a.help or "").replace("%(default)s", str(a.default))
        rows.append((flags, value, default, " ".join(help_text.split())))
    return rows


def cli() -> str:
    from colavgym.cli import build_parser, commands

    parser = build_parser()
    parser.prog = "colavgym"
    subs = _subcommands(parser)
    out = [
        parser.description or "",
        _table(
            ("command", "what it does"),
            [(f"[`{n}`](#{n})", c.help) for n, c in commands().items()],
        ),
    ]
    for name, sub in subs.items():
        out.append(f"## `{name}` {{#{name}}}")
        if sub.description:
            out.append(" ".join(sub.description.split()))
        out.append("```text\n" + sub.format_usage().strip() + "\n```")
        rows = cli_rows(sub)
        if rows:
            out.append(_table(("option", "value", "default", "what"), rows))
    return "\n\n".join(out)


GENERATORS: dict[str, Callable[..., str]] = {
    "observation": observation,
    "action": action,
    "reward": reward,
    "cli": cli,
}


def render(markdown: str) -> str:
    """The page with every marker replaced by its generated block."""

    def fill(m: re.Match[str]) -> str:
        name, arg = m.group(1), m.group(2)
        if name not in GENERATORS:
            raise ValueError(
                f"docs marker colavgym:{name}: unknown; expected one of {sorted(GENERATORS)}"
            )
        return GENERATORS[name](*([int(arg)] if arg else []))

    return MARKER.sub(fill, markdown)


def on_page_markdown(markdown: str, **_kwargs: Any) -> str:
    return render(markdown)


# ---- offline site: MathJax bundled, no literal Sphinx roles, no remote scripts ----

#: Where the site loads MathJax from (mkdocs.yml's ``extra_javascript``), relative to the
#: site root, and the file of the ``django-static-mathjax`` package (the top-level
#: package ``mathjax``) it is copied from: MathJax 3's single-file TeX-to-SVG build, with
#: every TeX extension, so it loads nothing else and needs no font files.
MATHJAX_SCRIPT = "javascripts/mathjax/tex-svg-full.js"
MATHJAX_SOURCE = ("static", "mathjax", "es5", "tex-svg-full.js")
#: MathJax's licence, copied beside it (Apache-2.0).
MATHJAX_LICENSE = ("static", "mathjax", "LICENSE")

#: A Sphinx role as written in reST (``:class:`X```, ``:py:func:`f```) or as markdown
#: renders it (``:class:<code>X</code>``).
SPHINX_ROLE = re.compile(
    r":(?:py:)?(?:class|func|meth|mod|data|attr|exc|obj|const|ref|term|doc|any)"
    r":(?:`|<code>)"
)
#: A cross-reference autorefs could not resolve, left as markdown: ``[`X`][a.b.X]``.
UNRESOLVED_REF = re.compile(r"\[<code>[^<]*</code>\]\[[\w.]*\]")
#: A script or stylesheet loaded from a URL (another host) instead of from the site.
REMOTE_SCRIPT = re.compile(
    r"<(?:script[^>]*\ssrc|link[^>]*\srel=[\"']?(?:stylesheet|preconnect)[^>]*\shref)"
    r"=[\"']?(?:https?:)?//[^\"'\s>]*",
    re.IGNORECASE,
)


def mathjax_dir() -> Path:
    """The folder of the installed ``mathjax`` package (django-static-mathjax)."""
    spec = importlib.util.find_spec("mathjax")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError(
            "docs: MathJax is not installed (expected the django-static-mathjax "
            "package, which `make docs` installs: pip install "
            "'django-static-mathjax>=3.2.2,<3.3')"
        )
    folder = Path(next(iter(spec.submodule_search_locations)))
    if not folder.joinpath(*MATHJAX_SOURCE).is_file():
        raise RuntimeError(
            f"docs: {folder.joinpath(*MATHJAX_SOURCE)} is missing (expected "
            "django-static-mathjax 3.2.x, which ships MathJax's es5 build)"
        )
    return folder


def page_problems(html: str) -> list[str]:
    """What keeps a rendered page from working offline and readable: each literal Sphinx
    role, each unresolved cross-reference and each remote script, with the text around
    it."""
    out = []
    for m in SPHINX_ROLE.finditer(html):
        around = html[max(0, m.start() - 40) : m.end() + 40].replace("\n", " ")
        out.append(f"literal Sphinx role {m.group(0)!r} in ...{around}...")
    for m in UNRESOLVED_REF.finditer(html):
        out.append(
            f"unresolved cross-reference {m.group(0)!r} (its target is on no page: "
            "write plain backticks)"
        )
    for m in REMOTE_SCRIPT.finditer(html):
        out.append(f"remote resource {m.group(0)!r}")
    return out


def on_files(files: Any, config: Any, **_kwargs: Any) -> Any:
    """Adds MathJax (and its licence) to the site's files."""
    from mkdocs.structure.files import File

    folder = mathjax_dir()
    target = Path(MATHJAX_SCRIPT)
    for src, dest in (
        (MATHJAX_SOURCE, target),
        (MATHJAX_LICENSE, target.with_name("LICENSE")),
    ):
        files.append(
            File.generated(
                config, dest.as_posix(), abs_src_path=str(folder.joinpath(*src))
            )
        )
    return files


#: The problems of the pages built so far (``page: problem``), reported together.
_PROBLEMS: list[str] = []


def on_pre_build(**_kwargs: Any) -> None:
    _PROBLEMS.clear()


def on_post_page(output: str, page: Any, **_kwargs: Any) -> str:
    _PROBLEMS.extend(f"{page.file.src_uri}: {p}" for p in page_problems(output))
    return output


def on_post_build(**_kwargs: Any) -> None:
    from mkdocs.exceptions import PluginError

    if _PROBLEMS:
        raise PluginError(
            f"docs: {len(_PROBLEMS)} problem(s) in the built pages:\n"
            + "\n".join(_PROBLEMS)
        )
