#!/usr/bin/python3
"""tests/io/check_mission_output.py OUT_DIR [--status S] [--flown] [--geographic] [--solve-hz HZ]
[--controller nmpc|l1tecs] — checks a run's output.

Every file is there; summary.json has status S (default "ok") and the figures; the exports parse back (the
QGC plan fields QGC reads, 12 tab-separated fields per WPL line, a GeoJSON FeatureCollection whose
path matches path.csv's ends); with --flown trajectory.csv has every column of the schema and no
NaN, events.csv has its header and a stop event, and the controller asked flew at its rate (the
NMPC at HZ, default 2; L1/TECS every 40 Hz step). No leftover temporary folder. Exit 0 or 1.
"""
import csv
import json
import math
import os
import sys

SCHEMA = ["t_s", "mode", "x_ref_m", "y_ref_m", "z_ref_m", "x_m", "y_m", "z_m", "err_x_m", "err_y_m",
          "err_z_m", "err_3d_m", "u_mps", "v_mps", "w_mps", "p_radps", "q_radps", "r_radps", "phi_rad",
          "theta_rad", "psi_rad", "airspeed_mps", "alpha_rad", "beta_rad", "prop_radps", "elevator_rad",
          "aileron_rad", "rudder_rad", "throttle", "cost", "solve_ms", "evaluations", "clearance_m"]
FEATURES = ["sigma_rad", "zeta_rad", "sigma_ref_rad", "zeta_ref_rad", "feature_err_rad", "obstacle_range_m"]


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def rows(path):
    with open(path, newline="") as f:
        r = list(csv.reader(f))
    return r[0], r[1:]


def main():
    d = sys.argv[1]
    flown = "--flown" in sys.argv
    geographic = "--geographic" in sys.argv
    want = sys.argv[sys.argv.index("--status") + 1] if "--status" in sys.argv else "ok"
    files = ["path.csv", "path_dense.csv", "terrain.csv", "obstacles.csv", "summary.json", "path.plan",
             "path.waypoints", "path.geojson"] + (["trajectory.csv", "events.csv"] if flown else [])
    for f in files:
        if not os.path.isfile(os.path.join(d, f)) or os.path.getsize(os.path.join(d, f)) == 0:
            fail("%s missing or empty" % f)
    left = [f for f in os.listdir(d) if f.startswith(".partial-")]
    if left:
        fail("temporary folder left: %s" % left)
    s = json.load(open(os.path.join(d, "summary.json")))
    if s.get("status") != want:
        fail("status %r, expected %r" % (s.get("status"), want))
    for key in ("planning", "export", "parameters", "terrain", "timing") + (("flight", "avoidance") if flown else ()):
        if key not in s:
            fail("summary.json lacks %s" % key)
    if "seed" not in s["parameters"]:
        fail("summary.json parameters lack the seed")
    if not s["planning"]["verifier"]["feasible"]:
        fail("the planned path fails the verifier: %s" % s["planning"]["verifier"]["violations"])

    head, path = rows(os.path.join(d, "path.csv"))
    x, y, z = (head.index(c) for c in ("x_m", "y_m", "z_m"))
    plan = json.load(open(os.path.join(d, "path.plan")))
    if plan.get("fileType") != "Plan" or plan.get("version") != 1:
        fail("path.plan: fileType/version")
    m = plan["mission"]
    if len(m["plannedHomePosition"]) != 3 or not m["items"]:
        fail("path.plan: plannedHomePosition / items")
    for i, it in enumerate(m["items"]):
        if it["type"] != "SimpleItem" or it["command"] != 16 or len(it["params"]) != 7 or it["doJumpId"] != i + 1:
            fail("path.plan item %d: %s" % (i, it))
        if it["frame"] != (0 if geographic else 1):
            fail("path.plan item %d: frame %s" % (i, it["frame"]))
    if m["items"] and s["export"]["waypoints"] != len(m["items"]):
        fail("path.plan has %d items, summary says %d" % (len(m["items"]), s["export"]["waypoints"]))
    lines = open(os.path.join(d, "path.waypoints")).read().splitlines()
    if lines[0] != "QGC WPL 110" or len(lines) != len(m["items"]) + 2:
        fail("path.waypoints: header or line count")
    for ln in lines[1:]:
        if len(ln.split("\t")) != 12:
            fail("path.waypoints: line with %d fields: %r" % (len(ln.split("\t")), ln))
    g = json.load(open(os.path.join(d, "path.geojson")))
    if g.get("type") != "FeatureCollection":
        fail("path.geojson is no FeatureCollection")
    lines_ = [f for f in g["features"] if f["geometry"]["type"] == "LineString"]
    if len(lines_) != 1 or len(lines_[0]["geometry"]["coordinates"]) != len(m["items"]):
        fail("path.geojson: one LineString with the exported waypoints expected")
    end = lines_[0]["geometry"]["coordinates"][-1]
    last = path[-1]
    if geographic:
        hl = head.index("lat_deg"), head.index("lon_deg")
        if abs(end[0] - float(last[hl[1]])) > 1e-7 or abs(end[1] - float(last[hl[0]])) > 1e-7:
            fail("path.geojson end %s is not path.csv's last waypoint" % end)
    elif abs(end[0] - float(last[y])) > 1e-6 or abs(end[1] - float(last[x])) > 1e-6:
        fail("path.geojson end %s is not path.csv's last waypoint" % end)
    if abs(end[2] - float(last[z])) > 1e-6:
        fail("path.geojson end altitude")
    ohead, obs = rows(os.path.join(d, "obstacles.csv"))
    if ohead != ["id", "x_m", "y_m", "z_m", "radius_m", "vx_mps", "vy_mps", "vz_mps"]:
        fail("obstacles.csv header %s" % ohead)

    if flown:
        th, traj = rows(os.path.join(d, "trajectory.csv"))
        missing = [c for c in SCHEMA if c not in th]
        if missing:
            fail("trajectory.csv lacks %s" % missing)
        if obs and [c for c in FEATURES if c not in th]:
            fail("trajectory.csv lacks the feature columns although there are obstacles")
        if len(traj) < 2:
            fail("trajectory.csv has %d rows" % len(traj))
        for k, r in enumerate(traj):
            if len(r) != len(th):
                fail("trajectory.csv row %d has %d values for %d columns" % (k, len(r), len(th)))
            for c, v in zip(th, r):
                if c in SCHEMA and not math.isfinite(float(v)) and not (c == "clearance_m" and v == "inf"):
                    fail("trajectory.csv row %d column %s is %s" % (k, c, v))
        eh, ev = rows(os.path.join(d, "events.csv"))
        if eh[:3] != ["t_s", "kind", "detail"]:
            fail("events.csv header %s" % eh)
        if not any(e[1] == "stop" for e in ev):
            fail("events.csv has no stop event")
        stop = s["flight"]["stop"]
        if not any(e[1] == "stop" and e[2].startswith(stop) for e in ev):
            fail("events.csv has no stop event for %s" % stop)
        if want == "ok" and not (s["flight"]["goal_reached"] and stop == "path_end"):
            fail("status ok but the goal was not reached at the path's end")
        if s["flight"]["terrain_violation"] or s["avoidance"]["obstacle_violation"]:
            fail("terrain or obstacle violation")
        if want == "ok" and s["avoidance"].get("separation_violation", True):
            fail("status ok but the avoidance's separation promise (%s) was not kept: %s m"
                 % (s["avoidance"].get("promised_separation"), s["avoidance"]["min_separation_m"]))
        last = float(traj[-1][th.index("t_s")])
        if abs(last - s["flight"]["flown_s"]) > 0.05:
            fail("trajectory.csv ends at %.3f s, the summary says %.3f s" % (last, s["flight"]["flown_s"]))
        # The solve rate asked (--solve-hz, default 2: mission/solve_rate.hpp) is the one recorded and flown.
        hz = float(sys.argv[sys.argv.index("--solve-hz") + 1]) if "--solve-hz" in sys.argv else 2.0
        if s["parameters"]["solve_hz"] != hz or s["parameters"]["flight"]["solve_hz"] != hz:
            fail("summary.json solve_hz %s / %s, expected %s"
                 % (s["parameters"]["solve_hz"], s["parameters"]["flight"]["solve_hz"], hz))
        # The controller asked (--controller, default nmpc) is the one recorded and flown: the NMPC
        # at the solve rate, the L1/TECS autopilot every 40 Hz integration step.
        ctl = sys.argv[sys.argv.index("--controller") + 1] if "--controller" in sys.argv else "nmpc"
        if s["controller"] != ctl or s["parameters"]["flight"]["controller"] != ctl:
            fail("summary.json controller %s / %s, expected %s"
                 % (s["controller"], s["parameters"]["flight"]["controller"], ctl))
        rate = 40.0 if ctl == "l1tecs" else hz
        if s["parameters"]["flight"]["controller_hz"] != rate:
            fail("summary.json controller_hz %s, expected %s" % (s["parameters"]["flight"]["controller_hz"], rate))
        solves = s["flight"]["solves"]
        if abs(solves - s["flight"]["flown_s"] * rate) > 1.0:
            fail("%d solves in %.2f s flown, expected %.0f at %s Hz" % (solves, s["flight"]["flown_s"], s["flight"]["flown_s"] * rate, rate))
    print("ok: %s (%d export waypoints%s)" % (d, len(m["items"]), ", flown" if flown else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
