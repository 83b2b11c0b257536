#!/usr/bin/env python3
"""Splits a stage's tests into shards for scripts/test.sh's pool, and merges their JUnit files.

  test_shards.py split --root DIR --preset NAME --numbers 1,5,9 --shards K [--junit OLD.xml] [--list JSON]
  test_shards.py merge OUT.xml IN.xml...

split prints up to K lines, each the comma list of one shard's test numbers (places in the
preset's own list, as `ctest --preset NAME -I 0,0,0,N...` takes them): the longest first, each to
the shard with the least seconds so far (an estimate: the test's time in OLD.xml, the previous
run's JUnit file, when it ran there; else its COST property; else 1 s). Each shard then runs as
one `ctest -j1` on one slot of the pool, so the estimate only balances the shards; a wrong one
costs time, never a test. merge writes one JUnit file holding every shard's test cases (the
test cache records a stage from one file).
"""
import argparse
import json
import subprocess
import sys
import xml.etree.ElementTree as ET


def old_times(path):
    try:
        return {c.get("name"): float(c.get("time") or 0) for c in ET.parse(path).getroot().iter("testcase")}
    except (OSError, ET.ParseError, ValueError):
        return {}


def split(a):
    if a.list: # the same JSON from a file (its own test)
        with open(a.list) as f:
            listing = f.read()
    else:
        listing = subprocess.run(["ctest", "--preset", a.preset, "--show-only=json-v1"], check=True,
                                 capture_output=True, text=True, cwd=a.root).stdout
    tests = json.loads(listing)["tests"]
    known = old_times(a.junit) if a.junit else {}
    numbers = [int(n) for n in a.numbers.split(",") if n]
    estimate = {}
    for n in numbers:
        if not 1 <= n <= len(tests):
            sys.exit(f"test_shards.py: test number {n} is not in preset {a.preset}'s {len(tests)} tests")
        t = tests[n - 1]
        cost = next((float(p["value"]) for p in t.get("properties", []) if p["name"] == "COST"), 0.0)
        estimate[n] = known.get(t["name"], cost if cost > 0 else 1.0)
    shards = [[0.0, []] for _ in range(max(1, min(a.shards, len(numbers))))]
    for n in sorted(numbers, key=lambda n: (-estimate[n], n)):
        s = min(shards, key=lambda s: s[0])
        s[0] += estimate[n]
        s[1].append(n)
    for _, s in shards:
        print(",".join(map(str, sorted(s))))


def merge(a):
    suite = ET.Element("testsuite", name="(merged shards)")
    counts = {"tests": 0, "failures": 0, "skipped": 0}
    for path in a.inputs:
        try:
            root = ET.parse(path).getroot()
        except (OSError, ET.ParseError):
            continue # a shard that wrote no JUnit file: its tests keep no key (they run next time)
        for case in root.iter("testcase"):
            suite.append(case)
            counts["tests"] += 1
            counts["failures"] += case.find("failure") is not None
            counts["skipped"] += case.find("skipped") is not None
    for k, v in counts.items():
        suite.set(k, str(v))
    ET.ElementTree(suite).write(a.output, encoding="UTF-8", xml_declaration=True)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="mode", required=True)
    s = sub.add_parser("split")
    s.add_argument("--root", required=True)
    s.add_argument("--preset", required=True)
    s.add_argument("--numbers", required=True)
    s.add_argument("--shards", type=int, required=True)
    s.add_argument("--junit")
    s.add_argument("--list", help="ctest --show-only=json-v1 output to read instead of running ctest")
    m = sub.add_parser("merge")
    m.add_argument("output")
    m.add_argument("inputs", nargs="*")
    a = p.parse_args()
    split(a) if a.mode == "split" else merge(a)


if __name__ == "__main__":
    main()
