"""Print the flange results the brief asks about from a finished run (docs/flange.md):
../../.venv/bin/python flange_summary.py RESULTS_FOLDER

- the in-ply shear angle (max |shear| and its 99th percentile over all plies);
- the transverse strain eps2 of the 0 deg plies at the top of the upstand (elements within
  12 mm inside the upper radius's tangent line and 2 mm outside it);
- the tow angles of the listed +-45 plies relative to their 0 deg neighbours;
- the openings between plies (delamination) at the lower radius, now and their largest
  over the run (histories contact/*/gap_max), for the top third of the plies.
"""

import json
import sys
from pathlib import Path

import h5py
import meshio
import numpy as np

RB, RT = 254.0, 285.8


def main(folder):
    folder = Path(folder)
    with h5py.File(folder / "results.h5") as f:
        parts = json.loads(f["meta"].attrs["parts"])
        last = f["frames/file"][-1].decode()
        h = f["histories"]
        gaps = {k: h[f"contact/{k}/gap_max"][:] for k in h["contact"]
                if "gap_max" in h[f"contact/{k}"]
                and all(p.startswith("lam_") for p in k.split("-"))}
        t = h["time"][:]
        p = h["fluid/bladder/pressure"][-1]
        summ = dict(f["summary"].attrs)
    m = meshio.read(folder / last)
    pid = m.cell_data["part_id"][0]
    c = m.cells[0].data
    x = m.points
    cen = x[c].mean(axis=1)
    r = np.hypot(cen[:, 0], cen[:, 1])
    lam = np.array([parts[k].startswith("lam_") for k in pid])
    shear = m.cell_data["shear_angle"][0]
    eps2 = m.cell_data["eps2"][0]
    print(f"{folder}: t = {t[-1]:g} ms, gauge pressure {p * 1e6:.3f} kPa "
          f"({p / 6.894757e-6:.3f} psi), wall {summ.get('wall_time_s', float('nan')):.0f} s, "
          f"steps {summ.get('steps')}")
    a = np.abs(shear[lam])
    print(f"in-ply shear: max {a.max():.2f} deg, 99 % {np.percentile(a, 99):.2f}, "
          f"95 % {np.percentile(a, 95):.2f}, mean {a.mean():.2f}")
    names = [parts[k] for k in pid]
    nply = max(int(n.split("_")[1]) for n in names if n.startswith("lam_"))
    zero = np.array([n.startswith("lam_") and (int(n.split("_")[1]) - 1) % 4 in (0, 3)
                     for n in names])
    top = zero & (r > RT - 12) & (r < RT + 2)
    if top.any():
        print(f"eps2 of 0 deg plies at the top of the upstand ({top.sum()} elements): mean "
              f"{eps2[top].mean():.4f}, max {eps2[top].max():.4f}")
    if "tow_angle" in m.cell_data:
        ta = m.cell_data["tow_angle"][0]
        for k in sorted(set(pid[np.isfinite(ta)])):
            v = ta[(pid == k) & np.isfinite(ta)]
            print(f"tow angle {parts[k]}: {np.abs(v).min():.2f} to {np.abs(v).max():.2f} deg "
                  f"(mean {np.abs(v).mean():.2f}; 5-95 % {np.percentile(np.abs(v), 5):.2f} to "
                  f"{np.percentile(np.abs(v), 95):.2f})")
    d = m.point_data.get("delamination")
    if d is not None:
        node_part = np.full(len(x), -1)
        node_part[c.ravel()] = np.repeat(pid, c.shape[1])
        rn = np.hypot(x[:, 0], x[:, 1])
        upper = np.array([parts[k].startswith("lam_") and int(parts[k].split("_")[1])
                          > 2 * nply // 3 if k >= 0 else False for k in node_part])
        low = upper & (rn > RB - 10) & (rn < RB + 15) & np.isfinite(d)
        if low.any():
            print(f"opening of the top third of the plies at the lower radius now: max "
                  f"{d[low].max():.3f} mm, mean {d[low].mean():.3f} mm")
    worst = sorted(((np.nanmax(v), k) for k, v in gaps.items()), reverse=True)[:5]
    for v, k in worst:
        i = int(np.nanargmax(gaps[k]))
        print(f"largest opening {k}: {v:.3f} mm at t = {t[i]:g} ms, at the end "
              f"{gaps[k][-1]:.3f} mm")


if __name__ == "__main__":
    main(sys.argv[1])
