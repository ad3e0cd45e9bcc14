"""``afpform compare --plot``: the compared ply's fibre-angle map in top view, with the areas.

In the manner of the reference work's comparison routine: the ply's elements projected onto
the comparison plane (the frame's current coordinates), filled by their projected fibre angle
(deg, axial, to the plane's e1: the angle convention of docs/compare.md), the measured areas
outlined, and at each area the measured mean, the simulated mean and their deviation written
beside it. One panel per ply that the areas name, on the comparison's main frame.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from afpform.post import fibre_angles as fa

#: the colour scale's half range, deg: the hemisphere's areas lie within +-30 deg of the
#: fibres; beyond the scale the colour saturates
ANGLE_RANGE = 30.0


def plot_report(report, path: Path, normal=(0.0, 0.0, 1.0), dpi: int = 150):
    """Write the map of `report` (compare_results) to the PNG `path`; returns the figure.

    Each panel's first collection holds the elements' polygons with their angles
    (PolyCollection.get_array(), deg); the texts at the areas are 'name', 'meas m', 'sim s'
    (one decimal).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Circle, Rectangle

    k = report.main_frame
    fr = report.frames[k]
    basis = fa.plane_basis(normal)
    ang = report.fields[k]["fibre_angle"]
    rows = [r for r in report.rows if r.frame == k]
    plies = list(dict.fromkeys((r.part_id, r.ply) for r in rows))
    fig, axes = plt.subplots(1, max(len(plies), 1), figsize=(6.4 * max(len(plies), 1), 6.0),
                             squeeze=False, layout="constrained")
    xy = fa.project(fr.points, basis)
    t = report.results.frames[k][0] if report.results is not None else fr.time
    for ax, (pid, pname) in zip(axes[0], plies, strict=False):
        sel = np.flatnonzero(fr.part_id == pid)
        polys = xy[fr.conn[sel]]
        pc = PolyCollection(polys, array=ang[sel], cmap="RdBu_r", edgecolors="none",
                            clim=(-ANGLE_RANGE, ANGLE_RANGE))
        ax.add_collection(pc)
        lo, hi = polys.reshape(-1, 2).min(axis=0), polys.reshape(-1, 2).max(axis=0)
        span = float(max(hi - lo))
        areas = {a.name: a for a in report.areas}
        drawn = set()
        for r in rows:
            if r.part_id != pid:
                continue
            a = areas[r.name.split("/")[0]]
            if a.name not in drawn:
                drawn.add(a.name)
                if a.shape == "circle":
                    ax.add_patch(Circle((a.x, a.y), 0.5 * a.size, fill=False, lw=1.2))
                else:
                    ax.add_patch(Rectangle((a.x - 0.5 * a.size, a.y - 0.5 * a.size), a.size,
                                           a.size, fill=False, lw=1.2))
            sim = "nan" if not math.isfinite(r.mean) else f"{r.mean:.1f}"
            # beside the area, hanging from its top edge; above it where it sits on the
            # map's bottom
            low = r.y - 0.5 * a.size - lo[1] < 0.25 * a.size
            ax.text(r.x + 0.5 * a.size + 0.005 * span,
                    r.y + 0.5 * a.size,
                    f"{r.name}\nmeas {r.measured:.1f}\nsim {sim}", fontsize=7,
                    va="bottom" if low else "top",
                    ha="left", clip_on=True,
                    bbox={"boxstyle": "round,pad=0.2", "fc": "white", "alpha": 0.8,
                                     "lw": 0.0})
        # the view: the areas with a margin of half their extent, within the ply's
        mine = [areas[r.name.split("/")[0]] for r in rows if r.part_id == pid]
        if mine:
            alo = np.min([[a.x - a.size, a.y - a.size] for a in mine], axis=0)
            ahi = np.max([[a.x + a.size, a.y + a.size] for a in mine], axis=0)
            pad = 0.5 * float(max(ahi - alo))
            lo, hi = np.maximum(lo, alo - pad), np.minimum(hi, ahi + pad)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        res = report.results
        lu = (res.length_unit if res is not None else "") or "model length"
        tu = f" {res.time_unit}" if res is not None and res.time_unit else ""
        ax.set_xlabel(f"e1 [{lu}]")
        ax.set_ylabel(f"e2 [{lu}]")
        ax.set_title(f"{pname}: fibre angle in top view, t = {t:.4g}{tu}")
        fig.colorbar(pc, ax=ax, shrink=0.8, label="fibre angle to e1 [deg]")
    fig.suptitle(f"mean |deviation| {report.mean_abs_deviation:.2f} deg over "
                 f"{len(report.rows) - report.n_empty} areas ({report.weight} weights)")
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return fig

