#!/usr/bin/python3
"""Merge the outputs of `campaign --shard i/n` runs into one campaign.csv + summary.json.

Also `campaign --encounters --shard i/n` runs: their encounters.csv (one row per intruder) and
summary.json (encounter_summary, campaign.cpp's encounter_summary_from_lines line for line).

usage: scripts/campaign_merge.py --out DIR SHARD_DIR [SHARD_DIR ...]

Every shard must come from the same campaign (conditions, controller, obstacle, seed, mission count, leg,
solve rate), the shards must be disjoint and together cover missions 0..N-1. An incomplete set (a shard that failed, was
cancelled or has not finished: its folder absent, or without campaign.csv and summary.json) is
refused, the message naming the missing shard indices (from the "shard": "i/n" of the shards
present) in the form sbatch --array takes, so a rerun of only those completes the campaign
(docs/campaign.md, "Sharding"). The rows are sorted by mission index and the
summary is recomputed from them exactly as examples/campaign.cpp computes it
(summary_from_lines), so the merge equals a single run of the whole campaign byte for byte, apart
from the wall-clock columns of campaign.csv (solve_ms_p50, solve_ms_p99, wall_s).
Standard library only (Debian's /usr/bin/python3). Exit 0 merged, 2 bad input (one line).
"""
import argparse
import bisect
import json
import math
import os
import sys

SAME = ("program", "conditions", "controller", "obstacle", "campaign_seed", "missions", "leg", "solve_hz",
        "success_definition", "terrain")
ENCOUNTER_SAME = ("program", "conditions", "campaign_seed", "missions", "leg", "solve_hz", "max_intruders", "tail_s",
                  "protection", "well_clear_m", "definitions", "draws", "cpa_offset_max_m", "range_source",
                  "cooperative_fraction", "avoidance_rules")


def fail(msg):
    print("campaign_merge.py: error: " + msg, file=sys.stderr)
    sys.exit(2)


def read_shard(d):
    """(header, rows, summary) of shard folder d, or None when it holds no finished output (the
    campaign writes campaign.csv (encounters.csv for --encounters), then summary.json, at the end:
    a shard stopped before has neither)."""
    csv_name = "encounters.csv" if os.path.isfile(os.path.join(d, "encounters.csv")) else "campaign.csv"
    csv_path, sum_path = os.path.join(d, csv_name), os.path.join(d, "summary.json")
    if not all(os.path.isfile(p) for p in (csv_path, sum_path)):
        return None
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


def index_list(values):
    """Sorted integers as sbatch --array writes them: "2,3,7-12" (runs of three or more as ranges)."""
    out, i = [], 0
    while i < len(values):
        j = i
        while j + 1 < len(values) and values[j + 1] == values[j] + 1:
            j += 1
        if j - i >= 2:
            out.append("%d-%d" % (values[i], values[j]))
        else:
            out.extend(str(v) for v in values[i:j + 1])
        i = j + 1
    return ",".join(out)


def shard_of(summary):
    """(i, n) of a shard's summary "shard": "i/n", None for an unsharded run."""
    try:
        i, n = (int(x) for x in summary["shard"].split("/"))
        return i, n
    except (AttributeError, KeyError, ValueError):
        return None


def incomplete_message(n_missions, missing, shards, unfinished):
    """The one line naming what is missing: shard indices when the shards present agree on n."""
    counts = {s[1] for s in shards if s is not None}
    where = ""
    if unfinished:
        where = "; no finished output in " + ", ".join(unfinished[:5]) + (" ..." if len(unfinished) > 5 else "")
    missions = index_list(missing[:1000]) + (" ..." if len(missing) > 1000 else "")
    if len(counts) == 1 and None not in shards:
        n = counts.pop()
        present = {s[0] for s in shards}
        gone = [i for i in range(1, n + 1) if i not in present]
        if gone:
            return ("incomplete campaign: %s %s of %d missing (failed, cancelled or unfinished: %s %s of %d "
                    "not covered%s); rerun only those (sbatch --array=%s with the same campaign.sbatch, or campaign "
                    "... --shard i/%d for each), then merge again"
                    % ("shard" if len(gone) == 1 else "shards", index_list(gone), n,
                       "mission" if len(missing) == 1 else "missions", missions, n_missions, where,
                       index_list(gone), n))
    return ("incomplete campaign: the shards cover %d of %d missions (missing: %s%s): merge every shard"
            % (n_missions - len(missing), n_missions, missions, where))


def fixed1(v):
    return "%.1f" % v


def replay_command(s, mission):
    leg = s["leg"]
    c = s["conditions"]
    return ("campaign --conditions %s --seed %d --leg-start-s %s --leg-s %s --solve-hz %s --controller %s%s "
            "--replay %d --out out/campaign-replay/%s-%d"
            % (c, s["campaign_seed"], fixed1(leg["start_s"]), fixed1(leg["duration_s"]), fixed1(s["solve_hz"]),
               s["controller"], "" if s["obstacle"] else " --no-obstacle", mission, c, mission))


def json_number(text):
    """A CSV figure as nlohmann-json writes the double: inf or nan (no obstacle flown) as null."""
    v = float(text)
    return v if math.isfinite(v) else None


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
                     "min_clearance_m": json_number(f[7]), "min_obstacle_distance_m": json_number(f[8]),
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
    rules = s.get("avoidance_rules", {})  # absent in summaries written before the rules were switchable
    return ("campaign --encounters --max-intruders %d --tail-s %s --protection %s --well-clear-h-m %.2f "
            "--well-clear-v-m %.2f --cpa-offset-max-m %s --range-source %s --cooperative-fraction %.3f --conditions %s --seed %d --leg-start-s %s --leg-s %s --solve-hz %s%s%s --replay %d "
            "--out out/encounter-replay/%d"
            % (s["max_intruders"], fixed1(s["tail_s"]), s["protection"], s["well_clear_m"]["horizontal"],
               s["well_clear_m"]["vertical"], fixed1(s["cpa_offset_max_m"]), s["range_source"].split(" ")[0],
               s["cooperative_fraction"], s["conditions"], s["campaign_seed"], fixed1(leg["start_s"]),
               fixed1(leg["duration_s"]), fixed1(s["solve_hz"]),
               "" if rules.get("judge_along_plan", True) else " --present-course-only",
               "" if rules.get("terrain_back_to_path", True) else " --no-terrain-back-to-path", mission, mission))


def encounter_summary(lines, s):
    """The summary of encounter rows (campaign.cpp's encounter_summary_from_lines, line for line)."""
    sides = [{"nmac": 0, "lowc": 0, "collisions": 0, "terrain": 0, "errors": 0, "min_range": [], "rows": []}
             for _ in range(2)]
    missions = encounters = offset0 = offset0_nmac_off = 0
    warning_edges = [-math.inf, 2.0, 5.0, 10.0, 20.0, 40.0]
    warned_off, warned_with = [0] * len(warning_edges), [0] * len(warning_edges)
    unseen_off = unseen_with = induced = 0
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
                                       "first_estimate_range_m": json_number(f[31]),
                                       "warning_s": json_number(f[33]),
                                       "replay": encounter_replay_command(s, mission)})
            if f[b + 5] == "1":
                sd["lowc"] += 1
            if first:
                sd["collisions"] += f[b] == "collision"
                sd["terrain"] += f[b + 8] == "1"
                sd["errors"] += f[b].startswith("error")
        nmac_with, nmac_off = f[15] == "1", f[24] == "1"
        if nmac_off:
            w = float(f[33])
            if math.isnan(w):
                unseen_off += 1
                unseen_with += nmac_with
            else:
                b = bisect.bisect_right(warning_edges, w) - 1
                warned_off[b] += 1
                warned_with[b] += nmac_with
        elif nmac_with:
            induced += 1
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

    out = {k: s[k] for k in ENCOUNTER_SAME if k in s}
    without = side_json(sides[1])
    del without["nmac_encounters"]
    out.update({"shard": None, "flown_missions": missions, "encounters": encounters,
                "with_avoidance": side_json(sides[0]), "without_avoidance": without,
                "risk_ratio": ratio(sides[0]["nmac"], sides[1]["nmac"]),
                "well_clear_loss_ratio": ratio(sides[0]["lowc"], sides[1]["lowc"]),
                "unmitigated_nmac_at_cpa_offset_under_50_m": {"encounters": offset0, "nmac": offset0_nmac_off},
                "nmac_by_warning_s": {
                    "bins": [{"from_s": lo if math.isfinite(lo) else None,
                              "to_s": warning_edges[k + 1] if k + 1 < len(warning_edges) else None,
                              "unmitigated_nmac": warned_off[k], "nmac_with_avoidance": warned_with[k]}
                             for k, lo in enumerate(warning_edges)],
                    "never_estimated": {"unmitigated_nmac": unseen_off, "nmac_with_avoidance": unseen_with},
                    "induced_nmac": induced}})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="output directory of the merged campaign")
    ap.add_argument("shards", nargs="+", help="campaign --shard output directories")
    a = ap.parse_args()
    header, rows, first, shards, unfinished = None, {}, None, [], []
    for d in a.shards:
        shard = read_shard(d)
        if shard is None:
            unfinished.append(d)
            continue
        h, lines, s = shard
        shards.append(shard_of(s))
        if first is None:
            header, first, first_dir = h, s, d
        else:
            if h != header:
                fail(d + ": campaign.csv header differs from " + first_dir + "'s")
            for k in (ENCOUNTER_SAME if first["program"] != "campaign" else SAME):
                if s.get(k) != first.get(k):
                    fail("%s: %s %r differs from %s's %r" % (d, k, s.get(k), first_dir, first.get(k)))
        shard_missions = set()
        for line in lines:
            m = int(line.split(",", 1)[0])
            if m in rows and m not in shard_missions:
                fail("%s: mission %d is also in another shard (shards must be disjoint)" % (d, m))
            shard_missions.add(m)
            rows.setdefault(m, []).append(line)  # an encounter mission has a row per intruder
    if first is None:
        fail("no finished shard among " + ", ".join(a.shards[:5]) + (" ..." if len(a.shards) > 5 else "")
             + " (each needs campaign.csv or encounters.csv, and summary.json)")
    n = first["missions"]
    missing = [m for m in range(n) if m not in rows]
    if missing or len(rows) != n:
        fail(incomplete_message(n, missing, shards, unfinished))
    for d in unfinished:  # every mission is covered: an extra folder without output changes nothing
        print("campaign_merge.py: warning: ignored %s: no campaign.csv and summary.json" % d, file=sys.stderr)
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
              % (len(shards), n, summary["encounters"], summary["with_avoidance"]["nmac"],
                 summary["without_avoidance"]["nmac"], a.out))
    else:
        print("campaign_merge.py: %d shards, %d missions, %d succeeded (%.1f %%); wrote %s"
              % (len(shards), n, summary["succeeded"], 100.0 * summary["success_rate"], a.out))


if __name__ == "__main__":
    main()
