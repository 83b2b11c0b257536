#!/usr/bin/env python3
# Usage: bench/count_flops.py build/<dir>/bench/bench_dynamics "derive_lanes<true, true>"
# (the default AeroSim Aerosonde's lane-block derivative; divide the total by lanes::width: 2 for
# the default SSE2 build, 8 under -march=native with AVX-512).
"""Static FP-op count of the batch derivative's straight-line code (objdump of the root symbol and,
recursively, every function of the binary it calls or tail-calls, once per call site; libm and the cold input
checks (check_*) are left out): every SSE/AVX arithmetic instruction counts its lanes (pd: 2/4/8
by xmm/ymm/zmm, sd: 1), an FMA counts 2 per lane; moves, compares, blends, conversions and logic
count 0. Code that a branch skips (the stall model, the libm fallback of lanes::sincos) is counted
too: subtract it by hand when it is large (lanes_lift's sigmoid branch for the AeroSim airframe)."""
import re, subprocess, sys
binary, root = sys.argv[1], sys.argv[2]
dis = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", binary], capture_output=True, text=True).stdout
blocks = {}
for b in re.split(r"\n(?=[0-9a-f]+ <)", dis):
    m = re.match(r"([0-9a-f]+) <(.*)>:", b)
    if m:
        blocks[int(m.group(1), 16)] = (m.group(2), b.split("\n")[1:])

def own(lines):
    n, calls = 0, []
    for line in lines:
        m = re.match(r"\s*[0-9a-f]+:\s+(\S+)\s+(.*)", line)
        if not m:
            continue
        op, args = m.group(1), m.group(2)
        if op in ("call", "jmp"): # a jmp to a function's first instruction is a tail call
            t = re.match(r"([0-9a-f]+) <", args)
            if t and (op == "call" or int(t.group(1), 16) in blocks):
                calls.append(int(t.group(1), 16))
            continue
        base = re.match(r"v?(fn?m(?:add|sub)(?:132|213|231)?|add|sub|mul|div|sqrt)(p|s)d$", op)
        if not base:
            continue
        kind, ps = base.group(1), base.group(2)
        lanes = 1 if ps == "s" else (8 if "zmm" in args else 4 if "ymm" in args else 2)
        n += lanes * (2 if kind.startswith("fm") or kind.startswith("fnm") else 1)
    return n, calls

def total(addr, depth):
    name, lines = blocks[addr]
    n, calls = own(lines)
    print(f"{'  ' * depth}{n:6d}  {name[:140 - 2 * depth]}")
    for c in calls:
        if c in blocks and "@plt" not in blocks[c][0] and "check_" not in blocks[c][0] and ".cold" not in blocks[c][0]:
            n += total(c, depth + 1)
    return n

roots = [a for a, (name, _) in blocks.items() if root in name and ".cold" not in name]
for a in roots:
    print(f"{total(a, 0):6d}  total of {blocks[a][0][:120]}")
