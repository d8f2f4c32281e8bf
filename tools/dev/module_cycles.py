#!/usr/bin/env python3
"""Report import circles between the modules of each crate in crates/.

A module is a file (`a.rs`) or a folder (`a/mod.rs` and what is in it). Every
`crate::a::...` and `super::b...` path in a file's code (comments dropped) is
an edge between the two modules, taken at the level where their paths part:
`reproduce/sets.rs` naming `crate::cache_key` is the edge reproduce -> cache_key
among the crate's top-level modules. A circle among the children of any one
module (or of the crate root) is reported, and the script exits with 1.
Usage: python3 tools/dev/module_cycles.py [ROOT]
"""
import re
import sys
from collections import defaultdict
from pathlib import Path

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


def module_path(src: Path, f: Path):
    parts = list(f.relative_to(src).with_suffix("").parts)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return parts


def strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return "\n".join(line.split("//", 1)[0] for line in text.splitlines())


def targets(code: str, here, is_dir_module: bool):
    # `super` is the parent of the module the file is, whether the file is `a/b.rs`
    # or `a/b/mod.rs` (both the module a::b): here[:-1].
    out = []
    for m in re.finditer(r"\b(crate|super)::(\{[^}]*\}|" + IDENT + ")", code):
        base = [] if m.group(1) == "crate" else here[:-1]
        heads = [m.group(2)]
        if heads[0].startswith("{"):
            heads = [h.strip().split("::")[0] for h in heads[0][1:-1].split(",")]
        for h in heads:
            if re.fullmatch(IDENT, h) and h not in ("self", "super", "crate"):
                out.append(base + [h])
    return out


def cycles_in(graph):
    colour, stack, found = {}, [], []

    def visit(n):
        colour[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if colour.get(m) == 1:
                found.append(stack[stack.index(m):] + [m])
            elif m not in colour:
                visit(m)
        stack.pop()
        colour[n] = 2

    for n in sorted(graph):
        if n not in colour:
            visit(n)
    return found


def main(root: Path) -> int:
    bad = 0
    for src in sorted(root.glob("crates/*/src")):
        graphs = defaultdict(lambda: defaultdict(set))
        for f in sorted(src.rglob("*.rs")):
            here = module_path(src, f)
            code = strip_comments(f.read_text())
            for t in targets(code, here, f.name == "mod.rs"):
                i = 0
                while i < min(len(here), len(t)) and here[i] == t[i]:
                    i += 1
                if i < len(here) and i < len(t):
                    graphs[tuple(here[:i])][here[i]].add(t[i])
        for parent, graph in sorted(graphs.items()):
            for c in cycles_in(graph):
                bad += 1
                where = "::".join(parent) or "crate root"
                print(f"{src.parent.name} ({where}): " + " -> ".join(c))
    if bad:
        print(f"{bad} import circle(s)")
        return 1
    print("no import circles between modules")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else ".")))
