"""Pictures and ParaView files of one snapshot.

* :func:`snapshot_near`: the snapshot closest to a time, found by the shared
  snapshot loop (:mod:`postproc.snapshots`) with :class:`NearestSnapshot`.
* :func:`side_view`: the flow seen from the side wall (X along the flume, Y
  up), grains of a Z slab around the obstacle, coloured by speed (m/s); the
  dead zone upstream of the obstacle is the slow (dark) wedge.
* :func:`write_vtk_points`: a legacy-VTK polydata file (ASCII) of the grains
  with radius, velocity and speed, for ParaView (Point Gaussian glyphs).
  Written by hand: the format is ten lines and a VTK dependency for it is not
  worth its weight.
"""
from __future__ import annotations

import os

import numpy as np

from .dumpio import Snapshot
from .snapshots import Analysis, SnapshotSeries, dump_series, run_analyses


class NearestSnapshot(Analysis):
    """The snapshot closest in time to ``t_s`` (s) among those fed; the first on a tie."""

    required = ("x", "y", "z", "vx", "vy", "vz", "radius")

    def __init__(self, t_s: float):
        self.t_s = float(t_s)

    def prepare(self) -> None:
        self.best, self.best_dt = None, np.inf

    def frame(self, t_s: float, snap: Snapshot) -> None:
        dt = abs(t_s - self.t_s)
        if dt < self.best_dt:
            self.best, self.best_dt = snap, dt

    def conclude(self) -> Snapshot:
        return self.best


def snapshot_near(run_dir, t_s: float, timestep_s: float, stem: str = "particles") -> Snapshot:
    """The particle snapshot of ``run_dir/dump`` closest to time ``t_s`` (streams the series)."""
    files = dump_series(run_dir, stem)
    if not files:
        raise FileNotFoundError(f"{run_dir}/dump: no {stem} dumps")
    (best,) = run_analyses(SnapshotSeries(files, timestep_s=timestep_s), [NearestSnapshot(t_s)])
    return best


def side_view(snap: Snapshot, out_path, obstacle: dict | None = None, z_slab_m: tuple | None = None,
              title: str = "", vmax_m_s: float | None = None) -> str:
    """Side view (x, y) of the grains with z in ``z_slab_m``, coloured by speed."""
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection
    from matplotlib.patches import Rectangle

    x, y, z, r = snap["x"], snap["y"], snap["z"], snap["radius"]
    speed = np.sqrt(snap["vx"] ** 2 + snap["vy"] ** 2 + snap["vz"] ** 2)
    if z_slab_m is None and obstacle is not None:
        zc, w = float(obstacle["z_centre"]), float(obstacle["width"])
        z_slab_m = (zc - w / 2, zc + w / 2)
    m = np.ones_like(x, dtype=bool) if z_slab_m is None else (z >= z_slab_m[0]) & (z <= z_slab_m[1])
    order = np.argsort(z[m])            # far grains first, near ones drawn on top
    xs, ys, rs, vs = x[m][order], y[m][order], r[m][order], speed[m][order]
    # frame: the flow up to the obstacle's top plus the bulk of the jet
    x0 = xs.min() - 0.01 if len(xs) else 0.0
    x1 = xs.max() + 0.02 if len(xs) else 1.0
    ytop = float(np.percentile(ys + rs, 99.5)) + 0.01 if len(ys) else 0.1
    aspect = (x1 - x0) / max(ytop, 1e-3)
    fig, ax = plt.subplots(figsize=(min(12.0, 1.5 + 3.0 * aspect), 3.4))
    coll = EllipseCollection(2 * rs, 2 * rs, np.zeros_like(rs), units="x", offsets=np.column_stack([xs, ys]),
                             offset_transform=ax.transData, cmap="viridis", edgecolors="none")
    coll.set_array(vs)
    coll.set_clim(0, vmax_m_s or (np.percentile(vs, 99) if len(vs) else 1.0))
    ax.add_collection(coll)
    if obstacle is not None and "x_face" in obstacle:
        ax.add_patch(Rectangle((obstacle["x_face"], obstacle.get("elevation", 0.0)),
                               obstacle.get("depth", 0.01), obstacle["height"], color="0.3"))
    ax.set_xlim(x0, x1)
    ax.set_ylim(0, ytop)
    ax.set_aspect("equal")
    ax.set_xlabel("x along the flume (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title, fontsize=9)
    fig.colorbar(coll, ax=ax, label="speed (m/s)", fraction=0.03, pad=0.01)
    fig.tight_layout()
    fig.savefig(out_path, dpi=130)
    plt.close(fig)
    return os.fspath(out_path)


def write_vtk_points(snap: Snapshot, out_path) -> str:
    """Legacy VTK polydata of the grains: radius, velocity vector, speed (SI)."""
    pos = snap.cols("x", "y", "z")
    vel = snap.cols("vx", "vy", "vz")
    n = len(pos)
    with open(out_path, "w") as f:
        f.write("# vtk DataFile Version 3.0\n")
        f.write(f"grains timestep {snap.timestep}\nASCII\nDATASET POLYDATA\n")
        f.write(f"POINTS {n} double\n")
        np.savetxt(f, pos, fmt="%.9g")
        f.write(f"VERTICES {n} {2 * n}\n")
        np.savetxt(f, np.column_stack([np.ones(n, int), np.arange(n)]), fmt="%d")
        f.write(f"POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default\n")
        np.savetxt(f, snap["radius"], fmt="%.9g")
        f.write("SCALARS speed double 1\nLOOKUP_TABLE default\n")
        np.savetxt(f, np.linalg.norm(vel, axis=1), fmt="%.9g")
        f.write("VECTORS velocity double\n")
        np.savetxt(f, vel, fmt="%.9g")
    return os.fspath(out_path)
