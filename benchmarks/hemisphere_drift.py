"""Where a formed ply's material came from: diagnosis of a results folder's frames.

    python benchmarks/hemisphere_drift.py track RUN X Y [--size 8] [--ply ply4]
        the elements of the ply that end in the square of side `size` at (X, Y), top view:
        their reference extent, and per frame their mean position, top-view fibre angle
        [deg], eps1, fibre stress [GPa], eps2, shear angle [deg], wrinkle indicator [deg]
        and thickness [mm]
    python benchmarks/hemisphere_drift.py line RUN Y0 [--ply ply4] [--frame -1]
        the nodes of the ply's fibre line through reference y = Y0 (the node row nearest to
        it): reference x, current (x, y, z), the top-view angle of the segment to the next
    python benchmarks/hemisphere_drift.py splits RUN [--ply ply4]
        per frame: each ply's largest transverse log strain eps2 and the reference centre of
        that element; the top-view drift across the fibres (y - y0) of the ply's nodes at
        x0 = 0 for y0 = 10, 18, 30 and 40 mm
    python benchmarks/hemisphere_drift.py gaps RUN [--ply ply4] [--radius 40] [--eps2 0.1]
        the ply's element rows along the fibres (one reference y0 each) that have opened on
        top, at the last frame: elements within `radius` of the punch axis in top view with
        eps2 above `eps2` (a gap between tows); per row its y0, count, largest eps2 and the
        reference x0 range, then how many rows have opened

Fibres along x and the view along z are assumed (the hemisphere decks). Reads the frames
while a run is going too (HDF5 file locking off for this reader).
"""

from __future__ import annotations

import argparse
import glob
import json
import os

os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import h5py  # noqa: E402
import meshio  # noqa: E402
import numpy as np  # noqa: E402


def _frames(run: str):
    files = sorted(glob.glob(os.path.join(run, "frames", "*.vtu")))
    with h5py.File(os.path.join(run, "results.h5"), "r") as h:
        parts = json.loads(h["meta"].attrs["parts"])
        times = h["frames/time"][:]
    return files, parts, times[:len(files)]


def _cells(m):
    return {k: np.concatenate(v) for k, v in m.cell_data.items()}


def _top_view_angle(f1):
    a = np.degrees(np.arctan2(f1[:, 1], f1[:, 0]))
    return (a + 90.0) % 180.0 - 90.0


def track(run, x, y, size, ply):
    files, parts, times = _frames(run)
    last = meshio.read(files[-1])
    conn = last.cells[0].data
    cd = _cells(last)
    c = last.points[conn].mean(axis=1)
    sel = ((cd["part_id"] == parts.index(ply)) & (abs(c[:, 0] - x) < size / 2)
           & (abs(c[:, 1] - y) < size / 2))
    if not sel.any():
        raise SystemExit(f"no element of {ply} ends in that square")
    x0 = (last.points - last.point_data["displacement"])[conn].mean(axis=1)[sel]
    print(f"{sel.sum()} elements; reference x0 {x0[:, 0].min():.1f}..{x0[:, 0].max():.1f}, "
          f"y0 {x0[:, 1].min():.1f}..{x0[:, 1].max():.1f}")
    print("    t     x     y      z  angle     eps1      sfib    eps2  shear  wrinkle  thick")
    for f, t in zip(files, times, strict=True):
        m = meshio.read(f)
        d = {k: v[sel] for k, v in _cells(m).items()}
        cc = m.points[conn[sel]].mean(axis=1)
        print(f"{t:5.1f} {cc[:, 0].mean():5.1f} {cc[:, 1].mean():5.1f} {cc[:, 2].mean():6.1f} "
              f"{_top_view_angle(d['fibre1']).mean():6.1f} {d['eps1'].mean():+.5f} "
              f"{d['stress_fibre'].mean():+.2e} {d['eps2'].mean():+.3f} "
              f"{d['shear_angle'].mean():6.1f} {d['wrinkle'].mean():8.1f} "
              f"{d['thickness'].mean():6.3f}")


def line(run, y0, ply, frame):
    files, parts, _ = _frames(run)
    m = meshio.read(files[frame])
    conn = m.cells[0].data
    pid = _cells(m)["part_id"]
    nodes = np.unique(conn[pid == parts.index(ply)])
    x = m.points[nodes]
    x0 = x - m.point_data["displacement"][nodes]
    rows = np.unique(np.round(x0[:, 1], 6))
    yy = rows[np.argmin(abs(rows - y0))]
    s = np.where(abs(x0[:, 1] - yy) < 1e-6)[0]
    s = s[np.argsort(x0[s, 0])]
    print(f"{ply}, fibre line y0 = {yy:g}: x0 -> x, y, z; top-view angle to the next node")
    for i, j in enumerate(s):
        a = ""
        if i + 1 < len(s):
            dx = x[s[i + 1]] - x[j]
            a = f"{np.degrees(np.arctan2(dx[1], dx[0])):6.1f}"
        print(f"{x0[j, 0]:6.1f} -> {x[j, 0]:6.1f} {x[j, 1]:6.1f} {x[j, 2]:6.1f}  {a}")


def splits(run, ply):
    files, parts, times = _frames(run)
    for f, t in zip(files, times, strict=True):
        m = meshio.read(f)
        conn = m.cells[0].data
        cd = _cells(m)
        pid, e2 = cd["part_id"], cd["eps2"]
        x0 = m.points - m.point_data["displacement"]
        c0 = x0[conn].mean(axis=1)
        out = [f"{t:6.1f}"]
        for p, name in enumerate(parts):
            s = np.where(pid == p)[0]
            i = s[np.argmax(e2[s])]
            out.append(f"{name} {e2[i]:5.2f} ({c0[i, 0]:5.1f}, {c0[i, 1]:5.1f})")
        nodes = np.unique(conn[pid == parts.index(ply)])
        for y0 in (10.0, 18.0, 30.0, 40.0):
            j = nodes[np.argmin(abs(x0[nodes, 0]) + abs(x0[nodes, 1] - y0))]
            out.append(f"dy({y0:g}) {m.points[j, 1] - x0[j, 1]:5.1f}")
        print("  ".join(out))


def gaps(run, ply, radius, eps2):
    files, parts, _ = _frames(run)
    m = meshio.read(files[-1])
    conn = m.cells[0].data
    cd = _cells(m)
    own = cd["part_id"] == parts.index(ply)
    c = m.points[conn].mean(axis=1)
    c0 = (m.points - m.point_data["displacement"])[conn].mean(axis=1)
    top = own & (np.hypot(c[:, 0], c[:, 1]) < radius)
    open_ = top & (cd["eps2"] > eps2)
    rows = np.round(c0[:, 1], 3)
    print(f"{ply}: {top.sum()} elements within {radius:g} of the axis, {open_.sum()} with "
          f"eps2 > {eps2:g}")
    print("     y0  elements  max eps2   x0 range")
    opened = np.unique(rows[open_])
    for y in opened:
        r = open_ & (rows == y)
        print(f"{y:7.2f}  {r.sum():8d}  {cd['eps2'][r].max():8.3f}   "
              f"{c0[r, 0].min():5.1f}..{c0[r, 0].max():5.1f}")
    print(f"rows opened: {len(opened)}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("track")
    a.add_argument("run")
    a.add_argument("x", type=float)
    a.add_argument("y", type=float)
    a.add_argument("--size", type=float, default=8.0)
    a.add_argument("--ply", default="ply4")
    a = sub.add_parser("line")
    a.add_argument("run")
    a.add_argument("y0", type=float)
    a.add_argument("--ply", default="ply4")
    a.add_argument("--frame", type=int, default=-1)
    a = sub.add_parser("splits")
    a.add_argument("run")
    a.add_argument("--ply", default="ply4")
    a = sub.add_parser("gaps")
    a.add_argument("run")
    a.add_argument("--ply", default="ply4")
    a.add_argument("--radius", type=float, default=40.0)
    a.add_argument("--eps2", type=float, default=0.1)
    args = ap.parse_args()
    if args.cmd == "track":
        track(args.run, args.x, args.y, args.size, args.ply)
    elif args.cmd == "line":
        line(args.run, args.y0, args.ply, args.frame)
    elif args.cmd == "splits":
        splits(args.run, args.ply)
    else:
        gaps(args.run, args.ply, args.radius, args.eps2)


if __name__ == "__main__":
    main()
