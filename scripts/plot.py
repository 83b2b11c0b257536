#!/usr/bin/python3
"""scripts/plot.py DIR — draws the PNGs of an mms example's output next to its CSVs.

path.csv (+ terrain.csv): a 3-D view of the planned path over the terrain, like the paper's
Fig. 2 ("valley way out"), a top view over contour lines, and the altitude profile against the
terrain below the path. Other CSVs with a t_s column get one time-history figure each.
Needs matplotlib (Debian python3-matplotlib): run with /usr/bin/python3.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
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


def plot_path(d):
    path = read_csv(os.path.join(d, "path.csv"))
    tpath = os.path.join(d, "terrain.csv")
    terr = read_csv(tpath) if os.path.exists(tpath) else None
    px, py, pz = path["x_m"], path["y_m"], path["z_m"]
    # Plot east on the horizontal axis and north up, as on a map.
    fig = plt.figure(figsize=(10, 7))
    ax = fig.add_subplot(111, projection="3d", computed_zorder=False)
    if terr is not None:
        xs, ys, z = terrain_grid(terr)
        E, N = np.meshgrid(ys, xs)
        ax.plot_surface(E, N, z, cmap="terrain", linewidth=0, antialiased=False, alpha=0.6, zorder=1,
                        rstride=max(1, len(xs) // 120), cstride=max(1, len(ys) // 120))
    ax.plot(py, px, pz, "r-", lw=2.0, label="planned path", zorder=10)
    ax.scatter([py[0]], [px[0]], [pz[0]], c="g", s=40, label="start", zorder=11)
    ax.scatter([py[-1]], [px[-1]], [pz[-1]], c="k", s=40, label="goal", zorder=11)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel("altitude [m]")
    ax.set_title("Valley way out (3-D view)")
    ax.view_init(elev=55, azim=-75)
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "path_3d.png"), dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 7))
    if terr is not None:
        cs = ax.contourf(ys, xs, z, levels=30, cmap="terrain")
        fig.colorbar(cs, ax=ax, label="terrain [m]")
    ax.plot(py, px, "r-", lw=1.5)
    ax.plot(py[0], px[0], "go")
    ax.plot(py[-1], px[-1], "ko")
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title("Planned path, top view")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "path_top.png"), dpi=120)
    plt.close(fig)

    dense_p = os.path.join(d, "path_dense.csv")
    dp = read_csv(dense_p) if os.path.exists(dense_p) else path
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(dp["x_m"]), np.diff(dp["y_m"])))])
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(s / 1000, dp["z_m"], "r-", label="path altitude")
    if terr is not None:
        ax.fill_between(s / 1000, 0, bilinear(xs, ys, z, dp["x_m"], dp["y_m"]), color="0.6",
                        label="terrain below the path (downsampled)")
        ax.set_ylim(bottom=max(0.0, float(np.nanmin(z)) - 100))
    ax.set_xlabel("horizontal distance [km]")
    ax.set_ylabel("altitude [m]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "path_profile.png"), dpi=120)
    plt.close(fig)


def plot_time_histories(d, name):
    data = read_csv(os.path.join(d, name))
    if "t_s" not in data or len(data["t_s"]) < 2:
        return
    cols = [c for c in data if c != "t_s"]
    n = len(cols)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.6 * n + 1), sharex=True)
    axes = np.atleast_1d(axes)
    for a, c in zip(axes, cols):
        a.plot(data["t_s"], data[c])
        a.set_ylabel(c, fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(d, os.path.splitext(name)[0] + ".png"), dpi=100)
    plt.close(fig)


def main():
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        print("usage: scripts/plot.py DIR (an example's --out directory)", file=sys.stderr)
        return 2
    d = sys.argv[1]
    if os.path.exists(os.path.join(d, "path.csv")):
        plot_path(d)
    for name in sorted(os.listdir(d)):
        if name.endswith(".csv") and name not in ("path.csv", "path_dense.csv", "terrain.csv"):
            plot_time_histories(d, name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
