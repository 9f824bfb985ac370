"""The slow drag seen from the obstacle (scenes.md section 4): what the bed
does ahead of a face that moves through it, per particle snapshot.

The reduction of a fixed obstacle in a flow (dead zone of grains slower than
1 m/s, stations at fixed D_o upstream) means nothing for an obstacle that
moves through a bed at rest. Ahead of the moving face (distance d = x_face -
x, the face moving toward -X at U, in the obstacle's band of width l_o at its
z centre), per snapshot:

* the bed's surface: h(d) per ``bin_m`` of distance (the rule of
  :func:`decks.samples.bed_in_box`, on that part of the band), over the bed's
  h_e before the drag: the heap the obstacle pushes;
* the co-moving zone (the slow drag's dead zone): the grains ahead that move
  with the obstacle, v_x <= -``comoving_frac`` U; its volume (whole grains),
  and its length ahead, the 95th percentile of their d;
* the disturbed length: the d within which the bed moves, the 95th percentile
  of d of the grains with |v| > ``moving_frac`` U.

Functions: :func:`ahead_of_face` (one snapshot, pure), :class:`AheadOfFace`
(the per-frame analysis of :mod:`postproc.snapshots`) and
:func:`ahead_of_face_series` (a run folder's dumps, its means over a travel
window).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from decks.samples import bed_in_box

from .dumpio import rename_columns
from .snapshots import Analysis, SnapshotSeries, dump_series, run_analyses

__all__ = ["FaceGeometry", "ahead_of_face", "AheadOfFace", "ahead_of_face_series"]


@dataclass(frozen=True)
class FaceGeometry:
    """The moving face: at x_face0_m at t = 0, moving toward -X at speed_m_s;
    its band z_centre_m +- width_m / 2, height height_m; the bed's h_e_m."""
    x_face0_m: float
    speed_m_s: float
    z_centre_m: float
    width_m: float
    height_m: float
    h_e_m: float

    @classmethod
    def of_run(cls, params: dict) -> "FaceGeometry":
        o, dr = params["obstacle"], params["drag"]
        return cls(float(o["x_face"]), float(dr["speed"]), float(o["z_centre"]), float(o["width"]),
                   float(o["height"]), float((params.get("bed") or {})["h_e_m"]))

    def x_face_m(self, t_s: float) -> float:
        return self.x_face0_m - self.speed_m_s * t_s


def ahead_of_face(t_s: float, pos: np.ndarray, vel: np.ndarray, radius: np.ndarray, geo: FaceGeometry,
                  reach_m: float = 0.15, bin_m: float = 0.01, comoving_frac: float = 0.5,
                  moving_frac: float = 0.05) -> dict:
    """The bed ahead of the face at ``t_s`` (see the module doc). Returns
    travel_m, surface_h_m (per bin, NaN where empty), heap_m (highest bin over
    h_e), comoving_volume_m3, comoving_length_m, disturbed_length_m."""
    xf = geo.x_face_m(t_s)
    d = xf - pos[:, 0]
    band = np.abs(pos[:, 2] - geo.z_centre_m) <= geo.width_m / 2
    ahead = band & (d >= 0) & (d < reach_m)
    U = geo.speed_m_s
    edges = np.arange(0.0, reach_m + 1e-12, bin_m)
    surface = []
    for d0, d1 in zip(edges[:-1], edges[1:]):
        try:
            surface.append(bed_in_box(pos, radius, (xf - d1, xf - d0),
                                      (geo.z_centre_m - geo.width_m / 2, geo.z_centre_m + geo.width_m / 2))["h_e_m"])
        except ValueError:
            surface.append(float("nan"))
    surface = np.asarray(surface)
    co = ahead & (vel[:, 0] <= -comoving_frac * U)
    mv = ahead & (np.linalg.norm(vel, axis=1) > moving_frac * U)
    return {"t_s": float(t_s), "travel_m": float(geo.x_face0_m - xf), "surface_h_m": surface.tolist(),
            "heap_m": float(np.nanmax(surface) - geo.h_e_m) if np.isfinite(surface).any() else float("nan"),
            "comoving_volume_m3": float((4.0 / 3.0 * np.pi * radius[co] ** 3).sum()),
            "comoving_length_m": float(np.percentile(d[co], 95)) if co.sum() >= 5 else 0.0,
            "disturbed_length_m": float(np.percentile(d[mv], 95)) if mv.sum() >= 5 else 0.0}


class AheadOfFace(Analysis):
    """:func:`ahead_of_face` of every snapshot, as an analysis of the shared loop."""

    required = ("x", "y", "z", "vx", "vy", "vz", "radius")

    def __init__(self, geo: FaceGeometry, columns: dict | None = None, **kw):
        self.geo, self.columns, self.kw = geo, columns or {}, kw

    def prepare(self) -> None:
        self.rows = []

    def frame(self, t_s: float, snap) -> None:
        s = rename_columns(snap, self.columns) if self.columns else snap
        self.rows.append(ahead_of_face(t_s, s.cols("x", "y", "z"), s.cols("vx", "vy", "vz"), s["radius"],
                                       self.geo, **self.kw))

    def conclude(self) -> list:
        return self.rows


def ahead_of_face_series(run_dir, window_m: tuple | None = None, **kw) -> dict:
    """The snapshots of a slow-drag run folder through :class:`AheadOfFace`:
    ``frames`` (one dict per snapshot) and, over the travel ``window_m``
    (start, end) when given, the means of heap_m, comoving_volume_m3,
    comoving_length_m, disturbed_length_m and the mean surface profile."""
    run_dir = Path(run_dir)
    params = yaml.safe_load((run_dir / "params.yaml").read_text())
    geo = FaceGeometry.of_run(params)
    series = SnapshotSeries(dump_series(run_dir), timestep_s=float(params["time_step"]))
    frames = run_analyses(series, [AheadOfFace(geo, **kw)])[0]
    out = {"geometry": geo.__dict__, "frames": frames}
    if window_m is not None:
        sel = [f for f in frames if window_m[0] <= f["travel_m"] <= window_m[1]]
        if sel:
            out["window_m"] = list(window_m)
            out["n_frames"] = len(sel)
            for k in ("heap_m", "comoving_volume_m3", "comoving_length_m", "disturbed_length_m"):
                out[k] = float(np.mean([f[k] for f in sel]))
            out["surface_h_m"] = np.nanmean(np.array([f["surface_h_m"] for f in sel]), axis=0).tolist()
    return out
