#!/usr/bin/env python3
# Usage: bench/count_flops.py build/<dir>/bench/bench_dynamics "eval_lanes<true, true>|lanes_" (the default
# Aerosonde instantiation and its non-inlined helpers; divide the total by lanes::width = 8).
"""Static FP-op count of the batch derivative's straight-line code (objdump of the symbols given):
every SSE/AVX arithmetic instruction counts its lanes (pd: 2/4/8 by xmm/ymm/zmm, sd: 1), an FMA
counts 2 per lane; moves, compares, blends, conversions and logic count 0."""
import re, subprocess, sys
binary, pattern = sys.argv[1], sys.argv[2]
dis = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", binary], capture_output=True, text=True).stdout
blocks = re.split(r"\n(?=[0-9a-f]+ <)", dis)
total = 0
for b in blocks:
    head = b.split("\n", 1)[0]
    if not re.search(pattern, head):
        continue
    n = 0
    for line in b.split("\n")[1:]:
        m = re.match(r"\s*[0-9a-f]+:\s+(\S+)\s+(.*)", line)
        if not m:
            continue
        op, args = m.group(1), m.group(2)
        base = re.match(r"v?(fn?m(?:add|sub)(?:132|213|231)?|add|sub|mul|div|sqrt)(p|s)d$", op)
        if not base:
            continue
        kind, ps = base.group(1), base.group(2)
        lanes = 1 if ps == "s" else (8 if "zmm" in args else 4 if "ymm" in args else 2)
        n += lanes * (2 if kind.startswith("fm") or kind.startswith("fnm") else 1)
    print(f"{n:8d}  {head[:150]}")
    total += n
print(f"{total:8d}  total")
