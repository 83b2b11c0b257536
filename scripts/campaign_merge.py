#!/usr/bin/python3
"""Merge the outputs of `campaign --shard i/n` runs into one campaign.csv + summary.json.

usage: scripts/campaign_merge.py --out DIR SHARD_DIR [SHARD_DIR ...]

Every shard must come from the same campaign (conditions, seed, mission count, leg, solve rate), the shards
must be disjoint and together cover missions 0..N-1. The rows are sorted by mission index and the
summary is recomputed from them exactly as examples/campaign.cpp computes it
(summary_from_lines), so the merge equals a single run of the whole campaign byte for byte, apart
from the wall-clock columns of campaign.csv (solve_ms_p50, solve_ms_p99, wall_s).
Standard library only (Debian's /usr/bin/python3). Exit 0 merged, 2 bad input (one line).
"""
import argparse
import json
import math
import os
import sys

SAME = ("program", "conditions", "campaign_seed", "missions", "leg", "solve_hz", "success_definition", "terrain")


def fail(msg):
    print("campaign_merge.py: error: " + msg, file=sys.stderr)
    sys.exit(2)


def read_shard(d):
    csv_path, sum_path = os.path.join(d, "campaign.csv"), os.path.join(d, "summary.json")
    for p in (csv_path, sum_path):
        if not os.path.isfile(p):
            fail(p + ": no such file (is " + d + " a campaign output directory?)")
    with open(csv_path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines:
        fail(csv_path + ": empty (no header)")
    with open(sum_path, encoding="utf-8") as f:
        try:
            summary = json.load(f)
        except ValueError as e:
            fail(sum_path + ": not JSON: " + str(e))
    if summary.get("program") != "campaign":
        fail(sum_path + ": not a campaign summary (program " + repr(summary.get("program")) + ")")
    return lines[0], lines[1:], summary


def fixed1(v):
    return "%.1f" % v


def replay_command(s, mission):
    leg = s["leg"]
    c = s["conditions"]
    return ("campaign --conditions %s --seed %d --leg-start-s %s --leg-s %s --solve-hz %s --replay %d "
            "--out out/campaign-replay/%s-%d" % (c, s["campaign_seed"], fixed1(leg["start_s"]),
                                                  fixed1(leg["duration_s"]), fixed1(s["solve_hz"]), mission,
                                                  c, mission))


def nearest_rank(sorted_values, p):
    if not sorted_values:
        return None
    k = int(math.ceil(p * len(sorted_values)))
    return sorted_values[min(len(sorted_values) - 1, 0 if k == 0 else k - 1)]


def summary_from_lines(lines, s):
    """The summary of rows `lines` (campaign.cpp's summary_from_lines, line for line)."""
    failures, outcomes, rms = [], {}, []
    ok, worst, worst_max = 0, None, -1.0
    for line in lines:
        f = line.split(",")
        mission, outcome = int(f[0]), f[3]
        outcomes[outcome] = outcomes.get(outcome, 0) + 1
        if outcome == "ok":
            ok += 1
        else:
            failures.append({"mission": mission, "seed": int(f[1]), "outcome": outcome,
                             "replay": replay_command(s, mission)})
        r, mx = float(f[4]), float(f[6])
        if math.isfinite(r):
            rms.append(r)
        if math.isfinite(mx) and mx > worst_max:
            worst_max = mx
            worst = {"mission": mission, "outcome": outcome, "tracking_max_m": mx,
                     "min_clearance_m": float(f[7]), "min_obstacle_distance_m": float(f[8]),
                     "replay": replay_command(s, mission)}
    rms.sort()
    n = len(lines)
    out = {k: s[k] for k in SAME}
    out.update({"shard": None, "flown": n, "succeeded": ok, "success_rate": ok / n if n else None,
                "outcomes": outcomes, "failures": failures, "worst_tracking": worst,
                "tracking_rms_m": {"p50": nearest_rank(rms, 0.5), "p95": nearest_rank(rms, 0.95),
                                   "max": nearest_rank(rms, 1.0)}})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="output directory of the merged campaign")
    ap.add_argument("shards", nargs="+", help="campaign --shard output directories")
    a = ap.parse_args()
    header, rows, first = None, {}, None
    for d in a.shards:
        h, lines, s = read_shard(d)
        if first is None:
            header, first = h, s
        else:
            if h != header:
                fail(d + ": campaign.csv header differs from " + a.shards[0] + "'s")
            for k in SAME:
                if s.get(k) != first.get(k):
                    fail("%s: %s %r differs from %s's %r" % (d, k, s.get(k), a.shards[0], first.get(k)))
        for line in lines:
            m = int(line.split(",", 1)[0])
            if m in rows:
                fail("%s: mission %d is also in another shard (shards must be disjoint)" % (d, m))
            rows[m] = line
    n = first["missions"]
    missing = [m for m in range(n) if m not in rows]
    if missing or len(rows) != n:
        fail("the shards cover %d of %d missions (first missing: %s): merge every shard"
             % (len(rows), n, missing[0] if missing else "none"))
    lines = [rows[m] for m in range(n)]
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "campaign.csv"), "w", encoding="utf-8", newline="\n") as f:
        f.write(header + "\n" + "".join(line + "\n" for line in lines))
    summary = summary_from_lines(lines, first)
    with open(os.path.join(a.out, "summary.json"), "w", encoding="utf-8", newline="\n") as f:
        # nlohmann-json's dump(2): sorted keys, 2-space indent, ", " / ": " separators, raw UTF-8.
        f.write(json.dumps(summary, indent=2, sort_keys=True, ensure_ascii=False) + "\n")
    print("campaign_merge.py: %d shards, %d missions, %d succeeded (%.1f %%); wrote %s"
          % (len(a.shards), n, summary["succeeded"], 100.0 * summary["success_rate"], a.out))


if __name__ == "__main__":
    main()
