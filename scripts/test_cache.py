#!/usr/bin/env python3
"""scripts/test_cache.py — which ctest entries of a tree scripts/test.sh must run, and which it may
reuse from the last passing run, as Bazel's test cache does.

  test_cache.py plan   --root DIR --tree BUILD_DIR --preset NAME [--all]
  test_cache.py record --root DIR --tree BUILD_DIR --preset NAME --junit FILE

`plan` lists the preset's tests (`ctest --preset NAME --show-only=json-v1`), gives each a key
(below), writes them to BUILD_DIR/mms-test-cache-NAME.pending.json and prints one line
"RUN <total> <to run> <test numbers, comma-separated or - for none>" for
`ctest --preset NAME -I 0,0,0,<numbers>` (with a preset's name filters, ctest 3.25 counts -I's
numbers in the filtered list, not the tree's). A test is reused when the key it had at its last pass is its key now.
`--all` (or MMS_TEST_CACHE=0 in the environment) runs every test. `record` reads ctest's JUnit
file of the run and stores the key of every test that passed; a failed, skipped or not-run test
loses its entry, so it runs next time. A fresh build tree has no cache file: everything runs.

The key is conservative: a test is re-run whenever anything it could read may have changed.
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
  - the environment that changes results: CI, MMS_*, the sanitizers' *SAN_OPTIONS, PATH, the
    locale; the installed packages (/var/lib/dpkg/status) and the toolchain's programs.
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
ENV_PATTERN = re.compile(r"^(CI|MMS_.*|[A-Z]*SAN_OPTIONS|PATH|LANG|LC_.*|TZ)$")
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


def checkout_hashes(root):
    """(content hash of the other files, of the sources) of the checkout's tracked and trackable files."""
    out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                         check=True, capture_output=True).stdout
    other, cxx = hashlib.sha256(), hashlib.sha256()
    for rel in sorted(set(out.decode().split("\0")) - {""}):
        path = os.path.join(root, rel)
        if not os.path.isfile(path): # deleted but still in the index
            line = f"{rel} missing\n"
        else:
            line = f"{rel} {file_hash(path)}\n"
        (cxx if rel.endswith(SOURCE_SUFFIXES) else other).update(line.encode())
    return other.hexdigest(), cxx.hexdigest()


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
    parts["reads_sources"] = not runs_ours
    return parts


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
    other, cxx = checkout_hashes(root)
    env = environment_key()
    shared = {}
    cache = {} if a.all or os.environ.get("MMS_TEST_CACHE", "1") == "0" else load(cache_path)
    keys, run = {}, []
    for t in selected:
        parts = test_key(t, root, build, shared)
        parts.update(env=env, checkout=other, sources=cxx if parts["reads_sources"] else "")
        keys[t["name"]] = digest(json.dumps(parts, sort_keys=True).encode())
        if cache.get(t["name"]) != keys[t["name"]]:
            if t["name"] not in numbers:
                sys.exit(f"test_cache.py: '{t['name']}' of preset {a.preset} is not in {build}'s test list")
            run.append(numbers[t["name"]])
    save(pending_path, keys)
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


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("mode", choices=["plan", "record"])
    p.add_argument("--root", required=True)
    p.add_argument("--tree", required=True)
    p.add_argument("--preset", required=True)
    p.add_argument("--all", action="store_true")
    p.add_argument("--junit")
    a = p.parse_args()
    plan(a) if a.mode == "plan" else record(a)


if __name__ == "__main__":
    main()
