#!/usr/bin/env python3
"""Fail when the modules of a Rust crate use each other in a circle, at every level.

Top level: the modules and folders under `src/` (`crate::X` references). Inside a folder: its
files (`super::X` references, and `crate::FOLDER::X` back through the folder's face resolved to
the file that defines X). Comments and `#[cfg(test)] mod tests` are not dependencies. Prints one
`cycle: a -> b -> a` line per circle and exits 1 if there is any.

Usage: module_cycles.py crates/NAME/src [...]
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ITEM = re.compile(
    r"^pub(?:\((?:crate|super)\))? "
    r"(?:const fn|unsafe fn|fn|struct|enum|const|type|trait|static|mod) "
    r"([A-Za-z_][A-Za-z0-9_]*)",
    re.M,
)


def code(path: Path) -> str:
    text = re.sub(
        r"#\[cfg\(test\)\]\s*(pub(\(crate\))? )?mod tests\s*\{.*", "", path.read_text(), flags=re.S
    )
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//.*", "", text)


def refs(text: str, prefix: str) -> set[str]:
    out = set(re.findall(rf"\b{prefix}::([A-Za-z_][A-Za-z0-9_]*)", text))
    for group in re.findall(rf"\b{prefix}::\{{([^}}]*)\}}", text):
        out |= set(re.findall(r"(?:^|,)\s*([A-Za-z_][A-Za-z0-9_]*)", group))
    return out


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def check(src: Path) -> list[str]:
    found = []
    top: dict[str, set[str]] = {}
    folders: dict[str, list[Path]] = {}
    for p in sorted(src.rglob("*.rs")):
        rel = p.relative_to(src).parts
        if rel[0] in ("lib.rs", "main.rs") or "tests" in rel:
            continue
        name = rel[0][:-3] if rel[0].endswith(".rs") else rel[0]
        top.setdefault(name, set()).update(refs(code(p), "crate"))
        if len(rel) == 2 and rel[1] != "mod.rs":
            folders.setdefault(name, []).append(p)
    edges = {m: {r for r in rs if r in top and r != m} for m, rs in top.items()}
    found += [f"cycle: {src}: " + " -> ".join(c + [c[0]]) for c in cycles(edges)]
    for folder, files in folders.items():
        defs = {}
        for p in files:
            for item in ITEM.findall(code(p)):
                defs.setdefault(item, p.stem)
        sub: dict[str, set[str]] = {}
        for p in files:
            text = code(p)
            used = {r for r in refs(text, "super") if r in {f.stem for f in files}}
            used |= {defs[r] for r in refs(text, f"crate::{folder}") if r in defs}
            sub[p.stem] = used - {p.stem}
        found += [f"cycle: {src}/{folder}: " + " -> ".join(c + [c[0]]) for c in cycles(sub)]
    return found


def main() -> int:
    found = [line for arg in sys.argv[1:] for line in check(Path(arg))]
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
