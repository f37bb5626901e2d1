#!/usr/bin/env python3
"""No module cycle in any crate: the `use` graph between sibling modules is acyclic.

Each `.rs` file (or `mod.rs` folder) under a crate's `src/` is a module. A reference
`crate::a::b::…`, `super::…` or `self::…` from module A to module B is an edge. Edges
between a module and its own ancestor are left out (a parent declares its children and a
child may use its parent's items); every other edge is lifted to the two siblings under
the modules' lowest common ancestor, and the graph of siblings in each folder must have
no cycle. Prints each cycle found, exits 1 if there is one.

Usage: tools/module_cycles.py CRATE_DIR...
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

PATH_RE = re.compile(r"\b(crate|super|self)((?:::[A-Za-z_][A-Za-z0-9_]*)+|::\{)")
USE_GROUP_RE = re.compile(r"\buse\s+(crate|super|self)::([^;]*);", re.S)
MOD_RE = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+([a-z_][a-z0-9_]*)\s*;", re.M)
CFG_TEST_RE = re.compile(r"#\[cfg\(test\)\]\s*mod\s+\w+\s*\{", re.S)


def module_files(src: Path) -> dict[tuple[str, ...], Path]:
    """Module path (tuple of names, () for the crate root) -> its file."""
    mods: dict[tuple[str, ...], Path] = {}
    for root_name in ("lib.rs", "main.rs"):
        if (src / root_name).exists():
            mods[()] = src / root_name
            break
    for f in src.rglob("*.rs"):
        rel = f.relative_to(src).with_suffix("")
        parts = rel.parts
        if parts in (("lib",), ("main",)) or parts[0] == "bin":
            continue
        if parts[-1] == "mod":
            parts = parts[:-1]
        mods[tuple(parts)] = f
    return mods


def strip(text: str) -> str:
    """Source without comments, string and char literals and an inline test module."""
    out: list[str] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
        elif (m := re.compile(r'b?r(#*)"').match(text, i)) and (
            i == 0 or not text[i - 1].isalnum()
        ):
            close = '"' + m.group(1)
            j = text.find(close, m.end())
            i = n if j < 0 else j + len(close)
            out.append('""')
        elif c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            i += 1
            out.append('""')
        elif c == "'" and (m := re.compile(r"'(?:\\.[^']*|[^\\'])'").match(text, i)):
            i = m.end()
            out.append("' '")
        else:
            out.append(c)
            i += 1
    text = "".join(out)
    m = CFG_TEST_RE.search(text)
    if m:
        text = text[: m.start()]
    return text


def expand_use(base: str, body: str) -> list[str]:
    """`use crate::{a::b, c::{d, e}}` -> ["crate::a::b", "crate::c::d", ...] (first levels)."""
    out: list[str] = []
    body = re.sub(r"\s+", "", body)

    def walk(prefix: str, s: str) -> None:
        depth, start, items = 0, 0, []
        for i, ch in enumerate(s):
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            elif ch == "," and depth == 0:
                items.append(s[start:i])
                start = i + 1
        items.append(s[start:])
        for item in items:
            if not item:
                continue
            if "{" in item:
                head, rest = item.split("{", 1)
                walk(prefix + head, rest[:-1] if rest.endswith("}") else rest)
            else:
                out.append(prefix + item.split(" as ")[0])

    walk(base + "::", body)
    return out


def reexports(mods) -> dict[tuple[tuple[str, ...], str], str]:
    """(module, name) -> the path a `pub use` in that module re-exports under that name."""
    out: dict[tuple[tuple[str, ...], str], str] = {}
    for here, f in mods.items():
        text = strip(f.read_text())
        for m in re.finditer(r"\bpub(?:\([^)]*\))?\s+use\s+([^;]*);", text, re.S):
            body = m.group(1).strip()
            head = body.split("::", 1)[0]
            if head not in ("crate", "super", "self") and (*here, head) not in mods:
                continue  # another crate's item
            if head not in ("crate", "super", "self"):
                body = "self::" + body
                head = "self"
            for full in expand_use(head, body.split("::", 1)[1]):
                name = full.rsplit("::", 1)[-1]
                out[(here, name)] = full
    return out


def resolve(
    path: str, here: tuple[str, ...], is_dir_mod: bool, mods, reexp=None, depth=0
):
    parts = path.split("::")
    head, rest = parts[0], [p for p in parts[1:] if p]
    if head == "crate":
        cur: tuple[str, ...] = ()
    else:
        # a file module's `self` is itself; its `super` is its parent
        cur = here
        if head == "super":
            cur = here[:-1]
        while rest and rest[0] == "super":
            cur, rest = cur[:-1], rest[1:]
    best = cur
    for p in rest:
        cand = (*best, p)
        if cand in mods:
            best = cand
            continue
        # an item re-exported here from elsewhere counts as a use of where it lives
        if reexp is not None and depth < 8 and (best, p) in reexp:
            target = resolve(reexp[(best, p)], best, False, mods, reexp, depth + 1)
            if target is not None:
                return target
        break
    return best


# One pass from files to edges to Tarjan's components, read top to bottom.
def cycles(crate: Path) -> list[list[str]]:  # noqa: C901
    src = crate / "src"
    mods = module_files(src)
    reexp = reexports(mods)
    edges: dict[tuple[str, ...], set[tuple[str, ...]]] = {}
    evidence: dict[tuple[tuple[str, ...], tuple[str, ...]], str] = {}
    for here, f in mods.items():
        text = strip(f.read_text())
        paths = []
        for m in USE_GROUP_RE.finditer(text):
            paths += expand_use(m.group(1), m.group(2))
        text_wo_use = USE_GROUP_RE.sub("", text)
        for m in PATH_RE.finditer(text_wo_use):
            paths.append(m.group(1) + m.group(2).rstrip(":{"))
        for p in paths:
            target = resolve(p, here, f.name == "mod.rs", mods, reexp)
            if target is None or target == here:
                continue
            # an ancestor or a descendant: not a layering edge
            n = min(len(here), len(target))
            if here[:n] == target[:n]:
                continue
            k = 0
            while here[k] == target[k]:
                k += 1
            a, b = here[: k + 1], target[: k + 1]
            edges.setdefault(a, set()).add(b)
            evidence.setdefault((a, b), f"{f.relative_to(crate)}: {p}")
    # strongly connected components (Tarjan): each one with more than one module is a cycle
    index: dict[tuple[str, ...], int] = {}
    low: dict[tuple[str, ...], int] = {}
    stack: list[tuple[str, ...]] = []
    on: set[tuple[str, ...]] = set()
    found: list[list[str]] = []

    def connect(u: tuple[str, ...]) -> None:
        index[u] = low[u] = len(index)
        stack.append(u)
        on.add(u)
        for v in sorted(edges.get(u, ())):
            if v not in index:
                connect(v)
                low[u] = min(low[u], low[v])
            elif v in on:
                low[u] = min(low[u], index[v])
        if low[u] == index[u]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == u:
                    break
            if len(comp) > 1:
                members = set(comp)
                found.append(
                    sorted(
                        f"{'::'.join(a) or 'crate'} -> {'::'.join(b)} ({evidence[(a, b)]})"
                        for a in members
                        for b in edges.get(a, ())
                        if b in members
                    )
                )

    for u in sorted(edges):
        if u not in index:
            connect(u)
    return found


def main(argv: list[str]) -> int:
    bad = 0
    for crate in argv or ["env", "baselines", "vec_env", "python_pkg"]:
        for comp in cycles(Path(crate)):
            print(f"{crate}: module cycle through:")
            for edge in comp:
                print(f"    {edge}")
            bad += 1
    if bad:
        print(f"{bad} module cycle(s); a module must not use one that uses it back")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
