#!/usr/bin/env python3
"""The include direction of include/mms: every #include "mms/..." from one unit into another must
be an edge the table in docs/ARCHITECTURE.md ("Include direction") allows. A unit is the folder
under include/mms (its umbrella include/mms/<unit>.hpp counts as the unit; mms.hpp may include
everything). Fails, naming file:line and the edge, on a back-edge, on a unit the table does not
list, and on a table that is not a DAG.

usage: include_direction.py <repository root>"""
import pathlib
import re
import sys


def read_table(doc):
    """The fenced block after the '<!-- include-direction -->' marker: 'unit -> dep dep ...'."""
    text = doc.read_text(encoding="utf-8")
    m = re.search(r"<!-- include-direction -->\s*```[a-z]*\n(.*?)```", text, re.S)
    if not m:
        sys.exit(f"FAIL: {doc}: no '<!-- include-direction -->' block followed by a fenced table")
    allowed = {}
    for n, line in enumerate(m.group(1).splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        if "->" not in line:
            sys.exit(f"FAIL: {doc}: include-direction line {n} '{line}' is not 'unit -> deps'")
        unit, deps = (s.strip() for s in line.split("->", 1))
        allowed[unit] = set(deps.split())
    return allowed


def check_dag(allowed):
    state = {}

    def visit(u, trail):
        if state.get(u) == "done":
            return None
        if state.get(u) == "open":
            return trail + [u]
        state[u] = "open"
        for d in sorted(allowed.get(u, ())):
            cycle = visit(d, trail + [u])
            if cycle:
                return cycle
        state[u] = "done"
        return None

    for u in sorted(allowed):
        cycle = visit(u, [])
        if cycle:
            return cycle
    return None


def unit_of(rel):
    """Unit of a path relative to include/mms ('control/nmpc.hpp' -> control, 'optim.hpp' -> optim)."""
    parts = pathlib.PurePosixPath(rel).parts
    if len(parts) == 1:
        stem = pathlib.PurePosixPath(parts[0]).stem
        return "*" if stem == "mms" else stem
    return parts[0]


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    inc = root / "include" / "mms"
    doc = root / "docs" / "ARCHITECTURE.md"
    allowed = read_table(doc)
    problems = []
    cycle = check_dag(allowed)
    if cycle:
        problems.append(f"{doc}: the include-direction table has a cycle: {' -> '.join(cycle)}")
    units = {p.name for p in inc.iterdir() if p.is_dir()}
    for u in sorted(units - set(allowed)):
        problems.append(f"{doc}: unit '{u}' (include/mms/{u}/) is not in the include-direction table")
    for u in sorted(set(allowed) - units):
        problems.append(f"{doc}: the include-direction table lists '{u}', which is not a folder of include/mms")
    edges = 0
    for f in sorted(inc.rglob("*.hpp")):
        rel = f.relative_to(inc).as_posix()
        src = unit_of(rel)
        if src == "*":
            continue
        for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            m = re.match(r'\s*#\s*include\s+"mms/([^"]+)"', line)
            if not m:
                continue
            dst = unit_of(m.group(1))
            if dst == src:
                continue
            edges += 1
            if dst == "*" or dst not in allowed.get(src, set()):
                problems.append(f"include/mms/{rel}:{n}: {src} -> {dst} (includes mms/{m.group(1)}): "
                                f"against the include direction of docs/ARCHITECTURE.md")
    for p in problems:
        print("FAIL:", p)
    if problems:
        print(f"FAIL: {len(problems)} problem(s)")
        return 1
    print(f"ok: {edges} includes across {len(units)} units, all with the documented direction")
    return 0


if __name__ == "__main__":
    sys.exit(main())
