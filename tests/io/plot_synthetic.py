#!/usr/bin/python3
"""tests/io/plot_synthetic.py PLOT_PY WORKDIR — scripts/plot.py on synthetic runs.

Writes runs with every column of the trajectory schema (with and without the sense & avoid
feature columns and obstacles), a planning-only run, a run with one trajectory row, and an empty
folder; checks that each expected PNG is written, that figures whose columns are absent are not,
and that plot.py never fails. Exit 0 ok, 1 with the reason.
"""
import importlib.util
import math
import os
import shutil
import sys

BASE = ["t_s", "mode", "x_ref_m", "y_ref_m", "z_ref_m", "x_m", "y_m", "z_m", "err_x_m", "err_y_m",
        "err_z_m", "err_3d_m", "u_mps", "v_mps", "w_mps", "p_radps", "q_radps", "r_radps", "phi_rad",
        "theta_rad", "psi_rad", "airspeed_mps", "alpha_rad", "beta_rad", "prop_radps", "elevator_rad",
        "aileron_rad", "rudder_rad", "throttle", "cost", "solve_ms", "evaluations", "clearance_m"]
FEATURES = ["sigma_rad", "zeta_rad", "sigma_ref_rad", "zeta_ref_rad", "feature_err_rad", "obstacle_range_m"]


def write(path, head, rows):
    with open(path, "w") as f:
        f.write(",".join(head) + "\n")
        for r in rows:
            f.write(",".join("%.6g" % v for v in r) + "\n")


def run_dir(d, features, obstacles, rows=200, path=True, terrain=True):
    os.makedirs(d, exist_ok=True)
    head = BASE + (FEATURES if features else [])
    data = []
    for k in range(rows):
        t = 0.025 * k
        x, y, z = 25 * t, 40 * math.sin(0.1 * t), 900 + 2 * t
        mode = 1 if 3 < t < 6 else (2 if 6 <= t < 8 else 0)
        r = [t, mode, x, y, z, x + 1, y - 1, z + 0.5, 1, -1, 0.5, math.sqrt(2.25)] + [25, 0.1, 1, 0.01, 0.02,
             0.03, 0.1, 0.05, 0.2, 25.2, 0.05, 0.0, 800, -0.05, 0.01, 0.0, 0.6, 12.3, 8.5, 960, 300]
        if features:
            r += [0.1 * math.sin(t), 0.2, 0.1, 0.2, abs(0.1 * math.sin(t) - 0.1), 500 - 20 * t]
        data.append(r)
    write(os.path.join(d, "trajectory.csv"), head, data)
    if path:
        write(os.path.join(d, "path.csv"), ["t_s", "x_m", "y_m", "z_m", "chi_rad", "gamma_rad", "V_mps"],
              [[4 * i, 100 * i, 10 * i, 900 + 5 * i, 0, 0, 25] for i in range(10)])
    if terrain:
        write(os.path.join(d, "terrain.csv"), ["x_m", "y_m", "z_m"],
              [[100 * i - 100, 100 * j - 500, 500 + 10 * i + 5 * j] for i in range(13) for j in range(11)])
    if obstacles:
        write(os.path.join(d, "obstacles.csv"),
              ["id", "x_m", "y_m", "z_m", "radius_m", "vx_mps", "vy_mps", "vz_mps"], [[1, 120, 5, 905, 30, 0, 0, 0]])
    with open(os.path.join(d, "events.csv"), "w") as f:
        f.write("t_s,kind,detail\n3.0,mode,avoiding\n6.0,mode,rejoining\n")


def plot(plot_py, d):
    # In-process (one matplotlib import for all runs): the module's main() on argv [plot.py, d].
    spec = importlib.util.spec_from_file_location("mms_plot", plot_py)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    sys.argv = [plot_py, d]
    try:
        rc = mod.main()
    except Exception as e:  # noqa: BLE001 - any exception is the failure this test looks for
        raise SystemExit("plot.py raised on %s: %r" % (d, e))
    if rc != 0:
        raise SystemExit("plot.py failed on %s (exit %d)" % (d, rc))


def expect(d, present, absent):
    for p in present:
        if not os.path.isfile(os.path.join(d, p)) or os.path.getsize(os.path.join(d, p)) < 1000:
            raise SystemExit("%s: %s missing" % (d, p))
    for p in absent:
        if os.path.exists(os.path.join(d, p)):
            raise SystemExit("%s: %s drawn although its columns are absent" % (d, p))


def main():
    plot_py, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    flight = ["tracking_axes.png", "body_speeds.png", "rates.png", "attitude.png", "commands.png", "solver.png"]
    paths = ["path_3d.png", "path_top.png", "path_profile.png"]
    full = os.path.join(work, "full")
    run_dir(full, features=True, obstacles=True)
    plot(plot_py, full)
    expect(full, flight + paths + ["feature_error.png", "avoidance_plane.png"], ["events.png", "trajectory.png"])
    nosa = os.path.join(work, "no_sense_and_avoid")
    run_dir(nosa, features=False, obstacles=False, terrain=False)
    plot(plot_py, nosa)
    expect(nosa, flight + paths, ["feature_error.png", "avoidance_plane.png"])
    plan = os.path.join(work, "planning_only")
    run_dir(plan, features=False, obstacles=False, terrain=False)
    os.remove(os.path.join(plan, "trajectory.csv"))
    plot(plot_py, plan)
    expect(plan, paths, flight)
    short = os.path.join(work, "one_row")
    run_dir(short, features=True, obstacles=True, rows=1, path=False, terrain=False)
    plot(plot_py, short)
    expect(short, [], flight + paths)
    empty = os.path.join(work, "empty")
    os.makedirs(empty)
    plot(plot_py, empty)
    print("plot.py: all synthetic runs plotted as expected")
    return 0


if __name__ == "__main__":
    sys.exit(main())
