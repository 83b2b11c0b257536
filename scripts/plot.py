#!/usr/bin/python3
"""scripts/plot.py DIR — draws the paper's figures from any mms run, as PNGs next to its CSVs.

Columns are looked up by name (the schema in docs/ARCHITECTURE.md / the mission program); each
figure is drawn only when its columns exist, so any run plots what it has and nothing crashes:

  path_3d.png        path (and flown track, obstacles) over the terrain, 3-D      (paper Fig. 2)
  path_top.png       top view over the terrain, path and flown track
  path_profile.png   altitude along the path against the terrain below it
  tracking_axes.png  per-axis reference vs actual position and the 3-D error     (Fig. 5)
  body_speeds.png    u, v, w and airspeed                                         (Fig. 6, 11)
  rates.png          p, q, r                                                      (Fig. 7, 12)
  attitude.png       phi, theta, psi                                              (Fig. 13)
  commands.png       elevator, aileron, rudder, throttle                          (Fig. 8, 14)
  avoidance_plane.png horizontal plane with the obstacles (obstacles.csv)         (Fig. 9)
  feature_error.png  feature references vs actual and the feature error          (Fig. 10)
  solver.png         NMPC cost, solve time, evaluations, terrain clearance
Other CSVs with a t_s column get one generic time-history figure each. Time plots shade the
intervals where `mode` is avoiding (1) or rejoining (2). Needs matplotlib (Debian
python3-matplotlib): run with /usr/bin/python3.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

KNOWN = ("path.csv", "path_dense.csv", "terrain.csv", "trajectory.csv", "events.csv", "obstacles.csv")


def read_csv(path):
    """{column: float array}; text cells become NaN. An empty or missing file gives {}."""
    if not os.path.exists(path):
        return {}
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    head, body = rows[0], rows[1:]
    cols = {h: [] for h in head}
    for r in body:
        for h, v in zip(head, r):
            try:
                cols[h].append(float(v))
            except ValueError:
                cols[h].append(float("nan"))
    return {h: np.array(v) for h, v in cols.items()}


def has(d, *cols, rows=2):
    return bool(d) and all(c in d and len(d[c]) >= rows for c in cols)


def terrain_grid(t):
    xs, ys = np.unique(t["x_m"]), np.unique(t["y_m"])
    z = t["z_m"].reshape(len(xs), len(ys))
    return xs, ys, z


def bilinear(xs, ys, z, px, py):
    i = np.clip(np.searchsorted(xs, px) - 1, 0, len(xs) - 2)
    j = np.clip(np.searchsorted(ys, py) - 1, 0, len(ys) - 2)
    tx = np.clip((px - xs[i]) / (xs[i + 1] - xs[i]), 0, 1)
    ty = np.clip((py - ys[j]) / (ys[j + 1] - ys[j]), 0, 1)
    return ((1 - tx) * ((1 - ty) * z[i, j] + ty * z[i, j + 1]) +
            tx * ((1 - ty) * z[i + 1, j] + ty * z[i + 1, j + 1]))


def save(fig, d, name):
    fig.tight_layout()
    fig.savefig(os.path.join(d, name), dpi=110)
    plt.close(fig)


def obstacle_list(obs):
    if not has(obs, "x_m", "y_m", "radius_m", rows=1):
        return []
    z = obs["z_m"] if "z_m" in obs else np.zeros_like(obs["x_m"])
    return list(zip(obs["x_m"], obs["y_m"], z, obs["radius_m"]))


def plot_path(d, path, terr, traj, obstacles):
    px, py, pz = path["x_m"], path["y_m"], path["z_m"]
    flown = has(traj, "x_m", "y_m", "z_m")
    grid = terrain_grid(terr) if has(terr, "x_m", "y_m", "z_m") else None
    # East on the horizontal axis and north up, as on a map.
    fig = plt.figure(figsize=(10, 7))
    ax = fig.add_subplot(111, projection="3d", computed_zorder=False)
    if grid is not None:
        xs, ys, z = grid
        E, N = np.meshgrid(ys, xs)
        ax.plot_surface(E, N, z, cmap="terrain", linewidth=0, antialiased=False, alpha=0.6, zorder=1,
                        rstride=max(1, len(xs) // 120), cstride=max(1, len(ys) // 120))
    ax.plot(py, px, pz, "r-", lw=2.0, label="planned path", zorder=10)
    if flown:
        ax.plot(traj["y_m"], traj["x_m"], traj["z_m"], "b-", lw=1.2, label="flown", zorder=11)
    for k, (ox, oy, oz, r) in enumerate(obstacles):
        ax.scatter([oy], [ox], [oz], c="m", s=60, marker="o", zorder=12,
                   label="obstacle" if k == 0 else None)
    ax.scatter([py[0]], [px[0]], [pz[0]], c="g", s=40, label="start", zorder=11)
    ax.scatter([py[-1]], [px[-1]], [pz[-1]], c="k", s=40, label="goal", zorder=11)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel("altitude [m]")
    ax.set_title("Valley way out (3-D view)")
    ax.view_init(elev=55, azim=-75)
    ax.legend(loc="upper left")
    save(fig, d, "path_3d.png")

    fig, ax = plt.subplots(figsize=(8, 7))
    if grid is not None:
        cs = ax.contourf(ys, xs, z, levels=30, cmap="terrain")
        fig.colorbar(cs, ax=ax, label="terrain [m]")
    ax.plot(py, px, "r-", lw=1.5, label="planned")
    if flown:
        ax.plot(traj["y_m"], traj["x_m"], "b-", lw=1.0, label="flown")
    for ox, oy, _, r in obstacles:
        ax.add_patch(plt.Circle((oy, ox), r, color="m", alpha=0.6))
    ax.plot(py[0], px[0], "go")
    ax.plot(py[-1], px[-1], "ko")
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title("Planned path, top view")
    ax.legend(loc="best")
    save(fig, d, "path_top.png")

    dp = read_csv(os.path.join(d, "path_dense.csv")) or path
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(dp["x_m"]), np.diff(dp["y_m"])))])
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(s / 1000, dp["z_m"], "r-", label="path altitude")
    if grid is not None:
        ax.fill_between(s / 1000, 0, bilinear(xs, ys, z, dp["x_m"], dp["y_m"]), color="0.6",
                        label="terrain below the path (downsampled)")
        ax.set_ylim(bottom=max(0.0, float(np.nanmin(z)) - 100))
    ax.set_xlabel("horizontal distance [km]")
    ax.set_ylabel("altitude [m]")
    ax.legend()
    save(fig, d, "path_profile.png")


def shade_modes(ax, t, mode):
    """Shades avoiding (1) and rejoining (2) intervals."""
    if mode is None:
        return
    for value, colour in ((1, "tab:red"), (2, "tab:orange")):
        on = np.nan_to_num(mode) == value
        if not on.any():
            continue
        edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
        for a, b in zip(edges[::2], edges[1::2]):
            ax.axvspan(t[a], t[min(b, len(t) - 1)], color=colour, alpha=0.12, lw=0)


def time_figure(d, name, traj, panels, title):
    """panels: [(ylabel, [(column, label, style, scale)])]; drawn only for existing columns."""
    t = traj["t_s"]
    mode = traj.get("mode")
    rows = []
    for ylabel, series in panels:
        present = [s for s in series if s[0] in traj]
        if present:
            rows.append((ylabel, present))
    if not rows:
        return False
    fig, axes = plt.subplots(len(rows), 1, figsize=(9, 2.1 * len(rows) + 0.8), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, (ylabel, present) in zip(axes, rows):
        shade_modes(ax, t, mode)
        for col, label, style, scale in present:
            ax.plot(t, traj[col] * scale, style, lw=1.1, label=label)
        ax.set_ylabel(ylabel, fontsize=9)
        ax.grid(alpha=0.3)
        if len(present) > 1:
            ax.legend(fontsize=8, loc="best")
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    save(fig, d, name)
    return True


def plot_trajectory(d, traj, obstacles):
    deg = 180.0 / math.pi
    time_figure(d, "tracking_axes.png", traj, [
        ("x north [m]", [("x_ref_m", "reference", "k--", 1), ("x_m", "actual", "b-", 1)]),
        ("y east [m]", [("y_ref_m", "reference", "k--", 1), ("y_m", "actual", "b-", 1)]),
        ("z up [m]", [("z_ref_m", "reference", "k--", 1), ("z_m", "actual", "b-", 1)]),
        ("error [m]", [("err_x_m", "x", "r-", 1), ("err_y_m", "y", "g-", 1), ("err_z_m", "z", "b-", 1),
                       ("err_3d_m", "3-D", "k-", 1)]),
    ], "Reference vs actual position (Fig. 5)")
    time_figure(d, "body_speeds.png", traj, [
        ("u [m/s]", [("u_mps", "u", "b-", 1)]),
        ("v [m/s]", [("v_mps", "v", "b-", 1)]),
        ("w [m/s]", [("w_mps", "w", "b-", 1)]),
        ("airspeed [m/s]", [("airspeed_mps", "V", "k-", 1)]),
    ], "Body-axis speeds (Fig. 6, 11)")
    time_figure(d, "rates.png", traj, [
        ("p [deg/s]", [("p_radps", "p", "b-", deg)]),
        ("q [deg/s]", [("q_radps", "q", "b-", deg)]),
        ("r [deg/s]", [("r_radps", "r", "b-", deg)]),
    ], "Angular rates (Fig. 7, 12)")
    time_figure(d, "attitude.png", traj, [
        ("phi [deg]", [("phi_rad", "phi", "b-", deg)]),
        ("theta [deg]", [("theta_rad", "theta", "b-", deg)]),
        ("psi [deg]", [("psi_rad", "psi", "b-", deg)]),
        ("alpha, beta [deg]", [("alpha_rad", "alpha", "r-", deg), ("beta_rad", "beta", "g-", deg)]),
    ], "Attitude (Fig. 13)")
    time_figure(d, "commands.png", traj, [
        ("elevator [deg]", [("elevator_rad", "elevator", "b-", deg)]),
        ("aileron [deg]", [("aileron_rad", "aileron", "b-", deg)]),
        ("rudder [deg]", [("rudder_rad", "rudder", "b-", deg)]),
        ("throttle [-]", [("throttle", "throttle", "b-", 1)]),
    ], "Optimal commands (Fig. 8, 14)")
    if "feature_err_rad" in traj or "sigma_rad" in traj:
        time_figure(d, "feature_error.png", traj, [
            ("sigma [deg]", [("sigma_ref_rad", "reference", "k--", deg), ("sigma_rad", "actual", "b-", deg)]),
            ("zeta [deg]", [("zeta_ref_rad", "reference", "k--", deg), ("zeta_rad", "actual", "b-", deg)]),
            ("feature error [deg]", [("feature_err_rad", "error", "r-", deg)]),
            ("obstacle range [m]", [("obstacle_range_m", "range", "m-", 1)]),
        ], "Feature error (Fig. 10)")
    time_figure(d, "solver.png", traj, [
        ("cost [-]", [("cost", "J", "b-", 1)]),
        ("solve [ms]", [("solve_ms", "solve time", "b-", 1)]),
        ("evaluations", [("evaluations", "evaluations", "b-", 1)]),
        ("clearance [m]", [("clearance_m", "terrain clearance", "g-", 1)]),
    ], "NMPC horizon search and terrain clearance")
    if obstacles and has(traj, "x_m", "y_m"):
        plot_avoidance_plane(d, traj, obstacles)


def plot_avoidance_plane(d, traj, obstacles):
    """Fig. 9: the horizontal plane around the obstacles, reference and flown track."""
    fig, ax = plt.subplots(figsize=(8, 7))
    ox = np.array([o[0] for o in obstacles])
    oy = np.array([o[1] for o in obstacles])
    rmax = max(o[3] for o in obstacles)
    # Window: the obstacles (plus 6 radii, at least 300 m) and the flown track within 2 km of one.
    half = max(300.0, 6 * rmax)
    near = np.zeros(len(traj["x_m"]), dtype=bool)
    for x, y, _, r in obstacles:
        near |= np.hypot(traj["x_m"] - x, traj["y_m"] - y) < 2000.0 + r
    xs = np.concatenate([ox - half, ox + half, traj["x_m"][near]])
    ys = np.concatenate([oy - half, oy + half, traj["y_m"][near]])
    pad = 0.05 * max(np.ptp(xs), np.ptp(ys), 1.0)
    north = (xs.min() - pad, xs.max() + pad)
    east = (ys.min() - pad, ys.max() + pad)
    if has(traj, "x_ref_m", "y_ref_m"):
        ax.plot(traj["y_ref_m"], traj["x_ref_m"], "k--", lw=1.0, label="reference")
    mode = traj.get("mode")
    ax.plot(traj["y_m"], traj["x_m"], "b-", lw=1.3, label="flown")
    if mode is not None:
        avoid = np.nan_to_num(mode) >= 1
        if avoid.any():
            ax.plot(traj["y_m"][avoid], traj["x_m"][avoid], "r.", ms=2, label="avoiding / rejoining")
    for k, (x, y, _, r) in enumerate(obstacles):
        ax.add_patch(plt.Circle((y, x), r, color="m", alpha=0.5, label="obstacle" if k == 0 else None))
    ax.set_xlim(*east)
    ax.set_ylim(*north)
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title("Horizontal plane with the obstacle (Fig. 9)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    save(fig, d, "avoidance_plane.png")


def plot_time_histories(d, name):
    data = read_csv(os.path.join(d, name))
    if not has(data, "t_s"):
        return
    cols = [c for c in data if c != "t_s" and np.isfinite(data[c]).any()]
    if not cols:
        return
    n = len(cols)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.6 * n + 1), sharex=True)
    axes = np.atleast_1d(axes)
    for a, c in zip(axes, cols):
        a.plot(data["t_s"], data[c])
        a.set_ylabel(c, fontsize=8)
    axes[-1].set_xlabel("t [s]")
    save(fig, d, os.path.splitext(name)[0] + ".png")


def main():
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        print("usage: scripts/plot.py DIR (an example's --out directory)", file=sys.stderr)
        return 2
    d = sys.argv[1]
    path = read_csv(os.path.join(d, "path.csv"))
    terr = read_csv(os.path.join(d, "terrain.csv"))
    traj = read_csv(os.path.join(d, "trajectory.csv"))
    obstacles = obstacle_list(read_csv(os.path.join(d, "obstacles.csv")))
    if has(path, "x_m", "y_m", "z_m"):
        plot_path(d, path, terr, traj, obstacles)
    if has(traj, "t_s"):
        plot_trajectory(d, traj, obstacles)
    for name in sorted(os.listdir(d)):
        if name.endswith(".csv") and name not in KNOWN:
            plot_time_histories(d, name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
