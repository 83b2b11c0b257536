#!/usr/bin/python3
"""Merge the outputs of `campaign --shard i/n` runs into one campaign.csv + summary.json.

Also `campaign --encounters --shard i/n` runs: their encounters.csv (one row per intruder) and
summary.json (encounter_summary, campaign.cpp's encounter_summary_from_lines line for line).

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
ENCOUNTER_SAME = ("program", "conditions", "campaign_seed", "missions", "leg", "solve_hz", "max_intruders", "tail_s",
                  "protection", "well_clear_m", "definitions", "draws", "cpa_offset_max_m")


def fail(msg):
    print("campaign_merge.py: error: " + msg, file=sys.stderr)
    sys.exit(2)


def read_shard(d):
    csv_name = "encounters.csv" if os.path.isfile(os.path.join(d, "encounters.csv")) else "campaign.csv"
    csv_path, sum_path = os.path.join(d, csv_name), os.path.join(d, "summary.json")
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
    if summary.get("program") not in ("campaign", "campaign --encounters"):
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


def encounter_replay_command(s, mission):
    leg = s["leg"]
    return ("campaign --encounters --max-intruders %d --tail-s %s --protection %s --well-clear-h-m %.2f "
            "--well-clear-v-m %.2f --cpa-offset-max-m %s --conditions %s --seed %d --leg-start-s %s --leg-s %s --solve-hz %s --replay %d "
            "--out out/encounter-replay/%d"
            % (s["max_intruders"], fixed1(s["tail_s"]), s["protection"], s["well_clear_m"]["horizontal"],
               s["well_clear_m"]["vertical"], fixed1(s["cpa_offset_max_m"]), s["conditions"], s["campaign_seed"], fixed1(leg["start_s"]),
               fixed1(leg["duration_s"]), fixed1(s["solve_hz"]), mission, mission))


def encounter_summary(lines, s):
    """The summary of encounter rows (campaign.cpp's encounter_summary_from_lines, line for line)."""
    sides = [{"nmac": 0, "lowc": 0, "collisions": 0, "terrain": 0, "errors": 0, "min_range": [], "rows": []}
             for _ in range(2)]
    missions = encounters = offset0 = offset0_nmac_off = 0
    for line in lines:
        f = line.split(",")
        mission, first = int(f[0]), f[1] == "1"
        encounters += 1
        if first:
            missions += 1
        for a in range(2):
            b, sd = 11 + 9 * a, sides[a]
            r = float(f[b + 1])
            if math.isfinite(r):
                sd["min_range"].append(r)
            if f[b + 4] == "1":
                sd["nmac"] += 1
                if a == 0:
                    sd["rows"].append({"mission": mission, "intruder": int(f[1]), "min_range_m": r,
                                       "replay": encounter_replay_command(s, mission)})
            if f[b + 5] == "1":
                sd["lowc"] += 1
            if first:
                sd["collisions"] += f[b] == "collision"
                sd["terrain"] += f[b + 8] == "1"
                sd["errors"] += f[b].startswith("error")
        if float(f[5]) < 50.0:
            offset0 += 1
            offset0_nmac_off += f[24] == "1"

    def rate(k):
        return k / encounters if encounters else None

    def side_json(sd):
        mr = sorted(sd["min_range"])
        edges = [0.0, 50.0, 100.0, 152.4, 200.0, 300.0, 670.56, 1000.0]
        hist = []
        for k, lo in enumerate(edges):
            hi = edges[k + 1] if k + 1 < len(edges) else math.inf
            hist.append({"from_m": lo, "to_m": hi if math.isfinite(hi) else None,
                         "count": sum(1 for r in mr if lo <= r < hi)})
        return {"nmac": sd["nmac"], "nmac_rate": rate(sd["nmac"]), "lost_well_clear": sd["lowc"],
                "lost_well_clear_rate": rate(sd["lowc"]), "collision_missions": sd["collisions"],
                "terrain_contact_missions": sd["terrain"], "error_missions": sd["errors"],
                "min_range_m": {"min": nearest_rank(mr, 0.0), "p05": nearest_rank(mr, 0.05),
                                "p50": nearest_rank(mr, 0.5)},
                "min_range_histogram_m": hist, "nmac_encounters": sd["rows"]}

    def ratio(a, b):
        return a / b if b else None

    out = {k: s[k] for k in ENCOUNTER_SAME}
    without = side_json(sides[1])
    del without["nmac_encounters"]
    out.update({"shard": None, "flown_missions": missions, "encounters": encounters,
                "with_avoidance": side_json(sides[0]), "without_avoidance": without,
                "risk_ratio": ratio(sides[0]["nmac"], sides[1]["nmac"]),
                "well_clear_loss_ratio": ratio(sides[0]["lowc"], sides[1]["lowc"]),
                "unmitigated_nmac_at_cpa_offset_under_50_m": {"encounters": offset0, "nmac": offset0_nmac_off}})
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
            for k in (ENCOUNTER_SAME if first["program"] != "campaign" else SAME):
                if s.get(k) != first.get(k):
                    fail("%s: %s %r differs from %s's %r" % (d, k, s.get(k), a.shards[0], first.get(k)))
        shard_missions = set()
        for line in lines:
            m = int(line.split(",", 1)[0])
            if m in rows and m not in shard_missions:
                fail("%s: mission %d is also in another shard (shards must be disjoint)" % (d, m))
            shard_missions.add(m)
            rows.setdefault(m, []).append(line) # an encounter mission has a row per intruder
    n = first["missions"]
    missing = [m for m in range(n) if m not in rows]
    if missing or len(rows) != n:
        fail("the shards cover %d of %d missions (first missing: %s): merge every shard"
             % (len(rows), n, missing[0] if missing else "none"))
    lines = [line for m in range(n) for line in rows[m]]
    encounters = first["program"] == "campaign --encounters"
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "encounters.csv" if encounters else "campaign.csv"), "w", encoding="utf-8",
              newline="\n") as f:
        f.write(header + "\n" + "".join(line + "\n" for line in lines))
    summary = encounter_summary(lines, first) if encounters else summary_from_lines(lines, first)
    with open(os.path.join(a.out, "summary.json"), "w", encoding="utf-8", newline="\n") as f:
        # nlohmann-json's dump(2): sorted keys, 2-space indent, ", " / ": " separators, raw UTF-8.
        f.write(json.dumps(summary, indent=2, sort_keys=True, ensure_ascii=False) + "\n")
    if encounters:
        print("campaign_merge.py: %d shards, %d missions, %d encounters, NMAC %d with avoidance, %d without; wrote %s"
              % (len(a.shards), n, summary["encounters"], summary["with_avoidance"]["nmac"],
                 summary["without_avoidance"]["nmac"], a.out))
    else:
        print("campaign_merge.py: %d shards, %d missions, %d succeeded (%.1f %%); wrote %s"
              % (len(a.shards), n, summary["succeeded"], 100.0 * summary["success_rate"], a.out))


if __name__ == "__main__":
    main()
