"""Time-resolved flow at fixed stations: ``flow_history(run_dir, params, D_o_m)``.

The reduction of :mod:`postproc.run` averages every quantity over the force
plateau. When a profile along D_o misses the experiments, that average hides
whether the flow was steady in the window at all (a reservoir that is still
emptying gives a discharge that falls through the plateau). This module keeps
one row per particle snapshot of the **whole run**, at a few stations, so the
window can be judged and the thickness read at any instant.

Per snapshot and station D_o (m upstream of the face), over the study's
volumes (:func:`granular.centre_volume`, :func:`granular.wall_volume`):

* ``h_centre_m``: the study's thickness (Y of the highest grain that touches
  another, scenes.md section 6) in the centre volume;
* ``h_wall_m``: the same criterion in the wall volume (dz = 0.4 cm), which is
  what a camera at the transparent side wall sees (not the study's measure:
  a diagnostic);
* ``h_solid_m``: the grains' volume per unit footprint in the centre volume
  (m of solid, = Phi h): a depth measure that does not rest on one grain, as
  the highest-grain criterion does;
* ``q_m2_s``: the volume flux per unit width in the centre volume,
  sum(V_i u_i) / (dx dz) (m^2/s of solid);
* ``u_mean_m_s``: the grains' mean velocity along the flow there.

Stations with no grain give NaN. The dumps are streamed one snapshot at a time,
through the shared snapshot loop (:mod:`postproc.snapshots`): one pass over the
whole run, :func:`station_row` the per-frame function.
"""
from __future__ import annotations

import os
from typing import Optional, Sequence

import numpy as np

from .granular import centre_volume, flow_thickness, wall_volume
from .run import PARTICLE_REQUIRED, RunConfig, load_params
from .snapshots import FrameRows, SnapshotSeries, dump_series, run_analyses

__all__ = ["flow_history", "window_stats", "HISTORY_FIELDS"]

HISTORY_FIELDS = ("h_centre_m", "h_wall_m", "h_solid_m", "q_m2_s", "u_mean_m_s")

#: Margin, in grain radii, around the stations' volumes: their grains' neighbours,
#: for the contact test of the thickness
STATION_MARGIN_R = 4


def station_values(pos: np.ndarray, vel: np.ndarray, radius: np.ndarray, cfg: RunConfig,
                   D_o_m: float) -> dict:
    """The :data:`HISTORY_FIELDS` at one station D_o (m) for one snapshot (SI)."""
    cv = centre_volume(cfg.x_face, D_o_m, cfg.z_centre, height=cfg.wall_height,
                       base_y=cfg.base_y, direction=cfg.direction)
    wv = wall_volume(cfg.x_face, D_o_m, height=cfg.wall_height, base_y=cfg.base_y,
                     direction=cfg.direction)
    inside = cv.contains(pos)
    footprint_m2 = cv.dx * cv.dz
    vol_m3 = 4.0 / 3.0 * np.pi * radius[inside] ** 3
    u = cfg.direction * vel[inside, 0]
    return {
        "h_centre_m": flow_thickness(pos, radius, cv, base_y=cfg.base_y, surface=cfg.surface),
        "h_wall_m": flow_thickness(pos, radius, wv, base_y=cfg.base_y, surface=cfg.surface),
        "h_solid_m": float(vol_m3.sum() / footprint_m2) if inside.any() else float("nan"),
        "q_m2_s": float((vol_m3 * u).sum() / footprint_m2) if inside.any() else float("nan"),
        "u_mean_m_s": float(u.mean()) if inside.any() else float("nan"),
    }


def station_row(snap, cfg: RunConfig, stations: Sequence[float], xlo_m: float, xhi_m: float) -> dict:
    """One snapshot's row: ``{field: [value per station]}`` over the grains
    with x in ``[xlo_m, xhi_m)`` (the stations' volumes and their neighbours)."""
    pos = snap.cols("x", "y", "z")
    keep = (pos[:, 0] >= xlo_m) & (pos[:, 0] < xhi_m)
    pos, vel, rad = pos[keep], snap.cols("vx", "vy", "vz")[keep], snap["radius"][keep]
    vals = [station_values(pos, vel, rad, cfg, d) for d in stations]
    return {f: [v[f] for v in vals] for f in HISTORY_FIELDS}


def flow_history(run_dir, params: Optional[dict] = None,
                 D_o_m: Sequence[float] = (0.10, 0.20, 0.40, 0.50)) -> dict:
    """One row per particle snapshot of the run at each station (see module doc).

    Returns ``{"D_o_m": [...], "t_s": [...], field: [[per station] per snapshot]}``
    for each field of :data:`HISTORY_FIELDS`, JSON-ready (NaN as None).
    """
    run_dir = os.fspath(run_dir)
    if params is None:
        params = load_params(run_dir)
    cfg = RunConfig(params)
    stations = [float(d) for d in D_o_m]
    if not stations or min(stations) <= 0:
        raise ValueError(f"D_o_m must be distances > 0 m upstream of the face, got {stations}")
    xs = [cfg.x_face - cfg.direction * d for d in stations]
    xlo, xhi = min(xs) - 0.02 - STATION_MARGIN_R * cfg.R_m, max(xs) + 0.02 + STATION_MARGIN_R * cfg.R_m
    (frames,) = run_analyses(SnapshotSeries(dump_series(run_dir), timestep_s=cfg.timestep,
                                            required=PARTICLE_REQUIRED),
                             [FrameRows(lambda t_s, snap: station_row(snap, cfg, stations, xlo, xhi))])
    times = [t for t, _ in frames]
    rows = {f: [vals[f] for _, vals in frames] for f in HISTORY_FIELDS}
    order = np.argsort(times, kind="stable")
    out = {"D_o_m": stations, "t_s": [float(times[i]) for i in order]}
    for f in HISTORY_FIELDS:
        out[f] = [[None if not np.isfinite(x) else float(x) for x in rows[f][i]] for i in order]
    return out


def _field_array(history: dict, field: str) -> np.ndarray:
    """(n_snapshots, n_stations) float array of one field, NaN where None."""
    rows = [[np.nan if x is None else x for x in row] for row in history[field]]
    return np.array(rows, dtype=float).reshape(len(history["t_s"]), len(history["D_o_m"]))


def window_stats(history: dict, t_start_s: float, t_end_s: float,
                 lags_s: Optional[Sequence[float]] = None) -> dict:
    """Mean, spread and drift of each field over a window, per station.

    The window is ``[t_start_s - lag, t_end_s - lag]`` at each station, with
    ``lags_s`` per station (0 when None: the same window everywhere; the
    lags a reduction records in ``station_window``, from
    :func:`granular.transit_lag_s`, give each station the plateau of the flow
    that reaches the face during the force plateau). Returns ``{field: {"mean",
    "sd", "slope_per_s", "n"}}`` (lists over the stations; slope: least-squares
    drift of the field through its window, unit of the field per second).
    """
    t = np.asarray(history["t_s"], dtype=float)
    n_st = len(history["D_o_m"])
    lags = np.zeros(n_st) if lags_s is None else np.asarray(lags_s, dtype=float)
    if lags.shape != (n_st,):
        raise ValueError(f"lags_s must give one lag per station ({n_st}), got {lags.shape}")
    out: dict = {"t_start_s": t_start_s, "t_end_s": t_end_s, "lag_s": lags.tolist()}
    for f in HISTORY_FIELDS:
        a = _field_array(history, f)
        stats = {"mean": [], "sd": [], "slope_per_s": [], "n": []}
        for k in range(n_st):
            sel = ((t >= t_start_s - lags[k] - 1e-9) & (t <= t_end_s - lags[k] + 1e-9)
                   & np.isfinite(a[:, k])) if np.isfinite(lags[k]) else np.zeros(t.size, bool)
            x, y = t[sel], a[sel, k]
            stats["n"].append(int(sel.sum()))
            stats["mean"].append(float(y.mean()) if y.size else float("nan"))
            stats["sd"].append(float(y.std()) if y.size else float("nan"))
            stats["slope_per_s"].append(float(np.polyfit(x, y, 1)[0]) if y.size >= 3
                                        else float("nan"))
        out[f] = stats
    return out
