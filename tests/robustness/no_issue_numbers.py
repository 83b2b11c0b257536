#!/usr/bin/env python3
"""No issue numbers in the code: a comment under include/, examples/, src/, bench/, tests/ or
scripts/ cites the document that holds the fact (docs/planning.md, docs/wind_matrix.md,
docs/references.md, ...), never "issue 35" or "#30", which a reader of the repository (or of the
installed headers) cannot open. Fails, naming file:line and the text, on "issue N" / "issues N" /
"issue #N" and on a bare "#N" (1-4 digits, not an HTML entity "&#N;"; not in .html/.css/.js, where "#111" is a colour).
The installed headers (include/) cite only what is in the repository: every "dir/name.md" they
name must be a file of the repository (a bare "name.md" that is not one fails too).
--self-test first proves the check fails on each form and passes on a clean file.

usage: no_issue_numbers.py [--self-test] <repository root>"""
import pathlib
import re
import sys
import tempfile

FOLDERS = ("include", "examples", "src", "bench", "tests", "scripts")
# Text files only; data (recorded situations, fuzz corpora, DEMs) is not prose.
SUFFIXES = {".hpp", ".h", ".inl", ".cpp", ".cc", ".in", ".py", ".sh", ".cmake", ".txt", ".md",
            ".json", ".html", ".js", ".css"}
SKIP_PARTS = {"corpus"}
ISSUE = re.compile(r"\bissues?\s+#?\d+", re.I)
HASH = re.compile(r"(?<![&\w#])#\d{1,4}\b(?![0-9a-fA-F])")
COLOUR_SUFFIXES = {".html", ".css", ".js"}
CITED_DOC = re.compile(r"(?<![\w./-])((?:[\w-]+/)*[\w-]+\.md)\b")


def find(root, me=None):
    """(problems, files checked) under root's FOLDERS."""
    problems = []
    files = 0
    for folder in FOLDERS:
        base = root / folder
        if not base.is_dir():
            continue
        for f in sorted(base.rglob("*")):
            if not f.is_file() or (me is not None and f.resolve() == me):
                continue
            if f.suffix not in SUFFIXES and f.name != "CMakeLists.txt":
                continue
            if SKIP_PARTS & set(f.relative_to(root).parts):
                continue
            files += 1
            for n, line in enumerate(f.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
                m = ISSUE.search(line) or (None if f.suffix in COLOUR_SUFFIXES else HASH.search(line))
                if m:
                    problems.append(f"{f.relative_to(root)}:{n}: '{m.group(0)}' (cite the doc that holds the fact)")
    return problems, files


def uncited(root):
    """Headers under include/ that cite a .md file the repository does not have."""
    problems = []
    base = root / "include"
    for f in sorted(base.rglob("*")) if base.is_dir() else []:
        if not f.is_file() or f.suffix not in {".hpp", ".h", ".inl"}:
            continue
        for n, line in enumerate(f.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            for m in CITED_DOC.finditer(line):
                if not (root / m.group(1)).is_file():
                    problems.append(f"{f.relative_to(root)}:{n}: cites '{m.group(1)}', not a file of the repository")
    return problems


def self_test():
    """The check must fail on each form of an issue number and pass on the clean lines."""
    bad = ["// measured in issue 30", "/// (Issue #5 checks)", "# see issues 12", "// fixed by #34 item 2"]
    clean = ["#include <vector>", "// colour: &#9654; and item 5 of the table", "x = a#b"]
    with tempfile.TemporaryDirectory() as d:
        src = pathlib.Path(d) / "include"
        src.mkdir()
        for k, line in enumerate(bad):
            (src / f"bad{k}.hpp").write_text(line + "\n", encoding="utf-8")
        (src / "clean.hpp").write_text("\n".join(clean) + "\n", encoding="utf-8")
        (src / "page.html").write_text("<style>#mode { color: #111; }</style>\n", encoding="utf-8")
        problems, _ = find(pathlib.Path(d))
        (pathlib.Path(d) / "docs").mkdir()
        (pathlib.Path(d) / "docs" / "here.md").write_text("x\n", encoding="utf-8")
        (src / "cites.hpp").write_text("// docs/here.md and docs/gone.md, shared/x.md\n", encoding="utf-8")
        cites = [p.split("'")[1] for p in uncited(pathlib.Path(d))]
    flagged = sorted(p.split(":", 1)[0] for p in problems)
    want = sorted(f"include/bad{k}.hpp" for k in range(len(bad)))
    if flagged != want:
        print(f"FAIL: self-test: flagged {flagged}, expected exactly {want}")
        return False
    if cites != ["docs/gone.md", "shared/x.md"]:
        print(f"FAIL: self-test: uncited documents {cites}, expected exactly ['docs/gone.md', 'shared/x.md']")
        return False
    return True


def main():
    args = sys.argv[1:]
    if args and args[0] == "--self-test":
        if not self_test():
            return 1
        args = args[1:]
    root = pathlib.Path(args[0] if args else ".").resolve()
    problems, files = find(root, pathlib.Path(__file__).resolve())
    problems += uncited(root)
    for p in problems:
        print("FAIL:", p)
    if problems:
        print(f"FAIL: {len(problems)} issue number(s) in the code or citation(s) of files not in the repository")
        return 1
    print(f"ok: no issue numbers in {files} files under {', '.join(FOLDERS)}; the headers cite only repository files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
