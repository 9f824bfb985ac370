"""A slow drag's force against the obstacle's travel (scenes.md section 4).

The force history of a slow drag has a start-up peak, a slow rise, a plateau
and a steep rise near the far wall. Where the plateau starts depends on the
bed (a cohesive one rises for longer), so the choice of the atlas' window is
checked on long beds with these functions: the force binned by travel, and
its mean over a travel window with a block-average error
(:func:`postproc.forces.block_average`, on travel instead of time).

Input: a run's ``force.csv`` as a DataFrame with ``fx_N`` and ``x_face_m``
(the face's position; it moves toward the far wall at x = 0).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from .forces import block_average

__all__ = ["travel_m", "force_by_travel", "window_force", "window_trend", "wall_rise_start_m"]


def travel_m(force: pd.DataFrame) -> np.ndarray:
    """The obstacle's travel (m) at each row: how far its face has moved."""
    x = force["x_face_m"].to_numpy(float)
    return np.abs(x[0] - x)


def force_by_travel(force: pd.DataFrame, bin_m: float = 0.02) -> pd.DataFrame:
    """Mean ``fx_N`` per travel bin of ``bin_m``: columns travel_lo_m,
    travel_hi_m, F_N, n (rows in the bin)."""
    if not bin_m > 0:
        raise ValueError(f"bin_m = {bin_m}: must be > 0")
    s = travel_m(force)
    k = np.floor(s / bin_m + 1e-9).astype(int)
    g = pd.DataFrame({"k": k, "F": force["fx_N"].to_numpy(float)}).groupby("k")["F"]
    out = pd.DataFrame({"F_N": g.mean(), "n": g.size()}).reset_index()
    out.insert(0, "travel_hi_m", (out["k"] + 1) * bin_m)
    out.insert(0, "travel_lo_m", out["k"] * bin_m)
    return out.drop(columns="k")


def window_force(force: pd.DataFrame, start_m: float, end_m: float | None = None,
                 end_wall_gap_m: float | None = None, block_m: float = 0.02) -> dict:
    """Mean ``fx_N`` over travel [start_m, end_m], with its block-average error
    (blocks of ``block_m`` of travel). ``end_m`` None: until the face is
    ``end_wall_gap_m`` from the far wall (x = 0). Returns F_N, F_sem_N,
    start_m, end_m, n_blocks."""
    s = travel_m(force)
    if end_m is None:
        if end_wall_gap_m is None:
            raise ValueError("give end_m or end_wall_gap_m")
        x0 = float(force["x_face_m"].iloc[0])
        end_m = x0 - end_wall_gap_m
    if not end_m > start_m:
        raise ValueError(f"the window [{start_m:g}, {end_m:g}] m is empty")
    if end_m > s.max() + 1e-9:
        raise ValueError(f"the run travels {s.max():.4g} m, the window ends at {end_m:.4g} m")
    mean, sem, nb, _ = block_average(s, force["fx_N"].to_numpy(float), start_m, end_m, block_m)
    return {"F_N": mean, "F_sem_N": sem, "start_m": float(start_m), "end_m": float(end_m),
            "n_blocks": nb}


def window_trend(force: pd.DataFrame, start_m: float, end_m: float, block_m: float = 0.02,
                 level: float = 0.95) -> dict:
    """Is the force flat over travel [start_m, end_m]? The least-squares line
    through the block means (blocks of ``block_m`` of travel, whose errors are
    about independent, as in the block average; shortened to give 4 blocks in a
    short window) against the block centres.

    Returns slope_N_per_m with its ``level`` confidence interval (t with
    n_blocks - 2 degrees of freedom), ``flat`` (the interval holds zero),
    drift_N (slope x window length: the change the trend makes across the
    window), drift_rel (over the window's mean) and n_blocks."""
    if not end_m > start_m:
        raise ValueError(f"the window [{start_m:g}, {end_m:g}] m is empty")
    s = travel_m(force)
    f = force["fx_N"].to_numpy(float)
    m = (s >= start_m) & (s <= end_m)
    # at least 4 blocks: a short window's blocks are shortened to give 4 (as the block average does)
    block_m = min(block_m, (end_m - start_m) / 4)
    nb = int(np.floor((end_m - start_m) / block_m + 1e-9))
    k = np.minimum(((s[m] - start_m) / block_m).astype(int), nb - 1)
    counts = np.bincount(k, minlength=nb)
    ok = counts > 0
    means = np.bincount(k, weights=f[m], minlength=nb)[ok] / counts[ok]
    centres = start_m + (np.arange(nb)[ok] + 0.5) * block_m
    fit = stats.linregress(centres, means)
    n = int(ok.sum())
    half = float(stats.t.ppf(0.5 + level / 2, n - 2) * fit.stderr)
    mean = float(f[m].mean())
    drift = float(fit.slope * (end_m - start_m))
    return {"start_m": float(start_m), "end_m": float(end_m), "n_blocks": n, "F_N": mean,
            "slope_N_per_m": float(fit.slope), "slope_lo_N_per_m": float(fit.slope - half),
            "slope_hi_N_per_m": float(fit.slope + half),
            "flat": bool(fit.slope - half <= 0.0 <= fit.slope + half),
            "drift_N": drift, "drift_rel": drift / mean if mean else float("nan")}


def wall_rise_start_m(force: pd.DataFrame, plateau_start_m: float, bin_m: float = 0.02,
                      rise_rel: float = 0.15) -> float:
    """Where the far wall's steep rise starts: the face's distance (m) to the far wall
    (x = 0) at the start of the first travel bin past ``plateau_start_m`` from which
    on every bin's mean force exceeds the mean of all the bins before it (from
    ``plateau_start_m``) by more than ``rise_rel`` (so that one noisy bin is not a
    rise); NaN when there is none."""
    prof = force_by_travel(force, bin_m)
    prof = prof[prof["travel_lo_m"] >= plateau_start_m - 1e-9].reset_index(drop=True)
    x0 = float(force["x_face_m"].iloc[0])
    F = prof["F_N"].to_numpy(float)
    for i in range(2, len(F)):
        if (F[i:] > (1 + rise_rel) * F[:i].mean()).all():
            return float(x0 - prof["travel_lo_m"].iloc[i])
    return float("nan")
