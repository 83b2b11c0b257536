#!/usr/bin/env python3
"""scripts/test_cache.py — which ctest entries of a tree scripts/test.sh must run, and which it may
reuse from the last passing run, as Bazel's test cache does.

  test_cache.py plan     --root DIR --tree BUILD_DIR --preset NAME [--all]
  test_cache.py record   --root DIR --tree BUILD_DIR --preset NAME --junit FILE
  test_cache.py run      --root DIR --cache FILE --name STEP [--input PATH]... [--value V]...
                         [--tracked-except REGEX] --log LOG -- COMMAND...
  test_cache.py reusable --root DIR --cache FILE --name STEP [--input ...] [--value ...]
  test_cache.py store    --root DIR --cache FILE --name STEP --rc CODE

`plan` lists the preset's tests (`ctest --preset NAME --show-only=json-v1`), gives each a key
(below), writes them to BUILD_DIR/mms-test-cache-NAME.pending.json and prints one line
"RUN <total> <to run> <test numbers, comma-separated or - for none>" for
`ctest --preset NAME -I 0,0,0,<numbers>` (with a preset's name filters, ctest 3.25 counts -I's
numbers in the filtered list, not the tree's). A test is reused when the key it had at its last pass is its key now.
`--all` (or MMS_TEST_CACHE=0 in the environment) runs every test. `record` reads ctest's JUnit
file of the run and stores the key of every test that passed; a failed, skipped or not-run test
loses its entry, so it runs next time. A fresh build tree has no cache file: everything runs.

The key is conservative: a test is re-run whenever anything it could read may have changed.
A Catch2 case (an entry `test_<area> "<case>" -w NoTests`) is keyed by what it reads instead of its
program's bytes: below, "A Catch2 case's key". The steps of scripts/test.sh that are no ctest
entry (the fuzzers, the consumer checks) are keyed by `run` / `reusable` + `store`: below, "Steps".
Any other entry's key:
  - the test's ctest entry: name, command, working directory, environment and other properties
    (COST only orders the tests, it is left out);
  - every file its command names (also inside -DVAR=a|b arguments): the content of files under the
    checkout (the test executable, the programs and scripts it runs, the objects it inspects),
    with the programs' shared libraries that live under the checkout; name, size and mtime of
    files elsewhere (interpreters, compilers);
  - the content of every file of the checkout that git tracks or would track (`git ls-files
    --cached --others --exclude-standard`) except C++ sources and Markdown: test data, corpora,
    configs, scripts, the presets. A program built from C++ sources carries them in its own hash;
    a test that runs no program of the checkout (a script or a compiler call: the format check,
    the compile-fail cases, the include-direction check) may read sources and docs, so it also
    keys on the content of every C++ and Markdown file;
  - name, size and mtime of every file under the directories the tests' environment points to
    outside the checkout (MMS_SHARED_DATA_DIR: the real DEMs);
  - the environment that changes results: CI, MMS_* (but MMS_TEST_CACHE), the sanitizers'
    *SAN_OPTIONS, PATH, the locale; the installed packages (/var/lib/dpkg/status) and the
    toolchain's programs.
A script test may narrow what it reads with ctest LABELS: mms-cache:reads-sources-under=DIR
(repeatable: the C++ and Markdown under DIR only), mms-cache:reads-no-sources (none).
"""
import argparse
import hashlib
import json
import os
import re
import subprocess
import sys

# What only the tests that run no program of the checkout read: C++ sources (a program carries them
# in its own hash) and Markdown (the include-direction check reads docs/ARCHITECTURE.md; no program
# reads a .md file).
SOURCE_SUFFIXES = (".cpp", ".hpp", ".h", ".cc", ".cxx", ".hh", ".ipp", ".inl", ".md")
ENV_PATTERN = re.compile(r"^(CI|MMS_(?!TEST_CACHE$).*|[A-Z]*SAN_OPTIONS|PATH|LANG|LC_.*|TZ)$")
TOOLS = ("g++", "gcc", "clang++", "clang", "cmake", "ctest", "ninja", "python3", "bash", "nm", "ld")

_file_hashes = {}


def digest(data):
    return hashlib.sha256(data).hexdigest()


def file_hash(path):
    st = os.stat(path)
    stamp = (st.st_size, st.st_mtime_ns, st.st_ino)
    got = _file_hashes.get(path)
    if got and got[0] == stamp:
        return got[1]
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    _file_hashes[path] = (stamp, h.hexdigest())
    return h.hexdigest()


def stat_line(path):
    try:
        st = os.stat(path)
    except OSError:
        return f"{path} missing"
    return f"{os.path.realpath(path)} {st.st_size} {st.st_mtime_ns}"


def is_elf(path):
    try:
        with open(path, "rb") as f:
            return f.read(4) == b"\x7fELF"
    except OSError:
        return False


def under(path, root):
    return os.path.commonpath([os.path.realpath(path), root]) == root


TEST_FILE = re.compile(r"^tests/.*\.test\.cpp$")
CXX_SUFFIXES = tuple(x for x in SOURCE_SUFFIXES if x != ".md")
# The build's description: what it can change about a Catch2 program (flags, defines, include paths,
# link inputs, generated headers, its ctest entries) is in that case's key already (the recipe and
# the entry), so an edit of it alone (a preset's test filter, a comment) re-runs no Catch2 case.
BUILD_DESCRIPTION = re.compile(r"(^|/)(CMakeLists\.txt|CMakePresets\.json|CMakeUserPresets\.json|[^/]*\.cmake)$")


class Checkout:
    """The content hashes of the checkout's tracked and trackable files (git ls-files), in three
    parts: the files that are neither C++ nor Markdown (every key holds them; a Catch2 case's key
    holds them but the build's description, BUILD_DESCRIPTION), the C++ and Markdown files (the
    key of a test that runs no program of the checkout), and the C++ files that are no area's
    test file (tests/**/*.test.cpp: the key of a Catch2 case), with each test file's own hash."""

    def __init__(self, root):
        out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             check=True, capture_output=True).stdout
        other, other_but_build = hashlib.sha256(), hashlib.sha256()
        cxx, shared = hashlib.sha256(), hashlib.sha256()
        self.root, self.test_files, self.source_lines = root, {}, []
        for rel in sorted(set(out.decode().split("\0")) - {""}):
            path = os.path.join(root, rel)
            if not os.path.isfile(path): # deleted but still in the index
                h = "missing"
            else:
                h = file_hash(path)
            line = f"{rel} {h}\n".encode()
            if not rel.endswith(SOURCE_SUFFIXES):
                other.update(line)
                if not BUILD_DESCRIPTION.search(rel):
                    other_but_build.update(line)
                continue
            cxx.update(line)
            self.source_lines.append((rel, line))
            if TEST_FILE.match(rel):
                self.test_files[rel] = h
            elif rel.endswith(CXX_SUFFIXES):
                shared.update(line)
        self.other, self.other_but_build = other.hexdigest(), other_but_build.hexdigest()
        self.cxx, self.cxx_but_tests = cxx.hexdigest(), shared.hexdigest()

    def sources_under(self, dirs):
        """The content hash of the C++ and Markdown files under the directories (relative, '/'-ended)."""
        h = hashlib.sha256(json.dumps(dirs).encode())
        for rel, line in self.source_lines:
            if rel.startswith(tuple(dirs)):
                h.update(line)
        return h.hexdigest()


def tree_stats(path):
    """Name, size and mtime of every file under path (or of path itself)."""
    if os.path.isfile(path):
        return [stat_line(path)]
    lines = []
    for dirpath, dirnames, filenames in os.walk(path):
        dirnames.sort()
        lines += [stat_line(os.path.join(dirpath, f)) for f in sorted(filenames)]
    return lines


def environment_key():
    env = sorted(f"{k}={v}" for k, v in os.environ.items() if ENV_PATTERN.match(k))
    tools = []
    for tool in TOOLS:
        for d in os.environ.get("PATH", "").split(os.pathsep):
            p = os.path.join(d, tool)
            if os.path.isfile(p):
                tools.append(f"{tool}: {stat_line(p)}")
                break
    dpkg = "/var/lib/dpkg/status"
    packages = file_hash(dpkg) if os.path.isfile(dpkg) else "none"
    return digest(json.dumps([env, tools, packages]).encode())


def our_libraries(elf, root, cache={}):
    """The shared libraries under the checkout that elf loads (ldd), empty for objects."""
    if elf in cache:
        return cache[elf]
    libs = []
    try:
        out = subprocess.run(["ldd", elf], capture_output=True, text=True, timeout=30).stdout
        for m in re.finditer(r"=>\s*(/\S+)", out):
            if under(m.group(1), root):
                libs.append(m.group(1))
    except (OSError, subprocess.SubprocessError):
        libs = ["ldd failed"]
    cache[elf] = sorted(libs)
    return cache[elf]


def argument_paths(arg):
    """The paths an argument may name: itself, or the values of -DVAR=a|b."""
    value = arg.split("=", 1)[1] if arg.startswith("-D") and "=" in arg else arg
    return [p for p in re.split(r"[|;]", value) if p.startswith("/")]


def test_key(test, root, build, shared):
    command = test.get("command") or []
    props = {p["name"]: p["value"] for p in test.get("properties", []) if p["name"] != "COST"}
    parts = {"name": test["name"], "command": command, "properties": props, "files": [], "dirs": []}
    runs_ours = False
    for arg in command:
        for path in argument_paths(arg):
            if os.path.isfile(path):
                if under(path, root):
                    parts["files"].append(f"{path} {file_hash(path)}")
                    if is_elf(path):
                        runs_ours = True
                        for lib in our_libraries(path, root):
                            parts["files"].append(f"{lib} {file_hash(lib)}")
                else:
                    parts["files"].append(stat_line(path))
    env = props.get("ENVIRONMENT", [])
    for entry in env if isinstance(env, list) else [env]:
        value = str(entry).split("=", 1)[-1]
        for path in value.split(os.pathsep):
            if path.startswith("/") and os.path.exists(path) and not under(path, root):
                if path not in shared:
                    shared[path] = digest("\n".join(tree_stats(path)).encode())
                parts["dirs"].append(f"{path} {shared[path]}")
    # a script test that says it reads none of the checkout's C++ or docs (its own project, say)
    labels = props.get("LABELS", [])
    labels = labels if isinstance(labels, list) else [labels]
    parts["reads_sources"] = not runs_ours and "mms-cache:reads-no-sources" not in labels
    # or only those under some directories (a compiler run with -I include on one file)
    parts["reads_under"] = sorted(l.split("=", 1)[1].strip("/") + "/" for l in labels
                                  if str(l).startswith("mms-cache:reads-sources-under="))
    return parts


# --- A Catch2 case's key: what it reads, not the whole program -------------------------------------
#
# A ctest entry of a Catch2 test program (catch_discover_tests: `test_<area> "<case>" -w NoTests`)
# runs one case. Its program is built from the area's test files (one or more unity batches), the
# C++ files that are no test file (headers, tests/support, tests/main.cpp, src/), the tree's flags
# and toolchain and the objects it links; the key holds those instead of the program's bytes:
#   - the content of the case's own file (Catch2 lists each case's file: --list-test-names-only
#     -v high);
#   - the namespace-scope surface of every other test file of the program (surface(), below): a
#     file compiled after it in a unity batch sees its declarations and macros, and in any batch
#     its static initializers run in every process and its external definitions share the
#     program's one-definition namespace. Its test-case bodies (and comments, layout) are left
#     out: a body runs only when its case is selected, and what it declares is local to it;
#   - every C++ file of the checkout that is no area's test file, by content;
#   - the program's build: its compile and link statements in build.ninja (rule, flags, defines,
#     include directories, link libraries), the content of the files it links that are not its
#     test objects (the Catch2 main, mms_instances, mms_io) and of the build tree's generated
#     headers on its include path;
#   - the checkout's other files, as every key (data, configs, scripts), but the build's description
#     (CMakeLists.txt, *.cmake, the presets): what it says about the program is in its build
#     statements (above) and its ctest entry (name, command, properties: also in the key).
# So an edit to one test case's body, or a comment, re-runs that file's cases only; an edit at
# namespace scope of a test file (a helper, a constant, a macro) re-runs every case of its program;
# a header edit re-runs every case that program has. A case whose file cannot be told (a name not
# in the listing, a file outside the checkout, a listing that fails) keeps the program-content key.

TEST_MACRO = re.compile(r"^(CATCH_)?(TEST_CASE\w*|SCENARIO\w*|TEMPLATE_\w*TEST_CASE\w*|ANON_TEST_CASE)$")
PUNCTUATORS = sorted("""%:%: ... <=> <<= >>= ->* :: -> ++ -- << >> <= >= == != && || += -= *= /= %= &= |= ^= .* ##
<: :> <% %> %:""".split(), key=len, reverse=True)
_LEX = re.compile(r"""
    (?P<ws>[ \t\r\f\v]+|\\\n)
  | (?P<nl>\n)
  | (?P<line>//(?:[^\n]|\\\n)*)
  | (?P<block>/\*.*?\*/)
  | (?P<raw>(?:u8|u|U|L)?R"(?P<delim>[^()\\ \t\n]{0,16})\()
  | (?P<str>(?:u8|u|U|L)?"(?:[^"\\\n]|\\.)*"\w*)
  | (?P<chr>(?:u8|u|U|L)?'(?:[^'\\\n]|\\.)+'\w*)
  | (?P<num>\.?[0-9](?:[eEpP][+-]|'[0-9A-Za-z_]|[0-9A-Za-z_.])*)
  | (?P<id>[A-Za-z_]\w*)
  | (?P<punct>""" + "|".join(re.escape(p) for p in PUNCTUATORS) + r"""|[^\sA-Za-z0-9_])
""", re.VERBOSE | re.DOTALL)


def cxx_tokens(text):
    """The C++ tokens of text, comments and layout dropped, each preprocessor directive one token
    ('#' and its tokens); None where it does not lex (an unterminated comment or literal)."""
    tokens, i, n, line_start, directive = [], 0, len(text), True, None
    while i < n:
        m = _LEX.match(text, i)
        if m is None:
            return None
        kind = m.lastgroup if m.lastgroup != "delim" else "raw"
        if kind == "raw":
            end = text.find(")" + m.group("delim") + '"', m.end())
            if end < 0:
                return None
            tok, i = text[i:end + len(m.group("delim")) + 2], end + len(m.group("delim")) + 2
        else:
            tok, i = m.group(0), m.end()
        if kind == "nl" or (kind == "line" and directive is None):
            if directive is not None:
                tokens.append("#" + " ".join(directive))
                directive = None
            line_start = True
            continue
        if kind in ("ws", "line", "block"):
            continue
        if tok == "#" and line_start and directive is None:
            directive, line_start = [], False
            continue
        line_start = False
        (directive if directive is not None else tokens).append(tok)
    if directive is not None:
        tokens.append("#" + " ".join(directive))
    return tokens


def surface(tokens):
    """tokens without the bodies of the test cases (TEST_CASE(...) { ... } -> TEST_CASE(...) {}),
    the preprocessor directives inside them kept; None where the parentheses or braces do not
    balance."""
    out, i, n = [], 0, len(tokens)
    while i < n:
        tok = tokens[i]
        out.append(tok)
        i += 1
        if not (TEST_MACRO.match(tok) and i < n and tokens[i] == "("):
            continue
        depth = 0
        while i < n: # the macro's arguments, kept: the case's name, tags, fixture, types
            out.append(tokens[i])
            depth += {"(": 1, ")": -1}.get(tokens[i], 0)
            i += 1
            if depth == 0:
                break
        if depth != 0:
            return None
        if i < n and tokens[i] == "{":
            depth = 0
            while i < n:
                t = tokens[i]
                depth += {"{": 1, "}": -1, "<%": 1, "%>": -1}.get(t, 0)
                if t.startswith("#"):
                    out.append(t)
                i += 1
                if depth == 0:
                    break
            if depth != 0:
                return None
            out.append("{}")
    return out


_surfaces = {}


def surface_hash(path):
    """The hash of the namespace-scope surface of a C++ file (its whole token stream where the
    bodies cannot be told apart)."""
    h = file_hash(path)
    if h not in _surfaces:
        with open(path, encoding="utf-8", errors="surrogateescape") as f:
            tokens = cxx_tokens(f.read())
        if tokens is None:
            _surfaces[h] = "unlexed " + h
        else:
            s = surface(tokens)
            _surfaces[h] = digest("\n".join(s if s is not None else ["unbalanced"] + tokens).encode())
    return _surfaces[h]


def ninja_statements(build):
    """{output: (rule, inputs, implicit inputs, {variable: value})} of build.ninja, and its rules'
    commands {rule: command}; empty where there is none."""
    statements, rules = {}, {}
    paths = [os.path.join(build, "build.ninja"), os.path.join(build, "CMakeFiles", "rules.ninja")]
    for path in paths:
        try:
            with open(path) as f:
                lines = f.read().replace("$\n", "").split("\n")
        except OSError:
            continue
        current = None
        for line in lines:
            if line.startswith("build "):
                outs, _, rest = line[6:].partition(": ")
                parts = rest.split(" || ")[0].split(" | ")
                words = parts[0].split()
                rule, inputs = (words[0], words[1:]) if words else ("", [])
                implicit = parts[1].split() if len(parts) > 1 else []
                current = (rule, inputs, implicit, {})
                for out in outs.split(" | ")[0].split():
                    statements[out.replace("$:", ":")] = current
            elif line.startswith("rule "):
                current = rules.setdefault(line[5:].strip(), {})
            elif line.startswith("  ") and current is not None and " = " in line:
                name, _, value = line.strip().partition(" = ")
                (current[3] if isinstance(current, tuple) else current)[name] = value
            elif not line.startswith("  "):
                current = None
    return statements, {name: r.get("command", "") for name, r in rules.items()}


class Program:
    """What a Catch2 test program is built from (build.ninja), and which case is in which file."""

    def __init__(self, exe, root, build, checkout, ninja, listings):
        self.ok, rel = False, os.path.relpath(exe, build)
        statements, rules = ninja
        link = statements.get(rel)
        if link is None or not os.path.basename(exe).startswith("test_"):
            return
        recipe = [rel, link[0], rules.get(link[0], ""),
                  {k: v for k, v in link[3].items() if k in ("FLAGS", "LINK_FLAGS", "LINK_LIBRARIES", "LINK_PATH")}]
        self.test_files, include_dirs = set(), set()
        for dep in link[1] + link[2]:
            compile_ = statements.get(dep)
            sources = compile_[1] if compile_ and compile_[0].startswith(("CXX_COMPILER", "C_COMPILER")) else []
            kinds = [self._test_files_of(src, root, build, checkout) for src in sources]
            if any(None in k for k in kinds):
                return # a unity batch of test files and others: not told apart
            if sources and all(kinds):
                continue # a test object: its files' content and surface are in the keys instead
            path = os.path.join(build, dep)
            recipe.append(f"{dep} {file_hash(path) if os.path.isfile(path) else 'missing'}")
        for out, (rule, sources, _, var) in sorted(statements.items()):
            if not out.startswith(os.path.join(os.path.dirname(rel), "CMakeFiles", os.path.basename(rel) + ".dir") + "/"):
                continue
            recipe.append([out, rule, rules.get(rule, ""),
                           {k: v for k, v in var.items() if k in ("FLAGS", "DEFINES", "INCLUDES")}])
            for inc in re.findall(r"(?:^|\s)-(?:I|isystem\s*)(\S+)", var.get("INCLUDES", "")):
                if under(inc, build) and os.path.isdir(inc):
                    include_dirs.add(inc)
            for src in sources:
                self.test_files.update(self._test_files_of(src, root, build, checkout))
        if not self.test_files:
            return
        for d in sorted(include_dirs): # generated headers (the build paths)
            for dirpath, dirnames, filenames in os.walk(d):
                dirnames.sort()
                recipe += [f"{os.path.join(dirpath, f)} {file_hash(os.path.join(dirpath, f))}" for f in sorted(filenames)]
        self.recipe = digest(json.dumps(recipe).encode())
        self.surfaces = {t: surface_hash(os.path.join(root, t)) for t in sorted(self.test_files)}
        self.files = self._listing(exe, root, checkout, listings)
        self.ok = self.files is not None

    @staticmethod
    def _test_files_of(src, root, build, checkout):
        """The test files (relative to root) an object's source is or includes (a unity batch)."""
        path = src if os.path.isabs(src) else os.path.join(build, src)
        if under(path, root) and os.path.relpath(path, root) in checkout.test_files:
            return [os.path.relpath(path, root)]
        if not os.path.basename(path).startswith("test_") or "/unity/" not in path:
            return []
        try:
            with open(path) as f:
                text = f.read()
        except OSError:
            return []
        found = []
        for inc in re.findall(r'^#include "([^"]+)"', text, re.MULTILINE):
            rel = os.path.normpath(os.path.join("tests", inc))
            if rel not in checkout.test_files:
                return [None] # a unity batch including something else: not told apart
            found.append(rel)
        return found

    @staticmethod
    def _listing(exe, root, checkout, listings):
        """{case name: its file relative to root, or None} from the program's own listing."""
        h = file_hash(exe)
        if h not in listings:
            try:
                out = subprocess.run([exe, "--list-test-names-only", "-v", "high"], capture_output=True,
                                     text=True, timeout=300, cwd=os.path.dirname(exe)).stdout
            except (OSError, subprocess.SubprocessError):
                return None
            cases = {}
            for line in out.splitlines():
                name, sep, where = line.rpartition("\t@")
                if not sep:
                    continue
                cases[name] = where.rsplit(":", 1)[0]
            if not cases:
                return None
            listings[h] = cases
        files = {}
        for name, where in listings[h].items():
            files[name] = resolve_listed(where, root, checkout)
        return files


def resolve_listed(where, root, checkout):
    """The checkout file (relative) a listed __FILE__ names: ccache makes it relative to the
    compile's directory (../../tests/area/x.test.cpp), so it is matched by its trailing parts."""
    if os.path.isabs(where):
        return os.path.relpath(where, root) if under(where, root) and os.path.isfile(where) else None
    parts = [p for p in where.split("/") if p not in ("", ".", "..")]
    for k in range(len(parts)):
        rel = "/".join(parts[k:])
        if os.path.isfile(os.path.join(root, rel)):
            return rel
    return None


def catch2_key(test, root, build, checkout, programs, ninja, listings):
    """The key parts of a Catch2 case (above), or None where the entry is no Catch2 case or its
    file cannot be told."""
    command = test.get("command") or []
    if len(command) < 2 or not os.path.isfile(command[0]) or not under(command[0], build):
        return None
    exe = os.path.realpath(command[0])
    if exe not in programs:
        programs[exe] = Program(exe, root, build, checkout, ninja, listings)
    program = programs[exe]
    if not program.ok:
        return None
    name = re.sub(r"\\([,\[\]])", r"\1", command[1]) # CatchAddTests.cmake escapes , [ ]
    own = program.files.get(name)
    if own is None or not os.path.isfile(os.path.join(root, own)):
        return None
    props = {p["name"]: p["value"] for p in test.get("properties", []) if p["name"] != "COST"}
    return {"name": test["name"], "command": command, "properties": props, "catch2_file": own,
            "own": file_hash(os.path.join(root, own)),
            "others": {f: s for f, s in program.surfaces.items() if f != own},
            "libraries": [f"{lib} {file_hash(lib)}" for lib in our_libraries(exe, root)],
            "recipe": program.recipe, "cxx_but_tests": checkout.cxx_but_tests}


def ctest_json(args, cwd):
    out = subprocess.run(["ctest", *args, "--show-only=json-v1"], check=True, capture_output=True, text=True,
                         cwd=cwd)
    return json.loads(out.stdout)["tests"]


def paths(a):
    build = os.path.realpath(a.tree)
    return build, os.path.join(build, f"mms-test-cache-{a.preset}.json"), os.path.join(
        build, f"mms-test-cache-{a.preset}.pending.json")


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def save(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(data, f, indent=0, sort_keys=True)
    os.replace(tmp, path)


def plan(a):
    root = os.path.realpath(a.root)
    build, cache_path, pending_path = paths(a)
    selected = ctest_json(["--preset", a.preset], root) # the preset's filters applied
    # ctest 3.25 applies -I to the list its name filters leave: a test's number is its place there
    numbers = {t["name"]: i + 1 for i, t in enumerate(selected)}
    checkout = Checkout(root)
    env = environment_key()
    shared, programs, ninja = {}, {}, ninja_statements(build)
    listings_path = os.path.join(build, f"mms-test-cache-{a.preset}.listings.json")
    listings = load(listings_path)
    cache = {} if a.all or os.environ.get("MMS_TEST_CACHE", "1") == "0" else load(cache_path)
    keys, run = {}, []
    for t in selected:
        parts = test_key(t, root, build, shared)
        case = catch2_key(t, root, build, checkout, programs, ninja, listings)
        kind = "catch2 case" if case is not None else "reads sources" if parts["reads_sources"] else "programs, scripts"
        if case is not None: # by what the case reads (above), not by its whole program
            parts = dict(case, dirs=parts["dirs"])
        elif parts["reads_sources"] and parts["reads_under"]:
            parts.update(sources=checkout.sources_under(parts["reads_under"]))
        else:
            parts.update(sources=checkout.cxx if parts["reads_sources"] else "")
        parts.update(env=env, checkout=checkout.other_but_build if case is not None else checkout.other)
        keys[t["name"]] = digest(json.dumps(parts, sort_keys=True).encode())
        if cache.get(t["name"]) != keys[t["name"]]:
            if t["name"] not in numbers:
                sys.exit(f"test_cache.py: '{t['name']}' of preset {a.preset} is not in {build}'s test list")
            run.append(numbers[t["name"]])
        if a.explain:
            print(f"{'run' if cache.get(t['name']) != keys[t['name']] else 'reuse'}\t{kind}\t{t['name']}",
                  file=sys.stderr)
    save(pending_path, keys)
    used = {file_hash(exe) for exe, p in programs.items() if p.ok and os.path.isfile(exe)}
    save(listings_path, {h: cases for h, cases in listings.items() if h in used})
    print(f"RUN {len(selected)} {len(run)} {','.join(map(str, sorted(run))) or '-'}")


def record(a):
    import xml.etree.ElementTree as ET
    build, cache_path, pending_path = paths(a)
    keys = load(pending_path)
    old = load(cache_path)
    cache = {name: key for name, key in old.items() if keys.get(name) == key} # reused, unchanged
    try:
        cases = ET.parse(a.junit).getroot().iter("testcase")
    except (OSError, ET.ParseError):
        cases = []
    for case in cases:
        name = case.get("name")
        passed = case.get("status") == "run" and case.find("failure") is None and case.find("skipped") is None
        if passed and name in keys:
            cache[name] = keys[name]
        else:
            cache.pop(name, None)
    save(cache_path, cache)
    os.remove(pending_path)


# --- Steps of scripts/test.sh that are no ctest entry: the fuzzers and the consumer checks ---------
#
# A step (a fuzzer's bounded run, a consumer build) is keyed like a test: its name, the values given
# (MMS_FUZZ_SECONDS), the content of the inputs given (a program with its libraries under the
# checkout, a directory's files by relative path and content, so a fresh temporary install prefix
# keys the same), the checkout's tracked files but those a regex leaves out, and the environment
# key. Its key is stored only when it exited 0: a crash, a failure or a run that never ended keeps
# none, and runs next time.

def step_key(a):
    root = os.path.realpath(a.root)
    parts = {"name": a.name, "command": a.command or [], "values": a.value or [], "inputs": [],
             "env": environment_key()}
    for path in a.input or []:
        if os.path.isfile(path):
            entry = [file_hash(path)]
            if is_elf(path):
                entry += [f"{os.path.relpath(lib, root)} {file_hash(lib)}" for lib in our_libraries(path, root)]
        elif os.path.isdir(path):
            entry = []
            for dirpath, dirnames, filenames in os.walk(path):
                dirnames.sort()
                entry += [f"{os.path.relpath(os.path.join(dirpath, f), path)} {file_hash(os.path.join(dirpath, f))}"
                          for f in sorted(filenames) if os.path.isfile(os.path.join(dirpath, f))]
        else:
            entry = ["missing"]
        parts["inputs"].append(entry)
    if a.tracked_except is not None:
        leave_out = re.compile(a.tracked_except)
        out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             check=True, capture_output=True).stdout
        h = hashlib.sha256()
        for rel in sorted(set(out.decode().split("\0")) - {""}):
            if not leave_out.search(rel):
                path = os.path.join(root, rel)
                h.update(f"{rel} {file_hash(path) if os.path.isfile(path) else 'missing'}\n".encode())
        parts["tracked"] = h.hexdigest()
    return digest(json.dumps(parts, sort_keys=True).encode())


class locked:
    """The step cache's lock: the fuzzers run side by side, each reading and writing the file."""

    def __init__(self, cache):
        self.path = cache + ".lock"

    def __enter__(self):
        import fcntl
        self.f = open(self.path, "w")
        fcntl.flock(self.f, fcntl.LOCK_EX)

    def __exit__(self, *_):
        self.f.close()


def step_reusable(a):
    """True when the step's key is the one stored at its last pass; the key is kept as pending."""
    key = step_key(a)
    with locked(a.cache):
        pending = load(a.cache + ".pending")
        pending[a.name] = key
        save(a.cache + ".pending", pending)
        if a.all or os.environ.get("MMS_TEST_CACHE", "1") == "0":
            return False
        return load(a.cache).get(a.name) == key


def step_store(a, rc):
    """NAME's pending key becomes its stored key when rc is 0; otherwise NAME loses its key."""
    with locked(a.cache):
        pending = load(a.cache + ".pending")
        cache = load(a.cache)
        key = pending.pop(a.name, None)
        if rc == 0 and key is not None:
            cache[a.name] = key
        else:
            cache.pop(a.name, None)
        save(a.cache, cache)
        save(a.cache + ".pending", pending)


def step_run(a):
    """reusable, else COMMAND (output to LOG) and store; prints REUSED or "RAN <exit code>"."""
    if step_reusable(a):
        print("REUSED", flush=True)
        return 0
    with open(a.log, "wb") as log:
        try:
            rc = subprocess.run(a.command, stdout=log, stderr=subprocess.STDOUT).returncode
        except OSError as e:
            log.write(f"test_cache.py: cannot run {a.command[0]}: {e}\n".encode())
            rc = 127
    step_store(a, rc)
    print(f"RAN {rc}", flush=True)
    return 0 if rc == 0 else 1


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("mode", choices=["plan", "record", "reusable", "store", "run"])
    p.add_argument("--root", required=True)
    p.add_argument("--tree")
    p.add_argument("--preset")
    p.add_argument("--all", action="store_true")
    p.add_argument("--junit")
    p.add_argument("--explain", action="store_true", help="plan: each test's decision and key kind on stderr")
    p.add_argument("--cache", help="a step's cache file (reusable, store, run)")
    p.add_argument("--name", help="the step's name")
    p.add_argument("--input", action="append", help="a file or directory the step reads (repeatable)")
    p.add_argument("--value", action="append", help="a value the step's result depends on (repeatable)")
    p.add_argument("--tracked-except", help="also key on the checkout's files but those this regex finds")
    p.add_argument("--rc", type=int, help="the step's exit code (store)")
    p.add_argument("--log", help="the command's output (run; the command follows --)")
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv) # run's command follows --
    a = p.parse_args(argv[:cut])
    a.command = argv[cut + 1:]
    if a.mode in ("plan", "record"):
        if not a.tree or not a.preset:
            p.error(f"{a.mode} needs --tree and --preset")
        plan(a) if a.mode == "plan" else record(a)
        return 0
    if not a.cache or not a.name:
        p.error(f"{a.mode} needs --cache and --name")
    if a.mode == "reusable":
        reusable = step_reusable(a)
        print("REUSE" if reusable else "RUN")
        return 0 if reusable else 1
    if a.mode == "store":
        if a.rc is None:
            p.error("store needs --rc")
        step_store(a, a.rc)
        return 0
    if not a.command or not a.log:
        p.error("run needs --log and a command after --")
    return step_run(a)


if __name__ == "__main__":
    sys.exit(main())
