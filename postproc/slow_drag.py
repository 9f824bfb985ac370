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

from .forces import block_average

__all__ = ["travel_m", "force_by_travel", "window_force"]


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
