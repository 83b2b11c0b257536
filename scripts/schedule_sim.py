#!/usr/bin/env python3
"""Simulates scripts/test.sh's cold schedule on N cores from recorded durations.

  schedule_sim.py --cold DIR [--cores 2] [--tsan-scale F] [--build-log FILE]

DIR is a build folder of an earlier run (a clone's build/): each tree's build seconds come from
the cold run's "built in N s" lines (--build-log: test.sh's output; else each tree's .ninja_log
span), each test's seconds from DIR/logs/<preset>-ctest.log (the tests that ran there; the others
of the stage count --short seconds each). Prints the makespan and the idle core-seconds of
  old:  the trees built two at a time at -j1, then each stage's ctest -j2 one after the other,
        the three fuzzers two at a time, the consumers (one core);
  pool: one pool of N slots: the builds (longest first), each stage's tests in two -j1 shards
        (the longest-first split of scripts/test_shards.py) as soon as its tree is built, each
        fuzzer, the consumers and slurm, one slot each.
A model (every test and compile on one core, no contention), not a measurement: its figures
say where the cores idle, the real run says what the pool gains.
"""
import argparse
import heapq
import os
import re

TREES = ["asan", "release", "clang", "tsan", "fuzz"]
STAGES = [("release", "release"), ("slurm", "release"), ("asan", "asan"), ("clang", "clang"), ("tsan", "tsan")]
COUNTS = {"release": 545, "slurm": 1, "asan": 422, "clang": 513, "tsan": 90} # the cold run's test counts


def test_times(logs, preset, short, scale):
    times = []
    path = os.path.join(logs, f"{preset}-ctest.log")
    if os.path.exists(path):
        for line in open(path, errors="replace"):
            m = re.search(r"Test +#\d+: .*? +([0-9.]+) sec$", line)
            if m:
                times.append(float(m.group(1)) * scale)
    times += [short] * max(0, COUNTS[preset] - len(times))
    return sorted(times, reverse=True)


def build_times(cold, log):
    out = {}
    if log:
        for line in open(log):
            m = re.match(r"\s+(\w+): configured in (\d+) s, built in (\d+) s", line)
            if m:
                out[m.group(1)] = int(m.group(2)) + int(m.group(3))
    for t in TREES:
        if t not in out:
            rows = [l.split("\t") for l in open(os.path.join(cold, t, ".ninja_log")) if not l.startswith("#")]
            out[t] = max(int(r[1]) for r in rows) / 1000
    return out


def lanes(durations, n):
    """Each task on the first free of n lanes, in order: (finish of each task, makespan)."""
    free = [0.0] * n
    ends = []
    for d in durations:
        i = min(range(n), key=lambda k: free[k])
        free[i] += d
        ends.append(free[i])
    return ends, max(free) if free else 0.0


def split(times, k):
    shards = [[0.0, []] for _ in range(k)]
    for t in sorted(times, reverse=True):
        s = min(shards, key=lambda x: x[0])
        s[0] += t
        s[1].append(t)
    return [s[1] for s in shards]


def old(builds, tests, fuzz, consumers, cores):
    _, t = lanes([builds[x] for x in TREES], 2)
    wall = {"build": t}
    for name, _ in STAGES:
        _, w = lanes(tests[name], cores)
        wall[name] = w
        t += w
    _, w = lanes(fuzz, cores)
    wall["fuzz"] = w
    t += w + consumers
    wall["consumers"] = consumers
    return t, wall


def pool(builds, tests, fuzz, consumers, cores, shards=2):
    # (priority, name, seconds, needs): the order test.sh's pool starts them when ready
    tasks = [(i, f"build {x}", builds[x], None) for i, x in enumerate(TREES)]
    order = ["asan", "tsan", "release", "clang"]
    for name in order:
        for j, s in enumerate(split(tests[name], shards)):
            tasks.append((len(tasks), f"{name} shard {j + 1}", sum(s), f"build {dict(STAGES)[name]}"))
    for j, f in enumerate(fuzz):
        tasks.append((len(tasks), f"fuzzer {j + 1}", f, "build fuzz"))
    tasks.append((len(tasks), "consumers", consumers, "build release"))
    tasks.append((len(tasks), "slurm", sum(tests["slurm"]), "build release"))
    done, running, t, busy, log = {}, [], 0.0, 0.0, []
    pending = list(tasks)
    while pending or running:
        ready = [x for x in pending if x[3] is None or x[3] in done]
        while ready and len(running) < cores:
            x = ready.pop(0)
            pending.remove(x)
            heapq.heappush(running, (t + x[2], x[1]))
            log.append((t, x[1], x[2]))
        end, name = heapq.heappop(running)
        busy += (end - t) * (len(running) + 1)
        t = end
        done[name] = t
    return t, log


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cold", required=True)
    p.add_argument("--build-log")
    p.add_argument("--cores", type=int, default=2)
    p.add_argument("--short", type=float, default=0.1)
    p.add_argument("--tsan-scale", type=float, default=1.0)
    p.add_argument("--fuzz-seconds", type=float, default=31)
    p.add_argument("--consumers", type=float, default=24)
    a = p.parse_args()
    builds = build_times(a.cold, a.build_log)
    logs = os.path.join(a.cold, "logs")
    tests = {n: test_times(logs, n, a.short, a.tsan_scale if n == "tsan" else 1.0) for n, _ in STAGES}
    fuzz = [a.fuzz_seconds] * 3
    work = sum(builds.values()) + sum(sum(v) for v in tests.values()) + sum(fuzz) + a.consumers
    print(f"work: {work:.0f} core-seconds (builds {sum(builds.values()):.0f}, tests "
          + ", ".join(f"{n} {sum(v):.0f}" for n, v in tests.items()) + f", fuzz {sum(fuzz):.0f}, consumers {a.consumers:.0f})")
    print(f"ideal on {a.cores} cores: {work / a.cores:.0f} s")
    t, wall = old(builds, tests, fuzz, a.consumers, a.cores)
    print(f"old schedule: {t:.0f} s, idle {a.cores * t - work:.0f} core-s; " +
          ", ".join(f"{k} {v:.0f}" for k, v in wall.items()))
    t, log = pool(builds, tests, fuzz, a.consumers, a.cores)
    print(f"pool schedule: {t:.0f} s, idle {a.cores * t - work:.0f} core-s")
    for start, name, d in log:
        print(f"   {start:7.0f} {start + d:7.0f}  {name}")


if __name__ == "__main__":
    main()
