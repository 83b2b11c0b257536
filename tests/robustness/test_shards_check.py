#!/usr/bin/env python3
"""tests/robustness/test_shards_check.py SOURCE_DIR: scripts/test_shards.py, which splits a
stage's tests into the shards scripts/test.sh runs on its pool and merges their JUnit files.

split: every number asked for lands in exactly one shard (none lost, none run twice), no other;
the shards are balanced as the longest-first rule promises (the heaviest exceeds the lightest by
at most the longest test), the previous run's time is preferred to COST, COST to the 1 s default;
a number outside the preset's list is an error naming it. merge: every case of every shard in
one file (failures and skips kept, the test cache records from it), a missing shard file skipped.
"""
import json
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

src = sys.argv[1]
tool = os.path.join(src, "scripts", "test_shards.py")
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args, ok=True):
    r = subprocess.run([sys.executable, tool, *args], capture_output=True, text=True)
    check((r.returncode == 0) == ok, f"test_shards.py {' '.join(args)}: exit {r.returncode}, {r.stderr.strip()}")
    return r


with tempfile.TemporaryDirectory() as tmp:
    # 40 tests: COST on some (10, 30, 100), a previous run's time on two of them
    tests = []
    for i in range(40):
        props = [{"name": "COST", "value": c} for c in ([100.0] if i == 3 else [30.0] if i == 7 else
                                                        [10.0] if i % 5 == 0 else [])]
        tests.append({"name": f"area: test {i}", "properties": props})
    listing = os.path.join(tmp, "list.json")
    with open(listing, "w") as f:
        json.dump({"tests": tests}, f)
    old = os.path.join(tmp, "old.xml")
    ET.ElementTree(ET.fromstring('<testsuite><testcase name="area: test 3" time="2.0"/>'
                                 '<testcase name="area: test 12" time="80.0"/></testsuite>')).write(old)
    asked = [n for n in range(1, 41) if n != 20]

    def est(n, junit):
        t = tests[n - 1]
        known = {"area: test 3": 2.0, "area: test 12": 80.0} if junit else {}
        if t["name"] in known:
            return known[t["name"]]
        return t["properties"][0]["value"] if t["properties"] else 1.0

    for k, junit in ((2, None), (2, old), (3, old), (1, None)):
        args = ["split", "--root", tmp, "--preset", "p", "--list", listing, "--shards", str(k),
                "--numbers", ",".join(map(str, asked))] + (["--junit", junit] if junit else [])
        shards = [[int(n) for n in line.split(",")] for line in run(*args).stdout.split()]
        flat = sorted(n for s in shards for n in s)
        check(flat == asked, f"{k} shards (junit {bool(junit)}): the numbers are those asked, each once: {flat}")
        check(len(shards) == k, f"{k} shards asked, {len(shards)} printed")
        w = [sum(est(n, junit) for n in s) for s in shards]
        longest = max(est(n, junit) for n in asked)
        check(max(w) - min(w) <= longest, f"{k} shards (junit {bool(junit)}) balanced within the longest test: {w}")
        if junit and k == 2:
            # number 13 (test 12) took 80 s last time, number 4 (test 3) 2 s for its COST 100: were
            # the COST used, 4 would lead one shard and 13 join the other's 30 + 10s
            heavy = [s for s in shards if 13 in s][0]
            check(4 not in heavy and sum(est(n, junit) for n in heavy) >= 80, f"the measured times used: {shards}")

    # fewer tests than shards: one shard a test, no empty shard
    r = run("split", "--root", tmp, "--preset", "p", "--list", listing, "--shards", "2", "--numbers", "5")
    check(r.stdout.split() == ["5"], f"one test, two shards asked: one shard of it, got {r.stdout.split()}")
    r = run("split", "--root", tmp, "--preset", "p", "--list", listing, "--shards", "2", "--numbers", "1,41", ok=False)
    check("41" in r.stderr, f"number 41 of 40 named: {r.stderr.strip()}")

    # merge: two shards' JUnit files, one case failed, one skipped; a third file missing
    a, b = os.path.join(tmp, "a.xml"), os.path.join(tmp, "b.xml")
    ET.ElementTree(ET.fromstring('<testsuite><testcase name="x: one" status="run"/>'
                                 '<testcase name="x: two" status="fail"><failure message="m"/></testcase>'
                                 '</testsuite>')).write(a)
    ET.ElementTree(ET.fromstring('<testsuite><testcase name="x: three" status="notrun"><skipped/></testcase>'
                                 '<testcase name="x: four" status="run"/></testsuite>')).write(b)
    out = os.path.join(tmp, "merged.xml")
    run("merge", out, a, b, os.path.join(tmp, "missing.xml"))
    root = ET.parse(out).getroot()
    names = [c.get("name") for c in root.iter("testcase")]
    check(names == ["x: one", "x: two", "x: three", "x: four"], f"merged cases: {names}")
    check(root.get("tests") == "4" and root.get("failures") == "1" and root.get("skipped") == "1",
          f"merged counts: {root.attrib}")
    check([c.find("failure") is not None for c in root.iter("testcase")] == [False, True, False, False],
          "the failure kept on its case")

print("FAIL" if failures else "ok: split and merge")
sys.exit(1 if failures else 0)
