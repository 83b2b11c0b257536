#!/usr/bin/python3
"""scripts/replay.py OUT_DIR — writes OUT_DIR/replay.html, a 3-D replay of an mms mission.

One self-contained page (three.js from Debian's libjs-three is inlined at write time: it opens from
disk, with no server and no network): the terrain (terrain.csv) as a shaded surface, the planned
path (path_dense.csv when present, else path.csv), the flown trajectory (trajectory.csv,
decimated to <= 10 Hz) coloured by mode, the obstacles (obstacles.csv, optional) as spheres moving
with their velocity, the aircraft, a time slider with play/pause, and the current mode, tracking
error, features (sigma, zeta) and commands. Columns are looked up by name (the trajectory.csv
schema of the closed-loop logger, include/mms/io/trajectory_csv.hpp); optional ones may be absent.
A missing or malformed input gives one line on stderr, exit 2, and no page.
Standard library only (python3), so it runs wherever the mission program does.
"""
import array
import base64
import csv
import json
import math
import os
import re
import sys

# Where Debian's libjs-three puts three.js (r111 in bookworm); MMS_THREE_DIR overrides it.
THREE_DIR = os.environ.get("MMS_THREE_DIR", "/usr/share/javascript/three")
THREE_FILES = ("three.min.js", "examples/js/controls/OrbitControls.js",
               # Line2: polylines of a constant width in pixels (WebGL lines are 1 px wide)
               *(f"examples/js/lines/{n}.js" for n in
                 ("LineSegmentsGeometry", "LineGeometry", "LineMaterial", "LineSegments2", "Line2")))
MAX_TERRAIN_SIDE = 256  # samples per side of the drawn terrain (issue 16: <= 256^2)
MAX_RATE_HZ = 10.0      # trajectory samples per second kept in the page (issue 16: <= 10 Hz)
MAX_PATH_POINTS = 5000  # a denser path is thinned (page size)
MAX_TRAJ_POINTS = 20000  # a flight longer than 2000 s is kept at a lower rate (page < 5 MB)
MODES = {0: "tracking", 1: "avoiding", 2: "rejoining"}

# Trajectory columns the page uses, with the decimals kept (0.1 m, 1e-4 rad ~ 0.006 deg).
TRAJ_REQUIRED = ("t_s", "mode", "x_m", "y_m", "z_m")
TRAJ_OPTIONAL = {
    "x_ref_m": 1, "y_ref_m": 1, "z_ref_m": 1, "err_3d_m": 2, "phi_rad": 4, "theta_rad": 4,
    "psi_rad": 4, "airspeed_mps": 2, "elevator_rad": 4, "aileron_rad": 4, "rudder_rad": 4,
    "throttle": 3, "clearance_m": 1, "sigma_rad": 4, "zeta_rad": 4, "sigma_ref_rad": 4,
    "zeta_ref_rad": 4, "feature_err_rad": 4, "obstacle_range_m": 1, "solve_ms": 2,
}
OBSTACLE_COLUMNS = ("x_m", "y_m", "z_m", "radius_m", "vx_mps", "vy_mps", "vz_mps")


class BadInput(Exception):
    """One line naming the file and the problem."""


def read_csv(path, required, finite=()):
    """Columns of a CSV by header name: {name: [float]}. `required` must be present, `finite`
    (default: the required ones) must hold finite numbers; other numeric cells may be nan."""
    if not os.path.isfile(path):
        raise BadInput(f"{path}: missing")
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise BadInput(f"{path}: unreadable ({e})") from None
    if not rows or not rows[0]:
        raise BadInput(f"{path}: empty (no header)")
    head = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in head]
    if missing:
        shown = ",".join(head[:8]) + (",..." if len(head) > 8 else "")
        raise BadInput(f"{path}: missing column(s) {', '.join(missing)} (header: {shown})")
    body = [r for r in rows[1:] if r]
    if not body:
        raise BadInput(f"{path}: header but no data rows")
    must = set(finite or required)
    cols = {h: [] for h in head}
    for n, r in enumerate(body, start=2):
        if len(r) != len(head):
            raise BadInput(f"{path}: line {n} has {len(r)} fields, the header has {len(head)}")
        for h, v in zip(head, r):
            try:
                x = float(v)
            except ValueError:
                if h in must or h in TRAJ_OPTIONAL or h in OBSTACLE_COLUMNS:
                    raise BadInput(f"{path}: line {n}, column {h}: '{v}' is not a number") from None
                x = math.nan
            if h in must and not math.isfinite(x):
                raise BadInput(f"{path}: line {n}, column {h}: '{v}' is not finite")
            cols[h].append(x)
    return cols


def read_events(path):
    """events.csv (optional): [[t_s, kind, detail]]."""
    if not os.path.exists(path):
        return []
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise BadInput(f"{path}: unreadable ({e})") from None
    if not rows or "t_s" not in rows[0] or "kind" not in rows[0]:
        raise BadInput(f"{path}: needs columns t_s, kind (header: {','.join(rows[0]) if rows else ''})")
    head = rows[0]
    it, ik = head.index("t_s"), head.index("kind")
    idet = head.index("detail") if "detail" in head else None
    events = []
    for n, r in enumerate(rows[1:], start=2):
        if not r:
            continue
        try:
            t = float(r[it])
        except (ValueError, IndexError):
            raise BadInput(f"{path}: line {n}: t_s is not a number") from None
        detail = r[idet] if idet is not None and idet < len(r) else ""
        events.append([round(t, 2), r[ik] if ik < len(r) else "", detail])
    return events


def read_summary(path):
    """summary.json (optional): its program and status, for the page's header."""
    if not os.path.exists(path):
        return {}
    try:
        with open(path) as f:
            s = json.load(f)
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: not valid JSON ({e})") from None
    if not isinstance(s, dict):
        raise BadInput(f"{path}: not a JSON object")
    return {k: s[k] for k in ("program", "status") if isinstance(s.get(k), (str, int, float))}


def even_indices(n, m):
    """m (<= n) indices spread evenly over 0..n-1, both ends included."""
    m = min(n, m)
    if m == n:
        return list(range(n))
    return [round(i * (n - 1) / (m - 1)) for i in range(m)]


def terrain_grid(path):
    """terrain.csv -> (north values, east values, heights row-major north outer), downsampled to
    <= MAX_TERRAIN_SIDE per side. The samples must form a complete grid."""
    t = read_csv(path, ("x_m", "y_m", "z_m"))
    xs, ys = sorted(set(t["x_m"])), sorted(set(t["y_m"]))
    if len(xs) < 2 or len(ys) < 2:
        raise BadInput(f"{path}: {len(xs)} x {len(ys)} samples, need a grid of at least 2 x 2")
    if len(xs) * len(ys) != len(t["z_m"]):
        raise BadInput(f"{path}: {len(t['z_m'])} samples do not form a grid "
                       f"({len(xs)} distinct x_m x {len(ys)} distinct y_m)")
    ix = {x: i for i, x in enumerate(xs)}
    iy = {y: j for j, y in enumerate(ys)}
    z = [math.nan] * (len(xs) * len(ys))
    for x, y, h in zip(t["x_m"], t["y_m"], t["z_m"]):
        z[ix[x] * len(ys) + iy[y]] = h
    if any(math.isnan(h) for h in z):
        raise BadInput(f"{path}: repeated (x_m, y_m) samples, the grid has holes")
    ri, ci = even_indices(len(xs), MAX_TERRAIN_SIDE), even_indices(len(ys), MAX_TERRAIN_SIDE)
    zd = [z[i * len(ys) + j] for i in ri for j in ci]
    return [xs[i] for i in ri], [ys[j] for j in ci], zd


def decimate(t, mode):
    """Rows kept: the first, one every >= 1/MAX_RATE_HZ s (longer for very long flights), each
    mode change, and the last."""
    period = max(1.0 / MAX_RATE_HZ, (t[-1] - t[0]) / MAX_TRAJ_POINTS) - 1e-9
    keep, last = [0], t[0]
    for i in range(1, len(t)):
        if t[i] - last >= period or mode[i] != mode[keep[-1]]:
            keep.append(i)
            last = t[i]
    if keep[-1] != len(t) - 1:
        keep.append(len(t) - 1)
    return keep


def rounded(values, decimals):
    return [None if not math.isfinite(v) else (round(v, decimals) if decimals else int(v))
            for v in values]


def trajectory(path):
    c = read_csv(path, TRAJ_REQUIRED)
    t, mode = c["t_s"], c["mode"]
    for n in range(1, len(t)):
        if t[n] < t[n - 1]:
            raise BadInput(f"{path}: t_s decreases at line {n + 2} ({t[n - 1]} -> {t[n]})")
    bad = [m for m in mode if m not in MODES]
    if bad:
        raise BadInput(f"{path}: mode {bad[0]:g} is not 0 (tracking), 1 (avoiding) or 2 (rejoining)")
    if "err_3d_m" not in c and all(k in c for k in ("err_x_m", "err_y_m", "err_z_m")):
        c["err_3d_m"] = [math.sqrt(a * a + b * b + d * d)
                         for a, b, d in zip(c["err_x_m"], c["err_y_m"], c["err_z_m"])]
    keep = decimate(t, mode)
    out = {"rows_in": len(t)}
    for name, dec in list(zip(TRAJ_REQUIRED, (3, 0, 1, 1, 1))) + list(TRAJ_OPTIONAL.items()):
        if name in c:
            out[name] = rounded([c[name][i] for i in keep], dec)
    return out


def planned_path(d):
    """The planned path's points: path.csv is required; path_dense.csv (the same path sampled
    finely) is drawn instead when present."""
    p = read_csv(os.path.join(d, "path.csv"), ("x_m", "y_m", "z_m"))
    dense = os.path.join(d, "path_dense.csv")
    if os.path.exists(dense):
        p = read_csv(dense, ("x_m", "y_m", "z_m"))
    idx = even_indices(len(p["x_m"]), MAX_PATH_POINTS)
    return {k: rounded([p[k][i] for i in idx], 1) for k in ("x_m", "y_m", "z_m")}


def obstacles(d):
    path = os.path.join(d, "obstacles.csv")
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        if len([r for r in csv.reader(f) if r]) < 2:
            return []  # header only: a mission without obstacles
    o = read_csv(path, OBSTACLE_COLUMNS)
    ids = o.get("id", list(range(len(o["x_m"]))))
    out = []
    for i in range(len(o["x_m"])):
        if o["radius_m"][i] <= 0:
            raise BadInput(f"{path}: line {i + 2}: radius_m {o['radius_m'][i]} must be > 0")
        out.append({"id": ids[i] if math.isfinite(ids[i]) else i,
                    **{k: round(o[k][i], 2) for k in OBSTACLE_COLUMNS}})
    return out


def three_js():
    parts = []
    for name in THREE_FILES:
        p = os.path.join(THREE_DIR, name)
        if not os.path.isfile(p):
            raise BadInput(f"{p}: missing (install Debian's libjs-three, or set MMS_THREE_DIR)")
        with open(p, encoding="utf-8") as f:
            parts.append(f"/* {name} from Debian libjs-three */\n" + f.read())
    return "\n".join(parts)


def script_safe(text):
    """JavaScript that cannot close the <script> element it is inlined in: "</script"
    becomes "<\\/script", the same text inside a string, regex or comment (where alone it can
    occur)."""
    return re.sub(r"</(script)", r"<\\/\1", text, flags=re.IGNORECASE)


def collect(d):
    xs, ys, z = terrain_grid(os.path.join(d, "terrain.csv"))
    return {
        "name": os.path.basename(os.path.abspath(d)),
        "terrain": {"x_m": xs, "y_m": ys,
                    "z_f32": base64.b64encode(array.array("f", z).tobytes()).decode("ascii")},
        "path": planned_path(d),
        "trajectory": trajectory(os.path.join(d, "trajectory.csv")),
        "obstacles": obstacles(d),
        "events": read_events(os.path.join(d, "events.csv")),
        "summary": read_summary(os.path.join(d, "summary.json")),
    }


def page(data):
    if array.array("f").itemsize != 4 or sys.byteorder != "little":
        raise BadInput("replay: this platform's float is not little-endian 32-bit")
    # "<" only occurs inside JSON strings, where \u003c is the same character: no markup can
    # end the data's <script> element.
    blob = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("<", "\\u003c")
    return (PAGE.replace("/*@THREE@*/", script_safe(three_js()), 1)
                    .replace("@DATA@", blob, 1)
                    .replace("@TITLE@", data["name"].replace("<", "&lt;"), 1))


# The page: data in a JSON <script>, three.js inlined, then the viewer (plain ES5-level JS
# so any browser of the last decade runs it).
PAGE = r"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>mms replay: @TITLE@</title>
<script>
// Errors are recorded before anything else runs, for the reader and for the tests.
window.mmsReplayErrors = [];
window.addEventListener("error", function (e) { window.mmsReplayErrors.push(String(e.message)); });
</script>
<style>
html, body { margin: 0; height: 100%; overflow: hidden; background: #1b232e; color: #e8edf2;
  font: 13px/1.35 system-ui, -apple-system, "Segoe UI", "DejaVu Sans", sans-serif; }
#view { position: absolute; left: 0; top: 0; right: 300px; bottom: 46px; }
#view canvas { display: block; outline: none; }
#panel { position: absolute; top: 0; right: 0; width: 300px; bottom: 0; box-sizing: border-box;
  padding: 12px 14px; background: #111820; border-left: 1px solid #2c3a48; overflow-y: auto; }
#panel h1 { font-size: 15px; margin: 0 0 2px; } #panel h2 { font-size: 12px; margin: 12px 0 4px;
  text-transform: uppercase; letter-spacing: .06em; color: #8fa3b8; font-weight: 600; }
#name { color: #8fa3b8; } #status { margin-top: 4px; }
table { border-collapse: collapse; width: 100%; } td, th { padding: 1px 0; text-align: left; font-weight: normal; }
td { text-align: right; font-variant-numeric: tabular-nums; } th { color: #b8c6d4; }
#mode { font-weight: 700; padding: 1px 6px; border-radius: 3px; color: #111; }
.key { display: inline-block; width: 18px; height: 4px; vertical-align: middle; margin-right: 6px; }
.dot { display: inline-block; width: 10px; height: 10px; border-radius: 50%; vertical-align: middle; margin: 0 10px 0 4px; }
#legend div { margin: 2px 0; } #events { max-height: 160px; overflow-y: auto; color: #b8c6d4; }
#events div { white-space: nowrap; overflow: hidden; text-overflow: ellipsis; } #events div.now { color: #fff; }
#bar { position: absolute; left: 0; right: 300px; bottom: 0; height: 46px; box-sizing: border-box;
  display: flex; align-items: center; gap: 10px; padding: 0 12px; background: #111820; border-top: 1px solid #2c3a48; }
#bar button, #bar select { background: #243242; color: #e8edf2; border: 1px solid #3a4d61; border-radius: 4px; padding: 4px 10px; font: inherit; }
#slider { flex: 1; } #time { min-width: 150px; font-variant-numeric: tabular-nums; }
#help { position: absolute; left: 10px; top: 8px; color: #8fa3b8; font-size: 12px; pointer-events: none; }
</style>
</head><body>
<div id="view"></div>
<div id="help">drag: orbit &middot; right-drag: pan &middot; wheel: zoom</div>
<div id="panel">
  <h1>mms mission replay</h1><div id="name"></div><div id="status"></div>
  <h2>Now</h2>
  <table id="readout"></table>
  <h2>Legend</h2>
  <div id="legend"></div>
  <h2>Events</h2>
  <div id="events"></div>
</div>
<div id="bar">
  <button id="play" title="play / pause (space)">&#9654; play</button>
  <input id="slider" type="range" step="any" aria-label="time">
  <span id="time"></span>
  <select id="speed" title="replay speed"></select>
  <label title="keep the aircraft at the centre of the view"><input id="follow" type="checkbox"> follow</label>
</div>
<script type="application/json" id="mms-data">@DATA@</script>
<script>
/*@THREE@*/
</script>
<script>
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("mms-data").textContent);
  var MODE_NAMES = ["tracking", "avoiding", "rejoining"];
  var MODE_COLORS = [0x00d5ff, 0xff2d55, 0xffc400];
  var PATH_COLOR = 0xffffff, STATIC_COLOR = 0xff7a3d, MOVING_COLOR = 0xd24dff, AIRCRAFT_COLOR = 0xffee33;
  var T = D.trajectory, n = T.t_s.length, t0 = T.t_s[0], tEnd = T.t_s[n - 1];
  var state = { t: t0, playing: false, ready: false, dirty: true, loadMs: null, objects: null, points: null };

  // Local frame x north, y east, z up -> three.js (X east, Y up, Z south), centred on the terrain.
  var G = D.terrain, nx = G.x_m.length, ny = G.y_m.length;
  var zb = atob(G.z_f32), zbytes = new Uint8Array(zb.length);
  for (var k = 0; k < zb.length; k++) zbytes[k] = zb.charCodeAt(k);
  var Z = new Float32Array(zbytes.buffer);
  var zmin = Infinity, zmax = -Infinity;
  for (k = 0; k < Z.length; k++) { zmin = Math.min(zmin, Z[k]); zmax = Math.max(zmax, Z[k]); }
  var cN = 0.5 * (G.x_m[0] + G.x_m[nx - 1]), cE = 0.5 * (G.y_m[0] + G.y_m[ny - 1]);
  function W(x, y, z) { return new THREE.Vector3(y - cE, z - zmin, -(x - cN)); }

  var view = document.getElementById("view");
  var renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0x1b232e);
  view.appendChild(renderer.domElement);
  var scene = new THREE.Scene();

  function terrainMesh() {
    var pos = new Float32Array(nx * ny * 3), col = new Float32Array(nx * ny * 3);
    var stops = [[0, 0.20, 0.38, 0.20], [0.3, 0.42, 0.53, 0.27], [0.55, 0.55, 0.46, 0.31],
                 [0.82, 0.58, 0.56, 0.52], [1, 0.86, 0.86, 0.88]];
    for (var i = 0; i < nx; i++) for (var j = 0; j < ny; j++) {
      var v = i * ny + j, h = Z[v], p = W(G.x_m[i], G.y_m[j], h);
      pos[3 * v] = p.x; pos[3 * v + 1] = p.y; pos[3 * v + 2] = p.z;
      var s = zmax > zmin ? (h - zmin) / (zmax - zmin) : 0, q = 1;
      while (q < stops.length - 1 && s > stops[q][0]) q++;
      var a = stops[q - 1], b = stops[q], f = Math.min(1, Math.max(0, (s - a[0]) / (b[0] - a[0])));
      for (var c = 0; c < 3; c++) col[3 * v + c] = a[c + 1] + f * (b[c + 1] - a[c + 1]);
    }
    var idx = new (nx * ny > 65536 ? Uint32Array : Uint16Array)((nx - 1) * (ny - 1) * 6), m = 0;
    for (i = 0; i + 1 < nx; i++) for (j = 0; j + 1 < ny; j++) {
      var a0 = i * ny + j, b0 = a0 + 1, c0 = a0 + ny, d0 = c0 + 1;
      idx[m++] = a0; idx[m++] = b0; idx[m++] = c0; idx[m++] = b0; idx[m++] = d0; idx[m++] = c0;
    }
    var g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.BufferAttribute(pos, 3));
    g.setAttribute("color", new THREE.BufferAttribute(col, 3));
    g.setIndex(new THREE.BufferAttribute(idx, 1));
    g.computeVertexNormals();
    var mesh = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ vertexColors: THREE.VertexColors }));
    mesh.userData.replay = "terrain";
    return mesh;
  }

  // Polylines of constant screen width (three's Line2: WebGL lines are one pixel wide);
  // maxInstancedCount over its segments reveals the first k points.
  var lineMaterials = [];
  function polyline(xs, ys, zs, colorOf, widthPx, role) {
    var m = xs.length, pos = [], col = [], c = new THREE.Color();
    for (var i = 0; i < Math.max(m, 2); i++) {
      var k = Math.min(i, m - 1), p = W(xs[k], ys[k], zs[k]);
      c.setHex(colorOf(k)); pos.push(p.x, p.y, p.z); col.push(c.r, c.g, c.b);
    }
    var g = new THREE.LineGeometry();
    g.setPositions(pos); g.setColors(col);
    var mat = new THREE.LineMaterial({ linewidth: widthPx, vertexColors: THREE.VertexColors });
    lineMaterials.push(mat);
    var line = new THREE.Line2(g, mat);
    line.computeLineDistances();
    line.userData.replay = "polyline"; line.userData.role = role;
    return line;
  }

  // The aircraft in body axes (x forward, y right, z down), unit length: drawn at a constant
  // share of the view (a 3 m Aerosonde would vanish over a 20 km valley).
  function aircraft(size) {
    var grp = new THREE.Group(), mat = new THREE.MeshLambertMaterial({ color: AIRCRAFT_COLOR });
    function box(lx, ly, lz, x, y, z) {
      var b = new THREE.Mesh(new THREE.BoxBufferGeometry(lx * size, ly * size, lz * size), mat);
      b.position.set(x * size, y * size, z * size); grp.add(b);
    }
    box(1.0, 0.12, 0.12, 0, 0, 0); box(0.28, 1.3, 0.03, 0.08, 0, 0);
    box(0.16, 0.5, 0.03, -0.44, 0, 0); box(0.16, 0.03, 0.26, -0.44, 0, -0.13);
    var inner = grp, outer = new THREE.Group();
    outer.add(inner); outer.userData.replay = "aircraft"; outer.userData.body = inner;
    return outer;
  }

  // Body -> NED (Euler 3-2-1), then NED -> three.js axes (east, up, south).
  var M = new THREE.Matrix4(), Q = new THREE.Quaternion();
  function attitude(phi, theta, psi) {
    var cf = Math.cos(phi), sf = Math.sin(phi), ct = Math.cos(theta), st = Math.sin(theta),
        cp = Math.cos(psi), sp = Math.sin(psi);
    var r = [[ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
             [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
             [-st, sf * ct, cf * ct]];
    M.set(r[1][0], r[1][1], r[1][2], 0, -r[2][0], -r[2][1], -r[2][2], 0,
          -r[0][0], -r[0][1], -r[0][2], 0, 0, 0, 0, 1);
    return Q.setFromRotationMatrix(M);
  }

  function heightAt(x, y) {  // bilinear on the drawn grid, clamped to its edges
    function cell(v, a) { var i = 0; while (i < a.length - 2 && v > a[i + 1]) i++;
      return [i, Math.min(1, Math.max(0, (v - a[i]) / (a[i + 1] - a[i])))]; }
    var ci = cell(x, G.x_m), cj = cell(y, G.y_m), i = ci[0], j = cj[0], u = ci[1], w = cj[1];
    return (1 - u) * ((1 - w) * Z[i * ny + j] + w * Z[i * ny + j + 1]) +
           u * ((1 - w) * Z[(i + 1) * ny + j] + w * Z[(i + 1) * ny + j + 1]);
  }

  var ext = Math.max(G.x_m[nx - 1] - G.x_m[0], G.y_m[ny - 1] - G.y_m[0], 1);
  scene.add(terrainMesh());
  var P = D.path;
  scene.add(polyline(P.x_m, P.y_m, P.z_m, function () { return PATH_COLOR; }, 2, "planned path"));
  var flown = polyline(T.x_m, T.y_m, T.z_m, function (i) { return MODE_COLORS[T.mode[i]]; }, 3.5, "flown trajectory");
  scene.add(flown);
  var obst = D.obstacles.map(function (o) {
    var moving = o.vx_mps !== 0 || o.vy_mps !== 0 || o.vz_mps !== 0;
    var s = new THREE.Mesh(new THREE.SphereBufferGeometry(o.radius_m, 32, 20),
      new THREE.MeshLambertMaterial({ color: moving ? MOVING_COLOR : STATIC_COLOR,
        emissive: moving ? MOVING_COLOR : STATIC_COLOR, emissiveIntensity: 0.35, transparent: true, opacity: 0.7 }));
    s.userData.replay = "sphere"; s.userData.obstacle = o; s.userData.moving = moving;
    scene.add(s); return s;
  });

  var plane = aircraft(1), PLANE_SHARE = 0.03, REF_SHARE = 0.002;  // the reference point: a small dot
  scene.add(plane);
  var dropGeom = new THREE.BufferGeometry();
  dropGeom.setAttribute("position", new THREE.BufferAttribute(new Float32Array(6), 3));
  var drop = new THREE.Line(dropGeom, new THREE.LineBasicMaterial({ color: AIRCRAFT_COLOR, transparent: true, opacity: 0.5 }));
  scene.add(drop);
  var refMark = null;
  if (T.x_ref_m) {
    refMark = new THREE.Mesh(new THREE.SphereBufferGeometry(1, 12, 8), new THREE.MeshBasicMaterial({ color: PATH_COLOR }));
    scene.add(refMark);
  }

  scene.add(new THREE.HemisphereLight(0xffffff, 0x404a55, 0.6));
  var sun = new THREE.DirectionalLight(0xffffff, 0.75);
  sun.position.set(-1, 1.4, -1);  // from the north-west, the hill-shading convention
  scene.add(sun);

  // Camera frames what was flown (a run stopped early is not lost in its whole plan), seen from
  // the south-east, 38 deg up.
  var box = new THREE.Box3();
  for (k = 0; k < n; k++) box.expandByPoint(W(T.x_m[k], T.y_m[k], T.z_m[k]));
  var centre = box.getCenter(new THREE.Vector3()), radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, ext / 50);
  var camera = new THREE.PerspectiveCamera(40, 1, radius / 500, ext * 20);
  var dist = radius / Math.sin(THREE.Math.degToRad(20)) * 0.8, az = THREE.Math.degToRad(25);
  function groundBelow(p) { return heightAt(cN - p.z, p.x + cE) - zmin; }  // three.js point -> terrain
  function clearView(el) {  // the line of sight from the camera to the centre stays above the terrain
    camera.position.set(centre.x + dist * Math.cos(el) * Math.sin(az), centre.y + dist * Math.sin(el),
                        centre.z + dist * Math.cos(el) * Math.cos(az));
    for (var q = 0; q <= 24; q++) {
      var p = centre.clone().lerp(camera.position, q / 24);
      if (q > 0 && p.y < groundBelow(p) + 0.02 * dist) return false;
    }
    return true;
  }
  // In a deep valley a low view looks into a mountainside: steepen until the view is clear.
  for (var el = 38; el < 88 && !clearView(THREE.Math.degToRad(el)); el += 6) {}
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.screenSpacePanning = true;
  controls.maxPolarAngle = Math.PI * 0.495;
  controls.update();
  controls.addEventListener("change", function () { state.dirty = true; });

  function resize() {
    var w = view.clientWidth, h = view.clientHeight;
    renderer.setSize(w, h); camera.aspect = w / Math.max(h, 1); camera.updateProjectionMatrix();
    lineMaterials.forEach(function (m) { m.resolution.set(w, h); });
    state.dirty = true;
  }
  window.addEventListener("resize", resize);
  resize();

  // Sample of the trajectory at time t: index of the row at or before t, and the fraction to the next.
  function locate(t) {
    var lo = 0, hi = n - 1;
    if (t <= T.t_s[0]) return [0, 0];
    if (t >= T.t_s[hi]) return [hi, 0];
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (T.t_s[mid] <= t) lo = mid; else hi = mid; }
    var dt = T.t_s[lo + 1] - T.t_s[lo];
    return [lo, dt > 0 ? (t - T.t_s[lo]) / dt : 0];
  }
  function val(col, s) {
    var a = T[col]; if (!a) return null;
    var x = a[s[0]], y = s[0] + 1 < n ? a[s[0] + 1] : x;
    if (x === null) return null; if (y === null || s[1] === 0) return x;
    if (col === "psi_rad" || col === "phi_rad") { var d = y - x; d -= 2 * Math.PI * Math.round(d / (2 * Math.PI)); return x + s[1] * d; }
    return x + s[1] * (y - x);
  }

  // Readouts: only the rows whose columns the run wrote.
  var DEG = 180 / Math.PI;
  function fmt(v, dec, unit, scale) { return v === null ? "—" : (v * (scale || 1)).toFixed(dec) + (unit ? " " + unit : ""); }
  var ROWS = [
    ["err", "tracking error", ["err_3d_m"], function (s) { return fmt(val("err_3d_m", s), 1, "m"); }],
    ["alt", "altitude", ["z_m"], function (s) { return fmt(val("z_m", s), 0, "m"); }],
    ["clr", "terrain clearance", ["clearance_m"], function (s) { return fmt(val("clearance_m", s), 0, "m"); }],
    ["spd", "airspeed", ["airspeed_mps"], function (s) { return fmt(val("airspeed_mps", s), 1, "m/s"); }],
    ["att", "bank / pitch", ["phi_rad", "theta_rad"], function (s) { return fmt(val("phi_rad", s), 1, "", DEG) + " / " + fmt(val("theta_rad", s), 1, "°", DEG); }],
    ["sig", "feature σ (ref)", ["sigma_rad"], function (s) { return fmt(val("sigma_rad", s), 1, "°", DEG) + (T.sigma_ref_rad ? " (" + fmt(val("sigma_ref_rad", s), 0, "°", DEG) + ")" : ""); }],
    ["zet", "feature ζ (ref)", ["zeta_rad"], function (s) { return fmt(val("zeta_rad", s), 1, "°", DEG) + (T.zeta_ref_rad ? " (" + fmt(val("zeta_ref_rad", s), 0, "°", DEG) + ")" : ""); }],
    ["fer", "feature error", ["feature_err_rad"], function (s) { return fmt(val("feature_err_rad", s), 1, "°", DEG); }],
    ["rng", "obstacle range", ["obstacle_range_m"], function (s) { return fmt(val("obstacle_range_m", s), 0, "m"); }],
    ["ele", "elevator", ["elevator_rad"], function (s) { return fmt(val("elevator_rad", s), 1, "°", DEG); }],
    ["ail", "aileron", ["aileron_rad"], function (s) { return fmt(val("aileron_rad", s), 1, "°", DEG); }],
    ["rud", "rudder", ["rudder_rad"], function (s) { return fmt(val("rudder_rad", s), 1, "°", DEG); }],
    ["thr", "throttle", ["throttle"], function (s) { return fmt(val("throttle", s), 0, "%", 100); }],
    ["sol", "NMPC solve", ["solve_ms"], function (s) { return fmt(val("solve_ms", s), 1, "ms"); }]
  ].filter(function (r) { return r[2].every(function (c) { return T[c]; }); });
  var table = document.getElementById("readout");
  table.innerHTML = '<tr><th>mode</th><td><span id="mode"></span></td></tr>' + ROWS.map(function (r) {
    return '<tr id="row-' + r[0] + '"><th>' + r[1] + '</th><td id="val-' + r[0] + '"></td></tr>'; }).join("");
  function hex(c) { return "#" + ("000000" + c.toString(16)).slice(-6); }
  document.getElementById("legend").innerHTML =
    '<div><span class="key" style="background:#fff"></span>planned path</div>' +
    MODE_NAMES.map(function (m, i) { return '<div><span class="key" style="background:' + hex(MODE_COLORS[i]) + '"></span>flown, ' + m + '</div>'; }).join("") +
    '<div><span class="dot" style="background:' + hex(STATIC_COLOR) + '"></span>static obstacle' +
    '<span class="dot" style="background:' + hex(MOVING_COLOR) + '"></span>intruder</div>' +
    '<div><span class="dot" style="background:' + hex(AIRCRAFT_COLOR) + '"></span>aircraft</div>';
  document.getElementById("name").textContent = D.name + " · " + (tEnd - t0).toFixed(1) + " s flown, " +
    D.obstacles.length + " obstacle" + (D.obstacles.length === 1 ? "" : "s");
  if (D.summary.status !== undefined) document.getElementById("status").textContent = "status: " + D.summary.status;
  var evBox = document.getElementById("events");
  evBox.innerHTML = D.events.length ? D.events.map(function (e, i) {
    var div = document.createElement("div"); div.id = "ev-" + i;
    div.textContent = e[0].toFixed(1) + " s  " + e[1] + (e[2] ? ": " + e[2] : ""); div.title = div.textContent;
    return div.outerHTML; }).join("") : "none";

  var slider = document.getElementById("slider"), timeEl = document.getElementById("time"),
      modeEl = document.getElementById("mode"), playBtn = document.getElementById("play"), speedSel = document.getElementById("speed"),
      followBox = document.getElementById("follow");
  slider.min = t0; slider.max = tEnd; slider.value = t0;
  [1, 2, 5, 10, 20, 50].forEach(function (v) {
    var o = document.createElement("option"); o.value = v; o.textContent = v + "×"; if (v === 10) o.selected = true; speedSel.appendChild(o); });

  var trail = flown.geometry;
  function update() {
    var s = locate(state.t), i = s[0];
    var x = val("x_m", s), y = val("y_m", s), z = val("z_m", s);
    plane.position.copy(W(x, y, z));
    var phi = 0, theta, psi;
    if (T.phi_rad && T.theta_rad && T.psi_rad && T.psi_rad[i] !== null) {
      phi = val("phi_rad", s); theta = val("theta_rad", s); psi = val("psi_rad", s);
    } else {  // attitude from the direction of flight
      var a = Math.max(0, Math.min(i, n - 2)), dn = T.x_m[a + 1] - T.x_m[a], de = T.y_m[a + 1] - T.y_m[a], du = T.z_m[a + 1] - T.z_m[a];
      psi = Math.atan2(de, dn); theta = Math.atan2(du, Math.hypot(dn, de));
    }
    plane.quaternion.copy(attitude(phi, theta, psi));
    if (followBox.checked) {  // move the orbit centre and the camera with the aircraft
      var shift = plane.position.clone().sub(controls.target);
      controls.target.add(shift); camera.position.add(shift); controls.update();
    }
    var dp = drop.geometry.attributes.position, g = W(x, y, heightAt(x, y));
    dp.setXYZ(0, plane.position.x, plane.position.y, plane.position.z); dp.setXYZ(1, g.x, g.y, g.z); dp.needsUpdate = true;
    trail.maxInstancedCount = Math.max(i, 0);
    if (refMark) { var rx = val("x_ref_m", s); if (rx !== null) refMark.position.copy(W(rx, val("y_ref_m", s), val("z_ref_m", s))); }
    obst.forEach(function (m) {
      var o = m.userData.obstacle;
      m.position.copy(W(o.x_m + o.vx_mps * state.t, o.y_m + o.vy_mps * state.t, o.z_m + o.vz_mps * state.t));
    });
    var mode = T.mode[i];
    modeEl.textContent = MODE_NAMES[mode]; modeEl.style.background = hex(MODE_COLORS[mode]);
    ROWS.forEach(function (r) { document.getElementById("val-" + r[0]).textContent = r[3](s); });
    timeEl.textContent = "t = " + state.t.toFixed(1) + " s / " + tEnd.toFixed(1) + " s";
    if (document.activeElement !== slider || !state.playing) slider.value = state.t;
    D.events.forEach(function (e, k) { var el = document.getElementById("ev-" + k); if (el) el.className = e[0] <= state.t ? "now" : ""; });
  }

  function setTime(t) { state.t = Math.min(tEnd, Math.max(t0, t)); update(); state.dirty = true; }
  function setPlaying(p) { state.playing = p; playBtn.innerHTML = p ? "&#10074;&#10074; pause" : "&#9654; play"; }
  slider.addEventListener("input", function () { setPlaying(false); setTime(parseFloat(slider.value)); });
  playBtn.addEventListener("click", function () {
    if (!state.playing && state.t >= tEnd) setTime(t0);
    setPlaying(!state.playing);
  });
  followBox.addEventListener("change", function () { update(); state.dirty = true; });
  window.addEventListener("keydown", function (e) {
    if (e.code === "Space" && e.target !== playBtn) { e.preventDefault(); playBtn.click(); }
  });

  var counts = { terrain: 0, polylines: 0, spheres: 0 };
  scene.traverse(function (o) {
    if (o.userData.replay === "terrain") counts.terrain++;
    if (o.userData.replay === "polyline") counts.polylines++;
    if (o.userData.replay === "sphere") counts.spheres++;
  });
  state.objects = Object.freeze(counts);
  state.points = Object.freeze({ terrain_side: [nx, ny], path: P.x_m.length, trajectory: n, trajectory_rows_in: T.rows_in });

  var last = null;
  function frame(now) {
    if (state.playing && last !== null) {
      setTime(state.t + (now - last) / 1000 * parseFloat(speedSel.value));
      if (state.t >= tEnd) setPlaying(false);
    }
    last = now;
    if (state.dirty) {
      plane.scale.setScalar(PLANE_SHARE * camera.position.distanceTo(plane.position));
      if (refMark) refMark.scale.setScalar(REF_SHARE * camera.position.distanceTo(refMark.position));
      renderer.render(scene, camera); state.dirty = false;
    }  // only on change: idle costs nothing
    if (!state.ready) { state.ready = true; state.loadMs = performance.now(); }
    requestAnimationFrame(frame);
  }
  update();
  requestAnimationFrame(frame);

  // Read-only summary for tests and scripts.
  window.mmsReplay = Object.freeze({
    get ready() { return state.ready; },
    get loadMs() { return state.loadMs; },
    get errors() { return window.mmsReplayErrors.slice(); },
    get objects() { return state.objects; },
    get points() { return state.points; },
    get playing() { return state.playing; },
    t0: t0, tEnd: tEnd,
    time: function () { return state.t; },
    camera: function () {
      return { distance: camera.position.distanceTo(controls.target), position: camera.position.toArray() };
    }
  });
})();
</script>
</body></html>
"""


def main():
    if len(sys.argv) != 2:
        print("usage: scripts/replay.py OUT_DIR (a mission program's --out directory)", file=sys.stderr)
        return 2
    d = sys.argv[1]
    target = os.path.join(d, "replay.html")
    try:
        if not os.path.isdir(d):
            raise BadInput(f"{d}: not a directory")
        html = page(collect(d))
        tmp = target + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(html)
        os.replace(tmp, target)  # a reader never sees half a page
    except BadInput as e:
        if os.path.exists(target):
            os.remove(target)  # a stale page would show another run's data
        print(f"replay: {e}", file=sys.stderr)
        return 2
    print(f"replay: wrote {os.path.abspath(target)} (open it in a browser)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
